"""compare.love_weber: the DEM's stress at a snapshot's instant, on closed
forms (lattices with planted contact forces), against an independent numpy
computation of the ratio estimator and its standard errors, on a planted
run whose history lags (the path, the stage row and the band analysis's peak
take the instant value), and on a real small DEM run."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

import compare
import continuum
import dem
from dem_helpers import small_config

R = 0.005
#: the planted instant q/p of the lattice run: rising linearly, then falling
Q_INSTANT = np.array([0.0, 0.1, 0.2, 0.3, 0.25])
#: its history: the average over the interval that ends at each snapshot
#: (q/p linear in time within an interval: the mean of the two ends)
Q_HISTORY = np.concatenate([Q_INSTANT[:1], 0.5 * (Q_INSTANT[:-1] + Q_INSTANT[1:])])


def _hex(n: int = 16):
    """Centres (N, 2) of an n × n patch of a hexagonal lattice of spacing 2R
    and its contact pairs (i < j) with their family: 0 along x1, 1 at 60°,
    2 at 120° (the row-major order puts j to the right or in the row above)."""
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    x = np.column_stack([(2 * R * (i + 0.5 * (j % 2))).ravel(), (math.sqrt(3) * R * j).ravel()])
    pairs = cKDTree(x).query_pairs(2 * R * (1 + 1e-9), output_type="ndarray")
    d = x[pairs[:, 1]] - x[pairs[:, 0]]
    family = np.rint(np.degrees(np.arctan2(d[:, 1], d[:, 0])) / 60.0).astype(int)
    assert set(family.tolist()) == {0, 1, 2}
    return x, pairs, family


def _full(x, pairs):
    """Mask of the disks with all six neighbours (the zig-zag sides of the
    patch have disks inside the hull with fewer)."""
    return np.bincount(pairs.ravel(), minlength=len(x)) == 6


def _snapshot(x, pairs, fn, ft, boundary=None):
    """A dem.Snapshot of disks of radius R at ``x`` with contacts ``pairs``
    at the midpoints, normals from i to j and forces fn, ft (N) on i."""
    p = pd.DataFrame({"id": np.arange(len(x)), "x": x[:, 0], "y": x[:, 1], "r": R,
                      "theta_p": 0.0, "vx": 0.0, "vy": 0.0, "spin": 0.0})
    d = x[pairs[:, 1]] - x[pairs[:, 0]]
    n = d / np.linalg.norm(d, axis=1)[:, None]
    mid = 0.5 * (x[pairs[:, 0]] + x[pairs[:, 1]])
    c = pd.DataFrame({"i": pairs[:, 0], "j": pairs[:, 1], "cx": mid[:, 0], "cy": mid[:, 1],
                      "nx": n[:, 0], "ny": n[:, 1], "fn": fn, "ft": ft})
    return dem.Snapshot.from_frames(p, c, boundary)


# ------------------------------------------------------------ closed forms

def test_hexagonal_lattice_with_planted_forces_gives_the_cell_sum():
    """Every contact of family f carries (fn_f, ft_f): each interior disk
    sees each family twice (once as i, once as j, the same f ⊗ l), so
    σ = (1/A_cell) Σ_f 2 (fn_f e_f + ft_f t_f) ⊗ R e_f with the hexagonal
    power cell A_cell = 2√3 R², exactly, over the disks with six
    neighbours (all bounded, all summed); identical disks: SE 0."""
    x, pairs, fam = _hex()
    fn_f, ft_f = np.array([-3.0, -1.5, -2.0]), np.array([0.4, -0.3, 0.1])
    s = compare.love_weber(_snapshot(x, pairs, fn_f[fam], ft_f[fam]), _full(x, pairs))
    sigma = np.zeros((2, 2))
    for f in range(3):
        e = np.array([math.cos(f * math.pi / 3), math.sin(f * math.pi / 3)])
        t = np.array([-e[1], e[0]])
        sigma += 2 * np.outer(fn_f[f] * e + ft_f[f] * t, R * e)
    sigma /= 2 * math.sqrt(3) * R ** 2
    assert isinstance(s, compare.SnapshotStress)
    np.testing.assert_allclose(s.sigma, sigma, rtol=1e-12, atol=0)
    assert s.n_particles == int(_full(x, pairs).sum()) == 14 * 14   # 16 × 16 less its rim
    assert s.area == pytest.approx(s.n_particles * 2 * math.sqrt(3) * R ** 2, rel=1e-12)
    # identical disks: the per-disk residuals are rounding (|σ| ~ 1e2 N/m)
    assert np.all(s.sigma_se < 1e-10) and s.p_se < 1e-10 and s.q_over_p_se < 1e-12
    assert s.p == pytest.approx(-0.5 * (sigma[0, 0] + sigma[1, 1]), rel=1e-12)
    assert s.q_over_p == pytest.approx(
        (sigma[0, 0] - sigma[1, 1]) / (-sigma[0, 0] - sigma[1, 1]), rel=1e-12)


def test_isotropic_state_gives_minus_p_identity():
    """Uniform compressive fn = −f, ft = 0 on a hexagonal lattice:
    σ = −p I with p = √3 f/(2R) (docs/measures.md), q/p = 0."""
    x, pairs, _ = _hex(12)
    f = 2.5
    s = compare.love_weber(_snapshot(x, pairs, -f, 0.0), _full(x, pairs))
    p = math.sqrt(3) * f / (2 * R)
    np.testing.assert_allclose(s.sigma, -p * np.eye(2), rtol=1e-12, atol=1e-12 * p)
    assert s.p == pytest.approx(p, rel=1e-12)
    assert s.q_over_p == pytest.approx(0.0, abs=1e-12)


def test_boundary_contacts_count_for_the_disk_that_has_them():
    """A platen contact (j < 0) acts on i only; it enters the sum of a disk
    that :func:`interior_cells` keeps only when that disk is in the region,
    and a disk touching the boundary is not (its unclipped cell is not its
    share): adding a platen contact to a bottom-row disk leaves σ unchanged
    and removes that disk from the sum."""
    x, pairs, _ = _hex(10)
    base = _snapshot(x, pairs, -1.0, 0.0)
    k = 13                                        # second row, an interior disk
    c = base.contacts
    plate = pd.DataFrame({"i": [k], "j": [dem.BOUNDARY_IDS["platen_bottom"]], "cx": [x[k, 0]],
                          "cy": [x[k, 1] - R], "nx": [0.0], "ny": [-1.0], "fn": [-5.0],
                          "ft": [0.0], "mode": ["MS"], "kind": ["platen_bottom"]})
    s1 = dem.Snapshot.from_frames(base.particles, pd.concat([c, plate], ignore_index=True))
    a, b = (compare.love_weber(s, _full(x, pairs)) for s in (base, s1))
    assert b.n_particles == a.n_particles - 1
    np.testing.assert_allclose(b.sigma, a.sigma, rtol=1e-12)


def _random_packing(seed=3, n=14):
    """A jittered square lattice with random radii (no overlaps needed: the
    measure does not check), contacts to the right and above at random
    points between the centres, random forces; the region a central block
    well inside the hull, so that every region cell is bounded and kept."""
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    x = np.column_stack([i.ravel(), j.ravel()]) * 2 * R + rng.normal(0, 0.15 * R, (n * n, 2))
    r = R * rng.uniform(0.7, 1.0, n * n)
    k = np.arange(n * n)
    pairs = np.concatenate([np.column_stack([k[k % n < n - 1], k[k % n < n - 1] + 1]),
                            np.column_stack([k[k < n * (n - 1)], k[k < n * (n - 1)] + n])])
    d = x[pairs[:, 1]] - x[pairs[:, 0]]
    nrm = d / np.linalg.norm(d, axis=1)[:, None]
    pt = x[pairs[:, 0]] + rng.uniform(0.3, 0.7, (len(pairs), 1)) * d
    fn = -rng.exponential(1.0, len(pairs)) * (1 + 0.6 * np.abs(nrm[:, 1]))   # stronger along x2
    ft = rng.normal(0, 0.2, len(pairs))
    p = pd.DataFrame({"id": k, "x": x[:, 0], "y": x[:, 1], "r": r, "theta_p": 0.0,
                      "vx": 0.0, "vy": 0.0, "spin": 0.0})
    c = pd.DataFrame({"i": pairs[:, 0], "j": pairs[:, 1], "cx": pt[:, 0], "cy": pt[:, 1],
                      "nx": nrm[:, 0], "ny": nrm[:, 1], "fn": fn, "ft": ft})
    mask = (i.ravel() >= 3) & (i.ravel() < n - 3) & (j.ravel() >= 3) & (j.ravel() < n - 3)
    return dem.Snapshot.from_frames(p, c), mask


def test_standard_errors_match_an_independent_computation():
    """Random disks and forces: σ, p, q/p and their SEs against a direct
    computation — per-disk sums by a loop over contacts, the ratio
    estimator's se² = Σ(s_p − σA_p)²/(n(n − 1)Ā²), and the delta method with
    a finite-difference gradient of q/p and the covariance of the residuals."""
    snap, mask = _random_packing()
    s = compare.love_weber(snap, mask)
    P, C = snap.particles, snap.contacts
    xp = P[["x", "y"]].to_numpy()
    sums = np.zeros((len(P), 2, 2))
    for row in C.itertuples():                     # the test's loop, not the code's
        n = np.array([row.nx, row.ny])
        f = row.fn * n + row.ft * np.array([-n[1], n[0]])
        xc = np.array([row.cx, row.cy])
        sums[row.i] += np.outer(f, xc - xp[row.i])
        sums[row.j] += np.outer(-f, xc - xp[row.j])
    area = compare.power_tessellation(xp, P["r"].to_numpy()).area
    sp, ap = sums[mask], area[mask]
    n = int(mask.sum())
    sigma = sp.sum(0) / ap.sum()
    z = (sp - sigma * ap[:, None, None]).reshape(n, 4) / (ap.mean() * math.sqrt(n * (n - 1)))
    cov = z.T @ z                                  # covariance of (σ11, σ12, σ21, σ22)
    g = np.zeros(4)
    for c, h in ((0, 1e-6), (3, 1e-6)):            # central differences of q/p
        up, dn = sigma.ravel().copy(), sigma.ravel().copy()
        up[c] += h * abs(sigma[0, 0])
        dn[c] -= h * abs(sigma[0, 0])
        g[c] = (compare.q_over_p(up[0], up[3]) - compare.q_over_p(dn[0], dn[3])) / (
            2 * h * abs(sigma[0, 0]))
    gp = np.array([-0.5, 0.0, 0.0, -0.5])
    assert s.n_particles == n
    np.testing.assert_allclose(s.sigma, sigma, rtol=1e-12)
    np.testing.assert_allclose(s.sigma_se, np.sqrt(np.diag(cov)).reshape(2, 2), rtol=1e-10)
    assert s.p_se == pytest.approx(math.sqrt(gp @ cov @ gp), rel=1e-10)
    # finite differences: relative truncation ~h², rounding ~1e-16/h
    assert s.q_over_p_se == pytest.approx(math.sqrt(g @ cov @ g), rel=1e-7)
    assert s.q_over_p_se > 0.01                    # the forces differ: a visible SE


# ----------------------------------------------- a planted run whose history lags

class PlantedRun:
    """A dem.Run stand-in: the hexagonal lattice deformed by diag(1 + ε11,
    1 + ε22) at each snapshot, with normal forces per family solved so that
    the Love–Weber q/p of every interior disk is Q_INSTANT[k]; the history
    holds the interval averages Q_HISTORY (half an interval behind)."""

    def __init__(self):
        self.x0, self.pairs, self.family = _hex(24)
        k = np.arange(len(Q_INSTANT))
        self.eps = np.column_stack([0.001 * k, -0.0025 * k])
        self.history = pd.DataFrame({"eps11": self.eps[:, 0], "eps22": self.eps[:, 1],
                                     "q_over_p": Q_HISTORY})
        self.n_snapshots = len(k)
        self.config = SimpleNamespace(radius=R, output_every=0.0025)

    def snapshot(self, k):
        x = self.x0 * (1 + self.eps[k])
        d = x[self.pairs[:, 1]] - x[self.pairs[:, 0]]
        # the three families' branch vectors; a disk's sum is Σ_f fn_f |d_f| e_f ⊗ e_f
        m = np.zeros((3, 3))
        for f in range(3):
            df = d[self.family == f][0]
            e = df / np.linalg.norm(df)
            m[:, f] = np.linalg.norm(df) * np.array([e[0] ** 2, e[1] ** 2, e[0] * e[1]])
        q = Q_INSTANT[k]
        fn = np.linalg.solve(m, -np.array([1 - q, 1 + q, 0.0]))   # σ ∝ diag(−(1 − q), −(1 + q))
        # platens and walls one radius out: the default region (2 d in) keeps
        # only disks with six neighbours, all alike
        lo, hi = x.min(axis=0) - R, x.max(axis=0) + R
        return _snapshot(x, self.pairs, fn[self.family], 0.0,
                         {"y_bottom": lo[1], "y_top": hi[1], "x_left": lo[0], "x_right": hi[0]})


class FakeModel:
    """The paper's parameters and a homogeneous history to −ε22 = 1.2 %."""

    def __init__(self):
        self.params = continuum.paper_params()
        e22 = np.linspace(0.0, -0.012, 13)
        self.history = pd.DataFrame({"eps22": e22, "eps11": -0.4 * e22, "nu": 0.2 - 0.5 * e22})


