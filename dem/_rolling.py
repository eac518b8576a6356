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
        self.last_capped = np.zeros(0, dtype=bool)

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
        if key.shape[0] == 0:
            self.keys, self.m = key.copy(), np.zeros(0)
            return np.zeros(0), np.zeros(n)
        m_old = np.zeros(key.shape[0])
        if self.keys.shape[0]:
            pos = np.searchsorted(self.keys, key)
            pos = np.minimum(pos, self.keys.shape[0] - 1)
            hit = self.keys[pos] == key
            m_old[hit] = self.m[pos[hit]]
        ri, rj = self.radii[i], self.radii[j]
        r_eff = ri * rj / (ri + rj)
        cap = self.eta * r_eff * np.abs(fn)
        w_rel = omega[j] - omega[i]
        m_spring = np.clip(m_old + self.k * w_rel * self.dt, -cap, cap)
        if self.zeta > 0.0:
            ii, ij = self.moment[i], self.moment[j]
            c = 2.0 * self.zeta * np.sqrt(self.k * ii * ij / (ii + ij))
            m_tot = np.clip(m_spring + c * w_rel, -cap, cap)
        else:
            m_tot = m_spring
        self.keys = key.copy()
        self.m = m_spring
        self.last_capped = np.abs(m_spring) >= cap * (1.0 - 1e-12)
        torque = np.bincount(i, weights=m_tot, minlength=n) - np.bincount(j, weights=m_tot, minlength=n)
        return m_tot, torque

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(keys, spring moments) for a checkpoint."""
        return self.keys.copy(), self.m.copy()

    def set_state(self, keys: np.ndarray, m: np.ndarray) -> None:
        """Restore from :meth:`state`."""
        self.keys = np.asarray(keys, dtype=np.int64).copy()
        self.m = np.asarray(m, dtype=float).copy()
