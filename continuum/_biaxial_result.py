"""The result of the biaxial test and its files: :class:`BiaxialResult`.

``save`` writes ``history.csv``, ``band.csv``, ``profiles.csv``, one
``stage_<name>.csv`` per stage table and ``result.json`` (bifurcation,
parameters, settings, run info, the list of stage tables and the format tag
:data:`FORMAT`); ``load`` reads them back and refuses a directory whose tag
is not :data:`FORMAT`.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ._params import ModelParams

__all__ = ["BiaxialResult", "FORMAT"]

#: format tag of ``result.json``, written by :meth:`BiaxialResult.save` and checked by ``load``
#: (v2: q_over_p > 0 under axial compression, sigma22_over_sigma11 for σ22/σ11; v3: the
#: particle rotation theta_p, the curvature kappa, :data:`_RENAMED_IN_V3`)
FORMAT = "micropolar-dem biaxial v3"
#: the columns a v2 result names otherwise, read under the v3 names: {table: {old: new}}
_RENAMED_IN_V3 = {"profiles": {"rotation": "theta_p", "curvature": "kappa"},
                  "band": {"rotation_centre": "theta_p_centre"}}
_V2 = "micropolar-dem biaxial v2"


@dataclass
class BiaxialResult:
    """Everything the biaxial test produces (plain data).

    history : DataFrame, one row per homogeneous increment (stage 1 → 2):
        eps11, eps22; sigma11, sigma22 (N/m); sigma22_over_sigma11;
        q_over_p = (σ11 − σ22)/(−σ11 − σ22) (> 0 under axial compression);
        nu; N = N(ν) (2.16); N_active (∫Φ over contact regions);
        width_NC_deg, width_MS_deg, width_GSp_deg, width_GSm_deg (total widths);
        indicator = min over θb of disc/a2² (1/m², < 0: a band mode exists,
        then −indicator/4 = k²); theta_min_deg (its minimiser);
        indicator_band_angle (the same at the fixed band angle, if any).
    bifurcation : dict — first bifurcation: eps11, eps22, nu, delta_nu,
        theta_deg (critical angle) and conjugate_theta_deg, sigma22_over_sigma11;
        band followed: band_angle_deg, onset_eps22, onset_eps11, onset_nu,
        onset_delta_nu; band stage: thickness_initial_d (capped),
        thickness_final_d, thickness_min_d, band_shear_final, band_stop_reason.
    band : DataFrame, one row per band increment (stage 2 → 3): shear (band
        centre, OPEN 4), thickness (m), thickness_d, thickness_uncapped_d,
        nu_centre, nu_band_mean, V1_star, V2_star (m, block motion), slip,
        opening, shear_band_mean, theta_p_centre, centre stress/couple and
        strain/curvature, a2, a1, a0, disc, alpha, k, b1, b2, and the increments
        dV1_star, dV2_star, Omega applied from that state.
    profiles : DataFrame (long): increment, shear, y (m), y_d, theta_p (rad,
        the Cosserat rotation ω, the particles' rotation), kappa (1/m, the
        curvature ω'), shear_strain, normal_strain, u_t, u_n, nu, thickness_d.
    stages : dict of DataFrames: "states", "regions", "forces" (column ``stage``):
        1 = start (ε = 0), 2 = onset of the band that is followed (the first
        bifurcation when ``band_angle_deg`` is None, else the onset at that angle),
        3 = band centre at the end of the band stage (at ``max_band_shear``, or
        the state at which the band mode is lost, if that comes first).
        ``forces``: fn, ft (N), M, mode at θ from x1 over [0, 2π];
        ``regions``: mode intervals with angles from m and from x1 (deg).
    params : ModelParams, the model's parameters (``result.json`` stores
        their fields; a field a file predates takes its default);
    settings : dict; info : dict (timing, counters)
    """

    history: pd.DataFrame
    bifurcation: dict
    band: pd.DataFrame
    profiles: pd.DataFrame
    stages: dict
    params: ModelParams
    settings: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    _TABLES = ("history", "band", "profiles")

    def save(self, directory: str | os.PathLike) -> Path:
        """Write CSV files and ``result.json`` into ``directory`` (created)."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        for name in self._TABLES:
            getattr(self, name).to_csv(d / f"{name}.csv", index=False)
        for name, df in self.stages.items():
            df.to_csv(d / f"stage_{name}.csv", index=False)
        meta = {"bifurcation": _jsonable(self.bifurcation), "params": _jsonable(asdict(self.params)),
                "settings": _jsonable(self.settings), "info": _jsonable(self.info),
                "stages": sorted(self.stages), "format": FORMAT}
        (d / "result.json").write_text(json.dumps(meta, indent=2, allow_nan=False))
        return d

    @classmethod
    def load(cls, directory: str | os.PathLike) -> "BiaxialResult":
        """Read a directory written by :meth:`save`."""
        d = Path(directory)
        if not (d / "result.json").is_file():
            raise FileNotFoundError(f"{d} is not a biaxial result directory (no result.json)")
        try:
            meta = json.loads((d / "result.json").read_text())
        except ValueError as err:
            raise ValueError(f"{d / 'result.json'}: corrupted result file: {err}") from None
        tag = meta.get("format") if isinstance(meta, dict) else None
        if tag not in (FORMAT, _V2):
            raise ValueError(f"{d / 'result.json'}: format = {tag!r}; expected {FORMAT!r} "
                             "(written by another version of continuum); recompute it with "
                             "`python -m continuum` or `mpdem run SCENARIO --only model`")
        try:
            tables = {n: _read_table(d / f"{n}.csv") for n in cls._TABLES}
            if tag == _V2:   # the same values under their older names
                tables = {n: t.rename(columns=_RENAMED_IN_V3.get(n, {})) for n, t in tables.items()}
            stages = {n: pd.read_csv(d / f"stage_{n}.csv") for n in meta["stages"]}
            params = ModelParams(**meta["params"])
        except FileNotFoundError as err:
            raise FileNotFoundError(f"{d}: incomplete result directory: {err.filename} "
                                    "is missing") from None
        except (ValueError, KeyError, TypeError, pd.errors.ParserError) as err:
            raise ValueError(f"{d}: corrupted result file: {err}") from None
        return cls(stages=stages, bifurcation=meta["bifurcation"], params=params,
                   settings=meta["settings"], info=meta["info"], **tables)


def _read_table(path: Path) -> pd.DataFrame:
    """A saved table; an empty one (no band: the model did not bifurcate) is
    written by pandas as a bare newline and read back as an empty frame."""
    try:
        return pd.read_csv(path)
    except pd.errors.EmptyDataError:
        return pd.DataFrame()


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None   # strict JSON: NaN/inf → null
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    return x
