"""Disk rotations against the continuum rotation, on the disks and across the band.

Between two DEM snapshots (the onset of localisation and stage 3 in the
report), each disk has its rotation θ_p (the change of its accumulated
angle, rad, counter-clockwise) and the continuum rotation
ω = ½(F21 − F12) of the Falk & Langer fit of its neighbourhood
(:func:`compare.snapshot_strain`); θ_p − ω is the Cosserat signal.
:func:`rotation_profile` gives it per disk and as strip means across the
band (:func:`compare.band_strips`: strips of :data:`ROTATION_STRIP` mean
diameters over ξ = ±:data:`ROTATION_SPAN` d, ξ from the disk positions in
the snapshot the band was scanned in, interior disks only, standard errors
over :data:`compare.SEGMENT_LENGTH` d segments along the band).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import dem

from ..sources._region import DEFAULT_EXCLUDE, ids_to_index, region_mask
from ._strain import LocalStrain, snapshot_strain
from ._strips import SEGMENT_LENGTH, band_strips

if TYPE_CHECKING:
    from ._band import ShearBand

__all__ = ["ROTATION_STRIP", "ROTATION_SPAN", "ROTATION_MIN_DISKS", "ROTATION_FIELDS",
           "RotationProfile", "rotation_profile"]

#: mean diameters: strip width of the rotation profile
ROTATION_STRIP = 2.0
#: mean diameters: the profile spans ξ − ξ0 = ±this
ROTATION_SPAN = 15.0
#: disks of a strip below which its means are NaN
ROTATION_MIN_DISKS = 5
#: the strip fields: mean |θ_p − ω|, mean θ_p and mean ω (rad)
ROTATION_FIELDS = ("theta_rel_abs", "theta_p", "omega")


@dataclass(frozen=True, eq=False)
class RotationProfile:
    """:func:`rotation_profile`'s result.

    k0, k1 : int
        The DEM snapshots of the interval.
    strip_d, min_disks, segment_d : float, int, float
        The strips' width (mean diameters), the disks below which a strip's
        means are NaN, the segments' length along the band (mean diameters).
    disks : DataFrame
        One row per disk of snapshot k0: ``id``, ``theta_p``, ``omega``,
        ``theta_rel`` = θ_p − ω (rad; NaN where the fit is undefined).
    strips : DataFrame
        ``xi_d`` (strip centre, mean diameters from the band centre), each of
        :data:`ROTATION_FIELDS` and its ``_se``, ``n_particles``; empty
        without a band.
    """

    k0: int
    k1: int
    disks: pd.DataFrame
    strips: pd.DataFrame
    strip_d: float = ROTATION_STRIP
    min_disks: int = ROTATION_MIN_DISKS
    segment_d: float = SEGMENT_LENGTH

    def save(self, out: Path) -> None:
        """``rotation.json`` (k0, k1 and the strip rule), ``rotation_disks.csv`` and
        ``rotation_strips.csv``."""
        (out / "rotation.json").write_text(dem.strict_json(
            {"k0": self.k0, "k1": self.k1, "strip_d": self.strip_d, "min_disks": self.min_disks,
             "segment_d": self.segment_d}))
        self.disks.to_csv(out / "rotation_disks.csv", index=False)
        self.strips.to_csv(out / "rotation_strips.csv", index=False)

    @classmethod
    def load(cls, out: Path) -> "RotationProfile | None":
        """What :meth:`save` wrote, or None without ``rotation.json``."""
        if not (out / "rotation.json").is_file():
            return None
        d = json.loads((out / "rotation.json").read_text())
        return cls(int(d["k0"]), int(d["k1"]), pd.read_csv(out / "rotation_disks.csv"),
                   pd.read_csv(out / "rotation_strips.csv"), float(d["strip_d"]),
                   int(d["min_disks"]), float(d["segment_d"]))

    @staticmethod
    def remove(out: Path) -> None:
        """Remove the files of an earlier :meth:`save` (none to draw now)."""
        for name in ("rotation.json", "rotation_disks.csv", "rotation_strips.csv"):
            (out / name).unlink(missing_ok=True)


def rotation_profile(s0: dem.Snapshot, s1: dem.Snapshot, d: float, band: ShearBand | None = None,
                     reference: dem.Snapshot | None = None, k0: int = 0, k1: int = 1,
                     exclude: float = DEFAULT_EXCLUDE,
                     fit: tuple[LocalStrain, np.ndarray] | None = None) -> RotationProfile:
    """Rotations from DEM snapshot ``s0`` to ``s1`` (module text); ``d`` the
    mean diameter (m); ``band`` (:class:`compare.ShearBand`) and
    ``reference`` (its snapshot ``band.k0``) give the strips (none without
    them); ``k0``, ``k1`` label the interval; ``exclude`` the boundary layer
    left out of the strips (mean diameters, :func:`compare.region_mask`);
    ``fit``: :func:`compare.snapshot_strain` ``(s0, s1, d)`` when the caller
    has it already, else computed here."""
    ls, rel = snapshot_strain(s0, s1, d) if fit is None else fit
    if rel.shape != (len(s0.particles),):
        raise ValueError(f"fit of {rel.size} disks; snapshot {k0} has {len(s0.particles)}")
    ids = s0.particles["id"].to_numpy()
    rows1 = ids_to_index(s1.particles["id"].to_numpy(), ids, "snapshot k1")
    theta = s1.particles["theta_p"].to_numpy(dtype=float)[rows1] - s0.particles["theta_p"].to_numpy(
        dtype=float)
    disks = pd.DataFrame({"id": ids, "theta_p": theta, "omega": ls.omega, "theta_rel": rel})
    cols = ["xi_d"] + [c for f in ROTATION_FIELDS for c in (f, f + "_se")] + ["n_particles"]
    if band is None or reference is None or not math.isfinite(band.beta_deg):
        return RotationProfile(int(k0), int(k1), disks, pd.DataFrame(columns=cols))
    ref = reference.particles
    present = np.isin(ids, ref["id"].to_numpy())
    rows = ids_to_index(ref["id"].to_numpy(), ids[present], "snapshot band.k0")
    beta = math.radians(band.beta_deg)
    xr = ref[["x", "y"]].to_numpy(dtype=float)[rows]
    xi = (xr @ np.array([-math.sin(beta), math.cos(beta)]) - band.xi0) / d
    zeta = xr @ np.array([math.cos(beta), math.sin(beta)]) / d
    inner = region_mask(s0, exclude=exclude)[present]
    xi = np.where(inner & np.isfinite(rel[present]), xi, np.nan)  # a disk's fields together
    seg = np.floor((zeta - np.min(zeta)) / SEGMENT_LENGTH).astype(np.int64)
    values = np.column_stack([np.abs(rel[present]), theta[present], ls.omega[present]])
    n_bins = int(round(2 * ROTATION_SPAN / ROTATION_STRIP))
    s = band_strips(xi, values, origin=-ROTATION_SPAN, bin_width=ROTATION_STRIP, n_bins=n_bins,
                    segment=seg, n_segments=int(seg.max()) + 1 if seg.size else 1,
                    min_count=ROTATION_MIN_DISKS)
    out = {"xi_d": s.centre}
    for c, f in enumerate(ROTATION_FIELDS):
        out[f], out[f + "_se"] = s.value[:, c], s.value_se[:, c]
    out["n_particles"] = s.count
    return RotationProfile(int(k0), int(k1), disks, pd.DataFrame(out)[cols])
