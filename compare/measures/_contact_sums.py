"""Per-disk sums over a DEM snapshot's contacts: the numerators of the
particle stress (1.1) and couple stress (1.2), the one basis of every
coarse-grained stress of compare (the region's :func:`compare.love_weber`,
the strips of :func:`compare.band_profiles`).

A contact row of a :class:`dem.Snapshot` holds the force fn n + ft t that j
exerts on i (t = (−ny, nx)) at the point (cx, cy); it counts for i with f
and for j with −f, a boundary contact (j < 0) for i only.  The lever of a
side is l = x_c − x_p, from the disk's centre to the contact point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..sources._region import ids_to_index

__all__ = ["ContactSums", "contact_sums", "recorded_rolling_moments"]


@dataclass(frozen=True, eq=False)
class ContactSums:
    """Per-disk sums over its contacts (rows of ``snapshot.particles``).

    stress_area (N, 2, 2): Σ_c f_α l_β, N·m; torque (N,): Σ_c l×f, N·m;
    couple_force, couple_roll (N, 2): Σ_c l_α (l×f) and Σ_c l_α M^c, N·m²;
    rolling (N,): Σ_c M^c, N·m.
    """

    stress_area: np.ndarray
    torque: np.ndarray
    couple_force: np.ndarray
    couple_roll: np.ndarray
    rolling: np.ndarray


def contact_sums(snapshot, rolling_moment=None) -> ContactSums:
    """Sums over the contacts of each disk of a snapshot: the numerators of
    the strip stress (1.1) and couple stress (1.2) (see the module text).

    Contacts (dem.Snapshot: force fn n + ft t that j exerts on i,
    t = (−ny, nx), at the point (cx, cy)) count for i with f and for j with
    −f; boundary contacts (j < 0) for i only.  ``rolling_moment`` (C,), N·m:
    the moment on i (−it on j) per contact row; None: the contacts column
    ``mr`` if it is recorded (present and finite), else zero.
    """
    P, C = snapshot.particles, snapshot.contacts
    ids = P["id"].to_numpy()
    n = len(P)
    xp = P[["x", "y"]].to_numpy(dtype=float)
    if rolling_moment is None:
        rolling_moment = recorded_rolling_moments(C)
        if rolling_moment is None:
            rolling_moment = np.zeros(len(C))
    mr = np.asarray(rolling_moment, dtype=float)
    if mr.shape != (len(C),):
        raise ValueError(f"rolling_moment.shape = {mr.shape}; expected ({len(C)},), one per contact row")
    cij = C[["i", "j"]].to_numpy()
    nrm = C[["nx", "ny"]].to_numpy(dtype=float)
    tng = np.column_stack([-nrm[:, 1], nrm[:, 0]])
    f = C["fn"].to_numpy(dtype=float)[:, None] * nrm + C["ft"].to_numpy(dtype=float)[:, None] * tng
    pt = C[["cx", "cy"]].to_numpy(dtype=float)
    ii = ids_to_index(ids, cij[:, 0], "contacts.i")
    pair = cij[:, 1] >= 0
    jj = ids_to_index(ids, cij[pair, 1], "contacts.j")
    # one row per contact side: (disk, lever, force on it, rolling moment on it)
    disk = np.concatenate([ii, jj])
    lev = np.concatenate([pt - xp[ii], pt[pair] - xp[jj]])
    force = np.concatenate([f, -f[pair]])
    roll = np.concatenate([mr, -mr[pair]])
    torque = lev[:, 0] * force[:, 1] - lev[:, 1] * force[:, 0]

    def per_disk(w):
        return np.bincount(disk, weights=w, minlength=n)

    sa = np.stack([np.stack([per_disk(force[:, a] * lev[:, b]) for b in range(2)], -1)
                   for a in range(2)], -2)
    return ContactSums(stress_area=sa, torque=per_disk(torque),
                       couple_force=np.column_stack([per_disk(lev[:, a] * torque) for a in range(2)]),
                       couple_roll=np.column_stack([per_disk(lev[:, a] * roll) for a in range(2)]),
                       rolling=per_disk(roll))



def recorded_rolling_moments(contacts):
    """The contacts column ``mr`` (N·m) if it is recorded, else None: absent,
    or NaN (dem fills it with NaN in runs written before it existed)."""
    if "mr" not in contacts.columns:
        return None
    mr = contacts["mr"].to_numpy(dtype=float)
    return mr if np.isfinite(mr).all() else None
