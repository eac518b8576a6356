"""Elastic-perfectly-plastic rolling resistance, vectorised over contacts.

For a disk pair (i, j) in contact the spring moment M (acting on i; -M acts
on j) grows with the relative rotation, dM = k_r (omega_j - omega_i) dt,
and is capped at |M| <= eta R_eff |f_n| with R_eff = r_i r_j / (r_i + r_j)
and f_n the normal force of the previous step.  A viscous part
c (omega_j - omega_i), c = 2 zeta sqrt(k_r I_red), is added and the total
is capped likewise.  Two disks rotating together are not resisted
(objective).  Spring state is keyed by the pair and dropped when the
contact opens.
"""

from __future__ import annotations

import numpy as np

__all__ = ["RollingSpring"]


class RollingSpring:
    """State and update of the rolling springs of all disk-disk contacts.

    Parameters
    ----------
    radii : (N,) float
        Disk radii (internal units).
    moment : (N,) float
        Disk moments of inertia (internal units).
    stiffness : float
        k_r, internal torque units per radian.
    eta : float
        Cap coefficient.
    damping : float
        Damping ratio zeta (fraction of critical).
    dt : float
        Time step.

    Examples
    --------
    Disk 1 spins relative to disk 0 at unit rate; the moment on disk 0
    grows by k_r dt per step until the cap eta R_eff |f_n|:

    >>> import numpy as np
    >>> rs = RollingSpring(np.array([0.5, 0.5]), np.array([0.1, 0.1]),
    ...                    stiffness=1.0, eta=1.0, damping=0.0, dt=0.1)
    >>> key, i, j = np.array([1]), np.array([0]), np.array([1])
    >>> fn = np.array([-1.0])
    >>> omega = np.array([0.0, 1.0])
    >>> [round(float(rs.update(key, i, j, fn, omega)[0][0]), 6) for _ in range(3)]
    [0.1, 0.2, 0.25]
    """

    def __init__(self, radii: np.ndarray, moment: np.ndarray, stiffness: float,
                 eta: float, damping: float, dt: float) -> None:
        self.radii = np.asarray(radii, float)
        self.moment = np.asarray(moment, float)
        self.k = float(stiffness)
        self.eta = float(eta)
        self.zeta = float(damping)
        self.dt = float(dt)
        self.keys = np.zeros(0, dtype=np.int64)
        self.m = np.zeros(0)
        self.coef: np.ndarray | None = np.zeros((2, 0))  # per-pair constants, see _pair_constants

    def update(self, key: np.ndarray, i: np.ndarray, j: np.ndarray,
               fn: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance the springs of the current disk-disk contacts.

        Parameters
        ----------
        key : (C,) int64, sorted ascending
            Pair keys (i * n_bodies + j).
        i, j : (C,) int64
            Disk indices.
        fn : (C,) float
            Normal forces of the last step (< 0 in compression).
        omega : (N,) float
            Angular velocities of the disks.

        Returns
        -------
        moment_on_i : (C,) float
            Total rolling moment on i (-moment on j).
        torque : (N,) float
            Per-disk torque, summed over contacts in key order.
        """
        n = self.radii.shape[0]
        nc = key.shape[0]
        if nc == 0:
            self.keys, self.m, self.coef = key.copy(), np.zeros(0), np.zeros((2, 0))
            return np.zeros(0), np.zeros(n)
        if self.keys.shape[0]:
            pos = np.minimum(np.searchsorted(self.keys, key), self.keys.shape[0] - 1)
            new = np.flatnonzero(self.keys.take(pos) != key)  # contacts that just closed
            m_old = self.m.take(pos)
            m_old[new] = 0.0  # no spring yet
        else:
            pos, new, m_old = None, np.arange(nc), np.zeros(nc)
        if self.coef is None or pos is None:  # restored from a checkpoint, or no springs
            coef = self._pair_constants(i, j)
        else:
            coef = self.coef.take(pos, axis=1)
            if new.shape[0]:
                coef[:, new] = self._pair_constants(i[new], j[new])
        cap = coef[0] * np.abs(fn)
        w_rel = omega.take(j) - omega.take(i)
        m_spring = _clamp(m_old + (self.k * self.dt) * w_rel, cap)
        m_tot = _clamp(m_spring + coef[1] * w_rel, cap) if self.zeta > 0.0 else m_spring
        self.keys, self.m, self.coef = key.copy(), m_spring, coef
        torque = np.bincount(i, weights=m_tot, minlength=n) - np.bincount(j, weights=m_tot, minlength=n)
        return m_tot, torque

    def _pair_constants(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """(2, C): the cap per unit |f_n|, eta R_eff, and the damping
        coefficient c = 2 zeta sqrt(k_r I_i I_j / (I_i + I_j)) of pairs (i, j)."""
        ri, rj = self.radii[i], self.radii[j]
        ii, ij = self.moment[i], self.moment[j]
        return np.stack([self.eta * ri * rj / (ri + rj),
                         2.0 * self.zeta * np.sqrt(self.k * ii * ij / (ii + ij))])

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(keys, spring moments) for a checkpoint."""
        return self.keys.copy(), self.m.copy()

    def set_state(self, keys: np.ndarray, m: np.ndarray) -> None:
        """Restore from :meth:`state`."""
        self.keys = np.asarray(keys, dtype=np.int64).copy()
        self.m = np.asarray(m, dtype=float).copy()
        self.coef = None  # pairs unknown: recomputed at the next update


def _clamp(x: np.ndarray, cap: np.ndarray) -> np.ndarray:
    """x clipped to [-cap, cap] (cap >= 0; np.clip is slower here)."""
    return np.minimum(np.maximum(x, -cap), cap)
