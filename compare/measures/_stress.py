"""The DEM's stress at a snapshot's instant: Love–Weber over a region's disks.

A DEM run's ``history.csv`` holds boundary and Love–Weber stresses averaged
over the output interval that *ends* at a snapshot, so against the
snapshot's strain they lag by half an interval.  Everything compare sets
against a snapshot's strain (the path, the stage rows, the peak of q/p)
takes the stress of the snapshot's own contacts instead: :func:`love_weber`.

    σ_αβ = Σ_p Σ_c f_α^{c→p} l_β^{c,p} / Σ_p A_p      (N/m)

p over the region's disks, c over every contact of p (disk–disk and
boundary: platens, walls, membrane), f^{c→p} the force on p at c, l = x_c −
x_p the lever from the centre of p to the contact point, A_p the disk's
power cell (:func:`compare.power_tessellation`): the cell-weighted mean of
the particle stress of the paper's (1.1), the same sum as the strip stress
of :func:`compare.band_profiles` (:func:`compare.measures._contact_sums.contact_sums`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import dem

from ..sources._region import DEFAULT_EXCLUDE, region_mask
from ..sources._samples import q_over_p as _q_over_p
from ._contact_sums import contact_sums
from ._voids import interior_cells, ratio_estimate

__all__ = ["SnapshotStress", "love_weber", "sample_q_over_p", "run_q_over_p"]


@dataclass(frozen=True, eq=False)
class SnapshotStress:
    """Result of :func:`love_weber`.

    sigma, sigma_se : (2, 2) ndarray, N/m
        σ_αβ (α the force component, β the lever's) and its standard error.
    p, p_se : float, N/m
        p = −(σ11 + σ22)/2 (> 0 in compression) and its standard error.
    q_over_p, q_over_p_se : float
        q/p = (σ11 − σ22)/(−σ11 − σ22) (:func:`compare.q_over_p`) and its
        standard error (NaN when p = 0).
    area : float, m²
        Σ A_p, the power cells of the disks summed over.
    n_particles : int
        The disks summed over.
    """

    sigma: np.ndarray
    sigma_se: np.ndarray
    p: float
    p_se: float
    q_over_p: float
    q_over_p_se: float
    area: float
    n_particles: int


def love_weber(snapshot: dem.Snapshot, mask: np.ndarray) -> SnapshotStress:
    """The Love–Weber stress of a region of a DEM snapshot at its instant
    (module text; (1.1) of the paper summed over the region's cells), N/m.

    ``snapshot``: a :class:`dem.Snapshot` (contacts: the force fn n + ft t
    that j exerts on i at (cx, cy), t = (−ny, nx); on j it is the opposite;
    boundary contacts, j < 0, act on i only); ``mask`` (N,) bool over
    ``snapshot.particles``, as from :func:`compare.region_mask`.

    Disks summed over: those of :func:`compare.measures._voids.interior_cells`
    of ``mask``, the cells of :func:`compare.void_fraction` (a bounded cell
    that does not touch the specimen boundary; a disk touching a platen, wall
    or membrane is left out, because its unclipped cell is not its share of
    the specimen).  So a boundary contact enters the sum only in principle:
    the disks that have one are not summed; the default interior region
    (``exclude`` = 2 d) has none anyway.

    Standard errors: the ratio estimator's over the disks (per-disk sums s_p
    = Σ_c f ⊗ l and areas A_p; σ = Σ s_p / Σ A_p; se² = Σ (s_p − σ A_p)² /
    (n(n − 1) Ā²)), carried to p and q/p by the delta method (with the
    covariance of σ11 and σ22).  Neighbouring disks share contacts, so the
    disks are not independent and the standard errors are approximate.

    >>> import numpy as np, pandas as pd, dem
    >>> g = np.arange(5) * 0.01                      # square lattice, R = 0.005 m
    >>> x, y = (a.ravel() for a in np.meshgrid(g, g))
    >>> p = pd.DataFrame({"id": range(25), "x": x, "y": y, "r": 0.005, "theta_p": 0.0,
    ...                   "vx": 0.0, "vy": 0.0, "spin": 0.0})
    >>> i = np.array([k for k in range(25) if k % 5 < 4] + list(range(20)))
    >>> j = np.concatenate([i[:20] + 1, i[20:] + 5])
    >>> n = np.column_stack([x[j] - x[i], y[j] - y[i]]) / 0.01
    >>> c = pd.DataFrame({"i": i, "j": j, "cx": (x[i] + x[j]) / 2, "cy": (y[i] + y[j]) / 2,
    ...                   "nx": n[:, 0], "ny": n[:, 1], "fn": np.where(n[:, 1] > 0, -3.0, -1.0),
    ...                   "ft": 0.0})
    >>> s = love_weber(dem.Snapshot.from_frames(p, c), np.ones(25, bool))
    >>> s.n_particles, np.round(s.sigma, 9).tolist(), round(s.q_over_p, 12)
    (9, [[-100.0, 0.0], [0.0, -300.0]], 0.5)
    """
    cells, use = interior_cells(snapshot, mask)
    sums = contact_sums(snapshot).stress_area[use]          # (n, 2, 2), N·m
    area = cells.area[use]
    sigma, z = ratio_estimate(sums, area)
    z11, z22 = z[:, 0, 0], z[:, 1, 1]
    s11, s22 = float(sigma[0, 0]), float(sigma[1, 1])
    d = -(s11 + s22)
    # delta method: ∂(q/p)/∂σ11 = −2σ22/D², ∂(q/p)/∂σ22 = 2σ11/D², D = −(σ11 + σ22)
    with np.errstate(invalid="ignore", divide="ignore"):
        qp = float(_q_over_p(s11, s22))
        zq = (-2.0 * s22 * z11 + 2.0 * s11 * z22) / (d * d)
    return SnapshotStress(sigma=sigma, sigma_se=np.sqrt(np.sum(z * z, axis=0)),
                          p=0.5 * d, p_se=float(np.sqrt(np.sum((0.5 * (z11 + z22)) ** 2))),
                          q_over_p=qp, q_over_p_se=float(np.sqrt(np.sum(zq * zq))),
                          area=float(np.sum(area)), n_particles=int(area.size))


def sample_q_over_p(sample) -> tuple[float, float]:
    """(q/p, its standard error) of a :class:`compare.Sample`: the model's
    from its stress (standard error 0), a DEM region's from
    :func:`love_weber` of its snapshot at that instant."""
    if sample.source == "model":
        return float(sample.q_over_p), 0.0
    s = love_weber(sample.snapshot, sample.mask)
    return s.q_over_p, s.q_over_p_se


def run_q_over_p(run, exclude: float = DEFAULT_EXCLUDE) -> np.ndarray:
    """q/p at every snapshot of a DEM run (:class:`dem.Run`): :func:`love_weber`
    of the region :func:`compare.region_mask` (``exclude`` mean diameters)
    at each snapshot's instant, (n_snapshots,)."""
    out = np.empty(run.n_snapshots)
    for k in range(run.n_snapshots):  # one value per output state, not per step
        s = run.snapshot(k)
        out[k] = love_weber(s, region_mask(s, None, exclude)).q_over_p
    return out
