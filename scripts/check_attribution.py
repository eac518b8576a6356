"""Checks of a paired run's attribution and path (issue: the attribution ladder).

    python scripts/check_attribution.py runs/like-for-like

Small: any completed run, e.g. one of 200 disks to 0.3 % (seconds;
tests/test_scripts.py runs it on ``loading_rate_study.py run --small``'s).

Prints, from the run's compare/ files and its DEM snapshots:

* the largest change of q/p, a_n, a_t and the sliding fraction made by the
  ladder's ``coordination`` step over all snapshots (N(ν) is one scalar
  factor of (2.13)–(2.14): it must move no ratio);
* the largest distance between the path's DEM q/p and the snapshot's own
  interior Love–Weber q/p (:func:`compare.love_weber`), in units of its
  standard error, and in q/p;
* the ladder's q/p per step and the shares of the q/p gap at the snapshots
  nearest −ε22 = 0.25 %, 0.5 %, 1 %, 2 %, 3 %, with the DEM's mean
  affinities α_n, α_t there, and the split of the ``kinematics`` step into
  its normal (α_n alone) and tangential (α_t alone) parts.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

import compare
import dem

STRAINS = (0.0025, 0.005, 0.01, 0.02, 0.03)


def main(run_dir: str) -> None:
    out = Path(run_dir)
    c = compare.Comparison.load(out / "compare")
    run = dem.load_run(out / "dem")
    t = c.attribution.table
    wide = {m: t.pivot(index="snapshot", columns="step", values=m)
            for m in ("q_over_p", "a_n", "a_t", "sliding_fraction", "p")}
    print("coordination step, max |change| over the snapshots where both are defined:")
    for m in ("q_over_p", "a_n", "a_t", "sliding_fraction"):
        d = (wide[m]["coordination"] - wide[m]["model"]).abs()
        print(f"  {m:18s} {np.nanmax(d.to_numpy()):.2e}  ({int(d.notna().sum())} snapshots)")
    ratio = (wide["p"]["coordination"] / wide["p"]["model"]).dropna()
    print(f"  p scaled by        {ratio.min():.4f} … {ratio.max():.4f}")
    path = c.path
    lw = np.array([compare.love_weber(s := run.snapshot(int(k)), compare.region_mask(s)).q_over_p
                   for k in path["snapshot"]])
    dq = np.abs(path["q_over_p_dem"].to_numpy() - lw)
    se = path["q_over_p_dem_se"].to_numpy()
    print(f"path DEM q/p against the snapshot's own Love–Weber q/p: max |Δ| = {dq.max():.2e}, "
          f"max |Δ|/se = {np.max(dq / se):.2e} over {len(dq)} snapshots")
    x = -t.groupby("snapshot")["eps22_boundary"].first()
    steps = list(compare.ATTRIBUTION_STEPS)
    share = t.pivot(index="snapshot", columns="step", values="share_q_over_p")
    alone = c.attribution.alone.pivot(index="snapshot", columns="step", values="share_q_over_p")
    rows = []
    for target in STRAINS:
        k = int((x - target).abs().idxmin())
        kin = compare.contact_kinematics(run.snapshot(0), run.snapshot(k)) if k else None
        row = {"snapshot": k, "-eps22 (%)": round(100 * float(x[k]), 3),
               "alpha_n": kin.affinity_n if kin else np.nan,
               "alpha_t": kin.affinity_t if kin else np.nan}
        row.update({f"q/p {s}": wide["q_over_p"].loc[k, s] for s in steps if s != "residual"})
        row.update({f"share {s}": share.loc[k, s] for s in steps if s not in ("model", "dem")})
        row.update({f"share {s}": alone.loc[k, s]
                    for s in ("kinematics_normal", "kinematics_tangential")})
        rows.append(row)
    with pd.option_context("display.width", 250, "display.max_columns", 40):
        print(pd.DataFrame(rows).round(4).T.to_string(header=False))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
