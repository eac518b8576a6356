"""A small biaxial run: history, boundary vs Love-Weber stress, snapshots."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import dem
from dem_helpers import assert_love_weber_matches_boundary, small_config


@pytest.fixture(scope="module")
def packing():
    return dem.make_packing(small_config())


@pytest.fixture(scope="module")
def flexible_run(tmp_path_factory, packing):
    out = tmp_path_factory.mktemp("flex")
    return dem.run_biaxial(small_config(), out, progress=False, packing=packing)


@pytest.fixture(scope="module")
def walls_run(tmp_path_factory, packing):
    out = tmp_path_factory.mktemp("walls")
    return dem.run_biaxial(small_config(lateral_boundary="walls"), out, progress=False,
                           packing=packing)


def test_history_layout(flexible_run):
    h = flexible_run.history
    cfg = flexible_run.config
    n_out = round(cfg.axial_strain_max / cfg.output_every)
    assert list(h.columns) == list(dem.HISTORY_COLUMNS)
    assert flexible_run.n_snapshots == n_out + 1
    assert flexible_run.status["state"] == "completed"
    # platens at constant speed: engineering axial strain exactly linear in steps
    steps = h["step"].to_numpy()
    np.testing.assert_allclose(h["eps22"].to_numpy()[1:],
                               -cfg.output_every * np.arange(1, n_out + 1), rtol=1e-9)
    assert np.all(np.diff(steps) == steps[2] - steps[1])
    # time in seconds: steps * dt * d sqrt(rho / p)
    d = 2 * cfg.radius
    t_unit = d * math.sqrt(cfg.density / cfg.confining_pressure)
    np.testing.assert_allclose(h["time"].to_numpy(), (steps - steps[0]) * cfg.dt_scaled * t_unit,
                               rtol=1e-12, atol=0)


@pytest.mark.parametrize("name", ["flexible_run", "walls_run"])
def test_love_weber_equals_boundary_stress(name, request):
    """Time-averaged Love-Weber stress (disk-disk and boundary contacts) vs
    the boundary average (1/A) sum f (x) x_c of the boundary forces
    (platen and wall contact impulses, membrane loads): 2 % in the
    isotropic state, 5 % during loading.  The two are independent sums
    (internal contact forces with branch vectors vs external forces with
    positions) that agree at equilibrium."""
    h = request.getfixturevalue(name).history
    # the engineering stresses agree too while the specimen is still nearly rectangular
    assert_love_weber_matches_boundary(h)
    # and it is a real biaxial state: axial stress well above the lateral one
    assert h["sigma22"].iloc[-1] < 1.3 * h["sigma11"].iloc[-1]


@pytest.mark.parametrize("name", ["flexible_run", "walls_run"])
def test_lateral_stress_held(name, request):
    """Mean lateral stress over each output interval within 2 % of the
    confining pressure (walls: measured from the wall contacts; membrane:
    from the applied membrane forces and, independently, from the contacts
    by Love-Weber)."""
    run = request.getfixturevalue(name)
    h = run.history
    p = run.config.confining_pressure
    np.testing.assert_allclose(h["sigma11"], -p, rtol=0.02)
    if name == "flexible_run":
        np.testing.assert_allclose(h["sigma11_lw"], -p, rtol=0.02)


def test_isotropic_start(flexible_run):
    """Row 0: isotropic (axial stress servoed to the confining pressure)."""
    h = flexible_run.history
    p = flexible_run.config.confining_pressure
    np.testing.assert_allclose(h.loc[0, "sigma22"], -p, rtol=0.02)
    assert 0.12 < h.loc[0, "void_fraction"] < 0.22


def test_snapshot_conventions(flexible_run):
    run = flexible_run
    s = run.snapshot(-1)
    p, c = s.particles, s.contacts
    assert list(p.columns) == list(dem.PARTICLE_COLUMNS)
    assert list(c.columns) == list(dem.CONTACT_COLUMNS)
    assert p["id"].tolist() == list(range(run.config.n_particles))
    assert np.all(c["fn"] < 0)
    pp = c[c["kind"] == "particle"]
    assert np.all(pp["i"] < pp["j"])
    # normal from i to j along the line of centres; contact point between them
    xi = p.loc[pp["i"], ["x", "y"]].to_numpy()
    xj = p.loc[pp["j"], ["x", "y"]].to_numpy()
    br = xj - xi
    u = br / np.linalg.norm(br, axis=1)[:, None]
    np.testing.assert_allclose(pp[["nx", "ny"]].to_numpy(), u, atol=1e-9)
    ri = p.loc[pp["i"], "r"].to_numpy()
    np.testing.assert_allclose(pp[["cx", "cy"]].to_numpy(), xi + ri[:, None] * u,
                               atol=2e-3 * run.config.radius)
    # modes: sliding contacts sit on the Coulomb cone, with the sign of f_t
    mu = run.config.mu
    gs = pp[pp["mode"] != "MS"]
    assert len(gs) > 0
    np.testing.assert_allclose(np.abs(gs["ft"]), mu * np.abs(gs["fn"]), rtol=1e-9)
    assert np.all(np.sign(gs["ft"]) == np.where(gs["mode"] == "GS+", 1, -1))
    ms = pp[pp["mode"] == "MS"]
    assert np.all(np.abs(ms["ft"]) < mu * np.abs(ms["fn"]))
    # boundary contacts are marked
    kinds = set(c["kind"])
    assert {"platen_bottom", "platen_top", "membrane"} <= kinds
    for k, j in dem.BOUNDARY_IDS.items():
        assert np.all(c.loc[c["kind"] == k, "j"] == j)
    assert len(s.boundary["membrane_ids"]) > 0


def test_history_z_from_snapshot(flexible_run):
    """Z and Z_mech in the history are those of the snapshot's contacts."""
    run = flexible_run
    k = run.n_snapshots - 1
    c = run.snapshot(k).contacts
    pp = c[c["kind"] == "particle"]
    n = run.config.n_particles
    deg = np.bincount(pp["i"], minlength=n) + np.bincount(pp["j"], minlength=n)
    n0, n1 = np.sum(deg == 0), np.sum(deg == 1)
    np.testing.assert_allclose(run.history.loc[k, "Z"], 2 * len(pp) / n, rtol=1e-12)
    np.testing.assert_allclose(run.history.loc[k, "Z_mech"], (2 * len(pp) - n1) / (n - n0 - n1),
                               rtol=1e-12)
    np.testing.assert_allclose(run.history.loc[k, "sliding_fraction"],
                               np.mean(pp["mode"] != "MS"), rtol=1e-12)


