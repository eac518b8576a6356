"""Time the full paper run of the continuum biaxial test, split by phase.

    python benchmarks/bench_biaxial.py [--repeat N]

Homogeneous stage (mixed control σ11 = const, Newton on the tangent) + band-angle
scan (1800 angles) at every increment + bisection of the bifurcation strain +
band evolution (to the paper's shear 0.8 or until the band mode is lost) +
stage data. Prints seconds per phase and the number of constitutive
evaluations (each ``continuum.tangent`` call returns σ, μ and L, K, G, H).
Target (issue 4): < 20 s on a 2-core machine.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import continuum
from continuum._biaxial import biaxial

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args(argv)
    params, opts = continuum.load_model_scenario(ROOT / "scenarios" / "paper.toml")
    best = None
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        r = biaxial(params, **opts)
        wall = time.perf_counter() - t0
        if best is None or wall < best[0]:
            best = (wall, r)
    wall, r = best
    t = r.info["timing_s"]
    print(f"full paper run: {wall:.2f} s wall (best of {args.repeat})")
    for phase in ("homogeneous", "angle_scan", "refine", "band", "stages"):
        print(f"  {phase:<12s} {t[phase]:7.3f} s")
    print(f"constitutive evaluations (continuum.tangent): {r.info['n_tangent']}")
    print(f"  homogeneous increments {r.info['n_increments']}, Newton iterations "
          f"{r.info['newton_iterations']}, band increments {r.info['n_band_increments']}, "
          f"angles per scan {r.info['n_angles']}")
    b = r.bifurcation
    print(f"bifurcation: eps22 = {b['eps22']:.5f}, delta_nu = {b['delta_nu']:.4f}, "
          f"theta = {b['theta_deg']:.2f} deg; band at {b['band_angle_deg']} deg: "
          f"final shear {b.get('band_shear_final', float('nan')):.3f} ({b['band_stop_reason']})")


if __name__ == "__main__":
    main()
