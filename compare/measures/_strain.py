"""Local strain of a disk packing between two configurations, and the disk
rotation relative to the local continuum rotation (the Cosserat signal).

Reference: Falk & Langer (1998), Phys. Rev. E 57, 7192: for disk i and its
neighbours j (within a radius, in the reference configuration), with
r⁰_ij = x⁰_j − x⁰_i and r_ij = x_j − x_i,

.. math::

    X = Σ_j r_ij r⁰_ijᵀ,\\quad Y = Σ_j r⁰_ij r⁰_ijᵀ,\\quad F = X Y⁻¹,\\quad
    D²_min = Σ_j |r_ij − F r⁰_ij|²,

the best-fit (least-squares) deformation gradient F and its residual.  From F
the small-strain tensor ε = ½(F + Fᵀ) − I, the deviatoric (maximum) shear
strain γ = √(((ε₁₁ − ε₂₂)/2)² + ε₁₂²) and the continuum rotation
ω = ½(F₂₁ − F₁₂) (rad, counter-clockwise > 0; the small-rotation part of F).
Definitions: docs/measures.md, "Local strain".  Incremental fields
(Δε_axial ≈ 0.25–1 %) show the onset of localisation; accumulated fields
show the band.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

import dem

from ..sources._region import ids_to_index

__all__ = ["NEIGHBOUR_RADIUS", "LocalStrain", "local_strain", "shear_strain",
           "relative_rotation", "snapshot_strain", "homogeneous_strain", "region_strain"]

#: neighbourhood of the best fit: centres within this many mean diameters of
#: disk i in the reference configuration (the first shell: 6 neighbours in a
#: hexagonal lattice, 4–7 (5–95 %) in the default N = 4000 DEM packing)
NEIGHBOUR_RADIUS = 1.5

#: a neighbourhood counts only if |det Y| exceeds this times d⁴ (Y is the
#: second moment of the neighbour vectors, m²; rejects collinear neighbours)
_DET_TOL = 1e-12


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class LocalStrain:
    """Best-fit local deformation of N disks (rows in the order of the input).

    Rows of disks with fewer than 2 neighbours or a singular Y are nan.

    F : (N, 2, 2) ndarray
        Best-fit deformation gradient X Y⁻¹ (dimensionless).
    strain : (N, 2, 2) ndarray
        Small-strain tensor ε = ½(F + Fᵀ) − I (tension > 0).
    gamma : (N,) ndarray
        Deviatoric shear strain √(((ε₁₁ − ε₂₂)/2)² + ε₁₂²), see
        :func:`shear_strain`.
    omega : (N,) ndarray
        Continuum rotation ½(F₂₁ − F₁₂), rad, counter-clockwise > 0.
    d2min : (N,) ndarray
        Falk & Langer's D²_min = Σ_j |r_ij − F r⁰_ij|², m² — the sum over the
        neighbours, *not* divided by their number (divide by
        ``n_neighbours`` for the mean squared non-affine displacement).
    n_neighbours : (N,) int ndarray
        Neighbours of each disk within ``radius`` d in the reference
        configuration.
    """

    F: np.ndarray = field(repr=False)
    strain: np.ndarray = field(repr=False)
    gamma: np.ndarray = field(repr=False)
    omega: np.ndarray = field(repr=False)
    d2min: np.ndarray = field(repr=False)
    n_neighbours: np.ndarray = field(repr=False)

    @property
    def volumetric(self) -> np.ndarray:
        """ε₁₁ + ε₂₂ (N,), dilation > 0."""
        return self.strain[:, 0, 0] + self.strain[:, 1, 1]


def shear_strain(strain: ArrayLike) -> np.ndarray:
    """Deviatoric (maximum) shear strain γ = √(((ε₁₁ − ε₂₂)/2)² + ε₁₂²) of
    small-strain tensors ``strain`` (..., 2, 2) (symmetric; ε₁₂ is read).
    The same measure for DEM and model strains.

    >>> float(shear_strain(np.array([[0.01, 0.0], [0.0, -0.01]])))
    0.01
    """
    e = np.asarray(strain, dtype=float)
    if e.shape[-2:] != (2, 2):
        raise ValueError(f"strain.shape = {e.shape}; expected (..., 2, 2)")
    return np.sqrt((0.5 * (e[..., 0, 0] - e[..., 1, 1])) ** 2 + e[..., 0, 1] ** 2)


def _pair_sum(i: np.ndarray, j: np.ndarray, w: np.ndarray, n: int) -> np.ndarray:
    """Σ over the pairs of each disk of w (P, ...) → (n, ...): every pair
    counts for both of its disks (same value for both)."""
    idx = np.concatenate([i, j])
    flat = w.reshape(w.shape[0], -1)
    out = np.empty((n, flat.shape[1]))
    for c in range(flat.shape[1]):  # over tensor components, not particles
        out[:, c] = np.bincount(idx, weights=np.concatenate([flat[:, c], flat[:, c]]), minlength=n)
    return out.reshape((n,) + w.shape[1:])


def local_strain(x0: np.ndarray, x1: np.ndarray, d: float, radius: float = NEIGHBOUR_RADIUS) -> LocalStrain:
    """Best-fit incremental strain of each disk from positions ``x0`` to ``x1``.

    ``x0``, ``x1`` ((N, 2) ndarray, m): the same disks in the same row order
    in the reference and the current configuration; ``d`` (m): the mean
    particle diameter; ``radius`` (mean diameters): neighbours are the disks
    whose centre is within ``radius`` · d of disk i in ``x0`` (found with
    scipy.spatial.cKDTree; every pair counts for both disks, and r → −r
    leaves r r⁰ᵀ unchanged).  Falk & Langer (1998); see :class:`LocalStrain`.

    An affine map is recovered exactly (to rounding):

    >>> g = np.arange(6.0)
    >>> x0 = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    >>> F = np.array([[1.02, 0.01], [0.0, 0.97]])
    >>> s = local_strain(x0, x0 @ F.T, 1.0)
    >>> np.allclose(s.F, F), np.allclose(s.gamma, np.hypot(0.025, 0.005)), bool(np.all(s.d2min < 1e-25))
    (True, True, True)
    >>> round(float(s.omega[0]), 12), int(s.n_neighbours[0]), int(s.n_neighbours[7])
    (-0.005, 3, 8)
    """
    x0 = np.asarray(x0, dtype=float)
    x1 = np.asarray(x1, dtype=float)
    if x0.ndim != 2 or x0.shape[1] != 2:
        raise ValueError(f"x0.shape = {x0.shape}; expected (N, 2)")
    if x1.shape != x0.shape:
        raise ValueError(f"x1.shape = {x1.shape}; expected {x0.shape} like x0")
    if not d > 0:
        raise ValueError(f"d = {d!r}; expected > 0 (mean particle diameter, m)")
    if not radius > 0:
        raise ValueError(f"radius = {radius!r}; expected > 0 (mean particle diameters)")
    n = x0.shape[0]
    pairs = cKDTree(x0).query_pairs(radius * d, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    r0 = x0[j] - x0[i]
    r1 = x1[j] - x1[i]
    X = _pair_sum(i, j, np.einsum("ka,kb->kab", r1, r0), n)
    Y = _pair_sum(i, j, np.einsum("ka,kb->kab", r0, r0), n)
    cnt = np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
    ok = (cnt >= 2) & (np.abs(np.linalg.det(Y)) > _DET_TOL * d ** 4)
    F = np.full((n, 2, 2), np.nan)
    F[ok] = X[ok] @ np.linalg.inv(Y[ok])
    e = 0.5 * (F + np.transpose(F, (0, 2, 1))) - np.eye(2)
    gamma = shear_strain(e)
    rot = 0.5 * (F[:, 1, 0] - F[:, 0, 1])
    # residuals of both disks of each pair: |r − F_i r⁰|² and |(−r) − F_j(−r⁰)|²
    res_i = r1 - np.einsum("kab,kb->ka", F[i], r0)
    res_j = r1 - np.einsum("kab,kb->ka", F[j], r0)
    d2 = np.bincount(np.concatenate([i, j]),
                     weights=np.concatenate([np.sum(res_i ** 2, axis=1), np.sum(res_j ** 2, axis=1)]),
                     minlength=n)
    d2[~ok] = np.nan
    return LocalStrain(F=_readonly(F), strain=_readonly(e), gamma=_readonly(gamma),
                       omega=_readonly(rot), d2min=_readonly(d2), n_neighbours=_readonly(cnt))


def relative_rotation(theta_p0: np.ndarray, theta_p1: np.ndarray, omega: float | np.ndarray) -> np.ndarray:
    """Disk rotation relative to the local continuum rotation, rad:
    (θ₁ − θ₀) − ω, with θ₀, θ₁ (N,) the disks' accumulated (never wrapped)
    rotations θ_p in the two configurations and ω (N,) the continuum rotation
    (:attr:`LocalStrain.omega`) over the same interval; counter-clockwise
    > 0.  Zero for a rigid rotation of the whole packing (docs/measures.md: the
    Cosserat signal).

    >>> relative_rotation([0.0, 0.1], [0.02, 0.1], [0.02, -0.01]).tolist()
    [0.0, 0.01]
    """
    return ((np.asarray(theta_p1, dtype=float) - np.asarray(theta_p0, dtype=float))
            - np.asarray(omega, dtype=float))


def _aligned(s0, s1) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(x0 (N, 2), x1 (N, 2), angle0 (N,), angle1 (N,)) of two snapshots, in
    the row order of ``s0``; rows of ``s1`` matched by particle id."""
    p0, p1 = s0.particles, s1.particles
    id0, id1 = p0["id"].to_numpy(), p1["id"].to_numpy()
    if id0.shape == id1.shape and np.array_equal(id0, id1):
        rows: slice | np.ndarray = slice(None)
    else:
        if id1.size != id0.size:
            raise ValueError(f"the snapshots hold {id0.size} and {id1.size} particles; expected the same disks")
        rows = ids_to_index(id1, id0, "the first snapshot")
    x0 = p0[["x", "y"]].to_numpy()
    x1 = p1[["x", "y"]].to_numpy()[rows]
    a0 = p0["theta_p"].to_numpy()
    a1 = p1["theta_p"].to_numpy()[rows]
    return x0, x1, a0, a1


