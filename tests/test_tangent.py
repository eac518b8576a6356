"""Tangent moduli vs central finite differences of the quadrature."""

import numpy as np
import pytest

import continuum
from continuum._appendix import coefficients
from continuum_states import PARAM_SETS, random_states


def _fd(p, eps, kappa, h, nu=None):
    """Central differences of the quadrature reference; step h in ε, h/R in κ."""
    n = len(eps)
    L, G = np.zeros((n, 2, 2, 2, 2)), np.zeros((n, 2, 2, 2))
    K, H = np.zeros((n, 2, 2, 2)), np.zeros((n, 2, 2))

    def q(e, k):
        return continuum.stress(p, e, k, nu=nu, method="quadrature")

    for e in range(2):
        for l in range(2):
            d = np.zeros((2, 2))
            d[e, l] = h
            sp, sm = q(eps + d, kappa), q(eps - d, kappa)
            L[..., e, l] = (sp.sigma - sm.sigma) / (2 * h)
            G[..., e, l] = (sp.couple - sm.couple) / (2 * h)
    hk = h / p.R
    for l in range(2):
        d = np.zeros(2)
        d[l] = hk
        sp, sm = q(eps, kappa + d), q(eps, kappa - d)
        K[..., l] = (sp.sigma - sm.sigma) / (2 * hk)
        H[..., l] = (sp.couple - sm.couple) / (2 * hk)
    return L, K, G, H


def assert_tangent_matches_differences(p, eps, kappa, smooth_share: float,
                                       step: float = 1e-7) -> None:
    """continuum.tangent against Richardson-extrapolated central differences of
    the stress at the states (eps, kappa) whose regions are all wider than
    0.02 rad (at least ``smooth_share`` of them; with a force distribution,
    the regions of every level).

    Near a tangent root a region of width w appears or vanishes; σ is then C¹
    but its second derivative grows like 1/w, so a finite difference of step h
    is not accurate unless h ≪ w². Such states are left to
    test_boundary_term_is_needed-style checks.  Differences: truncation O(h⁴),
    rounding ~1e-9; steps h = ``step`` and step/2 (a force level x_j sees the
    step h/x_j, so a distribution needs step ∝ its smallest level).  The natural size of each block (its value for full
    microslip contact, with the closure's α kn, α kt) is a floor where a block
    is small: 1e-3 of it for L and H; 5e-2 for K and G, which vanish by
    symmetry at κ = 0, where the differences are rounding noise of ~2e-9 of
    that size (an absolute error bound of 5e-9 of the natural size there)."""
    reg = continuum.regions(p, eps, kappa)
    width = reg.upper - reg.lower                       # (n, K), or (n, J, K) with J levels
    smooth = np.where(width > 0, width, np.inf).reshape(len(eps), -1).min(-1) > 0.02
    assert smooth.mean() > smooth_share
    eps, kappa = eps[smooth], kappa[smooth]
    t = continuum.tangent(p, eps, kappa)
    coarse, fine = _fd(p, eps, kappa, step), _fd(p, eps, kappa, step / 2)
    a = continuum.a_factor(p.nu0, p.R)
    kn, kt = p.kn_eff, p.kt_eff
    natural = {"L": a * 2 * p.R * max(kn, kt), "K": a * 2 * p.R**2 * kt,
               "G": a * 2 * p.R**2 * (kt + p.mu * kn),
               "H": a * 2 * p.R * (max(p.k_ms, p.k_gs) + p.R**2 * kt)}
    for name, mine, c, f in zip("LKGH", (t.L, t.K, t.G, t.H), coarse, fine):
        ref = (4 * f - c) / 3
        axes = tuple(range(1, mine.ndim))
        floor = (5e-2 if name in "KG" else 1e-3) * natural[name]
        level = np.maximum(np.abs(ref).max(axis=axes), floor)
        err = np.abs(mine - ref).max(axis=axes) / level
        assert err.max() < 1e-7, (name, err.max(), int(err.argmax()))
    # the boundary terms matter: loss of contact with κ ≠ 0 and k_GS ≠ k_MS
    assert (t.regions.modes == continuum.NC).any()


@pytest.mark.parametrize("k", range(len(PARAM_SETS)))
def test_tangent_equals_finite_differences(k):
    p = PARAM_SETS[k]
    e1, c1 = random_states(p, 60, seed=500 + k)
    e2, c2 = random_states(p, 60, seed=600 + k, curvature=False)
    assert_tangent_matches_differences(p, np.concatenate([e1, e2]), np.concatenate([c1, c2]),
                                       0.8)


