"""A direct test of the model's kinematic assumption on DEM data.

The paper's cluster model lets every contact follow the local continuum
strain: centres move with the displacement gradient and the particle spin
equals the continuum spin (plus the curvature term of (2.6), zero for a
homogeneous increment), so the relative displacement of the contact points
of a contact with unit normal n, tangent t = (−n2, n1) and branch length ℓ
is, over an increment with the best-fit displacement gradient H and its
symmetric part E (eqs (2.4), (2.6) with 2R → ℓ),

    Δu_n = ℓ n·E n,    Δu_t = ℓ t·E n.

:func:`contact_kinematics` measures the relative displacement of the contact
points of the DEM's persisting contacts (translations and the rotations of
both disks) and sets it against that prediction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

import dem

from ..sources._region import DEFAULT_EXCLUDE, ids_to_index, region_mask
from ._strain import _aligned, homogeneous_strain

__all__ = ["ContactKinematics", "contact_kinematics", "KINEMATICS_COLUMNS"]

#: columns of :attr:`ContactKinematics.table`
KINEMATICS_COLUMNS = ("theta", "n_persisting", "du_n", "du_n_affine", "du_t", "du_t_affine",
                      "lost", "gained")


@dataclass(frozen=True, eq=False)
class ContactKinematics:
    """Result of :func:`contact_kinematics`.

    table : DataFrame, one row per direction bin over [0, π) (a contact and
        its reverse are one contact: Δu_n and Δu_t do not change when i and
        j swap): ``theta`` bin centre (rad from x1), ``n_persisting``
        contacts present in both snapshots, the mean measured and affine
        Δu_n, Δu_t (m; Δu_n > 0 opening, the paper's sign), ``lost`` contacts
        of the first snapshot absent from the second (by their first
        direction) and ``gained`` the reverse (by their second direction).
    affinity_n, affinity_t : float
        Least-squares slope through the origin of measured on affine over
        all persisting contacts, Σ m a / Σ a²: 1 = affine, 0 = no relative
        motion at the contacts; NaN without an affine prediction (no strain).
    affinity_n_se, affinity_t_se : float
        Their standard errors, √(Σ(m − s a)² / (n − 1)) / √(Σ a²), the
        least-squares rule for n independent contacts; neighbouring contacts
        share a disk, so the true spread may be somewhat larger.
    strain : (2, 2) ndarray
        The increment's best-fit displacement gradient H of the region's
        disks (:func:`compare.homogeneous_strain`); E = ½(H + Hᵀ).
    n_persisting, n_lost, n_gained : int
        Totals over the bins.
    """

    table: pd.DataFrame
    affinity_n: float
    affinity_t: float
    affinity_n_se: float
    affinity_t_se: float
    strain: np.ndarray = field(repr=False)
    n_persisting: int
    n_lost: int
    n_gained: int


def _pairs(snapshot, mask):
    """Disk–disk contacts of a snapshot with both disks in ``mask``: (key,
    row index of i, row index of j) with i, j ordered so that key = i·M + j
    is the same for (i, j) and (j, i)."""
    P, C = snapshot.particles, snapshot.contacts
    C = C[C["kind"].to_numpy() == "particle"]
    ids = P["id"].to_numpy()
    ii = ids_to_index(ids, C["i"].to_numpy(), "contacts.i")
    jj = ids_to_index(ids, C["j"].to_numpy(), "contacts.j")
    keep = mask[ii] & mask[jj]
    ii, jj = ii[keep], jj[keep]
    lo, hi = np.minimum(ii, jj), np.maximum(ii, jj)
    return lo * len(P) + hi, lo, hi


def _axial_bins(x0, xi, xj, bins):
    d = x0[xj] - x0[xi]
    th = np.mod(np.arctan2(d[:, 1], d[:, 0]), np.pi)
    return np.minimum((th / (np.pi / bins)).astype(np.int64), bins - 1)


def contact_kinematics(s0: dem.Snapshot, s1: dem.Snapshot, *, exclude: float = DEFAULT_EXCLUDE,
                       bins: int = 18, particles: ArrayLike | None = None) -> ContactKinematics:
    """The relative motion at the DEM's contacts over the increment from
    snapshot ``s0`` to ``s1`` against the affine prediction of the model's
    kinematic assumption (module docstring).

    Region: the disks of :func:`compare.region_mask` of ``s0`` (``particles``,
    boundary layer ``exclude`` in mean diameters); its best-fit displacement
    gradient H of the increment (:func:`compare.homogeneous_strain`).  For
    every disk–disk contact of the region present in both snapshots (the
    same pair of particle ids; normal n = (x_j − x_i)/|x_j − x_i| and branch
    length ℓ = |x_j − x_i| of ``s0``), the measured relative displacement
    of the contact points, Δu = (Δx_j − r_j Δφ_j t) − (Δx_i + r_i Δφ_i t)
    (small rotations Δφ, the disks' accumulated angles), projected on n and
    t, against Δu_n = ℓ n·E n, Δu_t = ℓ t·E n.  Lost and gained contacts
    count every disk–disk contact in the contact table (compressive or not
    at that instant).  ``bins`` direction bins over [0, π).
    """
    if int(bins) != bins or bins < 1:
        raise ValueError(f"bins = {bins!r}; expected a positive integer")
    bins = int(bins)
    mask0 = region_mask(s0, particles, exclude)
    if np.count_nonzero(mask0) < 3:
        raise ValueError("the region has fewer than 3 particles (check particles= and exclude=)")
    x0, x1, a0, a1 = _aligned(s0, s1)
    H = homogeneous_strain(x0[mask0], x1[mask0])
    E = 0.5 * (H + H.T)
    # s1's rows in s0's order: the contact tables of both refer to rows of s0
    rows1 = ids_to_index(s1.particles["id"].to_numpy(), s0.particles["id"].to_numpy(),
                         "the first snapshot")
    mask1 = np.zeros(len(s1.particles), dtype=bool)
    mask1[rows1[mask0]] = True
    k0, i0, j0 = _pairs(s0, mask0)
    k1, i1, j1 = _pairs(s1, mask1)
    to0 = np.empty(len(s1.particles), dtype=np.int64)
    to0[rows1] = np.arange(rows1.size)
    i1, j1 = np.minimum(to0[i1], to0[j1]), np.maximum(to0[i1], to0[j1])
    k1 = i1 * len(s0.particles) + j1
    k0, first = np.unique(k0, return_index=True)
    i0, j0 = i0[first], j0[first]
    k1, first = np.unique(k1, return_index=True)
    i1, j1 = i1[first], j1[first]
    both = np.isin(k0, k1)
    pi, pj = i0[both], j0[both]
    branch = x0[pj] - x0[pi]
    ell = np.linalg.norm(branch, axis=1)
    n = branch / ell[:, None]
    t = np.column_stack([-n[:, 1], n[:, 0]])
    r = s0.particles["r"].to_numpy(dtype=float)
    dx = x1 - x0
    dphi = a1 - a0
    du = dx[pj] - dx[pi] - (r[pj] * dphi[pj] + r[pi] * dphi[pi])[:, None] * t
    du_n, du_t = np.sum(du * n, axis=1), np.sum(du * t, axis=1)
    aff_n = ell * np.einsum("ka,ab,kb->k", n, E, n)
    aff_t = ell * np.einsum("ka,ab,kb->k", t, E, n)

    def slope(m, a):
        """(slope, its SE); NaN when the affine prediction is rounding noise
        (|a| ~ 1e-12 ℓ: no strain)."""
        den = float(np.sum(a * a))
        floor = a.size * (1e-12 * float(np.mean(ell))) ** 2 if a.size else 0.0
        if not den > floor:
            return float("nan"), float("nan")
        s = float(np.sum(m * a) / den)
        se = (math.sqrt(float(np.sum((m - s * a) ** 2)) / (a.size - 1) / den)
              if a.size > 1 else float("nan"))
        return s, se

    b = _axial_bins(x0, pi, pj, bins)
    cnt = np.bincount(b, minlength=bins)

    def bin_mean(v):
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(cnt > 0, np.bincount(b, weights=v, minlength=bins) / cnt, np.nan)

    lost = np.bincount(_axial_bins(x0, i0[~both], j0[~both], bins), minlength=bins)
    new = ~np.isin(k1, k0)
    gained = np.bincount(_axial_bins(x1, i1[new], j1[new], bins), minlength=bins)
    table = pd.DataFrame({"theta": (np.arange(bins) + 0.5) * np.pi / bins, "n_persisting": cnt,
                          "du_n": bin_mean(du_n), "du_n_affine": bin_mean(aff_n),
                          "du_t": bin_mean(du_t), "du_t_affine": bin_mean(aff_t),
                          "lost": lost, "gained": gained}, columns=list(KINEMATICS_COLUMNS))
    H = np.array(H)
    H.flags.writeable = False
    (s_n, se_n), (s_t, se_t) = slope(du_n, aff_n), slope(du_t, aff_t)
    return ContactKinematics(table=table, affinity_n=s_n, affinity_t=s_t, affinity_n_se=se_n,
                             affinity_t_se=se_t, strain=H,
                             n_persisting=int(both.sum()), n_lost=int((~both).sum()),
                             n_gained=int(new.sum()))
