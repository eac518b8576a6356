"""Paired scenario files and the mpdem command line."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import compare
import continuum
from compare.report import format_scores
from compare.workbench._cli import main
from compare.workbench._provenance import PINNED, PROVENANCE_KEYS
from compare.workbench._scenario import SCENARIO_DIR, load_scenario
from compare_helpers import PAPER, run_with_umask, strict_loads, tiny_paired_text

REPO = Path(__file__).resolve().parents[1]


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_shipped_scenarios_load():
    s = load_scenario(SCENARIO_DIR / "paper.toml")
    assert (s.params.mu, s.params.k_gs, s.biaxial["band_angle_deg"]) == (0.1, 1700.0, 65.0)
    assert (s.dem.n_particles, s.dem.radius, s.dem.platen_friction) == (4000, 0.005, 0.1)
    # the DEM disks are the model's particles
    assert s.dem.radius == s.params.R
    d = load_scenario(SCENARIO_DIR / "different-materials.toml")
    assert d.params == s.params and d.dem.n_particles == 1000 and d.dem.contact_law == "rigid"
    # the main job is like-for-like at N = 1000, with paired force scales
    q, lfl = load_scenario(SCENARIO_DIR / "quick.toml"), load_scenario(SCENARIO_DIR / "like-for-like.toml")
    assert q.params == lfl.params and q.dem == dataclasses.replace(lfl.dem, n_particles=1000)
    assert q.calibrate == lfl.calibrate and "f_initial" in q.calibrate
    assert (q.params.mu, q.params.kn, q.params.k_ms) == (q.dem.mu, q.dem.kn, q.dem.k_ms)


@pytest.mark.parametrize("text, match", [
    (PAPER + "\n[extra]\na = 1\n", r"unknown table\(s\) \['extra'\]"),
    (PAPER.replace("n_particles = 4000", "n_particles = 5"), r"\[dem\]: n_particles = 5"),
    (PAPER.replace("seed = 0", "seeed = 0"), r"\[dem\]: unknown BiaxialConfig fields \['seeed'\]"),
    (PAPER + "\n[compare]\nfabrik = 0.1\n", r"unknown key\(s\) \['fabrik'\] in \[compare\]"),
    (PAPER + "\n[compare]\nnu = -1.0\n", r"\[compare\] nu = -1.0; expected a number > 0"),
    (PAPER.replace("mu = 0.1", "mu = -0.1"), r"mu"),
])
def test_bad_scenarios_name_the_table_and_key(tmp_path, text, match):
    with pytest.raises(ValueError, match=match) as err:
        load_scenario(_write(tmp_path, text))
    assert "s.toml" in str(err.value)


def test_cli_errors_are_one_line_with_status_2(tmp_path, capsys):
    assert main(["show", str(tmp_path)]) == 2
    assert "comparison.json does not exist" in capsys.readouterr().err
    assert main(["run", "no-such-scenario"]) == 2
    assert "shipped: ['different-materials', 'like-for-like', 'like-for-like-corrected', 'like-for-like-mu01', 'paper', 'quick']" in capsys.readouterr().err


def test_list_names_the_shipped_scenarios(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "paper" in out and "quick" in out and "N = 4000" in out
    # one line per scenario, the descriptions in one column after the longest name
    lines = out.splitlines()
    assert [ln.split()[0] for ln in lines] == [p.stem for p in compare.shipped_scenarios()]
    assert len({ln.index(" model") for ln in lines}) == 1


def test_every_file_of_a_run_has_the_mode_of_the_umask(tiny_run_modes, tiny_scenario, tmp_path):
    """A new file gets 0o666 & ~umask, as open(path, "w") gives it: 0644
    under umask 022, 0600 under 077, the atomic writes (temporary file,
    then rename) of dem/, status.json and report.html included."""
    out, modes = tiny_run_modes
    for name in ("status.json", "dem/status.json", "dem/config.json", "dem/history.csv",
                 "dem/packing.npz", "dem/snapshots/snapshot_00000.npz", "compare/report.html",
                 "model/result.json", "scenario.toml"):
        assert name in modes
    assert {k: oct(v) for k, v in modes.items() if v != 0o644} == {}
    private = run_with_umask(tiny_scenario, tmp_path / "run", 0o077)
    assert private.keys() == modes.keys()
    assert {k: oct(v) for k, v in private.items() if v != 0o600} == {}


def test_every_json_of_a_run_is_strict(tiny_run):
    """No NaN or Infinity in any *.json of a run, nor in the JSON metadata of
    its NPZ files (a NaN is written null)."""
    files = sorted(tiny_run.rglob("*.json"))
    # status; model/result; dem/config, status; compare/ comparison, pairing, band, cosserat,
    # kinematics, coordination (and rotation when stage 3 is reached)
    assert len(files) == 10 + (tiny_run / "compare" / "rotation.json").is_file()
    for f in files:
        strict_loads(f.read_text())
    for name in ("packing.npz", "snapshots/snapshot_00000.npz"):
        with np.load(tiny_run / "dem" / name) as z:
            strict_loads(str(z["_meta"]))


def test_run_writes_the_three_parts(tiny_run):
    out = tiny_run
    assert (out / "scenario.toml").is_file()
    assert (out / "model" / "band.csv").is_file() and (out / "model" / "figures").is_dir()
    assert (out / "dem" / "history.csv").is_file()
    assert (out / "compare" / "report.html").stat().st_size > 10_000
    c = compare.Comparison.load(out / "compare")
    # 0.3 % of strain does not localise: only stage 1 is paired
    assert c.pairing.unreached == (2, 3)
    assert set(c.scores.loc[c.scores["status"] == "scored", "stage"]) == {1}
    # the path comparison: one row per snapshot, its scores, both saved
    assert len(c.path) == 4 and list(c.path["snapshot"]) == [0, 1, 2, 3]
    assert (out / "compare" / "path.csv").is_file() and (out / "compare" / "path_scores.csv").is_file()
    assert set(c.path_scores["part"]) == {"pre-peak", "post-peak"}
    # the scenario's [compare] tolerance was used
    assert c.scores.set_index("measure").loc["nu", "tolerance"] == 0.02
    # a row of a scored stage without a z (an unresolved angle of the isotropic
    # stage 1) is "not scored", in the file and on the page
    one = c.scores[c.scores["stage"] == 1]
    assert (one["status"] == one["z"].map(lambda z: "scored" if np.isfinite(z) else "not scored")).all()
    assert (one["status"] == "not scored").any() and (one["status"] == "scored").any()
    assert (format_scores(one)["status"] == one["status"].to_numpy()).all()
    # the summary says why stages 2 and 3 are not scored (the DEM ran to 0.30 %)
    page = (out / "compare" / "report.html").read_text()
    assert ("Stages not scored: stage 2, not reached by the DEM: no localisation onset detected "
            "(the run ends at −ε22 = 0.30 %); stage 3, not reached by the DEM: no localisation "
            "onset (stage 2).") in page


def _git(*args) -> str:
    return subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True,
                          check=True).stdout.strip()


def test_status_and_report_hold_the_provenance(tiny_run, tiny_scenario):
    """status.json: the package and pinned versions, the commit of this
    checkout (`git rev-parse HEAD`), the command, UTC times, the host, and
    the scenario's SHA-256 (hashlib's of the file run); the report's header
    shows them."""
    st = json.loads((tiny_run / "status.json").read_text())
    assert set(PROVENANCE_KEYS) | {"state", "only", "model_sha256", "ended_utc"} == set(st)
    assert st["state"] == "completed" and st["only"] is None
    for key in ("version", "command", "host", "python", "scenario_sha256", "model_sha256"):
        assert isinstance(st[key], str) and st[key], key
    stamp = r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ"
    assert re.fullmatch(stamp, st["started_utc"]) and re.fullmatch(stamp, st["ended_utc"])
    assert st["started_utc"] <= st["ended_utc"]
    assert st["python"] == ".".join(map(str, sys.version_info[:3]))
    assert list(st["packages"]) == list(PINNED)
    assert st["packages"]["numpy"] == np.__version__ and st["packages"]["pandas"] == pd.__version__
    assert st["git_commit"] == _git("rev-parse", "HEAD") and isinstance(st["git_dirty"], bool)
    digest = hashlib.sha256(tiny_scenario.read_bytes()).hexdigest()
    assert st["scenario_sha256"] == digest
    assert shlex.split(st["command"])[-5:] == ["run", str(tiny_scenario), "--out", str(tiny_run),
                                               "--quiet"]
    page = (tiny_run / "compare" / "report.html").read_text()
    assert 'id="provenance"' in page and st["git_commit"] in page and digest in page
    assert f"numpy {np.__version__}" in page


def test_provenance_without_git(monkeypatch):
    """No git on PATH: no commit, no failure."""
    from compare.workbench._provenance import provenance
    monkeypatch.setenv("PATH", "")
    p = provenance(argv=[str(REPO / "compare" / "__main__.py"), "run", "my file.toml"])
    assert (p["git_commit"], p["git_dirty"], p["scenario_sha256"]) == (None, None, None)
    assert p["command"] == "python -m compare run 'my file.toml'"  # as it was typed


def test_run_log_holds_the_terminal_lines_with_utc_times(tiny_run):
    """run.log: the command, the log lines of each phase, the score tables
    and the verdict, each line time-stamped."""
    lines = (tiny_run / "run.log").read_text().splitlines()
    assert all(re.match(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ ", line) for line in lines)
    text = [line[21:] for line in lines]
    assert text[0].startswith("started: ") and text[0].endswith(f"--out {tiny_run} --quiet")
    for want in (f"model: wrote {tiny_run / 'model'}", f"DEM: wrote {tiny_run / 'dem'} (4 snapshots)",
                 f"comparison: wrote {tiny_run / 'compare'}",
                 f"report: {tiny_run / 'compare' / 'report.html'}"):
        assert want in text, want
    assert any(t.split()[:3] == ["stage", "measure", "unit"] for t in text)
    report = text.index(f"report: {tiny_run / 'compare' / 'report.html'}")
    assert text[report + 1].startswith("verdict: path scores ")  # the run's last line


def _verdict(c) -> str:
    """The verdict line counted from the z values (passed: z ≤ 1)."""
    parts = []
    for what, z in (("path", c.path_scores["rms_z"]), ("stage", c.scores["z"])):
        z = z.astype(float)
        ok, bad = int((z <= 1).sum()), int((z > 1).sum())
        parts.append(f"{what} scores {ok} passed, {bad} failed, {len(z) - ok - bad} not scored")
    return "verdict: " + "; ".join(parts)


def test_show_into_a_closed_pipe_is_quiet(tiny_run):
    """`mpdem show DIR | head -1`, and a reader gone before the first line:
    no message, status 141 (128 + SIGPIPE)."""
    r, w = os.pipe()
    os.close(r)
    p = subprocess.run([sys.executable, "-m", "compare", "show", str(tiny_run)], stdout=w,
                       stderr=subprocess.PIPE, text=True, timeout=120)
    os.close(w)
    assert (p.returncode, p.stderr) == (141, "")
    cmd = f"{shlex.quote(sys.executable)} -m compare show {shlex.quote(str(tiny_run))} | head -1"
    p = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120, cwd=REPO)
    assert p.stderr == "" and p.stdout.split()[:3] == ["stage", "measure", "unit"]


def test_resume_reuses_a_complete_model(tiny_run, tmp_path, capsys, monkeypatch):
    """--resume with model/result.json and the model tables unchanged: no
    model run, a log line saying so; a changed [biaxial] value starts it."""
    out = tmp_path / "run"
    shutil.copytree(tiny_run, out)
    before = (out / "model" / "result.json").stat().st_mtime_ns

    def boom(*_a, **_k):
        raise AssertionError("the model was recomputed")
    monkeypatch.setattr(continuum, "biaxial_from_scenario", boom)
    argv = ["run", str(out / "scenario.toml"), "--out", str(out), "--only", "model", "--resume",
            "--quiet"]
    assert main(argv) == 0
    line = f"model: reused {out / 'model'} (complete, and the scenario's model tables are unchanged)"
    assert capsys.readouterr().out.splitlines() == [line]
    assert (out / "run.log").read_text().splitlines()[-1].endswith(" " + line)
    assert (out / "model" / "result.json").stat().st_mtime_ns == before
    assert json.loads((out / "status.json").read_text())["state"] == "completed"
    sc = out / "scenario.toml"
    sc.write_text(sc.read_text().replace("max_band_shear = 0.02", "max_band_shear = 0.03"))
    with pytest.raises(AssertionError, match="recomputed"):
        main(argv)


def test_report_recomputes_the_same_scores_and_show_prints_them(tiny_run, capsys):
    before = pd.read_csv(tiny_run / "compare" / "scores.csv")
    assert main(["report", str(tiny_run)]) == 0
    pd.testing.assert_frame_equal(pd.read_csv(tiny_run / "compare" / "scores.csv"), before)
    printed = capsys.readouterr().out
    assert f"report: {tiny_run / 'compare' / 'report.html'}" in printed
    c = compare.Comparison.load(tiny_run / "compare")
    assert printed.splitlines()[-1] == _verdict(c)  # report's last line
    assert main(["show", str(tiny_run)]) == 0
    out = capsys.readouterr().out
    assert "fabric" in out and "q_over_p" in out
    assert out.splitlines()[-1] == _verdict(c)
    # the attribution ladder, worded from compare/attribution.csv (the same sentences as the report's)
    from compare.report import attribution_text
    why = [ln for ln in out.splitlines() if ln.startswith("why (attribution ladder")]
    assert why == ["why (attribution ladder, compare/attribution.csv): " + " ".join(
        attribution_text(c.attribution.table, strains=(0.01,), alone=c.attribution.alone))]
    # the terminal tables: angles in degrees, no raw NaN/None
    assert "deg" in out and "rad" not in out.split()
    assert not {"nan", "NaN", "None"} & set(out.split())


def test_an_older_comparison_says_how_to_recompute_it(tiny_run, tmp_path, capsys):
    """A compare/ directory of the previous format (no comparison.json, the
    q/p column under its old name): one line naming it and `mpdem report`."""
    old = tmp_path / "compare"
    old.mkdir()
    for name in ("stages.csv", "scores.csv", "pairing.json", "band.json"):
        (old / name).write_text((tiny_run / "compare" / name).read_text())
    assert main(["show", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "older compare" in err and f"mpdem report {tmp_path}" in err and err.count("\n") == 1


def test_run_refuses_to_overwrite_a_dem_run(tiny_run, capsys):
    assert main(["run", str(tiny_run / "scenario.toml"), "--out", str(tiny_run), "--only",
                 "dem", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "run directory exists" in err
    # the refusal is also the last line of the run's log; nothing else changed
    assert (tiny_run / "run.log").read_text().splitlines()[-1][21:] == err.strip()
    assert json.loads((tiny_run / "status.json").read_text())["state"] == "completed"


def test_sweep_rejects_bad_variants_before_running(tmp_path, capsys):
    sc = _write(tmp_path, tiny_paired_text(), "tiny.toml")
    out = tmp_path / "sw"
    assert main(["sweep", str(sc), "--set", "dem.n_particles=300,5", "--out", str(out)]) == 2
    assert "[dem]: n_particles = 5" in capsys.readouterr().err
    assert not out.exists()  # nothing was run
    assert main(["sweep", str(sc), "--set", "demm.mu=0.3", "--out", str(out)]) == 2
    assert "expected TABLE.KEY" in capsys.readouterr().err
    assert main(["sweep", str(sc), "--set", "dem.mu", "--out", str(out)]) == 2


def test_sweep_runs_the_grid_and_shares_packings(tmp_path, capsys):
    """Two DEM frictions ([dem] mu; friction is not in the packing key, so one packing
    serves both) in two processes: two complete run directories whose
    scenarios carry the swept value, one packing, and sweep.csv with every
    score of both variants."""
    sc = _write(tmp_path, tiny_paired_text(), "tiny.toml")
    out = tmp_path / "sw"
    assert main(["sweep", str(sc), "--set", "dem.mu=0.3,0.5", "--jobs", "2",
                 "--out", str(out), "--quiet"]) == 0
    assert "2 variants, 0 failed" in capsys.readouterr().out
    assert len(list((out / "packings").glob("*.npz"))) == 1
    table = pd.read_csv(out / "sweep.csv")
    assert list(table.columns[:3]) == ["variant", "status", "dem.mu"]
    assert set(table["status"]) == {"ok"}
    for k, mu in ((0, 0.3), (1, 0.5)):
        d = out / f"{k:03d}"
        assert load_scenario(d / "scenario.toml").dem.mu == mu
        scores = compare.Comparison.load(d / "compare").scores
        rows = table[table["variant"] == k]
        assert len(rows) == len(scores) and set(rows["dem.mu"]) == {mu}
        np_scores = rows.set_index(["stage", "measure"])["dem"]
        pd.testing.assert_series_equal(np_scores, scores.set_index(["stage", "measure"])["dem"],
                                       check_names=False)
    # the swept friction reached the DEM: from the same packing, μ = 0.5 is
    # stiffer than 0.3, its q/p at the end of loading (0.3 %) higher.  The
    # difference, measured over seeds 0–5 of this configuration: 0.021–0.133
    # (mean 0.081, SD 0.043; 0.092 for this seed 0), never ≤ 0; the bound is
    # the smallest of them
    q_end = [pd.read_csv(out / f"{k:03d}" / "dem" / "history.csv")["q_over_p"].iloc[-1]
             for k in (0, 1)]
    assert q_end[1] - q_end[0] >= 0.02
    # the sweep's figure: its files, and its lines are the columns of sweep.csv
    assert (out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "sweep.svg").read_text().lstrip().startswith("<?xml")
    _check_sweep_lines(compare.report.fig_sweep(table, ["dem.mu"]), table, ["dem.mu"])


def _check_sweep_lines(fig, table, params):
    """Every (stage, measure) of ``table`` with a DEM or model value is one
    line per side and parameter (and combination of the other parameters)
    whose points are the table's values (angles in degrees) at the
    parameter's values, in increasing order; the score panel's lines count
    the passed and failed rows of each variant; there are no other lines."""
    lines = {ln.get_gid(): ln for ax in fig.axes for ln in ax.lines if ln.get_gid()}
    have = table[table["dem"].notna() | table["model"].notna()]
    variants = have.groupby("variant").first()
    verdict = have["passed"].map(lambda p: str(p).lower())
    counts = {"passed": (verdict == "true").groupby(have["variant"]).sum(),
              "failed": (verdict == "false").groupby(have["variant"]).sum()}
    seen = set()
    for param in params:
        others = [q for q in params if q != param]

        def label(row):
            return ",".join(f"{k}={row[k]}" for k in others)

        for (stage, measure), rows in have.groupby(["stage", "measure"]):
            for lab, g in rows.groupby(rows.apply(label, axis=1)):
                g = g.sort_values(param)
                f = np.degrees(1.0) if (g["unit"] == "rad").all() else 1.0
                for side in ("dem", "model"):
                    gid = f"{measure}|{int(stage)}|{side}|{param}|{lab}"
                    seen.add(gid)
                    np.testing.assert_array_equal(lines[gid].get_xdata(), g[param].to_numpy(float))
                    np.testing.assert_allclose(lines[gid].get_ydata(),
                                               f * g[side].to_numpy(float), rtol=1e-15)
        for lab, g in variants.groupby(variants.apply(label, axis=1)):
            g = g.sort_values(param)
            for what, n in counts.items():
                gid = f"scores|{what}|{param}|{lab}"
                seen.add(gid)
                np.testing.assert_array_equal(lines[gid].get_xdata(), g[param].to_numpy(float))
                np.testing.assert_array_equal(lines[gid].get_ydata(), n[g.index].to_numpy(float))
    assert seen == set(lines)


def test_sweep_figure_of_two_parameters_and_a_failed_variant(tmp_path):
    """A planted sweep table: dem.mu × dem.seed, one variant failed (no
    scores, no points), one stage not reached (its row "all" has no
    values), an angle (drawn in degrees)."""
    rows = []
    for v, (mu, seed) in enumerate([(0.5, 0), (0.3, 0), (0.5, 1), (0.3, 1)]):
        for stage, measure, unit, d, m, passed in (
                (1, "Z", "-", 3.0 + v, 3.4, v % 2 == 0), (1, "theta_c", "rad", 0.1 * v, 1.5, None),
                (2, "Z", "-", 4.0 - v, 3.5, False), (3, "all", "-", np.nan, np.nan, None)):
            rows.append({"variant": v, "status": "ok", "dem.mu": mu, "dem.seed": seed,
                         "stage": stage, "measure": measure, "unit": unit, "dem": d,
                         "model": m, "passed": passed})
    rows.append({"variant": 4, "status": "failed: planted", "dem.mu": 0.7, "dem.seed": 0})
    pd.DataFrame(rows).to_csv(tmp_path / "sweep.csv", index=False)
    table = pd.read_csv(tmp_path / "sweep.csv")
    params = ["dem.mu", "dem.seed"]
    fig = compare.report.fig_sweep(table, params)
    _check_sweep_lines(fig, table, params)
    lines = {ln.get_gid(): ln for ax in fig.axes for ln in ax.lines if ln.get_gid()}
    # the planted numbers themselves: seed 0, mu = 0.3 then 0.5 (variants 1, 0)
    np.testing.assert_array_equal(lines["Z|1|dem|dem.mu|dem.seed=0"].get_ydata(), [4.0, 3.0])
    np.testing.assert_allclose(lines["theta_c|1|dem|dem.mu|dem.seed=1"].get_ydata(),
                               np.degrees([0.3, 0.2]), rtol=1e-15)
    np.testing.assert_array_equal(lines["scores|passed|dem.seed|dem.mu=0.5"].get_ydata(), [1, 1])
    np.testing.assert_array_equal(lines["scores|failed|dem.seed|dem.mu=0.3"].get_ydata(), [2, 2])
    assert not any(g.startswith("all|") for g in lines)
    assert 0.7 not in np.concatenate([ln.get_xdata() for ln in lines.values()])
    compare.report.sweep_figure(table, params, tmp_path)
    assert {f.name for f in tmp_path.iterdir()} == {"sweep.csv", "sweep.png", "sweep.svg"}
    # a parameter that is not a number: evenly spaced, labelled with its values
    words = table[table["variant"] < 4].assign(**{"dem.seed": table["dem.seed"].map(
        {0: "none", 1: "elastic_plastic"})})
    fig = compare.report.fig_sweep(words, ["dem.seed"])
    ax = next(ax for ax in fig.axes if any(ln.get_gid() == "Z|1|dem|dem.seed|" for ln in ax.lines))
    (ln,) = [ln for ln in ax.lines if ln.get_gid() == "Z|1|dem|dem.seed|"]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["none", "elastic_plastic"]
    np.testing.assert_array_equal(ln.get_xdata(), [0.0, 0.0, 1.0, 1.0])


def test_the_report_lists_the_inputs_sources_and_the_coordination_check(tiny_run):
    """The paper pairing: only the radius shared, the sides' differences
    named; every model input with its source; N(ν0 = 0.2) of (2.16) =
    3.397 beside the DEM's Z at the first snapshot."""
    t = pd.read_csv(tiny_run / "compare" / "model_inputs.csv").set_index("parameter")
    assert t.loc["R", "entry"] == "[material] radius" and t.loc["mu", "source"] == "scenario"
    assert not (tiny_run / "compare" / "calibration.csv").exists()
    page = (tiny_run / "compare" / "report.html").read_text()
    assert 'id="inputs-table"' in page and 'id="coordination-table"' in page
    assert 'id="moduli-table"' not in page  # no moduli.json in this run
    assert ('<p class="warn" id="sides-differ">The two sides share, from [material]: R = 0.005 m. '
            "DEM contact law: rigid. The sides differ in: kn: model 4e+07 N/m, DEM not used (rigid "
            "contacts); kt: model 4e+07 N/m, DEM not used (rigid contacts); μ: model 0.1, DEM 0.5; "
            "k_GS: model 1700 N·m, DEM not used (rolling = &#x27;elastic_plastic&#x27;); k_MS: "
            "model 1700 N·m, DEM not used (rolling = &#x27;elastic_plastic&#x27;).</p>") in page
    c = compare.Comparison.load(tiny_run / "compare")
    z0 = c.path.loc[c.path["snapshot"] == 0, "Z_dem"].iloc[0]
    assert "<tr><th>N(ν) of (2.16), true ν</th><td class=\"num\">3.397</td>" in page
    assert f'<tr><th>Z (contacts per particle)</th><td class="num">—</td><td class="num">{z0:.3f}</td>' in page
    assert f"N(ν0)/Z = {3.396698 / z0:.3f}" in page


