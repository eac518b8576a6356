"""The scripts of scripts/ run as a user would (a subprocess in an empty
directory, each with its small configuration) and print or write numbers
checked here against expectations derived independently of the code they
call: a closed form, a limit case, a published value, or a recomputation
from the files the script or the run wrote, by another route
(docs/architecture.md "scripts/ and how they are tested").

The DEM-running scripts and those that read their runs share one module
fixture (:func:`made`): three chains of commands run side by side, the
loading-rate sweep (two 200-disk like-for-like runs to 0.3 % at I = 1e-3
and 3e-4, the first the ``mpdem run`` directory that corrected_model,
check_attribution, dem_band_figure and report_screenshot read), the
like-for-like study of one case, and spring_vs_rigid with
rigid_reference_ulp.  size_study's and loading_rate_study's pooling over
seeds are tested on planted sweeps in tests/test_study_scripts.py."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import compare
import continuum
import dem
from compare.workbench import scenario_keys

REPO = Path(__file__).resolve().parents[1]
#: every script of scripts/, each tested here or in tests/test_study_scripts.py
SCRIPTS = ("check_attribution", "corrected_model", "dem_band_figure", "jamming_fit",
           "like_for_like_study", "loading_rate_study", "report_screenshot",
           "outputs_unchanged_ulp", "rigid_reference_ulp", "scenario_keys", "size_study",
           "spring_vs_rigid")
#: the small configurations' run: 200 disks to 0.3 % in 3 snapshots after the first
SMALL_STRAIN, SMALL_SNAPSHOTS = 0.003, 4
KN, P_MODEL = 4.0e7, 8.65e5   # N/m: the like-for-like springs and confining stress


def _script(script: str, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    """``python scripts/<script>.py args`` in ``cwd`` (made if missing)."""
    cwd.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, str(REPO / "scripts" / f"{script}.py"), *args],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=900)


def _run(script: str, cwd: Path, *args: str) -> str:
    """:func:`_script`'s stdout, exit 0 asserted."""
    r = _script(script, cwd, *args)
    assert r.returncode == 0, f"{script} {args}: {r.stderr}"
    return r.stdout


def _num(pattern: str, text: str) -> list[float]:
    m = re.search(pattern, text, flags=re.M)
    assert m, (pattern, text)
    return [float(g) for g in m.groups()]


def _n_of_nu(nu):
    """(2.16): N(ν) = [36 − 4π√3 − π²/(1 − ν)]/(6 − π√3)."""
    return (36 - 4 * math.pi * math.sqrt(3) - math.pi ** 2 / (1 - nu)) / (6 - math.pi * math.sqrt(3))


def _q_over_p(s11, s22):
    return (s11 - s22) / (-s11 - s22)


def _assert_reached(history: pd.DataFrame, strain_max: float, n_outputs: int) -> None:
    """The DEM's loading ends after ``n_outputs`` outputs of one whole number
    of steps each (the nearest to output_every), so its −ε22 is
    ``strain_max`` within n_outputs half steps, end/(2 · steps per output)."""
    steps = np.diff(history["step"].to_numpy())
    assert len(history) == n_outputs + 1 and (steps == steps[0]).all()
    end = -float(history["eps22"].iloc[-1])
    assert abs(end - strain_max) <= end / (2 * steps[0]) * (1 + 1e-9)


CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")
                 if shutil.which(n)), None)


def _chain(steps) -> dict:
    """Run ``steps`` [(name, directory, script, args)] in order, stopping at
    the first that fails (the later ones read what it writes); {name:
    (directory, subprocess.CompletedProcess)}."""
    done = {}
    for name, cwd, script, args in steps:
        done[name] = (cwd, _script(script, cwd, *args))
        if done[name][1].returncode:
            break
    return done


