"""Random placement and isotropic compaction of a polydisperse disk packing."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from ._config import RENAMED_FIELDS, BiaxialConfig
from ._engine import Contacts, Engine
from ._io import DemFileError, atomic_save_npz, load_npz
from ._spring import SpringLaw, Surface, make_spring_law
from ._units import Units

__all__ = ["Packing", "make_packing", "load_packing", "tune_void_fraction"]

WALL_RADIUS = 1.0  # half-thickness of boundary segments, internal units (2 R)
_PLACEMENT_FRACTION = 0.40
_MAX_COMPACTION_STEPS = 200_000
_RELAX_AFTER = 5000  # steps at the final pressure before the criteria relax
_SQUEEZE_FRACTION = 0.75  # area fraction reached by isotropic strain before the stress phases
_SQUEEZE_RATE = 2e-4  # strain per step of each axis in that phase


@dataclass(frozen=True)
class Packing:
    """An isotropically compacted disk packing (SI units).

    Attributes
    ----------
    radii : (N,) float, m
    positions : (N, 2) float, m
        Disk centres; the box's inner surfaces are ``box``.
    box : (4,) float, m
        x_left, x_right, y_bottom, y_top of the compaction walls' inner
        surfaces.
    key : dict
        The configuration fields the packing depends on
        (:meth:`BiaxialConfig.packing_key`).
    info : dict
        Compaction statistics (steps, void fraction, wall stresses).
    """

    radii: np.ndarray
    positions: np.ndarray
    box: np.ndarray
    key: dict[str, Any]
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def n_particles(self) -> int:
        return int(self.radii.shape[0])

    @property
    def void_fraction(self) -> float:
        """1 - (disk area) / (box area), the paper's nu (a porosity)."""
        w = self.box[1] - self.box[0]
        h = self.box[3] - self.box[2]
        return float(1.0 - np.sum(np.pi * self.radii ** 2) / (w * h))

    def save(self, path: str | os.PathLike) -> None:
        """Write as a compressed NPZ (arrays plus JSON metadata), atomically."""
        atomic_save_npz(path, {"radii": self.radii, "positions": self.positions,
                               "box": self.box},
                        meta={"key": self.key, "info": self.info, "format": "dem.packing/1"})


def load_packing(path: str | os.PathLike) -> Packing:
    """Read a packing written by :meth:`Packing.save`.

    Raises ``ValueError`` (:class:`dem.DemFileError`) naming the file when it
    is missing or corrupted.
    """
    arrays, meta = load_npz(path, required=("radii", "positions", "box"))
    if meta.get("format") != "dem.packing/1" or "key" not in meta:
        raise DemFileError(f"{path}: not a dem packing file (format {meta.get('format')!r})")
    radii, pos, box = arrays["radii"], arrays["positions"], arrays["box"]
    n = radii.shape[0]
    if pos.shape != (n, 2) or box.shape != (4,) or not (np.all(np.isfinite(pos)) and np.all(radii > 0)):
        raise DemFileError(f"{path}: corrupted packing (positions.shape = {pos.shape}, "
                           f"box.shape = {box.shape}; expected ({n}, 2) and (4,), finite)")
    key = {RENAMED_FIELDS.get(k, k): v for k, v in meta["key"].items()}  # older field names
    return Packing(radii=radii, positions=pos, box=box, key=key, info=meta.get("info", {}))


def make_packing(config: BiaxialConfig, path: str | os.PathLike | None = None,
                 progress: bool = False) -> Packing:
    """Place ``config.n_particles`` disks at random and compact them
    isotropically to ``config.confining_pressure``.

    If ``path`` names an existing packing made for the same
    :meth:`BiaxialConfig.packing_key`, it is loaded instead of recomputed;
    otherwise the new packing is saved there.  Deterministic for a seed.

    The friction during compaction (``config.compaction_friction``) sets
    the density: 0 gives the densest packings.
    """
    key = config.packing_key()
    if path is not None and Path(path).exists():
        p = load_packing(path)
        if p.key == key:
            return p
    p = _compact(config, progress=progress)
    if path is not None:
        p.save(path)
    return p