def test_initial_fabric_at_noise_floor(flexible_run):
    """a_c = 2 |<exp(2 i theta)>| of the isotropic state below 3 sqrt(pi / N_c)."""
    c = flexible_run.snapshot(0).contacts
    pp = c[c["kind"] == "particle"]
    th = np.arctan2(pp["ny"], pp["nx"])
    a_c = 2 * abs(np.mean(np.exp(2j * th)))
    assert a_c <= 3 * math.sqrt(math.pi / len(pp))


def test_love_weber_from_snapshot(flexible_run):
    """Love-Weber stress recomputed from the last snapshot's contacts
    (one step, so only near the interval average): within 15 %."""
    run = flexible_run
    s = run.snapshot(-1)
    p, c = s.particles.set_index("id"), s.contacts
    f = c["fn"].to_numpy()[:, None] * c[["nx", "ny"]].to_numpy() + \
        c["ft"].to_numpy()[:, None] * np.column_stack([-c["ny"], c["nx"]])
    xi = p.loc[c["i"], ["x", "y"]].to_numpy()
    lever = np.where((c["kind"] == "particle").to_numpy()[:, None],
                     p.reindex(c["j"].clip(lower=0))[["x", "y"]].to_numpy() - xi,
                     c[["cx", "cy"]].to_numpy() - xi)
    sig = f.T @ lever / s.boundary["area"]
    h = run.history.iloc[-1]
    np.testing.assert_allclose(sig[1, 1], h["sigma22_lw"], rtol=0.15)
    np.testing.assert_allclose(sig[0, 0], h["sigma11_lw"], rtol=0.15)


def test_run_files_are_plain(flexible_run):
    """Everything is readable without dem: JSON, CSV, NPZ without pickles."""
    import pandas as pd
    path = flexible_run.path
    cfg = json.loads((path / "config.json").read_text())
    assert cfg["n_particles"] == flexible_run.config.n_particles
    pd.read_csv(path / "history.csv")
    with np.load(path / "snapshots" / "snapshot_00000.npz", allow_pickle=False) as z:
        assert "c_fn" in z.files and "p_theta_p" in z.files
    with np.load(path / "packing.npz", allow_pickle=False) as z:
        assert z["radii"].shape == (flexible_run.config.n_particles,)


def test_stress_scales_with_pressure(tmp_path, flexible_run):
    """Rigid disks in scaled units: doubling the confining pressure doubles
    every stress and divides time by sqrt(2) (to rounding)."""
    cfg = small_config(confining_pressure=2 * flexible_run.config.confining_pressure,
                       axial_strain_max=0.002)
    run2 = dem.run_biaxial(cfg, tmp_path / "p2", progress=False)
    h1 = flexible_run.history.iloc[: run2.n_snapshots]
    h2 = run2.history
    for col in ("sigma11", "sigma22", "sigma11_lw", "sigma22_lw", "sigma12_lw"):
        np.testing.assert_allclose(h2[col], 2 * h1[col], rtol=1e-9, atol=1e-9 * cfg.confining_pressure)
    np.testing.assert_allclose(h2["time"], h1["time"] / math.sqrt(2), rtol=1e-12)
    np.testing.assert_allclose(h2["void_fraction"], h1["void_fraction"], rtol=1e-12)