def test_run_log_goes_on_when_stdout_is_closed(tmp_path, monkeypatch):
    """The reader of stdout gone mid-run: the lines still reach run.log, one
    per line of the text, and no error stops the run."""
    from compare.workbench._provenance import run_log

    def closed(_text):
        raise BrokenPipeError(32, "Broken pipe")
    with open(tmp_path / "stdout", "w") as f:
        monkeypatch.setattr(sys, "stdout", f)  # what stdout_to_devnull redirects
        log = run_log(tmp_path, closed)
        log("model: wrote x\nsecond line")
        log("DEM: wrote y")
    text = [line[21:] for line in (tmp_path / "run.log").read_text().splitlines()]
    assert text == ["model: wrote x", "second line", "DEM: wrote y"]


def test_a_model_only_sweep_records_the_models_results(tmp_path, capsys):
    """``mpdem sweep SC --set model.mu=... --only model`` (the --help
    example): sweep.csv holds each variant's model results, read here
    independently from its model/ files: the peak and last q/p =
    (σ11 − σ22)/(−σ11 − σ22) of the homogeneous history, the bifurcation's
    −ε22 and angle, the band stage's end."""
    sc = _write(tmp_path, tiny_paired_text(), "tiny.toml")
    out = tmp_path / "sw"
    assert main(["sweep", str(sc), "--set", "model.mu=0.1,0.2", "--only", "model",
                 "--out", str(out), "--quiet"]) == 0
    assert "2 variants, 0 failed" in capsys.readouterr().out
    table = pd.read_csv(out / "sweep.csv", keep_default_na=False, na_values=[""])
    assert list(table.columns) == (["variant", "status", "model.mu"]
                                   + [f"model_{k}" for k in compare.workbench._runs.MODEL_SUMMARY_KEYS])
    assert len(table) == 2 and set(table["status"]) == {"ok"}
    for k, mu in ((0, 0.1), (1, 0.2)):
        row = table[table["variant"] == k].iloc[0]
        h = pd.read_csv(out / f"{k:03d}" / "model" / "history.csv")
        b = json.loads((out / f"{k:03d}" / "model" / "result.json").read_text())["bifurcation"]
        q = (h["sigma11"] - h["sigma22"]) / (-h["sigma11"] - h["sigma22"])
        assert row["model.mu"] == mu
        assert row["model_peak_q_over_p"] == pytest.approx(q.max(), rel=1e-12)
        assert row["model_peak_axial_strain"] == pytest.approx(-h["eps22"][q.idxmax()], rel=1e-12)
        assert row["model_last_q_over_p"] == pytest.approx(q.iloc[-1], rel=1e-12)
        assert row["model_bifurcation_found"] == b["found"]
        assert row["model_bifurcation_axial_strain"] == pytest.approx(-b["eps22"], rel=1e-12)
        assert row["model_bifurcation_angle_deg"] == pytest.approx(b["theta_deg"], rel=1e-12)
        assert row["model_band_shear_final"] == pytest.approx(b["band_shear_final"], rel=1e-12)
        assert row["model_band_stop_reason"] == b["band_stop_reason"]
    # the friction moves the model: μ = 0.2 reaches a higher stress ratio than 0.1
    assert table["model_peak_q_over_p"].iloc[1] > table["model_peak_q_over_p"].iloc[0]
