"""``mpdem ensemble``: K = 3 seeds of a tiny paired scenario (200 disks to
0.3 %); the ensemble's mean, sd and 95 % confidence columns recomputed here
from the seeds' own path.csv files; the t quantile against the published
table; the statistics of axial directions and the standard error of the mean
on planted values; the verdict words on planted seed scores; a resumed
ensemble redoes only the missing seed; a seed that fails, or whose worker
process dies, is reported in one line and the others are kept; bad input
gives one line and exit status 2."""

from __future__ import annotations

import json
import math
import os
import shutil

import numpy as np
import pandas as pd
import pytest
from scipy import stats

import compare
import dem
from compare import (PATH_MEASURES, ci95_half_width, ensemble_path, ensemble_scores,
                     load_scenario, run_scenario, seed_statistics, seed_verdict)
from compare.report import write_ensemble_report
from compare.workbench._cli import main as mpdem
from test_cli_interrupt import tiny_scenario
from dem_helpers import one_line

K = 3
ANGLES = ("theta_c", "theta_n")


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    d = tmp_path_factory.mktemp("scenario")
    f = tiny_scenario(d)  # 200 disks; here to 0.3 % in 3 snapshots after the first
    f.write_text(f.read_text().replace("axial_strain_max = 0.012", "axial_strain_max = 0.003"))
    return f


@pytest.fixture(scope="module")
def ens_dir(scenario, tmp_path_factory):
    out = tmp_path_factory.mktemp("ens") / "e"
    assert mpdem(["ensemble", str(scenario), "--seeds", str(K), "--jobs", "2", "--out", str(out),
                  "--quiet"]) == 0
    return out


def _seed_paths(out, seeds=range(K)):
    return {k: pd.read_csv(out / f"seed_{k}" / "compare" / "path.csv") for k in seeds}


def _mtimes(d):
    return {p: p.stat().st_mtime_ns for p in d.rglob("*") if p.is_file()}


def test_t_quantile_is_the_published_one():
    """t_{0.975, 2} = 4.303 and t_{0.975, 9} = 2.262 (Student's t tables,
    e.g. NIST/SEMATECH e-Handbook, Table 1.3.6.7.2); n < 2 has no interval."""
    assert round(float(ci95_half_width(1.0, 3)) * math.sqrt(3), 3) == 4.303
    assert round(float(ci95_half_width(2.0, 10)) * math.sqrt(10) / 2, 3) == 2.262
    assert np.isnan(ci95_half_width(1.0, 1))


def test_axial_directions_average_as_axes():
    """89°, −89° (= 91°) and 90.5° are three axes within 2° of the
    compression axis: the mean is 90.1667° (−89.8333° in (−90°, 90°]), the
    sd that of the deviations −1°, +1°, +0.5° (ddof 1), not of ±89°."""
    th = np.radians([[89.0, -89.0, 90.5, np.nan]])
    mean, sd, n = seed_statistics(th, axial=True)
    assert int(n[0]) == 3
    assert float(np.degrees(mean[0])) == pytest.approx(90.5 / 3 + 60.0 - 180.0, abs=1e-9)
    assert float(np.degrees(sd[0])) == pytest.approx(np.std([-1.0, 1.0, 0.5], ddof=1), rel=1e-9)


def test_standard_error_of_the_mean_is_the_spread_never_below_the_runs_own():
    """Three seeds of one snapshot: values 1, 2, 3 (s = 1, s/√3 = 0.5774)
    with per-run SEs 0.1 (within-run SE of the mean √(3·0.01)/3 = 0.0577):
    the spread wins; with per-run SEs 2 (√12/3 = 1.1547) the floor wins."""
    def path(v, se):
        return pd.DataFrame({"snapshot": [0], "eps22_boundary": [-0.001],
                             **{f"{m}_{c}": [v if c == "dem" else se if c == "dem_se" else 0.0]
                                for m in PATH_MEASURES
                                for c in ("dem", "dem_se", "model_kinematic", "model_test")}})
    for se, expected in ((0.1, 1 / math.sqrt(3)), (2.0, math.sqrt(12) / 3)):
        t = ensemble_path({k: path(float(k + 1), se) for k in range(3)})
        assert float(t["Z_dem_se"].iloc[0]) == pytest.approx(expected, rel=1e-12)
        assert float(t["Z_dem_mean"].iloc[0]) == pytest.approx(2.0, rel=1e-12)
        assert float(t["Z_dem_ci95"].iloc[0]) == pytest.approx(4.302652729749462 / math.sqrt(3),
                                                               rel=1e-9)


