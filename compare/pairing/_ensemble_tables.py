"""Statistics over an ensemble of paired runs that differ only in the DEM's
seed (``mpdem ensemble``): the path measures' mean, spread and 95 %
confidence interval per snapshot, the scores of the ensemble mean, and the
band of every seed.

* Per snapshot index k and path measure m (:func:`ensemble_path`): over the
  n seeds whose run has a finite value at k, the mean x̄, the standard
  deviation s (ddof = 1) and the 95 % confidence half-width of the mean,
  t_{0.975, n−1} s/√n (Student's t, :func:`ci95_half_width`; NaN for
  n < 2).  Snapshots are matched by index: the seeds share ``output_every``,
  so snapshot k is the same nominal axial strain in every run (the mean of
  their boundary −ε22 is given).  The axial directions θ_c, θ_n are
  averaged as axes (:func:`seed_statistics`): deviations from the axial
  circular mean ½ arg Σ e^{2iθ}, wrapped into (−π/2, π/2], so that 89° and
  −89° (the same axis, 2° apart) average to 90°, not 0°.
* The model's curves are the mean over the seeds of each run's curves:
  "model, DEM's kinematics" is the model at each seed's own region strain,
  so it differs between seeds even when one model serves them all, and a
  calibrated model (``[compare] calibrate``) is one per seed.
* The standard error of the ensemble mean (``<m>_dem_se``, the σ of the
  ensemble's scores): each seed's value is x_i = μ + b_i + e_i, with b_i the
  sample-to-sample (packing) variation, variance σ_b², and e_i the run's own
  sampling error, variance se_i² (the per-run SE of ``path.csv``).  The
  spread over seeds already contains both, E[s²] = σ_b² + mean(se_i²), so
  s/√n is the standard error of x̄ and adding the per-run SEs to it would
  count them twice.  But s from n = 3 seeds has 2 degrees of freedom (a
  95 % range of 0.16–2.7 times the true σ), and the within-run part is
  known: Var(x̄) ≥ Σ se_i²/n².  So σ = √max(s²/n, Σ se_i²/n²): the seed
  spread, never below the per-run sampling error of the mean; with n = 1 the
  latter alone.
* Scores (:func:`ensemble_scores`): :func:`compare.score_path` of the
  ensemble mean with that σ against the mean model curves, pre-peak and
  post-peak of the ensemble mean's peak of q/p; beside each, how many seeds
  pass that score on their own (their own ``path_scores.csv``) and the
  verdict (:func:`seed_verdict`): "robust" only when every seed scored
  agrees.
* The band (:func:`ensemble_band`): per seed the onset of localisation, the
  band after the peak and the peak of q/p (:func:`compare.analyse_band`),
  then their mean and 95 % half-width over the seeds.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy import stats

from .._angles import wrap_axial
from ._path import PATH_MEASURES, PATH_SCORE_COLUMNS, score_path

__all__ = ["ENSEMBLE_STATS", "ENSEMBLE_SCORE_COLUMNS", "ENSEMBLE_BAND_COLUMNS", "VERDICTS",
           "ci95_half_width", "seed_statistics", "ensemble_path", "ensemble_scores",
           "seed_verdict", "ensemble_band"]

#: the DEM's columns of the ensemble path table, ``<measure>_dem_<stat>``
ENSEMBLE_STATS = ("mean", "sd", "ci95", "n", "se")
#: columns of :func:`ensemble_scores`: :data:`compare.PATH_SCORE_COLUMNS`, then these
ENSEMBLE_SCORE_COLUMNS = PATH_SCORE_COLUMNS + ("seeds_scored", "seeds_passed", "pass_fraction",
                                               "verdict")
#: columns of :func:`ensemble_band` (``seed``: the seed, or "mean", "ci95", "n")
ENSEMBLE_BAND_COLUMNS = ("seed", "onset_strain", "beta_deg", "angle_to_x1_deg", "thickness_d",
                         "thickness_erf_d", "peak_q_over_p", "peak_axial_strain")
#: the verdict words of :func:`seed_verdict`
VERDICTS = ("robust: passes in every seed", "robust: fails in every seed",
            "depends on the sample", "one seed scored", "not scored")
_ANGLES = ("theta_c", "theta_n")
_CURVES = ("kinematic", "test")


def ci95_half_width(sd: float | np.ndarray, n: int | np.ndarray) -> np.ndarray:
    """Half-width of the 95 % confidence interval of a mean of ``n`` values
    of standard deviation ``sd`` (ddof = 1): t_{0.975, n−1} sd/√n (Student's
    t); NaN where n < 2.  Arrays broadcast.

    >>> round(float(ci95_half_width(1.0, 3) * math.sqrt(3)), 3)  # t_{0.975,2}
    4.303
    """
    sd = np.asarray(sd, dtype=float)
    n = np.asarray(n, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = stats.t.ppf(0.975, np.where(n >= 2, n - 1, np.nan))
        return np.where(n >= 2, t * sd / np.sqrt(n), np.nan)


def seed_statistics(values: ArrayLike, axial: bool = False
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, sd, n) along the last axis of ``values`` (..., seeds), over the
    finite entries; sd with ddof = 1 (NaN for n < 2), mean NaN for n = 0.
    ``axial`` for axial directions (rad): the deviations from the axial
    circular mean ½ arg Σ e^{2iθ}, wrapped into (−π/2, π/2]; the mean is
    returned in (−π/2, π/2].

    >>> m, s, n = seed_statistics(np.radians([[89.0, -89.0, 90.0]]), axial=True)
    >>> round(float(np.degrees(m[0])), 9), round(float(np.degrees(s[0])), 9), int(n[0])
    (90.0, 1.0, 3)
    """
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v)
    n = ok.sum(axis=-1)
    if axial:
        phasor = np.where(ok, np.exp(2j * np.where(ok, v, 0.0)), 0.0).sum(axis=-1)
        ref = 0.5 * np.angle(phasor)
        v = np.where(ok, wrap_axial(v - ref[..., None]), np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, np.nansum(np.where(ok, v, 0.0), axis=-1) / n, np.nan)
        dev2 = np.where(ok, (v - mean[..., None]) ** 2, 0.0).sum(axis=-1)
        sd = np.where(n >= 2, np.sqrt(dev2 / (n - 1)), np.nan)
    if axial:
        mean = wrap_axial(mean + ref)
    return mean, sd, n


