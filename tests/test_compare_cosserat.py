"""Planted answers for the Cosserat band profiles (compare/measures/_cosserat.py)."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.linalg import lsqr
from scipy.spatial import cKDTree

import compare
import continuum
import dem
from compare import region_mask
from compare_helpers import strict_loads
from compare import (CURVATURE_HALF_WINDOW, PROFILE_COLUMNS, band_profiles, cosserat_comparison,
                     cosserat_modulus, cosserat_summary_line, dem_rolling_law,
                     model_band_profiles, model_cosserat_modulus, model_rolling_law,
                     model_rolling_modulus, replay_rolling_moments, same_rolling_law)
from compare.report._fig_band import plot_band_profiles
from compare.measures._contact_sums import contact_sums
from compare.pairing._comparison import _cosserat

R = 0.005
D = 2 * R
BETA = 30.0
N_BAND = np.array([-math.sin(math.radians(BETA)), math.cos(math.radians(BETA))])


def hex_lattice(nx, ny, jitter=0.0, rng=None):
    """Centres of a hexagonal lattice of disks of radius R in contact (spacing 2R)."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    x = (2 * i + (j % 2)) * R
    y = j * math.sqrt(3) * R
    xy = np.column_stack([x.ravel(), y.ravel()])
    if jitter:
        xy = xy + rng.uniform(-jitter, jitter, xy.shape)
    return xy - xy.mean(axis=0)


