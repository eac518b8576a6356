"""The local membrane detection (Membrane(detection="local")) against the
full one: the same membrane, order, area and detached disks on the
positions of real spring-law runs (past the peak too), under planted moves
at the displacement bound's limit and planted wrong pool triangles, and
bit-identical runs with either."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay

import dem
import dem._biaxial as biaxial
import dem._boundary as boundary
import dem._triangle_pool as triangle_pool
from dem._boundary import Membrane
from dem_helpers import assert_runs_bit_identical, small_config

# everything detect() sets that the forces, sums, area and snapshots read
FIELDS = ("pp_a", "pp_b", "c_p", "c_p_first", "c_qx", "c_qtop", "_idx", "boundary", "_left",
          "detached", "detached_gap")


def assert_same(local: Membrane, full: Membrane, what: str = "") -> None:
    """Bitwise equal detections (arrays, their order, and the area)."""
    for k in FIELDS:
        np.testing.assert_array_equal(getattr(local, k), getattr(full, k), err_msg=f"{what} {k}")
    assert local.area == full.area, what


class Checked:
    """Wraps Membrane.detect: every detection of a run is repeated by a full
    detection on the same input and compared bitwise."""

    def __init__(self, monkeypatch) -> None:
        self.calls = 0
        self.local = 0  # detections the pool's proof accepted
        self.off = 0  # fewest disks in no pool triangle
        self.ref: Membrane | None = None
        detect = Membrane.detect

        def wrapped(m: Membrane, pos, y_bot, y_top) -> None:
            before = m.full_detections
            detect(m, pos, y_bot, y_top)
            if m.detection != "local":
                return
            if self.ref is None:
                self.ref = Membrane(m.radii, m.pressure, m.gap, detection="full")
            detect(self.ref, pos, y_bot, y_top)
            assert_same(m, self.ref, f"detection {self.calls}")
            self.calls += 1
            self.local += m.full_detections == before
            if self.calls > 1:
                self.off = min(self.off, m.n - np.unique(m._pool[m._pool < m.n]).size)
            else:
                self.off = m.n

        monkeypatch.setattr(Membrane, "detect", wrapped)


def _spring(**kw) -> dem.BiaxialConfig:
    """The spring law at kn/p = 46 (kn = kt = 4e7 N/m, p = 8.65e5 N/m)."""
    base = dict(contact_law="spring", kn=4e7, kt=4e7, confining_pressure=8.65e5, seed=3,
                n_particles=400, axial_strain_max=0.0015, output_every=0.0005, hold_steps=100)
    base.update(kw)
    return small_config(**base)


def test_short_run_bit_identical_local_and_full(tmp_path, monkeypatch):
    """A short spring-law run (400 disks) with the local detection equals,
    detection by detection, a full detection on the same positions (so the
    pool's proof is exercised: over 100 of the 400 disks are in no pool
    triangle), and its history and snapshots are bitwise those of the run
    with the full detection (same process, same code path once the sets are
    the same)."""
    check = Checked(monkeypatch)
    cfg = _spring()
    pk = dem.make_packing(cfg)
    a = dem.run_biaxial(cfg, tmp_path / "local", progress=False, packing=pk)
    assert check.calls > 20 and check.local == check.calls - 1  # the first one is full
    assert check.off > 100
    monkeypatch.setattr(biaxial, "MEMBRANE_DETECTION", "full")
    b = dem.run_biaxial(cfg, tmp_path / "full", progress=False, packing=pk)
    assert_runs_bit_identical(a, b)
    for k in range(a.n_snapshots):
        np.testing.assert_array_equal(a.snapshot(k).boundary["membrane_ids"],
                                      b.snapshot(k).boundary["membrane_ids"])


def _block(nx: int, ny: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A jittered square lattice of pitch 1.05 of disks of radius 0.5 (gaps
    0.05 +- 0.04: closed; the diagonals and second neighbours leave gaps
    > 0.4 and 1.1 - 0.08 > 1: open) between platens at y = 0 and
    y = 1.05 ny: centres (2, N), radii.  Disk id = row * nx + column."""
    x, y = np.meshgrid(1.05 * np.arange(nx) + 0.5, 1.05 * np.arange(ny) + 0.5)
    pos = np.stack([x.ravel(), y.ravel()]) + rng.uniform(-0.02, 0.02, (2, nx * ny))
    return pos, np.full(nx * ny, 0.5)


