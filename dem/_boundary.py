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

The local detection (:meth:`Membrane._local`) gets the same membrane
without triangulating every disk.  It keeps a *pool* of triangles near the
last membrane and, at each detection, keeps those that are still Delaunay
triangles of all the points (their circumcircles empty: the nearest points
of a k-d tree of earlier positions checked one by one, the others by how
far they can have moved), adds the platen rows' own triangles, and peels
that set from the convex hull of all the points.  The result is the full
detection's when every removed triangle has, across each edge, a triangle
of the set or the hull, and every hull edge has its triangle: the set then
holds every triangle the peeling of the full triangulation looks at.  Where
that fails, the missing triangles are completed from the points near their
edge (:meth:`Membrane._fill`); if that does not close the set, a full
detection.  The pool also holds the flips of its nearly cocircular edges,
the likeliest next triangles.  Both detections give the same arrays, in the
same order, and the same area to the last bit.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, Delaunay, QhullError, cKDTree

from ._triangle_pool import (EPS, MAX_FAST, MAX_FILL, MAX_PEELS, SEARCH_RADIUS, SLACK, STALE,
                             TrianglePool, _across, _any3, _counter_clockwise, _inside,
                             _is_row_triangle, _Peeled, _peel, _row_triangles, _triangle_keys,
                             _within)

__all__ = ["Membrane", "PLATEN_POINT_SPACING"]

PLATEN_POINT_SPACING = 0.25  # internal length units (mean diameters)
PLATEN_ZIG = 0.01  # every second platen point lies this far outside the platen surface



