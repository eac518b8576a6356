"""The pooling over seeds of the study scripts on planted sweep
directories.  size_study (scripts/size_study.py): the band table per N is
the seeds' planted values, their mean and the 95 % half-width
t_{0.975, n−1} s/√n; a variant that did not complete is left out; two
variants with the same N and seed are refused (exit 2 from the command
line).  loading_rate_study (scripts/loading_rate_study.py ``summary``, run
as a user would): the seed means, spreads and differences against the
slowest rate are those of the planted per-seed paths, and the verdict is
the planted one (tests/test_scripts.py runs both scripts' small
configurations on real runs)."""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("size_study", REPO / "scripts" / "size_study.py")
size_study = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(size_study)


def _sweep(out: Path, rows: list[tuple]) -> Path:
    """A sweep directory: (N, seed, status, band angle, thickness) per variant."""
    table = []
    for k, (n, seed, status, angle, thick) in enumerate(rows):
        table.append({"variant": k, "status": status, "dem.n_particles": n, "dem.seed": seed})
        if status == "ok":
            d = out / f"{k:03d}" / "compare"
            d.mkdir(parents=True)
            (d / "band.json").write_text(json.dumps({
                "band": {"beta_deg": angle, "angle_to_x1_deg": angle, "thickness_d": thick,
                         "thickness_erf_d": thick + 1.0},
                "onset": {"eps_from": 0.08}, "peak_q_over_p": 0.6, "peak_axial_strain": 0.09}))
    out.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(table).to_csv(out / "sweep.csv", index=False)
    return out


def test_bands_pooled_by_size_with_their_interval(tmp_path):
    a = _sweep(tmp_path / "a", [(2000, 0, "ok", 40.0, 5.0), (2000, 1, "ok", 50.0, 7.0),
                                (4000, 0, "failed: planted", 0.0, 0.0)])
    b = _sweep(tmp_path / "b", [(8000, 0, "ok", 44.0, 8.0), (8000, 1, "ok", 46.0, 8.0),
                                (8000, 2, "ok", 48.0, 11.0)])
    t = size_study.band_by_size([a, b])
    assert sorted(t["n_particles"].unique()) == [2000, 8000]  # the failed 4000 is left out
    big = t[t["n_particles"] == 8000].set_index("seed")
    assert float(big.loc["mean", "angle_to_x1_deg"]) == pytest.approx(46.0, rel=1e-12)
    # s = 2 (44, 46, 48); t_{0.975, 2} = 4.303 (Student's t table)
    assert float(big.loc["ci95", "angle_to_x1_deg"]) == pytest.approx(4.3027 * 2 / math.sqrt(3),
                                                                      rel=1e-4)
    assert float(big.loc["mean", "thickness_erf_d"]) == pytest.approx(10.0, rel=1e-12)
    small = t[t["n_particles"] == 2000].set_index("seed")
    assert float(small.loc["n", "thickness_d"]) == 2.0
    size_study.figure(t, tmp_path / "size_band.png")
    assert (tmp_path / "size_band.png").read_bytes()[:4] == b"\x89PNG"


def _script(name: str, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    """``python scripts/<name>.py args`` in ``cwd``, as a user would run it."""
    env = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, str(REPO / "scripts" / f"{name}.py"), *args], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=300)


def test_two_variants_of_one_size_and_seed_are_refused(tmp_path):
    a = _sweep(tmp_path / "a", [(2000, 0, "ok", 40.0, 5.0), (2000, 0, "ok", 50.0, 7.0)])
    with pytest.raises(ValueError, match="a second variant with N = 2000 and seed 0"):
        size_study.band_by_size([a])
    r = _script("size_study", tmp_path, "a", "--out", "out")
    assert r.returncode == 2 and not (tmp_path / "out").exists()
    assert r.stderr.strip().splitlines() == [
        "size_study: a/001: a second variant with N = 2000 and seed 0 (the sweeps must differ "
        "only in N and the seed)"]


