"""The local membrane detection (Membrane(detection="local")) against the
full one: the same membrane, order, area and detached disks on the
positions of real spring-law runs, a fall-back to the full triangulation
when the band's proof fails, and bit-identical runs with either."""

from __future__ import annotations

import numpy as np
import pytest

import dem
import dem._biaxial as biaxial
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
        self.local = 0  # detections the band's proof accepted
        self.off = 0  # most disks off the band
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
            self.off = max(self.off, int(np.count_nonzero(m._off)))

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
    band's proof is exercised: over 50 of the 400 disks lie off the band), and
    its history and snapshots are bitwise those of the run with the full
    detection (same process, same code path once the sets are the same)."""
    check = Checked(monkeypatch)
    cfg = _spring()
    pk = dem.make_packing(cfg)
    a = dem.run_biaxial(cfg, tmp_path / "local", progress=False, packing=pk)
    assert check.calls > 20 and check.local == check.calls - 1  # the first one is full
    assert check.off > 50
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


def test_falls_back_after_a_large_rearrangement():
    """The first detection and one after a disk from the middle has jumped
    out of the specimen are full ones (the disk was off the band, so the
    band's proof must fail: it is a new membrane disk); slow drifts stay
    local, the detached disk's too (its gap: to its nearest disk); every
    result equals the full detection's."""
    rng = np.random.default_rng(1)
    pos, radii = _block(30, 40, rng)
    local = Membrane(radii, 1.0, 1.0, detection="local")
    full = Membrane(radii, 1.0, 1.0, detection="full")
    top = 1.05 * 40 - 0.05  # the top row's surface
    for m in (local, full):
        m.detect(pos, 0.0, top)
    assert_same(local, full, "first")
    assert local.full_detections == 1 and 0 < local._band.size < radii.size
    for k in range(5):  # a bulge growing by 0.2 d a time
        p = pos.copy()
        p[0] += 0.2 * (k + 1) * np.sin(np.pi * p[1] / top) * (p[0] - 15.75) / 15.75
        for m in (local, full):
            m.detect(p, 0.0, top)
        assert_same(local, full, f"bulge {k}")
    assert local.full_detections == 1
    middle = int(np.argmin(np.hypot(pos[0] - 15.75, pos[1] - 21.0)))
    assert middle not in local._band
    p[:, middle] = [-3.5, 21.0]  # > 2 d left of the left side (bulged by < 1 d), alone
    for m in (local, full):
        m.detect(p, 0.0, top)
    assert_same(local, full, "jump")
    assert local.full_detections == 2 and middle in local.detached
    assert middle in local._band  # the new band holds it
    p[0, middle] += 0.1  # drifts on, detached: a local detection again
    for m in (local, full):
        m.detect(p, 0.0, top)
    assert_same(local, full, "detached")
    assert local.full_detections == 2 and local.detached.tolist() == [middle]
    # its smallest surface gap: to the nearest disk (all radii 0.5)
    gap = np.min(np.hypot(*(np.delete(p, middle, axis=1) - p[:, [middle]]))) - 1.0
    assert local.detached_gap[0] == pytest.approx(gap, rel=1e-12)


def test_narrow_band_is_not_trusted():
    """A band of only the membrane disks: the kept triangles along the
    membrane span the band's hole, their circumcircles hold disks off the
    band, and the proof sends it to the full detection, which gives the
    true membrane: the two side columns."""
    rng = np.random.default_rng(2)
    pos, radii = _block(20, 20, rng)
    local = Membrane(radii, 1.0, 1.0, detection="local")
    full = Membrane(radii, 1.0, 1.0, detection="full")
    top = 1.05 * 20 - 0.05
    for m in (local, full):
        m.detect(pos, 0.0, top)
    local._band = full.boundary.copy()  # one disk wide
    local._off = np.ones(radii.size, bool)
    local._off[local._band] = False
    local._tree_x = None
    local.detect(pos, 0.0, top)
    assert local.full_detections == 2
    assert_same(local, full)
    ids = np.arange(400)
    np.testing.assert_array_equal(full.boundary, ids[(ids % 20 == 0) | (ids % 20 == 19)])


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
