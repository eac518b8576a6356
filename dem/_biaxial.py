"""The biaxial test itself: platens, lateral boundary, rolling resistance,
per-step bulk physics and the measurements of one output interval.

Internal units (see :mod:`dem._units`): mean diameter 1, 2D density 1,
confining pressure 1.  :class:`Biaxial` converts to SI only in
:meth:`Biaxial.measure` and :meth:`Biaxial.snapshot`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from ._boundary import Membrane
from ._config import BiaxialConfig
from ._engine import SLIDING_TOL, Contacts, Engine, contact_modes, mode_labels
from ._packing import WALL_RADIUS, Packing
from ._rolling import RollingSpring
from ._spring import SpringLaw, Surface, make_spring_law
from ._snapshot import BOUNDARY_IDS, SPRING_COLUMNS, Snapshot
from ._units import Units

__all__ = ["Biaxial", "SimulationError", "SLIDING_TOL"]

MEMBRANE_GAP = 1.0  # membrane enters between two disks with a surface gap > 1 d
# "local": triangulate the band near the last membrane, proven equal to "full"
# (every disk) or else redone in full (dem._boundary.Membrane.detect)
MEMBRANE_DETECTION = "local"
KE_RATIO_MAX = 1e-3  # kinetic energy / (p A) above this: blow-up
# spring law: the contacts store elastic energy of order p / kappa per unit
# area (0.06 p A at kn/p = 46); a collapse of the peak releases a few % of it
# (KE/(p A) = 1.05e-3 measured at N = 4000), which is physics, not a blow-up
KE_RATIO_MAX_SPRING = 1e-2
INERTIAL_MAX = 1e-2
ESCAPE_GAP = 2.0  # a disk detached from the specimen by more than 2 d escaped


class SimulationError(RuntimeError):
    """The simulation went wrong (non-finite values, blow-up, escape, I too high)."""


@dataclass
class _Acc:
    """Sums over the sampled steps of one output interval."""

    steps: int = 0  # samples
    lw: np.ndarray = None  # type: ignore[assignment]
    plat: np.ndarray = None  # type: ignore[assignment]  # (2,) traction on top/bottom: sigma_12, sigma_22
    lat: np.ndarray = None  # type: ignore[assignment]  # (2,) sigma_11, sigma_21
    bnd: np.ndarray = None  # type: ignore[assignment]  # (2, 2) boundary average

    def reset(self) -> None:
        self.steps = 0
        self.lw = np.zeros((2, 2))
        self.bnd = np.zeros((2, 2))
        self.plat = np.zeros(2)
        self.lat = np.zeros(2)


class Biaxial:
    """A specimen between two platens with a lateral boundary.

    Parameters
    ----------
    config : BiaxialConfig
    packing : Packing
        Initial disk positions and radii (SI).
    state : dict or None
        A checkpoint (internal units) to continue from, see :meth:`state`.
    """

    def __init__(self, config: BiaxialConfig, packing: Packing,
                 state: dict[str, np.ndarray] | None = None) -> None:
        self.config = config
        u = Units.from_si(config.radius, config.density, config.confining_pressure)
        self.units = u
        L = u.length
        radii = packing.radii / L
        n = radii.shape[0]
        self.n = n
        if state is None:
            pos = packing.positions / L
            ang = vel = om = None
            box = packing.box / L
            y_bot, y_top = box[2], box[3]
            x_l, x_r = box[0], box[1]
        else:
            pos, ang, vel, om = state["pos"], state["theta_p"], state["vel"], state["spin"]
            y_bot, y_top = float(state["platens"][0]), float(state["platens"][1])
            x_l, x_r = float(state["walls"][0]), float(state["walls"][1])
        self.dt = config.time_step_scaled
        eng = Engine(radii, pos, dt=self.dt, iterations=config.solver_iterations,
                     friction=config.mu, collide=not config.spring,
                     angles=ang, velocities=vel, omegas=om)
        self.engine = eng
        rw = WALL_RADIUS
        w_box = x_r - x_l
        h_box = y_top - y_bot
        half = 2.0 * max(w_box, h_box)
        xc = 0.5 * (x_l + x_r)
        pf = config.platen_friction / math.sqrt(config.mu) if config.mu > 0 else 0.0
        self.mu = config.mu
        self.mu_platen = config.platen_friction
        self.i_bot = eng.add_segment_body((-half, 0), (half, 0), rw, (xc, y_bot - rw), "kinematic",
                                          friction=pf)
        self.i_top = eng.add_segment_body((-half, 0), (half, 0), rw, (xc, y_top + rw), "kinematic",
                                          friction=pf)
        self.flexible = config.lateral_boundary == "flexible"
        if self.flexible:
            self.membrane: Membrane | None = Membrane(radii, pressure=1.0, gap=MEMBRANE_GAP,
                                                         detection=MEMBRANE_DETECTION)
            self.i_left = self.i_right = -1
        else:
            self.membrane = None
            m_wall = float(np.sum(eng.mass)) / 10.0
            yc = 0.5 * (y_bot + y_top)
            self.i_left = eng.add_segment_body((0, -half), (0, half), rw, (x_l - rw, yc), "dynamic", m_wall)
            self.i_right = eng.add_segment_body((0, -half), (0, half), rw, (x_r + rw, yc), "dynamic", m_wall)
            if state is not None:
                wv = state["wall_vel"]
                eng.extra[self.i_left - n].velocity = (float(wv[0]), 0.0)
                eng.extra[self.i_right - n].velocity = (float(wv[1]), 0.0)
        eng.finalize()
        self.nb = eng.n_bodies
        self.law: SpringLaw | None = None
        if config.spring:
            surfaces = [Surface(self.i_bot, 1, 1, rw, self.mu_platen),
                        Surface(self.i_top, 1, -1, rw, self.mu_platen)]
            if not self.flexible:  # frictionless, as under the rigid law
                surfaces += [Surface(self.i_left, 0, 1, rw, 0.0), Surface(self.i_right, 0, -1, rw, 0.0)]
            self.law = make_spring_law(config, eng, surfaces, mu=config.mu, rolling=True)
            if state is not None and "spring_keys" in state:
                self.law.set_state(state)
        self.rolling: RollingSpring | None = None
        if config.rolling == "elastic_plastic":
            k_r = config.rolling_stiffness_resolved / u.torque
            self.rolling = RollingSpring(radii, eng.moment, stiffness=k_r, eta=config.rolling_eta,
                                         damping=config.rolling_damping, dt=self.dt)
            if state is not None and "roll_keys" in state:
                self.rolling.set_state(state["roll_keys"], state["roll_m"])
        self.disk_area = float(np.sum(np.pi * radii ** 2))
        self.radii = radii
        self.step_count = 0 if state is None else int(state["step"])
        self.platen_speed = 0.0
        self._servo = False
        self._contacts = Contacts.empty()
        self._force = np.zeros((2, self.nb))
        self._torque = np.zeros(self.nb)
        self._mforce: np.ndarray | None = None  # membrane force on each disk (2, N), last step
        self._origin = np.zeros(2)
        self._stepped = False  # no contacts read yet (fresh or resumed)
        # (pair keys, rolling moment on i) of the disk-disk contacts of the last step
        self._rolled = (np.zeros(0, np.int64), np.zeros(0))
        self.acc = _Acc()
        self.acc.reset()
        self.s22_ema = -1.0
        self.area = w_box * h_box
        self._refresh_geometry(detect=True)

    # -- kinematics -------------------------------------------------------------
    def set_platen_speed(self, v: float) -> None:
        """Move the platens towards each other at ``v`` each (internal units)."""
        self._servo = False
        self._move_platens(v)

    def _move_platens(self, v: float) -> None:
        self.platen_speed = float(v)
        n = self.n
        self.engine.extra[self.i_bot - n].velocity = (0.0, v)
        self.engine.extra[self.i_top - n].velocity = (0.0, -v)

    def servo_platens(self, v_max: float, target: float = 1.0) -> None:
        """Stress-controlled platens (used while holding): move them at up to
        ``v_max`` each so that the axial stress (exponential moving average
        over about 10 steps) approaches ``-target``; full speed beyond a 10 %
        error.  The stress is sampled every step while servoing."""
        err = (target + self.s22_ema) / target  # > 0: too little compression
        self._servo = True
        self._move_platens(v_max * min(max(err / 0.1, -1.0), 1.0))

    def _refresh_geometry(self, detect: bool, full: bool = True) -> None:
        if full:
            pos, ang, vel, om = self.engine.state()
            self._pos, self._ang, self._vel, self._om = pos, ang, vel, om
        else:
            self._pos, self._om = self.engine.positions_omegas()
        rw = WALL_RADIUS
        pos = self._pos  # (2, B)
        self.y_bot = pos[1, self.i_bot] + rw
        self.y_top = pos[1, self.i_top] - rw
        if self.membrane is not None:      # flexible
            if detect:
                self.membrane.detect(pos, self.y_bot, self.y_top)
                self.area = self.membrane.area
        else:
            self.x_left = pos[0, self.i_left] + rw
            self.x_right = pos[0, self.i_right] - rw
            self.area = (self.x_right - self.x_left) * (self.y_top - self.y_bot)

    @property
    def height(self) -> float:
        return float(self.y_top - self.y_bot)

    @property
    def width(self) -> float:
        """Mean width = area / height (flexible) or the wall gap."""
        if self.flexible:
            return float(self.area / self.height)
        return float(self.x_right - self.x_left)

    # -- one step -----------------------------------------------------------------
    def step(self) -> None:
        """Apply boundary loads and rolling moments, advance one step, and
        add the last step's stresses to the interval's sums (every
        ``stress_sample_every`` steps, and every step while servoing)."""
        n = self.n
        cfg = self.config
        detect = self.flexible and self.step_count % cfg.membrane_update_steps == 0
        law = self.law
        self._refresh_geometry(detect, full=law is not None)  # the spring law needs velocities
        pos, om = self._pos, self._om
        c = self._contacts
        sample = self._servo or self.step_count % cfg.stress_sample_every == 0
        if sample:
            self._origin = pos[:, :n].mean(axis=1)
            self._accumulate(c)
        force = self._force
        torque = self._torque
        force[:] = 0.0
        torque[:] = 0.0
        if self.membrane is not None:      # flexible
            self._mforce, f_entries = self.membrane.forces(pos, self.y_bot, self.y_top)
            force[:, :n] = self._mforce
            if sample:
                lw, bnd, fx_left, fx_right = self.membrane.sums(pos, f_entries, self._origin)
                self.acc.lw += lw / self.area
                self.acc.bnd += bnd / self.area
                self.acc.lat[0] -= (fx_left - fx_right) / (2.0 * self.height)
        else:
            h = self.height
            force[0, self.i_left] = h
            force[0, self.i_right] = -h
        if law is not None:  # contact forces at the positions this step moves to
            c, f_contact, t_contact = law.compute(pos, self._vel, om)
            force += f_contact
            torque += t_contact
            k = c.n_pp
            if self.rolling is not None:
                mr, tq = self.rolling.update(c.key[:k], c.i[:k], c.j[:k], c.fn[:k], om[:n])
                torque[:n] += tq
                self._rolled = (c.key[:k], mr)
            elif law.rolling is not None:
                self._rolled = (c.key[:k], law.last_rolling)
        elif self.rolling is not None and self._stepped:  # (keep restored springs until contacts exist)
            k = c.n_pp  # disk-disk contacts come first
            mr, tq = self.rolling.update(c.key[:k], c.i[:k], c.j[:k], c.fn[:k], om[:n])
            torque[:n] = tq
            self._rolled = (c.key[:k], mr)
        self.engine.set_forces(force, torque)
        if not self.flexible:
            for k in (self.i_left, self.i_right):  # 2 bodies: no tangential motion
                b = self.engine.extra[k - n]
                b.velocity = (b.velocity.x, 0.0)
        self.engine.step()
        self.step_count += 1
        self._stepped = True
        self._contacts = c if law is not None else self.engine.contacts()

    def _accumulate(self, c: Contacts) -> None:
        """Add the stresses of the contacts of the last step to the sums (one
        sample)."""
        a = self.acc
        a.steps += 1
        if c.i.shape[0] == 0:
            return
        pos, f, k = self._pos, c.f, c.n_pp
        # branch vector for disk-disk contacts, centre -> contact point for
        # boundary contacts (the boundary body's "centre" is not a lever)
        l_pp = pos.take(c.j[:k], axis=1) - pos.take(c.i[:k], axis=1)
        ib, jb = c.i[k:], c.j[k:]
        l_b = self.radii.take(ib) * c.n[:, k:]
        fb = f[:, k:]
        a.lw += (f[:, :k] @ l_pp.T + fb @ l_b.T) / self.area
        # boundary average (1/A) sum f (x) (x_c - origin) over boundary contacts
        a.bnd += fb @ (pos.take(ib, axis=1) + l_b - self._origin[:, None]).T / self.area
        w, h = self.width, self.height
        # traction of the platens on the specimen: sigma_{a2} on top, -sigma_{a2} on bottom
        plat = 0.5 * (fb[:, jb == self.i_top].sum(axis=1) - fb[:, jb == self.i_bot].sum(axis=1)) / w
        a.plat += plat
        self.s22_ema = 0.9 * self.s22_ema + 0.1 * float(plat[1])
        if not self.flexible:
            a.lat += 0.5 * (fb[:, jb == self.i_right].sum(axis=1) - fb[:, jb == self.i_left].sum(axis=1)) / h

    # -- checks -------------------------------------------------------------------
    def check(self) -> float:
        """Raise :class:`SimulationError` on non-finite state, kinetic-energy
        blow-up or an escaped disk; return the kinetic-energy ratio KE/(p A)."""
        n = self.n
        self._refresh_geometry(detect=False, full=True)
        pos, vel, om = self._pos[:, :n], self._vel[:, :n], self._om[:n]
        s = self.step_count
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel)) and np.all(np.isfinite(om))):
            k = int(np.nonzero(~(np.isfinite(pos).all(0) & np.isfinite(vel).all(0) & np.isfinite(om)))[0][0])
            raise SimulationError(f"non-finite position or velocity of disk {k} at step {s}")
        ke = self.kinetic_energy()
        ratio = ke / self.area
        limit = KE_RATIO_MAX if self.law is None else KE_RATIO_MAX_SPRING
        if not math.isfinite(ratio) or ratio > limit:
            raise SimulationError(f"kinetic-energy blow-up at step {s}: KE/(p A) = {ratio:.3g} "
                                  f"> {limit:g}")
        y = pos[1]
        tol = 0.5
        out = (y - self.radii < self.y_bot - tol) | (y + self.radii > self.y_top + tol)
        if self.membrane is None:          # not flexible
            x = pos[0]
            out |= (x - self.radii < self.x_left - tol) | (x + self.radii > self.x_right + tol)
        else:
            m = self.membrane
            far = m.detached[m.detached_gap > ESCAPE_GAP]
            out[far] = True
        if out.any():
            k = int(np.nonzero(out)[0][0])
            raise SimulationError(f"disk {k} escaped the specimen at step {s} "
                                  f"(position {pos[:, k].tolist()} in mean diameters)")
        return ratio

    def kinetic_energy(self) -> float:
        """Translational + rotational kinetic energy of the disks (internal)."""
        n = self.n
        e = self.engine
        return 0.5 * float(np.sum(e.mass * np.sum(self._vel[:, :n] ** 2, axis=0))
                           + np.sum(e.moment * self._om[:n] ** 2))

    # -- measurements -------------------------------------------------------------
    def contact_table(self, points: bool = True) -> dict[str, np.ndarray]:
        """All contacts of the last step (internal units): disk-disk and
        boundary ones, plus one membrane contact per loaded disk.  Spring
        law: the contacts the last step applied, at the current positions,
        with their overlap, spring displacement and dashpot part (NaN for
        the rigid law and the membrane), and ``mr`` (:meth:`_rolling_moments`)."""
        n = self.n
        c = self._contacts if self.law is not None else self.engine.contacts(points=points)
        pos = self._pos
        fn, ft = c.fn, c.ft
        keep = fn < 0.0
        i, j = c.i[keep], c.j[keep]
        nrm, fn, ft = c.n[:, keep], fn[keep], ft[keep]
        if points:
            assert c.point is not None          # requested (rigid law) or the spring law's
            pt = c.point[:, keep]
        else:
            pt = pos[:, i] + self.radii[i] * nrm
        jj = j.copy()
        kind = np.full(i.shape[0], "particle", dtype="U13")
        for name, idx in (("platen_bottom", self.i_bot), ("platen_top", self.i_top),
                          ("wall_left", self.i_left), ("wall_right", self.i_right)):
            if idx < 0:
                continue
            sel = j == idx
            jj[sel] = BOUNDARY_IDS[name]
            kind[sel] = name
        mu = np.where(j < n, self.mu, np.where((j == self.i_bot) | (j == self.i_top), self.mu_platen, 0.0))
        if c.slide is None:
            mode, slide = contact_modes(fn, ft, mu)
            spring = {name: np.full(i.shape[0], np.nan) for name in SPRING_COLUMNS}
        else:  # the law's own gross-slip flag
            slide = c.slide[keep]
            mode = mode_labels(slide, ft)
            spring = {name: getattr(c, name)[keep] for name in SPRING_COLUMNS}
        spring["mr"] = self._rolling_moments(c)[keep]
        if self.flexible and self._mforce is not None:
            fm = self._mforce
            mag = np.hypot(fm[0], fm[1])
            ids = np.nonzero(mag > 0)[0]
            nm = -fm[:, ids] / mag[ids]
            i = np.concatenate([i, ids])
            jj = np.concatenate([jj, np.full(ids.shape[0], BOUNDARY_IDS["membrane"])])
            nrm = np.hstack([nrm, nm])
            fn = np.concatenate([fn, -mag[ids]])
            ft = np.concatenate([ft, np.zeros(ids.shape[0])])
            pt = np.hstack([pt, pos[:, ids] + self.radii[ids] * nm])
            mode = np.concatenate([mode, np.full(ids.shape[0], "MS")])
            kind = np.concatenate([kind, np.full(ids.shape[0], "membrane", dtype="U13")])
            spring = {k: np.concatenate([v, np.full(ids.shape[0], 0.0 if k == "mr" else np.nan)])
                      for k, v in spring.items()}
        # vectors "point", "n" are (2, C)
        return {"i": i, "j": jj, "point": pt, "n": nrm, "fn": fn, "ft": ft, "mode": mode,
                "kind": kind, "slide": np.concatenate([slide, np.zeros(len(i) - len(slide), bool)]),
                **spring}

    def _rolling_moments(self, c: Contacts) -> np.ndarray:
        """(C,) the rolling moment on i (internal units, counter-clockwise;
        −it acts on j) that the last step applied at each contact of ``c``:
        the total (spring, viscous part, cap) of the rolling law, matched by
        pair key; 0 for boundary contacts, for pairs that were not in contact
        at the start of the last step (rigid law) and without a rolling law."""
        out = np.zeros(c.i.shape[0])
        keys, m = self._rolled
        k = c.n_pp
        if keys.shape[0] and k:
            order = np.argsort(keys)
            sk, sm = keys[order], m[order]
            pos = np.minimum(np.searchsorted(sk, c.key[:k]), sk.shape[0] - 1)
            hit = sk[pos] == c.key[:k]
            out[:k] = np.where(hit, sm[pos], 0.0)
        return out

    def snapshot(self, meta: dict) -> tuple[Snapshot, dict[str, np.ndarray]]:
        """The current state as an SI :class:`Snapshot` (and the internal
        contact table it was built from)."""
        u = self.units
        n = self.n
        self._refresh_geometry(detect=self.flexible)
        ct = self.contact_table(points=True)
        p = pd.DataFrame({"id": np.arange(n, dtype=np.int64), "x": self._pos[0, :n] * u.length,
                          "y": self._pos[1, :n] * u.length, "r": self.radii * u.length,
                          "theta_p": self._ang[:n], "vx": self._vel[0, :n] * u.velocity,
                          "vy": self._vel[1, :n] * u.velocity, "spin": self._om[:n] / u.time})
        c = pd.DataFrame({"i": ct["i"].astype(np.int64), "j": ct["j"].astype(np.int64),
                          "cx": ct["point"][0] * u.length, "cy": ct["point"][1] * u.length,
                          "nx": ct["n"][0], "ny": ct["n"][1], "fn": ct["fn"] * u.force,
                          "ft": ct["ft"] * u.force, "mode": ct["mode"].astype(str),
                          "kind": ct["kind"].astype(str), "delta": ct["delta"] * u.length,
                          "us": ct["us"] * u.length, "fn_dashpot": ct["fn_dashpot"] * u.force,
                          "ft_dashpot": ct["ft_dashpot"] * u.force, "mr": ct["mr"] * u.torque})
        b = {"y_bottom": self.y_bot * u.length, "y_top": self.y_top * u.length,
             "area": self.area * u.length ** 2}
        if self.membrane is not None:      # flexible
            b["membrane_ids"] = self.membrane.boundary.astype(np.int64)
        else:
            b["x_left"] = self.x_left * u.length
            b["x_right"] = self.x_right * u.length
        return Snapshot(p, c, b, meta), ct

    def coordination(self, ct: dict[str, np.ndarray]) -> tuple[float, float, float, int]:
        """(Z, Z_mech, sliding fraction, number of disk-disk contacts) from a
        contact table: Z = 2 N_c / N, Z_mech = (2 N_c - N_1) / (N - N_0 - N_1)
        (Thornton 2000) over disk-disk contacts with f_n < 0."""
        n = self.n
        pp = ct["kind"] == "particle"
        nc = int(np.count_nonzero(pp))
        deg = np.bincount(ct["i"][pp], minlength=n) + np.bincount(ct["j"][pp], minlength=n)
        n0 = int(np.count_nonzero(deg == 0))
        n1 = int(np.count_nonzero(deg == 1))
        z = 2.0 * nc / n
        zm = (2.0 * nc - n1) / (n - n0 - n1) if n - n0 - n1 > 0 else float("nan")
        sl = float(np.count_nonzero(ct["slide"][pp]) / nc) if nc else float("nan")
        return z, zm, sl, nc

    def mean_overlap(self, ct: dict[str, np.ndarray]) -> float:
        """Mean overlap of the disk-disk contacts of a contact table (f_n <
        0) over the mean radius, <delta> / R; NaN for the rigid law or
        without contacts."""
        pp = ct["kind"] == "particle"
        if self.law is None or not pp.any():
            return float("nan")
        return float(np.mean(ct["delta"][pp]) / 0.5)  # internal mean radius 0.5

    def take_interval(self) -> dict[str, Any]:
        """Averages over the steps since the last call (internal units), reset:
        the stresses of a history row average the output interval that ends
        at its snapshot (not the snapshot's instant)."""
        a = self.acc
        k = max(a.steps, 1)
        out = {"lw": a.lw / k, "plat": a.plat / k, "lat": a.lat / k, "bnd": a.bnd / k,
               "steps": a.steps}
        a.reset()
        return out

    # -- checkpoint -----------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """The dynamic state (internal units) for a checkpoint."""
        self._refresh_geometry(detect=False)
        n = self.n
        # (N, 2) rows in the checkpoint, as the Engine is built from
        st = {"pos": self._pos[:, :n].T.copy(), "theta_p": self._ang[:n], "vel": self._vel[:, :n].T.copy(),
              "spin": self._om[:n], "platens": np.array([self.y_bot, self.y_top]),
              "step": np.array(self.step_count), "platen_speed": np.array(self.platen_speed)}
        if self.flexible:  # the extent of the disks stands for the (absent) walls
            st["walls"] = np.array([np.min(self._pos[0, :n] - self.radii),
                                    np.max(self._pos[0, :n] + self.radii)])
            st["wall_vel"] = np.array([0.0, 0.0])
        else:
            st["walls"] = np.array([self.x_left, self.x_right])
            st["wall_vel"] = np.array([self._vel[0, self.i_left], self._vel[0, self.i_right]])
        if self.rolling is not None:
            st["roll_keys"], st["roll_m"] = self.rolling.state()
        if self.law is not None:
            st.update(self.law.state())
        return st
