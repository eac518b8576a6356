"""Shared helpers for the dem tests (small, fast configurations)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

import dem

REPO = Path(__file__).resolve().parents[1]


def small_config(**changes) -> dem.BiaxialConfig:
    """A few hundred disks, a few thousand steps."""
    base = dict(n_particles=300, axial_strain_max=0.004, output_every=0.001,
                hold_steps=400, checkpoint_every_s=1e6)
    base.update(changes)
    return dem.BiaxialConfig(**base)


def run_in_subprocess(config: dem.BiaxialConfig, out_dir: Path, timeout: float = 300.0,
                      wait: bool = True):
    """Run ``dem.run_biaxial`` in a fresh Python process (its own memory
    layout, so pymunk's arbiter order differs from ours)."""
    code = textwrap.dedent(f"""
        import dem
        cfg = dem.BiaxialConfig.from_json({config.to_json()!r})
        dem.run_biaxial(cfg, {str(out_dir)!r}, progress=False, overwrite=True)
    """)
    args = [sys.executable, "-c", code]
    if wait:
        return subprocess.run(args, cwd=REPO, capture_output=True, text=True, timeout=timeout,
                              check=True)
    return subprocess.Popen(args, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def snapshot_arrays(run: dem.Run, k: int) -> dict[str, np.ndarray]:
    s = run.snapshot(k)
    out = {f"p_{c}": s.particles[c].to_numpy() for c in dem.PARTICLE_COLUMNS}
    out.update({f"c_{c}": s.contacts[c].to_numpy() for c in dem.CONTACT_COLUMNS})
    return out


def assert_runs_bit_identical(a: dem.Run, b: dem.Run) -> None:
    """Two runs of one configuration on one machine (the same code path):
    history.csv byte for byte and every snapshot array equal.  Only for runs
    made here: another CPU may round differently."""
    assert (a.path / "history.csv").read_bytes() == (b.path / "history.csv").read_bytes()
    assert a.n_snapshots == b.n_snapshots > 1
    for k in range(a.n_snapshots):
        sa, sb = snapshot_arrays(a, k), snapshot_arrays(b, k)
        for key in sa:
            np.testing.assert_array_equal(sa[key], sb[key], err_msg=f"snapshot {k} {key}")


def assert_love_weber_matches_boundary(h) -> None:
    """Time-averaged Love-Weber stress vs the boundary average of a history:
    2 % in the isotropic row 0, 5 % in every row; and vs the engineering
    stresses (lateral force / H, platen force / mean width), 5 %."""
    p0 = h.loc[0]
    for a in ("11", "22"):
        np.testing.assert_allclose(p0[f"sigma{a}_lw"], p0[f"sigma{a}_b"], rtol=0.02)
        np.testing.assert_allclose(h[f"sigma{a}_lw"], h[f"sigma{a}_b"], rtol=0.05)
        np.testing.assert_allclose(h[f"sigma{a}_lw"], h[f"sigma{a}"], rtol=0.05)


def one_line(err: str) -> str:
    """The one line of a command's stderr (the CLI's rule for every error)."""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]
