"""Fail well: every bad input of ``python -m continuum`` and ``mpdem`` gives
exit status 2 and one line naming the file, table, key, value and what is
allowed, before any computation, and writes nothing."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import continuum
import compare.workbench._runs
import dem
from compare.workbench._cli import main as mpdem
from continuum.__main__ import main as continuum_main
from dem_helpers import one_line

REPO = Path(__file__).resolve().parents[1]
PAPER = (continuum.SCENARIO_DIR / "paper.toml").read_text()


@pytest.fixture
def no_compute(monkeypatch):
    """Fail the test if the model or the DEM is started."""
    def boom(*_a, **_k):
        raise AssertionError("computation started before the inputs were checked")
    monkeypatch.setattr(continuum, "biaxial_from_scenario", boom)
    monkeypatch.setattr(compare.workbench._runs.dem, "run_biaxial", boom)


# (replacement in paper.toml, the message's expected tail after "<file>: ")
BAD_SCENARIOS = [
    (("mu = 0.1", "muu = 0.1"),
     r"unknown key\(s\) \['muu'\] in \[model\] \(muu = 0\.1\); allowed: \['R', "),
    (("mu = 0.1", 'mu = "small"'), r"\[model\] mu = 'small': expected a number$"),
    (("mu = 0.1", "mu = -0.1"), r"\[model\] mu = -0\.1 is out of range; allowed: mu ≥ 0$"),
    (("d_eps22 = -2.5e-4", 'd_eps22 = "small"'),
     r"\[biaxial\] d_eps22 = 'small': expected a number$"),
    (("d_eps22 = -2.5e-4", "d_eps22 = 2.5e-4"),
     r"\[biaxial\] d_eps22 = 0\.00025; expected < 0 \(compression\)$"),
    (('reading = "half"', "reading = 1"), r"\[biaxial\] reading = 1: expected a string$"),
    (('nu_form = "exact"', "nu_form = true"),
     r"\[biaxial\] nu_form = True: expected a string$"),
    (("\n[biaxial]\n", "\n[biaxal]\n"),
     r"unknown table\(s\) \['biaxal'\]; allowed: \['material', 'model', 'biaxial', 'dem', "
     r"'compare'\]$"),
    # the shared material: unknown key, wrong type, a range error located in [material],
    # a value given twice
    (("radius = 0.005", "radius = 0.005\nradios = 1.0"),
     r"unknown key\(s\) \['radios'\] in \[material\]; allowed: \['radius', 'mu', 'kn', "),
    (("radius = 0.005", 'radius = "5 mm"'), r"\[material\] radius = '5 mm': expected a number$"),
    (("radius = 0.005", "radius = -0.005"),
     r"\[material\] radius \(the model's R\): R = -0\.005 is out of range; allowed: R > 0 \(m\)$"),
    (("\nnu0 = 0.2\n", "\nnu0 = 0.2\nR = 0.005\n"),
     r"radius is given twice, \[material\] radius = 0\.005 and \[model\] R = 0\.005; give it "
     r"once: in \[material\] for both sides, or in each side's table$"),
]


@pytest.mark.parametrize("change, message", BAD_SCENARIOS)
def test_continuum_bad_model_scenario(tmp_path, capsys, no_compute, change, message):
    f = tmp_path / "s.toml"
    f.write_text(PAPER.replace(*change))
    out = tmp_path / "out"
    assert continuum_main([str(f), "--out", str(out)]) == 2
    line = one_line(capsys.readouterr().err)
    assert re.search(rf"^python -m continuum: {re.escape(str(f))}: {message}", line), line
    assert not out.exists()


@pytest.mark.parametrize("change, message", BAD_SCENARIOS + [
    (("n_particles = 4000", 'n_particles = "many"'),
     r"\[dem\]: n_particles = 'many'; expected an integer$"),
    (("\nmu = 0.5", "\nmu = [0.5]"),
     r"\[dem\]: mu = \[0\.5\]; expected a finite number in \[0\.0, 10\.0\]$"),
    (("\nmu = 0.5", "\nmu = -0.5"),
     r"\[dem\]: mu = -0\.5; expected a value in \[0\.0, 10\.0\]$"),
    (("n_particles = 4000", "n_particles = 5"), r"\[dem\]: n_particles = 5; expected"),
    # given twice under either side's name, in either side's table
    (("n_particles = 4000", "n_particles = 4000\nradius_mean = 0.005"),
     r"radius is given twice, \[material\] radius = 0\.005 and \[dem\] radius_mean = 0\.005; "),
    (("n_particles = 4000", "n_particles = 4000\nR = 0.004"),
     r"radius is given twice, \[material\] radius = 0\.005 and \[dem\] R = 0\.004; "),
    # the DEM's name in [model] is one the model does not know
    (("\nnu0 = 0.2\n", "\nnu0 = 0.2\nradius_mean = 0.005\n"),
     r"unknown key\(s\) \['radius_mean'\] in \[model\] \(radius_mean = 0\.005\); allowed: "),
    # an older name beside the new one
    (("\nmu = 0.5", "\nmu = 0.5\nfriction = 0.5"),
     r"\[dem\]: friction = 0\.5 and mu = 0\.5 are the same key \(friction is its old name\); give "
     r"mu only$"),
    (("\n[dem]\n", "\n[compare]\ncalibrate = [\"nu0\", \"void\"]\n[dem]\n"),
     r"\[compare\] calibrate = \['nu0', 'void'\]: unknown \['void'\]; allowed: \['nu0', 'chi', 'm', "
     r"'chi_star', 'phi', 'f_initial', 'alpha_n', 'alpha_t'\]$"),
    (("\n[dem]\n", "\n[compare]\ncalibrate = \"nu0\"\n[dem]\n"),
     r"\[compare\] calibrate = 'nu0': expected a list of names from \['nu0', "),
    (("\n[dem]\n", "\n[compare]\nmoduli = true\n[dem]\n"),
     r"\[compare\] moduli = true: the strain probe needs \[dem\] contact_law = \"spring\" and "
     r"rolling \"none\", \"ms_gs\" or \"ms_gs_capped\" \(contact_law = 'rigid', rolling = "
     r"'elastic_plastic'\)$"),
    (("\n[dem]\n", "\n[compare]\nnu = \"x\"\n[dem]\n"), r"\[compare\] nu = 'x'; expected a number > 0$"),
    (("\n[dem]\n", "\n[compare]\nfigure_files = [\"png\", \"pdf\"]\n[dem]\n"),
     r"\[compare\] figure_files = \['png', 'pdf'\]: expected a list of distinct names from "
     r"\['png', 'svg'\]$"),
])
def test_mpdem_bad_scenario(tmp_path, capsys, no_compute, change, message):
    f = tmp_path / "s.toml"
    f.write_text(PAPER.replace(*change))
    out = tmp_path / "out"
    assert mpdem(["run", str(f), "--out", str(out), "--quiet"]) == 2
    line = one_line(capsys.readouterr().err)
    assert re.search(rf"^mpdem run: {re.escape(str(f))}: {message}", line), line
    assert not out.exists()


def test_an_older_scenario_says_what_moved_where(tmp_path, capsys, no_compute):
    """The previous format (no [material]; R in [model], radius_mean and
    friction in [dem]): one line listing the moves."""
    old = PAPER.replace("[material]\nradius = 0.005\n", "").replace("[model]\n", "[model]\nR = 0.005\n")
    old = old.replace("\nmu = 0.5\n", "\nradius_mean = 0.005\nfriction = 0.5\n")
    f = tmp_path / "old.toml"
    f.write_text(old)
    out = tmp_path / "out"
    assert mpdem(["run", str(f), "--out", str(out), "--quiet"]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"mpdem run: {f}: no [material] table (an older scenario format): what both sides share "
        "is now written once in [material] and a value the sides do not share stays in its "
        "side's table; move [model] R and [dem] radius_mean -> [material] radius")
    assert not out.exists()


def test_missing_scenario_file(tmp_path, capsys, no_compute):
    f = tmp_path / "none.toml"
    assert continuum_main([str(f)]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"python -m continuum: scenario file {f} does not exist")
    assert mpdem(["run", "nope"]) == 2
    assert one_line(capsys.readouterr().err) == (
        "mpdem run: scenario 'nope' is neither a file nor a shipped scenario "
        "(shipped: ['different-materials', 'like-for-like', "
        "'like-for-like-corrected', 'like-for-like-mu01', 'paper', 'quick'])")


def test_unwritable_out_is_named_before_any_work(tmp_path, capsys, no_compute):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    bad = blocker / "run"
    before = sorted(tmp_path.rglob("*"))
    assert continuum_main(["paper", "--out", str(bad)]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"python -m continuum: --out {bad}: cannot be created, {blocker} is not a directory")
    for argv in (["run", "quick", "--out", str(bad)],
                 ["sweep", "quick", "--set", "dem.seed=1,2", "--out", str(bad)]):
        assert mpdem(argv) == 2
        assert one_line(capsys.readouterr().err) == (
            f"mpdem {argv[0]}: --out {bad}: cannot be created, {blocker} is not a directory")
    assert continuum_main(["paper", "--out", str(blocker)]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"python -m continuum: --out {blocker}: exists and is not a directory")
    assert sorted(tmp_path.rglob("*")) == before  # nothing written


def test_report_and_show_of_a_missing_directory(tmp_path, capsys):
    missing = tmp_path / "no-run"
    for cmd in ("report", "show"):
        assert mpdem([cmd, str(missing)]) == 2
        assert one_line(capsys.readouterr().err) == (
            f"mpdem {cmd}: {missing}: run directory does not exist")
    assert not missing.exists()


def test_bad_sweep_settings(tmp_path, capsys, no_compute):
    out = tmp_path / "sw"
    assert mpdem(["sweep", "quick", "--set", "dem.n_particles=300,many", "--out", str(out)]) == 2
    assert one_line(capsys.readouterr().err).endswith(
        "quick[dem.n_particles=many]: [dem]: n_particles = 'many'; expected an integer")
    assert not out.exists()


@pytest.mark.parametrize("text, values", [
    ("0.3,0.5", [0.3, 0.5]),                          # the sweep's list
    ("1e-4", [1e-4]), ("true", [True]), ('"a,b"', ["a,b"]),   # one TOML value each
    ('["png"]', [["png"]]),                           # an array is one value
    ('["png", "svg"]', [["png", "svg"]]),
    ('["png"],["png", "svg"]', [["png"], ["png", "svg"]]),   # a list of arrays
    ("none,elastic_plastic", ["none", "elastic_plastic"]),   # bare words are strings
    ("300, many", [300, "many"]),
])
def test_a_set_value_is_one_toml_value_before_it_is_a_list(text, values):
    from compare.workbench._set_option import set_grid, set_values
    assert set_grid([f"compare.figure_files={text}"]) == {"compare.figure_files": values}
    if len(values) == 1:   # an ensemble's --set: the one value, an array kept whole
        assert set_values([f"compare.figure_files={text}"]) == {"compare.figure_files": values[0]}


def test_a_list_valued_key_in_a_sweep_and_an_ensemble(tmp_path, capsys, no_compute):
    """compare.figure_files (a list of names) set from the command line:
    the variants carry the arrays whole; a name outside png, svg, a key set
    twice, or two values in an ensemble stop the command with one line and
    exit 2, nothing written."""
    from compare.workbench._ensemble import ensemble_variants
    from compare.workbench._runs import _variants
    from compare.workbench._set_option import set_grid, set_values
    sc = compare.load_scenario("quick")
    v = _variants(sc, set_grid(['compare.figure_files=["png"],["png", "svg"]']))
    assert [x.figure_files for _, _, x in v] == [("png",), ("png", "svg")]
    seeds = ensemble_variants(sc, 2, set_values(['compare.figure_files=["svg"]']))
    assert [(k, x.figure_files) for k, x in seeds] == [(0, ("svg",)), (1, ("svg",))]
    out = tmp_path / "sw"
    assert mpdem(["sweep", "quick", "--set", 'compare.figure_files=["png", "gif"]',
                  "--out", str(out)]) == 2
    assert one_line(capsys.readouterr().err) == (
        "mpdem sweep: quick[compare.figure_files=['png', 'gif']]: [compare] figure_files = "
        "['png', 'gif']: expected a list of distinct names from ['png', 'svg']")
    assert mpdem(["sweep", "quick", "--set", "dem.mu=0.3", "--set", "dem.mu=0.5",
                  "--out", str(out)]) == 2
    assert one_line(capsys.readouterr().err) == (
        "mpdem sweep: --set 'dem.mu=0.5': dem.mu is set twice; give its values in one --set")
    assert mpdem(["ensemble", "quick", "--seeds", "2", "--set",
                  'compare.figure_files=["png"],["svg"]', "--out", str(out)]) == 2
    assert one_line(capsys.readouterr().err) == (
        'mpdem ensemble: --set compare.figure_files=["png"],["svg"]: one value per key in an '
        "ensemble (a grid of values is mpdem sweep)")
    assert not out.exists()


def test_version_and_help_show_examples_and_run_times(capsys):
    with pytest.raises(SystemExit) as ex:
        mpdem(["--version"])
    assert ex.value.code == 0
    assert re.fullmatch(r"mpdem \d+\.\d+\.\d+\n", capsys.readouterr().out)
    for argv in ([], ["run"], ["report"], ["show"], ["sweep"], ["ensemble"], ["list"]):
        with pytest.raises(SystemExit):
            mpdem(argv + ["--help"])
        text = capsys.readouterr().out
        assert "examples (times on a 2-core machine):" in text, argv
        assert re.search(r"\b(about \d+ (s|min)|instant)\b", text), argv
    with pytest.raises(SystemExit):
        continuum_main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "default: paper" in text and "default: runs/<scenario name>/model" in text


def test_console_entry_exit_status_in_a_subprocess(tmp_path):
    """The real interpreter: exit status 2 and one line on stderr, no traceback."""
    f = tmp_path / "s.toml"
    f.write_text(PAPER.replace("mu = 0.1", 'mu = "small"'))
    p = subprocess.run([sys.executable, "-m", "continuum", str(f)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stdout == ""
    assert one_line(p.stderr) == f"python -m continuum: {f}: [model] mu = 'small': expected a number"
    assert not (tmp_path / "runs").exists()


def test_show_of_a_run_with_a_broken_status_file(tmp_path, capsys):
    (tmp_path / "status.json").write_text("{ not json")
    assert mpdem(["show", str(tmp_path)]) == 2
    assert one_line(capsys.readouterr().err).startswith(
        f"mpdem show: {tmp_path / 'status.json'}: unreadable status file (")


@pytest.mark.parametrize("only, what", [(None, "no DEM to compare with"),
                                        ("dem", "--only dem has nothing to run")])
def test_a_scenario_without_dem_needs_only_model(tmp_path, capsys, no_compute, only, what):
    """No [dem] table: `mpdem run` (model, DEM and comparison) and `--only
    dem` are refused with one line, before anything is written; `--only
    model` starts the model."""
    f = tmp_path / "model-only.toml"
    f.write_text(PAPER.split("\n[dem]\n")[0])
    out = tmp_path / "out"
    argv = ["run", str(f), "--out", str(out), "--quiet"] + (["--only", only] if only else [])
    assert mpdem(argv) == 2
    assert one_line(capsys.readouterr().err) == (
        f"mpdem run: {f}: no [dem] table: {what}; run the model alone with --only model, "
        "or add a [dem] table")
    assert not out.exists()
    with pytest.raises(AssertionError, match="computation started"):  # no_compute's model
        mpdem(["run", str(f), "--out", str(out), "--quiet", "--only", "model"])


@pytest.mark.parametrize("text", ["", "# a description and nothing else\n\n"])
def test_an_empty_scenario_says_it_is_empty(tmp_path, capsys, no_compute, text):
    f = tmp_path / "empty.toml"
    f.write_text(text)
    out = tmp_path / "out"
    assert mpdem(["run", str(f), "--out", str(out)]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"mpdem run: {f}: the scenario is empty (no tables); a scenario needs [model] (the "
        "model alone), or [material], [model] and [dem] (model and DEM)")
    assert not out.exists()


@pytest.mark.parametrize("text", ["", "# a description and nothing else\n\n"])
def test_continuum_says_an_empty_scenario_is_empty(tmp_path, capsys, no_compute, text):
    """``python -m continuum EMPTY.toml``: one line, exit 2, as ``mpdem run``."""
    f = tmp_path / "empty.toml"
    f.write_text(text)
    out = tmp_path / "out"
    assert continuum_main([str(f), "--out", str(out)]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"python -m continuum: {f}: the scenario is empty (no tables); a model scenario needs "
        "a [model] table")
    assert not out.exists()


def test_older_dem_names_are_read_as_the_new_with_one_line(tmp_path, capsys, no_compute):
    """A scenario written with the DEM's older field names (radius_mean,
    friction, rolling_k_ms, rolling_k_gs) loads: the values reach the new
    fields, one line on stderr names each old key and its new one, and what
    mpdem writes from it (mpdem init --from) uses the new names."""
    text = PAPER.replace("[material]\nradius = 0.005\n", "[material]\n").replace(
        "[model]\n", "[model]\nR = 0.005\n").replace(
        "\nmu = 0.5\n", "\nradius_mean = 0.005\nfriction = 0.5\n")
    f = tmp_path / "old.toml"
    f.write_text(text)
    out = tmp_path / "new.toml"
    assert mpdem(["init", "--from", str(f), "--out", str(out)]) == 0
    err = [line for line in capsys.readouterr().err.splitlines() if line]
    assert err == [f"mpdem init: {f}: [dem]: old name(s) read as the new: radius_mean -> radius, "
                   "friction -> mu"]
    new = compare.load_scenario(out)
    assert (new.dem.radius, new.dem.mu) == (0.005, 0.5)
    assert "radius_mean" not in out.read_text() and "\nfriction" not in out.read_text()
    with pytest.warns(dem.RenamedWarning, match=r"rolling_k_ms -> k_ms, rolling_k_gs -> k_gs$"):
        s = compare.load_scenario(_written(tmp_path, text.replace(
            'rolling = "elastic_plastic"', 'rolling = "none"\nrolling_k_ms = 10.0\nrolling_k_gs = 20.0')))
    assert (s.dem.k_ms, s.dem.k_gs) == (10.0, 20.0)
    # a bad value under an older name is located under the name written
    with pytest.warns(dem.RenamedWarning), pytest.raises(
            ValueError, match=r"\[dem\] friction \(the DEM's mu\): mu = -0\.5; expected a value "
                              r"in \[0\.0, 10\.0\]$"):
        compare.load_scenario(_written(tmp_path, text.replace("friction = 0.5", "friction = -0.5")))


def _written(tmp_path, text):
    f = tmp_path / "s.toml"
    f.write_text(text)
    return f


def test_older_tolerance_names_are_read_as_the_new(tmp_path):
    """[compare] frac_GS and frac_MS, the tolerances' names before the
    rename: read as sliding_fraction and microslip_fraction with one line."""
    f = _written(tmp_path, PAPER + "\n[compare]\nfrac_GS = 0.2\nfrac_MS = 0.3\n")
    with pytest.warns(dem.RenamedWarning, match=r"s\.toml: \[compare\]: old name\(s\) read as the "
                                                r"new: frac_GS -> sliding_fraction, frac_MS -> "
                                                r"microslip_fraction$"):
        s = compare.load_scenario(f)
    assert s.tolerances == {"sliding_fraction": 0.2, "microslip_fraction": 0.3}
    assert s.tables["compare"] == s.tolerances
