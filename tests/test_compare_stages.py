"""Stage measures of the model and the DEM in one layout, and their scores."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

import compare
import continuum


def _stage_tables(params, eps, nu, n_theta=721):
    """Stage tables of one state built from continuum's public contact law
    (θ from x1), like continuum.biaxial's."""
    th = np.linspace(0.0, 2 * np.pi, n_theta)
    th_m = th - params.m_angle
    fn, ft, _, mode = continuum.contact_forces(params, th_m, eps, np.zeros(2))
    names = np.array(continuum.MODE_NAMES)[mode]
    phi = np.where(names == "NC", 0.0,
                   continuum.contact_density(params, th_m, continuum.coordination_number(nu)))
    sigma = continuum.stress(params, eps, np.zeros(2), nu=nu).sigma
    forces = pd.DataFrame({"stage": 1, "theta": th, "fn": fn, "ft": ft, "mode": names, "phi": phi})
    states = pd.DataFrame([{"stage": 1, "nu": nu, "sigma11": sigma[0, 0], "sigma22": sigma[1, 1]}])
    return SimpleNamespace(stages={"forces": forces, "states": states})


def test_model_stage_at_rest_is_the_initial_anisotropy():
    """At ε = 0 the model's Φ and f^n are the initial distributions (1.3),
    (2.3): Φ ∝ 1 + χ cos 2θ_m, f^n = f_i (1 + χ* cos(2θ_m + φ)).  The
    estimators return a_c = χ along m (θ_c = 90° from x1), f0 = f_i,
    a_n = χ*, θ_n = m − φ/2, Z = N(ν0), all contacts sticking, exactly
    (trigonometric polynomials on a uniform periodic grid)."""
    p = dataclasses.replace(continuum.paper_params(), chi=0.2, chi_star=0.15, phi=0.4)
    r = compare.model_stages(_stage_tables(p, np.zeros((2, 2)), p.nu0)).iloc[0]
    assert r["a_c"] == pytest.approx(0.2, abs=1e-12)
    assert r["theta_c"] == pytest.approx(np.pi / 2, abs=1e-12)
    assert r["f0"] == pytest.approx(p.f_initial, rel=1e-12)
    assert r["a_n"] == pytest.approx(0.15, abs=1e-12)
    assert r["theta_n"] == pytest.approx(float(compare.wrap_axial(np.pi / 2 - 0.2)), abs=1e-12)
    assert r["a_t"] == pytest.approx(0.0, abs=1e-12)
    assert r["Z"] == pytest.approx(float(continuum.coordination_number(p.nu0)), rel=1e-12)
    assert (r["frac_MS"], r["frac_GS"]) == (pytest.approx(1.0, abs=1e-12), 0.0)
    assert r["nu"] == p.nu0


def test_model_stress_ratio_obeys_stress_force_fabric():
    """Coaxial (φ = 0) second-order Φ and f^n, no f^t: the model's stress
    (2.8) from continuum.stress gives q/p = (a_c + a_n)/(2 + a_c a_n)
    exactly (Rothenburg & Bathurst), with a_c, a_n from the estimators."""
    p = dataclasses.replace(continuum.paper_params(), chi=0.2, chi_star=0.15, phi=0.0)
    r = compare.model_stages(_stage_tables(p, np.zeros((2, 2)), p.nu0)).iloc[0]
    assert r["stress_ratio"] == pytest.approx((0.2 + 0.15) / (2 + 0.2 * 0.15), rel=1e-12)


@pytest.mark.parametrize("closed", [True, False])
def test_model_mode_fractions_with_transitions_between_grid_points(closed):
    """Planted: uniform Φ = 4/(2π), MS on (45.25°, 134.75°) and its opposite,
    GS elsewhere, transitions halfway between the 0.5° grid points (where the
    trapezoid rule of a step function is exact): frac_MS = 2 · 89.5° / 360°,
    on the grid closed at 2π and on the open one (periodic closure)."""
    th = np.linspace(0.0, 2 * np.pi, 721)
    if not closed:
        th = th[:-1]
    deg = np.degrees(th) % 180.0
    mode = np.where((deg > 45.25) & (deg < 134.75), "MS", "GS+")
    forces = pd.DataFrame({"stage": 2, "theta": th, "phi": np.full(th.size, 4 / (2 * np.pi)),
                           "fn": -1.0 + 0 * th, "ft": 0 * th, "mode": mode})
    states = pd.DataFrame([{"stage": 2, "nu": 0.2, "sigma11": -1.0, "sigma22": -3.0}])
    r = compare.model_stages(SimpleNamespace(stages={"forces": forces, "states": states})).iloc[0]
    assert r["frac_MS"] == pytest.approx(2 * 89.5 / 360.0, rel=1e-12)
    assert r["frac_MS"] + r["frac_GS"] == pytest.approx(1.0, rel=1e-12)
    assert r["stress_ratio"] == pytest.approx(0.5, rel=1e-12)  # (−1 + 3)/(1 + 3)


def test_model_stages_refuse_tables_without_density():
    forces = pd.DataFrame({"stage": [1, 1, 1], "theta": [0.0, 1.0, 2.0], "fn": [-1.0] * 3,
                           "ft": [0.0] * 3, "mode": ["MS"] * 3})
    states = pd.DataFrame([{"stage": 1, "nu": 0.2, "sigma11": -1.0, "sigma22": -1.0}])
    with pytest.raises(ValueError, match="phi"):
        compare.model_stages(SimpleNamespace(stages={"forces": forces, "states": states}))


