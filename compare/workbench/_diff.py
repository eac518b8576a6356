"""Two paired runs side by side (``mpdem diff RUN_A RUN_B``): their path
measures, path scores and attribution shares, and the differences B − A.

The DEM snapshots of the two runs are matched by their boundary axial
strain −ε22 (the run history's, ``eps22_boundary`` of ``path.csv``): a
snapshot of A and one of B form a pair when each is the other's nearest and
their strains differ by at most ``strain_tol`` (default
:data:`STRAIN_TOL`); strains only one run has are left out.  For every
measure m of :data:`compare.PATH_MEASURES` and pair: A's and B's DEM
values, their difference B − A (axially wrapped into (−π/2, π/2] for the
angles θ_c, θ_n, rad) and its standard error √(se_A² + se_B²) from the
``m_dem_se`` columns (the two runs are independent samples), and the two
model curves (``model_kinematic``, ``model_test``) of A and B and their
difference (the model has no sampling error).  Units those of ``path.csv``
(SI; angles in radians).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .._angles import wrap_axial
from ..pairing import PATH_MEASURES, Comparison
from ._runs import not_completed, run_state

__all__ = ["STRAIN_TOL", "DIFF_COLUMNS", "DIFF_SCORE_COLUMNS", "DIFF_ATTRIBUTION_STRAIN",
           "RunDiff", "match_strains", "diff_runs", "load_run"]

#: the largest |Δ(−ε22)| of a matched pair: 0.01 % of strain, a tenth of the
#: smallest output interval of the shipped and test scenarios (0.1 %), so a
#: pair is the same nominal output state of two runs and never two neighbours
STRAIN_TOL = 1e-4
_CURVES = ("dem", "model_kinematic", "model_test")
#: columns of :attr:`RunDiff.path` (``diff.csv``)
DIFF_COLUMNS = ("measure", "snapshot_a", "snapshot_b", "strain_a", "strain_b", "dem_a", "dem_b",
                "dem_diff", "dem_diff_se", "model_kinematic_a", "model_kinematic_b",
                "model_kinematic_diff", "model_test_a", "model_test_b", "model_test_diff")
#: columns of :attr:`RunDiff.scores` (``diff_scores.csv``)
DIFF_SCORE_COLUMNS = ("measure", "model", "part", "n_a", "n_b", "rms_z_a", "rms_z_b",
                      "passed_a", "passed_b")
#: the boundary axial strain −ε22 of the attribution shares (the snapshot nearest it)
DIFF_ATTRIBUTION_STRAIN = 0.01
_ANGLES = ("theta_c", "theta_n")


@dataclass(frozen=True)
class RunDiff:
    """Result of :func:`diff_runs`.

    name_a, name_b : str
        The two runs' directory names.
    strain_tol : float
        The matching tolerance used (absolute −ε22).
    path : DataFrame
        :data:`DIFF_COLUMNS`, one row per measure and matched pair.
    scores : DataFrame
        :data:`DIFF_SCORE_COLUMNS`: both runs' path scores, per measure,
        model curve and part ("pass"/"fail"/"—" as printed).
    attribution : DataFrame
        ``step``, ``strain_a``, ``share_a``, ``strain_b``, ``share_b``: each
        run's share of its q/p gap by ladder step at the snapshot nearest
        :data:`DIFF_ATTRIBUTION_STRAIN` (NaN for a run without the ladder
        or not reaching that strain); empty when neither has it.
    """

    name_a: str
    name_b: str
    strain_tol: float
    path: pd.DataFrame
    scores: pd.DataFrame
    attribution: pd.DataFrame

    def save(self, out_dir) -> Path:
        """``diff.csv``, ``diff_scores.csv``, ``diff_attribution.csv`` in
        ``out_dir`` (created); return it."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        self.path.to_csv(out / "diff.csv", index=False)
        self.scores.to_csv(out / "diff_scores.csv", index=False)
        self.attribution.to_csv(out / "diff_attribution.csv", index=False)
        return out


def load_run(run) -> Comparison:
    """The comparison of a completed run directory written by ``mpdem run``;
    FileNotFoundError for a missing one or one without compare/, ValueError
    for one not completed."""
    run = Path(run)
    state = run_state(run)
    if state["state"] not in ("completed", "unknown"):  # unknown: Comparison.load names it
        raise ValueError(not_completed(run, state))
    return Comparison.load(run / "compare")