def test_boundary_term_is_needed():
    # rolling moment jumps from 2 k_GS R κ·n to 0 where contact is lost
    p = continuum.paper_params(k_gs=800.0, k_ms=800.0)
    eps = np.diag([0.04, -0.01])
    kappa = np.array([1.5, 0.5])
    t = continuum.tangent(p, eps, kappa)
    G = (4 * _fd(p, eps[None], kappa[None], 5e-8)[2] - _fd(p, eps[None], kappa[None], 1e-7)[2]) / 3
    interior = (coefficients(p, t.regions.bounds, t.regions.modes).Gc
                * continuum.a_factor(p.nu0, p.R))
    np.testing.assert_allclose(t.G, G[0], rtol=1e-8, atol=1e-8 * abs(G).max())
    assert abs(interior - G[0]).max() > 1e-2 * abs(G).max()


def assert_nu_derivative_matches_differences(p, eps, kappa, nu: float = 0.2,
                                             h: float = 1e-6) -> None:
    """The tangent's ∂σ/∂ν and ∂μ/∂ν against central differences (step h) of
    the quadrature stress at ν."""
    t = continuum.tangent(p, eps, kappa, nu=nu)
    sp = continuum.stress(p, eps, kappa, nu=nu + h, method="quadrature")
    sm = continuum.stress(p, eps, kappa, nu=nu - h, method="quadrature")
    np.testing.assert_allclose(t.dsigma_dnu, (sp.sigma - sm.sigma) / (2 * h), rtol=1e-7,
                               atol=1e-7 * abs(t.dsigma_dnu).max())
    np.testing.assert_allclose(t.dcouple_dnu, (sp.couple - sm.couple) / (2 * h), rtol=1e-7,
                               atol=1e-7 * abs(t.dcouple_dnu).max())


def test_nu_derivative():
    p = PARAM_SETS[2]
    assert_nu_derivative_matches_differences(p, *random_states(p, 20, seed=9))


def test_isotropic_elastic_moduli_closed_form():
    # at ε = 0, χ = χ* = 0 all contacts stick: L = a(ν) (2R/π)∫[kn nnnn + kt (δ nn − nnnn)]
    # ∫ n_a n_b n_c n_d dθ = π/4 (δδ + δδ + δδ), ∫ n n = π δ
    p = continuum.paper_params()
    t = continuum.tangent(p, np.zeros((2, 2)), np.zeros(2))
    a, d = continuum.a_factor(p.nu0, p.R), np.eye(2)
    sym4 = (np.einsum("ab,el->abel", d, d) + np.einsum("ae,bl->abel", d, d)
            + np.einsum("al,be->abel", d, d)) * np.pi / 4
    expected = a * 2 * p.R / np.pi * (p.kn * sym4 + p.kt * (np.pi * np.einsum("ae,bl->abel", d, d)
                                                           - sym4))
    np.testing.assert_allclose(t.L, expected, rtol=1e-13, atol=1e-6)
    # H = a (2R/π)(k_MS + R² kt) π δ ;  K = G = 0
    np.testing.assert_allclose(t.H, a * 2 * p.R * (p.k_ms + p.R**2 * p.kt) * d, rtol=1e-13)
    np.testing.assert_allclose([abs(t.K).max(), abs(t.G).max()], 0, atol=1e-8)


BATCH_PARAMS = PARAM_SETS + [
    PARAM_SETS[1].replace(alpha_n=0.93, alpha_t=0.82),                    # affinity closure
    continuum.paper_params(nu0=0.12, coordination="jamming", mu=0.5, k_gs=250.0, k_ms=250.0,
                           alpha_n=0.9, alpha_t=0.7),                     # + jamming law
]


@pytest.mark.parametrize("k", range(len(BATCH_PARAMS)))
def test_batched_tangent_equals_the_one_state_tangent(k):
    """continuum.tangent over a stack of states (leading axes (4, 10)) is, state
    by state, the tangent of that state alone: every block, σ, μ, ∂/∂ν and the
    regions (to 1e-14 of each block's size at that state; the mode codes equal)."""
    p = BATCH_PARAMS[k]
    eps, kappa = random_states(p, 40, seed=800 + k)
    nu = p.nu0 + np.random.default_rng(900 + k).uniform(-0.01, 0.01, 40)
    batch = continuum.tangent(p, eps.reshape(4, 10, 2, 2), kappa.reshape(4, 10, 2),
                              nu.reshape(4, 10))
    fields = ("L", "K", "G", "H", "dsigma_dnu", "dcouple_dnu", "sigma", "couple")
    for i in range(40):
        one = continuum.tangent(p, eps[i], kappa[i], nu[i])
        at = np.unravel_index(i, (4, 10))
        for name in fields:
            got, want = getattr(batch, name)[at], getattr(one, name)
            scale = max(np.abs(want).max(), 1e-300)
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-14 * scale, err_msg=name)
        np.testing.assert_allclose(batch.regions.bounds[at], one.regions.bounds, rtol=0,
                                   atol=1e-14 * 2 * np.pi)
        np.testing.assert_array_equal(batch.regions.modes[at], one.regions.modes)
