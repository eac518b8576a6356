"""Stress and couple stress: isotropic limit, closed form vs quadrature vs
scipy.integrate.quad, continuity across mode changes, objectivity."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

import continuum
from continuum_states import (PARAM_SETS, agreement, closed_and_quadrature, random_states,
                              state_levels)


def test_isotropic_limit_paper_values():
    p = continuum.paper_params()
    for method in ("closed", "quadrature"):
        s = continuum.stress(p, np.zeros((2, 2)), np.zeros(2), method=method)
        # σ = a(ν) f_initial δ: (1 − ν)/(πR) · f0 · N/2 with N(0.2) = 3.39670
        expected = (1 - 0.2) / (math.pi * p.R) * p.f_initial * continuum.coordination_number(0.2) / 2
        np.testing.assert_allclose(s.sigma, expected * np.eye(2), rtol=1e-13, atol=1e-7)
        np.testing.assert_allclose(expected, -8.6496e5, rtol=1e-5)
        np.testing.assert_allclose(s.couple, 0.0, atol=1e-9)
        np.testing.assert_allclose(s.n_active, continuum.coordination_number(0.2), rtol=1e-14)


@pytest.mark.parametrize("k", range(len(PARAM_SETS)))
def test_closed_form_equals_quadrature_on_random_states(k):
    p = PARAM_SETS[k]
    parts = [random_states(p, 300, seed=100 + k, symmetric=True, curvature=False),
             random_states(p, 300, seed=200 + k, curvature=False),
             random_states(p, 300, seed=300 + k)]
    eps, kappa, closed, ref = closed_and_quadrature(p, parts)
    # the sample exercises every mode and the loss of contact
    assert set(np.unique(ref.regions.modes)) == {0, 1, 2, 3}
    assert (ref.n_active < continuum.coordination_number(p.nu0) * 0.99).sum() > 50
    # each relative to its own level in the state, with floors where it vanishes (state_levels)
    s_level, m_level = state_levels(p, ref)
    assert agreement(closed.sigma, ref.sigma, s_level).max() < 1e-10
    assert agreement(closed.couple, ref.couple, m_level).max() < 1e-10


@pytest.mark.parametrize("k", [1, 2, 3])
def test_quadrature_equals_scipy_quad(k):
    p = PARAM_SETS[k]
    eps, kappa = random_states(p, 8, seed=7 + k)
    ref = continuum.stress(p, eps, kappa, method="quadrature")
    N = continuum.coordination_number(p.nu0)

    def integrand(theta, i, comp):
        fn, ft, M, _ = continuum.contact_forces(p, np.array([theta]), eps[i], kappa[i])
        n, t = continuum.directions(p, np.array([theta]))
        f = fn[:, None] * n + ft[:, None] * t
        a, b = comp
        if b is None:     # couple (1.2): M n_a + R e_bf3 f_b n_a n_f
            val = M[0] * n[0, a] + p.R * (f[0, 0] * n[0, 1] - f[0, 1] * n[0, 0]) * n[0, a]
        else:             # stress (1.1): f_a n_b
            val = f[0, a] * n[0, b]
        return (1 - p.nu0) / (math.pi * p.R) * val * continuum.contact_density(p, theta, N)

    for i in range(len(eps)):
        cuts = ref.regions.bounds[i][1:-1]
        s_tol = 1e-10 * abs(ref.sigma[i]).max()
        m_tol = 1e-10 * max(abs(ref.couple[i]).max(), 1e-6 * abs(p.f_initial))
        for comp in [(0, 0), (0, 1), (1, 0), (1, 1), (0, None), (1, None)]:
            tol = s_tol if comp[1] is not None else m_tol
            q = quad(integrand, 0, 2 * np.pi, args=(i, comp), points=cuts, limit=200,
                     epsabs=0.1 * tol, epsrel=1e-13)[0]
            mine = ref.sigma[i][comp] if comp[1] is not None else ref.couple[i][comp[0]]
            np.testing.assert_allclose(mine, q, rtol=1e-10, atol=tol)


def _onset(p, path, mode, lo, hi):
    """Bisection for the path parameter s at which `mode` first appears."""
    def present(s):
        return continuum.regions(p, path(s), np.zeros(2)).mode_widths()[mode] > 0
    assert not present(lo) and present(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if present(mid) else (mid, hi)
    return hi


@pytest.mark.parametrize("method", ["closed", "quadrature"])
@pytest.mark.parametrize("case", ["loss of contact", "gross slip"])
def test_stress_is_continuous_across_a_mode_change(method, case):
    if case == "loss of contact":   # lateral extension at fixed axial compression
        p = continuum.paper_params(mu=0.3)
        path = lambda s: np.diag([s, -0.002])  # noqa: E731
        s_star = _onset(p, path, continuum.NC, 0.0, 0.05)
        # with ε22 fixed, contact is lost along x1 when f0 + 2R kn s = 0
        np.testing.assert_allclose(s_star, -p.f_initial / (2 * p.R * p.kn), rtol=1e-12)
    else:                           # axial compression until gross slip starts
        p = continuum.paper_params(mu=0.05)
        path = lambda s: np.diag([0.0, -s])  # noqa: E731
        s_star = _onset(p, path, continuum.GS_PLUS, 0.0, 0.01)
    d = 1e-9 * s_star
    st = continuum.stress(p, np.stack([path(s_star - d), path(s_star + d), path(s_star + 1e3 * d)]),
                          np.zeros(2), method=method)
    # no finite jump: the change over 2d is 2d times the slope (measured over 1000 d)
    slope = abs(st.sigma[2] - st.sigma[1]).max() / (1e3 * d - d)
    jump = abs(st.sigma[1] - st.sigma[0]).max()
    assert jump < 3 * slope * 2 * d + 1e-13 * abs(st.sigma[0]).max()


@pytest.mark.parametrize("method", ["closed", "quadrature"])
def test_objectivity(method):
    base = PARAM_SETS[1]
    eps, kappa = random_states(base, 40, seed=11)
    for psi in (0.7, -2.2, math.pi / 2):
        Q = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
        rotated = base.replace(m_angle=base.m_angle + psi)
        s0 = continuum.stress(base, eps, kappa, method=method)
        s1 = continuum.stress(rotated, Q @ eps @ Q.T, kappa @ Q.T, method=method)
        np.testing.assert_allclose(s1.sigma, Q @ s0.sigma @ Q.T, rtol=1e-10,
                                   atol=1e-10 * abs(s0.sigma).max())
        np.testing.assert_allclose(s1.couple, s0.couple @ Q.T, rtol=1e-10,
                                   atol=1e-10 * abs(s0.couple).max())


def test_batch_shapes_and_nu():
    p = continuum.paper_params()
    eps = np.zeros((3, 4, 2, 2))
    eps[..., 1, 1] = np.linspace(-0.001, -0.01, 12).reshape(3, 4)
    s = continuum.stress(p, eps, np.zeros(2), nu=0.15)
    assert s.sigma.shape == (3, 4, 2, 2) and s.couple.shape == (3, 4, 2)
    single = continuum.stress(p, eps[1, 2], np.zeros(2), nu=0.15)
    np.testing.assert_allclose(s.sigma[1, 2], single.sigma, rtol=1e-15)
    # σ ∝ a(ν) at fixed strain
    s2 = continuum.stress(p, eps, np.zeros(2), nu=0.25)
    np.testing.assert_allclose(s2.sigma, s.sigma * continuum.a_factor(0.25, p.R)
                               / continuum.a_factor(0.15, p.R), rtol=1e-13)


def test_bad_arguments():
    p = continuum.paper_params()
    with pytest.raises(ValueError, match=r"eps.shape = \(3,\); expected \(..., 2, 2\)"):
        continuum.stress(p, np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match=r"kappa.shape = \(3,\); expected \(..., 2\)"):
        continuum.stress(p, np.zeros((2, 2)), np.zeros(3))
    with pytest.raises(ValueError, match="nu = 0.5 is out of range"):
        continuum.stress(p, np.zeros((2, 2)), np.zeros(2), nu=0.5)
    with pytest.raises(ValueError, match="method = 'exact'; allowed"):
        continuum.stress(p, np.zeros((2, 2)), np.zeros(2), method="exact")
    with pytest.raises(ValueError, match="eps contains non-finite"):
        continuum.stress(p, np.full((2, 2), np.nan), np.zeros(2))


@pytest.mark.parametrize("method", ["closed", "quadrature"])
def test_couple_stress_is_continuous_where_contact_is_lost_with_curvature(method):
    # the rolling moment jumps where contact is lost, so μ is continuous but starts like
    # √(s − s*) (the lost sector widens like √): |Δμ| over ±d must shrink at least like √d
    p = continuum.paper_params(mu=0.3, k_gs=600.0, k_ms=900.0)
    kappa = np.array([0.8, -1.3])
    path = lambda s: np.array([[s, 0.0005], [0.0, -0.002]])  # noqa: E731
    lo, hi = 0.0, 0.06
    nc = lambda s: continuum.regions(p, path(s), kappa).mode_widths()[continuum.NC] > 0  # noqa: E731
    assert not nc(lo) and nc(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if nc(mid) else (mid, hi)
    jumps = []
    for d in (1e-4, 1e-6, 1e-8):
        st = continuum.stress(p, np.stack([path(hi * (1 - d)), path(hi * (1 + d))]), kappa,
                              method=method)
        jumps.append(abs(st.couple[1] - st.couple[0]).max())
    assert jumps[0] > 0
    for d, jump in zip((1e-6, 1e-8), jumps[1:]):
        assert jump <= 2 * jumps[0] * np.sqrt(d / 1e-4)


def test_coordination_override_is_a_scalar_factor():
    """coordination=N replaces N(ν) in Φ and a = (1 − ν)N/(2πR): σ, μ and
    n_active scale by (1 − ν)N / ((1 − ν)N(ν)) = N/N(ν); None is N(ν)."""
    p = continuum.paper_params(chi=0.2, mu=0.3)
    eps = np.array([[0.003, 0.001], [0.001, -0.012]])
    kappa = np.array([2.0, -4.0])
    for method in ("closed", "quadrature"):
        ref = continuum.stress(p, eps, kappa, 0.2, method=method)
        same = continuum.stress(p, eps, kappa, 0.2, method=method, coordination=None)
        np.testing.assert_array_equal(same.sigma, ref.sigma)
        s = continuum.stress(p, eps, kappa, 0.2, method=method, coordination=4.5)
        ratio = 4.5 / float(continuum.coordination_number(0.2))
        np.testing.assert_allclose(s.sigma, ratio * ref.sigma, rtol=1e-13)
        np.testing.assert_allclose(s.couple, ratio * ref.couple, rtol=1e-13)
        np.testing.assert_allclose(s.n_active, ratio * ref.n_active, rtol=1e-13)
    # the factor itself: a = (1 − ν)N/(2πR) at N = 4.5, ν = 0.15, in the isotropic state
    s = continuum.stress(p, np.zeros((2, 2)), np.zeros(2), 0.15, coordination=4.5)
    a = (1 - 0.15) * 4.5 / (2 * np.pi * p.R)
    # isotropic: σ = (1 − ν)/(πR) ∫ f_init n⊗n Φ dθ = (a/π) ∫ f_init n⊗n (1 + χ cos 2θ) dθ,
    # trace (a/π) f_init 2π
    assert float(np.trace(s.sigma)) == pytest.approx(2 * a * p.f_initial, rel=1e-13)


def test_coordination_given_frees_nu_from_the_range_of_2_16():
    """With N given, ν only enters a = (1 − ν)N/(2πR): a ν below the range of
    (2.16) (where N(ν) > 6) is allowed, a ν outside [0, 1) is not, and
    without N the range of (2.16) still holds."""
    p = continuum.paper_params()
    nu = continuum.NU_RANGE[0] - 0.02
    s = continuum.stress(p, np.zeros((2, 2)), np.zeros(2), nu, coordination=4.5)
    a = (1 - nu) * 4.5 / (2 * np.pi * p.R)
    assert float(np.trace(s.sigma)) == pytest.approx(2 * a * p.f_initial, rel=1e-13)
    with pytest.raises(ValueError, match="0 ≤ N"):
        continuum.stress(p, np.zeros((2, 2)), np.zeros(2), nu)
    with pytest.raises(ValueError, match="0 ≤ nu < 1"):
        continuum.stress(p, np.zeros((2, 2)), np.zeros(2), 1.0, coordination=4.5)
