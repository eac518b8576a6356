"""The DEM alone: a biaxial test of 300 disks to 0.5 % axial strain.

Shows :func:`dem.run_biaxial` writing a run directory (config, history,
snapshots), the run read back with :class:`dem.Run`, its history (the
stresses, N/m, the stress ratio q/p and the coordination Z per output step)
and one snapshot (its particles and contacts: f_n < 0 in compression).  The
specimen is compacted isotropically to the confining pressure (10⁵ N/m by
default), held there, then compressed axially by the platens at constant
inertial number while the flexible membrane keeps the lateral stress at the
confining pressure.

Run it with the packages installed (``python -m pip install -e .``; from a
checkout without installing, ``PYTHONPATH=.`` in its root), about 5 s on
a 2-core machine:

    python examples/dem_alone.py [OUT_DIR]

OUT_DIR (default ``runs/example-dem``) must not hold another run.
"""

import sys
from pathlib import Path

import numpy as np

import dem


def main(out: Path) -> None:
    cfg = dem.BiaxialConfig(n_particles=300, axial_strain_max=0.005, output_every=0.001,
                            hold_steps=200, seed=0)
    run = dem.run_biaxial(cfg, out, progress=False)
    h = run.history
    print(f"run directory: {run.path} ({run.n_snapshots} snapshots)")
    print(h[["eps22", "sigma11", "sigma22", "q_over_p", "Z"]].to_string(index=False))
    last = run.snapshot(run.n_snapshots - 1)
    c = last.contacts
    between = c[c["kind"] == "particle"]
    print(f"confining pressure: {cfg.confining_pressure:.6g} N/m")
    print(f"isotropic start: sigma11 = {h['sigma11'].iloc[0]:.6g} N/m, "
          f"sigma22 = {h['sigma22'].iloc[0]:.6g} N/m")
    print(f"end: -eps22 = {-h['eps22'].iloc[-1]:.6g}, q/p = {h['q_over_p'].iloc[-1]:.4f}, "
          f"sigma11 = {h['sigma11'].iloc[-1]:.6g} N/m")
    print(f"last snapshot: {len(last.particles)} disks, {len(between)} disk-disk contacts, "
          f"compressive fraction {np.mean(between['fn'] < 0):.3f}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("runs") / "example-dem")
