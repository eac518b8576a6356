"""The spring contact law: the model's linear contact springs in the DEM.

Internal units (:mod:`dem._units`).  For a disk pair (i, j) with unit
normal n from i to j, t = (-n_y, n_x), overlap delta = r_i + r_j - |x_j - x_i|
> 0, and the force f = f^n n + f^t t that j exerts on i (the paper's sign:
compression f^n < 0):

* normal, the paper's (2.2) with f_initial carried by the overlap:
  ``f^n = min(-kn delta + c_n v_n, 0)``, v_n = (v_j - v_i).n = -d(delta)/dt,
  ``c_n = 2 zeta sqrt(m_eff kn)``, m_eff = m_i m_j / (m_i + m_j): no tension
  (a contact whose spring plus dashpot would pull carries no force at all);
* tangential, the paper's (2.5) applied incrementally: the spring
  displacement ``u_s`` (the paper's Delta u^t, j's contact point relative
  to i's, along t) grows by ``v_t dt``, ``v_t = (v_j - v_i).t - l_i omega_i
  - l_j omega_j`` (l = r - delta / 2, centre to contact point); trial
  ``f^t = kt u_s + c_t v_t``, ``c_t = 2 zeta sqrt(m_eff kt)`` (without it
  the rocking modes of the tangential springs ring undamped); if
  ``|f^t| >= mu |f^n|`` the contact slides (gross slip, GS+ / GS- by the sign
  of f^t), ``f^t = sign mu |f^n|`` and the spring is reset to the cap,
  ``u_s = f^t / kt``; the spring is dropped when the pair separates;
* rolling (``ms_gs``, the model's (2.11)-(2.12)): the relative rotation
  ``phi`` = integral of (omega_j - omega_i) dt since the contact formed;
  moment on i ``M = k phi`` (-M on j), k = k_MS while the contact sticks,
  k_GS while it slides, plus a viscous part, optionally capped at
  ``eta R_eff |f^n|`` (``ms_gs_capped``, the spring reset to the cap).
  With omega smooth, phi = 2R kappa.n to first order (omega_j - omega_i =
  2R n.grad(omega) for a pair at distance 2R), so M = 2 k R kappa.n is the
  model's M with the same k (N m / rad here, N m in the model), and M acts
  on the particle at whose centre n starts, resisting the relative rotation.

Disk-boundary contacts (platens, lateral walls, compaction walls) obey the
same normal and tangential laws against the flat surface of the boundary
body (m_eff = m_i, the surface does not rotate); their friction is given
per boundary body.

The forces are evaluated at the positions the engine reaches in the step
they are applied in, ``x + v dt`` (pymunk advances positions with the old
velocity first, then velocities with the applied force): that makes the
pair (pymunk, this law) the symplectic Euler scheme, whose energy error
stays bounded; forces at ``x`` would be the explicit Euler scheme, which
gains energy at every collision.

Candidate pairs come from a Verlet list: ``scipy.spatial.cKDTree`` pairs
within r_i + r_j + skin, rebuilt when a disk has moved more than skin / 2
since the last build.  The list is a superset of the contacts, so results
do not depend on the skin or on when the list is rebuilt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ._config import BiaxialConfig
from ._engine import Contacts, Engine
from ._units import Units

__all__ = ["SpringLaw", "Surface", "NeighbourList", "NEIGHBOUR_SKIN", "make_spring_law"]

NEIGHBOUR_SKIN = 0.2  # Verlet skin, internal length units (mean diameters)
_EXTRA = ("delta", "us", "fn_dashpot", "ft_dashpot", "slide")  # per-contact outputs
_PER_CONTACT = ("i", "j", "fn", "ft", "lev_i") + _EXTRA  # gathered from pairs and surfaces


class NeighbourList:
    """Candidate disk pairs (i < j, sorted by i * n_bodies + j), a Verlet list.

    >>> nl = NeighbourList(np.array([0.5, 0.5, 0.5]), n_bodies=3, skin=0.2)
    >>> x = np.array([[0.0, 1.1, 5.0], [0.0, 0.0, 0.0]])
    >>> rebuilt = nl.update(x); nl.i.tolist(), nl.j.tolist(), rebuilt
    ([0], [1], True)
    >>> nl.update(x + 0.05)  # every disk moved less than skin / 2
    False
    """

    def __init__(self, radii: np.ndarray, n_bodies: int, skin: float) -> None:
        self.radii = np.asarray(radii, float)
        self.n_bodies = int(n_bodies)
        self.skin = float(skin)
        self.i = np.zeros(0, np.int64)
        self.j = np.zeros(0, np.int64)
        self.key = np.zeros(0, np.int64)
        self._ref: np.ndarray | None = None
        self.builds = 0

    def update(self, x: np.ndarray) -> bool:
        """Rebuild for disk centres ``x`` (2, N) if needed; True if rebuilt."""
        if self._ref is not None:
            d = x - self._ref
            if float(np.max(d[0] * d[0] + d[1] * d[1], initial=0.0)) <= (0.5 * self.skin) ** 2:
                return False
        r = self.radii
        pts = np.ascontiguousarray(x.T)
        pairs = cKDTree(pts).query_pairs(2.0 * float(r.max()) + self.skin, output_type="ndarray")
        i, j = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
        dx = pts[j] - pts[i]
        near = np.hypot(dx[:, 0], dx[:, 1]) < r[i] + r[j] + self.skin
        i, j = i[near], j[near]
        key = i * self.n_bodies + j
        o = np.argsort(key)
        self.i, self.j, self.key = i[o], j[o], key[o]
        self._ref = x.copy()
        self.builds += 1
        return True


@dataclass(frozen=True)
class Surface:
    """The flat surface of a boundary body: body index, axis (0: x, a
    vertical wall; 1: y, a platen), side (+1: the body lies below / left of
    the disks, the surface faces +axis), offset from the body's centre line
    to its surface (the segment's radius), and friction mu."""

    body: int
    axis: int
    side: int
    offset: float
    mu: float


class SpringLaw:
    """Contact forces of the spring law for all disks at once (numpy).

    Parameters
    ----------
    radii, mass, moment : (N,) float
        Disk radii, masses and moments of inertia (internal units).
    n_bodies : int
        Disks plus boundary bodies.
    kn, kt : float
        Normal and tangential stiffness (internal units, kn / p).
    mu : float
        Disk-disk friction coefficient.
    zeta : float
        Normal damping ratio.
    dt : float
        Time step.
    surfaces : list of Surface
        The boundary bodies the disks touch.
    rolling : dict or None
        ``{"k_ms", "k_gs", "damping", "eta"}`` of the ``ms_gs`` rolling law
        (internal units; eta None: no cap), or None.

    Examples
    --------
    Two unit-mass disks of radius 0.5 overlapping by 0.01, at rest:
    f^n = -kn delta on disk 0 (the force disk 1 exerts), +kn delta on disk 1.

    >>> law = SpringLaw(np.array([0.5, 0.5]), np.ones(2), np.full(2, 0.125), 2,
    ...                 kn=100.0, kt=100.0, mu=0.5, zeta=0.0, dt=0.01, surfaces=[])
    >>> x = np.array([[0.0, 0.99], [0.0, 0.0]])
    >>> c, force, torque = law.compute(x, np.zeros((2, 2)), np.zeros(2))
    >>> round(float(c.fn[0]), 12), force[0].round(12).tolist()
    (-1.0, [-1.0, 1.0])
    """

    def __init__(self, radii: np.ndarray, mass: np.ndarray, moment: np.ndarray, n_bodies: int,
                 kn: float, kt: float, mu: float, zeta: float, dt: float,
                 surfaces: list[Surface], rolling: dict | None = None) -> None:
        self.radii = np.asarray(radii, float)
        self.mass = np.asarray(mass, float)
        self.moment = np.asarray(moment, float)
        self.n = self.radii.shape[0]
        self.nb = int(n_bodies)
        self.kn, self.kt, self.mu, self.zeta, self.dt = float(kn), float(kt), float(mu), float(zeta), float(dt)
        self.surfaces = list(surfaces)
        self.rolling = rolling
        self.neighbours = NeighbourList(self.radii, self.nb, NEIGHBOUR_SKIN)
        self._key = np.zeros(0, np.int64)  # candidate pairs the two states below belong to
        self._us = np.zeros(0)  # tangential spring per candidate pair
        self._phi = np.zeros(0)  # relative rotation per candidate pair (ms_gs)
        self._us_wall = np.zeros((len(self.surfaces), self.n))  # per surface and disk
        self._restored: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        #: (k,) the rolling moment on i of the disk-disk contacts of the last
        #: :meth:`compute` (ms_gs; -it on j), in the order of its contacts
        self.last_rolling = np.zeros(0)
        self._cn_wall = 2.0 * self.zeta * np.sqrt(self.mass * self.kn)
        self._ct_wall = 2.0 * self.zeta * np.sqrt(self.mass * self.kt)

    # -- per step -------------------------------------------------------------
    def compute(self, pos: np.ndarray, vel: np.ndarray, omega: np.ndarray
                ) -> tuple[Contacts, np.ndarray, np.ndarray]:
        """Contacts and forces for the next step from the current state.

        ``pos``, ``vel`` (2, B) and ``omega`` (B,) of all bodies (disks
        first).  Returns the contacts at ``pos + vel dt`` (disk-disk ones
        first, each group sorted by key, as :meth:`Engine.contacts`), and
        the force (2, B) and torque (B,) on every body; advances the
        spring states.
        """
        n, dt = self.n, self.dt
        x = pos + vel * dt  # where pymunk puts the bodies before applying the forces
        nl = self.neighbours
        if nl.update(x[:, :n]):
            self._remap(nl.key)
        pp = self._pairs(x, vel, omega)
        wall = self._walls(x, vel, omega)
        parts = [pp] + wall
        cat = {name: np.concatenate([p[name] for p in parts]) for name in _PER_CONTACT}
        cat["n"] = np.hstack([p["n"] for p in parts])
        k = pp["i"].shape[0]
        key = cat["i"] * self.nb + cat["j"]
        if len(wall) > 1:  # boundary contacts in key order, as pymunk's
            o = np.concatenate([np.arange(k), k + np.argsort(key[k:], kind="stable")])
            cat = {name: v.take(o, axis=-1) for name, v in cat.items()}
            key = key[o]
        i, j, nrm, fn, ft, lev_i = (cat[name] for name in ("i", "j", "n", "fn", "ft", "lev_i"))
        t = np.stack([-nrm[1], nrm[0]])
        f = fn * nrm + ft * t
        point = x.take(i, axis=1) + lev_i * nrm
        nbod = self.nb
        force = np.stack([np.bincount(i, weights=f[a], minlength=nbod)
                          - np.bincount(j, weights=f[a], minlength=nbod) for a in (0, 1)])
        # moment of f about i's centre: l_i f^t; of -f about j's centre: l_j f^t
        torque = (np.bincount(i, weights=lev_i * ft, minlength=nbod)
                  + np.bincount(pp["j"], weights=pp["lev_j"] * pp["ft"], minlength=nbod))
        if self.rolling is not None and k:
            m = self._rolling_moment(pp, omega)
            torque += (np.bincount(pp["i"], weights=m, minlength=nbod)
                       - np.bincount(pp["j"], weights=m, minlength=nbod))
            self.last_rolling = m
        elif self.rolling is not None:
            self.last_rolling = np.zeros(0)
        c = Contacts(i=i, j=j, f=f, n=nrm, key=key, n_pp=k, point=point,
                     **{name: cat[name] for name in _EXTRA})
        return c, force, torque

    def _pairs(self, x: np.ndarray, vel: np.ndarray, omega: np.ndarray) -> dict[str, np.ndarray]:
        """Disk-disk contacts among the candidates; updates the springs."""
        nl, r = self.neighbours, self.radii
        ci, cj = nl.i, nl.j
        dx = x[0].take(cj) - x[0].take(ci)
        dy = x[1].take(cj) - x[1].take(ci)
        dist = np.sqrt(dx * dx + dy * dy)
        delta_all = r.take(ci) + r.take(cj) - dist
        touch = np.flatnonzero(delta_all > 0.0)
        i, j, delta = ci.take(touch), cj.take(touch), delta_all.take(touch)
        inv = 1.0 / dist.take(touch)
        nx, ny = dx.take(touch) * inv, dy.take(touch) * inv
        dvx = vel[0].take(j) - vel[0].take(i)
        dvy = vel[1].take(j) - vel[1].take(i)
        mi, mj = self.mass.take(i), self.mass.take(j)
        m_eff = mi * mj / (mi + mj)
        cn = 2.0 * self.zeta * np.sqrt(self.kn * m_eff)
        ct = 2.0 * self.zeta * np.sqrt(self.kt * m_eff)
        lev_i, lev_j = r.take(i) - 0.5 * delta, r.take(j) - 0.5 * delta
        vt = -dvx * ny + dvy * nx - lev_i * omega.take(i) - lev_j * omega.take(j)
        fn, fd = self._normal(delta, dvx * nx + dvy * ny, cn)
        ft, us, ftd, slide = self._tangential(self._us.take(touch), vt, ct, fn, self.mu)
        us_all = np.zeros(ci.shape[0])
        us_all[touch] = us
        self._us = us_all
        return {"i": i, "j": j, "n": np.stack([nx, ny]), "fn": fn, "ft": ft, "delta": delta,
                "us": us, "fn_dashpot": fd, "ft_dashpot": ftd, "slide": slide, "lev_i": lev_i,
                "lev_j": lev_j, "touch": touch}

    def _walls(self, x: np.ndarray, vel: np.ndarray, omega: np.ndarray) -> list[dict[str, np.ndarray]]:
        """Disk-surface contacts of every boundary surface; updates their springs."""
        n, r = self.n, self.radii
        out = []
        for w, s in enumerate(self.surfaces):  # a few surfaces, vectorised over disks
            a = s.axis
            surf = x[a, s.body] + s.side * s.offset
            delta_all = r - s.side * (x[a, :n] - surf)
            touch = np.flatnonzero(delta_all > 0.0)
            delta = delta_all.take(touch)
            nvec = np.zeros((2, touch.shape[0]))
            nvec[a] = -float(s.side)  # from the disk to the surface
            t_a = 1 - a  # the tangent t = (-n_y, n_x) has one non-zero component
            t_sign = float(s.side) if a == 1 else -float(s.side)
            dv = vel[:, s.body][:, None] - vel[:, touch]
            lev = r.take(touch) - 0.5 * delta
            vt = t_sign * dv[t_a] - lev * omega.take(touch)
            fn, fd = self._normal(delta, -float(s.side) * dv[a], self._cn_wall.take(touch))
            ft, us, ftd, slide = self._tangential(self._us_wall[w].take(touch), vt,
                                                  self._ct_wall.take(touch), fn, s.mu)
            self._us_wall[w] = 0.0
            self._us_wall[w, touch] = us
            out.append({"i": touch.astype(np.int64), "j": np.full(touch.shape[0], s.body, np.int64),
                        "n": nvec, "fn": fn, "ft": ft, "delta": delta, "us": us, "fn_dashpot": fd,
                        "ft_dashpot": ftd, "slide": slide, "lev_i": lev})
        return out

    def _normal(self, delta: np.ndarray, vn: np.ndarray, cn: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(f^n, its dashpot part): min(-kn delta + c_n v_n, 0), no tension."""
        spring = -self.kn * delta
        fn = np.minimum(spring + cn * vn, 0.0)
        return fn, fn - spring

    def _tangential(self, us_old: np.ndarray, vt: np.ndarray, ct: np.ndarray, fn: np.ndarray,
                    mu: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(f^t, spring displacement u_s, dashpot part of f^t, sliding): trial
        u_s = u_s_old + v_t dt, f^t = kt u_s + c_t v_t below the cap mu |f^n|;
        at or above it f^t = sign mu |f^n|, u_s = f^t / kt and no dashpot
        part (the paper's (2.5)).  No contact (f^n = 0) or mu = 0: nothing."""
        trial_us = us_old + vt * self.dt
        damp = ct * vt
        trial = self.kt * trial_us + damp
        cap = mu * np.abs(fn)
        slide = (np.abs(trial) >= cap) & (fn < 0.0) & (mu > 0.0)
        ft = np.where(slide, np.copysign(cap, trial), trial)
        us = np.where(slide, ft / self.kt, trial_us)
        damp = np.where(slide, 0.0, damp)
        if mu == 0.0:
            zero = np.zeros_like(trial)
            return zero, zero, zero, slide
        open_ = fn >= 0.0
        return (np.where(open_, 0.0, ft), np.where(open_, 0.0, us), np.where(open_, 0.0, damp),
                slide)

    def _rolling_moment(self, pp: dict[str, np.ndarray], omega: np.ndarray) -> np.ndarray:
        """Moment on i (-M on j) of the ms_gs law for the disk-disk contacts."""
        rp = self.rolling
        assert rp is not None                   # called only with a rolling law
        i, j = pp["i"], pp["j"]
        w_rel = omega.take(j) - omega.take(i)
        phi = self._phi.take(pp["touch"]) + w_rel * self.dt
        k = np.where(pp["slide"], rp["k_gs"], rp["k_ms"])
        m_spring = k * phi
        ii, ij = self.moment.take(i), self.moment.take(j)
        damp = 2.0 * rp["damping"] * np.sqrt(rp["k_ms"] * ii * ij / (ii + ij)) * w_rel
        m = m_spring + damp
        if rp["eta"] is not None:
            ri, rj = self.radii.take(i), self.radii.take(j)
            cap = rp["eta"] * ri * rj / (ri + rj) * np.abs(pp["fn"])
            m_spring = np.minimum(np.maximum(m_spring, -cap), cap)
            phi = np.where(k > 0, m_spring / np.where(k > 0, k, 1.0), phi)
            m = np.minimum(np.maximum(m_spring + damp, -cap), cap)
        phi = np.where(pp["fn"] < 0.0, phi, 0.0)
        m = np.where(pp["fn"] < 0.0, m, 0.0)
        phi_all = np.zeros(self.neighbours.i.shape[0])
        phi_all[pp["touch"]] = phi
        self._phi = phi_all
        return m

    def _remap(self, new_key: np.ndarray) -> None:
        """Carry the pair springs over to a new candidate list (by key)."""
        if self._restored is not None:
            old_key, us, phi = self._restored
            self._restored = None
        else:
            old_key, us, phi = self._key, self._us, self._phi
        self._us, self._phi = _carry(old_key, us, new_key), _carry(old_key, phi, new_key)
        self._key = new_key

    # -- checkpoint ---------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """The spring states (internal units) for a checkpoint."""
        if self._restored is not None:  # restored, not stepped since
            keys, us, phi = self._restored
        else:
            live = (self._us != 0.0) | (self._phi != 0.0)
            keys, us, phi = self._key[live], self._us[live], self._phi[live]
        return {"spring_keys": keys, "spring_us": us, "spring_phi": phi,
                "spring_us_wall": self._us_wall.copy()}

    def set_state(self, st: dict[str, np.ndarray]) -> None:
        """Restore from :meth:`state` (pairs matched at the next list build)."""
        self._restored = (np.asarray(st["spring_keys"], np.int64), np.asarray(st["spring_us"], float),
                          np.asarray(st["spring_phi"], float))
        self._us_wall = np.asarray(st["spring_us_wall"], float).copy()


def _carry(old_key: np.ndarray, old: np.ndarray, new_key: np.ndarray) -> np.ndarray:
    """Values of ``old`` (by sorted ``old_key``) at ``new_key``; 0 where new."""
    out = np.zeros(new_key.shape[0])
    if old_key.shape[0] == 0 or old.shape[0] != old_key.shape[0]:
        return out
    pos = np.minimum(np.searchsorted(old_key, new_key), old_key.shape[0] - 1)
    hit = old_key.take(pos) == new_key
    out[hit] = old.take(pos[hit])
    return out



def make_spring_law(config: BiaxialConfig, engine: Engine, surfaces: list[Surface], mu: float,
                    rolling: bool) -> SpringLaw:
    """The spring law of a :class:`dem.BiaxialConfig` for the bodies of an
    :class:`Engine` (internal units: stiffness / confining pressure, torque
    per F0 L0); ``rolling``: include the ``ms_gs`` rolling law if configured."""
    u = Units.from_si(config.radius, config.density, config.confining_pressure)
    roll = None
    if rolling and config.rolling in ("ms_gs", "ms_gs_capped"):
        roll = {"k_ms": config.k_ms / u.torque, "k_gs": config.k_gs / u.torque,
                "damping": config.rolling_damping,
                "eta": config.rolling_eta if config.rolling == "ms_gs_capped" else None}
    p = config.confining_pressure
    return SpringLaw(engine.radii, engine.mass, engine.moment, engine.n_bodies,
                     kn=config.kn / p, kt=config.kt / p, mu=mu, zeta=config.normal_damping,
                     dt=engine.dt, surfaces=surfaces, rolling=roll)