def tune_void_fraction(config: BiaxialConfig, target: float, tol: float = 0.005,
                       path: str | os.PathLike | None = None,
                       max_iter: int = 10) -> tuple[BiaxialConfig, Packing]:
    """Find the compaction friction giving a packing of void fraction
    ``target`` (box void fraction, the paper's nu) within ``tol``.

    Bisection on ``compaction_friction`` in [0, 1] (the void fraction grows
    with it); each trial is a full compaction.  Returns the configuration
    with that friction and its packing (saved to ``path`` if given).
    Raises ``ValueError`` when ``target`` is outside what [0, 1] reaches.
    """
    _check = (0.0 < target < 1.0) and (0.0 < tol < 0.1)
    if not _check:
        raise ValueError(f"target = {target!r}, tol = {tol!r}; expected 0 < target < 1, 0 < tol < 0.1")
    lo_c, hi_c = config.replace(compaction_friction=0.0), config.replace(compaction_friction=1.0)
    lo, hi = _compact(lo_c), _compact(hi_c)
    best = min(((lo_c, lo), (hi_c, hi)), key=lambda cp: abs(cp[1].void_fraction - target))
    if not lo.void_fraction - tol <= target <= hi.void_fraction + tol:
        raise ValueError(f"target = {target!r}; compaction friction 0 ... 1 gives void fractions "
                         f"{lo.void_fraction:.4f} ... {hi.void_fraction:.4f}")
    a, b = 0.0, 1.0
    for _ in range(max_iter):
        if abs(best[1].void_fraction - target) <= tol:
            break
        m = 0.5 * (a + b)
        cm = config.replace(compaction_friction=m)
        pm = _compact(cm)
        if abs(pm.void_fraction - target) < abs(best[1].void_fraction - target):
            best = (cm, pm)
        if pm.void_fraction < target:
            a = m
        else:
            b = m
    cfg, pk = best
    if abs(pk.void_fraction - target) > tol:
        raise ValueError(f"target = {target!r}: best void fraction {pk.void_fraction:.4f} "
                         f"(compaction friction {cfg.compaction_friction}) after {max_iter} trials")
    if path is not None:
        pk.save(path)
    return cfg, pk


def radii_for(config: BiaxialConfig, rng: np.random.Generator) -> np.ndarray:
    """Radii (internal units, mean 0.5) uniform in [r_min, r_max] with
    r_max / r_min = ``config.radius_ratio``."""
    q = config.radius_ratio
    r_min = 1.0 / (1.0 + q)
    return rng.uniform(r_min, q * r_min, config.n_particles)


def _advance(eng: Engine, law: SpringLaw | None, force: np.ndarray | None,
             contacts: bool = True) -> Contacts | None:
    """One step with the boundary ``force`` (2, B) (None: zero); return the
    contacts of the step if ``contacts``.  Rigid law (``law`` None): pymunk
    resolves the contacts; spring law: the law's forces at the positions
    the step moves to are added (see :mod:`dem._spring`)."""
    if law is None:
        eng.set_forces(force, None)
        eng.step()
        return eng.contacts() if contacts else None
    pos, _, vel, om = eng.state()
    c, f, t = law.compute(pos, vel, om)
    eng.set_forces(f if force is None else force + f, t)
    eng.step()
    return c


def squeeze_steps_estimate() -> int:
    """Steps of the squeeze phase if the walls moved exactly at _SQUEEZE_RATE:
    each step scales the box area by (1 − rate)², from _PLACEMENT_FRACTION to
    _SQUEEZE_FRACTION (the disks push the walls back a little, so the phase
    takes a few % more).

    >>> squeeze_steps_estimate()  # ln(0.75/0.40) / (−2 ln(1 − 2e-4))
    1572
    """
    return int(math.ceil(math.log(_SQUEEZE_FRACTION / _PLACEMENT_FRACTION)
                         / (-2.0 * math.log1p(-_SQUEEZE_RATE))))


