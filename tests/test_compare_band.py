"""compare local strain and band detection on particle sets whose answers
are known (docs/measures.md, "Local strain" and "Shear band").

Synthetic sets: a hexagonal lattice of spacing d = 1 (40 × 80 disks, about
40 d × 69 d), jittered by 0.02 d unless said otherwise.  A planted simple-shear
band at β to x1 through the centre c: tangential displacement
u = Δ · ½[1 + erf(ξ/(√2 w))] s with ξ = (x − c) · n(β), s = (cos β, sin β),
so the shear strain is a Gaussian of σ = w across the band, FWHM W = 2.3548 w.
"""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from scipy.special import erf

import compare
from compare.measures._band_width import _gaussian, _gaussian_jacobian
from compare import FWHM_PER_SIGMA, displacement_width
from compare.measures._band import (BAND_STRIP_WIDTH, LOCALISATION_ONSET,
                                    PERSIST_ANGLE, SHUFFLES, STRIP_WIDTH, BandAnalysis,
                                    StrainWindow, analyse_band, away_from_platens, band_scan,
                                    localisation_onset, shuffled_contrast,
                                    shuffled_scan, strip_profile)
from compare.measures._strain import (NEIGHBOUR_RADIUS, local_strain, relative_rotation, shear_strain,
                             snapshot_strain)

D = 1.0  # mean diameter of the synthetic sets


