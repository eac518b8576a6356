"""compare fabric, coordination, direction density and region selection on
synthetic snapshots whose answers are known (docs/measures.md)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import compare
import dem
from compare_helpers import sample_directions

R = 0.005  # disk radius of the synthetic sets, m


def pair_snapshot(theta, fn=None, ft=None, mode=None):
    """One contact per pair of disks (2k, 2k+1) with normal direction theta
    (positions do not enter the fabric; no boundary, so nothing is excluded).
    Built with the unchecked constructor: the replica loops below make
    hundreds of snapshots and from_frames' checks cost 10x the measure."""
    m = theta.size
    p = pd.DataFrame({"id": np.arange(2 * m), "x": np.zeros(2 * m), "y": np.zeros(2 * m),
                      "r": np.full(2 * m, R)})
    c = pd.DataFrame({"i": np.arange(0, 2 * m, 2), "j": np.arange(1, 2 * m, 2),
                      "nx": np.cos(theta), "ny": np.sin(theta),
                      "fn": -np.ones(m) if fn is None else fn,
                      "ft": np.zeros(m) if ft is None else ft,
                      "mode": np.full(m, "MS") if mode is None else mode,
                      "kind": np.full(m, "particle")})
    return dem.Snapshot(p, c)


def frames(xy, pairs, ids=None, fn=-1.0, kind="particle", boundary=None, r=R):
    """A checked snapshot of disks at xy with contacts between rows ``pairs``."""
    xy = np.asarray(xy, dtype=float)
    ids = np.arange(len(xy)) if ids is None else np.asarray(ids)
    p = pd.DataFrame({"id": ids, "x": xy[:, 0], "y": xy[:, 1], "r": r, "theta_p": 0.0,
                      "vx": 0.0, "vy": 0.0, "spin": 0.0})
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    d = xy[pairs[:, 1]] - xy[pairs[:, 0]]
    n = d / np.linalg.norm(d, axis=1)[:, None]
    c = pd.DataFrame({"i": ids[pairs[:, 0]], "j": ids[pairs[:, 1]], "cx": 0.0, "cy": 0.0,
                      "nx": n[:, 0], "ny": n[:, 1], "fn": fn, "ft": 0.0, "mode": "MS",
                      "kind": kind})
    return dem.Snapshot.from_frames(p, c, boundary)


def axial_diff(a, b):
    return float(compare._angles.wrap_axial(a - b))


# -- planted anisotropy ----------------------------------------------------------

@pytest.mark.parametrize("a, theta0", [(0.3, 0.4), (0.15, -1.2), (0.5, np.pi / 2)])
def test_planted_fabric_recovered_within_4_se(a, theta0):
    rng = np.random.default_rng(11)
    m = 5000
    f = compare.fabric(compare.dem_sample(pair_snapshot(sample_directions(rng, m, a, theta0))))
    # every contact is counted from both disks: 2m sides, m independent directions
    assert f.n_contacts == 2 * m
    assert f.n_independent == pytest.approx(m, rel=1e-12)
    assert f.a_c_se == pytest.approx(np.sqrt(2 / m), rel=1e-12)
    # 4 SE: a fixed seed; |z| > 4 has probability 6e-5 for a normal estimator
    assert abs(f.a_c - a) < 4 * f.a_c_se, (f.a_c, f.a_c_se)
    assert abs(axial_diff(f.theta_c, theta0)) < 4 * f.theta_c_se, (f.theta_c, f.theta_c_se)
    assert -np.pi / 2 < f.theta_c <= np.pi / 2


def test_standard_errors_match_replica_scatter():
    """SE(â_c) ≈ √(2/N) and SE(θ̂_c) ≈ 1/(a_c √(2N)) (docs/measures.md) against the
    scatter of 500 replicas of N = 400 contacts at a = 0.3."""
    rng = np.random.default_rng(5)
    a, theta0, m, reps = 0.3, 0.7, 400, 500
    est = np.array([[f.a_c, f.theta_c] for f in
                    (compare.fabric(compare.dem_sample(pair_snapshot(sample_directions(rng, m, a, theta0))))
                     for _ in range(reps))])
    # the exact SE of â is √(2/N) √(1 − a²/2) = 0.977 √(2/N); the SD of 500
    # replicas has a relative SE of 1/√(2·500) = 3.2 %: 15 % covers both at > 4σ
    np.testing.assert_allclose(est[:, 0].std(), np.sqrt(2 / m), rtol=0.15)
    np.testing.assert_allclose(np.std(compare._angles.wrap_axial(est[:, 1] - theta0)),
                               1 / (a * np.sqrt(2 * m)), rtol=0.15)
    # unbiased at this a: mean of 500 replicas within 4 SE of the mean
    assert abs(est[:, 0].mean() - a) < 4 * np.sqrt(2 / m) / np.sqrt(reps)


