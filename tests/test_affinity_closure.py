"""The non-affine contact-kinematics closure (ModelParams alpha_n, alpha_t):
Δu^n = α_n 2R ε n n, Δu^t = α_t 2R(ε t n − R n κ) in place of (2.4), (2.6).

Checked: validation; the closed form (2.13)–(2.14) with α_n kn, α_t kt in
its coefficients against the quadrature of the scaled contact laws; the
isotropic microslip limit with its moduli derived by hand; what a common
α = α_n = α_t is and is not (a strain scaled by α, except for the rolling
moments); the tangent moduli against finite differences; the scenario tables.
(α = 1 reproducing the paper's model bit for bit is the job of every other
continuum test, which runs unchanged.)
"""

import math

import numpy as np
import pytest

import continuum
from compare.workbench import scenario_from_dict
from continuum_states import (PARAM_SETS, agreement, closed_and_quadrature, random_states,
                              state_levels)
from test_tangent import assert_tangent_matches_differences

ALPHAS = [(0.94, 0.85), (1.3, 0.6), (0.5, 1.7)]


@pytest.mark.parametrize("value, allowed", [(0.0, "> 0"), (-0.5, "> 0"), (math.inf, "finite"),
                                            (math.nan, "finite"), ("1", "real number")])
@pytest.mark.parametrize("field", ["alpha_n", "alpha_t"])
def test_bad_affinity_is_named(field, value, allowed):
    with pytest.raises(ValueError) as err:
        continuum.paper_params(**{field: value})
    msg = str(err.value)
    assert msg.startswith(f"{field} = {value!r}") and allowed in msg and "\n" not in msg


def test_affinity_defaults_to_one():
    p = continuum.paper_params()
    assert (p.alpha_n, p.alpha_t, p.kn_eff, p.kt_eff) == (1.0, 1.0, p.kn, p.kt)
    q = p.replace(alpha_n=0.94, alpha_t=0.85)
    assert (q.kn_eff, q.kt_eff) == (0.94 * p.kn, 0.85 * p.kt)


@pytest.mark.parametrize("alpha", ALPHAS)
@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_closed_form_equals_quadrature_with_affinities(k, alpha):
    p = PARAM_SETS[k].replace(alpha_n=alpha[0], alpha_t=alpha[1])
    parts = [random_states(p, 150, seed=700 + k, symmetric=True, curvature=False),
             random_states(p, 150, seed=800 + k)]
    eps, kappa, closed, ref = closed_and_quadrature(p, parts)
    assert set(np.unique(ref.regions.modes)) == {0, 1, 2, 3}
    # as test_stress: Gauss–Legendre (48 nodes) on each mode interval integrates the
    # trigonometric polynomials of degree ≤ 6 in θ to rounding (~1e-14 of the level), so
    # the two agree to 1e-10 of each state's own level (floors where σ or μ vanish)
    s_level, m_level = state_levels(p, ref)
    assert agreement(closed.sigma, ref.sigma, s_level).max() < 1e-10
    assert agreement(closed.couple, ref.couple, m_level).max() < 1e-10
    # and the closure changes the answer: the same states at α = 1 differ at O(1 − α)
    plain = continuum.stress(PARAM_SETS[k], eps, kappa, method="closed")
    assert agreement(closed.sigma, plain.sigma, s_level).max() > 1e-2


