"""Packings: deterministic, density set by the compaction friction, reusable."""

from __future__ import annotations

import re

import numpy as np
import pytest

import dem
from dem_helpers import small_config


def test_deterministic_for_a_seed():
    cfg = small_config(n_particles=150)
    a, b = dem.make_packing(cfg), dem.make_packing(cfg)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.radii, b.radii)
    c = dem.make_packing(cfg.replace(seed=9))
    assert not np.array_equal(a.radii, c.radii)


def test_radius_distribution():
    cfg = small_config(n_particles=2000)
    rng = np.random.default_rng(0)
    from dem._packing import radii_for
    r = radii_for(cfg, rng) * 2 * cfg.radius
    assert r.max() / r.min() <= cfg.radius_ratio
    assert r.max() / r.min() > 0.97 * cfg.radius_ratio
    np.testing.assert_allclose(r.mean(), cfg.radius, rtol=0.01)


def test_isotropic_equilibrium_at_confining_pressure():
    p = dem.make_packing(small_config(n_particles=200))
    np.testing.assert_allclose(p.info["wall_stress_ratio"], 1.0, rtol=0.01)
    assert p.info["kinetic_energy_ratio"] < 1e-6


def test_friction_controls_density_and_target_reached(tmp_path):
    """Frictionless compaction is densest; the model's nu0 = 0.2 is reached
    within 0.01 by tuning the compaction friction; the run starts there."""
    cfg = small_config(n_particles=300)
    dense = dem.make_packing(cfg.replace(compaction_friction=0.0))
    loose = dem.make_packing(cfg.replace(compaction_friction=0.8))
    assert loose.void_fraction > dense.void_fraction + 0.01
    cfg2, pk = dem.tune_void_fraction(cfg, 0.20, tol=0.005, path=tmp_path / "p.npz")
    assert abs(pk.void_fraction - 0.20) <= 0.005
    assert dem.load_packing(tmp_path / "p.npz").key == cfg2.packing_key()
    run = dem.run_biaxial(cfg2.replace(axial_strain_max=0.001), tmp_path / "run", progress=False,
                          packing=pk)
    assert abs(run.history.loc[0, "void_fraction"] - 0.20) <= 0.01


def test_saved_packing_is_reused(tmp_path):
    cfg = small_config(n_particles=120)
    f = tmp_path / "pk.npz"
    p1 = dem.make_packing(cfg, path=f)
    mtime = f.stat().st_mtime_ns
    p2 = dem.make_packing(cfg.replace(mu=0.3, rolling="none"), path=f)  # same packing key
    assert f.stat().st_mtime_ns == mtime
    np.testing.assert_array_equal(p1.positions, p2.positions)
    p3 = dem.make_packing(cfg.replace(seed=5), path=f)  # other key: recomputed and saved
    assert not np.array_equal(p1.positions, p3.positions)
    with pytest.raises(ValueError, match="seed"):
        dem.run_biaxial(cfg, tmp_path / "r", packing=p3, progress=False)


@pytest.mark.parametrize("aspect", [1.0, 2.0, 3.0])
def test_packing_keeps_the_aspect_ratio(aspect):
    """The box of the packing has height / width = aspect_ratio within 10 %:
    the loose disks are closed by isotropic strain to an area fraction of
    0.75, and the stress-controlled phases after it change the area by about
    10 % (to ~0.82), which bounds the drift of the shape.  (Force-driven
    walls from the start gave 2.8-3.3 for 2.)"""
    pk = dem.make_packing(small_config(n_particles=300, aspect_ratio=aspect))
    x0, x1, y0, y1 = pk.box
    assert (y1 - y0) / (x1 - x0) == pytest.approx(aspect, rel=0.10)
    # the disks fill the box: their extent is the box
    lo = (pk.positions - pk.radii[:, None]).min(axis=0)
    hi = (pk.positions + pk.radii[:, None]).max(axis=0)
    np.testing.assert_allclose([lo[0], hi[0], lo[1], hi[1]], pk.box, atol=0.05 * pk.radii.mean())


def test_packing_progress_bar_has_a_total_and_ends_complete(capsys):
    """progress=True: a tqdm bar "packing" with a total from the start (the
    squeeze's 1572 steps of ln(0.75/0.40)/(−2 ln(1 − 2e-4)) and the 5000
    steps after which the stress phases' criteria relax), ending at
    N/N with N the steps the packing took; progress=False: nothing."""
    from dem._packing import squeeze_steps_estimate
    cfg = small_config(n_particles=100)
    p = dem.make_packing(cfg, progress=True)
    err = capsys.readouterr().err.replace("\r", "\n")
    steps = p.info["steps"]
    assert f"0/{1572 + 5000}" in err
    assert re.search(rf"packing: 100%\|[^\n]*\| {steps}/{steps} \[", err), err[-400:]
    assert squeeze_steps_estimate() == 1572
    # the disks push the walls back a little: the squeeze takes a few % more
    assert 1572 <= p.info["squeeze_steps"] <= 1.1 * 1572
    q = dem.make_packing(cfg, progress=False)
    assert capsys.readouterr().err == "" and q.info["steps"] == steps
