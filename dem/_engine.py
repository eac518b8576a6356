"""A pymunk space of disks plus boundary bodies, with bulk numpy I/O.

Everything here is in internal (scaled) units, see :mod:`dem._units`.
Bodies are indexed 0..N-1 (disks, in the packing's order) and N.. (boundary
bodies, in the order they were added).  Contacts come out of
:meth:`Engine.contacts` sorted by (i, j) with i < j, so every reduction over
contacts is done in the same order in every run (pymunk's own arbiter order
follows memory addresses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk
import pymunk.batch as pb

__all__ = ["Engine", "Contacts", "WALL_GROUP", "contact_modes", "SLIDING_TOL"]

WALL_GROUP = 1  # shape-filter group of all boundary bodies: they never collide
_BF = pb.BodyFields
_AF = pb.ArbiterFields
_STATE_FIELDS = _BF.POSITION | _BF.ANGLE | _BF.VELOCITY | _BF.ANGULAR_VELOCITY
_ARB_INT = _AF.BODY_A_ID | _AF.BODY_B_ID | _AF.CONTACT_COUNT
_ARB_FLOAT = _AF.TOTAL_IMPULSE | _AF.NORMAL
_ARB_FLOAT_PTS = _AF.TOTAL_IMPULSE | _AF.NORMAL | _AF.POINT_A_1 | _AF.POINT_B_1
SLIDING_TOL = 1e-9  # sliding when |f_t| >= (1 - SLIDING_TOL) mu |f_n|


def contact_modes(fn: np.ndarray, ft: np.ndarray, mu: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Contact mode labels and sliding flags.

    Sliding (gross slip) when mu > 0 and |f_t| >= (1 - SLIDING_TOL) mu |f_n|
    (pymunk clamps exactly on the Coulomb cone); labelled ``GS+`` / ``GS-``
    by the sign of f_t, else ``MS``.  Frictionless contacts are ``MS``.

    >>> m, s = contact_modes(np.array([-1.0, -1.0, -1.0]), np.array([0.2, 0.5, -0.5]), 0.5)
    >>> m.tolist(), s.tolist()
    (['MS', 'GS+', 'GS-'], [False, True, True])
    """
    mu = np.broadcast_to(np.asarray(mu, float), np.shape(fn))
    slide = (mu > 0) & (np.abs(ft) >= (1.0 - SLIDING_TOL) * mu * np.abs(fn))
    mode = np.where(slide, np.where(ft > 0, "GS+", "GS-"), "MS")
    return mode, slide


@dataclass
class Contacts:
    """Active contacts after a step, sorted by (i, j), i < j.

    Attributes
    ----------
    i, j : (C,) int64
        Body indices (j >= N for a boundary body).
    f : (C, 2) float64
        Force that j exerts on i (internal force units), = impulse / dt.
    n : (C, 2) float64
        Unit normal from i to j.
    key : (C,) int64
        i * n_bodies + j (sorted ascending).
    point : (C, 2) float64 or None
        Contact point (mid-point of the two surface points), when requested.
    """

    i: np.ndarray
    j: np.ndarray
    f: np.ndarray
    n: np.ndarray
    key: np.ndarray
    point: np.ndarray | None = None

    @property
    def fn(self) -> np.ndarray:
        """(C,) normal component f . n (< 0 in compression)."""
        return self.f[:, 0] * self.n[:, 0] + self.f[:, 1] * self.n[:, 1]

    @property
    def ft(self) -> np.ndarray:
        """(C,) tangential component f . t with t = (-ny, nx)."""
        return -self.f[:, 0] * self.n[:, 1] + self.f[:, 1] * self.n[:, 0]


