"""The [material] table of paired scenarios (one material, written once),
the shipped like-for-like scenarios, the sweep over the shared material,
and the record of every model input's source."""

from __future__ import annotations

import dataclasses
import math
import tomllib

import numpy as np
import pandas as pd
import pytest

import continuum
import dem
from compare.workbench._runs import _variants
from compare.workbench._scenario import (MATERIAL_NAMES, SCENARIO_DIR, dump_scenario,
                                         load_scenario, model_inputs, scenario_from_dict)

LFL = (SCENARIO_DIR / "like-for-like.toml").read_text()


def _tables(text):
    return tomllib.loads(text)


@pytest.mark.parametrize("name, mu", [("like-for-like", 0.5), ("like-for-like-mu01", 0.1)])
def test_like_for_like_scenarios_are_one_material(name, mu):
    """The shipped configuration: the paper's springs and radius on both
    sides, the DEM's confining stress equal to the model's isotropic stress
    (so kn/p ≈ 46), the model's rolling law with the same numbers on
    both sides, ν0, χ, m, f_initial calibrated, the moduli probe, 2000 disks
    to 10 %."""
    s = load_scenario(name)
    p, d = s.params, s.dem
    assert (p.R, d.radius) == (0.005, 0.005)
    assert (p.kn, p.kt, d.kn, d.kt) == (4e7, 4e7, 4e7, 4e7) and d.contact_law == "spring"
    assert (p.mu, d.mu) == (mu, mu)
    assert d.rolling == "ms_gs" and (p.k_ms, p.k_gs, d.k_ms, d.k_gs) == (250.0,) * 4
    # the model's isotropic stress at the scenario's f_initial = −R kn/20, ν0 = 0.2: with
    # χ = χ* = 0, (1.2) gives −σ11 = a(ν0) |f_initial|, a of (2.15): 86.496/m · 1e4 N =
    # 8.6496e5 N/m, the DEM's p to 4e-5
    sigma = continuum.stress(p, np.zeros((2, 2)), np.zeros(2)).sigma
    closed = float(continuum.a_factor(p.nu0, p.R)) * abs(p.f_initial)
    assert -sigma[0, 0] == pytest.approx(closed, rel=1e-12)
    assert closed == pytest.approx(d.confining_pressure, rel=1e-4)
    assert d.kn / d.confining_pressure == pytest.approx(46.24, abs=0.01)
    # the rolling spring below kt r_min² keeps the time step the contact springs'
    # (r_min = 2 R̄/(1 + radius ratio) = 4 mm: 640 N·m)
    r_min = 2 * d.radius / (1 + d.radius_ratio)
    assert d.k_ms <= d.kt * r_min ** 2 and d.kt * r_min ** 2 == pytest.approx(640.0)
    assert s.calibrate == ("nu0", "chi", "m", "f_initial") and s.moduli
    assert (d.n_particles, d.axial_strain_max) == (2000, 0.10)
    # the two differ in μ only
    a, b = (_tables((SCENARIO_DIR / f"{n}.toml").read_text())
            for n in ("like-for-like", "like-for-like-mu01"))
    a["material"].pop("mu"), b["material"].pop("mu")
    assert a == b


def test_the_paper_pairing_keeps_its_different_values():
    """Only the radius is shared; each side keeps its own friction, the
    model its springs and rolling stiffnesses against the rigid DEM."""
    s = load_scenario("paper")
    assert s.tables["material"] == {"radius": 0.005}
    assert (s.params.mu, s.dem.mu, s.dem.contact_law) == (0.1, 0.5, "rigid")
    assert (s.params.k_ms, s.params.R, s.dem.radius) == (1700.0, 0.005, 0.005)
    text = (SCENARIO_DIR / "paper.toml").read_text()
    assert "deliberately" in text and "[material] holds only what they truly share" in text


