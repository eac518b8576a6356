"""How far one rounding difference moves the outputs of the stored small run
tests/validation/like_for_like_ee8565f (its README says what it is).

Two measurements, from which tests/test_outputs_unchanged.py takes its
tolerances:

* the DEM's first output interval (200 disks to −ε22 = 0.5 %, the prefix
  that test reruns) from the stored packing, and again with every disk
  position moved by one ulp (numpy.nextafter);
* the comparison side of the run (the moduli probe, the calibration, the
  model, the comparison: ``compare.run_scenario(..., resume=True)`` on the
  stored DEM run) from the stored snapshots, and again with every
  floating-point array of every snapshot and of the packing moved by one
  ulp.

For each it prints, per file and column, the largest difference over the
column's largest magnitude (tests/output_files.py), then the largest of all.
With ``--full`` it also reruns the whole DEM (57 752 steps)
and says whether it is bit-identical to the stored one on this machine.
About a minute (``--full``: one more); run as is by tests/test_scripts.py (marked slow).

    python scripts/outputs_unchanged_ulp.py [--full]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import compare  # noqa: E402
import dem  # noqa: E402
from output_files import (REF, differences, dem_prefix, nudge_floats, stored_run_copy,  # noqa: E402
                          tolerance_class)


def _print(title: str, rows) -> None:
    """The differences, then the largest of each tolerance class."""
    print(title)
    worst: dict[str, float] = {}
    for r in rows:
        if r.relative is None:
            print(f"  {r.file:32s} {r.key:28s} {r.what}")
        else:
            print(f"  {r.file:32s} {r.key:28s} {r.relative:9.2e}")
            c = tolerance_class(r.file, r.key)
            worst[c] = max(worst.get(c, 0.0), r.relative)
    for c, w in sorted(worst.items()):
        print(f"  {'largest, class ' + c:61s} {w:9.2e}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true",
                    help="also rerun the whole DEM and compare it bit for bit")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", dem.RenamedWarning)   # the stored run's old names
    sc = compare.load_scenario(REF / "scenario.toml")
    assert sc.dem is not None
    pk = dem.load_packing(REF / "dem" / "packing.npz")
    moved = dataclasses.replace(pk, positions=np.nextafter(pk.positions, np.inf))
    with tempfile.TemporaryDirectory() as tmp:
        a = dem_prefix(sc.dem, Path(tmp) / "a", pk)
        b = dem_prefix(sc.dem, Path(tmp) / "b", moved)
        _print("the DEM's first output interval, packing moved by 1 ulp",
               differences(a, b, ("dem",)))
        runs = []
        for name in ("same", "nudged"):
            out = stored_run_copy(Path(tmp) / name)
            if name == "nudged":
                nudge_floats(out / "dem")
            compare.run_scenario(compare.load_scenario(out / "scenario.toml"), out, resume=True,
                                 progress=False, log=lambda *_: None)
            runs.append(out)
        _print("the comparison side, snapshots and packing moved by 1 ulp",
               differences(runs[0], runs[1], ("model", "compare")))
        if args.full:
            full = Path(tmp) / "full"
            dem.run_biaxial(sc.dem, full / "dem", progress=False, packing=pk)
            same = not differences(REF, full, ("dem",))
            print(f"the whole DEM rerun on this machine: {'bit-identical' if same else 'DIFFERS'}"
                  " to the stored one (every history column and snapshot array, renames applied)")


if __name__ == "__main__":
    main()
