"""The measures on model samples (compare.density_sample, compare.model_sample:
the midpoint rule on a uniform periodic grid) of analytic densities (exact up
to quadrature error), and against the same measures on DEM samples drawn from
the same densities (one formula, so they agree within the sampling error)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.special import iv

import compare
import continuum
import dem

Z = 4.2  # contacts per particle, ∫Φ dθ


def second_order(th, a, theta0, b=0.0, theta4=0.0):
    return Z / (2 * np.pi) * (1 + a * np.cos(2 * (th - theta0)) + b * np.cos(4 * (th - theta4)))


def von_mises(th, kappa, theta0):
    """Φ ∝ exp(κ cos 2(θ − θ0)), ∫Φ = Z: not second order; ⟨e^{2ikθ}⟩ =
    I_k(κ)/I_0(κ) e^{2ikθ0}."""
    return Z * np.exp(kappa * np.cos(2 * (th - theta0))) / (2 * np.pi * iv(0, kappa))


def axial_diff(a, b):
    return float(compare._angles.wrap_axial(a - b))


def pair_snapshot(theta, fn=None, ft=None):
    m = theta.size
    p = pd.DataFrame({"id": np.arange(2 * m), "x": np.zeros(2 * m), "y": np.zeros(2 * m),
                      "r": np.full(2 * m, 0.005)})
    c = pd.DataFrame({"i": np.arange(0, 2 * m, 2), "j": np.arange(1, 2 * m, 2),
                      "nx": np.cos(theta), "ny": np.sin(theta),
                      "fn": -np.ones(m) if fn is None else fn,
                      "ft": np.zeros(m) if ft is None else ft,
                      "mode": np.full(m, "MS"), "kind": np.full(m, "particle")})
    return dem.Snapshot(p, c)


def grid(k=720):
    return (np.arange(k) + 0.5) * 2 * np.pi / k


def test_model_fabric_of_a_trigonometric_density_is_exact():
    """Φ with a second- and a fourth-order term: a_c = a, θ_c = θ0, a4 = b/2,
    F = ½ I + (a/4) R(θ0), Z = ∫Φ.  The midpoint rule on K = 90 uniform
    points is exact for trigonometric polynomials of degree < 90: rounding
    only (1e-13)."""
    a, theta0, b, theta4 = 0.35, -0.6, 0.2, 0.3
    f = compare.fabric(compare.density_sample(second_order(grid(90), a, theta0, b, theta4)))
    assert f.a_c == pytest.approx(a, abs=1e-13)
    assert f.theta_c == pytest.approx(theta0, abs=1e-13)
    assert f.a4 == pytest.approx(b / 2, abs=1e-13)
    assert f.a6 == pytest.approx(0.0, abs=1e-13)
    assert f.Z == pytest.approx(Z, abs=1e-13)
    c2, s2 = np.cos(2 * theta0), np.sin(2 * theta0)
    np.testing.assert_allclose(f.F, 0.5 * np.eye(2) + a / 4 * np.array([[c2, s2], [s2, -c2]]),
                               atol=1e-13)
    assert (f.noise_floor, f.a_c_se, f.n_contacts) == (0.0, 0.0, 0)
    assert np.isnan(f.Z_mech)


def test_model_fabric_of_von_mises_density():
    """a_c = 2 I1(κ)/I0(κ), a4 = I2(κ)/I0(κ).  Uniform grid of 128 points:
    the midpoint rule converges geometrically for analytic periodic
    integrands, error < 1e-13 here."""
    kappa, theta0 = 0.8, 1.1
    f = compare.fabric(compare.density_sample(lambda t: von_mises(t, kappa, theta0)))
    assert f.a_c == pytest.approx(2 * iv(1, kappa) / iv(0, kappa), abs=1e-13)
    assert f.a4 == pytest.approx(iv(2, kappa) / iv(0, kappa), abs=1e-13)
    assert f.theta_c == pytest.approx(theta0, abs=1e-13)
    assert f.Z == pytest.approx(Z, abs=1e-13)


def test_model_force_anisotropy_is_exact_for_second_order_densities():
    """Φ = (Z/2π) w with w = 1 + a_c cos 2(θ − θ_c): the inverse-density
    weights make every average a plain mean over θ, so f0, a_n, θ_n, a_t,
    θ_t of the force functions come back exactly (midpoint rule exact on
    the degree-≤6 trigonometric integrands with K = 72; 1e-12)."""
    a_c, theta_c, f0, a_n, theta_n, a_t, theta_t = 0.3, 1.2, -850.0, 0.45, 1.0, 0.15, 1.4
    th = grid(72)
    fn = f0 * (1 + a_n * np.cos(2 * (th - theta_n)))
    ft = -f0 * a_t * np.sin(2 * (th - theta_t))
    r = compare.force_anisotropy(compare.density_sample(second_order(th, a_c, theta_c), fn, ft))
    assert r.f0 == pytest.approx(f0, rel=1e-12)
    assert (r.a_n, r.theta_n) == (pytest.approx(a_n, abs=1e-12), pytest.approx(theta_n, abs=1e-12))
    assert (r.a_t, r.theta_t) == (pytest.approx(a_t, abs=1e-12), pytest.approx(theta_t, abs=1e-12))
    assert (r.a_c, r.theta_c) == (pytest.approx(a_c, abs=1e-12), pytest.approx(theta_c, abs=1e-12))
    assert r.a_n_se == 0.0 and np.isinf(r.n_independent)
    # the stress–force–fabric relation on the model's own coefficients
    assert compare.q_over_p_from_anisotropy(r.a_c, r.a_n, r.a_t) == \
        pytest.approx((a_c + a_n + a_t) / (2 + a_c * a_n), abs=1e-12)


def test_model_and_dem_estimators_agree_on_a_sample_of_the_same_density():
    """Contacts drawn from a von Mises Φ (not second order, so the weights
    are only approximately inverse densities) with directional forces: the
    measures of a DEM sample of 20 000 contacts and of the model sample of Φ
    are the same formulas, so they agree within 4 of the DEM's SEs."""
    rng = np.random.default_rng(17)
    kappa, theta0, m = 0.7, 0.4, 20000
    th_s = 0.5 * rng.vonmises(2 * theta0, kappa, m)     # density ∝ exp(κ cos 2(θ − θ0))
    fn_of = lambda t: -900.0 * (1 + 0.4 * np.cos(2 * (t - 0.9)) + 0.1 * np.cos(4 * t))  # noqa: E731
    ft_of = lambda t: 900.0 * 0.1 * np.sin(2 * (t - 0.2))  # noqa: E731
    noise = rng.gamma(3.0, 1 / 3.0, m)
    s = compare.dem_sample(pair_snapshot(th_s, fn_of(th_s) * noise,
                                         ft_of(th_s) + rng.normal(0, 100.0, m)))
    dem_fab, dem_f = compare.fabric(s), compare.force_anisotropy(s)
    ms = compare.density_sample(lambda t: von_mises(t, kappa, theta0), fn_of, ft_of)
    mod_fab, mod_f = compare.fabric(ms), compare.force_anisotropy(ms)
    assert abs(dem_fab.a_c - mod_fab.a_c) < 4 * dem_fab.a_c_se
    assert abs(axial_diff(dem_fab.theta_c, mod_fab.theta_c)) < 4 * dem_fab.theta_c_se
    assert abs(dem_f.a_n - mod_f.a_n) < 4 * dem_f.a_n_se
    assert abs(axial_diff(dem_f.theta_n, mod_f.theta_n)) < 4 * dem_f.theta_n_se
    assert abs(dem_f.a_t - mod_f.a_t) < 4 * dem_f.a_t_se
    assert abs(axial_diff(dem_f.theta_t, mod_f.theta_t)) < 4 * dem_f.theta_t_se
    # f0: relative SE ≈ CV/√N = 0.58/141 = 0.4 %; 2 % is 5σ
    assert dem_f.f0 == pytest.approx(mod_f.f0, rel=0.02)
    # the direction density on the same bins (Z = 1 for the pairs)
    dd = compare.direction_density(s, bins=24)
    md = compare.direction_density(compare.density_sample(lambda t: von_mises(t, kappa, theta0) / Z),
                                   bins=24)
    np.testing.assert_array_equal(dd.theta, md.theta)
    assert np.max(np.abs(dd.density - md.density) / dd.density_se) < 4.5   # 24 bins, P(any > 4.5σ) = 2e-4