def test_ensemble_columns_recomputed_from_the_seeds(ens_dir):
    """Every DEM statistic and model curve of ensemble/path.csv, recomputed
    here with numpy/scipy from the three seeds' compare/path.csv."""
    seeds = _seed_paths(ens_dir)
    ens = pd.read_csv(ens_dir / "ensemble" / "path.csv")
    assert list(ens["snapshot"]) == [0, 1, 2, 3]
    stack = {c: np.stack([seeds[k][c].to_numpy(dtype=float) for k in range(K)], axis=1)
             for c in seeds[0].columns}
    np.testing.assert_allclose(ens["axial_strain"], -stack["eps22_boundary"].mean(axis=1),
                               rtol=1e-12)
    t = stats.t.ppf(0.975, K - 1)
    for m in PATH_MEASURES:
        v = stack[f"{m}_dem"]
        se = stack[f"{m}_dem_se"]
        ok = np.isfinite(v).all(axis=1)
        assert ok[1:].all(), m  # every seed has every measure after the first snapshot
        if m in ANGLES:  # axes near the compression axis, unwrapped into [0, π); the
            v = np.mod(v, np.pi)  # isotropic start has none (planted wraps: test above)
            ok &= np.all(np.abs(v - np.pi / 2) < np.pi / 4, axis=1)
            assert ok[1:].all(), m
        mean, sd = v[ok].mean(axis=1), v[ok].std(axis=1, ddof=1)
        got_mean = ens[f"{m}_dem_mean"].to_numpy()[ok]
        if m in ANGLES:
            got_mean = np.mod(got_mean, np.pi)
        np.testing.assert_allclose(got_mean, mean, rtol=1e-10, atol=1e-14, err_msg=m)
        np.testing.assert_allclose(ens[f"{m}_dem_sd"].to_numpy()[ok], sd, rtol=1e-9,
                                   atol=1e-15, err_msg=m)
        np.testing.assert_allclose(ens[f"{m}_dem_ci95"].to_numpy()[ok], t * sd / math.sqrt(K),
                                   rtol=1e-9, atol=1e-15, err_msg=m)
        assert (ens[f"{m}_dem_n"].to_numpy()[ok] == K).all()
        floor = np.sqrt((se[ok] ** 2).sum(axis=1)) / K
        np.testing.assert_allclose(ens[f"{m}_dem_se"].to_numpy()[ok],
                                   np.maximum(sd / math.sqrt(K), floor), rtol=1e-9, atol=1e-15)
        if m not in ANGLES:
            for c in ("model_kinematic", "model_test"):
                np.testing.assert_allclose(ens[f"{m}_{c}"], stack[f"{m}_{c}"].mean(axis=1),
                                           rtol=1e-10, atol=1e-15, err_msg=f"{m} {c}")


def test_the_seeds_differ_in_packing_and_share_one_model(ens_dir):
    """Each seed its own packing (the DEM's seed) and its own dem.seed; the
    model computed once (out/model) and copied into every seed's run."""
    packs = [dem.load_packing(ens_dir / f"seed_{k}" / "dem" / "packing.npz") for k in range(K)]
    assert not np.allclose(packs[0].positions, packs[1].positions)
    for k in range(K):
        d = ens_dir / f"seed_{k}"
        assert load_scenario(d / "scenario.toml").dem.seed == k
        assert json.loads((d / "status.json").read_text())["state"] == "completed"
        assert ((d / "model" / "result.json").read_bytes()
                == (ens_dir / "model" / "model" / "result.json").read_bytes())
        assert "model: copied" in (d / "run.log").read_text()
    info = json.loads((ens_dir / "ensemble" / "ensemble.json").read_text())
    assert info["completed"] == [0, 1, 2] and info["failed"] == {} and not info["model_per_seed"]