class Engine:
    """Disks in a pymunk space, read and written in bulk.

    Parameters
    ----------
    radii : (N,) float
        Disk radii (internal units).
    positions : (N, 2) float
    dt : float
        Time step (internal units); kept constant (pymunk rescales cached
        impulses by dt ratios).
    iterations : int
        Solver iterations.
    friction : float
        Interparticle friction mu; each disk shape gets sqrt(mu) since pymunk
        multiplies the two shapes' coefficients.

    Examples
    --------
    >>> import numpy as np
    >>> e = Engine(np.array([0.5, 0.5]), np.array([[0.0, 0.0], [0.999, 0.0]]),
    ...            dt=0.01, iterations=10, friction=0.25)
    >>> e.finalize()
    >>> e.step(); c = e.contacts()
    >>> c.i.tolist(), c.j.tolist(), (np.round(c.n, 12) + 0.0).tolist()
    ([0], [1], [[1.0, 0.0]])
    """

    def __init__(self, radii: np.ndarray, positions: np.ndarray, dt: float,
                 iterations: int, friction: float,
                 angles: np.ndarray | None = None,
                 velocities: np.ndarray | None = None,
                 omegas: np.ndarray | None = None) -> None:
        radii = np.asarray(radii, dtype=np.float64)
        positions = np.asarray(positions, dtype=np.float64)
        n = radii.shape[0]
        if positions.shape != (n, 2):
            raise ValueError(f"positions.shape = {positions.shape}; expected ({n}, 2)")
        self.n = n
        self.dt = float(dt)
        self.radii = radii
        self.mass = math.pi * radii ** 2  # internal density 1
        self.moment = 0.5 * self.mass * radii ** 2
        space = pymunk.Space()
        space.iterations = int(iterations)
        space.collision_slop = 1e-3
        space.collision_persistence = 1
        space.damping = 1.0
        space.gravity = (0.0, 0.0)
        self.space = space
        self.bodies: list[pymunk.Body] = []
        self.disk_shapes: list[pymunk.Circle] = []
        angles = np.zeros(n) if angles is None else np.asarray(angles, float)
        velocities = np.zeros((n, 2)) if velocities is None else np.asarray(velocities, float)
        omegas = np.zeros(n) if omegas is None else np.asarray(omegas, float)
        sf = math.sqrt(friction)
        for k in range(n):  # setup only, not per step
            b = pymunk.Body(float(self.mass[k]), float(self.moment[k]))
            b.position = (float(positions[k, 0]), float(positions[k, 1]))
            b.angle = float(angles[k])
            b.velocity = (float(velocities[k, 0]), float(velocities[k, 1]))
            b.angular_velocity = float(omegas[k])
            c = pymunk.Circle(b, float(radii[k]))
            c.friction = sf
            c.elasticity = 0.0
            space.add(b, c)
            self.bodies.append(b)
            self.disk_shapes.append(c)
        self.extra: list[pymunk.Body] = []
        self.extra_shapes: list[pymunk.Segment] = []
        self._finalized = False
        # get-buffers are reused (cleared before each call: pymunk appends);
        # the set-buffer wraps our own numpy array and is never used for a get
        # (pymunk would realloc memory it does not own)
        self._ibuf = pb.Buffer()
        self._abuf = pb.Buffer()
        self._sbuf = pb.Buffer()
        self._setbuf = pb.Buffer()

    # -- setup ------------------------------------------------------------
    def set_friction(self, friction: float) -> None:
        """Set the interparticle friction mu (each disk shape gets sqrt(mu))."""
        sf = math.sqrt(friction)
        for c in self.disk_shapes:
            c.friction = sf

    def add_segment_body(self, a: tuple[float, float], b: tuple[float, float],
                         radius: float, position: tuple[float, float],
                         kind: str, mass: float = 1.0, friction: float = 0.0) -> int:
        """Add a boundary body carrying one thick segment; return its index.

        ``kind`` is ``"kinematic"`` (platens) or ``"dynamic"`` (force-controlled
        walls, infinite moment).  ``a``, ``b`` are in body coordinates.
        """
        if self._finalized:
            raise RuntimeError("add boundary bodies before finalize()")
        if kind == "kinematic":
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        elif kind == "dynamic":
            body = pymunk.Body(float(mass), float("inf"))
        else:
            raise ValueError(f"kind = {kind!r}; expected 'kinematic' or 'dynamic'")
        body.position = position
        seg = pymunk.Segment(body, a, b, float(radius))
        seg.friction = float(friction)
        seg.elasticity = 0.0
        seg.filter = pymunk.ShapeFilter(group=WALL_GROUP)
        self.space.add(body, seg)
        self.extra.append(body)
        self.extra_shapes.append(seg)
        return self.n + len(self.extra) - 1

    def finalize(self) -> None:
        """Build the pointer -> index tables (call once, after adding bodies)."""
        ids = np.array([b.id for b in self.bodies + self.extra], dtype=np.uint64)
        self.n_bodies = ids.shape[0]
        self._ibuf.clear()
        pb.get_space_bodies(self.space, _BF.BODY_ID, self._ibuf)
        batch_ids = np.frombuffer(bytes(self._ibuf.int_buf()), dtype=np.uintp).astype(np.uint64)
        self._n_batch = batch_ids.shape[0]
        order = np.argsort(ids, kind="stable")
        self._sorted_ids = ids[order]
        self._sorted_idx = order.astype(np.int64)
        # pointer -> index by direct table when the pointers are compact
        # (bodies allocated together); else binary search
        self._table = None
        if ids.shape[0] > 1:
            diffs = np.diff(self._sorted_ids)
            shift = int(np.gcd.reduce(diffs)).bit_length() - 1
            while shift > 0 and np.any((diffs >> np.uint64(shift)) << np.uint64(shift) != diffs):
                shift -= 1
            span = int((self._sorted_ids[-1] - self._sorted_ids[0]) >> np.uint64(shift)) + 1
            if span <= 32_000_000:
                table = np.full(span, -1, dtype=np.int32 if self.n_bodies < 2**31 else np.int64)
                table[((ids - self._sorted_ids[0]) >> np.uint64(shift)).astype(np.int64)] = np.arange(self.n_bodies)
                self._table = table
                self._base = self._sorted_ids[0]
                self._shift = np.uint64(shift)
        # batch row -> our index (-1 for bodies we do not know, e.g. static)
        pos = np.searchsorted(self._sorted_ids, batch_ids)
        pos = np.clip(pos, 0, len(ids) - 1)
        known = self._sorted_ids[pos] == batch_ids
        self._batch_to_idx = np.where(known, self._sorted_idx[pos], -1)
        if np.count_nonzero(known) != self.n_bodies:
            raise RuntimeError("pymunk batch body list does not contain every body")
        self._batch_known = known
        self._batch_ids = batch_ids
        # our index -> batch row
        self._idx_to_batch = np.empty(self.n_bodies, dtype=np.int64)
        self._idx_to_batch[self._batch_to_idx[known]] = np.nonzero(known)[0]
        self._identity = bool(np.array_equal(self._idx_to_batch, np.arange(self.n_bodies)))
        self._force_buf = np.zeros((self._n_batch, 3))
        self._finalized = True

    def check_body_order(self) -> None:
        """Raise if pymunk's batch body order changed since :meth:`finalize`."""
        self._ibuf.clear()
        pb.get_space_bodies(self.space, _BF.BODY_ID, self._ibuf)
        now = np.frombuffer(bytes(self._ibuf.int_buf()), dtype=np.uintp).astype(np.uint64)
        if not np.array_equal(now, self._batch_ids):
            raise RuntimeError("pymunk's batch body order changed during the run")

    # -- per step -----------------------------------------------------------
    def step(self) -> None:
        """Advance one time step."""
        self.space.step(self.dt)

    def state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Positions (B, 2), angles (B,), velocities (B, 2), omegas (B,) of all
        bodies (disks then boundary bodies), copies."""
        self._sbuf.clear()
        pb.get_space_bodies(self.space, _STATE_FIELDS, self._sbuf)
        a = np.frombuffer(bytes(self._sbuf.float_buf()), dtype=np.float64).reshape(-1, 6)
        if not self._identity:
            a = a[self._idx_to_batch]
        else:
            a = a[: self.n_bodies]
        return a[:, 0:2].copy(), a[:, 2].copy(), a[:, 3:5].copy(), a[:, 5].copy()

    def positions_omegas(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions (B, 2) and angular velocities (B,) (the per-step read)."""
        self._sbuf.clear()
        pb.get_space_bodies(self.space, _BF.POSITION | _BF.ANGULAR_VELOCITY, self._sbuf)
        a = np.frombuffer(self._sbuf.float_buf(), dtype=np.float64).reshape(-1, 3)
        a = a[self._idx_to_batch] if not self._identity else a[: self.n_bodies]
        return a[:, 0:2].copy(), a[:, 2].copy()

    def set_forces(self, force: np.ndarray | None, torque: np.ndarray | None) -> None:
        """Apply forces (B, 2) and torques (B,) for the next step (pymunk
        resets them after every step).  ``None`` means zero."""
        buf = self._force_buf
        buf[:] = 0.0
        rows = slice(0, self.n_bodies) if self._identity else self._idx_to_batch
        if force is not None:
            buf[rows, 0:2] = force
        if torque is not None:
            buf[rows, 2] = torque
        self._setbuf.set_float_buf(buf)
        pb.set_space_bodies(self.space, _BF.FORCE | _BF.TORQUE, self._setbuf)

    def contacts(self, points: bool = False) -> Contacts:
        """Contacts solved in the last step, sorted by (i, j) with i < j."""
        fields = _ARB_INT | (_ARB_FLOAT_PTS if points else _ARB_FLOAT)
        self._abuf.clear()
        pb.get_space_arbiters(self.space, fields, self._abuf)
        # views of pymunk's buffers (valid until the next call): copied below
        ints = np.frombuffer(self._abuf.int_buf(), dtype=np.uintp).reshape(-1, 3)
        nf = 8 if points else 4
        live = ints[:, 2] != 0  # stale arbiters have no contact points
        idx = self._index_of(ints[live, :2].ravel()).reshape(-1, 2)
        swap = idx[:, 0] > idx[:, 1]
        i = np.minimum(idx[:, 0], idx[:, 1])
        j = np.maximum(idx[:, 0], idx[:, 1])
        key = i * self.n_bodies + j
        order = np.argsort(key)  # keys are unique: any sort gives the same order
        fl = np.frombuffer(self._abuf.float_buf(), dtype=np.float64).reshape(-1, nf)[live][order]
        sgn = np.where(swap[order], -1.0, 1.0)  # impulse acts on A, normal A -> B
        f = fl[:, 0:2] * (sgn / self.dt)[:, None]
        nrm = fl[:, 2:4] * sgn[:, None]
        point = 0.5 * (fl[:, 4:6] + fl[:, 6:8]) if points else None
        return Contacts(i=i[order], j=j[order], f=f, n=nrm, key=key[order], point=point)

    def _index_of(self, ids: np.ndarray) -> np.ndarray:
        ids = ids.astype(np.uint64, copy=False)
        if self._table is not None:
            # an id below the base wraps to a huge slot: caught by the max check
            slot = ((ids - self._base) >> self._shift).astype(np.int64)
            if slot.size and (slot.max() >= self._table.shape[0] or slot.min() < 0):
                raise RuntimeError("arbiter refers to a body unknown to the engine")
            idx = self._table[slot]
            if idx.size and idx.min() < 0:
                raise RuntimeError("arbiter refers to a body unknown to the engine")
            return idx.astype(np.int64)
        pos = np.searchsorted(self._sorted_ids, ids)
        pos = np.clip(pos, 0, len(self._sorted_ids) - 1)
        if not np.array_equal(self._sorted_ids[pos], ids):
            raise RuntimeError("arbiter refers to a body unknown to the engine")
        return self._sorted_idx[pos]
