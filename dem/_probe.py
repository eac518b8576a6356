"""Small-strain moduli of a spring-law packing: a quasi-static strain probe.

From a packing at its isotropic state, four small homogeneous strain
increments are imposed through the boundary, each from the same relaxed
reference state: volumetric ``±e diag(1, 1)`` and deviatoric
``±e diag(1, -1)`` (e about 1e-4).  The boundary is one of

* ``walls``: four rigid frictionless walls at the packing's box, moved
  kinematically (the wall surfaces follow x -> x_c + (I + eps)(x - x_c));
* ``frame``: the disks whose centre lies within ``frame_width`` mean
  diameters of the box edges, made kinematic and moved affinely (no spin).

Each increment is applied as a linear ramp over ``ramp_steps`` steps, then
the boundary is held and the disks relax under a global velocity damping
until the kinetic energy is below ``ke_ratio`` p A (quasi-static: the state
measured is an equilibrium; the ramp rate only matters through the path of
the few contacts that slide).  Boundary effects are excluded by measuring
both stress and strain in an interior window, the box inset by
``window_inset`` mean diameters (plus the frame):

* stress: the Love-Weber average over the window's disks S (centres in the
  window), ``sigma = (1/A_S) sum_{p in S} sum_c f_c (x) (x_c - x_p)``, f_c
  the force on p, x_c the contact point (tension positive, N/m);
  ``A_S = sum_S pi r^2 / (1 - nu_w)`` with nu_w the void fraction of the
  Delaunay triangles of the disk centres whose centroid is in the window
  (disk area in a triangle: the sectors ``r^2 theta / 2`` at its vertices);
* strain: the area-weighted mean displacement gradient of the Delaunay
  triangles of the non-rattler centres (>= 2 contacts) with centroid in the
  window (exactly the boundary integral of the displacement of that
  region), symmetrised.

The response is ``Delta sigma = sigma - sigma_ref``, central differences
``(Delta(+e) - Delta(-e)) / 2`` cancel the second-order terms.  From the
two probes the block ``C`` of the stiffness relating (sigma11, sigma22) to
(eps11, eps22) is solved; the 2D moduli of ``sigma = K tr(eps) I + 2 G
dev(eps)`` (isotropic: C11 = C22 = K + G, C12 = C21 = K - G) are
``K = (C11 + C12 + C21 + C22) / 4``, ``G = (C11 + C22 - C12 - C21) / 4``,
in N/m.

Beside the measurement, the uniform-strain (Voigt, affine) moduli of the
same contact network: every window contact's force changes by ``kn d
(n.eps.n) n + kt d (t.eps.n) t`` (d the branch length), summed as the
stress; no prestress terms.

Known answer, the regular hexagonal packing of equal disks (Bravais
lattice: every disk has the same surroundings, so the affine field with
no spin is the exact equilibrium under a ``frame`` boundary).  Bonds
l_k = d n_k in three directions 60 deg apart, normal force f0 = -kn delta0
(compression), cell area A_c = sqrt(3) d^2 / 2, so ``p = -sqrt(3) f0 / d``
and ``sum_k n n = (3/2) I``.  Under a small symmetric eps (no spin):
``l' = (I + eps) l``, the overlap falls by ``d n.eps.n``, the normal turns
by ``t.eps.n`` and the tangential spring stretches by ``d t.eps.n``, so
``f' = f0 n + kn d (n.eps.n) n + (kt d + f0)(t.eps.n) t`` and, with the
cell area ``A_c (1 + tr eps)``,

    Delta sigma = -sigma0 tr(eps) - p eps + (1/A_c) sum_k d Delta f_k (x) n_k.

With the hexagonal moments ``sum_k (n.eps.n) n n = (3/4) tr(eps) I + (3/4)
dev(eps)`` and ``sum_k (t.eps.n) t n = (3/4) dev(eps)``, d^2 / A_c =
2 / sqrt(3):

    K = sqrt(3) kn / 2 + p / 2,       G = sqrt(3) (kn + kt) / 4 - 3 p / 4

(N/m; p the pressure, > 0).  The affine (prestress-free) part,
``sqrt(3) kn / 2`` and ``sqrt(3) (kn + kt) / 4``, is the uniform-strain
value ``K = Z (1 - nu) kn / (2 pi)``, ``G = Z (1 - nu) (kn + kt) / (4 pi)``
at Z = 6, 1 - nu = pi / (2 sqrt 3); the prestress terms are of relative
order p / kn (2 % at the model's kn / p = 46).

Internal units (:mod:`dem._units`) inside, SI in :class:`ProbeResult`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from numpy.typing import ArrayLike
import pymunk
from scipy.spatial import Delaunay

from ._config import BiaxialConfig
from ._engine import Contacts, Engine
from ._packing import WALL_RADIUS, Packing
from ._spring import SpringLaw, Surface, make_spring_law
from ._units import Units

__all__ = ["ProbeSettings", "ProbeResult", "strain_probe", "hexagonal_packing", "bulk_shear_moduli"]

BOUNDARIES = ("walls", "frame")
_DIRECTIONS = {"vol": np.diag([1.0, 1.0]), "dev": np.diag([1.0, -1.0])}
_PROBES = (("vol", 1.0), ("vol", -1.0), ("dev", 1.0), ("dev", -1.0))


@dataclass(frozen=True)
class ProbeSettings:
    """How the probe is run (lengths in mean diameters, times in steps).

    strain : magnitude e of each increment (dimensionless), 0 < e <= 1e-2.
    boundary : ``walls`` or ``frame`` (module docstring).
    frame_width : frame: disks with centre this close to a box edge are driven.
    window_inset : the measuring window is the box inset by this (plus the frame).
    ramp_steps : steps of the linear strain ramp.
    ke_ratio : relaxed when KE / (p A) is below this (A the box area).
    relax_min_steps, relax_max_steps : bounds of each relaxation.
    measure_steps, sample_every : the stress is averaged over ``measure_steps``
        more steps after relaxation, sampled every ``sample_every``.
    damping : pymunk's global velocity damping (velocity kept per internal
        time unit, 0 < damping <= 1).
    """

    strain: float = 1e-4
    boundary: str = "walls"
    frame_width: float = 1.5
    window_inset: float = 3.0
    ramp_steps: int = 2000
    ke_ratio: float = 1e-11
    relax_min_steps: int = 1000
    relax_max_steps: int = 60_000
    measure_steps: int = 500
    sample_every: int = 10
    damping: float = 0.5

    def __post_init__(self) -> None:
        if not (isinstance(self.strain, float) and 0.0 < self.strain <= 1e-2):
            raise ValueError(f"strain = {self.strain!r}; expected a float in (0, 0.01]")
        if self.boundary not in BOUNDARIES:
            raise ValueError(f"boundary = {self.boundary!r}; expected one of {BOUNDARIES}")
        if not 0.0 < self.damping <= 1.0:
            raise ValueError(f"damping = {self.damping!r}; expected a value in (0, 1]")
        for name in ("ramp_steps", "relax_min_steps", "relax_max_steps", "measure_steps", "sample_every"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise ValueError(f"{name} = {v!r}; expected an integer >= 1")


@dataclass(frozen=True)
class ProbeResult:
    """Moduli from :func:`strain_probe` (SI: N/m, N; strain dimensionless).

    K, G : central-difference moduli; K_plus, K_minus, G_plus, G_minus from
        the +e and -e increments alone (their difference is the
        second-order term the central difference cancels).
    K_se, G_se : error from the time fluctuation: the standard deviation of
        the window stress over the measuring samples (not divided by the
        number of samples, which are correlated), propagated.
    C : (2, 2) stiffness block d(sigma11, sigma22) / d(eps11, eps22).
    K_affine, G_affine : the uniform-strain moduli of the window's contacts.
    pressure : -(sigma11 + sigma22) / 2 of the reference state.
    fn_mean : mean normal force of the window's disk-disk contacts (< 0).
    nu : void fraction of the window (Delaunay triangles).
    Z, Z_mech : coordination numbers of the window's disks, Z = sum deg / N,
        Z_mech = (sum deg - N1) / (N - N0 - N1) (Thornton 2000).
    n_window : disks in the window.
    ke_ratio_max : largest KE / (p A) at the end of a measurement.
    sliding_max : largest fraction of sliding disk-disk contacts after an increment.
    strain_measured : {probe: (2, 2) interior strain}; stress_change:
        {probe: (2, 2) Delta sigma, N/m}; relax_steps: {probe: steps}.
    """

    K: float
    G: float
    K_plus: float
    K_minus: float
    G_plus: float
    G_minus: float
    K_se: float
    G_se: float
    C: np.ndarray
    K_affine: float
    G_affine: float
    pressure: float
    fn_mean: float
    nu: float
    Z: float
    Z_mech: float
    n_window: int
    ke_ratio_max: float
    sliding_max: float
    strain_measured: dict = field(default_factory=dict)
    stress_change: dict = field(default_factory=dict)
    relax_steps: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready dict (arrays as nested lists)."""
        d = asdict(self)

        def plain(v):
            if isinstance(v, np.ndarray):
                return v.tolist()
            if isinstance(v, dict):
                return {k: plain(x) for k, x in v.items()}
            return v
        return {k: plain(v) for k, v in d.items()}


