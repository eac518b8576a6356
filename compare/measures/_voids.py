"""Void fraction from the radical (power, Laguerre) tessellation of the disks.

The power cell of disk k is {x : |x − x_k|² − r_k² ≤ |x − x_m|² − r_m² ∀m}.
It is computed through the lifting map (Aurenhammer 1987): the lower convex
hull of the points (x_k, y_k, x_k² + y_k² − r_k²) (scipy.spatial.ConvexHull,
Qhull) is the regular triangulation; the facet z = αx + βy + γ has the power
vertex (α/2, β/2), equidistant (in power) from its three disks.  Region value
ν = 1 − ΣA_disk/ΣA_cell, e = ΣA_cell/ΣA_disk − 1 (docs/measures.md: never the
average of per-cell ratios).

Two void fractions (docs/measures.md, "Void ratio").  The nominal one, ν
above, counts every overlap of two disks (the spring contact law) twice in
ΣA_disk = Σπr².  The true one, ν_true = 1 − ΣA_cov/ΣA_cell, takes the area
of the union of the disks: the part of the union inside the power cell of
disk k is exactly disk_k ∩ cell_k (a point x of cell k covered by a disk m
has pow(x, k) ≤ pow(x, m) ≤ 0, so disk k covers it; Edelsbrunner, "The union
of balls and its dual shape", Discrete Comput. Geom. 13 (1995) 415–440), and
the radical axis of two overlapping disks runs through their two
intersection points, so each lens is split between the two cells.  A_cov of
cell k is the area of the circle ∩ convex polygon, summed over the same
signed fan pieces (centre, a, b) as the cell area: the signed area of
disk(centre, r) ∩ triangle(centre, a, b) is the triangle part of the piece
of segment ab inside the circle plus the circular sectors of the parts
outside it.  The sum is exact for any closed boundary chain, edges cutting
the disk with no endpoint inside it and a centre outside its own cell
included (no circular segments added or removed by hand).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import ConvexHull

if TYPE_CHECKING:
    from ..sources._samples import Sample


__all__ = ["PowerCells", "power_tessellation", "interior_cells", "ratio_estimate",
           "VoidFraction", "void_fraction"]


@dataclass(frozen=True, eq=False)
class PowerCells:
    """Power cells of N disks and their dual regular triangulation.

    area : (N,) ndarray
        Cell areas, m² (nan for unbounded or empty cells).
    bounded : (N,) bool ndarray
        False for disks on the boundary of the triangulation (convex hull of
        the centres: unbounded cells) and for disks with an empty cell
        (hidden by larger neighbours; not possible for disjoint disks).
    covered : (N,) ndarray
        Area of disk k inside its cell (disk_k ∩ cell_k), m²: the part of
        the union of all the disks in the cell (nan where ``area`` is).
    triangles : (M, 3) int ndarray
        Regular (weighted Delaunay) triangles, counter-clockwise; the cell
        of disk k has the power vertices of the triangles that contain k.
    vertices : (M, 2) ndarray
        Power vertex of each triangle, m.
    """

    area: np.ndarray
    bounded: np.ndarray
    covered: np.ndarray
    triangles: np.ndarray
    vertices: np.ndarray

    def cell_max(self, values: np.ndarray) -> np.ndarray:
        """Max over each cell's vertices of ``values`` (M,), per disk (N,)
        (−inf for a disk in no triangle)."""
        out = np.full(self.area.shape, -np.inf)
        v = np.asarray(values, dtype=float)
        for corner in range(3):
            np.maximum.at(out, self.triangles[:, corner], v)
        return out


def _cross(u, v):
    return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]


def _disk_in_triangle(a, b, rad):
    """Signed area of disk(0, ``rad``) ∩ triangle (0, a, b), positive when
    a → b turns counter-clockwise about 0; ``a``, ``b`` (M, 2), ``rad`` (M,),
    any length unit (area in its square).  The segment ab is cut where it
    crosses the circle, at t1 ≤ t2 in [0, 1]: the piece inside gives the
    triangle ½ a(t1) × a(t2), the pieces outside the sectors ½ r² Δφ."""
    d = b - a
    dd = np.sum(d * d, axis=1)
    ad = np.sum(a * d, axis=1)
    r2 = rad * rad
    disc = ad * ad - dd * (np.sum(a * a, axis=1) - r2)
    hit = (disc > 0.0) & (dd > 0.0)
    root = np.sqrt(np.where(hit, disc, 0.0))
    dd = np.where(hit, dd, 1.0)
    t1 = np.where(hit, np.clip((-ad - root) / dd, 0.0, 1.0), 0.0)
    t2 = np.where(hit, np.clip((-ad + root) / dd, 0.0, 1.0), 0.0)
    p1, p2 = a + t1[:, None] * d, a + t2[:, None] * d

    def sector(u, v):
        return 0.5 * r2 * np.arctan2(_cross(u, v), np.sum(u * v, axis=1))

    return sector(a, p1) + 0.5 * _cross(p1, p2) + sector(p2, b)


def power_tessellation(points: np.ndarray, radii: np.ndarray) -> PowerCells:
    """Radical (power) tessellation with weights r² of disks at ``points``.

    ``points`` (N, 2) m, ``radii`` (N,) m, N ≥ 3 not all collinear.
    Numerically vectorised: one Qhull call and array sums; each cell's area is
    the signed fan from its centre over the power vertices and the points
    where the radical axes cross the triangulation edges (valid also when a
    centre lies outside its own cell); each cell's covered area is the same
    fan intersected with its disk (module text).

    >>> import numpy as np
    >>> g = np.arange(5) * 2.0
    >>> xy = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    >>> cells = power_tessellation(xy, np.ones(25))
    >>> int(cells.bounded.sum()), np.unique(cells.area[cells.bounded].round(9)).tolist()
    (9, [4.0])
    """
    pts = np.asarray(points, dtype=float)
    r = np.asarray(radii, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points.shape = {pts.shape}; expected (N, 2)")
    n = pts.shape[0]
    if r.shape != (n,):
        raise ValueError(f"radii.shape = {r.shape}; expected ({n},)")
    if n < 3:
        raise ValueError(f"{n} disks; expected at least 3")
    # centre and scale for Qhull (lengths near 1)
    origin = pts.mean(axis=0)
    scale = 2.0 * float(np.mean(r)) if np.mean(r) > 0 else float(np.ptp(pts))
    p = (pts - origin) / scale
    w = r / scale
    lifted = np.column_stack([p, np.sum(p * p, axis=1) - w * w])
    hull = ConvexHull(lifted, qhull_options="Qs")   # search all points for the
    # initial simplex: the default choice can be flat on a lattice
    eq = hull.equations
    lower = eq[:, 2] < -1e-12
    tri = hull.simplices[lower]
    eq = eq[lower]
    # power vertices: plane n·x + c = 0  ->  z = αx + βy + γ, α = −n_x/n_z
    vert = np.column_stack([-eq[:, 0] / eq[:, 2], -eq[:, 1] / eq[:, 2]]) / 2.0
    # orient triangles counter-clockwise
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    keep = np.abs(cross) > 1e-14
    tri, vert, cross = tri[keep], vert[keep], cross[keep]
    tri = np.where((cross < 0)[:, None], tri[:, [0, 2, 1]], tri)

    def radical_point(k, m):
        d = p[m] - p[k]
        t = 0.5 * (1.0 + (w[k] ** 2 - w[m] ** 2) / np.sum(d * d, axis=1))
        return p[k] + t[:, None] * d

    area = np.zeros(n)
    fan = []     # (disk, a, b) of the fan pieces (centre, a, b), relative to the centre
    for corner in range(3):
        k, nxt, prv = tri[:, corner], tri[:, (corner + 1) % 3], tri[:, (corner + 2) % 3]
        pk = p[k]
        q1, q2 = radical_point(k, nxt) - pk, radical_point(k, prv) - pk
        v = vert - pk
        area += np.bincount(k, 0.5 * (_cross(q1, v) + _cross(v, q2)), minlength=n)
        fan += [(k, q1, v), (k, v, q2)]
    k, a, b = (np.concatenate(x) for x in zip(*fan))
    covered = np.bincount(k, _disk_in_triangle(a, b, w[k]), minlength=n)
    # boundary of the triangulation: edges in one triangle only
    edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    key, count = np.unique(edges[:, 0] * n + edges[:, 1], return_counts=True)
    on_hull = np.zeros(n, dtype=bool)
    on_hull[key[count == 1] // n] = True
    on_hull[key[count == 1] % n] = True
    present = np.bincount(tri.ravel(), minlength=n) > 0
    bounded = present & ~on_hull
    area = np.where(bounded, area * scale ** 2, np.nan)
    covered = np.where(bounded, covered * scale ** 2, np.nan)
    return PowerCells(area=area, bounded=bounded, covered=covered, triangles=tri,
                      vertices=vert * scale + origin)


@dataclass(frozen=True)
class VoidFraction:
    """Void measures of a set of power cells.

    nu : float
        The paper's void ratio (a porosity), 1 − ΣA_disk/ΣA_cell.
    e : float
        Void ratio V_v/V_s = ΣA_cell/ΣA_disk − 1.
    n_cells : int
        Cells used.
    cell_area, disk_area : float
        ΣA_cell and Σπr² over those cells, m².
    nu_true : float
        The true void fraction 1 − ΣA_cov/ΣA_cell, A_cov the area of the
        union of the disks in each cell (:attr:`PowerCells.covered`); equal
        to ν for disjoint disks, above it where disks overlap; the void
        fraction the rigid-disk law N(ν) of (2.16) reads.  The model's ν for
        the model (its disks do not overlap).
    covered_area : float
        ΣA_cov over the cells, m².
    nu_se : float
        Standard error of ν: the ratio estimator's, treating the cells as
        independent, √(Σ(A_disk − (1 − ν)A_cell)² / (n(n − 1))) / mean(A_cell)
        (0 for identical cells; NaN for the model and for a single cell).
    nu_true_se : float
        Standard error of ν_true, the same rule with A_cov for A_disk.
    """

    nu: float
    e: float
    n_cells: int
    cell_area: float
    disk_area: float
    nu_true: float
    covered_area: float
    nu_se: float = float("nan")
    nu_true_se: float = float("nan")


def interior_cells(snapshot, mask) -> tuple[PowerCells, np.ndarray]:
    """The power cells of all the disks of a snapshot (weights r²;
    :func:`power_tessellation`) and the mask (N,) of the cells a region
    measure uses: disks in ``mask`` (N,) bool over ``snapshot.particles``
    (:func:`compare.region_mask`) whose cell is bounded and does not touch
    the specimen boundary, i.e. the disk is not a membrane disk, has no
    contact with a platen, wall or membrane (``kind != "particle"``), and
    every vertex of its cell lies between the platens (``y_bottom``,
    ``y_top``) and the walls (``x_left``, ``x_right``) when the snapshot has
    them, and within r_max of the convex hull of the disk centres (this
    catches an outer disk the membrane missed, whose cell runs far outside;
    a cell reaching into a concave notch of the outline inside the hull is
    not caught — the default ``exclude`` keeps such disks out anyway).  No
    cell is clipped.  Raises ``ValueError`` when no cell is left."""
    P, C = snapshot.particles, snapshot.contacts
    ids = P["id"].to_numpy()
    x, y, r = (P[k].to_numpy(dtype=float) for k in ("x", "y", "r"))
    cells = power_tessellation(np.column_stack([x, y]), r)
    use = np.asarray(mask, dtype=bool) & cells.bounded
    b = snapshot.boundary
    use &= ~np.isin(ids, np.asarray(b.get("membrane_ids", []), dtype=np.int64))
    use &= ~np.isin(ids, C["i"].to_numpy()[C["kind"].to_numpy() != "particle"])
    # how far each power vertex lies outside the specimen (m): platens,
    # walls, and the convex hull of the disk centres widened by r_max
    v = cells.vertices
    out = [np.zeros(len(v))]
    for key, axis, sign in (("y_bottom", 1, -1), ("y_top", 1, 1), ("x_left", 0, -1),
                            ("x_right", 0, 1)):
        if key in b:
            out.append(sign * (v[:, axis] - float(b[key])))
    hull = ConvexHull(np.column_stack([x, y]))
    out.append(np.max(v @ hull.equations[:, :2].T + hull.equations[:, 2], axis=1) - r.max())
    outside = cells.cell_max(np.max(out, axis=0))
    use &= outside <= 1e-9 * float(np.mean(r))
    if not use.any():
        raise ValueError("no bounded interior cell in the region (check particles= and exclude=)")
    return cells, use


def ratio_estimate(num, den):
    """The ratio estimator R = Σ num / Σ den over n units (``num`` (n, ...),
    ``den`` (n,)) and its scaled residuals z_i = (num_i − R den_i) /
    (mean(den) √(n(n − 1))), so that the standard error of R (units treated
    as independent) is √(Σ z²) per component and its covariance Σ z zᵀ
    (z NaN for n < 2).

    >>> r, z = ratio_estimate(np.array([1.0, 3.0]), np.array([1.0, 1.0]))
    >>> float(r), round(float(np.sqrt(np.sum(z * z))), 12)
    (2.0, 1.0)
    """
    num = np.asarray(num, dtype=float)
    den = np.asarray(den, dtype=float)
    n = den.shape[0]
    ratio = num.sum(axis=0) / den.sum()
    resid = num - ratio * den.reshape((n,) + (1,) * (num.ndim - 1))
    scale = np.mean(den) * np.sqrt(n * (n - 1)) if n > 1 else np.nan
    return ratio, resid / scale


def void_fraction(sample: Sample) -> VoidFraction:
    """Void fraction of a :class:`compare.Sample`: the model's ν at its state
    (n_cells 0, areas NaN), or, for a DEM region, from the power tessellation
    of all the snapshot's disks (weights r²; :func:`power_tessellation`).

    Cells used: :func:`interior_cells` of the region.  ν = 1 − ΣA_disk/ΣA_cell,
    e = ΣA_cell/ΣA_disk − 1, ν_true = 1 − ΣA_cov/ΣA_cell over those cells
    (never a mean of cell ratios).

    >>> import numpy as np, pandas as pd, dem
    >>> g = np.arange(6) * 0.01
    >>> x, y = (a.ravel() for a in np.meshgrid(g, g))
    >>> p = pd.DataFrame({"id": range(36), "x": x, "y": y, "r": 0.005, "theta_p": 0.0,
    ...                   "vx": 0.0, "vy": 0.0, "spin": 0.0})
    >>> c = pd.DataFrame(columns=["i", "j", "cx", "cy", "nx", "ny", "fn", "ft"])
    >>> from compare import dem_sample
    >>> v = void_fraction(dem_sample(dem.Snapshot.from_frames(p, c), exclude=0))
    >>> v.n_cells, round(v.nu, 6), round(1 - np.pi / 4, 6)
    (16, 0.214602, 0.214602)
    """
    if sample.source == "model":
        nu = float(sample.nu)
        return VoidFraction(nu=nu, e=nu / (1.0 - nu), n_cells=0, cell_area=float("nan"),
                            disk_area=float("nan"), nu_true=nu, covered_area=float("nan"))
    assert sample.snapshot is not None          # a DEM sample holds its snapshot
    cells, use = interior_cells(sample.snapshot, sample.mask)
    n = int(np.count_nonzero(use))
    r = sample.snapshot.particles["r"].to_numpy(dtype=float)
    cell, disk, cov = cells.area[use], np.pi * r[use] ** 2, cells.covered[use]
    a_cell, a_disk, a_cov = float(np.sum(cell)), float(np.sum(disk)), float(np.sum(cov))
    _, z_disk = ratio_estimate(disk, cell)
    _, z_cov = ratio_estimate(cov, cell)
    return VoidFraction(nu=1.0 - a_disk / a_cell, e=a_cell / a_disk - 1.0, n_cells=n,
                        cell_area=a_cell, disk_area=a_disk, nu_true=1.0 - a_cov / a_cell,
                        covered_area=a_cov, nu_se=float(np.sqrt(np.sum(z_disk**2))),
                        nu_true_se=float(np.sqrt(np.sum(z_cov**2))))
