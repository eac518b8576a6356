"""compare.pairing._moduli: the model's tangent as 2D moduli K, G, against closed forms."""

import math

import pytest

from compare.pairing._moduli import compare_moduli, model_moduli

NU_HEX = 1.0 - math.pi / (2.0 * math.sqrt(3.0))


def n_of_nu(nu):
    """(2.16) written out here: N = [36 - 4 pi sqrt3 - pi^2 / (1 - nu)] / (6 - pi sqrt3)."""
    s = math.pi * math.sqrt(3.0)
    return (36.0 - 4.0 * s - math.pi ** 2 / (1.0 - nu)) / (6.0 - s)


@pytest.mark.parametrize("kt", [4e7, 1e7])
def test_hexagonal_void_fraction_gives_the_lattice_moduli(kt):
    # N(nu_hex) = 6: the uniform-strain moduli of the hexagonal lattice
    K, G = model_moduli(kn=4e7, kt=kt, R=0.005, nu=NU_HEX, f_initial=-1e4, mu=0.5)
    assert K == pytest.approx(math.sqrt(3.0) / 2.0 * 4e7, rel=1e-12)
    assert G == pytest.approx(math.sqrt(3.0) / 4.0 * (4e7 + kt), rel=1e-12)


def test_moduli_at_a_random_state_and_independence_of_f_initial_and_mu():
    nu, kn, kt = 0.2, 4e7, 2e7
    K, G = model_moduli(kn=kn, kt=kt, R=0.003, nu=nu, f_initial=-1e4, mu=0.5)
    assert K == pytest.approx((1 - nu) * n_of_nu(nu) * kn / (2 * math.pi), rel=1e-12)
    assert G == pytest.approx((1 - nu) * n_of_nu(nu) * (kn + kt) / (4 * math.pi), rel=1e-12)
    assert model_moduli(kn=kn, kt=kt, R=0.003, nu=nu, f_initial=-1.0, mu=0.01) == pytest.approx((K, G), rel=1e-12)


def test_comparison_ratios_and_errors():
    K_m, G_m = model_moduli(kn=4e7, kt=4e7, R=0.005, nu=0.15, f_initial=-1e3, mu=0.5)
    c = compare_moduli(0.8 * K_m, 0.4 * G_m, K_se=0.01 * K_m, G_se=0.02 * G_m, kn=4e7, kt=4e7,
                       R=0.005, nu=0.15, f_initial=-1e3, mu=0.5, Z=4.1, Z_mech=4.3)
    assert (c.K_ratio, c.G_ratio) == pytest.approx((0.8, 0.4), rel=1e-12)
    assert (c.K_ratio_se, c.G_ratio_se) == pytest.approx((0.01, 0.02), rel=1e-12)
    assert c.N_model == pytest.approx(n_of_nu(0.15), rel=1e-12)
    assert (c.Z, c.Z_mech) == (4.1, 4.3)


def test_bad_inputs():
    with pytest.raises(ValueError, match="f_initial = 0.0; expected a compressive"):
        model_moduli(kn=4e7, kt=4e7, R=0.005, nu=0.15, f_initial=0.0, mu=0.5)
    with pytest.raises(ValueError, match="nu0 = 0.5"):
        model_moduli(kn=4e7, kt=4e7, R=0.005, nu=0.5, f_initial=-1.0, mu=0.5)