def test_scores_of_the_mean_and_the_seeds_that_pass(ens_dir):
    """ensemble/scores.csv: q/p against the model's own test, pre-peak,
    recomputed from ensemble/path.csv (z = |mean − model|/√(τ² + σ²), RMS up
    to the peak of the mean q/p), and seeds_passed counted from the seeds'
    own path_scores.csv."""
    ens = pd.read_csv(ens_dir / "ensemble" / "path.csv")
    sc = pd.read_csv(ens_dir / "ensemble" / "scores.csv")
    peak = int(np.nanargmax(ens["q_over_p_dem_mean"]))
    pre = ens["snapshot"] <= peak
    z = (np.abs(ens["q_over_p_dem_mean"] - ens["q_over_p_model_test"])
         / np.sqrt(0.05 ** 2 + ens["q_over_p_dem_se"] ** 2))[pre]
    row = sc[(sc["measure"] == "q_over_p") & (sc["model"] == "test") & (sc["part"] == "pre-peak")]
    assert float(row["rms_z"].iloc[0]) == pytest.approx(float(np.sqrt(np.mean(z ** 2))),
                                                        rel=1e-12)
    for _, r in sc.iterrows():
        own = [pd.read_csv(ens_dir / f"seed_{k}" / "compare" / "path_scores.csv")
               .set_index(["measure", "model", "part"]).loc[(r["measure"], r["model"], r["part"]),
                                                            "passed"] for k in range(K)]
        verdicts = [bool(p) for p in own if not pd.isna(p)]
        assert r["seeds_scored"] == len(verdicts) and r["seeds_passed"] == sum(verdicts)
    band = pd.read_csv(ens_dir / "ensemble" / "band.csv")
    assert list(band["seed"]) == ["0", "1", "2", "mean", "ci95", "n"]
    peaks = band["peak_q_over_p"].to_numpy(dtype=float)[:K]
    assert float(band["peak_q_over_p"].iloc[3]) == pytest.approx(peaks.mean(), rel=1e-12)
    assert float(band["peak_q_over_p"].iloc[4]) == pytest.approx(
        4.302652729749462 * peaks.std(ddof=1) / math.sqrt(K), rel=1e-9)
    page = (ens_dir / "ensemble" / "report.html").read_text()
    assert 'id="ensemble-scores"' in page and 'id="ensemble-band"' in page
    assert (ens_dir / "ensemble" / "path.png").read_bytes()[:4] == b"\x89PNG"


def test_verdict_words_on_planted_seed_scores(ens_dir, tmp_path):
    """Planted per-seed verdicts: all pass → "robust: passes in every seed",
    all fail → "robust: fails in every seed", mixed → "depends on the
    sample", one seed scored, none; in the report only the robust rows are
    coloured as a pass or a fail."""
    ens = pd.read_csv(ens_dir / "ensemble" / "path.csv")
    planted = {("q_over_p", True, True, True), ("Z", False, False, False),
               ("a_c", True, False, True), ("nu", True, None, None),
               ("fn_mean", None, None, None)}
    seeds = {}
    for k in range(K):
        rows = [{"measure": m, "model": "test", "part": "pre-peak", "passed": p[k]}
                for m, *p in planted]
        seeds[k] = pd.DataFrame(rows)
    t = ensemble_scores(ens, seeds).query("model == 'test' and part == 'pre-peak'")
    t = t.set_index("measure")
    expected = {"q_over_p": ("robust: passes in every seed", 3, 3),
                "Z": ("robust: fails in every seed", 0, 3),
                "a_c": ("depends on the sample", 2, 3), "nu": ("one seed scored", 1, 1),
                "fn_mean": ("not scored", 0, 0), "a_n": ("not scored", 0, 0)}
    for m, (word, passed, scored) in expected.items():
        assert (t.loc[m, "verdict"], t.loc[m, "seeds_passed"], t.loc[m, "seeds_scored"]) == (
            word, passed, scored), m
    assert t.loc["a_c", "pass_fraction"] == pytest.approx(2 / 3)
    page = write_ensemble_report(tmp_path / "r.html", name="planted", seeds=range(K), failed={},
                                 model_note="one model", ens_path=ens, scores=t.reset_index(),
                                 band=pd.read_csv(ens_dir / "ensemble" / "band.csv")).read_text()
    assert '<tr class="pass"><td>q_over_p</td>' in page
    assert '<tr class="fail"><td>Z</td>' in page
    assert '<tr class="na"><td>a_c</td>' in page
    assert seed_verdict(2, 2) == "robust: passes in every seed"