def test_material_reaches_both_sides_under_their_names():
    tables = {"material": {"radius": 0.004, "mu": 0.3, "kn": 2e7, "kt": 1e7, "k_ms": 100.0,
                           "k_gs": 50.0, "density": 2000.0},
              "model": {"nu0": 0.2, "chi": 0.0, "chi_star": 0.0, "phi": 0.0,
                        "f_initial": -1e4, "m_angle": math.pi / 2},
              "dem": {"contact_law": "spring", "rolling": "ms_gs", "n_particles": 300}}
    s = scenario_from_dict(tables, name="t")
    for key, (field, dem_field) in MATERIAL_NAMES.items():
        v = tables["material"][key]
        assert getattr(s.dem, dem_field) == v
        if field is not None:
            assert getattr(s.params, field) == v
    # continuum alone reads [material] too
    params, _ = continuum.model_scenario_from_dict(tables, where="t")
    assert params == s.params


@pytest.mark.parametrize("side, key, material", [
    ("dem", "rolling_k_ms", "k_ms"), ("dem", "k_ms", "k_ms"), ("dem", "mu", "mu"),
    ("dem", "friction", "mu"), ("model", "mu", "mu"), ("model", "k_gs", "k_gs"), ("dem", "R", "radius"),
    ("dem", "density", "density"), ("model", "density", "density"),
])
def test_a_value_given_twice_names_both_places(side, key, material):
    t = _tables(LFL)
    t[side][key] = 1.0
    with pytest.raises(ValueError) as err:
        scenario_from_dict(t, name="f.toml")
    msg = str(err.value)
    assert msg.startswith(f"f.toml: {material} is given twice, [material] {material} = ")
    assert f"and [{side}] {key} = 1.0;" in msg


def test_a_range_error_of_a_material_value_names_the_material_key():
    t = _tables(LFL)
    t["material"]["mu"] = -0.5
    with pytest.raises(ValueError, match=r"^f.toml: \[material\] mu \(the model's mu\): mu = -0\.5 "
                                         r"is out of range; allowed: mu ≥ 0$"):
        scenario_from_dict(t, name="f.toml")
    t["material"]["mu"] = 0.5
    t["material"]["density"] = -1.0  # the DEM's only
    with pytest.raises(ValueError, match=r"^f.toml: \[material\] density \(the DEM's density\): "
                                         r"density = -1\.0"):
        scenario_from_dict(t, name="f.toml")


def test_sweeping_the_material_sets_both_sides():
    s = load_scenario("like-for-like")
    variants = _variants(s, {"material.mu": [0.1, 0.5], "dem.confining_pressure": [8.65e5, 8.65e4]})
    got = [(v.params.mu, v.dem.mu, v.dem.confining_pressure) for _, _, v in variants]
    assert got == [(0.1, 0.1, 8.65e5), (0.1, 0.1, 8.65e4), (0.5, 0.5, 8.65e5), (0.5, 0.5, 8.65e4)]
    # on the paper pairing, whose sides keep their own μ, the shared μ is a value given twice
    with pytest.raises(ValueError, match=r"mu is given twice, \[material\] mu = 0\.3 and \[model\] mu"):
        _variants(load_scenario("paper"), {"material.mu": [0.3]})


def test_dump_scenario_round_trips_a_calibrated_scenario(tmp_path):
    s = load_scenario("like-for-like")
    f = tmp_path / "again.toml"
    f.write_text(dump_scenario(s.tables))
    t = load_scenario(f)
    assert (t.params, t.dem, t.calibrate, t.moduli, t.biaxial) == (
        s.params, s.dem, s.calibrate, s.moduli, s.biaxial)