def test_isotropic_mean_a_c_is_the_noise_floor():
    """E[â_c] = √(π/N_c) for isotropic contacts, with N_c the independent
    contacts (not the 2N_c sides, which would give a floor √2 too low)."""
    rng = np.random.default_rng(3)
    m, reps = 100, 1000
    fabs = [compare.fabric(compare.dem_sample(pair_snapshot(rng.uniform(0, 2 * np.pi, m)))) for _ in range(reps)]
    mean_a = np.mean([f.a_c for f in fabs])
    assert fabs[0].noise_floor == pytest.approx(np.sqrt(np.pi / m), rel=1e-12)
    # â is Rayleigh-like, relative SD √(4/π − 1) = 0.523 per replica, so the
    # mean of 1000 has relative SE 1.65 %: 7 % is > 4σ (and the 1/N
    # correction to the Rayleigh mean is 0.1 %); the wrong floor √(π/2N)
    # is 29 % off
    np.testing.assert_allclose(mean_a, np.sqrt(np.pi / m), rtol=0.07)


def test_tensor_and_phasor_routes_agree():
    rng = np.random.default_rng(8)
    f = compare.fabric(compare.dem_sample(pair_snapshot(sample_directions(rng, 3000, 0.4, -0.9))))
    lam, vec = np.linalg.eigh(f.F)
    # both routes are exact identities on the sample: rounding only (1e-12)
    assert np.trace(f.F) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(2 * (lam[1] - lam[0]), f.a_c, rtol=0, atol=1e-12)
    major = np.arctan2(vec[1, 1], vec[0, 1])
    assert abs(axial_diff(major, f.theta_c)) < 1e-9  # eigenvector angle: ~1e-12/a_c
    c2, s2 = np.cos(2 * f.theta_c), np.sin(2 * f.theta_c)
    np.testing.assert_allclose(f.F, 0.5 * np.eye(2) + f.a_c / 4 * np.array([[c2, s2], [s2, -c2]]),
                               rtol=0, atol=1e-12)


# -- lattices ----------------------------------------------------------------------

def periodic_lattice_snapshot(kind, n=6):
    """Contacts of an n×n periodic lattice (each site's forward neighbours;
    positions are irrelevant to the fabric, the directions are exact)."""
    sites = np.arange(n * n).reshape(n, n)
    if kind == "hex":
        steps = [(1, 0, 0.0), (0, 1, np.pi / 3), (-1, 1, 2 * np.pi / 3)]
    else:
        steps = [(1, 0, 0.0), (0, 1, np.pi / 2)]
    i, j, th = [], [], []
    for di, dj, ang in steps:
        i.append(sites.ravel())
        j.append(np.roll(np.roll(sites, -di, axis=1), -dj, axis=0).ravel())
        th.append(np.full(n * n, ang))
    i, j, th = map(np.concatenate, (i, j, th))
    p = pd.DataFrame({"id": np.arange(n * n), "x": 0.0, "y": 0.0, "r": R, "theta_p": 0.0,
                      "vx": 0.0, "vy": 0.0, "spin": 0.0})
    c = pd.DataFrame({"i": i, "j": j, "cx": 0.0, "cy": 0.0, "nx": np.cos(th), "ny": np.sin(th),
                      "fn": -1.0, "ft": 0.0, "mode": "MS", "kind": "particle"})
    return dem.Snapshot.from_frames(p, c)