def _rows(**kw):
    base = {"stage": 1, "a_c": 0.2, "theta_c": 0.3, "se_a_c": 0.0, "se_theta_c": 0.0}
    base.update(kw)
    return pd.DataFrame([base])


def test_phasor_and_angle_errors():
    """Axial angles: 89° vs −89° are 2° apart; the phasor error of equal
    amplitudes a at an angle difference δ is 2a sin δ (chord of the circle
    of radius a at the doubled angle 2δ)."""
    d = _rows(theta_c=math.radians(89.0))
    m = _rows(theta_c=math.radians(-89.0))
    t = compare.score_stages(d, m).set_index("measure")
    assert t.loc["theta_c", "error"] == pytest.approx(math.radians(2.0), rel=1e-12)
    assert t.loc["fabric", "error"] == pytest.approx(2 * 0.2 * math.sin(math.radians(2.0)), rel=1e-12)


def test_z_score_and_pass():
    """err = τ with σ = 0 gives z = 1, score e^{-1/2}, passed; err = τ with
    σ = τ gives z = 1/√2; twice τ fails."""
    tau = compare.DEFAULT_TOLERANCES["Z"]
    m = _rows(Z=4.0)
    for dz, se, z in ((tau, 0.0, 1.0), (2 * tau, 0.0, 2.0)):
        t = compare.score_stages(_rows(Z=4.0 + dz), m).set_index("measure").loc["Z"]
        assert t["z"] == pytest.approx(z, rel=1e-12)
        assert t["score"] == pytest.approx(math.exp(-z * z / 2), rel=1e-12)
        assert t["passed"] == (z <= 1.0)
    # the DEM's standard error widens the tolerance of a phasor
    d = _rows(a_c=0.2 + 0.05, se_a_c=0.05)
    t = compare.score_stages(d, _rows()).set_index("measure").loc["fabric"]
    assert t["sigma"] == pytest.approx(0.05 / math.sqrt(2), rel=1e-12)  # se_θ = 0: one component
    assert t["z"] == pytest.approx(0.05 / math.sqrt(0.05 ** 2 + 0.05 ** 2 / 2), rel=1e-12)


def test_angle_skipped_below_the_noise_floor():
    """A DEM amplitude below 3 √(π/N) (= 3 √(π/2) SE(a)) has no direction."""
    se = 0.05
    d = _rows(a_c=2.5 * math.sqrt(math.pi / 2) * se, se_a_c=se, se_theta_c=1.0)
    t = compare.score_stages(d, _rows()).set_index("measure")
    assert math.isnan(t.loc["theta_c", "error"]) and t.loc["theta_c", "passed"] is None
    assert np.isfinite(t.loc["fabric", "error"])
    # nor has an isotropic model (a = 0 up to rounding) against a resolved DEM
    d = _rows(a_c=0.2, se_a_c=0.01, se_theta_c=0.02)
    t = compare.score_stages(d, _rows(a_c=1e-17)).set_index("measure")
    assert math.isnan(t.loc["theta_c", "error"])
    assert t.loc["fabric", "error"] == pytest.approx(0.2, rel=1e-12)


def test_bad_score_input_names_what_is_wrong():
    with pytest.raises(ValueError, match="unknown tolerance names"):
        compare.score_stages(_rows(), _rows(), tolerances={"fabrik": 0.1})
    with pytest.raises(ValueError, match="stage 2 of the DEM has no model row"):
        compare.score_stages(_rows(stage=2), _rows())


def test_model_force_anisotropy_undefined_beyond_unit_fabric():
    """Contacts only within ±30° of x2 (a second-order fit a_c > 1): the
    weights of the force estimator change sign, so the force measures are
    NaN while the fabric is still reported: a_c = 2 |∫Φ e^{2iθ}| / ∫Φ =
    2 sin(2·30°)/(2·30° in rad) for a uniform Φ on the cone and its opposite."""
    th = np.linspace(0.0, 2 * np.pi, 721)
    deg = np.degrees(th) % 180.0
    on = (deg > 60.25) & (deg < 119.75)  # ±29.75° about 90°, edges between grid points
    forces = pd.DataFrame({"stage": 2, "theta": th, "phi": np.where(on, 1.0, 0.0),
                           "fn": np.where(on, -1.0, 0.0), "ft": 0 * th,
                           "mode": np.where(on, "MS", "NC")})
    states = pd.DataFrame([{"stage": 2, "nu": 0.2, "sigma11": -1.0, "sigma22": -3.0}])
    r = compare.model_stages(SimpleNamespace(stages={"forces": forces, "states": states})).iloc[0]
    half = math.radians(29.75)
    # trapezoid of the step = exact integral over the cone (edges halfway between points);
    # of the smooth e^{2iθ} factor up to O(Δθ²)
    assert r["a_c"] == pytest.approx(2 * math.sin(2 * half) / (2 * half), rel=1e-4)
    assert r["a_c"] > 1.0
    assert all(math.isnan(r[k]) for k in ("f0", "a_n", "theta_n", "a_t", "theta_t"))