def test_model_inputs_record_every_source():
    """Planted: a calibration table of ν0, χ, m, f_initial (m under its key,
    set as m_angle); the rest from the paper (R, kn, kt, χ*, φ) or the
    scenario's own choice (μ, k_GS, k_MS: the paper does not state them)."""
    s = load_scenario("like-for-like")
    cal = pd.DataFrame([("nu0", 0.12, 0.003, "void"), ("chi", 0.05, 0.02, "fabric"),
                        ("m", 1.4, 0.1, "direction"), ("f_initial", -9000.0, 50.0, "force")],
                       columns=["parameter", "value", "value_se", "measure"])
    ran = s.params.replace(nu0=0.12, chi=0.05, m_angle=1.4, f_initial=-9000.0)
    t = model_inputs(s, ran, cal).set_index("parameter")
    numeric = [f.name for f in dataclasses.fields(continuum.ModelParams)
               if f.name not in ("coordination", "force_distribution", "force_table")]
    jam = ["z_c", "z0", "phi_c", "beta"]
    # (2.16), one force per direction: no jamming inputs, no force levels
    assert list(t.index) == [n for n in numeric if n not in jam + ["force_levels"]]
    tj = model_inputs(s, ran.replace(coordination="jamming", z0=3.0,
                                     force_distribution="exponential")).set_index("parameter")
    assert list(tj.index) == numeric and set(tj.loc[jam, "source"]) == {"default"}
    assert tj.loc["force_levels", ["value", "source"]].tolist() == [32, "default"]
    assert tj.loc["z0", "value"] == 3.0 and tj.loc["z0", "scenario_value"] == s.params.z0
    src = t["source"].to_dict()
    assert {k for k, v in src.items() if v == "calibrated"} == {"nu0", "chi", "m_angle", "f_initial"}
    assert {k for k, v in src.items() if v == "paper"} == {"R", "kn", "kt", "chi_star", "phi"}
    assert {k for k, v in src.items() if v == "scenario"} == {"mu", "k_gs", "k_ms"}
    assert (t.loc["m_angle", "value"], t.loc["m_angle", "value_se"], t.loc["m_angle", "measure"],
            t.loc["m_angle", "scenario_value"]) == (1.4, 0.1, "direction", math.pi / 2)
    assert t.loc["R", "entry"] == "[material] radius" and t.loc["nu0", "entry"] == "[model] nu0"
    assert t.loc["mu", "dem_value"] == 0.5 and np.isnan(t.loc["nu0", "dem_value"])
    assert np.isnan(t.loc["mu", "value_se"])
    # the paper pairing: the rigid DEM has no kn, and its rolling law is not the model's
    p = load_scenario("paper")
    t = model_inputs(p, p.params).set_index("parameter")
    assert np.isnan(t.loc["kn", "dem_value"]) and np.isnan(t.loc["k_ms", "dem_value"])
    assert t.loc["f_initial", "source"] == "paper" and t.loc["mu", "entry"] == "[model] mu"


def test_a_pairing_that_shares_nothing_has_an_empty_material_table():
    t = _tables((SCENARIO_DIR / "paper.toml").read_text())
    t.pop("material")
    t["model"]["R"] = 0.005
    t["dem"]["radius_mean"] = 0.004
    with pytest.raises(ValueError, match=r"^f.toml: no \[material\] table \(an older scenario "
                                         r"format\): .* add one \(empty if the sides share "
                                         r"nothing\)$"):
        scenario_from_dict(t, name="f.toml")
    t["material"] = {}
    with pytest.warns(dem.RenamedWarning, match=r"^f.toml: \[dem\]: old name\(s\) read as the new: "
                                                r"radius_mean -> radius$"):
        s = scenario_from_dict(t, name="f.toml")
    assert (s.params.R, s.dem.radius) == (0.005, 0.004)


def test_continuum_reads_only_its_own_tables():
    """continuum's loader reads [material], [model] and [biaxial]: the
    paired format's [dem] and [compare] are the workbench's, not read (a
    value there that compare refuses does not stop the model), while a
    misspelt table or key of the model's is still an error; continuum
    exports no TOML helper of the workbench."""
    t = _tables(LFL)
    t["dem"]["n_particles"] = "many"
    t["compare"]["no_such_tolerance"] = 1.0
    params, opts = continuum.model_scenario_from_dict(t, where="f.toml")
    assert params == load_scenario("like-for-like").params and opts == t["biaxial"]
    with pytest.raises(ValueError, match=r"^f.toml: \[dem\]: n_particles = 'many'; expected "
                                         r"an integer$"):
        scenario_from_dict(t, name="f.toml")
    t = _tables(LFL)
    t["biaxal"] = t.pop("biaxial")
    with pytest.raises(ValueError, match=r"^f.toml: unknown table\(s\) \['biaxal'\]"):
        continuum.model_scenario_from_dict(t, where="f.toml")
    for helper in ("merge_material", "material_table", "located_error", "check_table_types",
                   "SCENARIO_TABLES"):
        assert helper not in continuum.__all__ and not hasattr(continuum, helper)