def test_the_mean_scores_fn_mean_only_where_each_seed_does(ens_dir):
    """fn_mean of the ensemble mean follows the seeds' rule (compare.score_path,
    forces_paired): the tiny scenario's f_initial is the paper's, so no seed
    scores it and neither does the mean; with the forces paired (f_initial
    calibrated, as in quick) the mean is scored like every other measure."""
    ens = pd.read_csv(ens_dir / "ensemble" / "path.csv")
    fn = "measure == 'fn_mean' and model == 'test' and part == 'pre-peak'"
    apart = ensemble_scores(ens, {}).query(fn).iloc[0]
    assert np.isnan(apart["rms_error"]) and apart["status"].startswith("not scored: the model's")
    paired = ensemble_scores(ens, {}, forces_paired=True).query(fn).iloc[0]
    q = "measure == 'q_over_p' and model == 'test' and part == 'pre-peak'"
    assert paired["status"] == "scored" and paired["n"] == ensemble_scores(ens, {}).query(q).iloc[0]["n"]
    assert np.isfinite(paired["rms_error"])


def test_resume_redoes_only_the_missing_seed(ens_dir, scenario, tmp_path, capsys):
    """A copy of the ensemble without seed_1: the rerun leaves seeds 0 and 2
    untouched (mtimes), redoes seed 1 (the same DEM history: deterministic
    for a seed) and rewrites the ensemble; a second rerun runs nothing."""
    out = tmp_path / "e"
    shutil.copytree(ens_dir, out)  # copy2: the mtimes are kept
    shutil.rmtree(out / "seed_1")
    kept = {k: _mtimes(out / f"seed_{k}") for k in (0, 2)}
    assert mpdem(["ensemble", str(scenario), "--seeds", str(K), "--jobs", "2", "--out", str(out),
                  "--quiet"]) == 0
    assert "1 to run" in capsys.readouterr().out
    for k in (0, 2):
        assert _mtimes(out / f"seed_{k}") == kept[k]
    assert json.loads((out / "seed_1" / "status.json").read_text())["state"] == "completed"
    pd.testing.assert_frame_equal(pd.read_csv(out / "seed_1" / "dem" / "history.csv"),
                                  pd.read_csv(ens_dir / "seed_1" / "dem" / "history.csv"),
                                  check_exact=False, rtol=1e-12)
    every = {k: _mtimes(out / f"seed_{k}") for k in range(K)}
    assert mpdem(["ensemble", str(scenario), "--seeds", str(K), "--out", str(out),
                  "--quiet"]) == 0
    assert "3 already completed, 0 to run" in capsys.readouterr().out
    assert {k: _mtimes(out / f"seed_{k}") for k in range(K)} == every


def _planted(monkeypatch, action):
    """dem.run_biaxial doing ``action`` for seed 1 (inherited by the forked workers)."""
    real = dem.run_biaxial

    def run(config, *args, **kw):
        if config.seed == 1:
            action()
        return real(config, *args, **kw)
    monkeypatch.setattr(dem, "run_biaxial", run)


def _fail():
    raise RuntimeError("planted failure")


def test_a_failing_seed_is_reported_and_the_others_kept(ens_dir, scenario, tmp_path, capsys,
                                                         monkeypatch):
    out = tmp_path / "e"
    shutil.copytree(ens_dir, out)
    shutil.rmtree(out / "seed_1")
    kept = {k: _mtimes(out / f"seed_{k}") for k in (0, 2)}
    _planted(monkeypatch, _fail)
    assert mpdem(["ensemble", str(scenario), "--seeds", str(K), "--out", str(out),
                  "--quiet"]) == 1
    err = capsys.readouterr().err
    assert one_line(err) == (f"seed 1: failed: RuntimeError: planted failure (kept in "
                              f"{out / 'seed_1'}; run again to resume)")
    assert {k: _mtimes(out / f"seed_{k}") for k in (0, 2)} == kept
    assert json.loads((out / "seed_1" / "status.json").read_text())["state"] == "failed"
    info = json.loads((out / "ensemble" / "ensemble.json").read_text())
    assert info["completed"] == [0, 2] and list(info["failed"]) == ["1"]
    ens = pd.read_csv(out / "ensemble" / "path.csv")
    assert (ens["q_over_p_dem_n"] == 2).all()
    q = np.stack([_seed_paths(out, (0, 2))[k]["q_over_p_dem"] for k in (0, 2)], axis=1)
    np.testing.assert_allclose(ens["q_over_p_dem_ci95"],
                               stats.t.ppf(0.975, 1) * q.std(axis=1, ddof=1) / math.sqrt(2),
                               rtol=1e-9)
    assert "planted failure" in (out / "ensemble" / "report.html").read_text()


