"""compare power (radical) tessellation and void fraction: lattices with
known porosity and a polydisperse periodic set whose cells tile the box."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import compare
import dem

R = 0.005  # m


def disk_snapshot(xy, r, boundary=None, contacts=None):
    xy = np.asarray(xy, dtype=float)
    p = pd.DataFrame({"id": np.arange(len(xy)), "x": xy[:, 0], "y": xy[:, 1], "r": r,
                      "theta_p": 0.0, "vx": 0.0, "vy": 0.0, "spin": 0.0})
    c = contacts if contacts is not None else pd.DataFrame(
        columns=["i", "j", "cx", "cy", "nx", "ny", "fn", "ft"])
    return dem.Snapshot.from_frames(p, c, boundary)


def box_of(xy, r):
    lo, hi = xy.min(axis=0) - r, xy.max(axis=0) + r
    return {"x_left": lo[0], "x_right": hi[0], "y_bottom": lo[1], "y_top": hi[1]}


def test_hexagonal_lattice_porosity():
    """Touching equal disks on a triangular lattice, 14 × 12: the cells of disks
    2 d inside the box (walls at the patch edges) are regular hexagons of
    area 2√3 r², so ν = 1 − π/(2√3) = 0.0931 up to rounding (1e-12)."""
    rows, cols = 12, 14
    j, i = (a.ravel() for a in np.mgrid[0:rows, 0:cols])
    xy = np.column_stack([(2 * i + (j % 2)) * R, j * np.sqrt(3) * R])
    v = compare.void_fraction(compare.dem_sample(disk_snapshot(xy, R, box_of(xy, R))))
    assert v.nu == pytest.approx(1 - np.pi / (2 * np.sqrt(3)), abs=1e-12)
    assert v.e == pytest.approx(2 * np.sqrt(3) / np.pi - 1, abs=1e-12)
    assert round(v.nu, 4) == 0.0931
    # centres at least 2 d = 4R from the walls: rows 2..9 (8), and 11 disks
    # per row (i = 2..12 in even rows, 1..11 in odd rows, shifted by R)
    assert v.n_cells == 8 * 11
    assert v.cell_area == pytest.approx(v.n_cells * 2 * np.sqrt(3) * R ** 2, rel=1e-12)


def test_square_lattice_porosity():
    """Equal disks on a square lattice (four co-circular centres per power
    vertex, a degenerate case for Qhull): ν = 1 − π/4 = 0.2146."""
    g = np.arange(10) * 2 * R
    xy = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    v = compare.void_fraction(compare.dem_sample(disk_snapshot(xy, R), exclude=0))
    assert v.nu == pytest.approx(1 - np.pi / 4, abs=1e-12)
    assert round(v.nu, 4) == 0.2146
    assert v.n_cells == 64     # the 36 hull disks have unbounded cells


def periodic_polydisperse(rng, n_side=8, length=0.08, jitter=0.3, radii=(0.1, 0.2)):
    """Jittered n×n grid of spacing s in a periodic box (centres ≥ (1 − 2
    jitter) s apart), radii uniform in ``radii`` × s.  Defaults: disjoint
    disks; in general no cell is empty while r_a² − r_b² < (1 − 2 jitter)² s²."""
    s = length / n_side
    g = (np.arange(n_side) + 0.5) * s
    xy = (np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
          + rng.uniform(-jitter, jitter, (n_side ** 2, 2)) * s)
    r = rng.uniform(*radii, n_side ** 2) * s
    return xy, r, length


def test_polydisperse_power_cells_tile_the_periodic_box():
    rng = np.random.default_rng(1)
    xy, r, L = periodic_polydisperse(rng)
    n = len(xy)
    shifts = np.array([(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)], dtype=float) * L
    images = (xy[None, :, :] + shifts[:, None, :]).reshape(-1, 2)
    cells = compare.power_tessellation(images, np.tile(r, 9))
    central = slice(4 * n, 5 * n)          # shift (0, 0)
    assert cells.bounded[central].all()
    # the power diagram of a periodic set is periodic: the central cells tile
    # the box exactly; sums of ~64 areas of 1e-4 m² in double precision: 1e-12
    assert np.sum(cells.area[central]) == pytest.approx(L * L, rel=1e-12)

    # each cell against a grid count of the power-distance argmin (minimum
    # image, valid as cells are far smaller than L/2): h = L/200, a cell
    # covers 440–840 grid points; the ~85 grid squares its edges cross each
    # count wrongly by a fraction ~U(0, 1) of a point, SD √(85/12) ≈ 2.7
    # points = 0.6 % of the smallest cell; rtol 4 % is > 6σ there (measured
    # max 2.2 %, mean 0.42 %)
    m = 200
    h = L / m
    gx, gy = (a.ravel() for a in np.meshgrid((np.arange(m) + 0.5) * h, (np.arange(m) + 0.5) * h))
    dx = gx[:, None] - xy[None, :, 0]
    dy = gy[:, None] - xy[None, :, 1]
    dx -= L * np.round(dx / L)
    dy -= L * np.round(dy / L)
    owner = np.argmin(dx * dx + dy * dy - r ** 2, axis=1)
    counted = np.bincount(owner, minlength=n) * h * h
    np.testing.assert_allclose(cells.area[central], counted, rtol=0.04)
    assert np.mean(np.abs(cells.area[central] / counted - 1)) < 0.01


def test_void_fraction_is_ratio_of_sums_over_region_cells():
    """Polydisperse disks between platens with membrane-like outer columns:
    ν = 1 − ΣA_disk/ΣA_cell over the region's bounded cells (not the mean of
    per-cell ratios).  Radii 0.15–0.45 s (a factor 3), centres ≥ 0.7 s apart."""
    rng = np.random.default_rng(3)
    xy, r, _ = periodic_polydisperse(rng, n_side=12, length=0.12, jitter=0.15, radii=(0.15, 0.45))
    b = {"y_bottom": float(xy[:, 1].min() - r.max()), "y_top": float(xy[:, 1].max() + r.max()),
         "membrane_ids": np.flatnonzero((xy[:, 0] < 0.01) | (xy[:, 0] > 0.11))}
    s = disk_snapshot(xy, r, b)
    # the default 2 d̄ ≈ 1.2 grid spacings: the platen rows and the membrane
    # columns are out, so every region cell is interior
    v = compare.void_fraction(compare.dem_sample(s))
    cells = compare.power_tessellation(xy, r)
    use = compare.region_mask(s) & cells.bounded
    assert v.n_cells == int(use.sum()) > 80
    assert v.nu == pytest.approx(1 - np.sum(np.pi * r[use] ** 2) / np.sum(cells.area[use]), rel=1e-12)
    assert v.e == pytest.approx(v.nu / (1 - v.nu), rel=1e-12)
    per_cell = np.mean(1 - np.pi * r[use] ** 2 / cells.area[use])
    assert abs(per_cell - v.nu) > 0.01      # measured 0.722 vs ν = 0.710


def test_void_fraction_leaves_out_cells_reaching_outside():
    """Square lattice 8 × 8 (d = 2R), left column on the membrane except row 4,
    whose disk sits 0.2 d inside and was missed by the membrane detection (as
    happens in real runs): its cell is bounded but reaches x = −2.4 d, outside
    the specimen, and must not count.  A disk touching a platen is out too.
    With exclude=0 the 6 × 6 interior cells remain."""
    d = 2 * R
    g = np.arange(8) * d
    xy = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    stray = 4 * 8                    # row 4, column 0
    xy[stray, 0] = 0.2 * d
    left = np.flatnonzero(xy[:, 0] == 0.0)
    b = {"y_bottom": -R, "y_top": 7 * d + R, "membrane_ids": left}
    cells = compare.power_tessellation(xy, np.full(64, R))
    assert cells.bounded[stray]
    assert cells.cell_max(cells.vertices[:, 0])[stray] == pytest.approx(0.6 * d, rel=1e-9)
    assert -cells.cell_max(-cells.vertices[:, 0])[stray] == pytest.approx(-2.4 * d, rel=1e-9)
    assert cells.area[stray] == pytest.approx(1.79 * d * d, rel=1e-9)   # a kite to x = −2.4 d
    v = compare.void_fraction(compare.dem_sample(disk_snapshot(xy, R, b), exclude=0))
    assert v.n_cells == 36
    # the stray disk trims its inner neighbours (row 4, column 1 to 0.9 d²)
    # but does not add its own cell: ΣA_cell < 36 d², ν just under 1 − π/4
    assert 35 * d * d < v.cell_area < 36 * d * d
    assert 0.20 < v.nu < 1 - np.pi / 4
    # a platen contact of an interior disk (row 1, column 3) takes it out
    k = 8 + 3
    plat = pd.DataFrame({"i": [k], "j": [-1], "cx": 0.0, "cy": 0.0, "nx": [0.0], "ny": [-1.0],
                         "fn": [-1.0], "ft": [0.0]})
    assert compare.void_fraction(compare.dem_sample(disk_snapshot(xy, R, b, plat), exclude=0)).n_cells == 35


def test_power_tessellation_checks_input():
    with pytest.raises(ValueError, match="expected \\(N, 2\\)"):
        compare.power_tessellation(np.zeros((4, 3)), np.ones(4))
    with pytest.raises(ValueError, match="radii.shape"):
        compare.power_tessellation(np.zeros((4, 2)), np.ones(3))


# ----------------------------------------------------------------------------
# the true void fraction: the union of overlapping disks (PowerCells.covered)
# ----------------------------------------------------------------------------

def segment_area(r, h):
    """Area of the part of a disk of radius r beyond a chord at signed
    distance h from its centre (−r ≤ h ≤ r)."""
    return r * r * np.arccos(h / r) - h * np.sqrt(r * r - h * h)


def hex_lattice_spacing(a, rows=12, cols=14):
    j, i = (q.ravel() for q in np.mgrid[0:rows, 0:cols])
    return np.column_stack([(i + 0.5 * (j % 2)) * a, j * 0.5 * np.sqrt(3) * a])


@pytest.mark.parametrize("spacing", [1.9, 1.99])
def test_overlapping_hexagonal_lattice_true_void_fraction(spacing):
    """Equal disks of radius R at spacing a < 2R: the interior cells are
    regular hexagons of area (√3/2)a² with apothem h = a/2 < R, the disk
    reaching past all six edges but no vertex (a/√3 > R for a > √3 R):
    A_cov = πR² − 6[R² acos(h/R) − h√(R² − h²)].  Both fractions to 1e-12
    (sums of ~90 cells in double precision, lengths scaled near 1)."""
    a = spacing * R
    xy = hex_lattice_spacing(a)
    v = compare.void_fraction(compare.dem_sample(disk_snapshot(xy, R, box_of(xy, R))))
    cell = 0.5 * np.sqrt(3) * a * a
    covered = np.pi * R**2 - 6 * segment_area(R, 0.5 * a)
    assert v.n_cells > 60
    assert v.cell_area == pytest.approx(v.n_cells * cell, rel=1e-12)
    assert v.covered_area == pytest.approx(v.n_cells * covered, rel=1e-12)
    assert v.nu_true == pytest.approx(1 - covered / cell, abs=1e-12)
    assert v.nu == pytest.approx(1 - np.pi * R**2 / cell, abs=1e-12)     # the nominal one
    assert v.nu_true - v.nu > 1e-3        # 6 lenses counted twice: 0.0102 and 0.0010
    assert v.nu_true_se == pytest.approx(0.0, abs=1e-12)    # identical cells


@pytest.mark.parametrize("spacing", [2.0, 2.1])
def test_disjoint_disks_true_equals_nominal(spacing):
    """Touching (a = 2R) or separated disks: no overlap, ν_true = ν and the
    covered area is Σπr² (1e-12: the chords are tangent or miss the disk)."""
    xy = hex_lattice_spacing(spacing * R)
    v = compare.void_fraction(compare.dem_sample(disk_snapshot(xy, R, box_of(xy, R))))
    assert v.nu_true == pytest.approx(v.nu, abs=1e-12)
    assert v.covered_area == pytest.approx(v.disk_area, rel=1e-12)
    assert v.nu_true_se == pytest.approx(v.nu_se, abs=1e-12)


def lens_area(r1, r2, d):
    """Area of the intersection of two disks at distance d (|r1 − r2| < d < r1 + r2)."""
    return (r1**2 * np.arccos((d * d + r1**2 - r2**2) / (2 * d * r1))
            + r2**2 * np.arccos((d * d + r2**2 - r1**2) / (2 * d * r2))
            - 0.5 * np.sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2)))


@pytest.mark.parametrize("r2, dist", [(0.8, 1.5), (0.5, 0.7)])
def test_two_overlapping_disks_cover_their_union(r2, dist):
    """Disks 1 (radius R) and 2 (r2 R) at distance dist R, inside a ring of 12
    disks of radius 0.3 R on a circle of radius 5 R, whose radical axes with
    1 and 2 lie more than 1.2 R beyond them (t = (D² + r² − 0.09R²)/(2D) for
    D ≥ 4.2 R): the two cells are bounded, hold both disks, and meet on the
    radical axis at t1 = (d² + r1² − r2²)/(2d) from centre 1.  So A_cov,1 =
    πr1² − seg_1(t1), A_cov,2 = seg_2(t1 − d) beyond the axis, and their sum is
    the union π r1² + π r2² − lens.  In the second case r1² − r2² > d²: centre
    2 lies beyond the axis, outside its own cell (a signed fan)."""
    r1, r2, d = R, r2 * R, dist * R
    th = np.arange(12) * np.pi / 6
    ring = 5 * R * np.column_stack([np.cos(th), np.sin(th)])
    xy = np.vstack([[-0.5 * d, 0.0], [0.5 * d, 0.0], ring])
    cells = compare.power_tessellation(xy, np.concatenate([[r1, r2], np.full(12, 0.3 * R)]))
    assert cells.bounded[:2].all() and not cells.bounded[2:].any()
    t1 = (d * d + r1**2 - r2**2) / (2 * d)
    assert (t1 > d) == (dist == 0.7)
    # sums of a few fan pieces, lengths scaled near 1: 1e-12 relative
    np.testing.assert_allclose(cells.covered[:2], [np.pi * r1**2 - segment_area(r1, t1),
                                                   segment_area(r2, t1 - d)], rtol=1e-12)
    union = np.pi * (r1**2 + r2**2) - lens_area(r1, r2, d)
    assert cells.covered[0] + cells.covered[1] == pytest.approx(union, rel=1e-12)


def test_true_void_fraction_against_monte_carlo():
    """Polydisperse disks (radii 0.45–0.65 s, centres ≥ 0.7 s apart: 89
    overlapping pairs, depths up to 0.77 of the smaller radius, a few points
    in three disks): the uncovered fraction of uniform points in the 36
    bounded interior cells (owner = argmin of the power distance; uncovered
    when that minimum is > 0, i.e. no disk holds the point) against ν_true,
    pooled and per cell.  Given the points' count in the cells the uncovered
    count is binomial: |MC − ν_true| ≤ 4 SE pooled (measured −0.4 SE, with
    7e5 points; the nominal ν is 300 SE off); per cell (≥ 1.4e4 points
    each) ≤ 4.5 SE, which 36 exact cells all pass with probability 0.9998
    (measured max 2.2)."""
    rng = np.random.default_rng(7)
    xy, r, _ = periodic_polydisperse(rng, n_side=8, length=0.08, jitter=0.15, radii=(0.45, 0.65))
    cells = compare.power_tessellation(xy, r)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    # bounded cells inside the box of the centres (a hull disk's cell can be long)
    out = np.max(np.column_stack([lo - cells.vertices, cells.vertices - hi]), axis=1)
    use = cells.bounded & (cells.cell_max(out) <= 0)
    nu_true = 1 - np.sum(cells.covered[use]) / np.sum(cells.area[use])
    nu_nominal = 1 - np.sum(np.pi * r[use] ** 2) / np.sum(cells.area[use])
    owner, pw = [], []
    for _ in range(20):
        x = rng.uniform(lo, hi, (50_000, 2))
        pd2 = np.sum((x[:, None, :] - xy[None, :, :]) ** 2, axis=2) - r**2
        owner.append(np.argmin(pd2, axis=1))
        pw.append(np.min(pd2, axis=1))
    owner, pw = np.concatenate(owner), np.concatenate(pw)
    inside = use[owner]
    n_in = int(inside.sum())
    p = np.count_nonzero(inside & (pw > 0)) / n_in
    se = np.sqrt(nu_true * (1 - nu_true) / n_in)
    assert abs(p - nu_true) <= 4 * se
    assert abs(p - nu_nominal) > 20 * se        # the nominal one is far off here
    k = np.flatnonzero(use)
    n_k = np.bincount(owner[inside], minlength=len(xy))[k]
    cov_k = np.bincount(owner[inside & (pw <= 0)], minlength=len(xy))[k]
    f = cells.covered[k] / cells.area[k]
    z = (cov_k - n_k * f) / np.sqrt(n_k * f * (1 - f))
    assert np.max(np.abs(z)) <= 4.5


def test_model_true_void_fraction_is_its_nu():
    """The model's disks do not overlap: ν_true = ν, along the path too."""
    import continuum
    s = compare.model_sample(continuum.paper_params(), np.diag([0.002, -0.004]), nu=0.21, grid=72)
    v = compare.void_fraction(s)
    assert v.nu_true == v.nu == 0.21
    m = compare.path_measures(s)
    assert m["nu_true"] == m["nu"] == (0.21, 0.0)