def test_path_takes_the_snapshot_instant_q_over_p_not_the_history():
    run = PlantedRun()
    path = compare.path_table(run, FakeModel(), grid=360)
    np.testing.assert_allclose(path["q_over_p_dem"], Q_INSTANT, rtol=0, atol=1e-12)
    assert np.all(np.abs(path["q_over_p_dem"] - Q_HISTORY)[1:] >= 0.025)
    np.testing.assert_allclose(path["q_over_p_dem_se"], 0.0, atol=1e-12)   # identical disks


def test_stage_row_and_band_peak_take_the_snapshot_instant_q_over_p():
    """The stage row of snapshot 2 has the planted 0.2 (the history says
    0.15); the band analysis's peak is the instant peak, snapshot 3 (0.3 at
    0.75 %), not the history's (snapshot 4)."""
    run = PlantedRun()
    row = compare.stage_row(compare.dem_sample(run.snapshot(2)), 2)
    assert row["q_over_p"] == pytest.approx(Q_INSTANT[2], abs=1e-12)
    assert np.isnan(compare.dem_sample(run.snapshot(2)).q_over_p)   # a DEM sample has none
    ba = compare.analyse_band(run)
    assert ba.band.k0 == 3 and int(np.argmax(Q_HISTORY)) == 4
    assert ba.peak_q_over_p == pytest.approx(0.3, abs=1e-12)
    assert ba.peak_axial_strain == pytest.approx(0.0075, rel=1e-12)