def test_a_seed_whose_worker_dies_is_reported_and_the_other_completes(
        ens_dir, scenario, tmp_path, capsys, monkeypatch):
    """Seeds 1 and 2 in two workers; seed 1's worker dies (os._exit), which
    breaks the pool under seed 2 too: seed 2 is run again alone and
    completes, seed 1 is reported as a dead worker."""
    out = tmp_path / "e"
    shutil.copytree(ens_dir, out)
    for k in (1, 2):
        shutil.rmtree(out / f"seed_{k}")
    _planted(monkeypatch, lambda: os._exit(3))
    assert mpdem(["ensemble", str(scenario), "--seeds", str(K), "--jobs", "2", "--out", str(out),
                  "--quiet"]) == 1
    line = one_line(capsys.readouterr().err)
    assert line.startswith("seed 1: failed: WorkerDied: the worker process died")
    assert json.loads((out / "seed_2" / "status.json").read_text())["state"] == "completed"
    assert json.loads((out / "ensemble" / "ensemble.json").read_text())["completed"] == [0, 2]


def test_a_model_of_other_tables_is_not_copied(ens_dir, scenario, tmp_path):
    sc = load_scenario(scenario)
    other = compare.scenario_from_dict({**sc.tables, "model": {**sc.tables["model"], "mu": 0.2}},
                                       name="other")
    with pytest.raises(ValueError, match="other model tables"):
        run_scenario(other, tmp_path / "r", model_from=ens_dir / "model", progress=False)
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("argv, tail", [
    (["--seeds", "1"], "--seeds 1: expected an integer >= 2 (a spread needs two seeds)"),
    (["--seeds", "3", "--set", "dem.seed=4"], "--set dem.seed: the ensemble sets the seed "
                                              "itself (0 … 2); give --seeds instead"),
    (["--seeds", "3", "--set", "dem.mu=0.3,0.5"], "--set dem.mu=0.3,0.5: one value per key in "
                                                  "an ensemble (a grid of values is mpdem sweep)"),
    (["--seeds", "3", "--set", "dem.n_particles=many"],
     "[dem]: n_particles = 'many'; expected an integer"),
    (["--seeds", "3", "--set", "demm.mu=0.3"], "expected TABLE.KEY with TABLE one of"),
])
def test_bad_input_gives_one_line_and_exit_2(scenario, tmp_path, capsys, argv, tail):
    out = tmp_path / "e"
    assert mpdem(["ensemble", str(scenario), *argv, "--out", str(out)]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith("mpdem ensemble: ") and tail in line
    assert not out.exists()


def test_a_seed_directory_of_another_scenario_is_refused(scenario, tmp_path, capsys):
    out = tmp_path / "e"
    (out / "seed_0").mkdir(parents=True)
    (out / "seed_0" / "scenario.toml").write_text(
        scenario.read_text().replace("mu = 0.5", "mu = 0.3"))
    assert mpdem(["ensemble", str(scenario), "--seeds", "2", "--out", str(out)]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"mpdem ensemble: {out / 'seed_0'}: a run of another scenario than tiny[dem.seed=0] "
        "(its scenario.toml differs); use another --out, or remove it")
    assert sorted(p.name for p in out.rglob("*")) == ["scenario.toml", "seed_0"]


def test_ctrl_c_says_what_is_kept_and_how_to_resume(scenario, tmp_path, capsys, monkeypatch):
    def interrupt(*_a, **_k):
        raise KeyboardInterrupt
    monkeypatch.setattr(compare.workbench._cli, "ensemble", interrupt)
    out = tmp_path / "e"
    assert mpdem(["ensemble", str(scenario), "--seeds", "3", "--out", str(out)]) == 130
    assert one_line(capsys.readouterr().err) == (
        f"mpdem ensemble: interrupted by SIGINT; the completed seeds are kept in {out}/seed_<k>/, "
        "the others resume from their last snapshot: run the same command again")