def lattice_contacts(xy):
    """Touching pairs (i < j) of the lattice: (i, j, point, normal i → j)."""
    pairs = cKDTree(xy).query_pairs(2 * R * 1.001, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    nrm = (xy[j] - xy[i]) / (2 * R)
    return i, j, 0.5 * (xy[i] + xy[j]), nrm


def snapshot(xy, angle, contacts=None, boundary=None, mr=None):
    """A snapshot of disks of radius R; ``mr`` the recorded rolling moments (N·m on i)."""
    n = len(xy)
    p = pd.DataFrame({"id": np.arange(n), "x": xy[:, 0], "y": xy[:, 1], "r": R, "theta_p": angle,
                      "vx": 0.0, "vy": 0.0, "spin": 0.0})
    if contacts is None:
        c = pd.DataFrame(columns=["i", "j", "cx", "cy", "nx", "ny", "fn", "ft"])
    else:
        i, j, pt, nrm, fn, ft = contacts
        c = pd.DataFrame({"i": i, "j": j, "cx": pt[:, 0], "cy": pt[:, 1], "nx": nrm[:, 0],
                          "ny": nrm[:, 1], "fn": fn, "ft": ft})
        if mr is not None:
            c["mr"] = mr
    if boundary is None:  # walls one radius outside the outer disks: region_mask drops 2 d
        boundary = {"x_left": xy[:, 0].min() - R, "x_right": xy[:, 0].max() + R,
                    "y_bottom": xy[:, 1].min() - R, "y_top": xy[:, 1].max() + R}
    return dem.Snapshot.from_frames(p, c, boundary)


def fake_run(snaps, **config):
    cfg = SimpleNamespace(radius=R, **{"rolling": "none", **config})
    history = pd.DataFrame({"eps22": -1e-3 * np.arange(len(snaps))})
    return SimpleNamespace(config=cfg, snapshot=lambda k: snaps[k], n_snapshots=len(snaps),
                           history=history)


BAND = {"beta_deg": BETA, "xi0": 0.0, "k0": 0}


def test_columns_are_the_issues():
    xy = hex_lattice(30, 34)
    run = fake_run([snapshot(xy, 0.0), snapshot(xy, 0.0)])
    df = band_profiles(run, BAND, 0, 1, half_width=5.0)
    assert list(df.columns[:3]) == ["xi_d", "u_t", "u_t_se"]
    for name in PROFILE_COLUMNS:
        assert name in df.columns
        if name not in ("xi_d", "n_particles"):
            assert name + "_se" in df.columns
    np.testing.assert_allclose(df["xi_d"], np.arange(-5.0, 6.0))


def test_one_local_strain_fit_serves_the_profiles_and_the_rotations():
    """compare_runs fits the disks' local strain from stage 2 to 3 once
    (compare.snapshot_strain) and hands it to band_profiles and
    rotation_profile: each gives, to the last bit, what it computes itself
    (a jittered lattice sheared across the band and turned by a tanh); a fit
    of other disks is refused."""
    rng = np.random.default_rng(4)
    xy = hex_lattice(40, 46, jitter=0.1 * D, rng=rng)
    xi = xy @ N_BAND
    s = np.array([math.cos(math.radians(BETA)), math.sin(math.radians(BETA))])
    moved = xy + (1e-3 * np.tanh(xi / (2 * D)))[:, None] * s
    s0, s1 = snapshot(xy, 0.0), snapshot(moved, 0.05 * np.tanh(xi / (3 * D)))
    run = fake_run([s0, s1])
    fit = compare.snapshot_strain(s0, s1, D)
    pd.testing.assert_frame_equal(band_profiles(run, BAND, 0, 1, strain=fit[0]),
                                  band_profiles(run, BAND, 0, 1), check_exact=True)
    band = SimpleNamespace(beta_deg=BETA, xi0=0.0, k0=0)
    own, given = (compare.rotation_profile(s0, s1, D, band, s0, fit=f) for f in (None, fit))
    for a, b in ((own.disks, given.disks), (own.strips, given.strips)):
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert np.nanmax(np.abs(own.strips["theta_p"])) > 0.01   # the planted rotation is there
    other = compare.snapshot_strain(snapshot(xy[:-1], 0.0), snapshot(moved[:-1], 0.0), D)
    with pytest.raises(ValueError, match="strain of 1839 disks; snapshot 0 has 1840"):
        band_profiles(run, BAND, 0, 1, strain=other[0])
    with pytest.raises(ValueError, match="fit of 1839 disks; snapshot 0 has 1840"):
        compare.rotation_profile(s0, s1, D, band, s0, fit=other)


def test_tanh_rotation_gives_the_curvature_within_its_stated_error():
    rng = np.random.default_rng(1)
    xy = hex_lattice(64, 74, jitter=0.1 * D, rng=rng)
    A, w = 0.05, 4 * D
    xi = xy @ N_BAND
    theta = A * np.tanh(xi / w) + rng.normal(0.0, 0.002, len(xy))
    run = fake_run([snapshot(xy, 0.0), snapshot(xy, theta)])
    df = band_profiles(run, BAND, 0, 1, half_width=8.0)
    z = df["xi_d"].to_numpy() * D
    sech2 = 1.0 / np.cosh(z / w) ** 2
    exact = A / w * sech2
    third = 2 * A / w ** 3 * sech2 * (2 * np.tanh(z / w) ** 2 - sech2)   # θ'''
    h = CURVATURE_HALF_WINDOW * D
    expected = exact + h * h / 10 * third        # the stated leading-order bias
    k, se = df["kappa"].to_numpy(), df["kappa_se"].to_numpy()
    assert np.all(np.isfinite(k)) and np.all(se > 0)
    assert np.all(np.abs(k - expected) <= 3 * se + 1e-3 * exact.max())
    # the standard errors are honest: χ² per strip of order 1
    assert 0.2 < np.mean(((k - expected) / se) ** 2) < 3.0
    # and the bias is real: at the centre it is −2.8 %, several SE
    c = int(np.argmin(np.abs(z)))
    assert abs(k[c] - exact[c]) > 2 * se[c]
    # the rotation profile itself: strip means of θ_p
    np.testing.assert_allclose(df["theta_p"], A * np.tanh(z / w), atol=4 * df["theta_p_se"].max() + 2e-3)


def _curvature_lattice(kappa_n, k_roll, fn=-1.0, kt=0.0):
    xy = hex_lattice(40, 46)
    i, j, pt, nrm = lattice_contacts(xy)
    theta = kappa_n * (xy @ N_BAND)
    moment = k_roll * (theta[j] - theta[i])              # on i, −on j
    ft = -kt * R * (theta[i] + theta[j])                  # tangential force of the rotations
    s1 = snapshot(xy, theta, (i, j, pt, nrm, np.full(len(i), fn), ft))
    return fake_run([snapshot(xy, 0.0), s1]), moment, theta


def test_planted_rolling_moments_under_uniform_curvature_give_root3_k_kappa():
    kappa_n, k_roll = 2.0, 100.0                          # rad/m, N·m/rad
    run, moment, _ = _curvature_lattice(kappa_n, k_roll)
    df = band_profiles(run, BAND, 0, 1, rolling=moment, half_width=6.0)
    # μ = (1/A_p) Σ_c R n (k 2R κ·n) = 6kR²κ / (2√3 R²) = √3 k κ
    mu = math.sqrt(3) * k_roll * kappa_n * N_BAND
    np.testing.assert_allclose(df[["m1", "m2"]].to_numpy(), np.tile(mu, (len(df), 1)), rtol=1e-9)
    np.testing.assert_allclose(df[["m1_roll", "m2_roll"]].to_numpy(), df[["m1", "m2"]].to_numpy())
    np.testing.assert_allclose(df["kappa"], kappa_n, rtol=1e-9)
    # normal forces f_n only: σ = (1/A_p) Σ f_n R n⊗n = (√3/2) f_n / R · I, symmetric
    np.testing.assert_allclose(df["sigma11"], math.sqrt(3) / 2 * (-1.0) / R, rtol=1e-9)
    np.testing.assert_allclose(df["sigma22"], math.sqrt(3) / 2 * (-1.0) / R, rtol=1e-9)
    np.testing.assert_allclose(df[["sigma12", "sigma21", "sigma_anti"]].to_numpy(), 0.0, atol=1e-6)
    # ν of the hexagonal lattice: 1 − π/(2√3)
    np.testing.assert_allclose(df["nu"], 1 - math.pi / (2 * math.sqrt(3)), rtol=1e-9)
    B, se = cosserat_modulus(df, BETA)
    assert B == pytest.approx(math.sqrt(3) * k_roll, rel=1e-9) and se < 1e-6 * B
    # zero curvature: zero couple stress
    run0, moment0, _ = _curvature_lattice(0.0, k_roll)
    df0 = band_profiles(run0, BAND, 0, 1, rolling=moment0, half_width=6.0)
    np.testing.assert_allclose(df0[["m1", "m2", "m1_roll", "m2_roll", "kappa"]].to_numpy(), 0.0, atol=1e-12)


def test_tangential_forces_of_a_uniform_curvature_give_the_force_part():
    kappa_n, kt = 2.0, 4.0e7
    run, _, _ = _curvature_lattice(kappa_n, 0.0, kt=kt)
    df = band_profiles(run, BAND, 0, 1, half_width=6.0)
    # Σ_c R n_α R f^t, f^t = −k^t R (2θ_p + 2R κ·n): −6 k^t R⁴ κ per disk over 2√3 R²
    mu = -math.sqrt(3) * kt * R ** 2 * kappa_n * N_BAND
    np.testing.assert_allclose(df[["m1", "m2"]].to_numpy(), np.tile(mu, (len(df), 1)), rtol=1e-6)
    np.testing.assert_allclose(df[["m1_roll", "m2_roll"]].to_numpy(), 0.0, atol=1e-12)


def _stress_lattice(sigma):
    """Contact forces f = (A_p/3R) σ·n of a uniform stress on the lattice."""
    xy = hex_lattice(30, 34)
    i, j, pt, nrm = lattice_contacts(xy)
    f = (2 * math.sqrt(3) * R * R / (3 * R)) * nrm @ np.asarray(sigma).T
    tng = np.column_stack([-nrm[:, 1], nrm[:, 0]])
    fn, ft = np.sum(f * nrm, axis=1), np.sum(f * tng, axis=1)
    return xy, (i, j, pt, nrm, fn, ft)


def test_symmetric_stress_has_no_antisymmetric_part():
    sig = np.array([[-2.0e5, 3.0e4], [3.0e4, -5.0e5]])
    xy, c = _stress_lattice(sig)
    run = fake_run([snapshot(xy, 0.0), snapshot(xy, 0.0, c)])
    df = band_profiles(run, BAND, 0, 1, half_width=5.0)
    for name, v in (("sigma11", sig[0, 0]), ("sigma12", sig[0, 1]), ("sigma21", sig[1, 0]),
                    ("sigma22", sig[1, 1])):
        np.testing.assert_allclose(df[name], v, rtol=1e-9)
    np.testing.assert_allclose(df["sigma_anti"], 0.0, atol=1e-9 * 5e5)


def test_planted_net_couple_gives_the_balancing_antisymmetric_part():
    tau = 4.0e4                                     # σ12 − σ21 = −2τ... planted as σ = S + τ e
    sig = np.array([[-2.0e5, 1.0e4 + tau], [1.0e4 - tau, -5.0e5]])
    xy, c = _stress_lattice(sig)
    s1 = snapshot(xy, 0.0, c)
    run = fake_run([snapshot(xy, 0.0), s1])
    df = band_profiles(run, BAND, 0, 1, half_width=5.0)
    sums = contact_sums(s1)
    area = 2 * math.sqrt(3) * R * R
    inner = np.isin(np.arange(len(xy)), np.unique(np.concatenate([c[0], c[1]])))
    couple = sums.torque[inner & (np.bincount(np.concatenate([c[0], c[1]]), minlength=len(xy)) == 6)]
    # net couple of the contact forces on each full disk: Σ_c l×f = 3 (A_p/3R) R (σ21 − σ12)
    np.testing.assert_allclose(couple, area * (sig[1, 0] - sig[0, 1]), rtol=1e-9)
    # the antisymmetric part balances it: σ12 − σ21 = −Σ l×f / A = Σ M / A for a balancing M
    np.testing.assert_allclose(df["sigma12"] - df["sigma21"], -couple[0] / area, rtol=1e-9)
    np.testing.assert_allclose(df["sigma_anti"], tau, rtol=1e-9)
    # the paper's sign (docs/ERRATA.md, (b)): e_βφ3 σ_βφ = (R/A) Σ e_βφ3 f_β n_φ = −(R/A) Σ f^t
    disk = 100
    mine = (c[0] == disk) | (c[1] == disk)
    ft_sum = np.sum(c[5][mine])                      # same f^t from both sides
    np.testing.assert_allclose(sig[0, 1] - sig[1, 0], -R / area * ft_sum, rtol=1e-9)


def test_whole_specimen_antisymmetric_stress_vanishes_in_equilibrium():
    rng = np.random.default_rng(3)
    xy = hex_lattice(24, 28, jitter=0.0)
    i, j, pt, nrm = lattice_contacts(xy)
    n, e = len(xy), len(i)
    ft = rng.normal(0.0, 5.0, e)
    ft -= ft.mean()                                    # Σ f^t = 0: balancing moments exist
    # moments M (on i, −M on j) with Σ_c M^(p) = −Σ_c l×f = −R Σ_c f^t per disk
    inc = coo_matrix((np.concatenate([np.ones(e), -np.ones(e)]),
                      (np.concatenate([i, j]), np.concatenate([np.arange(e)] * 2))), shape=(n, e))
    rhs = -R * (np.bincount(i, ft, n) + np.bincount(j, ft, n))
    moment = lsqr(inc.tocsr(), rhs, atol=1e-14, btol=1e-14, iter_lim=20000)[0]
    s1 = snapshot(xy, 0.0, (i, j, pt, nrm, np.full(e, -10.0), ft))
    sums = contact_sums(s1, moment)
    np.testing.assert_allclose(sums.rolling + sums.torque, 0.0, atol=1e-9 * np.abs(sums.torque).max())
    whole = sums.stress_area.sum(axis=0)
    assert abs(whole[0, 1] - whole[1, 0]) < 1e-9 * np.abs(sums.stress_area).sum()
    # ... while a strip sees the couples it exchanges with its neighbours:
    # ½(σ12 − σ21) = Σ_p Σ_c M^(p) / (2 Σ_p A_p) over its disks
    run = fake_run([snapshot(xy, 0.0), s1])
    df = band_profiles(run, BAND, 0, 1, rolling=moment, half_width=5.0)
    strip = np.rint((xy @ N_BAND) / D)
    used = region_mask(s1)
    area = 2 * math.sqrt(3) * R * R
    expect = [sums.rolling[used & (strip == k)].sum() / (2 * area * np.count_nonzero(used & (strip == k)))
              for k in df["xi_d"]]
    np.testing.assert_allclose(df["sigma_anti"], expect, rtol=1e-9, atol=1e-12)
    assert np.max(np.abs(df["sigma_anti"] / df["sigma_anti_se"])) > 3


def test_replayed_rolling_moments_follow_the_spring_law():
    xy = hex_lattice(10, 10)
    i, j, pt, nrm = lattice_contacts(xy)
    c = (i, j, pt, nrm, np.full(len(i), -1.0), np.zeros(len(i)))
    rng = np.random.default_rng(0)
    steps = [np.zeros(len(xy))]
    for _ in range(3):
        steps.append(steps[-1] + rng.normal(0.0, 1e-6, len(xy)))
    run = fake_run([snapshot(xy, a, c) for a in steps], rolling="elastic_plastic",
                   rolling_stiffness_resolved=100.0, rolling_eta=0.1)
    m = replay_rolling_moments(run, 3)
    cap = 0.1 * R / 2 * 1.0
    # elastic until the cap: M = clamp(k_r Σ Δ(θ_j − θ_i)) step by step
    expect = np.zeros(len(i))
    for k in range(1, 4):
        expect = np.clip(expect + 100.0 * ((steps[k][j] - steps[k - 1][j]) - (steps[k][i] - steps[k - 1][i])),
                         -cap, cap)
    np.testing.assert_allclose(m, expect, rtol=1e-12)
    assert np.any(np.abs(expect) == cap) and np.any(np.abs(expect) < cap)


@pytest.fixture(scope="module")
def model_result():
    p = dataclasses.replace(continuum.paper_params(), mu=0.1, k_gs=1700.0, k_ms=1700.0)
    return continuum.biaxial(p, band_angle_deg=65.0, max_band_shear=0.02, d_eps22=-1e-3, d_gamma=0.005,
                             profile_shears=(0.01,))


def test_model_profiles_rebuild_the_band_centre_state(model_result):
    res = model_result
    df = model_band_profiles(res)
    inc = df.attrs["increment"]
    row = res.band[res.band["increment"] == inc].iloc[0]
    c = int(np.argmin(np.abs(df["xi_d"].to_numpy())))
    for name in ("sigma11", "sigma22", "sigma12", "sigma21"):
        assert df[name].iloc[c] == pytest.approx(row[name], rel=1e-9, abs=1e-6)
    np.testing.assert_array_equal(df["nu_true"], df["nu"])   # the model's disks do not overlap
    # rolling part against a direct quadrature of (1.2)'s M n_α Φ with continuum's laws
    p = res.params
    prof = res.profiles[res.profiles["increment"] == inc].reset_index(drop=True)
    k = int(np.argmax(np.abs(prof["kappa"])))
    th_b = math.radians(65.0)
    sn, eb = continuum.band_normal(th_b), continuum.band_direction(th_b)
    b0 = res.band.iloc[0]
    eps = np.array([[b0["eps11"], b0["eps12"]], [b0["eps21"], b0["eps22"]]])
    du = prof["shear_strain"][k] * eb + prof["normal_strain"][k] * sn
    eps = eps + np.outer(du, sn) + np.array([[0.0, 1.0], [-1.0, 0.0]]) * prof["theta_p"][k]
    kap = prof["kappa"][k] * sn
    # M jumps to 0 where contact is lost: the trapezoid rule errs by O(Δθ) there
    # (1.4e-4 of μ with 20 001 points), hence the fine grid
    th = np.linspace(0.0, 2 * np.pi, 400001)
    _, _, M, _ = continuum.contact_forces(p, th - p.m_angle, eps, kap)
    nu = prof["nu"][k]
    dens = continuum.coordination_number(nu) / (2 * np.pi)
    n = np.column_stack([np.cos(th), np.sin(th)])
    mu_roll = (1 - nu) / (np.pi * p.R) * np.trapezoid(M[:, None] * n * dens, th, axis=0)
    np.testing.assert_allclose(df[["m1_roll", "m2_roll"]].iloc[k], mu_roll, rtol=2e-5,
                               atol=1e-6 * np.abs(mu_roll).max())
    # the model's (2.14) modulus a s·T·s at the band centre (κ = 0, so (2.14) is
    # exact there): μ·s of a small curvature along s over that curvature
    m = model_cosserat_modulus(res)
    pc = prof.iloc[int(np.argmin(np.abs(prof["y"])))]
    du = pc["shear_strain"] * eb + pc["normal_strain"] * sn
    eps_c = (np.array([[b0["eps11"], b0["eps12"]], [b0["eps21"], b0["eps22"]]]) + np.outer(du, sn)
             + np.array([[0.0, 1.0], [-1.0, 0.0]]) * pc["theta_p"])
    dk = 1e-6
    mu_k = continuum.stress(p, eps_c, dk * sn, pc["nu"], method="quadrature").couple @ sn
    mu_0 = continuum.stress(p, eps_c, 0.0 * sn, pc["nu"], method="quadrature").couple @ sn
    assert m["modulus"] == pytest.approx((mu_k - mu_0) / dk, rel=1e-4)
    assert m["modulus"] > m["modulus_roll"] > 0


def test_comparison_frame_and_figure(model_result, tmp_path):
    xy = hex_lattice(40, 46)
    i, j, pt, nrm = lattice_contacts(xy)
    theta = 2.0 * (xy @ N_BAND)
    c = (i, j, pt, nrm, np.full(len(i), -1.0), np.zeros(len(i)))
    run = fake_run([snapshot(xy, 0.0, c), snapshot(xy, theta, c)], rolling="elastic_plastic",
                   rolling_stiffness_resolved=100.0, rolling_eta=1e9)
    df, summary = cosserat_comparison(run, model_result, BAND, 0, 1)
    assert set(df["source"]) == {"dem", "model"}
    # replayed springs of the planted curvature: M = k_r Δθ, B = √3 k_r
    assert summary.dem.modulus_roll == pytest.approx(math.sqrt(3) * 100.0, rel=1e-9)
    assert summary.model.modulus_2_14 > 0
    line = cosserat_summary_line(summary)
    c = summary.couple_stress
    assert f"{c.dem.modulus_roll_over_p_d2:.3g}" in line
    # DEM springs of 100 N·m (cap η = 1e9) against the model's 1700 N·m: labelled
    assert not c.like_for_like
    assert ("NOT like for like (DEM rolling elastic_plastic (k = 100 N·m, capped at η R_eff|f_n|, "
            "η = 1e+09), model ms_gs (k = 1700 N·m, uncapped)): two materials, not a verdict on "
            "(2.14)") in line
    # the model's band-centre rolling modulus over the same (the DEM's) p d²
    assert c.model.modulus_roll_band == pytest.approx(summary.model.modulus_2_14_roll)
    assert c.model.modulus_roll_band_over_p_d2 == pytest.approx(
        c.model.modulus_roll_band / c.p_d2, rel=1e-12)
    fig = plot_band_profiles(df, summary)
    fig.savefig(tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 10_000


def test_tangential_displacement_of_a_planted_band_without_the_stretch():
    rng = np.random.default_rng(5)
    xy = hex_lattice(50, 58, jitter=0.1 * D, rng=rng)
    s = np.array([math.cos(math.radians(BETA)), math.sin(math.radians(BETA))])
    xi, zeta = xy @ N_BAND, xy @ s
    jump, w, stretch = 2e-3, 2 * D, 0.01                    # m, m, along-band strain
    ut = 0.5 * jump * np.tanh(xi / w) + stretch * zeta
    run = fake_run([snapshot(xy, 0.0), snapshot(xy + ut[:, None] * s, 0.0)])
    df = band_profiles(run, BAND, 0, 1, half_width=6.0)
    z = df["xi_d"].to_numpy() * D
    # strip means of tanh over 1 d strips (no noise: the strip average is the only error)
    ref = np.array([np.mean(0.5 * jump * np.tanh(xi[np.abs(xi - c) < 0.5 * D] / w)) for c in z])
    np.testing.assert_allclose(df["u_t"], ref - ref[len(ref) // 2], atol=2e-3 * jump)
    assert np.all(df["u_t_se"] < 1e-2 * jump)   # the stretch (1e-2 × 0.1 m over a segment) is gone


def test_model_rolling_modulus_is_the_closed_form_at_an_isotropic_microslip_state():
    """(1.2)'s rolling part with (2.12) in microslip, M = 2 k_MS R κ·n, and the
    isotropic Φ = N/(2π) of (1.3) (χ = 0):

        μ_α = (1 − ν)/(πR) ∫₀^{2π} M n_α Φ dθ
            = (1 − ν)/(πR) · N/(2π) · 2 k_MS R κ_β ∫ n_α n_β dθ
            = (1 − ν)/(πR) · N/(2π) · 2 k_MS R · π κ_α = (1 − ν) N k_MS/π · κ_α,

    so B_roll = s·∂μ/∂κ·s = (1 − ν) N k_MS/π along any unit s, k_GS absent
    (no contact slides).  a(ν) with N = Z is a(ν) Z/N(ν): B scales by Z/N."""
    p = continuum.paper_params(k_ms=300.0, k_gs=900.0)
    eps = -1e-3 * np.eye(2)                     # isotropic compression: f^t = 0, all in microslip
    assert np.all(continuum.regions(p, eps, np.zeros(2)).modes == continuum.MS)
    for nu, angle in ((0.2, 0.3), (0.15, 2.0)):
        s = np.array([math.cos(angle), math.sin(angle)])
        n_nu = float(continuum.coordination_number(nu))
        closed = (1 - nu) * n_nu * p.k_ms / math.pi
        assert model_rolling_modulus(p, eps, nu, s) == pytest.approx(closed, rel=1e-12)
        z = 4.3
        assert model_rolling_modulus(p, eps, nu, s, coordination=z) == pytest.approx(
            closed * z / n_nu, rel=1e-12)


def test_interior_pressure_of_a_planted_uniform_stress():
    sig = np.array([[-2.0e5, 3.0e4], [3.0e4, -5.0e5]])
    xy, c = _stress_lattice(sig)
    s1 = snapshot(xy, 0.0, c)
    # f = (A_p/3R) σ·n on every contact: every interior disk carries σ exactly
    assert compare.love_weber(s1, compare.region_mask(s1)).p == pytest.approx(3.5e5, rel=1e-9)


def test_rolling_laws_like_for_like_only_when_one_uncapped_law():
    model = model_rolling_law(continuum.paper_params())         # k_MS = k_GS = 250 N·m
    same = dem.BiaxialConfig(contact_law="spring", rolling="ms_gs", k_ms=250.0, k_gs=250.0)
    assert dem_rolling_law(same) == compare.RollingLaw(law="ms_gs", k_ms=250.0, k_gs=250.0,
                                                       eta=None)
    assert dem_rolling_law(same).to_dict() == {"law": "ms_gs", "k_ms": 250.0, "k_gs": 250.0,
                                               "eta": None}
    assert same_rolling_law(dem_rolling_law(same), model)
    near = dataclasses.replace(same, k_ms=250.0 * (1 + 1e-12))
    assert same_rolling_law(dem_rolling_law(near), model)
    for bad in (dataclasses.replace(same, rolling="ms_gs_capped"),        # a cap
                dataclasses.replace(same, k_ms=250.0 * (1 + 1e-6)),  # stiffness
                dataclasses.replace(same, k_gs=100.0),
                dem.BiaxialConfig(rolling="elastic_plastic", rolling_stiffness=250.0),  # always capped
                dem.BiaxialConfig(rolling="none")):
        assert not same_rolling_law(dem_rolling_law(bad), model), bad.rolling
    capped = dem_rolling_law(dem.BiaxialConfig(rolling="elastic_plastic", rolling_stiffness=100.0))
    assert capped == compare.RollingLaw(law="elastic_plastic", k_ms=100.0, k_gs=100.0, eta=0.1)
    assert compare.RollingLaw.from_dict(capped.to_dict()) == capped


def test_comparison_against_a_model_without_band_stage_writes_both_moduli(tmp_path):
    """A planted DEM band (uniform curvature κ along n, the model's rolling
    law ms_gs with k = 250 N·m recorded in ``mr``) against a model that
    stopped before bifurcating: the DEM rows and cosserat.json with both
    rolling moduli.  On the hexagonal lattice Z = 6 = N(ν) (ν = 1 − π/(2√3),
    the lower end of (2.16)), so the model's closed form (1 − ν) Z k/π of
    (2.14) at the DEM's (zero) strain equals the lattice's √3 k exactly."""
    k, kappa_n = 250.0, 2.0
    xy = hex_lattice(40, 46)
    i, j, pt, nrm = lattice_contacts(xy)
    theta = kappa_n * (xy @ N_BAND)
    c = (i, j, pt, nrm, np.full(len(i), -1.0), np.zeros(len(i)))
    run = fake_run([snapshot(xy, 0.0, c, mr=np.zeros(len(i))),
                    snapshot(xy, theta, c, mr=k * (theta[j] - theta[i]))],
                   rolling="ms_gs", k_ms=k, k_gs=k, rolling_eta=0.1)
    params = continuum.paper_params(k_ms=k, k_gs=k)
    model = continuum.BiaxialResult(history=pd.DataFrame(), bifurcation={}, band=pd.DataFrame(),
                                    profiles=pd.DataFrame(), stages={},
                                    params=params)
    ba = SimpleNamespace(band=SimpleNamespace(beta_deg=BETA, xi0=0.0, k0=0, k1=1))
    profiles, cos = _cosserat(run, model, ba, {1: 0, 2: None, 3: None})
    empty = pd.DataFrame()
    pairing = compare.Pairing.from_dict({})
    out = compare.Comparison(stages=empty, scores=empty, path=empty, path_scores=empty,
                             pairing=pairing, band=None, band_profiles=profiles,
                             cosserat=cos).save(tmp_path)
    rows = pd.read_csv(out / "band_profiles.csv")
    assert set(rows["source"]) == {"dem"} and len(rows) == len(profiles) > 0
    back = strict_loads((out / "cosserat.json").read_text())
    assert back["found"] and (back["k0"], back["k1"]) == (0, 1) and "model" not in back["summary"]
    cs = back["summary"]["couple_stress"]
    assert cs["Z"] == pytest.approx(6.0, rel=1e-12) and cs["N_nu"] == pytest.approx(6.0, rel=1e-9)
    assert cs["p"] == pytest.approx(math.sqrt(3) / (2 * R), rel=1e-9)   # σ = (√3/2) f_n/R I
    assert cs["p_d2"] == pytest.approx(cs["p"] * D * D, rel=1e-12)
    dem_b, model_m = cs["dem"], cs["model"]
    assert dem_b["modulus_roll"] == pytest.approx(math.sqrt(3) * k, rel=1e-9)
    for key in ("modulus_roll_at_z", "modulus_roll_at_n", "modulus_roll_at_active_z"):
        assert model_m[key] == pytest.approx(math.sqrt(3) * k, rel=1e-9)
    # the affine rotation field on the lattice's own network: k Σ (ℓ·s)² / A
    # = k (2R)² (3/2) / (2√3 R²) = √3 k, so the planted (affine) band has
    # rotational affinity 1
    assert dem_b["modulus_roll_affine"] == pytest.approx(math.sqrt(3) * k, rel=1e-9)
    assert dem_b["rotational_affinity"] == pytest.approx(1.0, rel=1e-9)
    for key in ("modulus_roll_at_z", "modulus_roll_at_n", "modulus_roll_at_active_z"):
        assert model_m[key + "_over_p_d2"] == pytest.approx(model_m[key] / cs["p_d2"], rel=1e-12)
    assert dem_b["modulus_roll_over_p_d2"] == pytest.approx(dem_b["modulus_roll"] / cs["p_d2"])
    assert model_m["contact_fraction"] == pytest.approx(1.0, rel=1e-12)
    assert cs["like_for_like"] is True
    assert "like for like (both rolling ms_gs (k = 250 N·m, uncapped))" in back["line"]
    assert "NOT like for like" not in back["line"] and "model: no band stage" in back["line"]
    # NaN became null (a linear θ_p has no half-maximum width), and NaN again when read back
    assert back["summary"]["dem"]["theta_p_fwhm_d"] is None and math.isnan(
        cos.summary.dem.theta_p_fwhm_d)
    loaded = compare.CosseratComparison.from_dict(back)   # as Comparison.load reads it
    assert math.isnan(loaded.summary.dem.theta_p_fwhm_d) and loaded.summary.model is None
    assert loaded.summary.couple_stress.model.modulus_roll_band is None
    # read back, it writes the same text (keys, order, values, null)
    assert dem.strict_json(loaded.to_dict(), indent=2) == (out / "cosserat.json").read_text()
    fig = plot_band_profiles(profiles, cos.summary)
    assert "no band stage" in fig.axes[1].get_title()
