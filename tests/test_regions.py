"""Transition angles and regions: exact roots, degenerate cases."""

import math

import numpy as np
import pandas as pd
from scipy.optimize import brentq

import continuum
from continuum._regions import harmonic_roots
from continuum_states import PARAM_SETS, random_states


def test_regions_match_pointwise_modes_on_a_dense_grid():
    theta = np.linspace(0, 2 * np.pi, 3001)[:-1] + 1e-4
    for k, p in enumerate(PARAM_SETS):
        eps, kappa = random_states(p, 300, seed=10 + k)
        reg = continuum.regions(p, eps, kappa)
        pointwise = continuum.contact_forces(p, np.broadcast_to(theta, (300, theta.size)),
                                             eps, kappa)[3]
        j = np.array([np.searchsorted(b, theta, side="right") - 1 for b in reg.bounds])
        np.testing.assert_array_equal(np.take_along_axis(reg.modes, j, -1), pointwise)
        np.testing.assert_allclose(reg.mode_widths().sum(-1), 2 * np.pi, rtol=1e-15)


def test_harmonic_roots_planted():
    # planted roots of (cos θ − cos r1)(cos θ − cos r2)-type functions
    # g = (cos θ − c)(sin θ − s) = ½ sin 2θ − s cos θ − c sin θ + cs
    c, s = math.cos(1.0), math.sin(2.5)
    h = np.array([c * s, -s, -c, 0.0, 0.5])
    roots = np.sort(harmonic_roots(h))
    expected = np.sort(np.mod([1.0, -1.0, 2.5, math.pi - 2.5], 2 * math.pi))
    np.testing.assert_allclose(roots, expected, atol=1e-14)
    # one harmonic only: 1 + 2 cos 2θ has roots where cos 2θ = −1/2
    r = np.sort(harmonic_roots(np.array([1.0, 0, 0, 2.0, 0])))
    np.testing.assert_allclose(r, [np.pi / 3, 2 * np.pi / 3, 4 * np.pi / 3, 5 * np.pi / 3],
                               atol=1e-15)
    # no roots, identically zero, first harmonic only
    assert np.isnan(harmonic_roots(np.array([3.0, 1, 1, 1, 0]))).all()
    assert np.isnan(harmonic_roots(np.zeros(5))).all()
    np.testing.assert_allclose(np.sort(harmonic_roots(np.array([0.0, 0, 1, 0, 0])))[:2],
                               [0, np.pi], atol=1e-15)


def test_no_contact_at_all_and_contact_everywhere():
    p = continuum.paper_params()
    far = continuum.regions(p, 0.05 * np.eye(2), np.zeros(2))       # 5 % isotropic extension
    assert far.to_frame()["mode"].tolist() == ["NC"]
    iso = continuum.stress(p, 0.05 * np.eye(2), np.zeros(2))
    assert np.all(iso.sigma == 0) and iso.n_active == 0
    rest = continuum.regions(p, np.zeros((2, 2)), np.zeros(2))
    assert rest.to_frame()["mode"].tolist() == ["MS"]


