"""The kinematic test of the model at two DEM increments: into the peak and in the band.

The model's contact law (2.4), (2.6) with κ = 0 assumes affine contact
motion; :func:`compare.contact_kinematics` measures the DEM's against it
over one output increment.  :func:`kinematic_tests` takes two increments:
the one into the DEM's peak of q/p over the interior, and one in the band
(the band particles, the increment after stage 3 or, without it, the last
one); each with the directions in which the model, at the region's
best-fit strain at the end of the increment (the path's), has no contact.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import continuum
import dem

from ..measures._kinematics import KINEMATICS_COLUMNS, contact_kinematics
from ..sources._samples import Sample, model_sample
from ..sources._snapshot_cache import CachedRun
from ._pairing import band_particles

if TYPE_CHECKING:
    from ..measures._band import ShearBand

__all__ = ["KinematicTest", "KinematicTests", "kinematic_tests", "no_contact_sectors"]

#: directions of the model sample whose empty sectors are found
_MODEL_GRID = 720


def no_contact_sectors(sample: Sample, grid: int) -> list[tuple[float, float]]:
    """Axial direction intervals (deg, [0, 180)) in which a model sample on a
    ``grid``-direction grid has no contact: runs of grid nodes absent from
    the sample (θ and θ + 180° carry the same contact).

    >>> class S: theta = np.radians(np.arange(0.5, 360, 1.0))[[0, 1, 2, 180, 181, 182]]
    >>> no_contact_sectors(S, 360)
    [(3.0, 180.0)]
    """
    h = 360.0 / grid
    present = np.zeros(grid, dtype=bool)
    present[np.round(np.degrees(sample.theta) / h - 0.5).astype(int) % grid] = True
    half = ~(present[: grid // 2] & present[grid // 2:])
    edges = np.flatnonzero(np.diff(np.concatenate([[0], half.astype(int), [0]])))
    return [(float(lo * h), float(hi * h)) for lo, hi in zip(edges[::2], edges[1::2])]


@dataclass(frozen=True, eq=False)
class KinematicTest:
    """One increment of the kinematic test.

    label : str
        What was measured ("DEM peak: snapshots 3 → 4, interior", …).
    k0, k1 : int or None
        The DEM snapshots of the increment (None when it was not measured).
    why : str or None
        Why it was not measured (None when it was).
    affinity_n, affinity_t, affinity_n_se, affinity_t_se : float
        :class:`compare.ContactKinematics`'s slopes (measured on affine).
    n_persisting, n_lost, n_gained : int
        Its contact counts.
    model_no_contact_deg : list of (lo, hi)
        Axial direction intervals (deg) without a model contact.
    table : DataFrame
        Its per-direction table (:data:`compare.KINEMATICS_COLUMNS`).
    """

    label: str
    k0: int | None = None
    k1: int | None = None
    why: str | None = None
    affinity_n: float = math.nan
    affinity_t: float = math.nan
    affinity_n_se: float = math.nan
    affinity_t_se: float = math.nan
    n_persisting: int = 0
    n_lost: int = 0
    n_gained: int = 0
    model_no_contact_deg: list = field(default_factory=list)
    table: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=KINEMATICS_COLUMNS))

    def to_dict(self) -> dict:
        """Everything but the table (JSON)."""
        return {k: getattr(self, k) for k in ("label", "k0", "k1", "why", "affinity_n",
                                               "affinity_t", "affinity_n_se", "affinity_t_se",
                                               "n_persisting", "n_lost", "n_gained")} | {
            "model_no_contact_deg": [list(s) for s in self.model_no_contact_deg]}

    @classmethod
    def from_dict(cls, d: dict, table: pd.DataFrame | None = None) -> "KinematicTest":
        nan = {k: math.nan for k in ("affinity_n", "affinity_t", "affinity_n_se", "affinity_t_se")
               if d.get(k) is None}
        given = {} if table is None else {"table": table}    # else the field's default
        return cls(**{**d, **nan, "model_no_contact_deg": [tuple(s) for s in
                                                           d.get("model_no_contact_deg", [])]},
                   **given)


@dataclass(frozen=True, eq=False)
class KinematicTests:
    """The increments of :func:`kinematic_tests`, in order (into the DEM's
    peak, then in the band); ``why`` when there are none (e.g. fewer than
    two snapshots)."""

    tests: tuple = ()
    why: str | None = None

    def save(self, out: Path) -> None:
        """``kinematics.json`` (the tests without their tables) and
        ``kinematics.csv`` (the tables, with column ``test``: the index)."""
        (out / "kinematics.json").write_text(dem.strict_json(
            {"why": self.why, "tests": [t.to_dict() for t in self.tests]}, indent=2))
        tables = [t.table.assign(test=i) for i, t in enumerate(self.tests) if len(t.table)]
        cols = ["test", *KINEMATICS_COLUMNS]
        (pd.concat(tables, ignore_index=True)[cols] if tables else pd.DataFrame(columns=cols)
         ).to_csv(out / "kinematics.csv", index=False)

    @classmethod
    def load(cls, out: Path) -> "KinematicTests":
        d = json.loads((out / "kinematics.json").read_text())
        t = pd.read_csv(out / "kinematics.csv")
        tests = tuple(KinematicTest.from_dict(x, t[t["test"] == i].drop(columns="test")
                                              .reset_index(drop=True))
                      for i, x in enumerate(d["tests"]))
        return cls(tests=tests, why=d.get("why"))


def _measured(label, s0, s1, k0, k1, sectors, particles=None) -> KinematicTest:
    try:
        kin = contact_kinematics(s0, s1, particles=particles)
    except ValueError as err:
        return KinematicTest(label=label, k0=k0, k1=k1, why=str(err))
    return KinematicTest(label=label, k0=k0, k1=k1, affinity_n=float(kin.affinity_n),
                         affinity_t=float(kin.affinity_t), affinity_n_se=float(kin.affinity_n_se),
                         affinity_t_se=float(kin.affinity_t_se),
                         n_persisting=int(kin.n_persisting), n_lost=int(kin.n_lost),
                         n_gained=int(kin.n_gained), model_no_contact_deg=sectors,
                         table=kin.table.reset_index(drop=True))


def kinematic_tests(run: dem.Run | CachedRun, model: continuum.BiaxialResult, path: pd.DataFrame, peak: int,
                    band: ShearBand | None, stage3: int | None) -> KinematicTests:
    """The two increments of the module text: ``run`` a :class:`dem.Run`,
    ``model`` a :class:`continuum.BiaxialResult`, ``path`` the path table
    (the region's strain at each snapshot), ``peak`` the DEM's peak
    snapshot, ``band`` the band analysis's :class:`compare.ShearBand` (None
    without one), ``stage3`` the DEM snapshot of stage 3 (None if not reached)."""
    n = run.n_snapshots
    if n < 2:
        return KinematicTests(why="the run has fewer than two snapshots")

    def sectors(k):
        r = path[path["snapshot"] == k] if len(path) else path
        if not len(r):
            return []
        e = np.array([[r["eps11"].iloc[0], r["eps12"].iloc[0]],
                      [r["eps12"].iloc[0], r["eps22"].iloc[0]]])
        return no_contact_sectors(model_sample(model.params, e, grid=_MODEL_GRID), _MODEL_GRID)

    k0, k1 = (peak - 1, peak) if peak > 0 else (0, 1)
    tests = [_measured(f"DEM peak: snapshots {k0} → {k1}, interior", run.snapshot(k0),
                       run.snapshot(k1), k0, k1, sectors(k1))]
    if band is None:
        tests.append(KinematicTest(label="band", why="no DEM band analysis"))
    else:
        kb = min(stage3 if stage3 is not None else n - 2, n - 2)
        s0 = run.snapshot(kb)
        inside = band_particles(s0, band, run.snapshot(band.k0))
        tests.append(_measured(f"band: snapshots {kb} → {kb + 1}, band particles", s0,
                               run.snapshot(kb + 1), kb, kb + 1, sectors(kb + 1), inside))
    return KinematicTests(tests=tuple(tests))
