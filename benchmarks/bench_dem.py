"""Speed of the DEM biaxial step: particle-steps per second.

For N = 500, 2000, 8000 disks, without and with rolling resistance
(flexible boundary, loading at the default inertial number), prints

* ours: particle-steps/s of ``Biaxial.step`` (membrane, rolling pass,
  bulk reads/writes, stress accumulation, pymunk step);
* pymunk-in-loop: the part of that time spent inside ``space.step``;
* bare: ``space.step`` on the same space right after, loaded by the last
  step's membrane forces held fixed (one bulk force set per step; without
  it the specimen unloads and the steps get artificially cheap): the
  engine's own limit;
* ratio = our time per step / bare time per step, and overhead = our
  per-step Python work / the in-loop pymunk step.

Usage: python benchmarks/bench_dem.py [--quick]
Packings are cached in $TMPDIR/dem_bench (compaction is not timed).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import dem
from dem._biaxial import Biaxial


def bench(n: int, rolling: str, steps: int, cache: Path) -> dict[str, float]:
    cfg = dem.BiaxialConfig(n_particles=n, rolling=rolling)
    pk = dem.make_packing(cfg, path=cache / f"pack_{n}.npz")
    sim = Biaxial(cfg, pk)
    v = 0.5 * cfg.inertial_number * sim.height
    for _ in range(200):
        sim.servo_platens(v)
        sim.step()
    sim.set_platen_speed(v)
    for _ in range(50):
        sim.step()
    eng = sim.engine
    inner = 0.0
    orig = eng.step

    def timed_step():
        nonlocal inner
        t = time.perf_counter()
        orig()
        inner += time.perf_counter() - t

    eng.step = timed_step
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step()
    ours = time.perf_counter() - t0
    eng.step = orig
    # bare: the same space, loaded by the last step's membrane forces held
    # fixed (one bulk set per step, else the specimen unloads), platens moving
    space, dt = eng.space, eng.dt
    frozen = sim._force.copy()
    t0 = time.perf_counter()
    for _ in range(steps):
        eng.set_forces(frozen, None)
        space.step(dt)
    bare = time.perf_counter() - t0
    return {"ours": n * steps / ours, "in_loop": n * steps / inner, "bare": n * steps / bare,
            "ratio": ours / bare, "overhead": (ours - inner) / inner}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 500 and 2000, fewer steps")
    a = ap.parse_args()
    cache = Path(tempfile.gettempdir()) / "dem_bench"
    cache.mkdir(exist_ok=True)
    sizes = {500: 2000, 2000: 600, 8000: 150}
    if a.quick:
        sizes = {500: 500, 2000: 200}
    print(f"{'N':>6} {'rolling':>16} {'ours p-steps/s':>15} {'pymunk in loop':>15} "
          f"{'bare p-steps/s':>15} {'ratio':>6} {'overhead':>9}")
    for n, steps in sizes.items():
        for rolling in ("none", "elastic_plastic"):
            r = bench(n, rolling, steps, cache)
            print(f"{n:>6} {rolling:>16} {r['ours']:>15,.0f} {r['in_loop']:>15,.0f} "
                  f"{r['bare']:>15,.0f} {r['ratio']:>6.2f} {100 * r['overhead']:>8.0f}%", flush=True)
    print(f"(pymunk {dem.__name__} bench, pid {os.getpid()}; 'overhead' = Python work per step "
          "/ pymunk step in the same loop)")


if __name__ == "__main__":
    main()