def match_strains(a, b, tol: float = STRAIN_TOL) -> list[tuple[int, int]]:
    """Index pairs (i, j) of strains ``a[i]``, ``b[j]`` that are each
    other's nearest and differ by at most ``tol``, in the order of ``a``."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if not (a.size and b.size):
        return []
    d = np.abs(a[:, None] - b[None, :])
    j = np.argmin(d, axis=1)
    i_back = np.argmin(d, axis=0)
    i = np.arange(a.size)
    ok = (i_back[j] == i) & (d[i, j] <= tol)
    return list(zip(i[ok].tolist(), j[ok].tolist()))


def _strain(path: pd.DataFrame) -> np.ndarray:
    return -path["eps22_boundary"].to_numpy(dtype=float) + 0.0


def _path_diff(pa: pd.DataFrame, pb: pd.DataFrame, pairs) -> pd.DataFrame:
    ia, ib = (np.asarray([p[k] for p in pairs], dtype=int) for k in (0, 1))
    frames = []
    for m in PATH_MEASURES:
        f = {"measure": m, "snapshot_a": pa["snapshot"].to_numpy()[ia],
             "snapshot_b": pb["snapshot"].to_numpy()[ib],
             "strain_a": _strain(pa)[ia], "strain_b": _strain(pb)[ib]}
        for c in _CURVES:
            va = pa[f"{m}_{c}"].to_numpy(dtype=float)[ia]
            vb = pb[f"{m}_{c}"].to_numpy(dtype=float)[ib]
            d = vb - va
            f[f"{c}_a"], f[f"{c}_b"], f[f"{c}_diff"] = va, vb, wrap_axial(d) if m in _ANGLES else d
        se_a = pa[f"{m}_dem_se"].to_numpy(dtype=float)[ia]
        se_b = pb[f"{m}_dem_se"].to_numpy(dtype=float)[ib]
        f["dem_diff_se"] = np.sqrt(se_a ** 2 + se_b ** 2)
        frames.append(pd.DataFrame(f))
    return pd.concat(frames, ignore_index=True)[list(DIFF_COLUMNS)]


def _passed(x) -> str:
    if isinstance(x, str):  # read back from path_scores.csv
        x = {"True": True, "False": False}.get(x)
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return "—"
    return "pass" if bool(x) else "fail"


def _scores(sa: pd.DataFrame, sb: pd.DataFrame) -> pd.DataFrame:
    keys = ["measure", "model", "part"]
    cols = keys + ["n", "rms_z", "passed"]
    t = sa[cols].merge(sb[cols], on=keys, how="outer", suffixes=("_a", "_b"), sort=False)
    for s in ("a", "b"):
        t[f"passed_{s}"] = t[f"passed_{s}"].map(_passed)
    return t[list(DIFF_SCORE_COLUMNS)]


def _shares(c: Comparison, target: float) -> tuple[float, pd.Series | None]:
    """(−ε22, share_q_over_p by step) at the snapshot of the ladder nearest
    ``target``, or (NaN, None)."""
    t = c.attribution.table
    if not len(t):
        return float("nan"), None
    x = -t.groupby("snapshot")["eps22_boundary"].first() + 0.0
    if target > float(x.max()) + 1e-12:
        return float("nan"), None
    k = (x - target).abs().idxmin()
    rows = t[t["snapshot"] == k].set_index("step")["share_q_over_p"]
    return float(x.loc[k]), rows


def _attribution(ca: Comparison, cb: Comparison) -> pd.DataFrame:
    (xa, sa), (xb, sb) = (_shares(c, DIFF_ATTRIBUTION_STRAIN) for c in (ca, cb))
    cols = ["step", "strain_a", "share_a", "strain_b", "share_b"]
    if sa is None and sb is None:
        return pd.DataFrame(columns=cols)
    steps = list(dict.fromkeys([*(sa.index if sa is not None else []),
                                *(sb.index if sb is not None else [])]))
    steps = [s for s in steps if s not in ("model", "dem")]  # no share: the two ends

    def get(s, step):
        return float(s.get(step, np.nan)) if s is not None else float("nan")

    return pd.DataFrame({"step": steps, "strain_a": xa, "share_a": [get(sa, s) for s in steps],
                         "strain_b": xb, "share_b": [get(sb, s) for s in steps]})[cols]


def diff_runs(run_a, run_b, strain_tol: float = STRAIN_TOL) -> RunDiff:
    """B − A of two run directories written by ``mpdem run`` (module
    docstring).  Raises FileNotFoundError for a missing run or comparison
    file, ValueError for a run not completed or two runs without a common
    strain."""
    run_a, run_b = Path(run_a), Path(run_b)
    ca, cb = load_run(run_a), load_run(run_b)
    pairs = match_strains(_strain(ca.path), _strain(cb.path), strain_tol)
    if not pairs:
        raise ValueError(f"{run_a} and {run_b} have no common snapshot strain (−ε22 within "
                         f"{strain_tol:g}; A: {_span(ca.path)}, B: {_span(cb.path)})")
    return RunDiff(name_a=run_a.resolve().name, name_b=run_b.resolve().name,
                   strain_tol=strain_tol, path=_path_diff(ca.path, cb.path, pairs),
                   scores=_scores(ca.path_scores, cb.path_scores),
                   attribution=_attribution(ca, cb))


def _span(path: pd.DataFrame) -> str:
    x = _strain(path)
    if not x.size:
        return "no snapshot"
    return f"{x.size} snapshots, {100 * x.min():.3f}–{100 * x.max():.3f} %"
