"""Scores of DEM stage measures against the model's (docs/compare.md, "Scores").

* Second-order polar measures (fabric a_c, θ_c; normal force a_n, θ_n;
  tangential force a_t, θ_t) are compared as phasors A = a e^{2iθ}: error
  |A_DEM − A_model| (the L2 distance of the two densities is this over 2√π),
  and the angle error ½|arg(A_DEM Ā_model)| in (0, π/2), skipped (NaN) when
  the DEM's or the model's a is below three times the DEM's noise floor
  (an isotropic model has no direction to compare).
* Scalars (Z, mode fractions, ν, q/p): absolute error.
* z = error / √(τ² + σ²) with the tolerance τ and the DEM's standard error
  σ; score = exp(−z²/2); passed when z ≤ 1 (the error is within the
  combined tolerance).  Every component is reported, no aggregate.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

__all__ = ["DEFAULT_TOLERANCES", "TOLERANCE_DOCS", "SCORE_COLUMNS", "score_stages"]

#: τ per measure (same units as the measure; angles in rad; fn_mean, scored
#: along the path only, as a relative error; empty_fraction along the path
#: only; nu_true's τ that of nu)
DEFAULT_TOLERANCES = {
    "fabric": 0.05, "normal_force": 0.05, "tangential_force": 0.05,
    "theta_c": math.radians(5.0), "theta_n": math.radians(5.0), "theta_t": math.radians(5.0),
    "Z": 0.25, "microslip_fraction": 0.10, "sliding_fraction": 0.10, "nu": 0.01, "q_over_p": 0.05,
    "empty_fraction": 0.10, "fn_mean": 0.10, "nu_true": 0.01,
}
#: (unit, meaning) of each tolerance of :data:`DEFAULT_TOLERANCES`, the
#: ``[compare]`` keys of a scenario (docs/scenario-keys.md); "stages": the
#: three stage scores, "path": the scores along the loading path
TOLERANCE_DOCS = {
    "fabric": ("", "of the contact-fabric phasor a_c e^(2i theta_c) (stages) and of a_c (path)"),
    "normal_force": ("", "of the normal-force phasor a_n e^(2i theta_n) (stages) and of a_n "
                         "(path)"),
    "tangential_force": ("", "of the tangential-force phasor a_t e^(2i theta_t) (stages)"),
    "theta_c": ("rad", "of the contact-fabric direction theta_c (stages, path)"),
    "theta_n": ("rad", "of the normal-force direction theta_n (stages, path)"),
    "theta_t": ("rad", "of the tangential-force direction theta_t (stages)"),
    "Z": ("", "of the coordination number Z (stages, path)"),
    "microslip_fraction": ("", "of the fraction of contacts in microslip (stages)"),
    "sliding_fraction": ("", "of the fraction of contacts in gross slip (stages, path)"),
    "nu": ("", "of the nominal void fraction nu (stages, path)"),
    "q_over_p": ("", "of the stress ratio q/p (stages, path)"),
    "empty_fraction": ("", "of the fraction of 10-degree direction bins without a contact "
                           "(path)"),
    "fn_mean": ("relative", "of the mean normal contact force, a relative error (path)"),
    "nu_true": ("", "of the true void fraction nu_true (stages, path)"),
}
SCORE_COLUMNS = ("stage", "measure", "unit", "dem", "model", "error", "tolerance", "error_se", "z",
                 "score", "passed", "status")
_PHASORS = (("fabric", "a_c", "theta_c"), ("normal_force", "a_n", "theta_n"),
            ("tangential_force", "a_t", "theta_t"))
_SCALARS = ("Z", "microslip_fraction", "sliding_fraction", "nu", "nu_true", "q_over_p")
FLOOR_PER_SE = math.sqrt(math.pi / 2)  # noise floor / SE(a) for an isotropic sample: √(π/N) / √(2/N)


def _row(stage, measure, unit, d, m, err, tol, sigma):
    d, m, err, tol, sigma = (float(x) for x in (d, m, err, tol, sigma))
    z = err / math.sqrt(tol ** 2 + sigma ** 2) if np.isfinite(err) else float("nan")
    return {"stage": stage, "measure": measure, "unit": unit, "dem": d, "model": m,
            "error": err, "tolerance": tol, "error_se": sigma, "z": z,
            "score": math.exp(-0.5 * z * z) if np.isfinite(z) else float("nan"),
            "passed": bool(z <= 1.0) if np.isfinite(z) else None,
            "status": "scored" if np.isfinite(z) else "not scored"}


def score_stages(dem: pd.DataFrame, model: pd.DataFrame,
                 tolerances: dict | None = None) -> pd.DataFrame:
    """The score table of DEM stage rows against model stage rows (both in
    the layout of :data:`compare.STAGE_COLUMNS`, matched on ``stage``).

    ``tolerances`` overrides entries of :data:`DEFAULT_TOLERANCES`.  Returns
    one row per stage and measure, columns :data:`SCORE_COLUMNS`; ``dem`` and
    ``model`` of a phasor measure are its amplitudes a.

    >>> d = pd.DataFrame([{"stage": 1, "a_c": 0.10, "theta_c": 0.0, "a_c_se": 0.01,
    ...                    "theta_c_se": 0.05, "Z": 3.9}])
    >>> m = pd.DataFrame([{"stage": 1, "a_c": 0.10, "theta_c": np.pi / 2, "Z": 4.0}])
    >>> t = score_stages(d, m).set_index("measure")
    >>> [round(float(t.loc[k, "error"]), 12) for k in ("fabric", "theta_c")]
    [0.2, 1.570796326795]
    >>> bool(t.loc["Z", "passed"]), round(float(t.loc["Z", "z"]), 12)
    (True, 0.4)
    """
    tol = dict(DEFAULT_TOLERANCES)
    if tolerances:
        unknown = sorted(set(tolerances) - set(tol))
        if unknown:
            raise ValueError(f"unknown tolerance names {unknown}; expected a subset of {sorted(tol)}")
        tol.update(tolerances)
    model = model.set_index("stage")
    rows = []
    for _, d in dem.iterrows():  # a few stages, not per step
        stage = int(d["stage"])
        if stage not in model.index:
            raise ValueError(f"stage {stage} of the DEM has no model row (model stages: "
                             f"{sorted(model.index.tolist())})")
        m = model.loc[stage]
        for name, a, th in _PHASORS:
            if a not in d or a not in m:
                continue
            ad = d[a] * np.exp(2j * d[th])
            am = m[a] * np.exp(2j * m[th])
            se_a, se_th = d.get(f"{a}_se", 0.0), d.get(f"{th}_se", 0.0)
            # SE of the phasor per component: radial se_a, tangential 2 a se_θ
            sig = math.sqrt(0.5 * (se_a ** 2 + (2.0 * d[a] * se_th) ** 2)) if np.isfinite(se_th) else se_a
            rows.append(_row(stage, name, "-", d[a], m[a], abs(ad - am), tol[name], sig))
            # a direction needs an amplitude the DEM resolves, on both sides
            resolved = min(d[a], m[a]) > 3.0 * FLOOR_PER_SE * se_a
            dth = 0.5 * abs(np.angle(ad * np.conj(am))) if resolved else float("nan")
            rows.append(_row(stage, th, "rad", d[th], m[th], dth, tol[th],
                             se_th if resolved else 0.0))
        for name in _SCALARS:
            if name in d and name in m:
                rows.append(_row(stage, name, "-", d[name], m[name], abs(d[name] - m[name]),
                                 tol[name], 0.0))
    return pd.DataFrame(rows, columns=list(SCORE_COLUMNS))