@pytest.fixture(scope="module")
def made(tmp_path_factory, small_run_dir) -> dict:
    """{name: (its directory, its subprocess.CompletedProcess)} of the
    commands of the DEM-running scripts and of those that read their runs,
    in three chains run side by side, each command in an empty directory
    (or in its producer's).  The rate chain: the loading-rate sweep (like-
    for-like, 200 disks to 0.3 % at I = 1e-3 and 3e-4), its summary, then
    the analyses of its variant 000 (``run_dir``); the study chain: the
    like-for-like study of mu0.5_k46; the spring chain: spring_vs_rigid's
    spring run and figure beside ``small_run_dir`` (200 rigid disks to
    0.4 %), and rigid_reference_ulp."""
    root = tmp_path_factory.mktemp("scripts")
    run = root / "rate" / "sweep" / "000"
    rate = [("rate", root / "rate", "loading_rate_study",
             ["run", "sweep", "--small", "--rates", "1e-3,3e-4", "--seeds", "0", "--jobs", "1"]),
            ("rate_summary", root / "rate", "loading_rate_study",
             ["summary", "sweep", "--out", "summary"]),
            ("corrected", root / "corrected", "corrected_model", [str(run), "--out", "c"]),
            ("check", root / "check", "check_attribution", [str(run)]),
            ("band", root / "band", "dem_band_figure",
             [str(run / "dem"), "--window", "0.001", "--json", "band.json", "--out", "band.png"])]
    if CHROMIUM:
        rate.append(("shot", root / "shot", "report_screenshot",
                     [str(run / "compare" / "report.html"), "--out", "shot.png", "--height", "600"]))
    study = [(f"study_{cmd}", root / "study", "like_for_like_study", [cmd, "out", "mu0.5_k46", *small])
             for cmd, small in (("run", ["--small"]), ("model", ["--small"]), ("figures", []),
                                ("summary", []))]
    spring = [("spring", root / "spring", "spring_vs_rigid", ["run", "spring", "--small"]),
              ("spring_figure", root / "spring_figure", "spring_vs_rigid",
               ["figure", str(root / "spring" / "spring"), str(small_run_dir / "dem"), "f.png",
                "f.json"]),
              ("ulp", root / "ulp", "rigid_reference_ulp", [])]
    with ThreadPoolExecutor(max_workers=3) as pool:
        done = {}
        for chain in pool.map(_chain, (rate, study, spring)):
            done.update(chain)
    return done


def _made(made: dict, *names: str) -> tuple[Path, list[str]]:
    """The directory of the first of ``names`` and the stdout of each, each
    asserted to have run and exited 0."""
    outs = []
    for name in names:
        if name not in made:
            pytest.fail(f"{name}: not run, an earlier command of its chain failed")
        cwd, r = made[name]
        assert r.returncode == 0, f"{name} {r.args[2:]}: {r.stderr}"
        outs.append(r.stdout)
    return made[names[0]][0], outs


@pytest.fixture(scope="module")
def run_dir(made) -> Path:
    """The sweep's variant 000: a completed ``mpdem run`` directory (like-for-like,
    200 disks to 0.3 %, I = 1e-3, calibrated)."""
    return _made(made, "rate")[0] / "sweep" / "000"


def test_every_script_is_tested_and_says_how_it_runs_small():
    assert sorted(p.stem for p in (REPO / "scripts").glob("*.py")) == sorted(SCRIPTS)
    for name in SCRIPTS:
        doc = (REPO / "scripts" / f"{name}.py").read_text().split('"""')[1]
        assert f"python scripts/{name}.py" in doc, name
        assert "tests/test_scripts.py" in doc or "tests/test_study_scripts.py" in doc, name


