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
  per-step Python work / the in-loop pymunk step;
* batch I/O: the part of the overhead spent inside pymunk.batch's bulk
  get/set calls (arbiters, body positions, body forces), which any numpy
  coupling to pymunk pays.

Each figure is the median over 7 alternating blocks of ours and bare steps
on one specimen (this machine's speed drifts by +-10 % over seconds).

Usage: python benchmarks/bench_dem.py [--quick]
Packings are cached in $TMPDIR/dem_bench (compaction is not timed).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import pymunk.batch as pb

import dem
from dem._biaxial import Biaxial

# pymunk.batch calls made by the engine each step (timed as "batch I/O")
_BATCH_IO = ("get_space_arbiters", "get_space_bodies", "set_space_bodies")


def bench(n: int, rolling: str, steps: int, rounds: int, cache: Path) -> dict[str, float]:
    """Median rates over ``rounds`` alternating blocks of ``steps`` steps of
    ours and bare stepping on one specimen (alternation cancels the machine's
    drift; the median its noise)."""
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
    space, dt = eng.space, eng.dt
    spent = {"step": 0.0, "io": 0.0}

    def timed(f, slot):
        def g(*args):
            t = time.perf_counter()
            f(*args)
            spent[slot] += time.perf_counter() - t
        return g

    orig = eng.step
    io = {name: getattr(pb, name) for name in _BATCH_IO}
    rows = []
    for _ in range(rounds):
        spent.update(step=0.0, io=0.0)
        eng.step = timed(orig, "step")
        for name, f in io.items():
            setattr(pb, name, timed(f, "io"))
        t0 = time.perf_counter()
        for _ in range(steps):
            sim.step()
        ours = time.perf_counter() - t0
        eng.step = orig
        for name, f in io.items():
            setattr(pb, name, f)
        inner, batch_io = spent["step"], spent["io"]
        # bare: the same space, loaded by the last step's membrane forces held
        # fixed (one bulk set per step, else the specimen unloads), platens moving
        frozen = sim._force.copy()
        t0 = time.perf_counter()
        for _ in range(steps):
            eng.set_forces(frozen, None)
            space.step(dt)
        bare = time.perf_counter() - t0
        rows.append((ours, inner, bare, batch_io))
    ours_all = np.array([r[0] for r in rows])
    ours, inner, bare, batch_io = (float(np.median(x)) for x in zip(*rows))
    return {"ours": n * steps / ours, "ours_lo": n * steps / ours_all.max(),
            "ours_hi": n * steps / ours_all.min(), "in_loop": n * steps / inner,
            "bare": n * steps / bare, "ratio": ours / bare, "overhead": (ours - inner) / inner,
            "io": batch_io / inner}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 500 and 2000, fewer steps")
    a = ap.parse_args()
    cache = Path(tempfile.gettempdir()) / "dem_bench"
    cache.mkdir(exist_ok=True)
    sizes = {500: 400, 2000: 150, 8000: 40}  # steps per block; 7 blocks each
    rounds = 7
    if a.quick:
        sizes, rounds = {500: 200, 2000: 100}, 5
    print(f"{'N':>6} {'rolling':>16} {'ours p-steps/s':>15} {'(block range)':>19} "
          f"{'pymunk in loop':>15} {'bare p-steps/s':>15} {'ratio':>6} {'overhead':>9} "
          f"{'batch I/O':>9}")
    for n, steps in sizes.items():
        for rolling in ("none", "elastic_plastic"):
            r = bench(n, rolling, steps, rounds, cache)
            rng = f"{r['ours_lo'] / 1e3:,.0f}k-{r['ours_hi'] / 1e3:,.0f}k"
            print(f"{n:>6} {rolling:>16} {r['ours']:>15,.0f} {rng:>19} {r['in_loop']:>15,.0f} "
                  f"{r['bare']:>15,.0f} {r['ratio']:>6.2f} {100 * r['overhead']:>8.0f}% "
                  f"{100 * r['io']:>8.0f}%", flush=True)
    print("overhead = our per-step work / pymunk's step in the same loop; batch I/O = the part "
          "of it spent in pymunk.batch's own get/set calls (the floor of any bulk-numpy "
          f"coupling); pid {os.getpid()}")


if __name__ == "__main__":
    main()
