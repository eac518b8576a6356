"""Which DEM snapshots stand for the model's stages (docs/compare.md, "Stage pairing").

* stage 1, the start of the biaxial stage: the first snapshot;
* stage 2, the model's bifurcation: the DEM's onset of localisation, the
  first snapshot of the onset window of :func:`compare.analyse_band`;
* stage 3, the model's band centre at the end of its band stage: the first
  DEM snapshot at which the band particles' mean shear strain, accumulated
  since the onset, reaches the model's band-centre shear accumulated since
  the bifurcation.  Both as the tensor shear γ = √(((ε11 − ε22)/2)² + ε12²)
  (:func:`compare.shear_strain`, the DEM's from the Falk & Langer fit; the
  model's of the symmetric part of its band-centre strain increment since
  the bifurcation, which holds the band's shear du_t/dy = Γ (an engineering
  shear, docs/band-method.md OPEN 4) and its dilation du_n/dy = δ:
  γ = ½√(Γ² + δ²), Γ/2 only without dilation).  Measuring from the start instead would
  pair by the homogeneous strain: the model bifurcates at |ε| ≈ 0.27, the
  DEM localises at a few percent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, TYPE_CHECKING

import numpy as np
import pandas as pd

import dem

from ..measures._strain import shear_strain, snapshot_strain

if TYPE_CHECKING:
    from ..measures._band import BandAnalysis, ShearBand
    from ..sources import CachedRun

__all__ = ["Pairing", "band_particles", "model_band_shear", "stage_snapshots"]


def _nan(x) -> float:
    """None (how strict JSON writes a NaN) → NaN."""
    return math.nan if x is None else float(x)


@dataclass(frozen=True)
class Pairing:
    """Which DEM snapshots stand for the model's stages (module text).

    snapshots : dict
        {stage 1, 2, 3: DEM snapshot index or None (not reached)}.
    model_band_shear : float
        The model's band-centre γ since its bifurcation (:func:`model_band_shear`).
    band_shear : tuple of (snapshot, γ̄)
        The band particles' mean γ since the onset at each snapshot scanned
        for stage 3.
    unreached : tuple of int
        The stages the DEM does not reach.
    peak_snapshot : int
        The DEM's peak of q/p at the snapshot instants (the interior
        Love–Weber q/p of :func:`compare.love_weber`; the band analysis's ``band.k0``).
    """

    snapshots: dict
    model_band_shear: float
    band_shear: tuple
    unreached: tuple
    peak_snapshot: int

    def to_dict(self) -> dict:
        """pairing.json's content (stage keys as text)."""
        return {"snapshots": {str(k): self.snapshots[k] for k in (1, 2, 3)},
                "model_band_shear": self.model_band_shear,
                "band_shear": [[int(k), g] for k, g in self.band_shear],
                "unreached": list(self.unreached), "peak_snapshot": self.peak_snapshot}

    @classmethod
    def from_dict(cls, d: dict) -> "Pairing":
        """Inverse of :meth:`to_dict` (of its strict-JSON text: null → NaN)."""
        raw = d.get("snapshots", {})
        snaps = {k: (None if raw.get(str(k)) is None else int(raw[str(k)])) for k in (1, 2, 3)}
        return cls(snapshots=snaps, model_band_shear=_nan(d.get("model_band_shear")),
                   band_shear=tuple((int(k), _nan(g)) for k, g in d.get("band_shear", [])),
                   unreached=tuple(int(k) for k in d.get("unreached", [])),
                   peak_snapshot=int(d.get("peak_snapshot", 0)))


def band_particles(snapshot: dem.Snapshot, band: ShearBand, reference: dem.Snapshot) -> np.ndarray:
    """Boolean mask over ``snapshot.particles``: the particles that were
    inside the band in ``reference`` (the snapshot the band was scanned in,
    ``band.k0`` of :class:`compare.ShearBand`): |x·n(β) − ξ0| ≤ D/2 with
    n(β) = (−sin β, cos β) and D the band's strain FWHM (at least 1 d).
    Particles absent from ``reference`` are outside."""
    p, ref = snapshot.particles, reference.particles.set_index("id")
    d = 2.0 * float(np.mean(ref["r"].to_numpy()))
    beta = np.radians(band.beta_deg)
    xi = ref["x"].to_numpy() * -np.sin(beta) + ref["y"].to_numpy() * np.cos(beta)
    width = max(band.thickness_d, 1.0) if np.isfinite(band.thickness_d) else 1.0
    inside = np.abs(xi - band.xi0) <= 0.5 * width * d
    inside_ids = ref.index.to_numpy()[inside]
    return np.isin(p["id"].to_numpy(), inside_ids)


def model_band_shear(band: pd.DataFrame) -> float:
    """The model's band-centre γ since the bifurcation at the end of its band
    stage: :func:`compare.shear_strain` of the symmetric part of the change
    of the centre strain (``eps11``, ``eps22``, ``eps12``, ``eps21`` of
    continuum's band table) from its first row (the bifurcation) to its
    last — the same tensor measure as the DEM's.  With a band shear
    Γ = du_t/dy and dilation δ = du_n/dy this is ½√(Γ² + δ²); a table
    without strain columns gives Γ/2 of the last ``shear`` (simple shear).
    0 when the table is empty."""
    if not len(band):
        return 0.0
    cols = ("eps11", "eps22", "eps12", "eps21")
    if not all(c in band for c in cols):
        return 0.5 * float(band["shear"].iloc[-1])
    e11, e22, e12, e21 = (float(band[c].iloc[-1]) - float(band[c].iloc[0]) for c in cols)
    e = 0.5 * (e12 + e21)
    return float(shear_strain(np.array([[e11, e], [e, e22]])))


def stage_snapshots(run: dem.Run | CachedRun, band_analysis: BandAnalysis, target_shear: float) -> dict:
    """Snapshot index of each stage (None when the DEM does not reach it).

    ``band_analysis`` from :func:`compare.analyse_band`; ``target_shear``
    the model's γ (:func:`model_band_shear`).  Returns
    ``{1: 0, 2: k or None, 3: k or None, "band_shear": [(k, γ̄), ...]}``, the
    last entry the band particles' mean γ since the onset at each snapshot
    scanned for stage 3 (m/m).
    """
    out: dict[int | str, Any] = {1: 0, 2: None, 3: None, "band_shear": []}
    onset = band_analysis.onset
    if onset is None:
        return out
    out[2] = int(onset.k0)
    s0 = run.snapshot(out[2])
    inside = band_particles(s0, band_analysis.band, run.snapshot(band_analysis.band.k0))
    for k in range(out[2], run.n_snapshots):
        ls, _ = snapshot_strain(s0, run.snapshot(k))
        g = float(np.mean(ls.gamma[inside]))
        out["band_shear"].append((k, g))
        if g >= target_shear:
            out[3] = k
            break
    return out
