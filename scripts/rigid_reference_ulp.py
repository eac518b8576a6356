"""How far one rounding difference grows in the rigid-law reference run.

Runs the configuration of tests/validation/rigid_31a1c5c (200 disks to
0.2 % axial strain) twice from the same packing, the second time with every
disk position moved by one ulp (numpy.nextafter), and prints, per history
column and per snapshot field, the largest difference over the largest
magnitude of the column; then the same for a run whose interparticle
friction is 1 % higher (the smallest change of the contact law the test
must see).  tests/test_dem_rigid_reference.py derives its tolerance from
this.  About 15 s; it is its own small configuration, run as is by
tests/test_scripts.py.

    python scripts/rigid_reference_ulp.py
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import dem  # noqa: E402
from dem_helpers import small_config  # noqa: E402


def _relative(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if not np.any(np.isfinite(a)):
        return float("nan")
    return float(np.nanmax(np.abs(a - b)) / (np.nanmax(np.abs(a)) or 1.0))


def _differences(a, b) -> list[tuple[str, float]]:
    rows = [(f"history {c}", _relative(a.history[c], b.history[c])) for c in a.history.columns]
    sa, sb = a.snapshot(-1), b.snapshot(-1)
    rows += [(f"particles {c}", _relative(sa.particles[c], sb.particles[c]))
             for c in ("x", "y", "theta_p", "vx", "vy", "spin")]
    if len(sa.contacts) == len(sb.contacts):
        rows += [(f"contacts {c}", _relative(sa.contacts[c], sb.contacts[c])) for c in ("fn", "ft")]
    else:
        rows.append(("contacts (count differs)", float("nan")))
    return rows


def main() -> None:
    cfg = small_config(n_particles=200, axial_strain_max=0.002)
    pk = dem.make_packing(cfg, progress=False)
    moved = dataclasses.replace(pk, positions=np.nextafter(pk.positions, np.inf))
    rougher = dataclasses.replace(cfg, mu=cfg.mu * 1.01)
    with tempfile.TemporaryDirectory() as tmp:
        a = dem.run_biaxial(cfg, Path(tmp) / "a", progress=False, packing=pk)
        b = dem.run_biaxial(cfg, Path(tmp) / "b", progress=False, packing=moved)
        c = dem.run_biaxial(rougher, Path(tmp) / "c", progress=False, packing=pk)
        ulp, law = _differences(a, b), _differences(a, c)
    print(f"{'':32s} {'1 ulp':>9s} {'mu +1 %':>9s}")
    for (name, r), (_, f) in zip(ulp, law):
        print(f"{name:32s} {r:9.2e} {f:9.2e}")
    print(f"{'largest':32s} {np.nanmax([r for _, r in ulp]):9.2e} "
          f"{np.nanmax([f for _, f in law if np.isfinite(f)]):9.2e}")


if __name__ == "__main__":
    main()
