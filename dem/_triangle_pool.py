"""The pool of Delaunay triangles of the membrane's local detection, and the
geometry both detections share (dem/_boundary.py's module text).

:class:`TrianglePool` holds the triangles near the last membrane with, for
each, its circumcircle and the points listed near it at the reference
positions (a k-d tree of them): :meth:`TrianglePool._check` keeps a
triangle while its circumcircle is empty of every point (those listed and
those that moved more than :data:`SLACK` checked one by one, the others
bounded by how far they can have moved), :meth:`TrianglePool._complete`
adds the triangle on the left of an edge, :meth:`TrianglePool._prune` drops
stale ones and adds the flips of nearly cocircular edges.  The functions
below peel a set of triangles from the outside (:func:`_peel`, its open
edges :func:`_open`), orient Delaunay's output (:func:`_counter_clockwise`,
:func:`_across`) and name triangles by sorted keys.  Internal units (mean
diameters).
"""

from __future__ import annotations

from itertools import chain
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

SLACK = 0.15  # displacement since the reference positions covered by the bound (mean diameters)
MAX_FAST = 64  # points beyond SLACK checked one by one; more: new reference positions
MAX_LISTED = 256  # most points listed per pool triangle (those near its circumcircle)
LOOKUP = 16  # points looked up near each point of an edge whose triangle is missing
MARGIN = 0.25  # the listed points: within the circumradius plus SLACK + MARGIN (mean diameters)
SEARCH_RADIUS = (2.0, 4.0, 8.0)  # distances from an edge searched for a missing triangle's third vertex
MAX_PEELS = 4  # peelings of one local detection
MAX_FILL = 16  # completion steps between two peelings
STALE = 64  # detections a pool triangle may fail its check before it is dropped
FLIP = 0.1  # a flip of a pool edge is added when the far vertex is this near the circumcircle
EPS = 1e-9  # relative margin of the geometric tests


