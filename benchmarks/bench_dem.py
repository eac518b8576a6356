"""Speed of the DEM biaxial step: particle-steps per second.

For N = 500, 2000, 8000 disks, without and with rolling resistance
(flexible boundary, loading at the default inertial number), rigid contact
law, prints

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

Then the spring contact law (``contact_law="spring"``, kn = kt = 4e7 N/m at
the model's confining stress 8.65e5 N/m: stiffness number 46) at N = 2000
and 8000 with rolling resistance: its particle-steps/s, the fraction of a
step spent in the neighbour search (Verlet list checks and cKDTree
rebuilds), the force computation (the rest of the law's numpy pass) and
pymunk's step (integration only: the bodies have no shapes), and the ratio
of its particle-steps/s to the rigid law's at the same N measured in the
same run (goal >= 0.5).  Its time step is ``dt_fraction * sqrt(m_min / kn)``,
0.52 of the rigid law's: the "per unit of strain" column divides by that.
Each spring block is followed by one with the full membrane detection
(every disk triangulated each time): the rows "local" and "full", the
detection's share of the step ("detect") and the ratio of the step times
are of one run; at N = 8000 also the step time per particle-step against
issue #17's 743 ns.  The spring blocks are 300 (N = 2000) and 200 steps
(N = 8000) long, 15 and 10 detections: only a block's first local
detection follows full ones (its pool is a block old).

Usage: python benchmarks/bench_dem.py [--quick] [--spring-only]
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


SPRING = dict(contact_law="spring", kn=4.0e7, kt=4.0e7, confining_pressure=8.65e5)
ISSUE_NS_8000 = 743.0  # ns per particle-step of the spring law at N = 8000 when issue #17 was opened


def _specimen(n: int, rolling: str, cache: Path, **law) -> Biaxial:
    """A loaded specimen: packing (cached), 200 servo steps, 50 loading steps."""
    cfg = dem.BiaxialConfig(n_particles=n, rolling=rolling, **law)
    name = f"pack_{n}.npz" if not law else f"pack_{n}_spring.npz"
    pk = dem.make_packing(cfg, path=cache / name)
    sim = Biaxial(cfg, pk)
    v = 0.5 * cfg.inertial_number * sim.height
    for _ in range(200):
        sim.servo_platens(v)
        sim.step()
    sim.set_platen_speed(v)
    for _ in range(50):
        sim.step()
    return sim


def bench(n: int, rolling: str, steps: int, rounds: int, cache: Path) -> dict[str, float]:
    """Median rates over ``rounds`` alternating blocks of ``steps`` steps of
    ours and bare stepping on one specimen (alternation cancels the machine's
    drift; the median its noise)."""
    sim = _specimen(n, rolling, cache)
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


def bench_spring(n: int, steps: int, rounds: int, cache: Path) -> dict[str, float]:
    """Median rate of the spring law (rolling on) over ``rounds`` blocks,
    and the median fractions of a step in the neighbour search, the rest of
    the force computation, pymunk's step and the membrane detection; each
    block is followed by one with the full membrane detection (keys
    ``full_*``: the same measures; alternation cancels the drift)."""
    sim = _specimen(n, "elastic_plastic", cache, **SPRING)
    law, eng, mem = sim.law, sim.engine, sim.membrane
    spent = {"nl": 0.0, "law": 0.0, "step": 0.0, "mem": 0.0}

    def timed(obj, name, slot):
        f = getattr(obj, name)

        def g(*args):
            t = time.perf_counter()
            out = f(*args)
            spent[slot] += time.perf_counter() - t
            return out
        setattr(obj, name, g)
        return f

    orig = [(law.neighbours, "update", timed(law.neighbours, "update", "nl")),
            (law, "compute", timed(law, "compute", "law")), (eng, "step", timed(eng, "step", "step")),
            (mem, "detect", timed(mem, "detect", "mem"))]
    rows = {"local": [], "full": []}
    fallbacks = completions = 0
    for _ in range(rounds):
        for mode in ("local", "full"):
            mem.detection = mode
            full0, done0 = mem.full_detections, mem.completions
            spent.update(nl=0.0, law=0.0, step=0.0, mem=0.0)
            builds = law.neighbours.builds
            t0 = time.perf_counter()
            for _ in range(steps):
                sim.step()
            total = time.perf_counter() - t0
            rows[mode].append((total, spent["nl"] / total, (spent["law"] - spent["nl"]) / total,
                               spent["step"] / total, spent["mem"] / total,
                               law.neighbours.builds - builds))
            if mode == "local":
                fallbacks += mem.full_detections - full0
                completions += mem.completions - done0
    mem.detection = "local"
    for obj, name, f in orig:
        setattr(obj, name, f)
    out = {"dt": sim.dt, "fallbacks": fallbacks, "completions": completions,
           "detections": rounds * len(range(0, steps, sim.config.membrane_update_steps))}
    for mode, pre in (("local", ""), ("full", "full_")):
        total, nl, force, step, m, builds = (float(np.median(x)) for x in zip(*rows[mode]))
        out.update({pre + "ours": n * steps / total, pre + "nl": nl, pre + "force": force,
                    pre + "pymunk": step, pre + "membrane": m, pre + "rest": 1.0 - nl - force - step - m,
                    pre + "builds_per_1000": 1000.0 * builds / steps, pre + "ms": 1e3 * total / steps})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 500 and 2000, fewer steps")
    ap.add_argument("--spring-only", action="store_true",
                    help="only the spring-law rows (each beside the rigid law at the same N)")
    a = ap.parse_args()
    cache = Path(tempfile.gettempdir()) / "dem_bench"
    cache.mkdir(exist_ok=True)
    sizes = {500: 400, 2000: 150, 8000: 40}  # steps per block; 7 blocks each
    rounds = 7
    if a.quick:
        sizes, rounds = {500: 200, 2000: 100}, 5
    if a.spring_only:
        sizes = {}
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
    rigid_rate = {}
    # blocks of 15 and 10 membrane detections: a local block's first detection
    # catches up with the full block before it, the others run as in a run
    spring_sizes = {2000: 300, 8000: 200} if not a.quick else {2000: 100}
    print(f"\n{'N':>6} {'law':>7} {'membrane':>8} {'p-steps/s':>11} {'/ rigid':>8} {'per strain':>10} "
          f"{'neighbours':>10} {'forces':>7} {'pymunk':>7} {'detect':>7} {'rest':>6} "
          f"{'rebuilds/1000':>13} {'ms/step':>8}")
    for n, steps in spring_sizes.items():
        # the rigid law again, right before, at the same N: the ratio is of one run
        rigid_rate[n] = bench(n, "elastic_plastic", steps, rounds, cache)["ours"]
        r = bench_spring(n, steps, rounds, cache)
        dt_ratio = r["dt"] / dem.BiaxialConfig().dt_scaled
        print(f"{n:>6} {'rigid':>7} {'':>8} {rigid_rate[n]:>11,.0f}")
        for mode, pre in (("local", ""), ("full", "full_")):
            print(f"{n:>6} {'spring':>7} {mode:>8} {r[pre + 'ours']:>11,.0f} "
                  f"{r[pre + 'ours'] / rigid_rate[n]:>8.2f} "
                  f"{dt_ratio * r[pre + 'ours'] / rigid_rate[n]:>10.2f} {100 * r[pre + 'nl']:>9.0f}% "
                  f"{100 * r[pre + 'force']:>6.0f}% {100 * r[pre + 'pymunk']:>6.0f}% "
                  f"{100 * r[pre + 'membrane']:>6.1f}% {100 * r[pre + 'rest']:>5.0f}% "
                  f"{r[pre + 'builds_per_1000']:>13.1f} {r[pre + 'ms']:>8.2f}", flush=True)
        print(f"{n:>6} spring step full / local membrane detection: {r['full_ms'] / r['ms']:.2f}x; "
              f"{r['fallbacks']} of about {r['detections']} local detections fell back to the full one, "
              f"{r['completions']} completion steps")
        if n == 8000:
            ns = 1e6 * r["ms"] / n  # ns per particle-step
            print(f"{n:>6} spring step {ns:.0f} ns per particle-step (full detection "
                  f"{1e6 * r['full_ms'] / n:.0f}): {ISSUE_NS_8000 / ns:.2f}x the issue's "
                  f"{ISSUE_NS_8000:.0f} ns (a figure of another load on this shared machine; "
                  f"the in-run ratio above is the robust one)")
    print("spring rows: rolling on, kn/p = 46; membrane = how the membrane is detected "
          "(blocks alternate); '/ rigid' = particle-steps/s over the "
          "rigid law's (rolling on) measured just before; 'per strain' also counts the shorter "
          "time step (strain per wall-clock second over the rigid law's); detect = membrane "
          "detection; rest = membrane forces, rolling pass, bulk reads/writes, stress sums")


if __name__ == "__main__":
    main()
