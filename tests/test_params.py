"""ModelParams validation and the void-ratio relations (2.15)–(2.16)."""

import math

import numpy as np
import pytest

import continuum

GOOD = dict(R=0.005, nu0=0.2, chi=0.0, chi_star=0.0, phi=0.0, f_initial=-1e4, kn=4e7, kt=4e7,
            mu=0.5, k_gs=250.0, k_ms=250.0, m_angle=math.pi / 2)


@pytest.mark.parametrize("field, value, allowed", [
    ("R", 0.0, "R > 0"), ("R", -1e-3, "R > 0"),
    ("kn", 0.0, "kn > 0"), ("kt", -1.0, "kt > 0"),
    ("chi", -0.1, "0 ≤ chi ≤ 1"), ("chi", 1.5, "0 ≤ chi ≤ 1"),
    ("chi_star", 1.01, "0 ≤ chi_star ≤ 1"), ("chi_star", -0.5, "0 ≤ chi_star ≤ 1"),
    ("mu", -0.2, "mu ≥ 0"),
    ("k_gs", -1.0, "k_gs ≥ 0"), ("k_ms", -1.0, "k_ms ≥ 0"),
    ("f_initial", 10.0, "f_initial ≤ 0"),
    ("nu0", 0.05, "nu0 ≥ 0.093100 (N(nu0) ≤ 6"), ("nu0", 0.35, "nu0 ≤ 0.306638 (N(nu0) ≥ 0"),
    ("nu0", 1.0, "nu0 ≤ 0.306638"), ("phi", math.inf, "finite"), ("m_angle", math.nan, "finite"),
    ("R", "0.005", "real number"), ("mu", True, "real number"),
])
def test_each_bad_field_is_named(field, value, allowed):
    with pytest.raises(ValueError) as err:
        continuum.ModelParams(**{**GOOD, field: value})
    msg = str(err.value)
    assert msg.startswith(f"{field} = ") and allowed in msg and repr(value) in msg


def test_paper_params_values():
    p = continuum.paper_params()
    assert (p.chi, p.chi_star, p.phi, p.nu0, p.R, p.kn, p.kt) == (0, 0, 0, 0.2, 0.005, 4e7, 4e7)
    assert p.f_initial == -0.005 * 4e7 / 20
    np.testing.assert_allclose(p.m, [0.0, 1.0], atol=1e-16)
    assert continuum.paper_params(R=0.01).f_initial == -0.01 * 4e7 / 20
    with pytest.raises(ValueError, match="unknown parameter"):
        continuum.paper_params(friction=0.3)


def test_coordination_number_limits():
    # hexagonal packing: porosity 1 − π/(2√3) has N = 6; N = 0 at 1 − ν = π²/(36 − 4π√3)
    np.testing.assert_allclose(continuum.coordination_number(1 - math.pi / (2 * math.sqrt(3))), 6,
                               rtol=1e-14)
    nu_zero = 1 - math.pi**2 / (36 - 4 * math.pi * math.sqrt(3))
    np.testing.assert_allclose(continuum.coordination_number(nu_zero), 0, atol=1e-13)
    np.testing.assert_allclose(continuum.NU_RANGE, [1 - math.pi / (2 * math.sqrt(3)), nu_zero],
                               rtol=1e-14)


def test_a_factor_is_one_minus_nu_times_N_over_2piR():
    nu = np.linspace(0.1, 0.3, 7)
    R = 0.003
    np.testing.assert_allclose(continuum.a_factor(nu, R),
                               (1 - nu) * continuum.coordination_number(nu) / (2 * math.pi * R),
                               rtol=1e-14)
    h = 1e-6
    np.testing.assert_allclose(continuum.da_factor_dnu(R),
                               (continuum.a_factor(0.2 + h, R) - continuum.a_factor(0.2 - h, R))
                               / (2 * h), rtol=1e-8)


def test_params_are_frozen_and_replace_validates():
    p = continuum.paper_params()
    with pytest.raises(AttributeError):
        p.mu = 0.1
    assert p.replace(mu=0.3).mu == 0.3
    with pytest.raises(ValueError, match="mu = -1"):
        p.replace(mu=-1)