def test_path_measures_give_the_dem_true_void_fraction():
    """The overlapping lattice (a = 1.9 R) along the path: (ν_true, its SE)."""
    from scipy.spatial import cKDTree
    a = 1.9 * R
    xy = hex_lattice_spacing(a)
    i, j = cKDTree(xy).query_pairs(1.01 * a, output_type="ndarray").T
    nrm = (xy[j] - xy[i]) / a
    c = pd.DataFrame({"i": i, "j": j, "cx": 0.5 * (xy[i, 0] + xy[j, 0]),
                      "cy": 0.5 * (xy[i, 1] + xy[j, 1]), "nx": nrm[:, 0], "ny": nrm[:, 1],
                      "fn": -1.0, "ft": 0.0})
    s = compare.dem_sample(disk_snapshot(xy, R, box_of(xy, R), c))
    v = compare.void_fraction(s)
    m = compare.path_measures(s)
    assert m["nu_true"] == (v.nu_true, v.nu_true_se)
    assert m["nu"] == (v.nu, v.nu_se)
    assert "nu_true" in compare.PATH_MEASURES
    assert compare.DEFAULT_TOLERANCES["nu_true"] == compare.DEFAULT_TOLERANCES["nu"]


def test_band_profiles_true_void_fraction_per_strip():
    """Strips across a band in the overlapping lattice (a = 1.9 R, identical
    cells): every strip's nu_true is the lattice's closed form, nu the
    nominal one (1e-12), and the SE over segments 0."""
    from types import SimpleNamespace
    from compare import band_profiles
    a = 1.9 * R
    xy = hex_lattice_spacing(a, rows=40, cols=40)
    s = disk_snapshot(xy, R, box_of(xy, R))
    run = SimpleNamespace(config=SimpleNamespace(radius=R, rolling="none"),
                          snapshot=lambda k: s, n_snapshots=2)
    band = {"beta_deg": 30.0, "xi0": float(np.mean(xy @ [-0.5, np.sqrt(3) / 2])), "k0": 0}
    df = band_profiles(run, band, 0, 1, half_width=4.0)
    cell = 0.5 * np.sqrt(3) * a * a
    covered = np.pi * R**2 - 6 * segment_area(R, 0.5 * a)
    ok = df["n_particles"] > 0
    assert ok.sum() >= 5
    np.testing.assert_allclose(df.loc[ok, "nu_true"], 1 - covered / cell, rtol=0, atol=1e-12)
    np.testing.assert_allclose(df.loc[ok, "nu"], 1 - np.pi * R**2 / cell, rtol=0, atol=1e-12)
    np.testing.assert_allclose(df.loc[ok, "nu_true_se"].dropna(), 0.0, atol=1e-12)
