"""Which particles of a DEM snapshot a measure sees (the region of a
:class:`compare.Sample`, :func:`compare.dem_sample`).

A snapshot is anything with ``particles``, ``contacts`` and ``boundary`` as
documented in :class:`dem.Snapshot`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

import dem

__all__ = ["region_mask", "ids_to_index", "DEFAULT_EXCLUDE"]

#: default boundary layer excluded from a region, in mean particle diameters
DEFAULT_EXCLUDE = 2.0


def ids_to_index(ids: np.ndarray, query: np.ndarray, what: str) -> np.ndarray:
    """Row index in ``ids`` of each id in ``query``; unknown ids raise."""
    order = np.argsort(ids, kind="stable")
    pos = np.searchsorted(ids[order], query)
    pos = np.clip(pos, 0, max(ids.size - 1, 0))
    ok = ids[order][pos] == query if ids.size else np.zeros(query.shape, bool)
    if not np.all(ok):
        bad = np.unique(query[~ok])[:5].tolist()
        raise ValueError(f"{what} has ids {bad} that are not particle ids")
    return order[pos]


def region_mask(snapshot: dem.Snapshot, particles: ArrayLike | None = None,
                exclude: float = DEFAULT_EXCLUDE) -> np.ndarray:
    """Boolean mask (N,) over ``snapshot.particles`` rows: the region a measure sees.

    ``particles``: None (all disks), a boolean mask (N,) in the row order of
    ``snapshot.particles``, or a sequence of particle ids.

    ``exclude`` (mean particle diameters d̄ = 2⟨r⟩, ≥ 0): boundary layer
    removed from that selection, using whatever ``snapshot.boundary`` holds:

    * platens (``y_bottom``, ``y_top``, m) and lateral walls (``x_left``,
      ``x_right``, m): disks whose centre is closer than ``exclude`` d̄ to the
      surface;
    * flexible membrane (``membrane_ids``): the membrane disks and every disk
      k with min_m (|x_k − x_m| + r_m) < ``exclude`` d̄, i.e. whose centre is
      within ``exclude`` d̄ of the outer surface of a membrane disk m.  At the
      default 2 d̄ this removes the membrane disks and the disks touching them
      (|x_k − x_m| + r_m ≈ 1.5 d̄), not the next layer (≈ 2.2–2.5 d̄): about two
      layers, like the platen rule.

    ``exclude = 0`` removes nothing (the whole specimen, as in the run's
    ``history.csv``).  A snapshot without boundary entries (synthetic data)
    has nothing to exclude.

    >>> import pandas as pd, dem
    >>> p = pd.DataFrame({"id": [0, 1, 2], "x": 0.0, "y": [0.005, 0.05, 0.095],
    ...                   "r": 0.005, "theta_p": 0.0, "vx": 0.0, "vy": 0.0, "spin": 0.0})
    >>> c = pd.DataFrame(columns=["i", "j", "cx", "cy", "nx", "ny", "fn", "ft"])
    >>> s = dem.Snapshot.from_frames(p, c, {"y_bottom": 0.0, "y_top": 0.1})
    >>> region_mask(s).tolist(), region_mask(s, exclude=0).tolist()
    ([False, True, False], [True, True, True])
    """
    P = snapshot.particles
    n = len(P)
    ids = P["id"].to_numpy()
    if particles is None:
        mask = np.ones(n, dtype=bool)
    else:
        sel = np.asarray(particles)
        if sel.dtype == bool:
            if sel.shape != (n,):
                raise ValueError(f"particles mask shape = {sel.shape}; expected ({n},)")
            mask = sel.copy()
        else:
            if sel.ndim != 1 or (sel.size and not np.issubdtype(sel.dtype, np.integer)):
                raise ValueError("particles must be None, a boolean mask (N,) or a sequence of integer ids")
            mask = np.zeros(n, dtype=bool)
            mask[ids_to_index(ids, sel.astype(np.int64), "particles")] = True
    exclude = float(exclude)
    if not exclude >= 0:
        raise ValueError(f"exclude = {exclude!r}; expected >= 0 (mean particle diameters)")
    if exclude == 0 or n == 0:
        return mask
    x, y, r = (P[k].to_numpy() for k in ("x", "y", "r"))
    layer = exclude * 2.0 * float(np.mean(r))
    b = snapshot.boundary
    if "y_bottom" in b:
        mask &= y - float(b["y_bottom"]) >= layer
    if "y_top" in b:
        mask &= float(b["y_top"]) - y >= layer
    if "x_left" in b:
        mask &= x - float(b["x_left"]) >= layer
    if "x_right" in b:
        mask &= float(b["x_right"]) - x >= layer
    m_ids = np.asarray(b.get("membrane_ids", []), dtype=np.int64)
    if m_ids.size:
        m = ids_to_index(ids, m_ids, "boundary['membrane_ids']")
        mask[m] = False
        pts = np.column_stack([x, y])
        d = cKDTree(pts[m]).sparse_distance_matrix(cKDTree(pts), layer, output_type="ndarray")
        mask[d["j"][d["v"] + r[m][d["i"]] < layer]] = False
    return mask