class TrianglePool:
    """The triangle pool of :class:`dem._boundary.Membrane`'s local detection
    (its state arrays are set by the membrane: ``_pool`` (P, 3) point
    indices, ``_anchor``, ``_far``, ``_stale``, ``_centre``, ``_radius``,
    ``_keys``, the listed points ``_nid`` of pool rows ``_nrow``, the k-d
    tree ``_tree`` of the reference positions, ``_scale``, ``n`` disks,
    ``_ref_rows`` the platen rows and ``completions``)."""

    n: int
    completions: int
    _pool: np.ndarray
    _anchor: np.ndarray
    _far: np.ndarray
    _stale: np.ndarray
    _centre: np.ndarray
    _radius: np.ndarray
    _keys: np.ndarray
    _nid: np.ndarray
    _nrow: np.ndarray
    _tree: cKDTree
    _scale: float
    _ref_rows: tuple[int, int]

    def _check(self, pts: np.ndarray, fast: np.ndarray, idx: np.ndarray | None = None) -> np.ndarray:
        """For pool triangles ``idx`` (None: all): True if counter-clockwise
        (clearly) with no other point of ``pts`` within rho of its
        circumcentre c, rho its circumradius plus EPS times the largest
        reference coordinate (+ 1).  Checked one by one (squared distances):
        the points listed for it (those within ``far`` of the anchor c_a at
        the reference positions) and the ``fast`` ones (moved more than SLACK
        since the reference); every other point lay beyond far of c_a and has
        moved less than SLACK, so it is beyond far - |c - c_a| - SLACK of c.
        Where that bound does not suffice the points are looked up again at c
        (:meth:`_lookup`).  Counts failed checks
        (:meth:`_prune` drops stale triangles)."""
        if idx is None:
            idx = np.arange(self._pool.shape[0])
            at, nid = self._nrow, self._nid
        else:
            where = np.full(self._pool.shape[0], -1)
            where[idx] = np.arange(idx.size)
            at = where[self._nrow]
            sel = at >= 0
            at, nid = at[sel], self._nid[sel]
        px, py = pts[:, 0], pts[:, 1]
        v = self._pool[idx]
        x, y = px[v], py[v]  # (K, 3)
        ux, uy = x[:, 1] - x[:, 0], y[:, 1] - y[:, 0]
        vx, vy = x[:, 2] - x[:, 0], y[:, 2] - y[:, 0]
        cr = ux * vy - uy * vx
        uu, vv = ux * ux + uy * uy, vx * vx + vy * vy
        ok = cr > EPS * (uu + vv)
        den = np.where(ok, 2.0 * cr, 1.0)
        cx, cy = (vy * uu - uy * vv) / den, (ux * vv - vx * uu) / den
        rho = np.sqrt(cx * cx + cy * cy) + EPS * self._scale
        rho2 = rho * rho
        cx += x[:, 0]
        cy += y[:, 0]
        if fast.size:
            d2 = (px[fast] - cx[:, None]) ** 2 + (py[fast] - cy[:, None]) ** 2
            own = (v[:, :, None] == fast).any(axis=1)
            ok &= np.where(own, np.inf, d2).min(axis=1) > rho2
        dx, dy = px[nid] - cx[at], py[nid] - cy[at]
        ok[at[dx * dx + dy * dy <= rho2[at]]] = False
        ax, ay = cx - self._anchor[idx, 0], cy - self._anchor[idx, 1]
        bound = self._far[idx] - np.sqrt(ax * ax + ay * ay) - SLACK
        redo = np.nonzero(ok & ~(bound > rho))[0]
        if redo.size:
            c = np.column_stack([cx[redo], cy[redo]])
            r, nid = self._lookup(idx[redo], c, rho[redo])
            dx, dy = px[nid] - c[r, 0], py[nid] - c[r, 1]
            ok[redo[r[dx * dx + dy * dy <= rho2[redo][r]]]] = False
        self._stale[idx] = np.where(ok, 0, self._stale[idx] + 1)
        self._centre[idx, 0], self._centre[idx, 1] = cx, cy
        self._radius[idx] = rho
        return ok

    def _lookup(self, j: np.ndarray, c: np.ndarray, rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """List anew, for pool triangles ``j`` with circumcentres ``c`` and
        radii ``rho`` (tolerance included), the other points within
        far = rho + SLACK + MARGIN of c at the reference positions (all of
        them, or if more than MAX_LISTED the MAX_LISTED nearest, with far
        shrunk to the last of them); c is the new anchor.  Returns the listed
        points (their triangle's place in ``j``, their ids)."""
        far = rho + SLACK + MARGIN
        found = self._tree.query_ball_point(c, far, return_sorted=False)
        count = np.fromiter(map(len, found), np.int64, count=len(found))
        ids = np.fromiter(chain.from_iterable(found), np.int64, count=int(count.sum()))
        r = np.repeat(np.arange(j.size), count)
        many = np.nonzero(count > MAX_LISTED)[0]
        if many.size:  # the nearest ones
            d, i = self._tree.query(c[many], k=MAX_LISTED)
            far[many] = d[:, -1]
            rm, km = np.nonzero(d < far[many][:, None])
            keep = count[r] <= MAX_LISTED
            r, ids = np.concatenate([r[keep], many[rm]]), np.concatenate([ids[keep], i[rm, km]])
        listed = ~_any3(ids[:, None] == self._pool[j[r]])
        r, ids = r[listed], ids[listed]
        drop = np.zeros(self._pool.shape[0], bool)
        drop[j] = True
        keep = ~drop[self._nrow]
        self._nrow = np.concatenate([self._nrow[keep], j[r]])
        self._nid = np.concatenate([self._nid[keep], ids])
        self._anchor[j] = c
        self._far[j] = far
        return r, ids

    def _complete(self, pts: np.ndarray, a: np.ndarray, b: np.ndarray, radius: np.ndarray) -> np.ndarray:
        """Add to the pool, for each directed edge ``a`` -> ``b``, the triangle
        (a, b, c) with c to the left whose circumcircle is the first to meet a
        point as it grows from the edge to the left (the Delaunay triangle
        there if c is the right point): c minimises the circumcentre's offset
        along the edge's left normal among the points within ``radius`` (plus
        SLACK, at the reference positions) of the edge.  Returns the new
        triangles' pool ids (their circumcircles still to be checked)."""
        pa, pb = pts[a], pts[b]
        steps = np.ceil(np.hypot(*(pb - pa).T) / radius).astype(np.int64) + 1
        seg = np.repeat(np.arange(a.size), steps)
        f = (np.arange(seg.size) - np.repeat(np.cumsum(steps) - steps, steps)) / (steps[seg] - 1)
        centres = pa[seg] + f[:, None] * (pb[seg] - pa[seg])  # at most radius apart along each edge
        r = radius[seg] + SLACK
        dist, c = self._tree.query(centres, k=LOOKUP, distance_upper_bound=float(r.max()))
        e = np.broadcast_to(seg[:, None], c.shape)
        near = dist <= r[:, None]
        e, c = e[near], c[near]
        other = (c != a[e]) & (c != b[e])
        e, c = e[other], c[other]
        mid = 0.5 * (pa + pb)
        d = pb - pa
        nx, ny = -d[:, 1], d[:, 0]  # left normal (length |d|)
        rx, ry = pts[c, 0] - mid[e, 0], pts[c, 1] - mid[e, 1]
        h = rx * nx[e] + ry * ny[e]  # > 0: left of the edge
        left = h > EPS * self._scale * np.hypot(nx[e], ny[e])
        e, c, h, rx, ry = e[left], c[left], h[left], rx[left], ry[left]
        t = (rx * rx + ry * ry - 0.25 * (d[e, 0] ** 2 + d[e, 1] ** 2)) / h
        o = np.lexsort((t, e))
        first = np.r_[True, e[o][1:] != e[o][:-1]]
        e, c = e[o][first], c[o][first]
        s = np.column_stack([a[e], b[e], c])
        # a pool triangle with edge a -> b is not in the set (not Delaunay
        # now): only two edges of one new triangle can give it twice
        s = s[np.unique(_triangle_keys(s), return_index=True)[1]]
        s = s[~_is_row_triangle(s, self.n, self._ref_rows)]
        self.completions += 1
        return self._append(s)

    def _prune(self, pts: np.ndarray, ok: np.ndarray, tris: np.ndarray, peel: _Peeled,
               across: np.ndarray) -> None:
        """Keep the pool triangles with a vertex in a removed triangle or a
        kept one with an outer edge of ``peel`` (of the set ``tris``: the
        pool's triangles where ``ok``, then the row triangles, left out),
        unless they failed STALE checks in a row; add, for each edge of those
        relevant ones shared with another pool triangle whose far vertex lies
        within FLIP of the circumcircle, the two triangles of its flip (the
        likeliest next Delaunay triangles)."""
        m = pts.shape[0]
        k = int(np.count_nonzero(ok))
        tris = tris[:k]
        rel = ~peel.keep[:k] | _any3(peel.outside[:k])
        mark = np.zeros(m, bool)
        mark[tris[rel]] = True
        # flips: t = (.., a, b, ..) with c opposite edge a -> b, u across it with d
        f = across[:k]
        t, e = np.nonzero(rel[:, None] & (f > 3 * np.arange(k)[:, None] + 2) & (f < 3 * k))  # t < u
        f = f[t, e]
        a, b, c = peel.ea[t, e], peel.eb[t, e], tris[t, e]
        d = tris.ravel()[f]  # edge k' of u is opposite its vertex k'
        # only where d lies within FLIP of t's circumcircle: the next flips
        row = np.nonzero(ok)[0][t]
        near = np.hypot(*(pts[d] - self._centre[row]).T) - self._radius[row] < FLIP
        a, b, c, d = a[near], b[near], c[near], d[near]
        flips = np.concatenate([np.column_stack([a, d, c]), np.column_stack([d, b, c])])
        fk, first = np.unique(_triangle_keys(flips), return_index=True)
        flips = flips[first[~_within(np.sort(self._keys), fk)]]
        keep = _any3(mark[self._pool]) & (self._stale < STALE)
        if not keep.all():
            self._keep(keep)
        if flips.size:
            self._append(flips)

    def _append(self, tris: np.ndarray) -> np.ndarray:
        """Add triangles ``tris`` to the pool (looked up at their first
        check); returns their pool ids."""
        k0, k = self._pool.shape[0], tris.shape[0]
        self._pool = np.concatenate([self._pool, tris])
        self._anchor = np.concatenate([self._anchor, np.zeros((k, 2))])
        self._far = np.concatenate([self._far, np.full(k, -np.inf)])
        self._stale = np.concatenate([self._stale, np.zeros(k, np.int64)])
        self._centre = np.concatenate([self._centre, np.zeros((k, 2))])
        self._radius = np.concatenate([self._radius, np.zeros(k)])
        self._keys = np.concatenate([self._keys, _triangle_keys(tris)])
        return np.arange(k0, k0 + k)

    def _keep(self, keep: np.ndarray) -> None:
        """Keep the pool triangles where ``keep`` (and their listed points)."""
        self._pool, self._anchor, self._far, self._stale, self._centre, self._radius, self._keys = (
            a[keep] for a in (self._pool, self._anchor, self._far, self._stale, self._centre,
                              self._radius, self._keys))
        new = np.cumsum(keep) - 1
        sel = keep[self._nrow]
        self._nid, self._nrow = self._nid[sel], new[self._nrow[sel]]


class _Peeled(NamedTuple):
    """Peeled triangles (:func:`_peel`): edges ``ea`` -> ``eb`` (T, 3) as
    indices of the points (edge k opposite vertex k, counter-clockwise),
    ``keep`` (T,), ``outside`` (T, 3: the edge faces the hull or a removed
    triangle), ``missing`` (T, 3: neither a hull edge nor one with a
    triangle on its other side in the set)."""

    ea: np.ndarray
    eb: np.ndarray
    keep: np.ndarray
    outside: np.ndarray
    missing: np.ndarray


def _peel(pts: np.ndarray, rad: np.ndarray, ptype: np.ndarray, gap: float, n: int,
          tris: np.ndarray, across: np.ndarray, hull: np.ndarray) -> _Peeled:
    """Peel triangles ``tris`` (T, 3, counter-clockwise) from the outside:
    ``across`` (T, 3) the edge on the other side of edge k (opposite vertex
    k), 3 u + k' for edge k' of triangle u, or -1; ``hull`` (T, 3) True for
    hull edges: a triangle is removed while one of its open edges faces the
    hull or a removed triangle."""
    ea = tris[:, [1, 2, 0]]
    eb = tris[:, [2, 0, 1]]
    open_ = _open(pts, rad, ptype, gap, n, ea, eb)
    face = across >= 0
    nbc = np.where(face, across // 3, tris.shape[0])  # one past the end, marked removed: never a candidate
    # the neighbour across edge k that removing the triangle exposes: its own edge there is open
    exposed = np.where(face & open_.ravel()[across], nbc, tris.shape[0])
    removed_ = np.zeros(tris.shape[0] + 1, bool)
    removed_[-1] = True
    # remove a wave at a time; only the neighbours exposed by the last wave can
    # join the next (the same least fixed point as sweeping all triangles)
    new = np.nonzero(_any3(hull & open_))[0]
    while new.size:
        removed_[new] = True
        wave = np.zeros(tris.shape[0] + 1, bool)
        wave[exposed[new]] = True
        new = np.nonzero(wave > removed_)[0]
    removed = removed_[:-1]
    outside = hull | (face & removed_[nbc])
    return _Peeled(ea, eb, ~removed, outside, ~face & ~hull)


def _open(pts: np.ndarray, rad: np.ndarray, ptype: np.ndarray, gap: float, n: int,
          ea: np.ndarray, eb: np.ndarray) -> np.ndarray:
    """True for the open edges ``ea`` -> ``eb``: np.hypot of the edge less
    the two radii ``rad`` above ``gap``, never along one platen (points n..
    of one ``ptype``).  The (faster) square root decides but where its
    rounding and hypot's could differ (within 1e-12 of the magnitudes)."""
    dx, dy = pts[eb, 0] - pts[ea, 0], pts[eb, 1] - pts[ea, 1]
    ra, rb = rad[ea], rad[eb]
    length = np.sqrt(dx * dx + dy * dy)
    over = length - ra - rb - gap
    open_ = over > 0.0
    near = np.abs(over) <= 1e-12 * (length + ra + rb + abs(gap))
    open_[near] = np.hypot(dx[near], dy[near]) - ra[near] - rb[near] > gap
    return open_ & ~((ea >= n) & (eb >= n) & (ptype[ea] == ptype[eb]))


def _across(nb: np.ndarray) -> np.ndarray:
    """For neighbours ``nb`` (T, 3: neighbour k opposite vertex k, -1 none)
    the edge across each edge, 3 u + k' for edge k' of neighbour u (-1 none:
    :func:`_peel`'s ``across``)."""
    face = nb >= 0
    back = np.argmax(nb[np.where(face, nb, 0)] == np.arange(nb.shape[0])[:, None, None], axis=2)
    return np.where(face, 3 * nb + back, -1)


def _counter_clockwise(pts: np.ndarray, s: np.ndarray, nb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangles ``s`` (T, 3) and their neighbours ``nb`` (neighbour k
    opposite vertex k) reordered counter-clockwise."""
    s, nb = s.astype(np.int64), nb.astype(np.int64)
    p0, p1, p2 = pts[s[:, 0]], pts[s[:, 1]], pts[s[:, 2]]
    cr = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0])
    flip = cr < 0
    s[flip, 1], s[flip, 2] = s[flip, 2].copy(), s[flip, 1].copy()
    nb[flip, 1], nb[flip, 2] = nb[flip, 2].copy(), nb[flip, 1].copy()
    return s, nb


def _row_triangles(n: int, rows: tuple[int, int]) -> np.ndarray:
    """The triangles of three consecutive platen points odd, even, odd
    (counter-clockwise; points n.. the bottom row, n + nqb.. the top one).
    With the odd points PLATEN_ZIG outside the platen surface and the even
    one on it, the circumcircle lies beyond the surface (it meets it only at
    the even point) and the platen's other points lie outside it, so these
    are Delaunay triangles while every disk centre lies strictly between the
    platens; all their edges run along one platen (never open)."""
    nqb, nqt = rows
    i = np.arange(2, nqb - 1, 2)
    j = np.arange(2, nqt - 1, 2)
    return np.concatenate([n + np.column_stack([i - 1, i + 1, i]),
                           n + nqb + np.column_stack([j + 1, j - 1, j])]).astype(np.int64)


def _is_row_triangle(tris: np.ndarray, n: int, rows: tuple[int, int]) -> np.ndarray:
    """True for the triangles of :func:`_row_triangles` among ``tris``."""
    nqb = rows[0]
    s = np.sort(tris, axis=1)
    one_row = (s[:, 0] >= n) & ((s[:, 2] < n + nqb) | (s[:, 0] >= n + nqb))
    local = s[:, 1] - np.where(s[:, 1] < n + nqb, n, n + nqb)
    return one_row & (s[:, 0] + 1 == s[:, 1]) & (s[:, 1] + 1 == s[:, 2]) & (local % 2 == 0)


def _inside(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Signed distances (P, E) of points ``p`` (P, 2) from the line of each
    edge q_k -> q_k+1 of the counter-clockwise polygon ``q`` (E, 2),
    positive inside."""
    e = np.roll(q, -1, axis=0) - q
    return (p @ np.stack([-e[:, 1], e[:, 0]]) + (q[:, 0] * e[:, 1] - q[:, 1] * e[:, 0])) / np.hypot(
        e[:, 0], e[:, 1])


def _any3(b: np.ndarray) -> np.ndarray:
    """Row-wise any of a (K, 3) boolean array (faster than ``any(axis=1)``)."""
    return b[:, 0] | b[:, 1] | b[:, 2]


def _within(sorted_keys: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """True for each of ``keys`` that is in ``sorted_keys`` (sorted)."""
    if sorted_keys.size == 0:
        return np.zeros(keys.shape, bool)
    at = np.minimum(np.searchsorted(sorted_keys, keys), sorted_keys.size - 1)
    return sorted_keys[at] == keys


def _triangle_keys(tris: np.ndarray) -> np.ndarray:
    """One integer per triangle (of fewer than 2**20 points), whatever its vertex order."""
    s = np.sort(tris, axis=1)
    return (s[:, 0] << 40) | (s[:, 1] << 20) | s[:, 2]
