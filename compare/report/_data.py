"""What the report draws from: the comparison, the runs and the shared
vocabulary of the page and its figures (mode names and colours, number
formatting, why a stage was not reached)."""

from __future__ import annotations

import html
import math
from dataclasses import dataclass

import continuum


from ..measures._band import ShearBand
from ..pairing._pairing import band_particles
from ..sources._samples import CONTACT_MODES
from ..sources._samples import model_stage_sample

__all__ = ["MODES", "MODE_COLOURS", "DEM_COLOUR", "MODEL_COLOUR", "STAGE_RULES", "DASH",
           "MEASURE_LABELS", "Data", "gather", "esc", "finite", "num", "pct", "stage_list", "reason",
           "not_reached"]

MODES = CONTACT_MODES
MODE_COLOURS = continuum.MODE_COLOURS
DEM_COLOUR, MODEL_COLOUR = "k", "#c0392b"
STAGE_RULES = {
    1: "start of the biaxial stage (isotropic state)",
    2: "model: bifurcation (onset of the band followed); DEM: onset of localisation",
    3: "model: band centre at the end of its band stage; DEM: band particles at the "
       "same band shear since the onset",
}
DASH = "—"
#: the path measures in words with their symbols, for sentences and legends
MEASURE_LABELS = {"q_over_p": "stress ratio q/p", "Z": "coordination Z",
                  "a_c": "fabric anisotropy a_c", "theta_c": "fabric direction θ_c",
                  "sliding_fraction": "sliding fraction", "empty_fraction":
                  "fraction of empty direction bins", "a_n": "normal-force anisotropy a_n",
                  "theta_n": "normal-force direction θ_n", "fn_mean": "mean normal force |f_n|",
                  "nu_true": "void fraction ν_true", "nu": "void fraction ν"}


# ----------------------------------------------------------------------------
# data gathered once
@dataclass
class Data:
    run: object
    model: object
    comparison: object
    snaps: dict          # stage -> DEM snapshot index or None
    unreached: list
    band: ShearBand | None
    d: float             # DEM mean diameter (m)
    cache: dict

    def snapshot(self, k: int):
        if k not in self.cache:
            self.cache[k] = self.run.snapshot(k)
        return self.cache[k]

    def eps(self, k: int) -> float:
        """−ε22 of DEM snapshot k (compression > 0)."""
        return float(-self.run.history["eps22"].iloc[k]) + 0.0

    def region(self, stage: int):
        """The particles compare measures stage ``stage`` over (None: the
        default region; stage 3: the band particles)."""
        k = self.snaps[stage]
        if stage != 3 or self.band is None:
            return None
        return band_particles(self.snapshot(k), self.band, self.snapshot(self.band.k0))

    def model_state(self, stage: int):
        st = self.model.stages.get("states")
        if st is None or "stage" not in st or not (st["stage"] == stage).any():
            return None
        return st[st["stage"] == stage].iloc[0]

    def model_sample(self, stage: int):
        """The model's :class:`compare.Sample` at stage ``stage`` (None
        without that stage)."""
        if self.model_state(stage) is None:
            return None
        key = ("model", stage)
        if key not in self.cache:
            self.cache[key] = model_stage_sample(self.model, stage)
        return self.cache[key]


def gather(comparison, dem_run, model) -> Data:
    pairing = comparison.pairing or {}
    raw = pairing.get("snapshots", {}) or {}
    snaps = {}
    for k in (1, 2, 3):
        v = raw.get(str(k), raw.get(k))
        snaps[k] = None if v is None else int(v)
    unreached = sorted(int(k) for k in pairing.get("unreached", [k for k in (1, 2, 3)
                                                                 if snaps[k] is None]))
    bd = (comparison.band or {}).get("band")
    band = ShearBand(**bd) if isinstance(bd, dict) else None
    return Data(run=dem_run, model=model, comparison=comparison, snaps=snaps,
                 unreached=unreached, band=band, d=2.0 * float(dem_run.config.radius),
                 cache={})


def esc(x) -> str:
    return html.escape(str(x), quote=True)


def finite(x) -> bool:
    try:
        return x is not None and math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def num(x, fmt: str = ".4g") -> str:
    """A number for the page; NaN/None → "—"; |x| < 1e-12 (rounding noise of
    a zero, e.g. an isotropic model's amplitude) → 0; a value that rounds to
    zero has no minus sign.

    >>> num(-0.001, ".2f"), num(-1e-13), num(-0.004, "+.2f"), num(-0.005, ".3f")
    ('0.00', '0', '+0.00', '-0.005')
    """
    if not finite(x):
        return DASH
    x = float(x)
    text = format(0.0 if abs(x) < 1e-12 else x + 0.0, fmt)
    return format(0.0, fmt) if x < 0 and float(text) == 0.0 else text  # no "-0.00"


def pct(x, nd: int = 2) -> str:
    """``x`` in % with ``nd`` decimals ("1.25 %"), a rounded zero unsigned.

    >>> pct(-1e-6), pct(0.0125)
    ('0.00 %', '1.25 %')
    """
    return DASH if not finite(x) else num(100.0 * float(x), f".{nd}f") + " %"


def stage_list(ks) -> str:
    """"stage 2", "stages 2 and 3"."""
    ks = [str(k) for k in ks]
    words = " and ".join(", ".join(ks).rsplit(", ", 1))
    return ("stage " if len(ks) == 1 else "stages ") + words



def reason(data: Data, stage: int) -> str:
    """Why the DEM did not reach ``stage`` (lines separated by newlines)."""
    h = data.run.history
    top = float(-h["eps22"].min()) if len(h) else float("nan")
    if stage == 1:
        return "the run has no snapshot"
    if stage == 2:
        return f"no localisation onset detected\n(the run ends at −ε22 = {pct(top)})"
    if data.snaps.get(2) is None:
        return "no localisation onset (stage 2)"
    path = (data.comparison.pairing or {}).get("band_shear") or []
    g = max((float(p[1]) for p in path), default=float("nan"))
    tgt = (data.comparison.pairing or {}).get("model_band_shear", float("nan"))
    return (f"the band shear since the onset reaches γ̄ = {num(g, '.3f')}\nbelow the "
            f"model's {num(tgt, '.3f')} by the end of the run")


def not_reached(data: Data, stage: int) -> str:
    return f"stage {stage} not reached by the DEM:\n{reason(data, stage)}"