def hexagonal_packing(config: BiaxialConfig, columns: int, rows: int) -> Packing:
    """A regular hexagonal packing of equal disks of radius
    ``config.radius`` in equilibrium at the pressure
    ``config.confining_pressure`` under the spring law (SI).

    Rows along x, ``rows`` of ``columns`` disks, odd rows shifted by d / 2;
    centre distance ``d = 2R - delta0`` with the overlap that carries the
    pressure, ``p = sqrt(3) kn delta0 / d``, i.e. ``delta0 = 2 R p / (sqrt(3)
    kn + p)``.  The box is the disks' bounding box (probe with
    ``boundary='frame'``, ``config.radius_ratio = 1``).

    >>> cfg = BiaxialConfig(contact_law="spring", radius_ratio=1.0, confining_pressure=4e7 * 3 ** 0.5 / 99)
    >>> pk = hexagonal_packing(cfg, 4, 3)
    >>> d = pk.positions[1, 0] - pk.positions[0, 0]
    >>> round(float(d) / 0.01, 12), pk.n_particles
    (0.99, 12)
    """
    R, p, kn = config.radius, config.confining_pressure, config.kn
    delta0 = 2.0 * R * p / (math.sqrt(3.0) * kn + p)
    d = 2.0 * R - delta0
    jj, kk = np.meshgrid(np.arange(columns), np.arange(rows))
    x = (jj + 0.5 * (kk % 2)).ravel() * d
    y = kk.ravel() * (math.sqrt(3.0) / 2.0) * d
    pos = np.column_stack([x, y])
    box = np.array([x.min() - R, x.max() + R, y.min() - R, y.max() + R])
    return Packing(radii=np.full(pos.shape[0], R), positions=pos, box=box, key={},
                   info={"overlap": delta0, "spacing": d})