def _by_snapshot(paths: dict, column: str, snapshots: np.ndarray) -> np.ndarray:
    """(snapshots, seeds) array of ``column`` of every seed's path table, NaN
    where a seed has no such snapshot."""
    cols = [p.set_index("snapshot")[column].reindex(snapshots).to_numpy(dtype=float)
            for p in paths.values()]
    return np.stack(cols, axis=-1)


def ensemble_path(paths: dict) -> pd.DataFrame:
    """The ensemble path table of the seeds' path tables (``paths`` {seed:
    :func:`compare.path_table` DataFrame, a run's ``compare/path.csv``}).

    One row per snapshot index any seed has: ``snapshot``, ``axial_strain``
    (mean boundary −ε22 over the seeds), ``n_seeds`` (seeds with the
    snapshot); per measure m of :data:`compare.PATH_MEASURES`: ``m_dem_mean``,
    ``m_dem_sd``, ``m_dem_ci95``, ``m_dem_n``, ``m_dem_se`` (module
    docstring; SI, angles in rad), ``m_model_kinematic`` and ``m_model_test``
    (the mean over the seeds of the model's curves)."""
    if not paths:
        raise ValueError("an ensemble path table needs at least one seed's path table")
    snaps = np.unique(np.concatenate([p["snapshot"].to_numpy(dtype=int)
                                      for p in paths.values()]))
    eps = _by_snapshot(paths, "eps22_boundary", snaps)
    out = {"snapshot": snaps, "axial_strain": -seed_statistics(eps)[0] + 0.0,
           "n_seeds": np.isfinite(eps).sum(axis=-1)}
    for m in PATH_MEASURES:
        axial = m in _ANGLES
        v = _by_snapshot(paths, f"{m}_dem", snaps)
        se = _by_snapshot(paths, f"{m}_dem_se", snaps)
        mean, sd, n = seed_statistics(v, axial)
        within = np.where(np.isfinite(v), np.nan_to_num(se) ** 2, 0.0).sum(axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            sem2 = np.where(n >= 2, sd ** 2 / n, 0.0)
            se_mean = np.where(n > 0, np.sqrt(np.maximum(sem2, within / n ** 2)), np.nan)
        out.update({f"{m}_dem_mean": mean, f"{m}_dem_sd": sd,
                    f"{m}_dem_ci95": ci95_half_width(sd, n), f"{m}_dem_n": n,
                    f"{m}_dem_se": se_mean})
        for c in _CURVES:
            out[f"{m}_model_{c}"] = seed_statistics(
                _by_snapshot(paths, f"{m}_model_{c}", snaps), axial)[0]
    return pd.DataFrame(out)


def seed_verdict(seeds_passed: int, seeds_scored: int) -> str:
    """The ensemble's word for a score (:data:`VERDICTS`): "robust: passes
    in every seed" / "robust: fails in every seed" when all of at least two
    seeds scored agree, "depends on the sample" when they do not, "one seed
    scored" or "not scored" (no verdict) with fewer than two.

    >>> seed_verdict(3, 3), seed_verdict(0, 2), seed_verdict(1, 3)
    ('robust: passes in every seed', 'robust: fails in every seed', 'depends on the sample')
    >>> seed_verdict(1, 1), seed_verdict(0, 0)
    ('one seed scored', 'not scored')
    """
    if seeds_scored < 2:
        return VERDICTS[3] if seeds_scored == 1 else VERDICTS[4]
    if seeds_passed == seeds_scored:
        return VERDICTS[0]
    return VERDICTS[1] if seeds_passed == 0 else VERDICTS[2]


def _passed(x):
    """True, False or None of a ``passed`` cell (bool, NaN/None, or the
    strings a CSV round trip gives)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return None
    if isinstance(x, str):
        return {"true": True, "false": False}.get(x.strip().lower())
    return bool(x)


def ensemble_scores(path: pd.DataFrame, seed_scores: dict,
                    tolerances: dict | None = None, forces_paired: bool = False) -> pd.DataFrame:
    """Scores of the ensemble mean (``path``, :func:`ensemble_path`) and the
    agreement of the seeds (``seed_scores`` {seed: the seed's
    :func:`compare.score_path` table, its ``compare/path_scores.csv``}).

    :func:`compare.score_path` of the mean (σ = ``m_dem_se``) against the
    mean model curves, pre-peak the snapshots up to the ensemble mean's peak
    of q/p, ``forces_paired`` as for each seed's own scores (fn_mean is
    scored only when the model's f_initial is calibrated on the DEM); then per measure, model curve and part ``seeds_scored`` (seeds
    whose own score has a verdict), ``seeds_passed``, ``pass_fraction`` (of
    those scored; NaN when none) and ``verdict`` (:func:`seed_verdict`).
    Columns :data:`ENSEMBLE_SCORE_COLUMNS`."""
    q = path["q_over_p_dem_mean"].to_numpy(dtype=float)
    peak = int(path["snapshot"].to_numpy()[np.nanargmax(q)]) if np.isfinite(q).any() else -1
    as_path = {"snapshot": path["snapshot"], "eps22_boundary": -path["axial_strain"]}
    for m in PATH_MEASURES:
        as_path[f"{m}_dem"] = path[f"{m}_dem_mean"]
        as_path[f"{m}_dem_se"] = path[f"{m}_dem_se"]
        for c in _CURVES:
            as_path[f"{m}_model_{c}"] = path[f"{m}_model_{c}"]
    scores = score_path(pd.DataFrame(as_path), peak, tolerances, forces_paired)
    keys = ["measure", "model", "part"]
    counts = ["seeds_scored", "seeds_passed"]
    if seed_scores:
        t = pd.concat([s[keys + ["passed"]] for s in seed_scores.values()], ignore_index=True)
        verdict = t["passed"].map(_passed)
        agg = (t[keys].assign(seeds_scored=verdict.notna(), seeds_passed=verdict.eq(True))
               .groupby(keys, sort=False)[counts].sum().reset_index())
        scores = scores.merge(agg, on=keys, how="left")
    else:
        scores = scores.assign(seeds_scored=0, seeds_passed=0)
    scored, passed = (scores[c].fillna(0).astype(int) for c in counts)
    scores["seeds_scored"], scores["seeds_passed"] = scored, passed
    scores["pass_fraction"] = (passed / scored.where(scored > 0)).astype(float)
    scores["verdict"] = [seed_verdict(p, s) for p, s in zip(passed, scored)]  # a few rows
    return scores[list(ENSEMBLE_SCORE_COLUMNS)]


def ensemble_band(bands: dict) -> pd.DataFrame:
    """The band table of the seeds' band analyses (``bands`` {seed: a run's
    ``compare/band.json``, :meth:`compare.BandAnalysis.to_dict`}): one row
    per seed, ``onset_strain`` (boundary −ε22 at the start of the onset
    window of localisation, NaN without an onset), ``beta_deg`` and
    ``angle_to_x1_deg`` (the band after the peak: its direction from x1 in
    [0°, 180°) and its inclination min(β, 180° − β)), ``thickness_d`` and
    ``thickness_erf_d`` (its two thicknesses, mean diameters d),
    ``peak_q_over_p`` and ``peak_axial_strain`` (−ε22 of the peak); then
    the rows "mean", "ci95" (the 95 % half-width, :func:`ci95_half_width`)
    and "n" (the seeds with a finite value), each over the finite values of
    a column.  ``beta_deg`` has no mean: seeds form either of the two
    conjugate bands (β and 180° − β), so the mean is of the inclination."""
    rows = []
    for seed, d in bands.items():
        b, onset = d.get("band") or {}, d.get("onset")
        rows.append({"seed": seed,
                     "onset_strain": onset["eps_from"] if onset else math.nan,
                     **{k: b.get(k, math.nan) for k in ("beta_deg", "angle_to_x1_deg",
                                                       "thickness_d", "thickness_erf_d")},
                     "peak_q_over_p": d.get("peak_q_over_p", math.nan),
                     "peak_axial_strain": d.get("peak_axial_strain", math.nan)})
    t = pd.DataFrame(rows, columns=list(ENSEMBLE_BAND_COLUMNS))
    values = t.drop(columns="seed").astype(float)  # None (a NaN in strict JSON) -> NaN
    mean, sd, n = seed_statistics(values.to_numpy().T)
    summary = pd.DataFrame([mean, ci95_half_width(sd, n), n], columns=values.columns)
    summary.loc[[0, 1], "beta_deg"] = math.nan
    summary.insert(0, "seed", ["mean", "ci95", "n"])
    return pd.concat([t.assign(**values), summary], ignore_index=True)