def test_model_direction_density_bin_averages_and_modes():
    """720 nodes, 20 per 10° bin, none on a bin edge: each bin holds the
    midpoint rule of ∫_bin Φ, error ≤ (h²/24) max|Φ''| = 3.4e-6 for
    h = 0.5°, Φ'' ≤ 4aZ/2π; tolerance 1e-5.  Mode labels switching at 45°
    (a cell boundary of the grid) give exact mode fractions per bin."""
    a, theta0 = 0.4, 0.25
    s = compare.density_sample(lambda t: second_order(t, a, theta0),
                               mode=lambda t: np.where(np.cos(2 * t) > 0, "MS", "GS+"))
    d = compare.direction_density(s, bins=36, by_mode=True)
    assert np.sum(d.density) * d.bin_width == pytest.approx(Z, rel=1e-12) and d.Z == pytest.approx(Z)
    expect = Z / (2 * np.pi) * (1 + a * np.sin(d.bin_width) / d.bin_width
                                * np.cos(2 * (d.theta - theta0)))
    np.testing.assert_allclose(d.density, expect, rtol=0, atol=1e-5)
    np.testing.assert_allclose(d.by_mode["MS"] + d.by_mode["GS+"], d.density, rtol=1e-12)
    deg = np.round(np.degrees(d.theta)).astype(int)
    inside = (deg % 180 < 45) | (deg % 180 > 135)
    np.testing.assert_allclose(d.mode_fraction["MS"], np.where(inside, 1.0, 0.0), atol=1e-12)
    assert d.counts is None and d.density_se is None