# -- building a specimen from a state ------------------------------------------
class _Specimen:
    """Engine + spring law for one probe stage, from a state (internal units)."""

    def __init__(self, config: BiaxialConfig, settings: ProbeSettings, radii: np.ndarray,
                 state: dict, driven: np.ndarray) -> None:
        n = radii.shape[0]
        self.n = n
        eng = Engine(radii, state["pos"].T, dt=config.time_step_scaled,
                     iterations=config.solver_iterations, friction=config.mu, collide=False,
                     angles=state["theta_p"], velocities=state["vel"].T, omegas=state["spin"])
        for k in np.flatnonzero(driven):  # setup: the frame disks become kinematic
            eng.bodies[k].body_type = pymunk.Body.KINEMATIC
        rw = WALL_RADIUS
        surfaces = []
        self.walls = state["walls"]  # x_left, x_right, y_bottom, y_top surfaces
        if settings.boundary == "walls":
            xl, xr, yb, yt = self.walls
            half = 2.0 * max(xr - xl, yt - yb)
            xc, yc = 0.5 * (xl + xr), 0.5 * (yb + yt)
            bodies = [eng.add_segment_body((0, -half), (0, half), rw, (xl - rw, yc), "kinematic"),
                      eng.add_segment_body((0, -half), (0, half), rw, (xr + rw, yc), "kinematic"),
                      eng.add_segment_body((-half, 0), (half, 0), rw, (xc, yb - rw), "kinematic"),
                      eng.add_segment_body((-half, 0), (half, 0), rw, (xc, yt + rw), "kinematic")]
            surfaces = [Surface(b, axis, side, rw, 0.0)
                        for b, axis, side in zip(bodies, (0, 0, 1, 1), (1, -1, 1, -1))]
        eng.finalize()
        eng.space.damping = settings.damping
        self.engine = eng
        self.driven = driven
        self.law: SpringLaw = make_spring_law(config, eng, surfaces, mu=config.mu, rolling=True)
        if state.get("law") is not None:
            self.law.set_state(state["law"])
        self.contacts = Contacts.empty()

    def set_rate(self, rate: np.ndarray, centre: np.ndarray) -> None:
        """Drive the boundary at strain rate ``rate`` (2, 2) about ``centre``
        (zero: hold it)."""
        pos, _, vel, om = self.engine.state()
        n = self.n
        d = self.driven
        vel[:, :n][:, d] = rate @ (pos[:, :n][:, d] - centre[:, None])
        om[:n][d] = 0.0
        if self.engine.n_bodies > n:  # walls: their surfaces follow the affine map
            surf = self.walls_now(pos)
            for w, axis in enumerate((0, 0, 1, 1)):
                vel[:, n + w] = 0.0
                vel[axis, n + w] = rate[axis, axis] * (surf[w] - centre[axis])
        self.engine.set_velocities(vel, om)

    def walls_now(self, pos: np.ndarray) -> np.ndarray:
        """Current wall surfaces x_left, x_right, y_bottom, y_top."""
        n, rw = self.n, WALL_RADIUS
        if self.engine.n_bodies == n:
            return np.asarray(self.walls, float)
        return np.array([pos[0, n] + rw, pos[0, n + 1] - rw, pos[1, n + 2] + rw, pos[1, n + 3] - rw])

    def step(self) -> np.ndarray:
        """One step; returns the positions (2, B) after it."""
        eng = self.engine
        pos, _, vel, om = eng.state()
        c, force, torque = self.law.compute(pos, vel, om)
        eng.set_forces(force, torque)
        eng.step()
        self.contacts = c
        return eng.state()[0]

    def kinetic_energy(self) -> float:
        _, _, vel, om = self.engine.state()
        e, n, free = self.engine, self.n, ~self.driven
        return 0.5 * float(np.sum((e.mass * np.sum(vel[:, :n] ** 2, axis=0))[free])
                           + np.sum((e.moment * om[:n] ** 2)[free]))

    def state(self) -> dict:
        pos, ang, vel, om = self.engine.state()
        n = self.n
        return {"pos": pos[:, :n].copy(), "theta_p": ang[:n].copy(), "vel": vel[:, :n].copy(),
                "spin": om[:n].copy(), "walls": self.walls_now(pos), "law": self.law.state()}


