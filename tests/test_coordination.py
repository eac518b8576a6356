"""The coordination law of the model (ModelParams ``coordination``): the
"paper" path is (2.16) itself, the jamming law's a(ν), da/dν and the
tangent's ∂/∂ν against finite differences, its range and the end of the
homogeneous stage, its validation and the scenario keys."""

import math

import numpy as np
import pytest

import continuum
import continuum._coordination as coordination_module
from continuum._homogeneous import homogeneous_path
from continuum_states import PARAM_SETS, random_states
from test_tangent import assert_tangent_matches_differences

LAW = dict(z_c=4.0, z0=3.5, phi_c=0.84, beta=0.5)   # a planted law (not the fit)


def jamming(p, **law):
    """``p`` under the jamming law ``law`` (default :data:`LAW`), ν0 = 0.12."""
    return p.replace(**{"coordination": "jamming", "nu0": 0.12, **LAW, **law})


def test_paper_path_calls_the_unchanged_functions_of_2_16(monkeypatch):
    """Under "paper" the law returns what coordination_number, a_factor and
    da_factor_dnu return (the same calls), and their doctest values."""
    law = continuum.coordination_law(continuum.paper_params())
    nu = np.linspace(0.1, 0.3, 5)
    assert np.array_equal(law.n(nu), continuum.coordination_number(nu))
    assert np.array_equal(law.a(nu), continuum.a_factor(nu, 0.005))
    assert law.da_dnu(nu) == continuum.da_factor_dnu(0.005)
    assert law.nu_range == continuum.NU_RANGE
    assert round(float(law.n(0.2)), 6) == 3.396698 and round(float(law.a(0.2)), 4) == 86.4962
    calls = []
    real = coordination_module.a_factor
    monkeypatch.setattr(coordination_module, "a_factor",
                        lambda nu, R: calls.append(R) or real(nu, R))
    s = continuum.stress(continuum.paper_params(), np.zeros((2, 2)), np.zeros(2))
    assert calls == [0.005]
    # the isotropic stress of continuum.stress's doctest: −8.6496e5 N/m
    np.testing.assert_allclose(s.sigma[0, 0], -8.6496e5, rtol=1e-5)


def test_paper_dn_dnu_is_the_derivative_of_2_16():
    nu, h = np.array([0.12, 0.2, 0.28]), 1e-6
    fd = (continuum.coordination_number(nu + h) - continuum.coordination_number(nu - h)) / (2 * h)
    np.testing.assert_allclose(continuum.dcoordination_number_dnu(nu), fd, rtol=1e-8)
    # closed form at ν = 0: −π²/(6 − π√3)
    np.testing.assert_allclose(continuum.dcoordination_number_dnu(0.0),
                               -math.pi**2 / (6 - math.pi * math.sqrt(3)), rtol=1e-15)


def test_jamming_a_and_da_dnu():
    """a = (1 − ν) N/(2πR) with the planted law; da/dν by central differences."""
    law = continuum.coordination_law(jamming(continuum.paper_params()))
    R = 0.005
    # ν = 0.12: φ − φ_c = 0.04, N = 4 + 3.5·0.2 = 4.7, a = 0.88·4.7/(2π·0.005)
    np.testing.assert_allclose(law.a(0.12), 0.88 * 4.7 / (2 * math.pi * R), rtol=1e-14)
    nu, h = np.array([0.02, 0.08, 0.15]), 1e-7
    np.testing.assert_allclose(law.da_dnu(nu), (law.a(nu + h) - law.a(nu - h)) / (2 * h),
                               rtol=1e-7)
    np.testing.assert_allclose(law.dn_dnu(nu), (law.n(nu + h) - law.n(nu - h)) / (2 * h),
                               rtol=1e-7)


@pytest.mark.parametrize("k", [1, 2])
def test_jamming_tangent_equals_finite_differences(k):
    """The tangent under the jamming law (a(ν) of the law in every block)
    against the differences of the quadrature, as for (2.16)."""
    p = jamming(PARAM_SETS[k])
    e1, c1 = random_states(p, 30, seed=700 + k)
    e2, c2 = random_states(p, 30, seed=800 + k, curvature=False)
    assert_tangent_matches_differences(p, np.concatenate([e1, e2]), np.concatenate([c1, c2]),
                                       0.8)