def lattice(n=40, jitter=0.02, seed=0):
    """Hexagonal lattice, spacing D, n columns × 2n rows, jittered by jitter·D."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.arange(n) * D, np.arange(2 * n) * D * math.sqrt(3) / 2)
    x = x + 0.5 * D * (np.arange(2 * n)[:, None] % 2)
    pts = np.column_stack([x.ravel(), y.ravel()])
    return pts + rng.normal(0, jitter * D, pts.shape)


def band_displacement(x0, beta_deg, fwhm, jump, centre=None):
    """Displacement (N, 2) of a simple-shear band: jump · ½[1 + erf(ξ/(√2 w))] s."""
    c = x0.mean(axis=0) if centre is None else centre
    b = math.radians(beta_deg)
    s = np.array([math.cos(b), math.sin(b)])
    xi = (x0 - c) @ np.array([-math.sin(b), math.cos(b)])
    w = fwhm / FWHM_PER_SIGMA
    return jump * 0.5 * (1 + erf(xi / (math.sqrt(2) * w)))[:, None] * s


def normal(beta_deg):
    b = math.radians(beta_deg)
    return np.array([-math.sin(b), math.cos(b)])


# ---------------------------------------------------------------- local strain

def test_local_strain_of_affine_map_is_exact():
    x0 = lattice()
    F = np.array([[1.01, 0.004], [-0.002, 0.985]])
    x1 = x0 @ F.T + np.array([0.3, -0.7])  # translation does not matter
    s = local_strain(x0, x1, D)
    e = 0.5 * (F + F.T) - np.eye(2)
    np.testing.assert_allclose(s.F, np.broadcast_to(F, s.F.shape), rtol=0, atol=1e-13)
    np.testing.assert_allclose(s.strain, np.broadcast_to(e, s.strain.shape), rtol=0, atol=1e-13)
    np.testing.assert_allclose(s.gamma, math.hypot(0.5 * (e[0, 0] - e[1, 1]), e[0, 1]), rtol=1e-10)
    np.testing.assert_allclose(s.omega, 0.5 * (F[1, 0] - F[0, 1]), rtol=1e-10)
    np.testing.assert_allclose(s.volumetric, np.trace(e), rtol=1e-10)
    np.testing.assert_allclose(s.d2min, 0.0, atol=1e-24)
    # 6 neighbours inside the lattice (the next shell is at √3 d > 1.5 d), fewer on the edges
    assert np.median(s.n_neighbours) == 6 and s.n_neighbours.max() == 6 and s.n_neighbours.min() >= 2


def test_homogeneous_strain_of_no_motion_is_zero_and_of_an_affine_map_exact():
    """H = 0 exactly when nothing moved (H is solved from the displacements,
    not as F − I, whose rounding left 1e-16 and tipped the ladder's contacts
    on their cap), and a planted H with a translation to 1e-13."""
    x0 = lattice(seed=1)
    np.testing.assert_array_equal(compare.homogeneous_strain(x0, x0), np.zeros((2, 2)))
    H = np.array([[0.01, 0.002], [-0.001, -0.03]])
    got = compare.homogeneous_strain(x0, x0 @ (np.eye(2) + H).T + np.array([3.0, -1.0]))
    np.testing.assert_allclose(got, H, rtol=0, atol=1e-13)


def test_rigid_rotation_has_no_strain_and_no_relative_rotation():
    x0 = lattice(seed=4)
    a = 0.01
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    s = local_strain(x0, x0 @ R.T, D)
    # small-strain measures of F = R: ε = (cos a − 1) I (isotropic), ω = sin a
    np.testing.assert_allclose(s.gamma, 0.0, atol=1e-14)
    np.testing.assert_allclose(s.volumetric, 2 * (math.cos(a) - 1), rtol=1e-8)
    np.testing.assert_allclose(s.omega, math.sin(a), rtol=1e-12)
    rel = relative_rotation(np.zeros(len(x0)), np.full(len(x0), a), s.omega)
    np.testing.assert_allclose(rel, a - math.sin(a), rtol=1e-6)


def test_d2min_of_one_displaced_disk():
    """Perfect lattice, one interior disk k moved by δ: its 6 neighbours sit
    symmetrically (Σ r⁰ = 0), so F_k = I and D²min_k = 6 |δ|² exactly; disks
    whose neighbourhood does not hold k have D²min = 0."""
    x0 = lattice(jitter=0.0)
    k = int(np.argmin(np.sum((x0 - x0.mean(axis=0)) ** 2, axis=1)))
    delta = np.array([0.03, -0.02])
    x1 = x0.copy()
    x1[k] += delta
    s = local_strain(x0, x1, D)
    np.testing.assert_allclose(s.F[k], np.eye(2), atol=1e-14)
    np.testing.assert_allclose(s.d2min[k], 6 * delta @ delta, rtol=1e-12)
    far = np.linalg.norm(x0 - x0[k], axis=1) > NEIGHBOUR_RADIUS * D
    np.testing.assert_allclose(s.d2min[far], 0.0, atol=1e-28)
    assert np.all(s.d2min[~far] > 0)


def test_local_strain_of_isolated_disks_is_nan():
    x0 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [10.0, 10.0], [11.0, 10.0]])
    s = local_strain(x0, 1.01 * x0, D)
    np.testing.assert_allclose(s.gamma[:3], 0.0, atol=1e-15)
    np.testing.assert_allclose(s.volumetric[:3], 0.02, rtol=1e-12)
    assert np.all(np.isnan(s.gamma[3:])) and np.all(np.isnan(s.d2min[3:]))
    assert s.n_neighbours.tolist() == [2, 2, 2, 1, 1]


def test_shear_strain_broadcasts():
    e = np.array([[[0.01, 0.002], [0.002, -0.01]], [[0.0, 0.0], [0.0, 0.0]]])
    np.testing.assert_allclose(shear_strain(e), [math.hypot(0.01, 0.002), 0.0], rtol=1e-15)
    np.testing.assert_allclose(shear_strain(e[None]), shear_strain(e)[None], rtol=0)
    with pytest.raises(ValueError, match=r"expected \(\.\.\., 2, 2\)"):
        shear_strain(np.zeros(3))


def test_local_strain_validates():
    with pytest.raises(ValueError, match=r"x0.shape = \(3,\)"):
        local_strain(np.zeros(3), np.zeros(3), D)
    with pytest.raises(ValueError, match="like x0"):
        local_strain(np.zeros((3, 2)), np.zeros((4, 2)), D)
    with pytest.raises(ValueError, match="d = 0"):
        local_strain(np.zeros((3, 2)), np.zeros((3, 2)), 0)


def _snapshot(x, angle, ids=None):
    n = len(x)
    ids = np.arange(n) if ids is None else ids
    p = pd.DataFrame({"id": ids, "x": x[:, 0], "y": x[:, 1], "r": np.full(n, 0.5 * D),
                      "theta_p": angle})
    return SimpleNamespace(particles=p, boundary={})


def test_snapshot_strain_matches_rows_by_id():
    x0 = lattice(n=12, seed=5)
    n = len(x0)
    rng = np.random.default_rng(6)
    x1 = x0 + band_displacement(x0, 30.0, 3.0, 0.2) + rng.normal(0, 1e-3, x0.shape)
    a0, a1 = rng.normal(0, 0.1, n), rng.normal(0, 0.1, n)
    ls, rel = snapshot_strain(_snapshot(x0, a0), _snapshot(x1, a1))
    direct = local_strain(x0, x1, D)
    np.testing.assert_array_equal(ls.gamma, direct.gamma)
    np.testing.assert_array_equal(rel, (a1 - a0) - direct.omega)
    perm = rng.permutation(n)  # the second snapshot's rows in another order
    ls_p, rel_p = snapshot_strain(_snapshot(x0, a0), _snapshot(x1[perm], a1[perm], ids=perm), D)
    np.testing.assert_array_equal(ls_p.gamma, direct.gamma)
    np.testing.assert_array_equal(rel_p, rel)
    with pytest.raises(ValueError, match="not particle ids"):
        snapshot_strain(_snapshot(x0, a0), _snapshot(x1, a1, ids=np.arange(n) + 1), D)


# ---------------------------------------------------------------- band scan

def test_strip_profile_means_and_support():
    xi = np.repeat(np.arange(10.0), 5) + 0.5  # 5 disks per 1 d bin
    v = np.repeat(np.arange(10.0), 5)
    c, m = strip_profile(xi, v, D, 3)
    np.testing.assert_allclose(c, np.arange(8) + 0.5 + 1.5)
    np.testing.assert_allclose(m, np.arange(8) + 1.0)
    c, m = strip_profile(xi[::2], v[::2], D, 3)  # fewer than 5 per bin: no strip counts
    assert c.size == 0 and m.size == 0


@pytest.mark.parametrize("beta", [35.0, 77.0, 128.0])
@pytest.mark.parametrize("fwhm", [2.0, 3.0, 8.0])
def test_gaussian_field_band(beta, fwhm):
    """A Gaussian field of FWHM W (no local strain in between) plus 5 %
    uniform noise: direction exact, position within 1 d, the FWHM estimator
    itself within 3 %."""
    x = lattice(seed=1)
    c = x.mean(axis=0)
    xi = (x - c) @ normal(beta)
    w = fwhm / FWHM_PER_SIGMA
    value = 0.01 + np.exp(-0.5 * (xi / w) ** 2) + np.random.default_rng(2).uniform(0, 0.05, len(x))
    res = band_scan(x, value, D, strip=3)
    assert res.beta_deg == pytest.approx(beta, abs=1e-9)
    np.testing.assert_allclose(res.xi0, c @ normal(beta), atol=1.0 * D)
    np.testing.assert_allclose(res.thickness_d, fwhm, rtol=0.03)


@pytest.mark.parametrize("beta", [35.0, 128.0])
@pytest.mark.parametrize("fwhm", [3.0, 6.0, 10.0])
def test_planted_shear_band_is_recovered(beta, fwhm):
    """Local strain of a planted simple-shear band: direction exact on the
    1° scan grid; position within 1 d (1 d bins); the Gaussian FWHM of the
    strain profile broadened by the 1.5 d neighbourhood, FWHM² = W² + b²
    with b² in [0.5, 3] d² (b ≈ 1.3 d); the erf fit of the displacement
    exact to 1 %; peak strain γ = Δ/(2√(2π) w) within 5 %."""
    x0 = lattice(seed=1)
    jump = 0.05
    x1 = x0 + band_displacement(x0, beta, fwhm, jump)
    s = local_strain(x0, x1, D)
    res = band_scan(x0, s.gamma, D, strip=3)
    assert res.beta_deg == pytest.approx(beta, abs=1e-9)
    assert res.angle_to_x1_deg == pytest.approx(min(beta, 180 - beta), abs=1e-9)
    np.testing.assert_allclose(res.xi0, x0.mean(axis=0) @ normal(beta), atol=1.0 * D)
    assert 0.5 <= res.thickness_d ** 2 - fwhm ** 2 <= 3.0
    keep = np.ones(len(x0), bool)
    got = displacement_width(x0, x1, D, keep, res.beta_deg, res.xi0)
    np.testing.assert_allclose(got, fwhm, rtol=0.01)
    w = fwhm / FWHM_PER_SIGMA
    np.testing.assert_allclose(np.nanmax(s.gamma), jump / (2 * math.sqrt(2 * math.pi) * w), rtol=0.05)


@pytest.mark.parametrize("beta", [21.6, 60.4, 143.3])
def test_off_grid_band_within_the_scan_step(beta):
    x0 = lattice(seed=7)
    x1 = x0 + band_displacement(x0, beta, 5.0, 0.05)
    res = band_scan(x0, local_strain(x0, x1, D).gamma, D)
    assert abs(res.beta_deg - beta) <= 1.0
    np.testing.assert_allclose(res.xi0, x0.mean(axis=0) @ normal(res.beta_deg), atol=1.5 * D)
    assert 5.0 <= res.thickness_d <= 6.0


def test_displacement_width_with_homogeneous_part_and_noise():
    """Band of strain FWHM 4 d at 50° off the centre, on top of a
    homogeneous deformation and 0.002 d of non-affine noise."""
    x0 = lattice(seed=3)
    c = x0.mean(axis=0) + np.array([3.0, -2.0])
    rng = np.random.default_rng(8)
    x1 = (x0 + band_displacement(x0, 50.0, 4.0, 0.8, centre=c)
          + (x0 - c) @ np.array([[0.01, 0.003], [0.0, -0.02]]).T + rng.normal(0, 0.002, x0.shape))
    got = displacement_width(x0, x1, D, np.ones(len(x0), bool), 50.0, float(c @ normal(50.0)))
    np.testing.assert_allclose(got, 4.0, rtol=0.02)


def test_displacement_width_recovers_an_exact_erf_to_rounding():
    """A noiseless erf displacement (FWHM 4 d, homogeneous part included) is
    the fitted model itself: the width comes back to 1e-9, not to the 1.5e-8
    tolerances of a fit with finite-difference derivatives (the exact
    Jacobian of the fit, checked here through its result)."""
    x0 = lattice(seed=3)
    c = x0.mean(axis=0) + np.array([3.0, -2.0])
    x1 = (x0 + band_displacement(x0, 50.0, 4.0, 0.8, centre=c)
          + (x0 - c) @ np.array([[0.01, 0.003], [0.0, -0.02]]).T)
    got = displacement_width(x0, x1, D, np.ones(len(x0), bool), 50.0, float(c @ normal(50.0)) + 0.7)
    np.testing.assert_allclose(got, 4.0, rtol=1e-9)


def test_gaussian_jacobian_is_the_derivative():
    """The Jacobian of the band-profile fit against central differences."""
    z = np.linspace(-5.0, 5.0, 41)
    q = np.array([0.3, 1.7, 0.4, 1.2])
    h = 1e-6
    fd = np.column_stack([(_gaussian(z, *(q + h * e)) - _gaussian(z, *(q - h * e))) / (2 * h)
                          for e in np.eye(4)])
    np.testing.assert_allclose(_gaussian_jacobian(z, *q), fd, atol=1e-9)


def test_shuffled_field_has_no_band():
    """The planted band localises (contrast / shuffled ≥ 2); the same values
    shuffled among the disks, or plain noise, do not (ratio ≈ 1)."""
    x0 = lattice(seed=1)
    gamma = local_strain(x0, x0 + band_displacement(x0, 35.0, 6.0, 0.05), D).gamma
    keep = np.ones(len(x0), bool)
    rng = np.random.default_rng(0)
    band = band_scan(x0, gamma, D, keep)
    ref = shuffled_contrast(x0, gamma, D, keep, rng)
    assert band.contrast / ref >= 2 * LOCALISATION_ONSET
    shuffled = rng.permutation(gamma)
    c_shuf = band_scan(x0, shuffled, D, keep).contrast
    assert c_shuf / shuffled_contrast(x0, shuffled, D, keep, rng) < 1.25
    assert c_shuf < 0.3 * band.contrast
    noise = rng.uniform(0.0, 1.0, len(x0))
    c_noise = band_scan(x0, noise, D, keep).contrast
    assert c_noise < 1.15
    assert c_noise / shuffled_contrast(x0, noise, D, keep, rng) < 1.1


def test_concentration_does_not_depend_on_the_specimen_size():
    """A band 5 d wide at 35° in which a multiplicative noise field
    (lognormal, σ = 0.5, the shape of a DEM strain field) is 4 times larger,
    on 968 and 3872 disks (the DEM's quick and paper sizes).  Its
    concentration (strip mean / mean of the other disks) is 4 up to the
    strip's misalignment with the band's edges (at most one of its five 1 d
    bins outside the band: ≥ 3.0) on both sizes, and the same on both within
    15 %; its contrast is not: it is bounded by the strip's share f of the
    disks, c = r/(f r + 1 − f), smaller on the smaller specimen.  The
    localisation ratio, concentration over that of SHUFFLES shuffled
    fields, is ≥ 2 on both; the noise field alone has a ratio of 1 (< 1.15)."""
    found = {}
    for n in (22, 44):
        x = lattice(n=n, seed=0)
        rng = np.random.default_rng(0)
        xi = (x - x.mean(axis=0)) @ normal(35.0)
        noise = rng.lognormal(0.0, 0.5, len(x))
        v = noise * np.where(np.abs(xi) < 2.5 * D, 4.0, 1.0)
        keep = np.ones(len(x), bool)

        def ratio(field):
            refs = [shuffled_scan(x, field, D, keep, rng) for _ in range(SHUFFLES)]
            return band_scan(x, field, D).concentration / np.mean([r.concentration for r in refs])

        band = band_scan(x, v, D)
        assert abs(band.beta_deg - 35.0) <= 2.0
        assert 3.0 <= band.concentration <= 4.4
        f = np.mean(np.abs(x @ band.normal - band.xi0) < 2.5 * D)
        np.testing.assert_allclose(band.contrast, band.concentration
                                   / (f * band.concentration + 1 - f), rtol=0.05)
        assert ratio(v) >= LOCALISATION_ONSET
        assert ratio(noise) < 1.15
        found[n] = band
    small, large = found[22], found[44]
    assert abs(small.concentration / large.concentration - 1) < 0.15
    assert small.contrast < large.contrast


def test_shuffled_contrast_is_one_permutation_of_the_kept_disks():
    x = lattice(n=16, seed=2)
    v = np.random.default_rng(3).uniform(size=len(x))
    keep = x[:, 1] > 5.0
    want = v.copy()
    want[keep] = np.random.default_rng(11).permutation(v[keep])
    got = shuffled_contrast(x, v, D, keep, np.random.default_rng(11))
    assert got == band_scan(x, want, D, keep).contrast


def test_band_scan_ignores_excluded_and_nan_disks():
    x0 = lattice(seed=1)
    gamma = local_strain(x0, x0 + band_displacement(x0, 128.0, 4.0, 0.05), D).gamma.copy()
    keep = (x0[:, 1] > 3 * D) & (x0[:, 1] < x0[:, 1].max() - 3 * D)
    ref = band_scan(x0, gamma, D, keep)
    junk = gamma.copy()
    junk[~keep] = 1e3  # excluded disks do not count
    junk[np.flatnonzero(keep)[::50]] = np.nan  # nor do nan values
    res = band_scan(x0, junk, D, keep)
    assert res.beta_deg == ref.beta_deg == pytest.approx(128.0)
    np.testing.assert_allclose(res.contrast, ref.contrast, rtol=0.05)
    with pytest.raises(ValueError, match="no finite values"):
        band_scan(x0, np.full(len(x0), np.nan), D)
    with pytest.raises(ValueError, match=r"value.shape = \(3,\)"):
        band_scan(x0, np.ones(3), D)


def test_away_from_platens():
    x = np.column_stack([np.zeros(5), [0.5, 3.1, 5.0, 6.9, 9.5]])
    m = away_from_platens(x, {"y_bottom": 0.0, "y_top": 10.0}, D)
    assert m.tolist() == [False, True, True, True, False]


# ---------------------------------------------------------------- onset rule

def _window(k0, beta, loc, xi0=0.0):
    return StrainWindow(beta_deg=beta, angle_to_x1_deg=min(beta, 180 - beta), contrast=loc,
                        concentration=loc, xi0=xi0, thickness_d=4.0, k0=k0, k1=k0 + 4,
                        eps_from=0.0025 * k0, eps_to=0.0025 * (k0 + 4), contrast_shuffled=1.0,
                        concentration_shuffled=1.0, localisation=loc)


def test_onset_needs_two_consecutive_windows_with_the_same_band():
    d = 0.01
    w = [_window(0, 40.0, 1.5), _window(4, 40.0, 2.5), _window(8, 130.0, 3.0),  # microband, then another
         _window(12, 131.0, 1.9), _window(16, 50.0, 2.2), _window(20, 178.0, 2.1),
         _window(24, 2.0 + PERSIST_ANGLE - 4.0, 2.0, xi0=0.5 * d)]
    # 178° and 8° differ by 10° modulo 180°: the same band; shift 0.5 d ≤ 5 d
    assert localisation_onset(w, d) is w[5]
    assert localisation_onset(w[:6], d) is None  # 130/131 fails the threshold, 50/178 the angle
    far = w[:6] + [_window(24, 179.0, 2.0, xi0=5.5 * d)]  # 5.5 d away
    assert localisation_onset(far, d) is None
    assert localisation_onset(w[:6], d, threshold=1.9) is w[2]
    assert localisation_onset([], d) is None and localisation_onset(w[:1], d) is None


# ---------------------------------------------------------------- a whole run

def synthetic_run(n_snapshots=17, seed=0):
    """A run of hexagonal-lattice disks (~40 d × 69 d, 3200 disks) with
    0.003 d of independent non-affine noise in every snapshot (the
    background strain of every window); a transient microband at 110° to
    x1, strain FWHM 3 d, sliding 0.15 d per snapshot in snapshots 0 → 4;
    then a band at 40° to x1, strain FWHM 6 d, sliding 0.25 d per snapshot
    from snapshot 4 on; −ε22 = 0.25 % per snapshot, q/p peaks at snapshot 6.
    (No homogeneous deformation: it would turn the band line of the
    reference configuration away from 40° in the current one.)"""
    x0 = lattice(seed=10)
    rng = np.random.default_rng(seed)
    n = len(x0)
    eps = 0.0025 * np.arange(n_snapshots)
    micro = band_displacement(x0, 110.0, 3.0, 0.15)
    x4 = x0 + 4 * micro  # the band is planted on the configuration where it starts
    band = band_displacement(x4, 40.0, 6.0, 0.25)
    snaps = []
    for k in range(n_snapshots):
        x = x0 + min(k, 4) * micro + max(k - 4, 0) * band + rng.normal(0, 0.003, x0.shape)
        p = pd.DataFrame({"id": np.arange(n), "x": x[:, 0], "y": x[:, 1], "r": np.full(n, 0.5 * D),
                          "theta_p": rng.normal(0, 1e-3, n)})
        snaps.append(SimpleNamespace(particles=p, boundary={"y_bottom": x[:, 1].min() - 0.5,
                                                            "y_top": x[:, 1].max() + 0.5}))
    q = 0.4 - 5.0 * (eps - eps[6]) ** 2   # q/p at the snapshots (no contacts to take it from)
    history = pd.DataFrame({"eps22": -eps})
    return SimpleNamespace(history=history, config=SimpleNamespace(radius=0.5 * D, output_every=0.0025),
                           n_snapshots=n_snapshots, snapshot=lambda k: snaps[k], q_over_p=q)


def test_analyse_band_on_a_synthetic_run():
    """Windows: the microband and the band within the 1° scan step, the
    onset at the band's first window (the microband localises too, but
    alone).  The band of the accumulated field is scanned with 8 d strips,
    wider than the 6 d band: its contrast is flat to 0.5 % over ±2° around
    40° here, so its direction is asserted to 2° and the erf thickness,
    measured across that direction, to 10 %."""
    run = synthetic_run()
    res = analyse_band(run, q_over_p=run.q_over_p)
    assert isinstance(res, BandAnalysis)
    assert [(w.k0, w.k1) for w in res.windows] == [(0, 4), (4, 8), (8, 12), (12, 16)]
    c = run.snapshot(4).particles[["x", "y"]].to_numpy().mean(axis=0)
    micro = res.windows[0]
    assert abs(micro.beta_deg - 110.0) <= 1.0 and micro.localisation >= LOCALISATION_ONSET
    for w in res.windows[1:]:
        assert abs(w.beta_deg - 40.0) <= 1.0 and w.localisation >= LOCALISATION_ONSET
        np.testing.assert_allclose(w.xi0, c @ normal(w.beta_deg), atol=1.0 * D)
        assert 0.5 <= w.thickness_d ** 2 - 36.0 <= 3.0
    assert res.onset is res.windows[1]  # the microband alone does not count
    assert res.peak_axial_strain == pytest.approx(0.015) and res.peak_q_over_p == pytest.approx(0.4)
    b = res.band
    assert (b.k0, b.k1) == (6, 16) and (b.eps_from, b.eps_to) == (pytest.approx(0.015), pytest.approx(0.04))
    assert abs(b.beta_deg - 40.0) <= 2.0 and b.localisation >= LOCALISATION_ONSET
    np.testing.assert_allclose(b.xi0, c @ normal(b.beta_deg), atol=1.0 * D)
    np.testing.assert_allclose(b.thickness_erf_d, 6.0, rtol=0.10)
    assert 0.5 <= b.thickness_d ** 2 - 36.0 <= 6.0
    assert b.thickness_windows_median_d == pytest.approx(np.median([w.thickness_d for w in res.windows[2:]]))
    # the same seed gives the same numbers; another seed changes the shuffled contrasts only
    d0 = res.to_dict()
    assert analyse_band(run, q_over_p=run.q_over_p).to_dict() == d0
    d1 = analyse_band(run, seed=1, q_over_p=run.q_over_p).to_dict()
    assert d1["band"]["contrast"] == d0["band"]["contrast"]
    assert d1["band"]["contrast_shuffled"] != d0["band"]["contrast_shuffled"]


def test_band_analysis_to_dict_has_the_fields_of_the_script_json():
    run = synthetic_run(n_snapshots=13, seed=2)
    res = analyse_band(run, q_over_p=run.q_over_p)
    d = json.loads(json.dumps(res.to_dict()))
    assert list(d) == ["windows", "onset", "band", "peak_q_over_p", "peak_axial_strain", "window",
                       "localisation_onset", "strip_width_d", "band_strip_width_d", "neighbour_radius_d"]
    window_keys = ["beta_deg", "angle_to_x1_deg", "contrast", "concentration", "xi0", "thickness_d",
                   "k0", "k1", "eps_from", "eps_to", "contrast_shuffled", "concentration_shuffled",
                   "localisation"]
    assert all(list(w) == window_keys for w in d["windows"])
    assert d["onset"] == d["windows"][1]
    assert list(d["band"]) == ["beta_deg", "angle_to_x1_deg", "contrast", "concentration", "xi0",
                               "thickness_d", "contrast_shuffled", "concentration_shuffled",
                               "localisation", "thickness_erf_d", "k0", "k1", "eps_from", "eps_to",
                               "thickness_windows_median_d"]
    assert (d["window"], d["localisation_onset"], d["strip_width_d"], d["band_strip_width_d"],
            d["neighbour_radius_d"]) == (0.01, LOCALISATION_ONSET, STRIP_WIDTH, BAND_STRIP_WIDTH,
                                         NEIGHBOUR_RADIUS)
    assert isinstance(d["band"]["k0"], int) and isinstance(d["windows"][0]["eps_to"], float)