# -- window measures -------------------------------------------------------------
def _window_mask(x: np.ndarray, window: np.ndarray) -> np.ndarray:
    """Points (2, M) inside the rectangle (x0, x1, y0, y1)."""
    return (x[0] > window[0]) & (x[0] < window[1]) & (x[1] > window[2]) & (x[1] < window[3])


def _triangles(x: np.ndarray, window: np.ndarray) -> np.ndarray:
    """Delaunay triangles (M, 3) of the points x (2, P) with centroid in the window."""
    tri = Delaunay(x.T).simplices
    centroid = x[:, tri].mean(axis=2)
    return tri[_window_mask(centroid, window)]


def _void_fraction(x: np.ndarray, radii: np.ndarray, tri: np.ndarray) -> float:
    """1 - (disk sectors r^2 theta / 2 at the vertices) / (triangle areas)."""
    a, b, c = (x[:, tri[:, k]] for k in range(3))
    area = 0.5 * np.abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    solid = 0.0
    for k, (p, q, s) in enumerate(((a, b, c), (b, c, a), (c, a, b))):
        u, v = q - p, s - p
        theta = np.abs(np.arctan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1]))
        solid += float(np.sum(0.5 * radii[tri[:, k]] ** 2 * theta))
    return 1.0 - solid / float(np.sum(area))


