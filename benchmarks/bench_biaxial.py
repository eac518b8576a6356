"""Time the continuum biaxial test: the paper run and the corrected run, split by phase.

    python benchmarks/bench_biaxial.py [--repeat N]

Two models: the paper's (scenarios/paper.toml, band angle 65°) and the
corrected one (scenarios/like-for-like-corrected.toml: the jamming
coordination law, with the affinity closure α_n = 0.93, α_t = 0.82 that
docs/findings.md "A corrected model" calibrates; it ends where ν leaves the
jamming law's range, before any bifurcation).  Each run: homogeneous stage
(mixed control σ11 = const, Newton on the tangent, in blocks of
``continuum._homogeneous.BLOCK`` increments) + band-angle scan (1800 angles)
at every increment + bisection of the bifurcation strain + band evolution
(to the paper's shear 0.8 or until the band mode is lost) + stage data.
Prints seconds per phase, the constitutive evaluations (``continuum.tangent``
calls and the states they evaluate) and the ratio to the increment-by-
increment driver this one replaced (commit ee8565f: one tangent call per
Newton iteration of one increment, one scan per increment), whose times on
this machine are :data:`SEQUENTIAL_S`.  Target (issue 4): < 20 s on a 2-core
machine.

The sequential driver (the code of ee8565f) on this machine (2 cores shared
with other jobs), best of 3 runs of each model:

* paper run, load average < 1 (this script before the change): 4.81 s wall
  (homogeneous 2.78 s, angle scan 1.79 s, refine 0.10 s, band 0.13 s, stages
  0.02 s), 2310 tangent calls of one state each, 1126 Newton iterations;
* both runs interleaved with this driver, seven rounds at load average 3–5:
  paper 5.73–11.4 s against 1.45–3.01 s (2.4–4.7x per round), corrected
  3.78–5.36 s against 0.56–1.36 s (3.1–9.0x per round; 1175 tangent calls of
  one state against 84 calls, 5187 states).  :data:`SEQUENTIAL_S` holds the
  least times of this series; the ratio printed is against them, so it is
  only as good as the load is alike.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import continuum

ROOT = Path(__file__).resolve().parents[1]

#: Wall time (s) of the sequential driver of commit ee8565f on this machine, the least of
#: the interleaved series of the docstring (load average 3–5).
SEQUENTIAL_S = {"paper": 5.73, "corrected": 3.78}


def models():
    """(name, params, biaxial options) of the two timed runs."""
    p, opts = continuum.load_model_scenario(ROOT / "scenarios" / "paper.toml")
    yield "paper", p, opts
    q, opts_q = continuum.load_model_scenario(ROOT / "scenarios" / "like-for-like-corrected.toml")
    yield "corrected", q.replace(alpha_n=0.93, alpha_t=0.82), opts_q


def best_run(params, opts, repeat: int):
    """The fastest of ``repeat`` runs: (wall s, BiaxialResult)."""
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = continuum.biaxial(params, **opts)
        wall = time.perf_counter() - t0
        if best is None or wall < best[0]:
            best = (wall, r)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    for name, params, opts in models():
        wall, r = best_run(params, opts, args.repeat)
        t, info = r.info["timing_s"], r.info
        print(f"{name} run: {wall:.2f} s wall (best of {args.repeat}); sequential driver "
              f"{SEQUENTIAL_S[name]:.2f} s: {SEQUENTIAL_S[name] / wall:.2f}x faster")
        for phase in ("homogeneous", "angle_scan", "refine", "band", "stages"):
            print(f"  {phase:<12s} {t[phase]:7.3f} s")
        print(f"  constitutive evaluations (continuum.tangent): {info['n_tangent']} calls, "
              f"{info['n_tangent_states']} states")
        print(f"  homogeneous increments {info['n_increments']}, Newton iterations "
              f"{info['newton_iterations']}, band increments {info['n_band_increments']}, "
              f"angles per scan {info['n_angles']}")
        b = r.bifurcation
        if b["found"]:
            print(f"  bifurcation: eps22 = {b['eps22']:.5f}, delta_nu = {b['delta_nu']:.4f}, "
                  f"theta = {b['theta_deg']:.2f} deg; band at {b['band_angle_deg']} deg: final "
                  f"shear {b.get('band_shear_final', float('nan')):.3f} ({b['band_stop_reason']})")
        else:
            print(f"  no bifurcation: {b['homogeneous_stop']}")


if __name__ == "__main__":
    main()
