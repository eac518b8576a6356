"""Timing of the constitutive core: regions + closed form vs quadrature, and the tangent.

Prints µs per state for one state and for a batch, and the ratio quadrature/closed.
Run: python benchmarks/bench_continuum.py [--batch 1000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import continuum


def _per_state(fn, n_states, repeat):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best / n_states * 1e6


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    p = continuum.paper_params(chi=0.3, chi_star=0.2, phi=0.4, mu=0.3)
    rng = np.random.default_rng(0)
    eps = rng.normal(size=(args.batch, 2, 2)) * 0.01
    kappa = rng.normal(size=(args.batch, 2)) * 0.01 / p.R
    rows = []
    for label, e, k, n in (("1 state", eps[0], kappa[0], 1),
                           (f"batch {args.batch}", eps, kappa, args.batch)):
        closed = _per_state(lambda: continuum.stress(p, e, k), n, args.repeat)
        quad = _per_state(lambda: continuum.stress(p, e, k, method="quadrature"), n, args.repeat)
        tan = _per_state(lambda: continuum.tangent(p, e, k), n, args.repeat)
        reg = _per_state(lambda: continuum.regions(p, e, k), n, args.repeat)
        rows.append((label, reg, closed, quad, quad / closed, tan))
    print(f"{'':>12} {'regions':>10} {'closed':>10} {'quadrature':>11} {'quad/closed':>12} "
          f"{'tangent':>10}   (µs per state; closed and quadrature include regions)")
    for label, reg, closed, quad, ratio, tan in rows:
        print(f"{label:>12} {reg:10.1f} {closed:10.1f} {quad:11.1f} {ratio:12.2f} {tan:10.1f}")


if __name__ == "__main__":
    main()