def _mean_gradient(x0: np.ndarray, x1: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Area-weighted mean displacement gradient H[a, b] = du_a/dx_b over the
    triangles ``tri`` of the reference points x0 (2, P), displaced to x1."""
    u = x1 - x0
    e1, e2 = x0[:, tri[:, 1]] - x0[:, tri[:, 0]], x0[:, tri[:, 2]] - x0[:, tri[:, 0]]
    d1, d2 = u[:, tri[:, 1]] - u[:, tri[:, 0]], u[:, tri[:, 2]] - u[:, tri[:, 0]]
    X = np.stack([e1, e2], axis=-1).transpose(1, 0, 2)  # (M, 2, 2): columns e1, e2
    U = np.stack([d1, d2], axis=-1).transpose(1, 0, 2)
    H = U @ np.linalg.inv(X)
    area = 0.5 * np.abs(np.linalg.det(X))
    return np.einsum("m,mab->ab", area, H) / float(np.sum(area))


def _stress_moment(c: Contacts, pos: np.ndarray, in_s: np.ndarray) -> np.ndarray:
    """sum over the sides of the contacts of the disks in S of f (x) (x_c - x_p) (2, 2)."""
    n = in_s.shape[0]
    i, j = c.i, c.j
    side_i = in_s[i]
    side_j = (j < n) & in_s[np.minimum(j, n - 1)]
    lev_i = c.point - pos[:, i]
    lev_j = c.point - pos[:, np.minimum(j, n - 1)]
    return (c.f * side_i) @ lev_i.T - (c.f * side_j) @ lev_j.T


def _network(c: Contacts, pos: np.ndarray, in_s: np.ndarray, kn: float, kt: float
             ) -> tuple[np.ndarray, dict]:
    """Uniform-strain stiffness block C_affine (2, 2) (times A_S) and the
    window's contact statistics, from the disk-disk contacts with f_n < 0."""
    n = in_s.shape[0]
    k = c.n_pp
    i, j, nrm, fn = c.i[:k], c.j[:k], c.n[:, :k], c.fn[:k]
    keep = fn < 0.0
    i, j, nrm, fn = i[keep], j[keep], nrm[:, keep], fn[keep]
    t = np.stack([-nrm[1], nrm[0]])
    d = np.hypot(*(pos[:, j] - pos[:, i]))
    assert c.point is not None              # the spring law records the contact points
    pt = c.point[:, :k][:, keep]
    # lever lengths of the sides in S (0 outside)
    lev = (in_s[i] * np.hypot(*(pt - pos[:, i])) + in_s[j] * np.hypot(*(pt - pos[:, j])))
    cols = []
    for e in (np.diag([1.0, 0.0]), np.diag([0.0, 1.0])):
        en = np.einsum("ab,bc->ac", e, nrm)
        df = kn * d * np.sum(nrm * en, axis=0) * nrm + kt * d * np.sum(t * en, axis=0) * t
        m = (df * lev) @ nrm.T
        cols.append([m[0, 0], m[1, 1]])
    deg = np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
    deg_s = deg[in_s]
    n0, n1 = int(np.count_nonzero(deg_s == 0)), int(np.count_nonzero(deg_s == 1))
    ns = int(deg_s.shape[0])
    touching = in_s[i] | in_s[j]
    stats = {"Z": float(deg_s.sum() / ns),
             "Z_mech": float((deg_s.sum() - n1) / (ns - n0 - n1)) if ns - n0 - n1 > 0 else float("nan"),
             "fn_mean": float(np.mean(fn[touching])) if touching.any() else float("nan"),
             "degree": deg}
    return np.array(cols).T, stats


def bulk_shear_moduli(C: ArrayLike) -> tuple[float, float]:
    """2D bulk and shear moduli (K, G) of the stiffness block ``C[a, b] =
    d sigma_aa / d eps_bb`` (a, b in {11, 22}) of ``sigma = K tr(eps) I + 2 G
    dev(eps)``: ``K = (C11 + C12 + C21 + C22) / 4``, ``G = (C11 + C22 - C12
    - C21) / 4`` (the isotropic part of an anisotropic C).

    >>> bulk_shear_moduli([[3.0, 1.0], [1.0, 3.0]])  # K + G = 3, K - G = 1
    (2.0, 1.0)
    """
    C = np.asarray(C, float)
    return float(C.sum() / 4.0), float((C[0, 0] + C[1, 1] - C[0, 1] - C[1, 0]) / 4.0)


def _block(ds_vol: np.ndarray, ds_dev: np.ndarray, de_vol: np.ndarray, de_dev: np.ndarray) -> np.ndarray:
    """C from two (stress change, strain) pairs, normal components only."""
    S = np.array([[ds_vol[0, 0], ds_dev[0, 0]], [ds_vol[1, 1], ds_dev[1, 1]]])
    E = np.array([[de_vol[0, 0], de_dev[0, 0]], [de_vol[1, 1], de_dev[1, 1]]])
    return S @ np.linalg.inv(E)


# -- the probe ---------------------------------------------------------------------
def strain_probe(packing: Packing, config: BiaxialConfig,
                 settings: ProbeSettings = ProbeSettings(), progress: bool = False) -> ProbeResult:
    """Measure the 2D bulk and shear moduli K, G (N/m) of ``packing`` under
    the spring law of ``config`` (``contact_law='spring'``: kn, kt,
    friction, normal_damping, dt_fraction, rolling ``none`` or ``ms_gs*``)
    at its isotropic state; see the module docstring for the method.

    Tangential springs start at zero (the packing file holds positions
    only); the reference state is relaxed with the boundary held first.
    """
    if not config.spring:
        raise ValueError(f"contact_law = {config.contact_law!r}; the strain probe needs 'spring'")
    if config.rolling == "elastic_plastic":
        raise ValueError("rolling = 'elastic_plastic'; the strain probe supports 'none', 'ms_gs' "
                         "and 'ms_gs_capped' (the spring law's own rolling)")
    u = Units.from_si(config.radius, config.density, config.confining_pressure)
    L = u.length
    radii = packing.radii / L
    n = radii.shape[0]
    box = np.asarray(packing.box, float) / L
    pos0 = packing.positions.T / L
    driven = np.zeros(n, bool)
    inset = settings.window_inset
    if settings.boundary == "frame":
        fw = settings.frame_width
        driven = ((pos0[0] < box[0] + fw) | (pos0[0] > box[1] - fw)
                  | (pos0[1] < box[2] + fw) | (pos0[1] > box[3] - fw))
        inset += fw
    window = box + np.array([inset, -inset, inset, -inset])
    if window[1] <= window[0] or window[3] <= window[2]:
        raise ValueError(f"window_inset = {settings.window_inset!r}; leaves no window in a box of "
                         f"{box[1] - box[0]:.3g} x {box[3] - box[2]:.3g} mean diameters")
    centre = np.array([0.5 * (box[0] + box[1]), 0.5 * (box[2] + box[3])])
    box_area = float((box[1] - box[0]) * (box[3] - box[2]))
    zero = {"pos": pos0, "theta_p": np.zeros(n), "vel": np.zeros((2, n)), "spin": np.zeros(n),
            "walls": box, "law": None}
    in_s = _window_mask(pos0, window) & ~driven
    ref = _Specimen(config, settings, radii, zero, driven)
    ref_steps, _ = _relax(ref, settings, box_area)
    s_ref, se_ref, ke_ref = _measure(ref, settings, box_area, in_s)
    st_ref = ref.state()
    x_ref = st_ref["pos"]
    c_aff, stats = _network(ref.contacts, x_ref, in_s, config.kn / config.confining_pressure,
                            config.kt / config.confining_pressure)
    tri_all = _triangles(x_ref, window)
    active = np.flatnonzero(stats["degree"] >= 2)
    tri_act = active[_triangles(x_ref[:, active], window)]
    disk_area = float(np.sum(np.pi * radii[in_s] ** 2))

    def area_of(x):
        return disk_area / (1.0 - _void_fraction(x, radii, tri_all))

    a_ref = area_of(x_ref)
    sig_ref = s_ref / a_ref
    strains, changes, steps, se, ke_max, slide_max = {}, {}, {"reference": ref_steps}, {}, ke_ref, 0.0
    for name, sign in _PROBES:
        key = f"{name}{'+' if sign > 0 else '-'}"
        sp = _Specimen(config, settings, radii, st_ref, driven)
        rate = sign * settings.strain * _DIRECTIONS[name] / (settings.ramp_steps * sp.engine.dt)
        sp.set_rate(rate, centre)
        for _ in range(settings.ramp_steps):
            sp.step()
        sp.set_rate(np.zeros((2, 2)), centre)
        steps[key], _ = _relax(sp, settings, box_area)
        s_k, se_k, ke_k = _measure(sp, settings, box_area, in_s)
        x_k = sp.state()["pos"]
        a_k = area_of(x_k)
        changes[key] = s_k / a_k - sig_ref
        se[key] = np.hypot(se_k / a_k, se_ref / a_ref)
        H = _mean_gradient(x_ref, x_k, tri_act)
        strains[key] = 0.5 * (H + H.T)
        ke_max = max(ke_max, ke_k)
        k = sp.contacts.n_pp
        nc = int(np.count_nonzero(sp.contacts.fn[:k] < 0))
        assert sp.contacts.slide is not None    # the spring law records sliding
        slide_max = max(slide_max, float(np.count_nonzero(sp.contacts.slide[:k]) / max(nc, 1)))
        if progress:
            print(f"probe {key}: relax {steps[key]} steps, strain {np.round(strains[key].ravel() / settings.strain, 4)}"
                  f" e, stress change {np.round(changes[key].ravel() * 1e3, 4)} e-3 p, KE ratio {ke_k:.2e}",
                  flush=True)

    def half(a, b):
        return 0.5 * (a - b)

    C = _block(half(changes["vol+"], changes["vol-"]), half(changes["dev+"], changes["dev-"]),
               half(strains["vol+"], strains["vol-"]), half(strains["dev+"], strains["dev-"]))
    C_plus = _block(changes["vol+"], changes["dev+"], strains["vol+"], strains["dev+"])
    C_minus = _block(changes["vol-"], changes["dev-"], strains["vol-"], strains["dev-"])
    K, G = bulk_shear_moduli(C)
    Kp, Gp = bulk_shear_moduli(C_plus)
    Km, Gm = bulk_shear_moduli(C_minus)
    # time-fluctuation error: pressure / shear stress SE over twice the strain
    e_v = abs(np.trace(half(strains["vol+"], strains["vol-"])))
    e_d = abs(half(strains["dev+"], strains["dev-"])[0, 0] - half(strains["dev+"], strains["dev-"])[1, 1])
    K_se = math.hypot(np.trace(se["vol+"]) / 2, np.trace(se["vol-"]) / 2) / 2 / e_v
    G_se = math.hypot((se["dev+"][0, 0] + se["dev+"][1, 1]) / 2,
                      (se["dev-"][0, 0] + se["dev-"][1, 1]) / 2) / 2 / e_d
    Ka, Ga = bulk_shear_moduli(c_aff / a_ref)
    s = u.stress
    return ProbeResult(K=K * s, G=G * s, K_plus=Kp * s, K_minus=Km * s, G_plus=Gp * s, G_minus=Gm * s,
                       K_se=float(K_se * s), G_se=float(G_se * s), C=C * s, K_affine=Ka * s, G_affine=Ga * s,
                       pressure=float(-0.5 * np.trace(sig_ref)) * s, fn_mean=stats["fn_mean"] * u.force,
                       nu=1.0 - disk_area / a_ref, Z=stats["Z"], Z_mech=stats["Z_mech"],
                       n_window=int(np.count_nonzero(in_s)), ke_ratio_max=ke_max, sliding_max=slide_max,
                       strain_measured=strains, stress_change={k: v * s for k, v in changes.items()},
                       relax_steps=steps)


def _relax(sp: _Specimen, settings: ProbeSettings, box_area: float) -> tuple[int, float]:
    """Step with the boundary held until KE / (p A) < ke_ratio (checked every
    50 steps, at least relax_min_steps); returns (steps, last ratio)."""
    steps, ratio = 0, float("inf")
    while steps < settings.relax_max_steps:
        sp.step()
        steps += 1
        if steps % 50 == 0:
            ratio = sp.kinetic_energy() / box_area
            if not math.isfinite(ratio):
                raise RuntimeError(f"strain probe: non-finite kinetic energy after {steps} steps")
            if steps >= settings.relax_min_steps and ratio < settings.ke_ratio:
                break
    return steps, ratio


def _measure(sp: _Specimen, settings: ProbeSettings, box_area: float, in_s: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, float]:
    """The window's stress moment (2, 2) averaged over ``measure_steps``
    more steps (sampled every ``sample_every``), its standard deviation over
    the samples, and the final KE / (p A)."""
    samples = []
    for k in range(settings.measure_steps):
        pos = sp.step()
        if k % settings.sample_every == 0:
            samples.append(_stress_moment(sp.contacts, pos[:, :sp.n], in_s))
    m = np.array(samples)
    return m.mean(axis=0), m.std(axis=0), sp.kinetic_energy() / box_area
