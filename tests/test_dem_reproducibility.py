"""Bit-identical reruns in separate processes; resume after a kill."""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest

import dem
from dem_helpers import assert_runs_bit_identical, run_in_subprocess, small_config


def _cfg(**kw):
    base = dict(n_particles=200, axial_strain_max=0.003, hold_steps=200)
    base.update(kw)
    return small_config(**base)


@pytest.fixture(scope="module")
def three_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("repro")
    procs = []
    for name, seed in (("a", 1), ("b", 1), ("c", 2)):
        procs.append(run_in_subprocess(_cfg(seed=seed), base / name, wait=False))
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err.decode()
    return {k: dem.load_run(base / k) for k in "abc"}


def test_same_seed_bit_identical(three_runs):
    a, b = three_runs["a"], three_runs["b"]
    assert_runs_bit_identical(a, b)


def test_different_seed_differs(three_runs):
    a, c = three_runs["a"], three_runs["c"]
    assert not np.array_equal(a.snapshot(0).particles["x"].to_numpy(),
                              c.snapshot(0).particles["x"].to_numpy())
    assert not np.allclose(a.history["sigma22"], c.history["sigma22"], rtol=1e-6)


def test_resume_after_kill(tmp_path, three_runs):
    """Kill a run (SIGKILL) after a checkpoint, resume it: a complete run
    directory, no lost or duplicated snapshots, history consistent with the
    snapshots; rows up to the checkpoint are bitwise those of an
    uninterrupted run (same seed)."""
    cfg = _cfg(seed=1, checkpoint_every_s=0.0, axial_strain_max=0.006)
    out = tmp_path / "killed"
    proc = run_in_subprocess(cfg, out, wait=False)
    ck = out / "checkpoint.npz"
    t0 = time.monotonic()
    try:
        while time.monotonic() - t0 < 120:
            snaps = list((out / "snapshots").glob("snapshot_*.npz")) if out.exists() else []
            if ck.exists() and len(snaps) >= 3:
                break
            if proc.poll() is not None:
                pytest.fail(f"run ended before it could be killed: {proc.stderr.read().decode()}")
            time.sleep(0.05)
        else:
            pytest.fail("no checkpoint within 120 s")
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    killed_rows = len(dem.load_run(out).history)
    n_out = round(cfg.axial_strain_max / cfg.output_every)
    assert killed_rows < n_out + 1, "the run finished before the kill"
    run = dem.run_biaxial(cfg, out, progress=False, resume=True)
    assert run.status["state"] == "completed"
    h = run.history
    assert run.n_snapshots == n_out + 1
    files = sorted(p.name for p in (out / "snapshots").glob("*.npz"))
    assert files == [f"snapshot_{k:05d}.npz" for k in range(n_out + 1)]
    steps = h["step"].to_numpy()
    assert np.all(np.diff(steps) == steps[2] - steps[1])
    for k in range(run.n_snapshots):
        assert run.snapshot(k).meta["step"] == steps[k]
    np.testing.assert_allclose(h["eps22"].to_numpy()[1:], -cfg.output_every * np.arange(1, n_out + 1),
                               rtol=1e-9)
    # up to the first checkpointed row it is the uninterrupted run (run "a":
    # same seed and packing, shorter)
    ref = three_runs["a"].history
    np.testing.assert_array_equal(h.iloc[:2].to_numpy(), ref.iloc[:2].to_numpy())
    # (after the restart the trajectories diverge: pymunk's warm-start cache
    # is not in the checkpoint; statistical equality is not testable on
    # 200 disks and a few rows, where sigma22 fluctuates by ~10 % per row)
    assert np.all(h["sigma22"].iloc[1:] < 1.3 * h["sigma11"].iloc[1:])


def test_sigterm_marks_run_interrupted_and_resumes(tmp_path):
    """kill (SIGTERM) ends the run like Ctrl-C: status 'interrupted', files
    intact; resume completes it."""
    cfg = _cfg(seed=1, checkpoint_every_s=0.0, axial_strain_max=0.006)
    out = tmp_path / "term"
    proc = run_in_subprocess(cfg, out, wait=False)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 120:
        if (out / "checkpoint.npz").exists() and len(list((out / "snapshots").glob("*.npz"))) >= 2:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    run = dem.load_run(out)
    if run.status["state"] == "completed":
        pytest.skip("the run finished before the signal arrived")
    assert run.status["state"] == "interrupted"
    for k in range(run.n_snapshots):
        run.snapshot(k)
    run = dem.run_biaxial(cfg, out, progress=False, resume=True)
    assert run.status["state"] == "completed"
    assert run.n_snapshots == round(cfg.axial_strain_max / cfg.output_every) + 1