@pytest.mark.parametrize("method", ["closed", "quadrature"])
@pytest.mark.parametrize("alpha", ALPHAS)
def test_isotropic_microslip_moduli(alpha, method):
    # χ = χ* = 0, every contact sticking (|ε|, R|κ| ~ 5e-4 against μ|f0|/(2R α_t kt) ≥
    # 7e-3 and |f0|/(2R α_n kn) ≥ 1.9e-2, checked below through the modes): with
    # ∫nn dθ = πδ, ∫nnnn dθ = π/4 (δδ + δδ + δδ), ∫ t⊗n dθ = π(e2⊗e1 − e1⊗e2) and
    # a = (1 − ν)N/(2πR), the increment over σ0 = a f0 δ is exactly
    #   Δσ = K tr ε δ + 2G dev(sym ε) + 2 a R α_t kt skew ε,   μ = 2 a R (k_MS + R² α_t kt) κ,
    #   K = a R α_n kn = (1 − ν)N α_n kn/(2π)  (the normal springs only),
    #   G = a R (α_n kn + α_t kt)/2 = (1 − ν)N (α_n kn + α_t kt)/(4π).
    p = continuum.paper_params(m_angle=0.7, alpha_n=alpha[0], alpha_t=alpha[1])
    rng = np.random.default_rng(42)
    eps = rng.normal(size=(20, 2, 2)) * 5e-4
    kappa = rng.normal(size=(20, 2)) * 5e-4 / p.R
    s = continuum.stress(p, eps, kappa, method=method)
    assert np.all(s.regions.modes == continuum.MS)
    nu, N = p.nu0, continuum.coordination_number(p.nu0)
    a = (1 - nu) * N / (2 * math.pi * p.R)
    K = (1 - nu) * N * alpha[0] * p.kn / (2 * math.pi)
    G = (1 - nu) * N * (alpha[0] * p.kn + alpha[1] * p.kt) / (4 * math.pi)
    d = np.eye(2)
    tr = np.trace(eps, axis1=-2, axis2=-1)[:, None, None]
    sym = 0.5 * (eps + np.swapaxes(eps, -1, -2))
    skew = 0.5 * (eps - np.swapaxes(eps, -1, -2))
    dsigma = K * tr * d + 2 * G * (sym - 0.5 * tr * d) + 2 * a * p.R * alpha[1] * p.kt * skew
    couple = 2 * a * p.R * (p.k_ms + p.R**2 * alpha[1] * p.kt) * kappa
    # Δσ (~1e4 N/m) is compared after removing σ0 (~9e5 N/m), to 1e-12 of its own size:
    # σ0's rounding, a few 1e-16 |σ0|, is ~1e-14 |Δσ|
    scale = np.abs(dsigma).max()
    np.testing.assert_allclose(s.sigma - a * p.f_initial * d, dsigma, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(s.couple, couple, rtol=0, atol=1e-12 * np.abs(couple).max())
    # the tangent at the same states is the same linear map
    t = continuum.tangent(p, eps, kappa)
    L = np.einsum("...abel,...el->...ab", t.L, eps)
    np.testing.assert_allclose(L, dsigma, rtol=0, atol=1e-12 * scale)


def test_normal_transition_angle_moves_with_alpha_n_only():
    # m = x1, ε = diag(e1, e2), χ* = 0:  f^n = f0 + 2R α_n kn (e1 cos²θ + e2 sin²θ) = 0 at
    #   cos²θ* = (−f0/(2R α_n kn) − e2)/(e1 − e2),   independent of α_t
    e1, e2 = 0.04, -0.01
    eps = np.diag([e1, e2])
    for a_n, a_t in ((1.0, 1.0), (0.8, 1.3), (0.8, 0.5), (1.2, 1.0)):
        p = continuum.paper_params(m_angle=0.0, alpha_n=a_n, alpha_t=a_t)
        c2 = (-p.f_initial / (2 * p.R * a_n * p.kn) - e2) / (e1 - e2)
        t1 = math.acos(math.sqrt(c2))
        expected = np.sort([t1, math.pi - t1, math.pi + t1, 2 * math.pi - t1])
        got = np.sort(continuum.transition_angles(p, eps, np.zeros(2))[0])
        # single-harmonic roots in closed form: rounding only
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    # the numbers: cos²θ* = 0.7 at α_n = 1, 0.825 at α_n = 0.8 (contact lost over a
    # narrower fan about m: the softer normal response opens fewer contacts)
    np.testing.assert_allclose([(0.025 - e2) / (e1 - e2), (0.025 / 0.8 - e2) / (e1 - e2)],
                               [0.7, 0.825], rtol=1e-14)


@pytest.mark.parametrize("k", [1, 2])
def test_common_alpha_is_a_scaled_strain_except_for_the_rolling_moments(k):
    # α_n = α_t = α scales Δu^n, Δu^t exactly as the state (αε, ακ) of the affine model
    # does, and f_initial enters both unscaled: the contact forces, the regions and σ
    # are those of (αε, ακ).  The rolling moments M = 2kRκ·n (2.11)–(2.12) are not
    # scaled, so μ = μ_forces(αε, ακ) + μ_roll(αε, ακ)/α, the rolling part read as the
    # difference to k_GS = k_MS = 0 (the modes do not depend on k_GS, k_MS).  The moduli:
    # L(α; ε, κ) = α L(1; αε, ακ), ∂σ/∂κ likewise.
    alpha = 0.8
    p1 = PARAM_SETS[k]
    pa = p1.replace(alpha_n=alpha, alpha_t=alpha)
    p0 = p1.replace(k_gs=0.0, k_ms=0.0)
    eps, kappa = random_states(p1, 200, seed=900 + k)
    s = continuum.stress(pa, eps, kappa)
    ref, bare = continuum.stress(p1, alpha * eps, alpha * kappa), continuum.stress(
        p0, alpha * eps, alpha * kappa)
    np.testing.assert_array_equal(s.regions.modes, ref.regions.modes)
    # the two routes round differently (α·2R·ε against 2R·(αε)): 1e-11 of the level
    s_level = np.maximum(np.abs(ref.sigma).max(axis=(-1, -2)), 1e-6 * abs(p1.f_initial) / p1.R)
    m_level = np.maximum(np.abs(s.couple).max(-1), 1e-4 * p1.R * s_level)
    assert agreement(s.sigma, ref.sigma, s_level).max() < 1e-11
    expected = bare.couple + (ref.couple - bare.couple) / alpha
    assert agreement(s.couple, expected, m_level).max() < 1e-11
    # not the scaled strain: the rolling moments differ at O(1 − α)
    assert agreement(s.couple, ref.couple, m_level).max() > 1e-2
    ta, t1 = continuum.tangent(pa, eps, kappa), continuum.tangent(p1, alpha * eps, alpha * kappa)
    L_level = continuum.a_factor(p1.nu0, p1.R) * 2 * p1.R * max(p1.kn, p1.kt)
    np.testing.assert_allclose(ta.L, alpha * t1.L, rtol=0, atol=1e-11 * L_level)
    np.testing.assert_allclose(ta.K, alpha * t1.K, rtol=0, atol=1e-11 * L_level * p1.R)


@pytest.mark.parametrize("alpha", [(0.94, 0.85), (0.5, 1.7)])
@pytest.mark.parametrize("k", [1, 3])
def test_tangent_equals_finite_differences_with_affinities(k, alpha):
    # as test_tangent.test_tangent_equals_finite_differences, with α ≠ 1
    p = PARAM_SETS[k].replace(alpha_n=alpha[0], alpha_t=alpha[1])
    e1, c1 = random_states(p, 40, seed=1000 + k)
    e2, c2 = random_states(p, 40, seed=1100 + k, curvature=False)
    assert_tangent_matches_differences(p, np.concatenate([e1, e2]), np.concatenate([c1, c2]),
                                       0.7)


MODEL = dict(R=0.005, nu0=0.2, chi=0.0, chi_star=0.0, phi=0.0, f_initial=-1e4, kn=4e7,
             kt=4e7, mu=0.5, k_gs=250.0, k_ms=250.0, m_angle=math.pi / 2)


def test_model_table_accepts_the_affinities():
    p, _ = continuum.model_scenario_from_dict({"model": {**MODEL, "alpha_n": 0.94,
                                                         "alpha_t": 0.85}})
    assert (p.alpha_n, p.alpha_t) == (0.94, 0.85)
    p, _ = continuum.model_scenario_from_dict({"model": MODEL})
    assert (p.alpha_n, p.alpha_t) == (1.0, 1.0)
    with pytest.raises(ValueError, match=r"^x.toml: \[model\] alpha_t = -1"):
        continuum.model_scenario_from_dict({"model": {**MODEL, "alpha_t": -1}}, where="x.toml")
    with pytest.raises(ValueError, match=r"\[model\] alpha_n = '1': expected a number"):
        continuum.model_scenario_from_dict({"model": {**MODEL, "alpha_n": "1"}})
    # the paired format reads [model] through continuum
    sc = scenario_from_dict({"model": {**MODEL, "alpha_n": 0.9}}, name="t")
    assert (sc.params.alpha_n, sc.params.alpha_t) == (0.9, 1.0)