def test_model_sample_counts_the_active_contacts():
    """The model's sample at a state with no-contact sectors (paper
    parameters, ε22 = −0.3: contacts only near the compression axis): Σ w
    is ∫Φ over the contact regions of continuum's closed form (n_active) up
    to the midpoint rule's error at the 4 region edges (≤ max Φ · h/2 each);
    at rest it is N(ν0) exactly; q/p of continuum.stress."""
    p = continuum.paper_params()
    eps = np.diag([0.05, -0.3])
    s = compare.model_sample(p, eps)
    st = continuum.stress(p, eps, np.zeros(2), p.nu0)
    h = 2 * np.pi / compare.sources.MODEL_GRID
    phi_max = float(continuum.coordination_number(p.nu0)) / (2 * np.pi) * (1 + abs(p.chi))
    assert 0 < s.total < float(continuum.coordination_number(p.nu0))
    assert abs(s.total - float(st.n_active)) <= 4 * phi_max * h / 2
    assert s.q_over_p == pytest.approx(float(compare.q_over_p(st.sigma[0, 0], st.sigma[1, 1])))
    assert s.q_over_p > 0   # axial compression
    rest = compare.model_sample(p, np.zeros((2, 2)))
    assert rest.total == pytest.approx(float(continuum.coordination_number(p.nu0)), rel=1e-12)


def test_density_sample_inputs_are_checked():
    th = grid(16)
    with pytest.raises(ValueError, match="negative"):
        compare.density_sample(np.cos(th))
    with pytest.raises(ValueError, match="no active direction"):
        compare.density_sample(np.zeros(16))
    with pytest.raises(ValueError, match="like phi"):
        compare.density_sample(np.ones(16), np.ones(15))
