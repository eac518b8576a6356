"""Model scenario files and result directories: contents and clear errors."""

import math

import pytest

from continuum import BiaxialResult, load_model_scenario
from test_biaxial import ROOT


def test_paper_scenario_loads():
    p, opts = load_model_scenario(ROOT / "scenarios" / "paper.toml")
    assert p.m_angle == pytest.approx(math.pi / 2, rel=1e-15) and p.f_initial == -1e4
    assert opts["band_angle_deg"] == 65.0


@pytest.mark.parametrize("text, message", [
    ("[model\nR = 1", "not valid TOML"),
    ("[biaxial]\nd_eps22 = -1e-3\n", r"no \[model\] table"),
    ("[model]\nR = 0.005\n", r"\[model\] lacks \['chi', 'chi_star'"),
    ("[model]\nradius = 0.005\n", r"unknown key\(s\) \['radius'\] in \[model\]"),
])
def test_broken_scenarios_are_named(tmp_path, text, message):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ValueError, match=message) as err:
        load_model_scenario(f)
    assert str(f) in str(err.value)


def test_bad_values_in_a_scenario(tmp_path):
    good = (ROOT / "scenarios" / "paper.toml").read_text()
    f = tmp_path / "s.toml"
    f.write_text(good.replace("mu = 0.1", "mu = -0.1"))
    with pytest.raises(ValueError, match=r"s.toml: \[model\] mu = -0.1 is out of range; allowed: mu ≥ 0"):
        load_model_scenario(f)
    f.write_text(good.replace('nu_form = "exact"', 'nu_form = "linear"'))
    with pytest.raises(ValueError, match=r"\[biaxial\] nu_form = .linear.; expected"):
        load_model_scenario(f)
    f.write_text(good + "\n[biaxial.extra]\n")
    with pytest.raises(ValueError, match="unknown key"):
        load_model_scenario(f)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_model_scenario(tmp_path / "none.toml")


def test_result_directory_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a biaxial result directory"):
        BiaxialResult.load(tmp_path)
    (tmp_path / "result.json").write_text("{ not json")
    with pytest.raises(ValueError, match="corrupted result file"):
        BiaxialResult.load(tmp_path)
    (tmp_path / "result.json").write_text('{"stages": [], "format": "micropolar-dem biaxial v1"}')
    with pytest.raises(ValueError, match=r"another version of continuum\); recompute it with"):
        BiaxialResult.load(tmp_path)
    (tmp_path / "result.json").write_text('{"stages": [], "format": "micropolar-dem biaxial v2"}')
    with pytest.raises(FileNotFoundError, match="history.csv is missing"):
        BiaxialResult.load(tmp_path)


def test_model_progress_bars_have_totals_and_end_complete(capsys):
    """biaxial_from_scenario(progress=True): one bar per stage over its
    increments, with a total from the start (homogeneous: 0.5/1e-3 = 500
    increments to eps22_limit; band: 0.01/2e-3 = 5 to max_band_shear), each
    ending at N/N with N the increments done (the history's rows but the
    isotropic one, the band's rows but its first); progress=False: nothing."""
    import re

    from continuum import biaxial_from_scenario
    params, opts = load_model_scenario(ROOT / "scenarios" / "paper.toml")
    opts = {**opts, "d_eps22": -1e-3, "max_band_shear": 0.01, "bisection_steps": 8}
    r = biaxial_from_scenario(params, opts, progress=True)
    err = capsys.readouterr().err.replace("\r", "\n")
    n_hom, n_band = len(r.history) - 1, len(r.band) - 1
    assert n_hom < 500 and n_band == 5
    assert "model, homogeneous stage:   0%|          | 0/500 [" in err
    assert re.search(rf"model, homogeneous stage: 100%\|[^\n]*\| {n_hom}/{n_hom} \[", err)
    assert re.search(r"model, band stage: 100%\|[^\n]*\| 5/5 \[", err)
    biaxial_from_scenario(params, opts, progress=False)
    assert capsys.readouterr().err == ""
