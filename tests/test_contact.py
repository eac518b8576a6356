"""Contact laws (1.3), (2.2)–(2.7), (2.11)–(2.12): hand-computed values."""

import math

import numpy as np

import continuum
from continuum._contact import (eval_harmonics, normal_force_harmonics,
                                tangential_displacement_harmonics)
from continuum_states import PARAM_SETS, random_states


def test_uniaxial_compression_values():
    # paper params, m = x2. ε22 = −0.01: along m (θ = 0, n = x2) Δu^n = 2R ε22
    p = continuum.paper_params()
    eps = np.array([[0.0, 0.0], [0.0, -0.01]])
    theta = np.array([0.0, math.pi / 2, math.pi / 4])
    fn, ft, M, mode = continuum.contact_forces(p, theta, eps, np.zeros(2))
    f0 = p.f_initial
    np.testing.assert_allclose(fn, [f0 + p.kn * 2 * p.R * -0.01, f0, f0 + p.kn * p.R * -0.01],
                               rtol=1e-14)
    # θ = π/4 from m: n = (−1, 1)/√2, t = (−1, −1)/√2; ε_qr n_r t_q = ε22 n2 t2 = +0.005
    dut = 2 * p.R * 0.005
    assert p.kt * dut < p.mu * abs(fn[2])
    np.testing.assert_allclose(ft, [0.0, 0.0, p.kt * dut], atol=1e-9)
    assert mode.tolist() == [continuum.MS] * 3 and np.all(M == 0)


def test_gross_slip_no_contact_and_rolling():
    p = continuum.paper_params(mu=0.2, k_gs=10.0, k_ms=40.0)
    eps = np.array([[0.03, 0.0], [0.0, -0.01]])   # lateral extension beyond 2.5 %: contact lost
    kappa = np.array([3.0, -1.0])
    theta = np.array([math.pi / 2, math.pi / 4, 0.0])
    fn, ft, M, mode = continuum.contact_forces(p, theta, eps, kappa)
    n = np.array([[-1.0, 0.0], [-1 / math.sqrt(2), 1 / math.sqrt(2)], [0.0, 1.0]])
    t = np.stack([-n[:, 1], n[:, 0]], -1)
    trial = p.f_initial + p.kn * 2 * p.R * np.einsum("ka,ab,kb->k", n, eps, n)
    dut = 2 * p.R * (np.einsum("kq,qr,kr->k", t, eps, n) - p.R * n @ kappa)
    assert trial[0] > 0 and mode[0] == continuum.NC and fn[0] == ft[0] == M[0] == 0
    assert p.kt * abs(dut[1]) >= p.mu * abs(trial[1])
    assert mode[1] == (continuum.GS_PLUS if dut[1] > 0 else continuum.GS_MINUS)
    np.testing.assert_allclose(ft[1], np.sign(dut[1]) * p.mu * abs(trial[1]), rtol=1e-14)
    np.testing.assert_allclose(M[1], 2 * p.k_gs * p.R * kappa @ n[1], rtol=1e-14)
    assert mode[2] == continuum.MS
    np.testing.assert_allclose([ft[2], M[2]], [p.kt * dut[2], 2 * p.k_ms * p.R * kappa @ n[2]],
                               rtol=1e-13)


def test_force_anisotropy_maximum_direction():
    # (2.3): with χ* > 0 the largest |f_initial(1 + χ* cos(2θ + φ))| is at 2θ = −φ
    p = continuum.paper_params(chi_star=0.5, phi=0.8)
    theta = np.linspace(0, 2 * np.pi, 20001)
    fn, *_ = continuum.contact_forces(p, theta, np.zeros((2, 2)), np.zeros(2))
    np.testing.assert_allclose(np.mod(theta[np.argmin(fn)], np.pi), np.mod(-0.4, np.pi),
                               atol=1e-3)
    np.testing.assert_allclose(fn.min(), 1.5 * p.f_initial, rtol=1e-6)


def test_contact_density_integrates_to_N():
    p = continuum.paper_params(chi=0.7)
    theta = np.linspace(0, 2 * np.pi, 4097)[:-1]
    total = continuum.contact_density(p, theta, 3.4).sum() * 2 * np.pi / theta.size
    np.testing.assert_allclose(total, 3.4, rtol=1e-14)


