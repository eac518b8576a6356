"""What the report draws from: the comparison, the runs and the shared
vocabulary of the page and its figures (mode names and colours, number
formatting, why a stage was not reached)."""

from __future__ import annotations

import html
import math
from dataclasses import dataclass
from typing import Any, TypeGuard

import continuum

from ..pairing import STRAIN_FACTOR, Comparison
from ..sources import CONTACT_MODES, CachedRun, cached_run

__all__ = ["MODES", "MODE_COLOURS", "DEM_COLOUR", "MODEL_COLOUR", "REFERENCE_COLOUR", "STAGE_RULES", "DASH",
           "MEASURE_LABELS", "ANGLE_MEASURES", "Data", "gather", "verdict", "why_not", "esc", "finite", "num", "pct", "stage_list", "reason",
           "not_reached"]

MODES = CONTACT_MODES
MODE_COLOURS = continuum.MODE_COLOURS
DEM_COLOUR, MODEL_COLOUR = "k", "#c0392b"
#: the paper's model beside a model with closures
REFERENCE_COLOUR = "#e67e22"
STAGE_RULES = {
    1: "start of the biaxial stage (isotropic state)",
    2: "model: bifurcation (onset of the band followed); DEM: onset of localisation",
    3: "model: band centre at the end of its band stage; DEM: band particles at the "
       "same band shear since the onset",
}
DASH = "—"
#: the path and stage measures that are angles (radians in the data, degrees on the page)
ANGLE_MEASURES = ("theta_c", "theta_n")
#: the path measures in words with their symbols, for sentences and legends
MEASURE_LABELS = {"q_over_p": "stress ratio q/p", "Z": "coordination Z",
                  "a_c": "fabric anisotropy a_c", "theta_c": "fabric direction θ_c",
                  "sliding_fraction": "sliding fraction", "empty_fraction":
                  "fraction of empty direction bins", "a_n": "normal-force anisotropy a_n",
                  "theta_n": "normal-force direction θ_n", "fn_mean": "mean normal force |f_n|",
                  "nu_true": "void fraction ν_true", "nu": "void fraction ν"}


# ----------------------------------------------------------------------------
# what the page draws from
@dataclass
class Data:
    """The comparison with its two runs: the report draws what ``comparison``
    holds; ``run`` (a :class:`compare.CachedRun`) only for pictures of particles."""

    run: CachedRun
    model: continuum.BiaxialResult
    comparison: Comparison
    snaps: dict          # stage -> DEM snapshot index or None
    unreached: list
    band: Any  # the DEM's compare.ShearBand, or None
    d: float             # DEM mean diameter (m)

    def snapshot(self, k: int):
        return self.run.snapshot(k)

    def eps(self, k: int) -> float:
        """−ε22 of DEM snapshot k (compression > 0)."""
        return float(-self.run.history["eps22"].iloc[k]) + 0.0

    def model_state(self, stage: int):
        st = self.model.stages.get("states")
        if st is None or "stage" not in st or not (st["stage"] == stage).any():
            return None
        return st[st["stage"] == stage].iloc[0]


def gather(comparison, dem_run, model) -> Data:
    pairing = comparison.pairing
    ba = comparison.band
    return Data(run=cached_run(dem_run), model=model, comparison=comparison,
                snaps=dict(pairing.snapshots), unreached=sorted(pairing.unreached),
                band=ba.band if ba is not None else None,
                d=2.0 * float(dem_run.config.radius))


def esc(x) -> str:
    return html.escape(str(x), quote=True)


def finite(x) -> TypeGuard[float]:
    """Whether ``x`` is a finite number (not None, NaN or ±inf)."""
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
    path = data.comparison.pairing.band_shear
    g = max((float(p[1]) for p in path), default=float("nan"))
    tgt = data.comparison.pairing.model_band_shear
    return (f"the band shear since the onset reaches γ̄ = {num(g, '.3f')}\nbelow the "
            f"model's {num(tgt, '.3f')} by the end of the run")


def not_reached(data: Data, stage: int) -> str:
    return f"stage {stage} not reached by the DEM:\n{reason(data, stage)}"


def verdict(p) -> str:
    """"pass", "fail" or "—" of a ``passed`` cell (bool, None/NaN, or the
    strings a CSV round trip gives)."""
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return DASH
    return "pass" if str(p).lower() in ("true", "1", "1.0") else "fail"


def why_not(data: Data, stage: int, status: str) -> str:
    """A stage's status with its reason, said once: for one the DEM did not
    reach, why; for one not comparable ("not comparable: axial strain …"),
    the rule it breaks."""
    if status.startswith("not reached by the DEM"):
        return f"{status}: " + reason(data, stage).replace("\n", " ")
    if status.startswith("not comparable"):
        return f"{status}, more than {STRAIN_FACTOR:g} times apart"
    return status
