"""Each w-function of the Appendix (and E3's w17–w22) against quad of its integrand."""

import numpy as np
import pytest
from scipy.integrate import quad

import continuum
from continuum._appendix import w_functions

C, S = np.cos, np.sin


def _integrands(p):
    h = lambda t: 1 + p.chi * C(2 * t)  # noqa: E731
    g = lambda t: h(t) * (1 + p.chi_star * C(2 * t + p.phi))  # noqa: E731
    quartic = [lambda t, k=k: h(t) * C(t) ** (4 - k) * S(t) ** k for k in range(5)]
    quadratic = [lambda t, k=k: h(t) * C(t) ** (2 - k) * S(t) ** k for k in range(3)]
    cubic = [lambda t, k=k: h(t) * C(t) ** (3 - k) * S(t) ** k for k in range(4)]
    return ([lambda t, k=k: g(t) * C(t) ** (2 - k) * S(t) ** k for k in range(3)]
            + quartic + quadratic + quartic + [lambda t: g(t) * C(t), lambda t: g(t) * S(t)]
            + cubic)


@pytest.mark.parametrize("chi, chi_star, phi", [(0.0, 0.0, 0.0), (0.37, 0.61, 0.83),
                                                (1.0, 1.0, -2.5), (0.2, 0.0, 1.0)])
def test_w_functions_are_the_integrals(chi, chi_star, phi):
    p = continuum.paper_params(chi=chi, chi_star=chi_star, phi=phi)
    bounds = np.array([0.0, 0.3, 0.3, 2.9, 4.0, 2 * np.pi])
    w = w_functions(p, bounds)
    assert w.shape == (22, 5)
    for i, f in enumerate(_integrands(p)):
        for k in range(5):
            x, y = bounds[k], bounds[k + 1]
            expected = quad(f, x, y, epsabs=1e-13, epsrel=1e-12)[0] if y > x else 0.0
            np.testing.assert_allclose(w[i, k], expected, rtol=1e-11, atol=1e-13,
                                       err_msg=f"w{i + 1} on [{x}, {y}]")


def test_printed_S_is_the_quartic_basis_and_w12_16_equal_w4_8():
    # docs/ERRATA.md, remark on S: an identity of the printed forms, not an erratum
    from continuum._appendix import _basis
    for m_angle in (0.3, 1.1, -2.0, np.pi / 2):
        _, _, B4, _, S4, _ = _basis(m_angle)
        np.testing.assert_allclose(S4, B4, rtol=0, atol=1e-15)
    p = continuum.paper_params(chi=0.6, chi_star=0.4, phi=0.9)
    w = w_functions(p, np.sort(np.random.default_rng(0).uniform(0, 2 * np.pi, 30)))
    np.testing.assert_allclose(w[11:16], w[3:8], rtol=1e-13, atol=1e-15)