def snapshot_strain(s0: dem.Snapshot, s1: dem.Snapshot, d: float | None = None,
                    radius: float = NEIGHBOUR_RADIUS) -> tuple[LocalStrain, np.ndarray]:
    """:func:`local_strain` between two :class:`dem.Snapshot` s (anything with
    a ``particles`` table holding id, x, y (m) and angle (rad)), with
    :func:`relative_rotation`.

    Rows follow ``s0.particles``; ``s1`` is matched by id.  ``d`` (m)
    defaults to 2⟨r⟩ of ``s0``.  Returns (LocalStrain, relative rotation
    (N,), rad).
    """
    x0, x1, a0, a1 = _aligned(s0, s1)
    if d is None:
        d = 2.0 * float(np.mean(s0.particles["r"].to_numpy()))
    ls = local_strain(x0, x1, d, radius)
    return ls, relative_rotation(a0, a1, ls.omega)


def homogeneous_strain(x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
    """The best-fit homogeneous displacement gradient H = F − I (2, 2) of a
    set of disks from positions ``x0`` to ``x1`` ((N, 2), m, same rows, N ≥ 3
    not collinear): F minimises Σ_k |(x1_k − x̄1) − F (x0_k − x̄0)|² over the
    disks (the Falk & Langer fit of the whole set about its centroid, so a
    common translation drops out).  Small strain ½(H + Hᵀ), rotation
    ½(H21 − H12).  Solved for H from the displacements, H = Σ u r0ᵀ
    (Σ r0 r0ᵀ)⁻¹ with u = r1 − r0, not as F − I: no cancellation, and H = 0
    exactly when nothing moved.

    >>> g = np.arange(6.0)
    >>> x0 = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    >>> H = np.array([[0.01, 0.002], [0.0, -0.03]])
    >>> np.allclose(homogeneous_strain(x0, x0 @ (np.eye(2) + H).T + 5.0), H)
    True
    """
    x0 = np.asarray(x0, dtype=float)
    x1 = np.asarray(x1, dtype=float)
    if x0.ndim != 2 or x0.shape[1] != 2 or x1.shape != x0.shape or x0.shape[0] < 3:
        raise ValueError(f"x0.shape = {x0.shape}, x1.shape = {x1.shape}; expected the same "
                         "(N, 2) with N >= 3")
    r0 = x0 - x0.mean(axis=0)
    u = (x1 - x1.mean(axis=0)) - r0
    return np.linalg.solve(r0.T @ r0, r0.T @ u).T


def region_strain(s0: dem.Snapshot, s1: dem.Snapshot, mask0: np.ndarray) -> np.ndarray:
    """:func:`homogeneous_strain` of the disks ``mask0`` (a boolean mask over
    ``s0.particles``) from snapshot ``s0`` to ``s1`` (matched by id)."""
    x0, x1, _, _ = _aligned(s0, s1)
    return homogeneous_strain(x0[mask0], x1[mask0])