def _both(radii: np.ndarray) -> tuple[Membrane, Membrane]:
    return Membrane(radii, 1.0, 1.0, detection="local"), Membrane(radii, 1.0, 1.0, detection="full")


def test_large_rearrangement_and_drift():
    """A bulge growing by 0.2 d a time stays local; a disk from the middle
    jumping out of the specimen (a new hull vertex, detached: far beyond the
    displacement bound) and drifting on gives the full detection's
    membrane, the detached disk and its gap (to its nearest disk); every
    result equals the full detection's."""
    rng = np.random.default_rng(1)
    pos, radii = _block(30, 40, rng)
    local, full = _both(radii)
    top = 1.05 * 40 - 0.05  # the top row's surface
    for m in (local, full):
        m.detect(pos, 0.0, top)
    assert_same(local, full, "first")
    assert local.full_detections == 1 and 0 < local._pool.shape[0]
    for k in range(5):
        p = pos.copy()
        p[0] += 0.2 * (k + 1) * np.sin(np.pi * p[1] / top) * (p[0] - 15.75) / 15.75
        for m in (local, full):
            m.detect(p, 0.0, top)
        assert_same(local, full, f"bulge {k}")
    assert local.full_detections == 1
    middle = int(np.argmin(np.hypot(pos[0] - 15.75, pos[1] - 21.0)))
    assert middle not in local._pool
    p[:, middle] = [-3.5, 21.0]  # > 2 d left of the left side (bulged by < 1 d), alone
    for m in (local, full):
        m.detect(p, 0.0, top)
    assert_same(local, full, "jump")
    assert full.detached.tolist() == [middle]
    p[0, middle] += 0.1  # drifts on, detached
    for m in (local, full):
        m.detect(p, 0.0, top)
    assert_same(local, full, "detached")
    gap = np.min(np.hypot(*(np.delete(p, middle, axis=1) - p[:, [middle]]))) - 1.0
    assert local.detached_gap[0] == pytest.approx(gap, rel=1e-12)


def _circle(m: Membrane, pts: np.ndarray, t: int) -> tuple[np.ndarray, float]:
    """Circumcentre and radius of pool triangle ``t`` at positions ``pts``."""
    a, b, c = pts[m._pool[t]]
    d = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    sa, sb, sc = a @ a, b @ b, c @ c
    centre = np.array([sa * (b[1] - c[1]) + sb * (c[1] - a[1]) + sc * (a[1] - b[1]),
                       sa * (c[0] - b[0]) + sb * (a[0] - c[0]) + sc * (b[0] - a[0])]) / d
    return centre, float(np.hypot(*(a - centre)))


