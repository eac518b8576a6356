"""Stage measures of the model and the DEM in one layout, and their scores."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

import compare
import continuum


def test_model_stage_at_rest_is_the_initial_anisotropy():
    """At ε = 0 the model's Φ and f^n are the initial distributions (1.3),
    (2.3): Φ ∝ 1 + χ cos 2θ_m, f^n = f_i (1 + χ* cos(2θ_m + φ)).  The
    measures of its sample return a_c = χ along m (θ_c = 90° from x1),
    f0 = f_i, a_n = χ*, θ_n = m − φ/2, Z = N(ν0), all contacts sticking,
    exactly (trigonometric polynomials on a uniform periodic grid)."""
    p = dataclasses.replace(continuum.paper_params(), chi=0.2, chi_star=0.15, phi=0.4)
    r = compare.stage_row(compare.model_sample(p, np.zeros((2, 2))), 1)
    assert r["source"] == "model"
    assert r["a_c"] == pytest.approx(0.2, abs=1e-12)
    assert r["theta_c"] == pytest.approx(np.pi / 2, abs=1e-12)
    assert r["f0"] == pytest.approx(p.f_initial, rel=1e-12)
    assert r["a_n"] == pytest.approx(0.15, abs=1e-12)
    assert r["theta_n"] == pytest.approx(float(compare.wrap_axial(np.pi / 2 - 0.2)), abs=1e-12)
    assert r["a_t"] == pytest.approx(0.0, abs=1e-12)
    assert r["Z"] == pytest.approx(float(continuum.coordination_number(p.nu0)), rel=1e-12)
    assert (r["microslip_fraction"], r["sliding_fraction"]) == (pytest.approx(1.0, abs=1e-12), 0.0)
    assert r["nu"] == p.nu0


def test_model_q_over_p_obeys_stress_force_fabric():
    """Coaxial (φ = 0) second-order Φ and f^n, no f^t: the model's stress
    (2.8) from continuum.stress gives q/p = (a_c + a_n)/(2 + a_c a_n)
    exactly (Rothenburg & Bathurst), with a_c, a_n from the estimators."""
    p = dataclasses.replace(continuum.paper_params(), chi=0.2, chi_star=0.15, phi=0.0)
    r = compare.stage_row(compare.model_sample(p, np.zeros((2, 2))), 1)
    assert r["q_over_p"] == pytest.approx((0.2 + 0.15) / (2 + 0.2 * 0.15), rel=1e-12)


def test_model_mode_fractions_with_transitions_between_grid_points():
    """Planted: uniform Φ = 4/(2π), MS on (45.5°, 134.5°) and its opposite,
    GS elsewhere, transitions on cell boundaries of the 0.5° grid (where the
    midpoint rule of a step function is exact): microslip_fraction = 2 · 89° / 360°."""
    s = compare.density_sample(
        np.full(720, 4 / (2 * np.pi)), np.full(720, -1.0),
        mode=lambda t: np.where((np.degrees(t) % 180 > 45.5) & (np.degrees(t) % 180 < 134.5),
                                "MS", "GS+"), nu=0.2, q_over_p=0.5)
    r = compare.stage_row(s, 2)
    assert r["microslip_fraction"] == pytest.approx(2 * 89.0 / 360.0, rel=1e-12)
    assert r["microslip_fraction"] + r["sliding_fraction"] == pytest.approx(1.0, rel=1e-12)
    assert (r["q_over_p"], r["nu"]) == (0.5, 0.2)


def _rows(**kw):
    base = {"stage": 1, "a_c": 0.2, "theta_c": 0.3, "a_c_se": 0.0, "theta_c_se": 0.0}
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
    d = _rows(a_c=0.2 + 0.05, a_c_se=0.05)
    t = compare.score_stages(d, _rows()).set_index("measure").loc["fabric"]
    assert t["error_se"] == pytest.approx(0.05 / math.sqrt(2), rel=1e-12)  # se_θ = 0: one component
    assert t["z"] == pytest.approx(0.05 / math.sqrt(0.05 ** 2 + 0.05 ** 2 / 2), rel=1e-12)


def test_angle_skipped_below_the_noise_floor():
    """A DEM amplitude below 3 √(π/N) (= 3 √(π/2) SE(a)) has no direction."""
    se = 0.05
    d = _rows(a_c=2.5 * math.sqrt(math.pi / 2) * se, a_c_se=se, theta_c_se=1.0)
    t = compare.score_stages(d, _rows()).set_index("measure")
    assert math.isnan(t.loc["theta_c", "error"]) and t.loc["theta_c", "passed"] is None
    assert np.isfinite(t.loc["fabric", "error"])
    # nor has an isotropic model (a = 0 up to rounding) against a resolved DEM
    d = _rows(a_c=0.2, a_c_se=0.01, theta_c_se=0.02)
    t = compare.score_stages(d, _rows(a_c=1e-17)).set_index("measure")
    assert math.isnan(t.loc["theta_c", "error"])
    assert t.loc["fabric", "error"] == pytest.approx(0.2, rel=1e-12)


def test_bad_score_input_names_what_is_wrong():
    with pytest.raises(ValueError, match="unknown tolerance names"):
        compare.score_stages(_rows(), _rows(), tolerances={"fabrik": 0.1})
    with pytest.raises(ValueError, match="stage 2 of the DEM has no model row"):
        compare.score_stages(_rows(stage=2), _rows())


def test_model_force_anisotropy_undefined_beyond_unit_fabric():
    """Contacts only within ±29.5° of x2 (a second-order fit a_c > 1): the
    weights of the force estimator change sign, so the force measures are
    NaN while the fabric is still reported: a_c = 2 |∫Φ e^{2iθ}| / ∫Φ =
    2 sin(2·29.5°)/(2·29.5° in rad) for a uniform Φ on the cone and its
    opposite (cone edges on cell boundaries of the 0.5° grid; the smooth
    factor by the midpoint rule, O(h²))."""
    on = lambda t: (np.degrees(t) % 180 > 60.5) & (np.degrees(t) % 180 < 119.5)  # noqa: E731
    s = compare.density_sample(lambda t: np.where(on(t), 1.0, 0.0), np.full(720, -1.0),
                               nu=0.2, q_over_p=0.5)
    r = compare.stage_row(s, 2)
    half = math.radians(29.5)
    assert r["a_c"] == pytest.approx(2 * math.sin(2 * half) / (2 * half), rel=1e-4)
    assert r["a_c"] > 1.0
    assert all(math.isnan(r[k]) for k in ("f0", "a_n", "theta_n", "a_t", "theta_t"))