def test_hexagonal_lattice_fabric():
    f = compare.fabric(compare.dem_sample(periodic_lattice_snapshot("hex")))
    # six directions 60° apart: a_c = 0 and |<e^{4iθ}>| = 0 too (4·60° = 240°
    # sums to zero); the sixfold order shows in |<e^{6iθ}>| = 1.  Exact up to
    # rounding (1e-12).
    assert f.a_c == pytest.approx(0.0, abs=1e-12)
    assert f.a4 == pytest.approx(0.0, abs=1e-12)
    assert f.a6 == pytest.approx(1.0, abs=1e-12)
    assert f.Z == pytest.approx(6.0, abs=1e-12) and f.Z_mech == pytest.approx(6.0, abs=1e-12)
    np.testing.assert_allclose(f.F, 0.5 * np.eye(2), atol=1e-12)


def test_square_lattice_fabric():
    f = compare.fabric(compare.dem_sample(periodic_lattice_snapshot("square")))
    assert f.a_c == pytest.approx(0.0, abs=1e-12)
    assert f.a4 == pytest.approx(1.0, abs=1e-12)
    assert f.a6 == pytest.approx(0.0, abs=1e-12)
    assert f.Z == pytest.approx(4.0, abs=1e-12)


# -- coordination -----------------------------------------------------------------------

def test_coordination_with_rattlers():
    """Hand-built graph: triangle 0-1-2, disk 3 hanging on 0 (N1), disk 4 alone
    (N0), disk 5 on 1 and 2; plus a contact at f_n = 0 and a platen contact,
    both ignored.  N_c = 6, N = 6: Z = 2; Z_mech = (12 − 1)/(6 − 1 − 1) = 2.75."""
    xy = [(0, 0), (0.01, 0), (0.005, 0.0087), (-0.01, 0), (0.05, 0.05), (0.015, 0.0087)]
    pairs = [(0, 1), (0, 2), (1, 2), (0, 3), (1, 5), (2, 5), (4, 3)]
    s = frames(xy, pairs, ids=[10, 11, 12, 13, 14, 15], fn=[-1, -1, -1, -1, -1, -1, 0.0])
    c = s.contacts
    extra = pd.DataFrame({"i": [14], "j": [-1], "cx": 0.0, "cy": 0.0, "nx": [0.0], "ny": [-1.0],
                          "fn": [-5.0], "ft": [0.0], "mode": ["MS"], "kind": ["platen_bottom"]})
    s = dem.Snapshot.from_frames(s.particles, pd.concat([c, extra], ignore_index=True))
    f = compare.fabric(compare.dem_sample(s))
    assert (f.n_contacts, f.n_particles, f.n0, f.n1) == (12, 6, 1, 1)
    assert f.Z == pytest.approx(2.0, abs=1e-15)
    assert f.Z_mech == pytest.approx(2.75, abs=1e-15)
    # the same numbers the DEM writes into history.csv for the whole specimen
    assert compare.direction_density(compare.dem_sample(s)).Z == pytest.approx(2.0, abs=1e-15)


# -- region and boundary layer -----------------------------------------------------------

def test_region_excludes_platen_layer_and_counts_sides():
    """A column of disks, d = 0.01 m: A at 0.5 d above the bottom platen
    (excluded by the 2 d layer), B at 3 d, C at 4 d, D at 0.5 d under the top.
    Contact A→B (n up) is seen only from B (θ = 3π/2), B→C from both sides
    (π/2, 3π/2), C→D only from C (π/2)."""
    d = 2 * R
    xy = [(0, 0.5 * d), (0, 3 * d), (0, 4 * d), (0, 6.5 * d)]
    s = frames(xy, [(0, 1), (1, 2), (2, 3)], boundary={"y_bottom": 0.0, "y_top": 7 * d})
    assert compare.region_mask(s).tolist() == [False, True, True, False]
    assert compare.region_mask(s, exclude=0).all()
    # 2 d layer: the centre of A is 0.5 d from the platen; with exclude=0.4, A and D stay
    assert compare.region_mask(s, exclude=0.4).all()
    dd = compare.direction_density(compare.dem_sample(s), bins=4)
    assert dd.counts.tolist() == [0, 2, 0, 2]       # bins centred on 0, π/2, π, 3π/2
    f = compare.fabric(compare.dem_sample(s))
    assert (f.n_contacts, f.n_particles) == (4, 2)
    # 4 sides from 3 contacts (multiplicities 1, 2, 1): N_eff = 16/6
    assert f.n_independent == pytest.approx(16 / 6, rel=1e-12)
    assert f.Z == pytest.approx(2.0) and f.Z_mech == pytest.approx(2.0)
    assert f.a_c == pytest.approx(2.0, abs=1e-12) and f.theta_c == pytest.approx(np.pi / 2)
    # explicit selections: ids and masks, intersected with the layer rule
    assert compare.fabric(compare.dem_sample(s, particles=[1], exclude=0)).n_contacts == 2
    assert compare.fabric(compare.dem_sample(s, particles=np.array([True, True, False, False]))).n_contacts == 2
    with pytest.raises(ValueError, match="not particle ids"):
        compare.region_mask(s, particles=[7])
    with pytest.raises(ValueError, match="expected \\(4,\\)"):
        compare.region_mask(s, particles=np.ones(3, bool))
    with pytest.raises(ValueError, match="exclude"):
        compare.region_mask(s, exclude=-1)
    with pytest.raises(ValueError, match="no particles"):
        compare.fabric(compare.dem_sample(s, particles=[0]))


