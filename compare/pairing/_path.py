"""The model against the DEM along the whole loading path, at equal strain.

For every DEM snapshot k (:func:`path_table`; its DEM side alone
:func:`dem_path_table`, the model curves on it :func:`model_path_curves`):

* the DEM's measures over the interior region (:func:`compare.dem_sample`,
  default boundary layer), with their standard errors, all at the
  snapshot's instant (q/p: :func:`compare.love_weber` of the region's
  contacts, not the run history's average over the interval before it);
* the region's homogeneous strain: the best fit H of the displacement of
  the disks of the interior region of snapshot 0 (the start of the biaxial
  stage) to snapshot k (:func:`compare.region_strain`), and the boundary
  strain of the run history;
* "model, DEM's kinematics": the model at ε = ½(H + Hᵀ) (its spin equal to
  the continuum spin, so the antisymmetric part of ε is 0), κ = 0, ν from
  the exact form ν = 1 − (1 − ν0)/det(I + ε) (:func:`continuum.void_ratio`);
  NaN where that ν leaves the range of the model's coordination law
  ((2.16): 0 ≤ N(ν) ≤ 6, :data:`continuum.NU_RANGE`; the jamming law: jammed,
  N ≤ 6; :func:`continuum.coordination_law`): the model is not defined there;
* "model, same test": the model's own stress-controlled homogeneous path
  (its history) at the DEM's boundary axial strain ε22 (ε11 and ν
  interpolated linearly in the history; NaN beyond the model's homogeneous
  stage).

Measures (:data:`PATH_MEASURES`): q/p, Z of the active contacts, a_c, θ_c,
the fraction of contacts sliding (GS+ and GS−), the fraction of the 36
direction bins without contact, a_n, θ_n (NaN where a_c ≥ 1), the mean
|f^n| (N), ν and ν_true (nominal and true void fractions,
:func:`compare.void_fraction`; the model's curves of both are its ν); the
DEM adds Z_mech.  Scores (:func:`score_path`): per
measure and model curve, the RMS of z over the pre-peak and the post-peak
snapshots of the DEM run.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

import continuum
import dem

from .._angles import wrap_axial
from ..measures._fabric import direction_density, fabric, mode_fractions
from ..measures._forces import force_anisotropy
from ..measures._strain import region_strain
from ..measures._stress import sample_q_over_p
from ..measures._voids import void_fraction
from ..sources._region import DEFAULT_EXCLUDE, region_mask
from ..sources._samples import Sample, dem_sample, model_sample
from ..sources._snapshot_cache import CachedRun
from ._scores import DEFAULT_TOLERANCES, FLOOR_PER_SE

__all__ = ["TOLERANCE_NAME", "path_errors", "PATH_MEASURES", "PATH_CURVES", "PATH_SCORE_COLUMNS", "FORCES_UNPAIRED", "EMPTY_BINS", "path_measures",
           "path_table", "dem_path_table", "model_path_curves", "score_path"]

#: measures along the path (columns ``<measure>_<curve>``)
PATH_MEASURES = ("q_over_p", "Z", "a_c", "theta_c", "sliding_fraction", "empty_fraction",
                 "a_n", "theta_n", "fn_mean", "nu", "nu_true")
#: the curves of each measure: the DEM, its standard error, the two model curves
PATH_CURVES = ("dem", "dem_se", "model_kinematic", "model_test")
#: columns of :func:`score_path`
PATH_SCORE_COLUMNS = ("measure", "model", "part", "strain_from", "strain_to", "n", "rms_error",
                      "tolerance", "rms_z", "passed", "status")
#: why ``fn_mean`` is not scored when the two force scales are set apart
FORCES_UNPAIRED = ("not scored: the model's f_initial is not calibrated on the DEM, so the two "
                   "force scales are set independently")
#: direction bins of the empty fraction (10° each)
EMPTY_BINS = 36
#: the tolerance key of a path measure whose name differs (compare.DEFAULT_TOLERANCES)
TOLERANCE_NAME = {"a_c": "fabric", "a_n": "normal_force"}
_AMPLITUDE = {"theta_c": "a_c", "theta_n": "a_n"}
#: the leading columns of :func:`path_table`: the snapshot and its strains
_STRAIN_COLUMNS = ("snapshot", "eps11", "eps22", "eps12", "eps_vol", "eps11_boundary",
                   "eps22_boundary")


def path_measures(sample: Sample) -> dict:
    """{measure: (value, standard error)} of :data:`PATH_MEASURES` for a
    :class:`compare.Sample` (standard errors 0 for the model, and for the
    empty fraction of the DEM, which has no sampling estimate here), plus
    ``Z_mech``.  q/p: :func:`compare.measures._stress.sample_q_over_p` (the
    DEM's Love–Weber q/p at the snapshot's instant, with its ratio
    estimator's SE).  SE of Z: std of the region disks' contact counts /
    √N; of the sliding fraction √(p(1 − p)/N_ind); of the mean |f^n|:
    std(|f^n|)/√N_ind; of ν and ν_true: the ratio estimator's over the
    cells (:class:`compare.VoidFraction`)."""
    fab = fabric(sample)
    dem = sample.source == "dem"
    n_ind = sample.n_independent
    fa = force_anisotropy(sample) if fab.a_c < 1.0 else None
    frac = mode_fractions(sample)
    slide = frac["GS+"] + frac["GS-"]
    dd = direction_density(sample, EMPTY_BINS)
    fn = np.abs(sample.fn)
    fn_mean = float(sample.mean(fn).real)     # real fn: the mean is real
    voids = void_fraction(sample)
    nan = float("nan")
    z_se = 0.0
    if dem:
        assert sample.degree is not None        # a DEM sample has its disks' contact counts
        z_se = float(np.std(sample.degree) / math.sqrt(sample.n_particles))
    return {
        "q_over_p": sample_q_over_p(sample),
        "Z": (float(fab.Z), z_se),
        "a_c": (float(fab.a_c), float(fab.a_c_se)),
        "theta_c": (float(fab.theta_c), float(fab.theta_c_se)),
        "sliding_fraction": (slide, math.sqrt(slide * (1 - slide) / n_ind) if dem else 0.0),
        "empty_fraction": (float(np.mean(dd.density == 0)), 0.0),
        "a_n": (fa.a_n, fa.a_n_se) if fa is not None else (nan, nan),
        "theta_n": (fa.theta_n, fa.theta_n_se) if fa is not None else (nan, nan),
        "fn_mean": (fn_mean, float(np.std(fn) / math.sqrt(n_ind)) if dem else 0.0),
        "nu": (float(voids.nu), float(voids.nu_se) if dem else 0.0),
        "nu_true": (float(voids.nu_true), float(voids.nu_true_se) if dem else 0.0),
        "Z_mech": (float(fab.Z_mech), 0.0),
    }


def _model_test_state(history: pd.DataFrame, eps22: float):
    """(ε (2, 2), ν) of the model's homogeneous path at axial strain ε22, or
    None outside it."""
    e22 = history["eps22"].to_numpy(dtype=float)
    order = np.argsort(e22)
    e22 = e22[order]
    if not e22[0] <= eps22 <= e22[-1]:
        return None
    e11 = float(np.interp(eps22, e22, history["eps11"].to_numpy(dtype=float)[order]))
    nu = float(np.interp(eps22, e22, history["nu"].to_numpy(dtype=float)[order]))
    return np.diag([e11, eps22]), nu


def path_table(dem_run: dem.Run | CachedRun, model: continuum.BiaxialResult, *,
               exclude: float = DEFAULT_EXCLUDE,
               snapshots: Sequence[int] | None = None,
               grid: int = 720) -> pd.DataFrame:
    """One row per DEM snapshot (``snapshots``: indices, default all):
    ``snapshot``, ``eps11``, ``eps22`` (the region's best-fit strain since
    snapshot 0, which drives the "DEM's kinematics" model), ``eps12`` (the
    fit's symmetric shear), ``eps_vol`` (ε11 + ε22 of the fit),
    ``eps11_boundary``, ``eps22_boundary`` (the run history's), then for
    every measure m of :data:`PATH_MEASURES` the columns ``m_dem``,
    ``m_dem_se``, ``m_model_kinematic``, ``m_model_test``, and
    ``Z_mech_dem``.  ``model`` a :class:`continuum.BiaxialResult`;
    ``grid`` directions of the model's samples.  The same as
    :func:`model_path_curves` of :func:`dem_path_table`: several models
    against one DEM run read its snapshots once that way."""
    return model_path_curves(dem_path_table(dem_run, exclude=exclude, snapshots=snapshots),
                             model, grid=grid)


def dem_path_table(dem_run: dem.Run | CachedRun, *, exclude: float = DEFAULT_EXCLUDE,
                   snapshots: Sequence[int] | None = None) -> pd.DataFrame:
    """The DEM's side of :func:`path_table` (its columns without the model
    curves), one row per DEM snapshot: the one pass over the run's
    snapshots."""
    h = dem_run.history
    ks = range(dem_run.n_snapshots) if snapshots is None else [int(k) for k in snapshots]
    s0 = dem_run.snapshot(0)
    mask0 = region_mask(s0, None, exclude)
    rows = []
    for k in ks:  # one row per output state, not per step
        s = s0 if k == 0 else dem_run.snapshot(k)
        H = region_strain(s0, s, mask0)
        E = 0.5 * (H + H.T)
        row = {"snapshot": k, "eps11": float(E[0, 0]), "eps22": float(E[1, 1]),
               "eps12": float(E[0, 1]), "eps_vol": float(E[0, 0] + E[1, 1]),
               "eps11_boundary": float(h["eps11"].iloc[k]),
               "eps22_boundary": float(h["eps22"].iloc[k])}
        dem_m = path_measures(dem_sample(s, None, exclude))
        for m in PATH_MEASURES:
            row[f"{m}_dem"], row[f"{m}_dem_se"] = dem_m[m]
        row["Z_mech_dem"] = dem_m["Z_mech"][0]
        rows.append(row)
    return pd.DataFrame(rows)


def model_path_curves(path: pd.DataFrame, model: continuum.BiaxialResult, *, grid: int = 720) -> pd.DataFrame:
    """:func:`path_table` from its DEM side ``path`` (:func:`dem_path_table`,
    or a path table whose model curves are replaced): the two model curves
    of ``model`` (a :class:`continuum.BiaxialResult`) at every row, from the
    row's fitted strain (``eps11``, ``eps22``, ``eps12``) and boundary
    ``eps22_boundary``; ``grid`` directions of the model's samples.  A new
    table in :func:`path_table`'s column order."""
    p = model.params
    law = continuum.coordination_law(p)
    nan = float("nan")
    rows = []
    for r in path.to_dict("records"):  # one row per DEM snapshot
        E = np.array([[r["eps11"], r["eps12"]], [r["eps12"], r["eps22"]]], dtype=float)
        nu = float(continuum.void_ratio(p.nu0, E))
        kin = (path_measures(model_sample(p, E, nu=nu, grid=grid))
               if not law.out_of_range(nu) else None)
        state = _model_test_state(model.history, r["eps22_boundary"])
        test = (path_measures(model_sample(p, state[0], nu=state[1], grid=grid))
                if state is not None else None)
        row = {c: r[c] for c in _STRAIN_COLUMNS}
        for m in PATH_MEASURES:
            row[f"{m}_dem"], row[f"{m}_dem_se"] = r[f"{m}_dem"], r[f"{m}_dem_se"]
            row[f"{m}_model_kinematic"] = kin[m][0] if kin is not None else nan
            row[f"{m}_model_test"] = test[m][0] if test is not None else nan
        row["Z_mech_dem"] = r["Z_mech_dem"]
        rows.append(row)
    return pd.DataFrame(rows)


def path_errors(path: pd.DataFrame, m: str, curve: str, tol: float):
    """(error, z) arrays, one per row of ``path``, of measure ``m`` of the DEM
    against the model curve ``curve`` with tolerance ``tol``: the rule of
    :func:`score_path` (NaN where either side is undefined)."""
    d = path[f"{m}_dem"].to_numpy(dtype=float)
    se = path[f"{m}_dem_se"].to_numpy(dtype=float)
    mod = path[f"{m}_model_{curve}"].to_numpy(dtype=float)
    if m in _AMPLITUDE:  # axial angle; a direction needs resolved amplitudes on both sides
        a = _AMPLITUDE[m]
        amp_d = path[f"{a}_dem"].to_numpy(dtype=float)
        amp_m = path[f"{a}_model_{curve}"].to_numpy(dtype=float)
        floor = 3.0 * FLOOR_PER_SE * path[f"{a}_dem_se"].to_numpy(dtype=float)
        err = np.abs(wrap_axial(d - mod))
        err = np.where(np.minimum(amp_d, amp_m) > floor, err, np.nan)
    elif m == "fn_mean":  # relative to the DEM's mean normal force
        err = np.abs(d - mod) / np.abs(d)
        se = se / np.abs(d)
    else:
        err = np.abs(d - mod)
    with np.errstate(invalid="ignore"):
        return err, err / np.sqrt(tol ** 2 + np.nan_to_num(se) ** 2)


def score_path(path: pd.DataFrame, peak_snapshot: int,
               tolerances: dict | None = None, forces_paired: bool = False) -> pd.DataFrame:
    """Scores along the path: for every measure of :data:`PATH_MEASURES` and
    model curve (``kinematic``, ``test``), over the pre-peak snapshots
    (k ≤ ``peak_snapshot``, the DEM's peak of q/p) and the post-peak ones,
    z_k = error_k / √(τ² + σ_k²) as in :func:`compare.score_stages` (error
    |DEM − model|, axially wrapped for angles and skipped where either
    amplitude is below three DEM noise floors; for ``fn_mean`` relative to
    the DEM's), and the RMS of z over the snapshots where both sides are
    defined.  Columns :data:`PATH_SCORE_COLUMNS`: ``strain_from``,
    ``strain_to`` the boundary axial strain −ε22 range of the scored
    snapshots (of the whole part when none is scored), ``n``
    the snapshots scored, ``passed`` RMS z ≤ 1 (None when n = 0), ``status``
    "scored" or why not.  ``fn_mean`` (N) is scored only with
    ``forces_paired``: when the model's f_initial is calibrated on the DEM
    (``[compare] calibrate`` holds ``f_initial``), so that both sides start
    from one force scale; otherwise its rows say :data:`FORCES_UNPAIRED`.
    """
    tol = dict(DEFAULT_TOLERANCES)
    tol.update(tolerances or {})
    k = path["snapshot"].to_numpy()
    ax = -path["eps22_boundary"].to_numpy(dtype=float) + 0.0
    rows = []
    for m in PATH_MEASURES:
        tau = float(tol[TOLERANCE_NAME.get(m, m)])
        for curve in ("kinematic", "test"):
            err, z = path_errors(path, m, curve, tau)
            for part, sel in (("pre-peak", k <= peak_snapshot), ("post-peak", k > peak_snapshot)):
                unpaired = m == "fn_mean" and not forces_paired
                ok = sel & np.isfinite(z) & (not unpaired)
                n = int(ok.sum())
                rms_z = float(np.sqrt(np.mean(z[ok] ** 2))) if n else float("nan")
                span = ok if n else sel  # the scored snapshots, else the part
                rows.append({"measure": m, "model": curve, "part": part,
                             "strain_from": float(ax[span].min()) if span.any() else float("nan"),
                             "strain_to": float(ax[span].max()) if span.any() else float("nan"),
                             "n": n, "rms_error": float(np.sqrt(np.mean(err[ok] ** 2)))
                             if n else float("nan"), "tolerance": tau, "rms_z": rms_z,
                             "passed": bool(rms_z <= 1.0) if n else None,
                             "status": "scored" if n else (FORCES_UNPAIRED if unpaired else
                                                           "not scored: no snapshot where both "
                                                           "sides are defined")})
    return pd.DataFrame(rows, columns=list(PATH_SCORE_COLUMNS))