def test_loading_rate_study_small(made):
    cwd, (run_out, summary_out) = _made(made, "rate", "rate_summary")
    sweep = cwd / "sweep"
    variants = pd.read_csv(sweep / "sweep.csv").drop_duplicates("variant").set_index("variant")
    assert [(r["dem.inertial_number"], r["status"], r["dem.n_particles"])
            for _, r in variants.iterrows()] == [(1e-3, "ok", 200), (3e-4, "ok", 200)]
    runs = {float(r["dem.inertial_number"]): sweep / f"{int(v):03d}" for v, r in variants.iterrows()}
    for d in runs.values():
        _assert_reached(pd.read_csv(d / "dem" / "history.csv"), SMALL_STRAIN, 3)

    def column(rate, m):  # the run's own files: path.csv, and ε_vol = ε11 + ε22 of its history
        if m == "eps_vol":
            h = pd.read_csv(runs[rate] / "dem" / "history.csv")
            return (h["eps11"] + h["eps22"]).to_numpy()
        return pd.read_csv(runs[rate] / "compare" / "path.csv")[f"{m}_dem"].to_numpy()

    measures = ("q_over_p", "Z", "sliding_fraction", "a_c", "a_n", "nu_true", "eps_vol")
    rp = pd.read_csv(cwd / "summary" / "rate_path.csv")
    assert len(rp) == 2 * len(measures) * SMALL_SNAPSHOTS
    verdict = pd.read_csv(cwd / "summary" / "rate_verdict.csv").set_index(["measure", "part"])
    peak = int(np.nanargmax(column(3e-4, "q_over_p")))   # of the slowest rate, the reference
    for m in measures:
        delta = column(1e-3, m) - column(3e-4, m)
        for rate, d in ((1e-3, delta), (3e-4, 0.0 * delta)):   # the reference against itself: 0
            got = rp[(rp["rate"] == rate) & (rp["measure"] == m)].sort_values("snapshot")
            # one seed per rate: the mean is the run's value, no spread
            np.testing.assert_allclose(got["mean"], column(rate, m), rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(got["delta"], d, rtol=1e-12, atol=1e-15)
            assert got["sd"].isna().all() and (got["n"] == 1).all()
        pre = verdict.loc[(m, "pre-peak")]
        assert pre["rms_delta"] == pytest.approx(np.sqrt(np.mean(delta[:peak + 1] ** 2)), rel=1e-12)
    assert verdict["within"].isna().all()
    assert summary_out.strip().endswith("reference I = 0.0003; every measure within the spread "
                                        "at: no faster rate")
    # the band table's peak: the largest q/p of each run's path (the snapshot instants)
    band = pd.read_csv(cwd / "summary" / "rate_band.csv")
    for rate in runs:
        row = band[(band["rate"] == rate) & (band["seed"] == "0")]
        assert float(row["peak_q_over_p"].iloc[0]) == pytest.approx(
            np.nanmax(column(rate, "q_over_p")), rel=1e-12)
    assert (cwd / "summary" / "loading_rate.png").read_bytes()[:4] == b"\x89PNG"


def test_like_for_like_study_small(made):
    cwd, (run_out, model_out, figures_out, summary_out) = _made(
        made, "study_run", "study_model", "study_figures", "study_summary")
    case = cwd / "out" / "mu0.5_k46"
    cfg = json.loads((case / "dem" / "config.json").read_text())
    assert (cfg["n_particles"], cfg["axial_strain_max"]) == (200, SMALL_STRAIN)
    assert re.fullmatch(r"mu0.5_k46: \d+ s, status completed\n", run_out)
    assert model_out.startswith("mu0.5_k46: model side")
    # N(ν) of (2.16) is one scalar factor of (2.13)–(2.14): the model with ν0 set so
    # that N(ν0) = Z moves no ratio on the DEM's kinematics
    (dq,) = _num(r"calibrated vs nu0_from_Z on the DEM's kinematics: (\S+)", summary_out)
    assert dq < 1e-12
    s = pd.read_csv(cwd / "out" / "summary.csv").set_index("case").loc["mu0.5_k46"]
    assert s["N_of_nu0"] == pytest.approx(_n_of_nu(s["nu0"]), rel=1e-12)
    # brentq's root: to xtol 2e-12 in ν, |dN/dν| ≈ 25 there
    assert _n_of_nu(s["nu0_from_Z"]) == pytest.approx(s["Z"], abs=1e-9)
    _assert_reached(pd.read_csv(case / "dem" / "history.csv"), SMALL_STRAIN, 3)
    path = pd.read_csv(case / "compare" / "path.csv")
    assert s["peak_q_over_p"] == pytest.approx(path["q_over_p_dem"].max(), rel=1e-12)
    assert s["start_q_over_p"] == pytest.approx(path["q_over_p_dem"].iloc[0], rel=1e-12)
    assert s["strain_reached"] == pytest.approx(-path["eps22_boundary"].iloc[-1], rel=1e-12)
    # the kinematic test is the comparison's (kinematics.json), and its slope into the peak
    # that of the contact kinematics of the run's snapshots peak − 1 → peak
    # (the band's only when the band analysis has strain after the peak, band.json)
    kin = json.loads((case / "compare" / "kinematics.json").read_text())["tests"]
    assert kin[0]["label"].startswith("DEM peak") and kin[1]["label"].startswith("band")
    band = json.loads((case / "compare" / "band.json").read_text())["band"]
    for k in ("affinity_n", "affinity_t"):
        assert s[f"{k}_peak"] == pytest.approx(kin[0][k], rel=1e-12), k
        if band["k1"] > band["k0"]:
            assert s[f"{k}_band"] == pytest.approx(kin[1][k], rel=1e-12), k
        else:
            assert math.isnan(s[f"{k}_band"]), k
    run = dem.load_run(case / "dem")
    k1 = max(int(np.nanargmax(path["q_over_p_dem"])), 1)
    direct = compare.contact_kinematics(run.snapshot(k1 - 1), run.snapshot(k1))
    assert (kin[0]["k0"], kin[0]["k1"]) == (k1 - 1, k1)
    assert s["affinity_t_peak"] == pytest.approx(direct.affinity_t, rel=1e-12)
    assert s["affinity_n_peak"] == pytest.approx(direct.affinity_n, rel=1e-12)
    for name in ("stress", "affinity", "path_mu0.5_k46", "directions", "attribution"):
        png = cwd / "docs" / "figures" / f"findings_{name}.png"
        assert str(png.relative_to(cwd)) in figures_out and png.read_bytes()[:4] == b"\x89PNG"


def test_spring_vs_rigid_small(made):
    _made(made, "spring")
    cwd, _ = _made(made, "spring_figure")
    s, r = json.loads((cwd / "f.json").read_text())
    assert (s["contact_law"], r["contact_law"]) == ("spring", "rigid")
    assert s["stiffness"]["kn_over_p"] == pytest.approx(KN / P_MODEL, rel=1e-12)   # kn/p = 46
    for summary, strain_max in ((s, SMALL_STRAIN), (r, 0.004)):
        h = pd.read_csv(Path(summary["path"]) / "history.csv")
        _assert_reached(h, strain_max, round(strain_max / 0.001))
        assert summary["axial_strain_at_end"] == pytest.approx(-h["eps22"].iloc[-1], rel=1e-12)
        assert summary["q_over_p_at_end"] == pytest.approx(
            _q_over_p(h["sigma11"].iloc[-1], h["sigma22"].iloc[-1]), rel=1e-9)
        assert summary["status"] == "completed"
    assert (cwd / "f.png").read_bytes()[:4] == b"\x89PNG"


def test_corrected_model(made, run_dir):
    cwd, (out,) = _made(made, "corrected")
    assert "wrote c/corrected_scores.csv" in out
    scores = pd.read_csv(cwd / "c" / "corrected_scores.csv")
    # the paper variant is the run's own model, calibrated and scored as mpdem run did
    own = pd.read_csv(run_dir / "compare" / "path_scores.csv").set_index(
        ["measure", "model", "part"])
    paper = scores[scores["variant"] == "paper"]
    assert len(paper) == 5 * 2 and (paper["ratio"] == 1.0).all()
    for r in paper.itertuples():
        assert r.rms_error == pytest.approx(own.loc[(r.measure, r.model, "pre-peak"), "rms_error"],
                                            rel=1e-12), (r.measure, r.model)
    bif = pd.read_csv(cwd / "c" / "corrected_bifurcation.csv").set_index("variant")
    cal = pd.read_csv(run_dir / "compare" / "calibration.csv").set_index("parameter")
    assert np.allclose(bif["nu0"], cal.loc["nu0", "value"], rtol=1e-12, atol=0)
    # +alpha: the affinities of the first increment, the ladder's α at snapshot 1
    lad = pd.read_csv(run_dir / "compare" / "attribution.csv").groupby("snapshot").first()
    for v in ("+alpha", "+both"):
        assert bif.loc[v, "alpha_n"] == pytest.approx(lad.loc[1, "alpha_n"], rel=1e-12)
        assert bif.loc[v, "alpha_t"] == pytest.approx(lad.loc[1, "alpha_t"], rel=1e-12)
    assert (bif.loc["paper", "alpha_n"], bif.loc["paper", "alpha_t"]) == (1.0, 1.0)
    # the coordination law of each variant (scripts/corrected_model.py VARIANTS)
    assert list(bif["coordination"]) == ["paper", "paper", "jamming", "jamming", "paper",
                                         "paper", "jamming", "jamming"]
    path = pd.read_csv(run_dir / "compare" / "path.csv")
    k = int(path["q_over_p_dem"].idxmax())
    assert bif.loc["paper", "dem_peak_q_over_p"] == pytest.approx(path["q_over_p_dem"][k], rel=1e-12)
    assert bif.loc["paper", "dem_eps_vol_at_peak"] == pytest.approx(
        path["eps11_boundary"][k] + path["eps22_boundary"][k], rel=1e-12)
    assert (cwd / "c" / "corrected_model.png").read_bytes()[:4] == b"\x89PNG"


def test_check_attribution(made, run_dir):
    _, (out,) = _made(made, "check")
    # N(ν) is one scalar factor of (2.13)–(2.14): the coordination step moves no ratio
    for m in ("q_over_p", "a_n", "a_t", "sliding_fraction"):
        (d,) = _num(rf"^  {m} +(\S+)  \(\d+ snapshots\)", out)
        assert d < 1e-12, m
    # the path's DEM q/p is the snapshot's own interior Love–Weber q/p
    (dq,) = _num(r"Love–Weber q/p: max \|Δ\| = (\S+),", out)
    assert dq < 1e-12
    lad = pd.read_csv(run_dir / "compare" / "attribution.csv")
    p = lad.pivot(index="snapshot", columns="step", values="p")
    ratio = (p["coordination"] / p["model"]).dropna()
    lo, hi = _num(r"p scaled by +(\S+) … (\S+)", out)
    assert (lo, hi) == (round(ratio.min(), 4), round(ratio.max(), 4))
    rows = {" ".join(line.split()[:-5]): [float(x) for x in line.split()[-5:]]
            for line in out.splitlines()[7:]}
    alpha = lad.groupby("snapshot")[["alpha_n", "alpha_t"]].first()
    q = pd.read_csv(run_dir / "compare" / "path.csv")["q_over_p_dem"]
    for i, k in enumerate(int(x) for x in rows["snapshot"]):
        assert rows["alpha_n"][i] == round(alpha.loc[k, "alpha_n"], 4)
        assert rows["alpha_t"][i] == round(alpha.loc[k, "alpha_t"], 4)
        assert rows["q/p dem"][i] == round(q[k], 4)


def test_dem_band_figure(made, run_dir):
    cwd, (out,) = _made(made, "band")
    windows = re.findall(r"^-eps22 +(\S+) -> +(\S+) %", out, flags=re.M)
    # 0.3 % in windows of 0.1 %: three, tiling the loading
    assert [(float(a), float(b)) for a, b in windows] == [(0.0, 0.1), (0.1, 0.2), (0.2, 0.3)]
    band = json.loads((cwd / "band.json").read_text())
    assert len(band["windows"]) == 3
    path = pd.read_csv(run_dir / "compare" / "path.csv")
    k = int(path["q_over_p_dem"].idxmax())   # the peak at the snapshot instants
    assert band["peak_q_over_p"] == pytest.approx(path["q_over_p_dem"][k], rel=1e-12)
    q, strain = _num(r"^peak q/p (\S+) at -eps22 (\S+)$", out)
    assert q == round(path["q_over_p_dem"][k], 4)
    assert strain == pytest.approx(-path["eps22_boundary"][k], rel=1e-12)
    assert (cwd / "band.png").read_bytes()[:4] == b"\x89PNG"


def _png_size(data: bytes) -> tuple[int, int]:
    """Width and height of a PNG: its IHDR chunk, bytes 16–24 (big-endian)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium on PATH (.ci/run installs Debian's "
                    "chromium)")
def test_report_screenshot(made):
    cwd, (out,) = _made(made, "shot")
    assert out.strip() == f"{len(compare.REPORT_FIGURES)} figures decoded, 0 errors; wrote shot.png"
    assert _png_size((cwd / "shot.png").read_bytes()) == (1200, 600)   # the clip asked for


def test_rigid_reference_ulp(made):
    from test_dem_rigid_reference import RTOL_SCALE
    _, (out,) = _made(made, "ulp")
    rows = {" ".join(line.split()[:-2]): (float(line.split()[-2]), float(line.split()[-1]))
            for line in out.splitlines()[1:]}
    ulp, law = rows.pop("largest")
    assert ulp == max(r for r, _ in rows.values() if math.isfinite(r))
    assert law == max(f for _, f in rows.values() if math.isfinite(f))
    assert rows["history step"] == (0.0, 0.0)   # the same steps: the loading is strain-driven
    # the reference test's tolerance: 1e-10 of a column, 50 times the growth of one ulp
    # there (its docstring: 2.0e-12); at least 10 times it here
    assert ulp < RTOL_SCALE / 10
    # and far below what 1 % more friction does (its docstring: q/p 3e-3, positions 1e-4)
    for name in ("history q_over_p", "particles x", "particles y"):
        assert rows[name][1] > 1e4 * RTOL_SCALE, name


@pytest.mark.slow
def test_outputs_unchanged_ulp(tmp_path):
    """The measurement behind tests/test_outputs_unchanged.py's tolerances
    (about a minute, so not in the default run): each class's largest change
    by one ulp at least 10 times below its tolerance, the DEM's and the
    probe's growth above rounding (they are chaotic), the rest near it."""
    from output_files import TOLERANCE
    out = _run("outputs_unchanged_ulp", tmp_path)
    largest = {line.split()[2]: float(line.split()[-1]) for line in out.splitlines()
               if line.strip().startswith("largest, class")}
    assert sorted(largest) == sorted(TOLERANCE)
    for c, v in largest.items():
        assert v < TOLERANCE[c] / 10, c
    assert largest["dem"] > 1e-13 and largest["probe"] > 1e-10
    assert largest["exact"] < 1e-12


def test_scenario_keys(tmp_path):
    out = _run("scenario_keys", tmp_path, "--out", "keys.md")
    assert out.strip() == "wrote keys.md"
    text = (tmp_path / "keys.md").read_text(encoding="utf-8")
    assert text == (REPO / "docs" / "scenario-keys.md").read_text(encoding="utf-8")
    # one table row per key of every scenario table
    assert text.count("\n| `") == len(scenario_keys())


def _jamming_rms(table: pd.DataFrame, v: dict) -> float:
    """RMS of Z_mech − [Z_c + z0 (φ − φ_c)^β] over the series."""
    z = v["z_c"] + v["z0"] * (table["phi"] - v["phi_c"]) ** v["beta"]
    return float(np.sqrt(np.mean((table["Z_mech"] - z) ** 2)))


def test_jamming_fit_of_a_copy_of_the_series(tmp_path):
    (tmp_path / "d" / "data").mkdir(parents=True)
    series = tmp_path / "d" / "data" / "jamming_series.csv"
    shutil.copy(REPO / "docs" / "data" / "jamming_series.csv", series)
    out = _run("jamming_fit", tmp_path, "fit", "--out", "d")
    stored = json.loads((REPO / "docs" / "data" / "jamming_fit.json").read_text())
    for k in ("z_c", "z0", "phi_c", "beta"):
        v, _, rounded = _num(rf"^{k} += (\S+) ± (\S+) +\(rounded: (\S+)\)", out)
        # printed to 5 decimals; a refit reproduces the stored one to 1e-6 (test_jamming_fit.py)
        assert abs(v - stored["values"][k]) <= 5e-6 + 1e-6 * abs(stored["values"][k]), k
        assert rounded == continuum.JAMMING_FIT[k]   # the law's shipped defaults
    fit = json.loads((tmp_path / "d" / "data" / "jamming_fit.json").read_text())
    table = pd.read_csv(series)
    assert fit["rms_residual"] == pytest.approx(_jamming_rms(table, fit["values"]), rel=1e-9)
    assert fit["rms_residual_rounded"] == pytest.approx(_jamming_rms(table, fit["rounded"]),
                                                        rel=1e-9)
    rms, n, rms_rounded = _num(r"^RMS residual (\S+) over (\d+) packings \((\S+) with", out)
    assert (rms, n, rms_rounded) == (round(fit["rms_residual"], 4), 18,
                                     round(fit["rms_residual_rounded"], 4))
    assert fit["series"] == "d/data/jamming_series.csv"
    assert (tmp_path / "d" / "figures" / "jamming_fit.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
def test_jamming_fit_small_series(tmp_path):
    """``run --small``: six frictionless packings of 200 disks (about 30 s)."""
    out = _run("jamming_fit", tmp_path, "run", "--small", "--out", "d")
    t = pd.read_csv(tmp_path / "d" / "data" / "jamming_series.csv")
    assert list(t["kn_over_p"]) == [20.0, 46.0, 100.0, 220.0, 460.0, 1000.0]
    assert set(t["seed"]) == {0} and set(t["n_particles"]) == {200}
    np.testing.assert_allclose(t["confining_pressure"], KN / t["kn_over_p"], rtol=1e-9)
    np.testing.assert_allclose(t["phi"], 1.0 - t["nu_true"], rtol=0, atol=1e-9)
    # a softer packing (smaller kn/p) overlaps more and is denser
    assert (np.diff(t["delta_mean_over_R"]) < 0).all() and (np.diff(t["phi"]) < 0).all()
    assert "over 6 packings" in out


@pytest.mark.parametrize("script, args, message", [
    ("spring_vs_rigid", ["run", "out", "--smal"],
     "spring_vs_rigid.py run out --smal: expected run OUT_DIR [--small] or figure SPRING_RUN "
     "RIGID_RUN [OUT_PNG] [JSON]"),
    ("like_for_like_study", ["summary", "out", "--small"],
     "like_for_like_study.py summary: --small is an option of run and model only"),
])
def test_a_mistyped_small_option_runs_nothing(tmp_path, script, args, message):
    """A small configuration asked for wrongly is refused (one line, exit 2),
    not run at full size."""
    r = _script(script, tmp_path, *args)
    assert (r.returncode, r.stderr.strip().splitlines()) == (2, [message])
    assert not any(tmp_path.iterdir())   # nothing written