class _PackingBar:
    """The packing's tqdm bar, made as the DEM loading's (total, ETA, the state
    as postfix): its total is an estimate, the squeeze's steps
    (:func:`squeeze_steps_estimate`, then the steps it took) and _RELAX_AFTER
    steps of the stress phases (after which their criteria relax); it grows
    by _RELAX_AFTER when reached, and is set to the steps taken at the end."""

    def __init__(self, progress: bool):
        self.bar = (tqdm(total=squeeze_steps_estimate() + _RELAX_AFTER, unit="step",
                         desc="packing", smoothing=0.1) if progress else None)

    def update(self, steps: int, **postfix) -> None:
        """``steps`` taken in all; ``postfix`` shown beside the bar."""
        if self.bar is None:
            return
        if steps >= self.bar.total:
            self.bar.total = steps + _RELAX_AFTER
        if postfix:
            self.bar.set_postfix(postfix, refresh=False)
        self.bar.update(steps - self.bar.n)

    def squeezed(self, steps: int) -> None:
        """The squeeze took ``steps``: the estimate of the rest starts there."""
        if self.bar is not None:
            self.bar.total = steps + _RELAX_AFTER
            self.update(steps, phase="squeeze done")

    def close(self, steps: int) -> None:
        """The packing settled after ``steps``: the bar ends complete."""
        if self.bar is not None:
            self.bar.total = steps
            self.bar.update(steps - self.bar.n)
            self.bar.close()


def _squeeze(eng: Engine, law: SpringLaw | None, bodies: list, a_disks: float,
             bar: _PackingBar | None = None) -> int:
    """Close the box by isotropic strain, the walls moved kinematically at
    _SQUEEZE_RATE per step on each axis, to the area fraction
    _SQUEEZE_FRACTION; return the steps taken.  Force-driven walls would
    snowplow the loose disks at a speed independent of the length of their
    side, so the long sides would close faster: the aspect ratio grew from
    2 to 2.8-3.3 that way."""
    rw, dt, steps = WALL_RADIUS, eng.dt, 0
    while True:
        w = bodies[1].position.x - bodies[0].position.x - 2 * rw
        h = bodies[3].position.y - bodies[2].position.y - 2 * rw
        if a_disks / (w * h) >= _SQUEEZE_FRACTION:
            break
        vx, vy = 0.5 * _SQUEEZE_RATE * w / dt, 0.5 * _SQUEEZE_RATE * h / dt
        # set before the step: pymunk integrates positions first, so the
        # walls move exactly so (contacts only change the velocity after)
        for b, v in zip(bodies, ((vx, 0.0), (-vx, 0.0), (0.0, vy), (0.0, -vy))):
            b.velocity = v
        _advance(eng, law, None, contacts=False)
        steps += 1
        if bar is not None and steps % 100 == 0:
            bar.update(steps, phase="squeeze", area_fraction=f"{a_disks / (w * h):.3f}")
    for b in bodies:
        b.velocity = (0.0, 0.0)
    return steps