# ------------------------------------------------------------ a real DEM run

@pytest.fixture(scope="module")
def real_run(tmp_path_factory):
    """N = 300, rigid law, to −ε22 = 0.4 %, five snapshots (~5 s)."""
    return dem.run_biaxial(small_config(), tmp_path_factory.mktemp("stress") / "run",
                           progress=False)


def _boundary_stress(snapshot):
    """The specimen's boundary average (1/A) Σ f ⊗ (x_c − x_0) over the
    external forces of one snapshot (platen and membrane contacts, x_0 the
    mean disk position; dem's sigma*_b at one instant instead of averaged)."""
    C, P = snapshot.contacts, snapshot.particles
    b = C[C["j"] < 0]
    n = b[["nx", "ny"]].to_numpy()
    f = b["fn"].to_numpy()[:, None] * n + b["ft"].to_numpy()[:, None] * np.column_stack(
        [-n[:, 1], n[:, 0]])
    lever = b[["cx", "cy"]].to_numpy() - P[["x", "y"]].to_numpy().mean(axis=0)
    return f.T @ lever / snapshot.boundary["area"]


def test_interior_love_weber_agrees_with_the_boundary_stress_at_the_instant(real_run):
    """The interior (default 2 d layer out: ~175 of 300 disks) against the
    whole specimen's boundary stress of the same instant, within 4 standard
    errors for q/p and p.  They differ by more than sampling (the boundary
    layer is left out of the interior, and the disks share contacts), so the
    bound was set on a measurement: over seeds 0–15 of this configuration
    the difference is 1.14 SE RMS for q/p (largest 2.3) and 1.12 SE RMS
    for p (largest 2.1); seed 0, tested: q/p 0.394 ± 0.032 against 0.398,
    p 1.60e5 ± 0.09e5 against 1.70e5 N/m."""
    s = real_run.snapshot(-1)
    lw = compare.love_weber(s, compare.region_mask(s))
    sig = _boundary_stress(s)
    assert 150 < lw.n_particles < 200
    assert abs(lw.q_over_p - compare.q_over_p(sig[0, 0], sig[1, 1])) <= 4 * lw.q_over_p_se
    assert abs(lw.p + 0.5 * (sig[0, 0] + sig[1, 1])) <= 4 * lw.p_se
    assert 0.005 < lw.q_over_p_se < 0.1      # a resolved q/p ≈ 0.4


def test_path_q_over_p_is_love_weber_at_every_snapshot(real_run):
    path = compare.path_table(real_run, FakeModel(), grid=360)
    for k in range(real_run.n_snapshots):
        s = real_run.snapshot(k)
        lw = compare.love_weber(s, compare.region_mask(s))
        assert path["q_over_p_dem"].iloc[k] == lw.q_over_p
        assert path["q_over_p_dem_se"].iloc[k] == lw.q_over_p_se > 0