def test_harmonic_forms_equal_direct_laws():
    theta = np.linspace(0, 2 * np.pi, 37)
    for k, p in enumerate(PARAM_SETS):
        eps, kappa = random_states(p, 50, seed=k)
        n, t = continuum.directions(p, theta)
        trial = (p.f_initial * (1 + p.chi_star * np.cos(2 * theta + p.phi))
                 + 2 * p.R * p.kn * np.einsum("ka,nab,kb->nk", n, eps, n))
        dut = 2 * p.R * (np.einsum("kq,nqr,kr->nk", t, eps, n)
                         - p.R * np.einsum("kf,nf->nk", n, kappa))
        np.testing.assert_allclose(eval_harmonics(normal_force_harmonics(p, eps), theta), trial,
                                   rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(
            eval_harmonics(tangential_displacement_harmonics(p, eps, kappa), theta), dut,
            rtol=1e-12, atol=1e-17)


def test_contact_law_per_contact_values():
    """contact_law by hand: f^n = f0 + kn Δu^n cut at 0; f^t = kt Δu^t below
    μ|f^n|, sign(Δu^t) μ|f^n| at or above it; mu = inf never caps."""
    kn, kt, mu = 4e7, 2e7, 0.5
    f0 = np.array([-100.0, -100.0, -100.0, -100.0, -100.0])
    dun = np.array([0.0, 1e-6, 3e-6, 0.0, 1e-6])          # the third one opens: −100 + 120 > 0
    dut = np.array([1e-6, 4e-6, 1e-6, -2.5e-6, 0.0])
    fn, ft, mode = continuum.contact_law(f0, dun, dut, kn, kt, mu)
    np.testing.assert_allclose(fn, [-100.0, -60.0, 0.0, -100.0, -60.0], rtol=1e-14)
    # 20 N < 50 N: stick; 80 N ≥ 30 N: GS+ at 30 N; −50 N at |50| ≥ 50: GS− (the ≥ of (2.7))
    np.testing.assert_allclose(ft, [20.0, 30.0, 0.0, -50.0, 0.0], rtol=1e-14)
    assert [continuum.MODE_NAMES[m] for m in mode] == ["MS", "GS+", "NC", "GS-", "MS"]
    fn_free, ft_free, mode_free = continuum.contact_law(f0, dun, dut, kn, kt, math.inf)
    np.testing.assert_array_equal(fn_free, fn)
    np.testing.assert_allclose(ft_free, [20.0, 80.0, 0.0, -50.0, 0.0], rtol=1e-14)
    assert [continuum.MODE_NAMES[m] for m in mode_free] == ["MS", "MS", "NC", "MS", "MS"]


def test_a_contact_on_its_cap_slides_with_a_margin():
    """Δu^t = μ|f^n|/kt puts the spring on the Coulomb cap; in floating point
    kt·Δu^t lands one ulp below μ|f^n| for some f^n (the DEM's sliding
    contacts, read back through f^t/kt): the exact law (cap_rtol = 0) calls
    those microslip, with a margin of 1e-12 every one is gross slip with
    f^t = μ|f^n|; 1e-9 below the cap is microslip either way."""
    kt, mu = 4e7, 0.1
    f0 = -np.linspace(0.5, 7000.0, 2001)
    dut = mu * np.abs(f0) / kt
    below = kt * dut < mu * np.abs(f0)
    assert np.any(below)                               # the case the margin is for occurs here
    _, _, mode = continuum.contact_law(f0, 0.0, dut, 4e7, kt, mu)
    np.testing.assert_array_equal(mode == continuum.MS, below)
    fn, ft, mode = continuum.contact_law(f0, 0.0, dut, 4e7, kt, mu, cap_rtol=1e-12)
    assert np.all(mode == continuum.GS_PLUS)
    np.testing.assert_allclose(ft, mu * np.abs(f0), rtol=1e-15)
    _, _, mode = continuum.contact_law(f0, 0.0, dut * (1 - 1e-9), 4e7, kt, mu, cap_rtol=1e-12)
    assert np.all(mode == continuum.MS)


def test_contact_forces_is_contact_law_of_the_affine_displacements():
    """contact_forces at (ε, κ) = contact_law of f_init(1 + χ* cos(2θ + φ)),
    Δu^n = 2R n·ε n, Δu^t = 2R(t·ε n − R n·κ), bit for bit."""
    p = continuum.paper_params(mu=0.2, chi_star=0.3, phi=0.5)
    theta = np.linspace(-np.pi, np.pi, 181)
    eps = np.array([[0.004, 0.003], [-0.001, -0.02]])
    kappa = np.array([3.0, -1.0])
    fn, ft, _, mode = continuum.contact_forces(p, theta, eps, kappa)
    n, t = continuum.directions(p, theta)
    dun = 2 * p.R * np.einsum("ka,ab,kb->k", n, eps, n)
    dut = 2 * p.R * (np.einsum("kq,qr,kr->k", t, eps, n) - p.R * n @ kappa)
    f0 = continuum.initial_normal_force(p, theta)
    np.testing.assert_allclose(f0, p.f_initial * (1 + 0.3 * np.cos(2 * theta + 0.5)), rtol=1e-15)
    fn2, ft2, mode2 = continuum.contact_law(f0, dun, dut, p.kn, p.kt, p.mu)
    np.testing.assert_allclose(fn2, fn, rtol=1e-13, atol=1e-9)
    np.testing.assert_allclose(ft2, ft, rtol=1e-13, atol=1e-9)
    assert np.array_equal(mode2, mode) and {continuum.GS_PLUS, continuum.GS_MINUS} <= set(mode)