class Membrane(TrianglePool):
    """Flexible lateral boundary at pressure ``pressure``.

    Parameters
    ----------
    radii : (N,) float
    pressure : float
        Membrane pressure (internal units, > 0 pushes inward).
    gap : float
        Surface gap above which the membrane enters between two disks.
    detection : {"local", "full"}
        How :meth:`detect` finds the triangles it peels: ``"full"``
        triangulates every disk each time; ``"local"`` checks and completes
        the pool of triangles near the last membrane (:meth:`_local`), with a
        proof that the result is the full one (else a full detection and a
        new pool).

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
        self.completions = 0  # completion steps of local detections (Membrane._fill)
        self.radii = np.asarray(radii, float)
        self.n = self.radii.shape[0]
        self.pressure = float(pressure)
        self.gap = float(gap)
        # the pool (point ids, counter-clockwise) and, per triangle, the
        # circumcentre c_a its neighbours were looked up at, the reference
        # distance ``far`` from c_a within which all other points are listed,
        # and its failed checks in a row; the listed points (``_nid``) with
        # their pool triangle (``_nrow``)
        self._pool = np.zeros((0, 3), np.int64)
        self._anchor = np.zeros((0, 2))
        self._far = np.zeros(0)
        self._stale = np.zeros(0, np.int64)
        self._centre = np.zeros((0, 2))  # circumcentre and radius at the last check
        self._radius = np.zeros(0)
        self._keys = np.zeros(0, np.int64)  # _triangle_keys of the pool
        self._nid = np.zeros(0, np.int64)
        self._nrow = np.zeros(0, np.int64)
        # reference positions of all points, their k-d tree and convex hull
        # (vertex ids), each disk's depth inside that hull, the row lengths
        self._ref: np.ndarray | None = None
        self._tree: cKDTree | None = None
        self._ref_hull = np.zeros(0, np.int64)
        self._depth = np.zeros(0)
        self._ref_rows = (0, 0)
        # the last convex hull's vertices (counter-clockwise), its edges along
        # a platen's odd points and its Delaunay hull edges (Membrane._edges)
        self._hull_v = np.zeros(0, np.int64)
        self._hull_along = np.zeros(0, bool)
        self._hull_keys = np.zeros(0, np.int64)
        self._scale = 1.0  # largest coordinate at the reference (+ 1): EPS times it is the tolerance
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

        ``detection="local"`` first tries :meth:`_local`; where it cannot
        prove its result (and at the first call) every disk is triangulated
        and the pool taken anew."""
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
            zig = PLATEN_ZIG * (np.arange(nq) % 2)  # avoid exactly collinear points
            rows.append(np.column_stack([xq, y_s + sgn * zig]))
        pts = np.vstack([pos] + rows)
        nqb, nqt = rows[0].shape[0], rows[1].shape[0]
        rad = np.concatenate([self.radii, np.zeros(nqb + nqt)])
        ptype = np.concatenate([np.zeros(n, np.int8), np.full(nqb, 1, np.int8),
                                np.full(nqt, 2, np.int8)])  # 0 disk, 1 bottom, 2 top
        peel = None
        if self.detection == "local" and self._ref is not None:
            peel = self._local(pts, rad, ptype, (nqb, nqt), y_bot, y_top)
        if peel is None:
            tri = Delaunay(pts)
            s, nb = _counter_clockwise(pts, tri.simplices, tri.neighbors)
            peel = _peel(pts, rad, ptype, self.gap, n, s, _across(nb), nb < 0)
            self.full_detections += 1
            if self.detection == "local":
                self._seed(pts, peel, (nqb, nqt))
        ea, eb, keep, outside = peel.ea, peel.eb, peel.keep, peel.outside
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
        on = np.zeros(n, bool)
        on[self._idx] = True
        self.boundary = np.nonzero(on)[0]  # sorted, each once
        # side of each load entry (for the lateral stress), fixed until the next detect
        self._left = pos[self._idx, 0] < 0.5 * (pos[:, 0].min() + pos[:, 0].max())
        # specimen area: the polygon of the kept triangles' outer edges
        # (shoelace, edges in (a, b) order about the first platen point: the
        # same sum whichever triangles found them) plus the outer strip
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
        in_kept = np.ones(pts.shape[0], bool)  # disks in no peeled triangle are inside
        in_kept[ea.ravel()] = False
        in_kept[ea[keep].ravel()] = True
        det = np.nonzero(~in_kept[:n])[0]
        self.detached = det
        if det.size:
            # smallest surface gap from each detached disk to any other disk
            e_a, e_b = ea.ravel(), eb.ravel()
            length = np.hypot(pts[eb, 0] - pts[ea, 0], pts[eb, 1] - pts[ea, 1])
            g = (length - rad[ea] - rad[eb]).ravel()
            m = (e_a < n) & (e_b < n)
            gaps = np.full(n, np.inf)
            np.minimum.at(gaps, e_a[m], g[m])
            np.minimum.at(gaps, e_b[m], g[m])
            self.detached_gap = gaps[det]
        else:
            self.detached_gap = np.zeros(0)

    def _local(self, pts: np.ndarray, rad: np.ndarray, ptype: np.ndarray,
               rows: tuple[int, int], y_bot: float, y_top: float) -> _Peeled | None:
        """The peeled triangles of the full detection, from the pool, or None.

        The set peeled is the pool's triangles that :meth:`_check` proves
        Delaunay triangles of all the points ``pts`` (M, 2), plus the
        platens' row triangles (:func:`_row_triangles`, Delaunay while every
        disk lies strictly between the platens), peeled from the hull edges
        of :meth:`_hull`.  Let R be the triangles it removes.  If every edge
        of every triangle of R has a triangle of the set or the hull on its
        other side and every hull edge has its triangle in the set, then R is
        the full triangulation's removed set: each removal of the set's
        peeling is one of the full peeling (the set's neighbours are the
        full triangulation's), and the first triangle the full peeling
        removed beyond R would be the neighbour, across an open edge, of a
        triangle of R or of the hull, hence in the set and removed there
        too.  The triangles kept with an edge facing R or the hull (the
        membrane's), and the disks in a triangle of the set but in no kept
        one (detached: walking round such a disk from a triangle of R, the
        first kept one faces R), are then also the full detection's.  Else the
        missing triangles are completed (:meth:`_fill`) and the set peeled
        again, MAX_PEELS times at most."""
        n = self.n
        tol = EPS * (y_top - y_bot)
        if not (pts[:n, 1].min() > y_bot + tol and pts[:n, 1].max() < y_top - tol):
            return None  # a disk centre at or beyond a platen: no row triangles
        if rows != self._ref_rows:  # the platen points are numbered anew
            self._renumber(rows)
            disp = np.full(pts.shape[0], np.inf)  # a new reference, below
        else:
            d = pts - self._ref
            disp = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])
        fast = np.nonzero(disp > SLACK)[0]
        if fast.size > MAX_FAST:
            if not self._reference(pts, rows):
                return None
            disp = np.zeros(pts.shape[0])
            fast = np.zeros(0, np.int64)
        hull_keys = self._hull(pts, disp, rows)
        if hull_keys is None:
            return None
        m = pts.shape[0]
        hull_v = np.zeros(m, bool)
        hull_v[hull_keys // m] = True
        ok = self._check(pts, fast)
        synth = _row_triangles(n, rows)
        for _ in range(MAX_PEELS):
            tris = np.concatenate([self._pool[ok], synth])
            ea, eb = tris[:, [1, 2, 0]], tris[:, [2, 0, 1]]  # edge k opposite vertex k
            # each edge once, then its direction, then its place (an edge and
            # its reverse sort side by side; a plain sort is the fastest):
            # below 2**63 for fewer than 2**20 points and 2**20 triangles
            lo, hi = np.minimum(ea, eb).ravel(), np.maximum(ea, eb).ravel()
            bits = int(ea.size).bit_length()
            packed = np.sort(((((lo * m + hi) << 1) | (ea > eb).ravel()) << bits) | np.arange(ea.size))
            order, su = packed & ((1 << bits) - 1), packed >> bits
            if np.any(su[1:] == su[:-1]):
                return None  # overlapping triangles: not all Delaunay
            pair = np.nonzero((su[1:] >> 1) == (su[:-1] >> 1))[0]
            across = np.full(ea.shape, -1)
            flat = across.reshape(-1)  # a view
            flat[order[pair]], flat[order[pair + 1]] = order[pair + 1], order[pair]
            key = (ea * m + eb).ravel()
            on_hull = hull_v[ea.ravel()] & hull_v[eb.ravel()]  # both ends hull points
            on_hull[on_hull] = _within(hull_keys, key[on_hull])
            bare = hull_keys[~_within(np.sort(key[on_hull]), hull_keys)]  # hull edges without a triangle
            peel = _peel(pts, rad, ptype, self.gap, n, tris, across, on_hull.reshape(-1, 3))
            gap = peel.missing & ~peel.keep[:, None]
            if not gap.any() and bare.size == 0:
                self._prune(pts, ok, tris, peel, across)
                return peel
            # the triangles wanted: across the removed ones' sides, inside the bare hull edges
            a, b = np.concatenate([eb[gap], bare // m]), np.concatenate([ea[gap], bare % m])
            filled = self._fill(pts, rad, ptype, fast, hull_keys, np.sort(key), ok, a, b)
            if filled is None:
                return None
            ok = filled
        return None

    def _fill(self, pts: np.ndarray, rad: np.ndarray, ptype: np.ndarray, fast: np.ndarray,
              hull_keys: np.ndarray, have: np.ndarray, ok: np.ndarray, a: np.ndarray,
              b: np.ndarray) -> np.ndarray | None:
        """Complete the pool's triangles left of directed edges ``a`` -> ``b``
        (:meth:`_complete`, then :meth:`_check`), and on beyond those
        completed across an open edge (the peeling removes them, so their
        other sides need triangles too), the search widened through
        SEARCH_RADIUS for an edge whose triangle is not found; ``have`` holds
        the directed edges (a M + b, sorted) already in the set.  Returns
        ``ok`` extended to the new triangles, None if an edge still has none."""
        m = pts.shape[0]
        level = np.zeros(a.size, np.int64)
        for _ in range(MAX_FILL):
            if a.size == 0:
                return ok
            if level.max() >= len(SEARCH_RADIUS):
                return None
            new = self._complete(pts, a, b, np.asarray(SEARCH_RADIUS)[level])
            found = self._check(pts, fast, new)
            self._stale[new[~found]] = STALE  # not Delaunay: dropped at the next prune
            ok = np.concatenate([ok, found])
            t = self._pool[new[found]]  # (a, b, c), completed across a -> b
            done = _within(np.sort(t[:, 0] * m + t[:, 1]), a * m + b)
            a, b, level = a[~done], b[~done], level[~done] + 1
            have = np.sort(np.concatenate([have, (t * m + t[:, [1, 2, 0]]).ravel()]))
            d = np.hypot(*(pts[t[:, 1]] - pts[t[:, 0]]).T)
            across = (d - rad[t[:, 0]] - rad[t[:, 1]] > self.gap) & ~(
                (t[:, 0] >= self.n) & (t[:, 1] >= self.n) & (ptype[t[:, 0]] == ptype[t[:, 1]]))
            t = t[across]
            wa, wb = np.concatenate([t[:, 2], t[:, 0]]), np.concatenate([t[:, 1], t[:, 2]])
            want = ~_within(have, wa * m + wb) & ~_within(hull_keys, wb * m + wa)
            a, b = np.concatenate([a, wa[want]]), np.concatenate([b, wb[want]])
            level = np.concatenate([level, np.zeros(int(want.sum()), np.int64)])
        return ok if a.size == 0 else None

    def _seed(self, pts: np.ndarray, peel: _Peeled, rows: tuple[int, int]) -> None:
        """The pool from a full detection: the triangles with a vertex in a
        removed triangle or a kept one with an outer edge (the row triangles
        left out), checked against new reference positions ``pts``."""
        tris = peel.ea[:, [2, 0, 1]]
        m = pts.shape[0]
        mark = np.zeros(m, bool)
        synth = _is_row_triangle(tris, self.n, rows)
        mark[tris[(~peel.keep | _any3(peel.outside)) & ~synth]] = True
        self._keep(np.zeros(self._pool.shape[0], bool))
        self._append(tris[_any3(mark[tris]) & ~synth])
        self._ref = None
        self._reference(pts, rows)

    def _renumber(self, rows: tuple[int, int]) -> None:
        """The pool's platen points in rows of ``rows`` points (the top row's
        numbers shift with the bottom row's length; triangles with a point
        beyond a row's end are dropped)."""
        n = self.n
        ob, (nb, nt) = self._ref_rows[0], rows
        p = self._pool
        bottom, top = (p >= n) & (p < n + ob), p >= n + ob
        keep = ~((bottom & (p - n >= nb)) | (top & (p - n - ob >= nt))).any(axis=1)
        self._pool = np.where(top, p + nb - ob, p)
        self._keys = _triangle_keys(self._pool)
        self._keep(keep)
        self._hull_v = np.zeros(0, np.int64)  # its edges were of the old numbers

    def _reference(self, pts: np.ndarray, rows: tuple[int, int]) -> bool:
        """New reference positions ``pts``: their k-d tree, convex hull and
        each disk's depth inside it (its smallest distance to a hull edge's
        line); the pool's neighbours looked up anew.  False (and no local
        detection until the next full one) if there are too few points or
        no hull."""
        self._ref = None
        if pts.shape[0] < 4:
            return False
        try:
            h = ConvexHull(pts)
        except QhullError:
            return False
        self._depth = _inside(pts[:self.n], pts[h.vertices]).min(axis=1)
        self._ref_hull = h.vertices
        self._ref = pts.copy()
        self._ref_rows = rows
        self._scale = float(np.max(np.abs(pts))) + 1.0
        self._tree = cKDTree(pts, balanced_tree=False, compact_nodes=False)
        self._far[:] = -np.inf  # every pool triangle looked up at its next check
        self._nid = self._nrow = np.zeros(0, np.int64)
        self._hull_v = np.zeros(0, np.int64)
        return True

    def _hull(self, pts: np.ndarray, disp: np.ndarray,
              rows: tuple[int, int]) -> np.ndarray | None:
        """Directed edges (a M + b, sorted) of the convex hull of all the
        points ``pts`` (M, 2) (of the Delaunay triangulation: the odd platen
        points along a platen's line of them included); None if a vertex is
        not clearly convex or a point not clearly inside (then the full
        triangulation decides).

        A disk whose depth inside the reference hull exceeds its own
        displacement ``disp`` plus the largest one of the reference hull's
        vertices lies inside the hull now in every direction, so the hull is
        that of the other disks and the platen rows' end and extreme odd
        points."""
        n = self.n
        nqb, nqt = rows
        cand = np.nonzero(self._depth <= disp[self._ref_hull].max() + disp[:n] + EPS)[0]
        last_b, last_t = nqb - 2 + (nqb - 1) % 2, nqt - 2 + (nqt - 1) % 2  # last odd points
        ends = np.unique(n + np.array([0, 1, last_b, nqb - 1, nqb, nqb + 1, nqb + last_t,
                                       nqb + nqt - 1]))
        c = np.concatenate([cand, ends])
        among = np.zeros(pts.shape[0], bool)
        among[c] = True
        if self._hull_v.size and among[self._hull_v].all() and self._convex(
                pts, self._hull_v, self._hull_along, cand, rows):
            return self._hull_keys  # the last hull, still one
        try:
            v = c[ConvexHull(pts[c]).vertices]  # counter-clockwise
        except QhullError:
            return None
        along, keys = self._edges(pts.shape[0], v, rows)
        if not self._convex(pts, v, along, cand, rows):
            return None
        self._hull_v, self._hull_along, self._hull_keys = v, along, keys
        return keys

    def _convex(self, pts: np.ndarray, v: np.ndarray, along: np.ndarray, cand: np.ndarray,
                rows: tuple[int, int]) -> bool:
        """True if the counter-clockwise cycle of points ``v`` is the convex
        hull of the disks ``cand`` and all platen points, clearly (every
        vertex clearly convex, every other of those points clearly inside
        each edge, a platen's own points on the edges ``along`` its line of
        odd points apart).

        Of a row's points only the first two and the last two of each
        parity are tested: its even points lie on one line, its odd ones on
        another, and a point's distance to an edge's line varies linearly
        along such a line.  Were an inner one a vertex, the lines of its two
        edges would pass through it, between (or along) the first and the
        last of its parity, and for one of the edges (both cannot run along
        the row: the vertex would not be convex) the first or the last would
        not be clearly inside.  So the vertices among a row's points are
        first or last ones, and for each edge the smallest distance of the
        other points of a parity is that of one of the four tested."""
        n = self.n
        nqb, nqt = rows
        prv = np.arange(v.size) - 1  # the previous vertex (-1: the last)
        w = v[np.r_[1:v.size, 0]]  # the next vertex
        q = pts[v]
        e = pts[w] - q
        le = np.hypot(e[:, 0], e[:, 1])
        ep, lp = e[prv], le[prv]
        scale = EPS * float(np.max(np.abs(q)) + 1.0)
        # convex vertices: each clearly off the line through its neighbours
        if not np.all(ep[:, 0] * e[:, 1] - ep[:, 1] * e[:, 0] > scale * (le + lp)):
            return False
        k = np.arange(max(nqb, nqt))
        tips = [n + base + k[:nq][(k[:nq] < 4) | (k[:nq] >= nq - 4)] for base, nq in ((0, nqb), (nqb, nqt))]
        test = np.concatenate([cand] + tips)
        side = _inside(pts[test], q)
        row_of = np.where(test < n, 0, np.where(test < n + nqb, 1, 2))
        edge_row = np.where(v < n + nqb, 1, 2)
        skip = (test[:, None] == v) | (test[:, None] == w) | (along & (row_of[:, None] == edge_row))
        return bool(np.all(side[~skip] > scale))

    def _edges(self, m: int, v: np.ndarray, rows: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """For the hull cycle ``v`` of the ``m`` points: which of its edges
        run along a platen's odd points, and the sorted directed Delaunay
        hull edges (a m + b): along a platen, every odd point in turn."""
        n = self.n
        nqb = rows[0]
        w = np.roll(v, -1)
        local = np.where(v < n + nqb, v - n, v - n - nqb)  # platen point numbers
        wl = np.roll(local, -1)
        along = (v >= n) & (w >= n) & ((v < n + nqb) == (w < n + nqb)) & (local % 2 == 1) & (wl % 2 == 1)
        a, b = v[~along], w[~along]
        chains = [a, b]
        for top in (False, True):
            sel = along & ((v >= n + nqb) == top)
            if sel.any():
                ends_ = np.concatenate([local[sel], wl[sel]])
                lo, hi = ends_.min(), ends_.max()
                k = np.arange(lo, hi, 2)
                base = n + nqb if top else n
                if top:  # the top platen runs right to left
                    chains += [base + k + 2, base + k]
                else:
                    chains += [base + k, base + k + 2]
        a = np.concatenate(chains[0::2])
        b = np.concatenate(chains[1::2])
        return along, np.sort(a * m + b)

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


