"""Boundaries of the specimen: platens, force-controlled walls, membrane.

Internal units throughout.  The flexible boundary ("membrane") is a
pressure acting on the polygon through the centres of the outermost disks.
That polygon is found by a Delaunay triangulation of the disk centres plus
a row of points on each platen surface, peeled from the outside: a
triangle is removed while one of its edges facing the outside is *open*,
i.e. leaves a gap wider than ``gap`` between the two disk surfaces (so a
probe disk of diameter ``gap`` passes).  The remaining edges facing the
outside are the membrane.  Each membrane edge e (counter-clockwise around
the specimen) carries the force ``p (-e_y, e_x)`` (= -p |e| n_out), half to
each end disk; an edge from a disk to a platen point carries its force
wholly to the disk, with the platen end at the platen surface, so the
horizontal membrane force on each side is exactly ``p H`` (H the platen
gap) whatever the shape of the side.

A local detection triangulates only the disks within :data:`BAND_WIDTH`
of the last full detection's membrane and detached disks (and all platen
points), and keeps the result only when it is provably the full one
(:meth:`Membrane._certified`); otherwise it triangulates every disk and
takes a new band.  Both give the same arrays, in the same order, and the
same area to the last bit.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial import ConvexHull, Delaunay, QhullError, cKDTree

__all__ = ["Membrane", "PLATEN_POINT_SPACING"]

PLATEN_POINT_SPACING = 0.25  # internal length units (mean diameters)
BAND_WIDTH = 2.0  # disks within this of the membrane are triangulated (mean diameters)


class Membrane:
    """Flexible lateral boundary at pressure ``pressure``.

    Parameters
    ----------
    radii : (N,) float
    pressure : float
        Membrane pressure (internal units, > 0 pushes inward).
    gap : float
        Surface gap above which the membrane enters between two disks.
    detection : {"local", "full"}
        How :meth:`detect` triangulates: ``"full"`` every disk each time;
        ``"local"`` only the disks within :data:`BAND_WIDTH` of the
        membrane of the last full detection, with a proof that the result
        is the full one (else a full detection and a new band).

    Examples
    --------
    Two columns of touching unit disks between platens at y = 0 and y = 4:

    >>> import numpy as np
    >>> y = np.arange(4) + 0.5
    >>> pos = np.array([[x, yy] for x in (0.5, 1.5) for yy in y]).T  # (2, N)
    >>> m = Membrane(np.full(8, 0.5), pressure=1.0, gap=1.0)
    >>> m.detect(pos, 0.0, 4.0)
    >>> force, f = m.forces(pos, 0.0, 4.0)
    >>> lw, bnd, fx_left, fx_right = m.sums(pos, f)
    >>> round(fx_left, 12), round(fx_right, 12)
    (4.0, -4.0)
    >>> round(m.area, 1)  # the platen points zig-zag by 0.01
    8.0
    """

    def __init__(self, radii: np.ndarray, pressure: float, gap: float,
                 detection: str = "local") -> None:
        if detection not in ("local", "full"):
            raise ValueError(f"detection = {detection!r}; expected 'local' or 'full'")
        self.detection = detection
        self.full_detections = 0  # detections that triangulated every disk
        self._band: np.ndarray | None = None  # disk ids triangulated by a local detection
        self._off = np.zeros(0, bool)  # (N,) True off the band
        self._tree: cKDTree | None = None  # of the disks off the band at positions _tree_x
        self._tree_x: np.ndarray | None = None
        self._hull_x = np.zeros((0, 2))  # hull vertices of the off-band disks at _tree_x
        self._row_ends = np.zeros(0, np.int64)  # point ids of the platen rows' ends
        self.radii = np.asarray(radii, float)
        self.n = self.radii.shape[0]
        self.pressure = float(pressure)
        self.gap = float(gap)
        self.pp_a = np.zeros(0, np.int64)
        self.pp_b = np.zeros(0, np.int64)
        self.area = float("nan")
        self.boundary = np.zeros(0, np.int64)
        self._idx = np.zeros(0, np.int64)
        self._left = np.zeros(0, bool)
        self.detached = np.zeros(0, np.int64)
        self.detached_gap = np.zeros(0)

    def detect(self, pos: np.ndarray, y_bot: float, y_top: float) -> None:
        """Find the boundary polygon for disk centres ``pos`` (2, N) between
        platen surfaces ``y_bot`` < ``y_top``; sets the membrane edges,
        :attr:`area` (specimen area, outer surface) and :attr:`detached`.

        ``detection="local"`` first peels the triangulation of the band of
        the last full detection and keeps it only if :meth:`_certified`
        proves it equal to the full one; else (and at the first call) it
        triangulates every disk and takes a new band."""
        n = self.n
        pos = np.ascontiguousarray(np.asarray(pos, float)[:, :n].T)  # (N, 2) rows here
        # a row of points on each platen surface, spanning the disks that
        # touch it (within 0.25 d)
        rows = []
        for y_s, sgn in ((y_bot, -1.0), (y_top, 1.0)):
            near = np.abs(np.abs(pos[:, 1] - y_s) - self.radii) < 0.25
            xs = pos[near, 0] if near.any() else pos[:, 0]
            x0, x1 = xs.min(), xs.max()
            nq = max(int(np.ceil((x1 - x0) / PLATEN_POINT_SPACING)) + 1, 2)
            xq = np.linspace(x0, x1, nq)
            zig = 0.01 * (np.arange(nq) % 2)  # avoid exactly collinear points
            rows.append(np.column_stack([xq, y_s + sgn * zig]))
        pts = np.vstack([pos] + rows)
        nqb, nqt = rows[0].shape[0], rows[1].shape[0]
        rad = np.concatenate([self.radii, np.zeros(nqb + nqt)])
        ptype = np.concatenate([np.zeros(n, np.int8), np.full(nqb, 1, np.int8),
                                np.full(nqt, 2, np.int8)])  # 0 disk, 1 bottom, 2 top
        self._row_ends = n + np.array([0, nqb - 1, nqb, nqb + nqt - 1])
        peel = None
        if self.detection == "local" and self._band is not None:
            peel = _peel(pts, rad, ptype, self.gap, n, self._band)
            if not self._certified(pts, peel):
                peel = None
        full = peel is None
        if peel is None:
            peel = _peel(pts, rad, ptype, self.gap, n, None)
            self.full_detections += 1
        ea, eb, length, keep, outside = peel.ea, peel.eb, peel.length, peel.keep, peel.outside
        bnd = keep[:, None] & outside
        a, b = ea[bnd], eb[bnd]
        pp = (a < n) & (b < n)
        corner = (a < n) ^ (b < n)
        self.pp_a, self.pp_b = a[pp], b[pp]
        o = np.lexsort((self.pp_b, self.pp_a))
        self.pp_a, self.pp_b = self.pp_a[o], self.pp_b[o]
        ca, cb = a[corner], b[corner]
        p_is_a = ca < n
        self.c_p = np.where(p_is_a, ca, cb)
        q = np.where(p_is_a, cb, ca)
        self.c_p_first = p_is_a  # edge runs p -> q (else q -> p)
        self.c_qx = pts[q, 0]
        self.c_qtop = ptype[q] == 2
        o = np.lexsort((self.c_qx, self.c_p))
        self.c_p, self.c_p_first, self.c_qx, self.c_qtop = (
            self.c_p[o], self.c_p_first[o], self.c_qx[o], self.c_qtop[o])
        self._idx = np.concatenate([self.pp_a, self.pp_b, self.c_p])  # load entries' disks
        self.boundary = np.unique(self._idx)
        # side of each load entry (for the lateral stress), fixed until the next detect
        self._left = pos[self._idx, 0] < 0.5 * (pos[:, 0].min() + pos[:, 0].max())
        # specimen area: the polygon of the kept triangles' outer edges
        # (shoelace, edges in (a, b) order about the first platen point: the
        # same sum whichever triangulation found them) plus the outer strip
        # along the membrane (edge length x mean radius of its disk ends)
        o = np.lexsort((b, a))
        ra, rb = pts[a[o]] - pts[n], pts[b[o]] - pts[n]
        poly = 0.5 * np.sum(ra[:, 0] * rb[:, 1] - ra[:, 1] * rb[:, 0])
        lpp = np.hypot(*(pos[self.pp_b] - pos[self.pp_a]).T)
        strip = np.sum(lpp * 0.5 * (self.radii[self.pp_a] + self.radii[self.pp_b]))
        qy = np.where(self.c_qtop, y_top, y_bot)
        lc = np.hypot(pos[self.c_p, 0] - self.c_qx, pos[self.c_p, 1] - qy)
        strip += np.sum(lc * self.radii[self.c_p])
        self.area = float(poly + strip)
        in_kept = np.ones(pts.shape[0], bool)  # disks off the band are inside
        in_kept[ea.ravel()] = False
        in_kept[ea[keep].ravel()] = True
        det = np.nonzero(~in_kept[:n])[0]
        self.detached = det
        if det.size:
            # smallest surface gap from each detached disk to any other disk
            e_a, e_b = ea.ravel(), eb.ravel()
            g = (length - rad[ea] - rad[eb]).ravel()
            m = (e_a < n) & (e_b < n)
            gaps = np.full(n, np.inf)
            np.minimum.at(gaps, e_a[m], g[m])
            np.minimum.at(gaps, e_b[m], g[m])
            self.detached_gap = gaps[det]
        else:
            self.detached_gap = np.zeros(0)
        if full and self.detection == "local":
            # the next band: every disk within BAND_WIDTH of a membrane or detached disk
            outer = np.concatenate([self.boundary, det])
            dist, _ = cKDTree(pos[outer]).query(pos, distance_upper_bound=BAND_WIDTH)
            self._band = np.nonzero(np.isfinite(dist))[0]
            self._off = np.ones(n, bool)
            self._off[self._band] = False
            self._tree_x = None

    def _certified(self, pts: np.ndarray, peeled: _Peeled) -> bool:
        """True if the peeled triangulation of the band (:func:`_peel`) has the
        membrane, area and detached disks of the full one.

        Sufficient conditions (points in general position): (a) every disk off
        the band lies strictly inside the band's convex hull, so both have the
        same hull triangles; (b) no disk off the band lies in the circumcircle
        of a removed triangle or of a kept one with an outer edge.  Those
        triangles are then Delaunay triangles of all the points, with the same
        neighbours across their edges, and the peeling, which only looks at
        them, removes the same triangles from both."""
        n = self.n
        ea, eb, keep, outside, hull = peeled.ea, peeled.eb, peeled.keep, peeled.outside, peeled.hull
        x = pts[:n][self._off]
        if x.shape[0] == 0:
            return True
        # (a) inside the convex polygon of the hull vertices that are disks or
        # platen row ends (a part of the hull: a platen row's zig-zag is
        # replaced by its chord)
        hv = np.unique(ea[hull])
        hv = hv[(hv < n) | np.isin(hv, self._row_ends)]
        q = pts[hv]
        q = q[np.argsort(np.arctan2(*(q - q.mean(axis=0)).T[::-1]))]  # counter-clockwise
        # (b) empty circumcircles of the removed triangles and the kept ones with an outer edge
        t = ~keep | outside.any(axis=1)
        a = pts[ea[t, 2]]  # = vertex 0 (edge 2 runs vertex 0 -> 1)
        u, v = pts[ea[t, 0]] - a, pts[eb[t, 0]] - a  # vertices 1, 2 relative to 0
        den = 2.0 * (u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
        uu, vv = np.sum(u * u, axis=1), np.sum(v * v, axis=1)
        c = np.column_stack([v[:, 1] * uu - u[:, 1] * vv, u[:, 0] * vv - v[:, 0] * uu]) / den[:, None]
        rho = np.hypot(c[:, 0], c[:, 1])
        if self._tree_x is not None:
            # the off-band disks' tree and hull of earlier positions: each disk
            # has moved by at most shift since
            shift = float(np.sqrt(np.max(np.sum((x - self._tree_x) ** 2, axis=1))))
            if self._inside(q, c + a, rho, shift):
                return True
        self._tree_x = x
        self._tree = cKDTree(x, balanced_tree=False, compact_nodes=False)
        try:
            self._hull_x = x[ConvexHull(x).vertices]
        except QhullError:  # fewer than 3 or collinear disks off the band
            self._hull_x = x
        return self._inside(q, c + a, rho, 0.0)

    def _inside(self, q: np.ndarray, centre: np.ndarray, rho: np.ndarray, shift: float) -> bool:
        """Conditions (a) and (b) of :meth:`_certified` for the off-band disks
        at the positions of :attr:`_tree_x` moved by up to ``shift``: every
        disk left of each edge of the counter-clockwise polygon ``q`` (by a
        margin of 1e-9 |e|; a linear function's minimum over the disks is at
        a vertex of their hull), and farther than ``rho`` (1 + 1e-9) from
        each circumcentre ``centre``."""
        e = np.roll(q, -1, axis=0) - q
        le = np.hypot(e[:, 0], e[:, 1])
        side = self._hull_x @ np.stack([-e[:, 1], e[:, 0]]) - (q[:, 1] * e[:, 0] - q[:, 0] * e[:, 1])
        if not np.all(side > le * (1e-9 * le + shift)):
            return False
        assert self._tree is not None           # built by _certified before any _inside
        return bool(np.all(self._tree.query(centre, k=1)[0] - shift > rho * (1.0 + 1e-9)))

    def forces(self, pos: np.ndarray, y_bot: float, y_top: float) -> tuple[np.ndarray, np.ndarray]:
        """Membrane forces for current positions ``pos`` (2, N) (topology of
        the last :meth:`detect`): the force on each disk (2, N) and the force
        of each load entry (2, K), entry k acting on disk ``self._idx[k]``."""
        n = self.n
        p = self.pressure
        e = pos.take(self.pp_b, axis=1) - pos.take(self.pp_a, axis=1)
        fe = 0.5 * p * np.stack([-e[1], e[0]])  # half to each end
        qy = np.where(self.c_qtop, y_top, y_bot)
        pc = pos.take(self.c_p, axis=1)
        sg = np.where(self.c_p_first, 1.0, -1.0)  # edge p -> q, else q -> p
        ec = sg * np.stack([self.c_qx - pc[0], qy - pc[1]])
        fc = p * np.stack([-ec[1], ec[0]])
        f = np.concatenate([fe, fe, fc], axis=1)
        idx = self._idx
        force = np.stack([np.bincount(idx, weights=f[0], minlength=n),
                          np.bincount(idx, weights=f[1], minlength=n)])
        return force, f

    def sums(self, pos: np.ndarray, f: np.ndarray,
             origin: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float, float]:
        """The membrane's stress sums for entry forces ``f`` (2, K) from
        :meth:`forces`, for positions ``pos`` (2, N).

        Returns
        -------
        lw : (2, 2)
            Sum over the loads of f (x) (x_c - x_p), the boundary term of the
            Love-Weber sum (lever -r_p f/|f|: the load acts on the outer surface).
        boundary : (2, 2)
            Sum of f (x) (x_c - origin) over the load points x_c on the outer
            surface: the membrane's part of the boundary average of the stress.
        fx_left, fx_right : float
            Sum of the x forces on the left / right side (left > 0, right < 0).
        """
        idx = self._idx
        mag = np.hypot(f[0], f[1])
        w = np.where(mag > 0, self.radii[idx] / np.where(mag > 0, mag, 1.0), 0.0)
        lw = -(f * w) @ f.T
        # load points on the outer surface, relative to ``origin``
        xcp = pos.take(idx, axis=1) - w * f
        if origin is not None:
            xcp -= np.asarray(origin, float)[:, None]
        fx = f[0]
        return lw, f @ xcp.T, float(np.sum(fx[self._left])), float(np.sum(fx[~self._left]))


class _Peeled(NamedTuple):
    """A peeled triangulation (:func:`_peel`): edges ``ea`` -> ``eb`` (T, 3)
    as indices of the points (edge k opposite vertex k, counter-clockwise),
    their ``length``, ``keep`` (T,), ``outside`` (T, 3: the edge faces the
    hull or a removed triangle), ``hull`` (T, 3: a hull edge)."""

    ea: np.ndarray
    eb: np.ndarray
    length: np.ndarray
    keep: np.ndarray
    outside: np.ndarray
    hull: np.ndarray


def _peel(pts: np.ndarray, rad: np.ndarray, ptype: np.ndarray, gap: float, n: int,
          band: np.ndarray | None) -> _Peeled:
    """Delaunay triangulation of the disks ``band`` (None: all ``n``) and the
    platen points (rows ``n:`` of ``pts``), peeled from the outside."""
    idx = np.arange(pts.shape[0]) if band is None else np.concatenate(
        [band, np.arange(n, pts.shape[0])])
    tri = Delaunay(pts[idx])
    s = idx[tri.simplices]
    nb = tri.neighbors.copy()
    p0, p1, p2 = pts[s[:, 0]], pts[s[:, 1]], pts[s[:, 2]]
    cr = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0])
    flip = cr < 0
    s[flip, 1], s[flip, 2] = s[flip, 2].copy(), s[flip, 1].copy()
    nb[flip, 1], nb[flip, 2] = nb[flip, 2].copy(), nb[flip, 1].copy()
    ea = s[:, [1, 2, 0]]
    eb = s[:, [2, 0, 1]]  # edge k opposite vertex k, CCW, neighbour nb[:, k]
    d = pts[eb] - pts[ea]
    length = np.hypot(d[..., 0], d[..., 1])
    both_q = (ea >= n) & (eb >= n) & (ptype[ea] == ptype[eb])  # along one platen
    open_ = (length - rad[ea] - rad[eb] > gap) & ~both_q
    removed = np.zeros(s.shape[0], bool)
    hull = nb < 0
    nbc = np.where(hull, 0, nb)
    # remove a wave at a time; only the neighbours of the last wave can join
    # the next (the same least fixed point as sweeping all triangles)
    new = np.nonzero(np.any(hull & open_, axis=1))[0]
    while new.size:
        removed[new] = True
        t = np.unique(nb[new].ravel())
        t = t[t >= 0]
        t = t[~removed[t]]
        new = t[np.any(open_[t] & (hull[t] | removed[nbc[t]]), axis=1)]
    outside = hull | removed[nbc]
    return _Peeled(ea, eb, length, ~removed, outside, hull)