def _compact(config: BiaxialConfig, progress: bool = False) -> Packing:
    units = Units.from_si(config.radius, config.density, config.confining_pressure)
    rng = np.random.default_rng(config.seed)
    radii = radii_for(config, rng)
    n = radii.shape[0]
    a_disks = float(np.sum(np.pi * radii ** 2))
    area0 = a_disks / _PLACEMENT_FRACTION
    w0 = math.sqrt(area0 / config.aspect_ratio)
    h0 = config.aspect_ratio * w0
    pos = np.column_stack([rng.uniform(radii, w0 - radii), rng.uniform(radii, h0 - radii)])
    dt = config.time_step_scaled
    eng = Engine(radii, pos, dt=dt, iterations=config.solver_iterations,
                 friction=config.compaction_friction, collide=not config.spring)
    rw = WALL_RADIUS
    half = 2.0 * max(w0, h0)
    m_wall = float(np.sum(eng.mass)) / 10.0
    # left, right, bottom, top walls (dynamic, infinite moment, frictionless)
    walls = [
        eng.add_segment_body((0, -half), (0, half), rw, (-rw, h0 / 2), "dynamic", m_wall),
        eng.add_segment_body((0, -half), (0, half), rw, (w0 + rw, h0 / 2), "dynamic", m_wall),
        eng.add_segment_body((-half, 0), (half, 0), rw, (w0 / 2, -rw), "dynamic", m_wall),
        eng.add_segment_body((-half, 0), (half, 0), rw, (w0 / 2, h0 + rw), "dynamic", m_wall),
    ]
    eng.finalize()
    bodies = [eng.extra[w - n] for w in walls]
    law = None
    if config.spring:  # frictionless walls; no rolling resistance, as under the rigid law
        surfaces = [Surface(w, axis, side, rw, 0.0)
                    for w, axis, side in zip(walls, (0, 0, 1, 1), (1, -1, 1, -1))]
        law = make_spring_law(config, eng, surfaces, mu=config.compaction_friction, rolling=False)
    eng.space.damping = 0.5
    nb = eng.n_bodies
    force = np.zeros((2, nb))
    window = 100
    acc = np.zeros(4)
    area_hist: list[float] = []
    steps = 0
    phase_pressure = 4.0
    phase_start = 0
    stresses = np.full(4, np.nan)
    ke_ratio = np.nan
    bar = _PackingBar(progress)
    squeeze_steps = _squeeze(eng, law, bodies, a_disks, bar)
    bar.squeezed(squeeze_steps)
    while True:
        xl = bodies[0].position.x + rw
        xr = bodies[1].position.x - rw
        yb = bodies[2].position.y + rw
        yt = bodies[3].position.y - rw
        w, h = xr - xl, yt - yb
        sp = phase_pressure
        force[:, walls] = [[sp * h, -sp * h, 0.0, 0.0], [0.0, 0.0, sp * w, -sp * w]]
        for k, b in enumerate(bodies):  # remove tangential wall velocity (4 bodies)
            v = b.velocity
            b.velocity = (v.x, 0.0) if k < 2 else (0.0, v.y)
        c = _advance(eng, law, force)
        assert c is not None                    # _advance returns the contacts by default
        steps += 1
        jw = c.j[c.n_pp:]  # wall contacts come last
        # force of the disks on each wall = -(force of the wall on the disk)
        fwx = -np.bincount(jw, weights=c.f[0, c.n_pp:], minlength=nb)
        fwy = -np.bincount(jw, weights=c.f[1, c.n_pp:], minlength=nb)
        acc += np.array([-fwx[walls[0]] / h, fwx[walls[1]] / h,
                         -fwy[walls[2]] / w, fwy[walls[3]] / w])
        if steps % window == 0:
            stresses = acc / window  # pressure magnitudes on the 4 walls
            acc[:] = 0.0
            _, _, vel, om = eng.state()
            ke = 0.5 * float(np.sum(eng.mass * np.sum(vel[:, :n] ** 2, axis=0))
                             + np.sum(eng.moment * om[:n] ** 2))
            ke_ratio = ke / (sp * w * h)
            area_hist.append(w * h)
            bar.update(squeeze_steps + steps, p=phase_pressure,
                       wall_stress=f"{stresses.min():.3f}-{stresses.max():.3f}",
                       ke_ratio=f"{ke_ratio:.1e}")
            if not np.all(np.isfinite(stresses)):
                raise RuntimeError(f"compaction: non-finite wall stress at step {steps}")
            settled = (len(area_hist) >= 3 and steps - phase_start >= 3 * window
                       and abs(area_hist[-1] - area_hist[-3]) / area_hist[-1] < 2e-4)
            if phase_pressure > 1.0 and settled:
                phase_pressure = 1.0
                phase_start = steps
                continue
            # large packings creep for long under the damped walls (the wall
            # drag keeps the measured stress ~1 % low): after 5000 steps at p
            # accept 2 % and KE/(pA) < 1e-5
            long_phase = steps - phase_start > _RELAX_AFTER
            tol_s, tol_ke = (0.02, 1e-5) if long_phase else (0.01, 1e-6)
            if (phase_pressure == 1.0 and settled
                    and np.all(np.abs(stresses - 1.0) < tol_s) and ke_ratio < tol_ke):
                break
        if steps >= _MAX_COMPACTION_STEPS:
            raise RuntimeError(f"compaction did not settle in {steps} steps (wall stresses "
                               f"{stresses.tolist()}, kinetic-energy ratio {ke_ratio:.3g})")
    bar.close(squeeze_steps + steps)
    pos, _, _, _ = eng.state()
    box = np.array([xl, xr, yb, yt])
    void = 1.0 - a_disks / (w * h)
    L = units.length
    info = {"steps": squeeze_steps + steps, "squeeze_steps": squeeze_steps,
            "void_fraction": void, "wall_stress_ratio": stresses.tolist(),
            "kinetic_energy_ratio": ke_ratio}
    return Packing(radii=radii * L, positions=pos[:, :n].T * L, box=box * L, key=config.packing_key(),
                   info=info)