def test_region_excludes_membrane_disks_and_their_neighbours():
    """A row of disks, d = 0.01 m, x = 0, 1, 2, 3, 4, 5 d; disk 0 is on the
    membrane.  The rule min_m(|x − x_m| + r_m) < 2 d removes disk 0 (0.5 d)
    and its touching neighbour 1 (1.5 d), keeps disk 2 (2.5 d) and beyond."""
    d = 2 * R
    xy = [(k * d, 0.0) for k in range(6)]
    s = frames(xy, [(k, k + 1) for k in range(5)], ids=np.arange(6) + 100,
               boundary={"membrane_ids": np.array([100])})
    assert compare.region_mask(s).tolist() == [False, False, True, True, True, True]
    assert compare.region_mask(s, exclude=0).all()
    assert compare.region_mask(s, exclude=3).tolist() == [False, False, False, True, True, True]


# -- direction density -----------------------------------------------------------------------

def test_direction_density_matches_planted_density_and_modes():
    rng = np.random.default_rng(21)
    m, a, theta0 = 20000, 0.35, 1.2
    th = sample_directions(rng, m, a, theta0)
    # modes by direction (π-periodic like a contact's two sides):
    # P(GS+) = 0.3 + 0.2 cos 2θ, P(GS−) = 0.1, else MS
    u = rng.uniform(size=m)
    p_plus = 0.3 + 0.2 * np.cos(2 * th)
    mode = np.where(u < p_plus, "GS+", np.where(u < p_plus + 0.1, "GS-", "MS"))
    dd = compare.direction_density(compare.dem_sample(pair_snapshot(th, mode=mode)), bins=36, by_mode=True)
    # Z of the pairs is 1 (each disk has one contact)
    assert np.sum(dd.density) * dd.bin_width == pytest.approx(dd.Z, rel=1e-12)
    assert dd.Z == pytest.approx(1.0)
    np.testing.assert_allclose(sum(dd.by_mode.values()), dd.density, rtol=1e-12)
    # bin average of Z E(θ): the cos 2θ term is damped by sin(Δ)/Δ over a bin
    expect = dd.Z / (2 * np.pi) * (1 + a * np.sin(dd.bin_width) / dd.bin_width
                                   * np.cos(2 * (dd.theta - theta0)))
    # Poisson SE per bin: 36 bins, |z| < 4.5 everywhere (P(any > 4.5) = 2e-4)
    assert np.max(np.abs(dd.density - expect) / dd.density_se) < 4.5
    frac = dd.mode_fraction["GS+"]
    want = 0.3 + 0.2 * np.sin(dd.bin_width) / dd.bin_width * np.cos(2 * dd.theta)
    se = np.sqrt(want * (1 - want) / dd.counts)   # binomial; each bin ~ 1100 sides
    assert np.max(np.abs(frac - want) / se) < 4.5
    assert np.max(np.abs(dd.mode_fraction["GS-"] - 0.1) / np.sqrt(0.09 / dd.counts)) < 4.5
