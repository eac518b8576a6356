"""Time the power tessellation and the true void fraction on a DEM snapshot.

    python benchmarks/bench_voids.py RUN_DIR [--snapshot K] [--repeat N]

Prints ν, ν_true, their difference and the mean overlap δ/R of the
disk-disk contacts, then the best of N wall times (s) of
:func:`compare.power_tessellation` (Qhull, the cell areas and the covered
areas), of the covered-area part alone (one circle ∩ triangle call on as
many pieces as the snapshot's fan has, 6 per triangle) and of
:func:`compare.void_fraction`.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import compare
import dem
from compare.measures._voids import _disk_in_triangle


def best_of(n, f):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--snapshot", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args(argv)
    run = dem.load_run(args.run_dir)
    s = run.snapshot(args.snapshot)
    P, C = s.particles, s.contacts
    xy, r = P[["x", "y"]].to_numpy(dtype=float), P["r"].to_numpy(dtype=float)
    v = compare.void_fraction(compare.dem_sample(s))
    pp = C[C["kind"] == "particle"]
    print(f"snapshot {args.snapshot}: {len(P)} disks, {v.n_cells} interior cells")
    print(f"nu = {v.nu:.5f} ± {v.nu_se:.5f}, nu_true = {v.nu_true:.5f} ± {v.nu_true_se:.5f}, "
          f"nu_true − nu = {v.nu_true - v.nu:.5f}")
    if "delta" in pp and len(pp):
        print(f"<delta>/R = {np.mean(pp['delta']) / float(run.config.radius):.5f}")
    cells = compare.power_tessellation(xy, r)
    tri, vert = cells.triangles, cells.vertices
    # stand-ins of the same size as the 6 M fan pieces (the cost is the size's)
    k = np.tile(tri.ravel(), 2)
    a, b = np.tile(vert, (6, 1)) - xy[k], np.roll(np.tile(vert, (6, 1)), 1, axis=0) - xy[k]
    t_cells = best_of(args.repeat, lambda: compare.power_tessellation(xy, r))
    t_cov = best_of(args.repeat, lambda: _disk_in_triangle(a, b, r[k]))
    t_vf = best_of(args.repeat, lambda: compare.void_fraction(compare.dem_sample(s)))
    print(f"power_tessellation {1e3 * t_cells:.1f} ms, of which covered areas ≈ "
          f"{1e3 * t_cov:.1f} ms ({len(tri)} triangles); void_fraction {1e3 * t_vf:.1f} ms")


if __name__ == "__main__":
    main()