def test_size_study_from_the_command_line(tmp_path):
    _sweep(tmp_path / "a", [(2000, 0, "ok", 40.0, 5.0), (2000, 1, "failed: planted", 0.0, 0.0),
                            (2000, 2, "ok", 44.0, 6.0), (2000, 3, "ok", 51.0, 9.5)])
    r = _script("size_study", tmp_path, "a", "--out", "out")
    assert r.returncode == 0, r.stderr
    assert r.stderr.strip().splitlines() == ["a/001: failed: planted, left out"]
    t = pd.read_csv(tmp_path / "out" / "size_band.csv").set_index("seed")
    assert list(t.index) == ["0", "2", "3", "mean", "ci95", "n"]
    thick = np.array([5.0, 6.0, 9.5])   # planted; scipy's t quantile, not a table's
    assert t.loc["mean", "thickness_d"] == pytest.approx(thick.mean(), rel=1e-12)
    assert t.loc["ci95", "thickness_d"] == pytest.approx(
        stats.t.ppf(0.975, 2) * thick.std(ddof=1) / math.sqrt(3), rel=1e-12)
    assert "2000" in r.stdout and (tmp_path / "out" / "size_band.png").read_bytes()[:4] == b"\x89PNG"


#: the planted loading-rate sweep: snapshots, the seeds' spread s (each seed ±s about
#: the rate's mean: sd = s√2 with ddof 1, and so the pooled sd of two rates), the path
#: measures of loading_rate_study with their planted base curve
K, S = 5, 0.01
BASE = {"q_over_p": [0.1, 0.3, 0.5, 0.4, 0.35], "Z": [4.2, 4.0, 3.8, 3.7, 3.6],
        "sliding_fraction": [0.0, 0.1, 0.2, 0.25, 0.3], "a_c": [0.0, 0.05, 0.1, 0.12, 0.13],
        "a_n": [0.0, 0.2, 0.3, 0.32, 0.33], "nu_true": [0.15, 0.149, 0.15, 0.152, 0.155],
        "eps_vol": [0.0, -0.001, -0.0005, 0.001, 0.003]}
#: the planted differences from the slowest rate: within the spread (|Δ| < s√2) except
#: Z after the peak (snapshot 2) at I = 1e-3
OFFSET = {3e-4: dict.fromkeys(BASE, 0.5 * S), 1e-3: dict.fromkeys(BASE, -0.8 * S), 1e-4: {}}
ZPOST = 3 * S


def _rate_sweep(out: Path) -> None:
    """Six variants (three rates × two seeds) of path.csv, history.csv and band.json."""
    table = []
    for k, (rate, seed) in enumerate((r, s) for r in OFFSET for s in (0, 1)):
        sign = 1.0 if seed == 0 else -1.0
        col = {m: np.array(v) + OFFSET[rate].get(m, 0.0) + sign * S for m, v in BASE.items()}
        if rate == 1e-3:
            col["Z"][3:] += ZPOST
        d = out / f"{k:03d}"
        (d / "compare").mkdir(parents=True)
        (d / "dem").mkdir()
        eps22 = -0.001 * np.arange(K)
        pd.DataFrame({"snapshot": range(K), "eps22_boundary": eps22,
                      **{f"{m}_dem": v for m, v in col.items() if m != "eps_vol"}}).to_csv(
            d / "compare" / "path.csv", index=False)
        pd.DataFrame({"eps11": col["eps_vol"] - eps22, "eps22": eps22}).to_csv(
            d / "dem" / "history.csv", index=False)
        (d / "compare" / "band.json").write_text(json.dumps({
            "band": {"beta_deg": 40.0 + sign, "angle_to_x1_deg": 40.0 + sign,
                     "thickness_d": 6.0 + sign, "thickness_erf_d": 5.0},
            "onset": {"eps_from": 0.002}, "peak_q_over_p": 0.5 + sign * S,
            "peak_axial_strain": 0.002}))
        table.append({"variant": k, "status": "ok", "dem.seed": seed, "dem.inertial_number": rate})
    pd.DataFrame(table).to_csv(out / "sweep.csv", index=False)