@pytest.mark.parametrize("nu", [0.03, 0.12, 0.155])
def test_jamming_nu_derivative_of_the_tangent(nu):
    """∂σ/∂ν, ∂μ/∂ν = (da/dν)/a (σ, μ) against central differences of the
    quadrature in ν, up to near φ_c where dN/dν grows like (φ − φ_c)^(−1/2)."""
    p = jamming(PARAM_SETS[2])
    eps, kappa = random_states(p, 10, seed=11)
    t = continuum.tangent(p, eps, kappa, nu=nu)
    h = 1e-7
    sp = continuum.stress(p, eps, kappa, nu=nu + h, method="quadrature")
    sm = continuum.stress(p, eps, kappa, nu=nu - h, method="quadrature")
    np.testing.assert_allclose(t.dsigma_dnu, (sp.sigma - sm.sigma) / (2 * h), rtol=1e-6,
                               atol=1e-6 * abs(t.dsigma_dnu).max())
    np.testing.assert_allclose(t.dcouple_dnu, (sp.couple - sm.couple) / (2 * h), rtol=1e-6,
                               atol=1e-6 * abs(t.dcouple_dnu).max())
    # N enters only through a(ν): the stress scales with a, n_active with N
    s = continuum.stress(p, eps, kappa, nu=nu)
    ref = continuum.stress(p.replace(coordination="paper", nu0=0.2), eps, kappa, nu=0.2)
    law = continuum.coordination_law(p)
    ratio = law.a(nu) / continuum.a_factor(0.2, p.R)
    np.testing.assert_allclose(s.sigma, ratio * ref.sigma, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(s.n_active, law.n(nu) / continuum.coordination_number(0.2)
                               * ref.n_active, rtol=1e-12)


def test_jamming_range_below_phi_c_is_not_defined():
    """Below φ_c (ν ≥ 1 − φ_c) the law is NaN and the model refuses the state,
    naming the jamming range; at and above it the law is Z_c + z0 (φ − φ_c)^β."""
    p = jamming(continuum.paper_params())
    lo, hi = p.nu_range
    assert lo == 0.0 and hi == pytest.approx(0.16, abs=1e-15)   # φ_6 = 0.84 + (2/3.5)² > 1
    assert np.isnan(continuum.jamming_coordination(0.17, **LAW))
    with pytest.raises(ValueError, match=r"nu = 0.161 .*allowed 0.000000 ≤ nu < 0.160000 "
                                         r"\(jammed, N\(nu\) ≤ 6: the jamming law\)"):
        continuum.stress(p, np.zeros((2, 2)), np.zeros(2), nu=0.161)
    with pytest.raises(ValueError, match="nu0 = 0.161 .*nu0 < 0.160000 = 1 − phi_c"):
        p.replace(nu0=0.161)
    # Z ≤ 6 sets the lower end when z0 is large: φ_6 = 0.84 + (2/20)² = 0.85
    q = jamming(continuum.paper_params(), z0=20.0, nu0=0.155)
    assert q.nu_range == pytest.approx((0.15, 0.16), abs=1e-14)
    with pytest.raises(ValueError, match=r"nu0 ≥ 0.150000 \(N\(nu0\) ≤ 6, the jamming law\)"):
        q.replace(nu0=0.149)


def test_the_homogeneous_stage_ends_where_the_jamming_law_leaves_its_range():
    """The stage's end rule is the active law's: with z0 = 20, N reaches 6 at
    ν = 0.15; the paper's model compacts under the biaxial test, so the stage
    stops there (the stop reason names the jamming law) and every N of the
    history is the law's."""
    p = jamming(continuum.paper_params(), z0=20.0, nu0=0.1595)
    s = continuum.BiaxialSettings(d_eps22=-5e-4, eps22_limit=-0.2)
    mat = continuum.CoreMaterial(p)
    from continuum._homogeneous import Homogeneous
    hom = Homogeneous(mat, p.nu0, s)
    theta = np.radians(np.arange(0.25, 180.0, 0.5))
    path = homogeneous_path(mat, hom, s, theta, None)
    h = path.history
    assert "the jamming law" in path.stop_reason and "nu = 0.149" in path.stop_reason
    assert h["nu"].min() >= 0.15
    np.testing.assert_allclose(h["N"], 4 + 20 * np.sqrt(0.16 - h["nu"]), rtol=1e-12)


@pytest.mark.parametrize("field, value, allowed", [
    ("coordination", "rigid", "expected one of ['paper', 'jamming']"),
    ("z_c", 6.0, "0 ≤ z_c < 6"), ("z_c", -0.1, "0 ≤ z_c < 6"), ("z0", 0.0, "z0 > 0"),
    ("phi_c", 1.0, "0 < phi_c < 1"), ("beta", 0.0, "0 < beta ≤ 3"), ("beta", "0.5", "real number"),
])
def test_bad_jamming_fields_are_named(field, value, allowed):
    with pytest.raises(ValueError) as err:
        continuum.paper_params(**{field: value})
    msg = str(err.value)
    assert msg.startswith(f"{field} = ") and allowed in msg and repr(value) in msg


def test_scenario_loader_accepts_the_jamming_law(tmp_path):
    text = ("[model]\nR = 0.005\nnu0 = 0.12\nchi = 0.0\nchi_star = 0.0\nphi = 0.0\n"
            "f_initial = -10000.0\nkn = 4e7\nkt = 4e7\nmu = 0.5\nk_gs = 250.0\nk_ms = 250.0\n"
            "m_angle = 1.5707963267948966\ncoordination = \"jamming\"\nz_c = 4.0\nz0 = 3.5\n"
            "phi_c = 0.84\nbeta = 0.5\n")
    f = tmp_path / "jam.toml"
    f.write_text(text)
    p, _ = continuum.load_model_scenario(f)
    assert (p.coordination, p.z0, p.phi_c) == ("jamming", 3.5, 0.84)
    f.write_text(text.replace('"jamming"', "1"))
    with pytest.raises(ValueError, match=r"\[model\] coordination = 1: expected a string"):
        continuum.load_model_scenario(f)
    f.write_text(text.replace("phi_c = 0.84", "phi_c = 0.9"))
    with pytest.raises(ValueError, match=r"jam.toml: \[model\] nu0 = 0.12 .*nu0 < 0.100000"):
        continuum.load_model_scenario(f)
