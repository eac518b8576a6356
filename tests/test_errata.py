"""Evidence for docs/ERRATA.md: each printed form against the quadrature,
and the corrected form used by the code."""

from types import SimpleNamespace

import numpy as np
from scipy.integrate import quad

import continuum
from continuum._appendix import coefficients, w_functions
from continuum_states import PARAM_SETS, random_states


def _printed_w3(p, x, y):
    """w3 exactly as printed: the term 3χχ*(sin(φ − 2y) − sin(π − 2x))."""
    c, cs, ph = p.chi, p.chi_star, p.phi
    return (12 * (2 - c + (c - 1) * cs * np.cos(ph)) * (y - x) + 12 * (c - 1) * (np.sin(2 * y)
            - np.sin(2 * x)) + 3 * c * cs * (np.sin(ph - 2 * y) - np.sin(np.pi - 2 * x))
            + 6 * cs * (2 - c) * (np.sin(ph + 2 * y) - np.sin(ph + 2 * x))
            - 3 * c * (np.sin(4 * y) - np.sin(4 * x))
            + 3 * cs * (c - 1) * (np.sin(ph + 4 * y) - np.sin(ph + 4 * x))
            - c * cs * (np.sin(ph + 6 * y) - np.sin(ph + 6 * x))) / 48


def test_E1_w3_typo():
    p = continuum.paper_params(chi=0.5, chi_star=0.5, phi=0.6)
    x, y = 0.2, 1.4

    def integrand(t):
        return (1 + p.chi * np.cos(2 * t)) * (1 + p.chi_star * np.cos(2 * t + p.phi)) * np.sin(t) ** 2

    exact = quad(integrand, x, y, epsabs=1e-14, epsrel=1e-13)[0]
    np.testing.assert_allclose(w_functions(p, np.array([x, y]))[2, 0], exact, rtol=1e-14)
    assert abs(_printed_w3(p, x, y) - exact) > 1e-3 * abs(exact)
    # the typo is invisible when χχ* = 0 (the paper's own case χ = χ* = 0)
    q = continuum.paper_params(chi=0.0, chi_star=0.5, phi=0.6)
    np.testing.assert_allclose(_printed_w3(q, x, y), w_functions(q, np.array([x, y]))[2, 0], rtol=1e-14)


def _with_contact(p, eps, kappa):
    """Quadrature reference (σ, μ), regions, ε, κ of the states that have any contact."""
    ref = continuum.stress(p, eps, kappa, method="quadrature")
    keep = np.abs(ref.sigma).max(axis=(1, 2)) > 0
    reg = continuum.Regions(ref.regions.bounds[keep], ref.regions.modes[keep])
    return SimpleNamespace(sigma=ref.sigma[keep], couple=ref.couple[keep]), reg, eps[keep], kappa[keep]


def test_E2_R_term_has_a_free_alpha():
    # reading (2.13)'s R_αβj ε_αj with α summed gives a non-objective, wrong stress;
    # the integrand f^t t_α n_β = 2R kt ε_sj n_j (δ_sα − n_s n_α) n_β gives R_βj ε_αj
    p = PARAM_SETS[1]
    eps, kappa = random_states(p, 2000, seed=21, curvature=False)
    ref, reg, eps, kappa = _with_contact(p, eps, kappa)
    c = coefficients(p, reg.bounds, reg.modes)
    a = continuum.a_factor(p.nu0, p.R)
    common = c.P + np.einsum("zabmn,zmn->zab", c.Q, eps) + np.einsum("zabsj,zsj->zab", c.S, eps)
    free = a[..., None, None] * (common + np.einsum("zbj,zaj->zab", c.R, eps))
    summed = a[..., None, None] * (common + np.einsum("zbj,zaj->zb", c.R, eps)[:, None, :])
    level = np.abs(ref.sigma).max(axis=(1, 2))
    assert (np.abs(free - ref.sigma).max(axis=(1, 2)) / level).max() < 1e-10
    # docs/ERRATA.md: median 9 %, 95th percentile 33 %
    err = np.abs(summed - ref.sigma).max(axis=(1, 2)) / level
    np.testing.assert_allclose([np.median(err), np.percentile(err, 95)], [0.09, 0.33], rtol=0.06)


def test_E3_odd_terms_missing_from_2_13_and_2_14():
    p = PARAM_SETS[1]
    eps, kappa = random_states(p, 2000, seed=22)
    ref, reg, eps, kappa = _with_contact(p, eps, kappa)       # 6 states have no contact
    c = coefficients(p, reg.bounds, reg.modes)
    a = continuum.a_factor(p.nu0, p.R)
    sig_printed = a[..., None, None] * (c.P + np.einsum("zabmn,zmn->zab", c.Q, eps)
                                       + np.einsum("zbj,zaj->zab", c.R, eps)
                                       + np.einsum("zabsj,zsj->zab", c.S, eps))
    mu_printed = a[..., None] * np.einsum("zap,zp->za", c.T, kappa)       # (2.14)
    closed = continuum.stress(p, eps, kappa)
    s_level = np.abs(ref.sigma).max(axis=(1, 2))
    m_level = np.abs(ref.couple).max(-1)
    err_sig = np.abs(sig_printed - ref.sigma).max(axis=(1, 2)) / s_level
    err_mu = np.abs(mu_printed - ref.couple).max(-1) / m_level
    # printed: the table of docs/ERRATA.md (median / 95th percentile); corrected: rounding
    np.testing.assert_allclose([np.median(err_sig), np.percentile(err_sig, 95)], [7.5e-3, 0.146],
                               rtol=0.03)
    np.testing.assert_allclose([np.median(err_mu), np.percentile(err_mu, 95)], [3.3e-2, 0.65],
                               rtol=0.03)
    assert (np.abs(closed.sigma - ref.sigma).max(axis=(1, 2)) / s_level).max() < 1e-10
    assert (np.abs(closed.couple - ref.couple).max(-1) / m_level).max() < 1e-10
    # with κ = 0 the regions are symmetric under θ → θ + π and the printed form is complete
    eps0, k0 = random_states(p, 100, seed=23, curvature=False)
    r0 = continuum.regions(p, eps0, k0)
    c0 = coefficients(p, r0.bounds, r0.modes)
    scale = np.abs(c0.T).max()
    np.testing.assert_allclose([abs(c0.U).max(), abs(c0.Gc).max(), abs(c0.Pc).max()], 0,
                               atol=1e-12 * scale)