def test_moves_at_the_displacement_bound():
    """The check of a pool triangle's circumcircle (Membrane._check) against
    planted moves of one disk: a listed disk (near the circle at the
    reference positions) moved by just under SLACK into the circle, and an
    unlisted one (beyond ``far``) moved by just over SLACK + MARGIN into it
    (a fast point), fail the check; the same disks moved as far but away
    from the circle pass.  Each planted state's detection equals the full
    one's."""
    rng = np.random.default_rng(3)
    pos, radii = _block(20, 24, rng)
    top = 1.05 * 24 - 0.05
    local, _ = _both(radii)
    local.detect(pos, 0.0, top)
    ref = local._ref
    n = radii.size
    ok = local._check(ref, np.zeros(0, np.int64), np.arange(local._pool.shape[0]))
    # a pool triangle of disks with a listed disk within SLACK of its circle
    listed = None
    for t in np.nonzero(ok & (local._pool < n).all(axis=1))[0]:
        centre, rho = _circle(local, ref, t)
        ids = local._nid[local._nrow == t]
        d = np.hypot(*(ref[ids] - centre).T) - rho
        near = ids[(d > 0.2 * boundary.SLACK) & (d < 0.8 * boundary.SLACK) & (ids < n)]
        if near.size:
            listed = (t, centre, rho, int(near[0]))
            break
    assert listed is not None
    t, centre, rho, j = listed
    u = (ref[j] - centre) / np.hypot(*(ref[j] - centre))
    for sign, expect in ((-1.0, False), (1.0, True)):  # into the circle / away from it
        p = ref.copy()
        p[j] += sign * 0.999 * boundary.SLACK * u
        assert local._check(p, np.zeros(0, np.int64), np.array([t]))[0] == expect, sign
    # an unlisted disk, moved into the circle: it moves more than SLACK (a fast point)
    far = local._far[t]
    others = np.setdiff1d(np.arange(n), np.concatenate([local._nid[local._nrow == t], local._pool[t]]))
    j = int(others[np.argmin(np.hypot(*(ref[others] - centre).T))])
    dist = np.hypot(*(ref[j] - centre))
    assert dist >= far
    u = (ref[j] - centre) / dist
    for sign, expect in ((-1.0, False), (1.0, True)):
        p = ref.copy()
        p[j] += sign * (dist - rho + 1e-3) * u
        moved = np.hypot(*(p - ref).T)
        fast = np.nonzero(moved > boundary.SLACK)[0]
        assert fast.tolist() == [j]
        assert local._check(p, fast, np.array([t]))[0] == expect, sign
    # the detections of states with one disk moved by just under and just over SLACK
    for scale in (0.999, 1.001):
        loc, full = _both(radii)
        for m in (loc, full):
            m.detect(pos, 0.0, top)
        p = pos.copy()
        p[:, j] -= scale * boundary.SLACK * u
        for m in (loc, full):
            m.detect(p, 0.0, top)
        assert_same(loc, full, f"moved by {scale} SLACK")


def test_wrong_pool_triangles_are_not_trusted():
    """A pool planted with the triangles of the membrane disks alone (they
    span the specimen: not Delaunay triangles of all the disks) and nothing
    else: every one fails its check, the missing triangles are completed or
    the detection is redone in full, and the result is the true membrane,
    the two side columns."""
    rng = np.random.default_rng(2)
    pos, radii = _block(20, 20, rng)
    local, full = _both(radii)
    top = 1.05 * 20 - 0.05
    for m in (local, full):
        m.detect(pos, 0.0, top)
    pts = local._ref
    ids = full.boundary
    tri = Delaunay(pts[ids])
    wrong = ids[boundary._counter_clockwise(pts[ids], tri.simplices, tri.neighbors)[0]]
    local._keep(np.zeros(local._pool.shape[0], bool))
    k = local._append(wrong).size
    spans = ~local._check(pts, np.zeros(0, np.int64), np.arange(k))
    assert spans.sum() > 0.5 * k
    for m in (local, full):
        m.detect(pos, 0.0, top)
    assert_same(local, full)
    ids = np.arange(400)
    np.testing.assert_array_equal(full.boundary, ids[(ids % 20 == 0) | (ids % 20 == 19)])