def test_tangent_double_root_and_narrow_region():
    p = continuum.paper_params()
    # f^n = f0 + 2R kn ε11 cos²(θ+π/2)... lateral extension: contact lost where sin²θ·2Rkn ε11 > −f0
    # exactly at ε11 = −f0/(2R kn) the root at θ = ±π/2 is double: no NC region yet
    e_crit = -p.f_initial / (2 * p.R * p.kn)
    at = continuum.regions(p, np.diag([e_crit, 0.0]), np.zeros(2))
    assert "NC" not in set(at.to_frame()["mode"])
    # slightly beyond: an NC region of half-width δ with ε11 = e_crit / cos²δ
    delta = 5e-7
    reg = continuum.regions(p, np.diag([e_crit / math.cos(delta) ** 2, 0.0]), np.zeros(2))
    df = reg.to_frame()
    nc = df[df["mode"] == "NC"]
    # a near-double root is ill-conditioned: a rounding of 1e-16·|f0| in the coefficients
    # moves each root by ~1e-16/(4δ) ≈ 1e-10 rad here, so the ends are checked to 1e-9 rad
    np.testing.assert_allclose(nc["start_from_m"].to_numpy(), [np.pi / 2 - delta, 3 * np.pi / 2 - delta],
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(nc["end_from_m"].to_numpy(), [np.pi / 2 + delta, 3 * np.pi / 2 + delta],
                               rtol=0, atol=1e-9)


def test_gross_slip_sides_and_frame():
    p = continuum.paper_params(mu=0.05)
    # pure compression along m: k^t Δu^t = 800 N at 45° exceeds μ|f^n| = 540 N there
    eps = np.diag([0.0, -0.004])
    df = continuum.regions(p, eps, np.zeros(2)).to_frame()
    assert isinstance(df, pd.DataFrame) and {"GS+", "GS-", "MS"} <= set(df["mode"])
    # symmetric under θ → θ + π (κ = 0)
    width = continuum.regions(p, eps, np.zeros(2)).mode_widths()
    theta = np.linspace(0, np.pi, 5)
    m1 = continuum.contact_forces(p, theta + 0.1, eps, np.zeros(2))[3]
    m2 = continuum.contact_forces(p, theta + 0.1 + np.pi, eps, np.zeros(2))[3]
    np.testing.assert_array_equal(m1, m2)
    np.testing.assert_allclose(width[2], width[3], rtol=1e-12)   # GS+ and GS− mirror


def test_transition_angles_satisfy_their_conditions():
    p = PARAM_SETS[1]
    eps, kappa = random_states(p, 200, seed=31)
    roots = continuum.transition_angles(p, eps, kappa)
    assert roots.shape == (200, 4, 4) and np.isfinite(roots).sum() > 400
    n, t = continuum.directions(p, np.nan_to_num(roots))
    trial = (p.f_initial * (1 + p.chi_star * np.cos(2 * np.nan_to_num(roots) + p.phi))
             + 2 * p.R * p.kn * np.einsum("zcka,zab,zckb->zck", n, eps, n))
    dut = 2 * p.R * (np.einsum("zckq,zqr,zckr->zck", t, eps, n)
                     - p.R * np.einsum("zckf,zf->zck", n, kappa))
    g = np.stack([trial[:, 0], p.kt * dut[:, 1] + p.mu * trial[:, 1],
                  p.kt * dut[:, 2] - p.mu * trial[:, 2], p.kt * dut[:, 3]], 1)
    scale = abs(p.f_initial) + p.kn * p.R * abs(eps).max(axis=(1, 2))
    ok = np.isfinite(roots)
    assert (abs(g)[ok] / np.broadcast_to(scale[:, None, None], g.shape)[ok]).max() < 1e-12


def _conditions(p, theta, eps, kappa):
    """The four transition functions, written out from (2.3), (2.4), (2.6)."""
    g = theta + p.m_angle
    n = np.stack([np.cos(g), np.sin(g)], -1)
    t = np.stack([-n[..., 1], n[..., 0]], -1)
    fn = (p.f_initial * (1 + p.chi_star * np.cos(2 * theta + p.phi))
          + 2 * p.R * p.kn * np.einsum("...a,ab,...b->...", n, eps, n))
    dut = 2 * p.R * (np.einsum("...q,qr,...r->...", t, eps, n) - p.R * n @ kappa)
    return np.stack([fn, p.kt * dut + p.mu * fn, p.kt * dut - p.mu * fn, dut])


def _reference_boundaries(p, eps, kappa, n_dir):
    """Mode boundaries by pointwise sampling on n_dir directions + brentq refinement."""
    theta = np.linspace(0, 2 * np.pi, n_dir + 1)
    mode = continuum.contact_forces(p, theta, eps, kappa)[3]
    out = []
    for j in np.flatnonzero(mode[1:] != mode[:-1]):
        lo, hi = theta[j], theta[j + 1]
        g = _conditions(p, np.array([lo, hi]), eps, kappa)
        for row in np.flatnonzero(np.sign(g[:, 0]) != np.sign(g[:, 1])):
            out.append(brentq(lambda x: _conditions(p, np.array(x), eps, kappa)[row], lo, hi,
                              xtol=1e-15, rtol=4 * np.finfo(float).eps))
    return np.unique(np.round(out, 13))


def _mode_boundaries(reg, i):
    b, m = reg.bounds[i], reg.modes[i]
    filled = b[1:] > b[:-1]
    starts, codes = b[:-1][filled], m[filled]
    change = codes != np.roll(codes, 1)
    return np.sort(np.mod(starts[change], 2 * np.pi))


def test_regions_against_an_independent_sampling_and_brentq():
    for k, p in enumerate(PARAM_SETS):
        eps, kappa = random_states(p, 25, seed=40 + k)
        reg = continuum.regions(p, eps, kappa)
        for i in range(len(eps)):
            ref = _reference_boundaries(p, eps[i], kappa[i], 100_000)
            mine = _mode_boundaries(reg, i)
            assert mine.size == ref.size, (k, i, mine, ref)
            np.testing.assert_allclose(mine, ref, rtol=0, atol=1e-11)


def test_narrow_gross_slip_region_on_the_quartic_path():
    # κ ≠ 0: the slip conditions have both harmonics (companion-matrix roots). Scale a state
    # until a gross-slip region first opens, then step 1e-12 beyond: a region ~1e-6 rad wide.
    p = continuum.paper_params(mu=0.4, k_gs=100.0, k_ms=400.0)
    eps0 = np.array([[0.001, 0.0004], [-0.0002, -0.004]])
    kappa0 = np.array([0.3, -0.5])

    def widths(s):
        return continuum.regions(p, s * eps0, s * kappa0).mode_widths()[2:].sum()

    lo, hi = 0.1, 5.0
    assert widths(lo) == 0 and widths(hi) > 0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if widths(mid) > 0 else (mid, hi)
    s = hi * (1 + 1e-12)
    eps, kappa = s * eps0, s * kappa0
    h = continuum._regions.transition_harmonics(p, eps, kappa)
    assert np.all(np.abs(h[1:3, 1:3]) > 0)          # harmonic 1 present: quartic path
    df = continuum.regions(p, eps, kappa).to_frame()
    gs = df[df["mode"].isin(["GS+", "GS-"])]
    assert len(gs) >= 1 and ((gs["end_from_m"] - gs["start_from_m"]) < 1e-5).all()
    # each end is a root of its condition, bracketed tightly around the computed value;
    # conditioning: an end moves by ~1e-16/width ≈ 1e-10 rad under rounding
    for _, row in gs.iterrows():
        cond = 1 if row["mode"] == "GS+" else 2
        for x in (row["start_from_m"], row["end_from_m"]):
            root = brentq(lambda th: _conditions(p, np.array(th), eps, kappa)[cond],
                          x - 2e-7 if x == row["start_from_m"] else x - 1e-9,
                          x + 1e-9 if x == row["start_from_m"] else x + 2e-7, xtol=1e-16)
            assert abs(root - x) < 1e-9
    # stress by closed form and quadrature on these regions, and a tangent without NaN
    a = continuum.stress(p, eps, kappa)
    b = continuum.stress(p, eps, kappa, method="quadrature")
    np.testing.assert_allclose(a.sigma, b.sigma, rtol=1e-12, atol=1e-12 * abs(b.sigma).max())
    np.testing.assert_allclose(a.couple, b.couple, rtol=1e-11, atol=1e-12 * abs(b.couple).max())
    assert np.isfinite(continuum.tangent(p, eps, kappa).G).all()
