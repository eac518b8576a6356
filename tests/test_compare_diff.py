"""`mpdem diff RUN_A RUN_B`: two runs' path measures side by side (B − A).

The runs are copies of the tiny run of test_compare_cli (200 disks to
0.3 %, snapshots at −ε22 = 0, 0.1, 0.2, 0.3 %) with files altered by planted
amounts: no new DEM run."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd

import compare
from compare.workbench._cli import main
from compare.workbench._diff import DIFF_COLUMNS, STRAIN_TOL, diff_runs, match_strains

# |(x + d) − x − d| ≤ ulp(x): the values are O(1e4) at most (fn_mean, N), and
# pandas writes and reads floats exactly (repr), so 1e-11 relative is rounding
EXACT = dict(rtol=1e-11, atol=1e-13)


def _copy(run, tmp_path, name):
    out = tmp_path / name
    shutil.copytree(run, out, ignore=shutil.ignore_patterns("diff_vs_*"))
    return out


def _edit(run, name, edit):
    path = run / "compare" / name
    t = pd.read_csv(path)
    edit(t)
    t.to_csv(path, index=False)


def test_a_run_against_itself_differs_by_zero(tiny_run, tmp_path):
    a = _copy(tiny_run, tmp_path, "a")
    d = diff_runs(a, a)
    n_snap = len(pd.read_csv(a / "compare" / "path.csv"))
    assert list(d.path.columns) == list(DIFF_COLUMNS)
    assert len(d.path) == len(compare.PATH_MEASURES) * n_snap
    for c in ("dem_diff", "model_kinematic_diff", "model_test_diff"):
        v = d.path[c].to_numpy(dtype=float)
        assert np.all((v == 0) | np.isnan(v)), c
        # NaN only where the run's own value is NaN (an undefined a_n, θ_n, a model curve off range)
        assert np.array_equal(np.isnan(v), np.isnan(d.path[c.replace("diff", "a")]))
    # se of a difference of two independent samples with equal se: √2 · se
    path = pd.read_csv(a / "compare" / "path.csv")
    q = d.path[d.path["measure"] == "q_over_p"]
    np.testing.assert_allclose(q["dem_diff_se"], np.sqrt(2) * path["q_over_p_dem_se"], **EXACT)
    assert (d.scores["passed_a"] == d.scores["passed_b"]).all()
    assert set(d.scores["passed_a"]) <= {"pass", "fail", "—"}


def test_planted_differences_are_recovered_exactly(tiny_run, tmp_path):
    a, b = _copy(tiny_run, tmp_path, "a"), _copy(tiny_run, tmp_path, "b")
    planted = {("q_over_p", "dem"): 0.0375, ("Z", "dem"): -0.25,
               ("fn_mean", "model_test"): 123.5, ("nu", "model_kinematic"): 0.003}

    def alter(t):
        for (m, curve), v in planted.items():
            t[f"{m}_{curve}"] = t[f"{m}_{curve}"] + v
        t["q_over_p_dem_se"] = 0.03  # planted se of B; A keeps its own
        t["theta_c_dem"] = t["theta_c_dem"] + np.pi - 0.1  # an axial angle: wraps to −0.1
    _edit(b, "path.csv", alter)
    pa = pd.read_csv(a / "compare" / "path.csv")
    d = diff_runs(a, b)
    t = d.path.set_index(["measure", "snapshot_a"])
    for (m, curve), v in planted.items():
        got = t.loc[m, f"{curve}_diff"].to_numpy(dtype=float)
        np.testing.assert_allclose(got[np.isfinite(got)], v, **EXACT)
        assert np.isfinite(got).any()
    # the measures left alone differ by 0
    assert (t.loc["a_c", "dem_diff"] == 0).all()
    np.testing.assert_allclose(t.loc["theta_c", "dem_diff"], -0.1, **EXACT)
    np.testing.assert_allclose(t.loc["q_over_p", "dem_diff_se"],
                               np.sqrt(pa["q_over_p_dem_se"] ** 2 + 0.03 ** 2), **EXACT)


def test_strain_matching():
    a = [0.0, 0.001, 0.002, 0.003]
    # within the tolerance, out of it, and two of B near one of A: the nearest only
    b = [0.5 * STRAIN_TOL, 0.001 + 2 * STRAIN_TOL, 0.002 - 0.3 * STRAIN_TOL,
         0.002 + 0.6 * STRAIN_TOL, 0.0035]
    assert match_strains(a, b) == [(0, 0), (2, 2)]
    assert match_strains(a, b, tol=3 * STRAIN_TOL) == [(0, 0), (1, 1), (2, 2)]
    assert match_strains(a, []) == []


def test_only_common_strains_are_compared(tiny_run, tmp_path):
    a, b = _copy(tiny_run, tmp_path, "a"), _copy(tiny_run, tmp_path, "b")
    shift = np.array([0.5, 0.0, 3.0, -0.9]) * STRAIN_TOL  # snapshot 2 moves out of reach

    def alter(t):
        t["eps22_boundary"] = t["eps22_boundary"] - shift
    _edit(b, "path.csv", alter)
    d = diff_runs(a, b)
    q = d.path[d.path["measure"] == "q_over_p"]
    assert list(q["snapshot_a"]) == [0, 1, 3] == list(q["snapshot_b"])
    np.testing.assert_allclose(q["strain_b"] - q["strain_a"], shift[[0, 1, 3]], **EXACT)


def test_attribution_shares_at_one_percent(tiny_run, tmp_path):
    """The tiny run ends at 0.3 %: no shares; its ladder's strains scaled by
    10/3 put snapshot 3 at 1 %, whose shares are then read."""
    a, b = _copy(tiny_run, tmp_path, "a"), _copy(tiny_run, tmp_path, "b")
    assert len(diff_runs(a, b).attribution) == 0

    def stretch(t):
        t["eps22_boundary"] = t["eps22_boundary"] * (10 / 3)
    _edit(b, "attribution.csv", stretch)
    at = pd.read_csv(b / "compare" / "attribution.csv")
    want = at[at["snapshot"] == 3].set_index("step")["share_q_over_p"]
    s = diff_runs(a, b).attribution.set_index("step")
    assert list(s.index) == ["coordination", "network", "sliding", "kinematics", "residual"]
    np.testing.assert_allclose(s["share_b"], want[s.index], **EXACT)
    assert s["share_a"].isna().all() and s["strain_a"].isna().all()
    np.testing.assert_allclose(s["strain_b"], 0.01, **EXACT)


def test_cli_writes_the_csv_and_png(tiny_run, tmp_path, capsys):
    a, b = _copy(tiny_run, tmp_path, "a"), _copy(tiny_run, tmp_path, "b")
    assert main(["diff", str(a), str(b)]) == 0
    out = capsys.readouterr().out
    where = b / "compare" / "diff_vs_a"
    t = pd.read_csv(where / "diff.csv")
    assert list(t.columns) == list(DIFF_COLUMNS) and len(t) == 4 * len(compare.PATH_MEASURES)
    assert (where / "diff_scores.csv").is_file()
    assert (where / "diff.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (where / "diff.png").stat().st_size > 20_000
    assert "q_over_p" in out and "pass" in out and f"wrote {where / 'diff.csv'}" in out
    assert main(["diff", str(a), str(b), "--out", str(tmp_path / "d")]) == 0
    assert (tmp_path / "d" / "diff.csv").is_file() and (tmp_path / "d" / "diff.png").is_file()


def _error(capsys, *args) -> str:
    assert main(["diff", *map(str, args)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mpdem diff: ")
    return err


def test_errors(tiny_run, tmp_path, capsys):
    a = _copy(tiny_run, tmp_path, "a")
    assert "run directory does not exist" in _error(capsys, a, tmp_path / "nope")
    b = _copy(tiny_run, tmp_path, "b")
    (b / "compare" / "path.csv").unlink()
    assert "path.csv does not exist" in _error(capsys, a, b)
    c = _copy(tiny_run, tmp_path, "c")
    st = json.loads((c / "status.json").read_text())
    st["state"] = "interrupted"
    (c / "status.json").write_text(json.dumps(st))
    assert "the run is interrupted" in _error(capsys, c, a)
    far = _copy(tiny_run, tmp_path, "far")

    def away(t):
        t["eps22_boundary"] = t["eps22_boundary"] - 0.05
    _edit(far, "path.csv", away)
    assert "no common snapshot strain" in _error(capsys, a, far)
    assert not (far / "compare" / "diff_vs_a").exists()