def test_peel_is_the_plain_sweeps_fixed_point():
    """_peel (its waves pushed along the exposed edges) against a plain
    sweep to the fixed point: a triangle goes while an edge with more than
    ``gap`` between the disk surfaces (by np.hypot) faces the hull or a
    removed triangle.  Some edges are tuned to within a few ulp of the gap
    on either side: _open, deciding by a square root except within its
    rounding, gives np.hypot's answer where the root alone would not;
    _across names each edge's twin."""
    rng = np.random.default_rng(5)
    pts = rng.uniform(0.0, 20.0, (300, 2))
    rad = rng.uniform(0.3, 0.7, 300)
    gap = 1.0
    tri = Delaunay(pts)
    s, nb = triangle_pool._counter_clockwise(pts, tri.simplices, tri.neighbors)
    across = triangle_pool._across(nb)
    t, k = np.nonzero(nb >= 0)
    u, k2 = across[t, k] // 3, across[t, k] % 3
    np.testing.assert_array_equal(nb[u, k2], t)  # the twin faces back
    ea, eb = s[:, [1, 2, 0]], s[:, [2, 0, 1]]
    hull = nb < 0
    length = np.hypot(pts[eb, 0] - pts[ea, 0], pts[eb, 1] - pts[ea, 1])
    # edges with ends of no other tuned edge: the a end's radius puts the gap at the threshold
    used = np.zeros(300, bool)
    tuned = 0
    for ti, ki in zip(*np.nonzero(length - rad[eb] - gap > 0.1)):
        a, b = ea[ti, ki], eb[ti, ki]
        if used[a] or used[b]:
            continue
        used[a] = used[b] = True
        r = length[ti, ki] - rad[b] - gap
        for _ in range(tuned % 5):
            r = np.nextafter(r, np.inf if tuned % 2 else -np.inf)
        rad[a] = r
        tuned += 1
    assert tuned >= 20
    open_ = length - rad[ea] - rad[eb] > gap
    near = np.abs(length - rad[ea] - rad[eb] - gap) < 1e-13
    assert (near & open_).any() and (near & ~open_).any()
    ptype = np.zeros(300, np.int8)
    np.testing.assert_array_equal(triangle_pool._open(pts, rad, ptype, gap, 300, ea, eb), open_)
    root = np.sqrt((pts[eb, 0] - pts[ea, 0]) ** 2 + (pts[eb, 1] - pts[ea, 1]) ** 2)
    assert ((root - rad[ea] - rad[eb] > gap) != open_).any()  # the root alone would differ
    removed = np.zeros(s.shape[0], bool)
    while True:
        faces = hull | np.where(nb >= 0, removed[np.maximum(nb, 0)], False)
        new = (open_ & faces).any(axis=1) & ~removed
        if not new.any():
            break
        removed |= new
    peel = triangle_pool._peel(pts, rad, ptype, gap, 300, s, across, hull)
    assert 0 < removed.sum() < removed.size
    np.testing.assert_array_equal(peel.keep, ~removed)
    np.testing.assert_array_equal(
        peel.outside, hull | ((nb >= 0) & removed[np.maximum(nb, 0)]))


@pytest.mark.slow
def test_run_past_the_peak_local_equals_full(tmp_path, monkeypatch):
    """The spring-law run of 600 disks to 10 % axial strain (past the peak,
    the sides bulge): every detection of the run (about 3000, the output
    steps' included) equals a full one on the same positions, and at every
    snapshot the snapshot's positions give, in sequence, the same membrane
    with either detection, the one the run stored."""
    check = Checked(monkeypatch)
    cfg = dem.BiaxialConfig(n_particles=600, contact_law="spring", kn=4e7, kt=4e7,
                            confining_pressure=8.65e5, rolling="ms_gs", k_ms=250,
                            k_gs=250, mu=0.5, lateral_boundary="flexible",
                            platen_friction=0.1, axial_strain_max=0.10, output_every=0.01)
    run = dem.run_biaxial(cfg, tmp_path / "run", progress=False)
    assert check.calls > 1000 and check.local > 0.9 * check.calls
    length = dem.Units.from_si(cfg.radius, cfg.density, cfg.confining_pressure).length
    s0 = run.snapshot(0)
    radii = s0.particles["r"].to_numpy() / length
    local = Membrane(radii, 1.0, biaxial.MEMBRANE_GAP, detection="local")
    full = Membrane(radii, 1.0, biaxial.MEMBRANE_GAP, detection="full")
    assert run.n_snapshots == 11
    for k in range(run.n_snapshots):
        s = run.snapshot(k)
        pos = np.stack([s.particles["x"].to_numpy(), s.particles["y"].to_numpy()]) / length
        yb, yt = s.boundary["y_bottom"] / length, s.boundary["y_top"] / length
        for m in (local, full):
            m.detect(pos, yb, yt)
        assert_same(local, full, f"snapshot {k}")
        np.testing.assert_array_equal(full.boundary, s.boundary["membrane_ids"])