def test_loading_rate_summary_of_planted_seeds(tmp_path):
    _rate_sweep(tmp_path / "sweep")
    r = _script("loading_rate_study", tmp_path, "summary", "sweep", "--out", "out")
    assert r.returncode == 0, r.stderr
    # 3e-4: every measure within the spread; 1e-3: Z after the peak is not
    assert r.stdout.strip().endswith("reference I = 0.0001; every measure within the spread at: "
                                     "I = 0.0003")
    path = pd.read_csv(tmp_path / "out" / "rate_path.csv")
    assert len(path) == 3 * len(BASE) * K
    # the seed means and spreads: a recomputation from the planted per-seed files
    seeds = {(rate, s): tmp_path / "sweep" / f"{k:03d}"
             for k, (rate, s) in enumerate((r, s) for r in OFFSET for s in (0, 1))}
    for m in BASE:
        def values(rate):
            cols = []
            for s in (0, 1):
                if m == "eps_vol":
                    h = pd.read_csv(seeds[rate, s] / "dem" / "history.csv")
                    cols.append(h["eps11"] + h["eps22"])
                else:
                    cols.append(pd.read_csv(seeds[rate, s] / "compare" / "path.csv")[f"{m}_dem"])
            return pd.concat(cols, axis=1)
        ref = values(1e-4)
        for rate in OFFSET:
            got = path[(path["rate"] == rate) & (path["measure"] == m)].sort_values("snapshot")
            v = values(rate)
            np.testing.assert_allclose(got["mean"], v.mean(axis=1), rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(got["sd"], v.std(axis=1, ddof=1), rtol=1e-9)
            np.testing.assert_allclose(got["sd"], S * math.sqrt(2), rtol=1e-9)   # planted
            np.testing.assert_allclose(got["delta"], v.mean(axis=1) - ref.mean(axis=1),
                                       rtol=1e-9, atol=1e-15)
            assert (got["n"] == 2).all()
    verdict = pd.read_csv(tmp_path / "out" / "rate_verdict.csv").set_index(
        ["rate", "measure", "part"]).sort_index()
    # the peak of the slowest rate's mean q/p is snapshot 2: pre-peak 0–2, post-peak 3–4
    z = verdict.loc[(1e-3, "Z")]
    assert z.loc["pre-peak", "n_snapshots"] == 3 and z.loc["post-peak", "n_snapshots"] == 2
    assert z.loc["post-peak", "rms_delta"] == pytest.approx(abs(-0.8 * S + ZPOST), rel=1e-9)
    assert z.loc["post-peak", "rms_spread"] == pytest.approx(S * math.sqrt(2), rel=1e-9)
    assert not z.loc["post-peak", "within"] and z.loc["pre-peak", "within"]
    others = verdict.drop(index=[(1e-3, "Z", "post-peak")])
    assert others["within"].all()
    # the band scalars: one value per seed, pooled sd √(½(s_I² + s_ref²))
    band = verdict.loc[(3e-4, "thickness_d", "band")]
    assert band["rms_delta"] == 0.0 and band["rms_spread"] == pytest.approx(math.sqrt(2), rel=1e-12)
    assert (tmp_path / "out" / "loading_rate.png").read_bytes()[:4] == b"\x89PNG"


def test_loading_rate_summary_of_one_rate_is_refused(tmp_path):
    _rate_sweep(tmp_path / "sweep")
    table = pd.read_csv(tmp_path / "sweep" / "sweep.csv")
    table[table["dem.inertial_number"] == 1e-4].to_csv(tmp_path / "sweep" / "sweep.csv", index=False)
    r = _script("loading_rate_study", tmp_path, "summary", "sweep", "--out", "out")
    assert r.returncode == 2 and r.stderr.strip().splitlines() == [
        "loading_rate_study.py summary: sweep: completed variants at [0.0001] only; the summary "
        "compares two inertial numbers or more"]


def test_corrected_model_force_table_is_the_first_snapshots_quantiles(small_run_dir):
    # scripts/corrected_model.py's +table distribution: the quantiles of f_n/<f_n> of the
    # interior contacts of the first biaxial snapshot, at u = i/32 (planted: the ends are
    # the smallest and largest contact, the middle knot the median), a valid model table
    import numpy as np

    import compare
    import continuum
    import dem

    spec = importlib.util.spec_from_file_location("corrected_model",
                                                  REPO / "scripts" / "corrected_model.py")
    corrected = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(corrected)
    snap = dem.load_run(small_run_dir / "dem").snapshot(0)
    fn = compare.dem_sample(snap, exclude=2.0).fn
    x = fn / fn.mean()
    table = corrected.force_table(snap)
    assert len(table) == corrected.TABLE_KNOTS == 33
    assert table[0] == x.min() and table[-1] == x.max()
    assert abs(table[16] - np.median(x)) <= 1e-14 * abs(np.median(x))
    p = continuum.paper_params(force_distribution="table", force_table=table)
    lv, w = continuum.force_levels(p)
    assert abs(w @ lv - 1) < 1e-14 and lv[0] > x.min() and lv[-1] < x.max()
