"""Score a DEM run against a model run, stage by stage.

Usage::

    python scripts/compare_stages.py DEM_RUN_DIR MODEL_RUN_DIR [--out DIR]

DEM_RUN_DIR is written by ``dem.run_biaxial``, MODEL_RUN_DIR by
``continuum.BiaxialResult.save`` (e.g. ``python -m continuum`` writes
runs/paper).  Pairs the stages (:func:`compare.stage_snapshots`), measures
them with the same estimators on both sides (:func:`compare.dem_stage`,
:func:`compare.model_stages`) and scores them (:func:`compare.score_stages`).
Stage 3 on the DEM side is measured over the band particles only.  Writes
``stages.csv`` (both sides), ``scores.csv``, ``pairing.json`` to ``--out``
(default: DEM_RUN_DIR/compare) and prints the score table.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

import compare
import continuum
import dem


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dem_run", type=Path)
    ap.add_argument("model_run", type=Path)
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args(argv)
    run = dem.load_run(a.dem_run)
    model = continuum.BiaxialResult.load(a.model_run)
    out = a.out or a.dem_run / "compare"
    out.mkdir(parents=True, exist_ok=True)

    ba = compare.analyse_band(run)
    target = compare.model_band_shear(model.band)
    pairs = compare.stage_snapshots(run, ba, target)
    h = run.history
    rows = []
    for stage in (1, 2, 3):
        k = pairs[stage]
        if k is None:
            print(f"stage {stage}: not reached by the DEM run", file=sys.stderr)
            continue
        s = run.snapshot(k)
        region = compare.band_particles(s, ba.band, run.snapshot(ba.band.k0)) if stage == 3 else None
        row = compare.dem_stage(s, stage, stress_ratio=float(h["stress_ratio"][k]), particles=region)
        rows.append({**row, "snapshot": k, "axial_strain": float(-h["eps22"][k])})
    d = pd.DataFrame(rows)
    m = compare.model_stages(model)
    scores = compare.score_stages(d, m)
    pd.concat([d, m], ignore_index=True).to_csv(out / "stages.csv", index=False)
    scores.to_csv(out / "scores.csv", index=False)
    (out / "pairing.json").write_text(json.dumps(
        {"snapshots": {str(k): pairs[k] for k in (1, 2, 3)}, "model_band_shear": target,
         "band_shear": pairs["band_shear"], "band": ba.band.to_dict(),
         "onset": None if ba.onset is None else ba.onset.to_dict()}, indent=2))
    with pd.option_context("display.width", 200, "display.max_rows", 100, "display.precision", 4):
        print(scores)
    print(f"wrote {out}/stages.csv, scores.csv, pairing.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
