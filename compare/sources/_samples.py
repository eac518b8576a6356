"""The one front door of compare to the DEM's and the model's outputs.

Two types, the same for both sources:

* :class:`Sample` — the contacts of one state: directions θ from x1,
  weights, f^n, f^t, mode, the particle count and the number of
  independent contacts.  A DEM snapshot region gives one entry per contact
  *side* (weight 1; :func:`dem_sample`); the model at a state (ε, κ, ν)
  gives one entry per node of a uniform direction grid with the weight
  Φ(θ_k) Δθ of its active contacts (:func:`model_sample`, eq. (1.3)).  Every
  measure (fabric, direction density, force anisotropy, modes, void ratio)
  takes a sample, so one formula serves both sides: a weighted mean
  Σ w g / Σ w is the DEM's mean over contact sides and the model's
  ∫Φ g dθ / ∫Φ dθ (the midpoint rule on a periodic grid, spectrally
  accurate for smooth integrands).
* :data:`LOADING_PATH_COLUMNS` — a loading path, one row per state:
  :func:`dem_history` of a DEM run, :func:`model_history` of a model
  result.

q/p is :func:`q_over_p` = (σ11 − σ22)/(−σ11 − σ22), > 0 under axial
compression, on both sides.  SI units; angles in rad counter-clockwise from
x1; the paper's sign (tension positive, compression f_n < 0).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike
import pandas as pd

import continuum
import dem

from .._angles import TWO_PI
from ._region import DEFAULT_EXCLUDE, ids_to_index, region_mask
from ._snapshot_cache import CachedRun

__all__ = ["Sample", "dem_sample", "model_sample", "density_sample", "q_over_p", "LOADING_PATH_COLUMNS", "dem_history", "model_history", "MODEL_GRID",
           "model_stage_sample", "CONTACT_MODES", "ContactSides", "contact_sides"]

#: the modes of a contact in a sample (continuum's names without NC, dem's MODES)
CONTACT_MODES = tuple(continuum.MODE_NAMES[1:])

#: directions of the model's samples (uniform grid, nodes at (k + ½) 2π/K)
MODEL_GRID = 720

#: columns of a loading path, both sources: axial strain −ε22 (> 0 in
#: compression), ε11, ε22 (the specimen's / the homogeneous state's), q/p,
#: ν (void area / total area, the paper's "void ratio", a porosity),
#: Z (active contacts per particle)
LOADING_PATH_COLUMNS = ("axial_strain", "eps11", "eps22", "q_over_p", "nu", "Z")


def q_over_p(s11: float | np.ndarray, s22: float | np.ndarray) -> np.ndarray:
    """q/p = (σ11 − σ22)/(−σ11 − σ22) (N/m over N/m), > 0 when the axial
    stress σ22 is the larger compression; scalars or arrays.

    >>> float(q_over_p(-1.0, -3.0))
    0.5
    """
    s11, s22 = np.asarray(s11, dtype=float), np.asarray(s22, dtype=float)
    return (s11 - s22) / (-s11 - s22)


@dataclass(frozen=True, eq=False)
class Sample:
    """The contacts of one state, DEM or model (see the module docstring).

    theta (S,) rad from x1 in [0, 2π); weight (S,) contacts per entry
    (DEM: 1 per contact side; model: Φ(θ_k) Δθ per particle, so
    Σ weight / n_particles = Z); fn, ft (S,) N per unit thickness (f_n < 0
    in compression); mode (S,) str, ``MS``, ``GS+``, ``GS-``.

    n_particles : int
        Region disks (DEM); 1 for the model (its weights are per particle).
    n_independent : float
        Independent directions behind the averages (DEM: S² / Σ_c m_c² with
        m_c ∈ {1, 2} the sides of contact c in the region); ``inf`` for the model.
    degree : (n_particles,) int ndarray or None
        DEM: compressive disk–disk contacts of each region disk (for Z_mech,
        rattlers); None for the model.
    source : str
        ``"dem"`` or ``"model"``.
    nu : float
        The model's ν at the state; NaN for the DEM (its ν is a measure of
        the geometry: :func:`compare.void_fraction`).
    q_over_p : float
        q/p of the model's state (its stress); NaN for the DEM (its q/p at
        the snapshot's instant is a measure of the contacts:
        :func:`compare.love_weber`).
    snapshot, mask :
        DEM: the snapshot and the region mask over its particles (the
        geometry the void measure needs); None for the model.
    """

    theta: np.ndarray
    weight: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    mode: np.ndarray
    n_particles: int
    n_independent: float
    degree: np.ndarray | None
    source: str
    nu: float = float("nan")
    q_over_p: float = float("nan")
    snapshot: dem.Snapshot | None = None
    mask: np.ndarray | None = None

    @property
    def n_sides(self) -> int:
        """Entries of the sample (DEM: contact sides; model: active grid nodes)."""
        return int(self.theta.size)

    @property
    def total(self) -> float:
        """Σ weight (DEM: contact sides; model: Z)."""
        return float(np.sum(self.weight))

    def mean(self, g: ArrayLike) -> float | complex:
        """Σ w g / Σ w: the DEM's mean over contact sides, the model's
        ∫Φ g dθ / ∫Φ dθ (NaN for an empty sample)."""
        if self.n_sides == 0:
            return float("nan")
        r = np.sum(self.weight * np.asarray(g)) / self.total
        return complex(r) if np.iscomplexobj(r) else float(r)


def dem_sample(snapshot: dem.Snapshot, particles: ArrayLike | None = None,
               exclude: float = DEFAULT_EXCLUDE) -> Sample:
    """The contacts of a region of a DEM snapshot (:class:`dem.Snapshot`).

    Region as in :func:`compare.region_mask` (``particles``, boundary layer
    ``exclude`` in mean diameters).  Disk–disk contacts (``kind ==
    "particle"``) with f_n < 0, each counted from both particles when they
    are in the region: direction θ = atan2(n_y, n_x) from i, θ + π from j,
    with the same (f_n, f_t, mode) (dem.Snapshot: the numbers describe the
    force on j in j's basis as well).  The sample's ``q_over_p`` is NaN:
    the DEM's q/p at the snapshot is a measure of its contacts
    (:func:`compare.love_weber`), not the run history's interval average.
    """
    mask = region_mask(snapshot, particles, exclude)
    n_region = int(np.count_nonzero(mask))
    if n_region == 0:
        raise ValueError("the region has no particles (check particles= and exclude=)")
    cs = contact_sides(snapshot, mask)
    C = cs.contacts
    th = np.arctan2(C["ny"].to_numpy(), C["nx"].to_numpy())
    fn, ft = C["fn"].to_numpy(dtype=float), C["ft"].to_numpy(dtype=float)
    mode = C["mode"].to_numpy().astype(str)
    theta = np.mod(np.concatenate([th[cs.in_i], th[cs.in_j] + np.pi]), TWO_PI)
    sides = cs.sides
    return Sample(theta=theta, weight=np.ones(sides.size), fn=fn[sides], ft=ft[sides],
                  mode=mode[sides], n_particles=n_region, n_independent=cs.n_independent,
                  degree=cs.degree[mask], source="dem", snapshot=snapshot, mask=mask)


class ContactSides(NamedTuple):
    """The compressive disk–disk contacts of a snapshot and their sides in a
    region (:func:`contact_sides`).

    contacts : DataFrame, the rows of ``snapshot.contacts`` kept (``kind ==
    "particle"``, f_n < 0); i, j (C,) int, the row in ``snapshot.particles``
    of each one's disks; in_i, in_j (C,) bool, the disk in the region (the
    contact has that side); degree (N,) int, kept contacts of every disk.
    """

    contacts: pd.DataFrame
    i: np.ndarray
    j: np.ndarray
    in_i: np.ndarray
    in_j: np.ndarray
    degree: np.ndarray

    @property
    def sides(self) -> np.ndarray:
        """The contact (row of ``contacts``) of each side: the i sides, then the j sides."""
        rows = np.arange(self.i.size)
        return np.concatenate([rows[self.in_i], rows[self.in_j]])

    @property
    def n_independent(self) -> float:
        """S² / Σ_c m_c² with m_c ∈ {0, 1, 2} the sides of contact c (0 without sides)."""
        m = self.in_i.astype(np.int64) + self.in_j
        s = int(m.sum())
        return s * s / float(np.sum(m * m)) if s else 0.0


def contact_sides(snapshot: dem.Snapshot, mask: np.ndarray) -> ContactSides:
    """The contacts :func:`dem_sample` counts and their sides in the region
    ``mask`` (N,) over ``snapshot.particles``: disk–disk (``kind ==
    "particle"``) with f_n < 0, a side for each of the two disks in the
    region (:class:`ContactSides`)."""
    P, C = snapshot.particles, snapshot.contacts
    ids = P["id"].to_numpy()
    keep = (C["kind"].to_numpy() == "particle") & (C["fn"].to_numpy(dtype=float) < 0)
    C = C[keep].reset_index(drop=True)
    ii = ids_to_index(ids, C["i"].to_numpy(), "contacts.i")
    jj = ids_to_index(ids, C["j"].to_numpy(), "contacts.j")
    degree = np.bincount(ii, minlength=len(P)) + np.bincount(jj, minlength=len(P))
    return ContactSides(contacts=C, i=ii, j=jj, in_i=mask[ii], in_j=mask[jj], degree=degree)


def density_sample(phi: ArrayLike | Callable, fn: ArrayLike | Callable | None = None,
                   ft: ArrayLike | Callable | None = None, mode: ArrayLike | None = None, *,
                   nu: float = float("nan"), q_over_p: float = float("nan"),
                   level_weights: ArrayLike | None = None) -> Sample:
    """A sample of a continuous contact density on the uniform grid
    θ_k = (k + ½) 2π/K, k = 0 … K−1 (rad from x1): ``phi`` (K,) contacts per
    particle per radian at θ_k (∫Φ dθ = Z), or a function of θ; ``fn``,
    ``ft`` (K,) N or functions (None: 0); ``mode`` (K,) labels (None: all
    ``MS``).  Weights Φ(θ_k) 2π/K; nodes with Φ = 0 or mode ``NC`` are left
    out (no contacts).  ``level_weights`` (J,): the direction's contacts in
    J levels of these shares (a force distribution of the model,
    :func:`continuum.force_levels`); ``fn``, ``ft``, ``mode`` are then
    (K, J), one entry per direction and level, of weight Φ(θ_k) 2π/K w_j.

    >>> s = density_sample(lambda t: 4 / (2 * np.pi) * (1 + 0.3 * np.cos(2 * t)), nu=0.2)
    >>> round(s.total, 12), s.n_sides
    (4.0, 720)
    """
    if callable(phi):
        th = (np.arange(MODEL_GRID) + 0.5) * TWO_PI / MODEL_GRID
        phi = phi(th)
    phi = np.asarray(phi, dtype=float)
    if phi.ndim != 1 or phi.size < 3:
        raise ValueError(f"phi.shape = {phi.shape}; expected (K,) with K >= 3")
    k = phi.size
    th = (np.arange(k) + 0.5) * TWO_PI / k

    share = np.ones(1) if level_weights is None else np.asarray(level_weights, dtype=float)
    shape = (k,) if level_weights is None else (k, share.size)

    def values(v: ArrayLike | Callable | None, default: float | str) -> np.ndarray:
        v = np.full(shape, default) if v is None else np.asarray(v(th) if callable(v) else v)
        if v.shape != shape:
            raise ValueError(f"values.shape = {v.shape}; expected {shape} like phi"
                             + ("" if level_weights is None else " and level_weights"))
        return v.reshape(k, -1)

    fn, ft = values(fn, 0.0).astype(float), values(ft, 0.0).astype(float)
    mode = values(mode, "MS").astype(str)
    if np.any(phi < 0):
        raise ValueError(f"phi has negative values (min {phi.min()!r}); expected a density >= 0")
    weight = (phi * TWO_PI / k)[:, None] * share
    use = (weight > 0) & (mode != "NC")
    if not np.any(use):
        raise ValueError("phi has no active direction; expected a density with ∫Φ dθ > 0")
    th = np.broadcast_to(th[:, None], use.shape)
    return Sample(theta=th[use], weight=weight[use], fn=fn[use], ft=ft[use],
                  mode=mode[use], n_particles=1, n_independent=float("inf"), degree=None,
                  source="model", nu=float(nu), q_over_p=float(q_over_p))


def model_sample(params: continuum.ModelParams, eps: ArrayLike, kappa: ArrayLike = (0.0, 0.0),
                 nu: float | None = None,
                 grid: int = MODEL_GRID, coordination: float | None = None) -> Sample:
    """The model's contacts at the state (ε, κ, ν): continuum's contact laws
    (eqs (2.3)–(2.7), :func:`continuum.contact_force_levels`: with a force
    distribution of the parameters, each direction's contacts in its levels,
    weighted as :func:`continuum.force_levels`) and density (1.3)
    (:func:`continuum.contact_density` with N(ν) of the parameters' law,
    (2.16) or the jamming law: :func:`continuum.coordination_law`) on the grid of
    :func:`density_sample` (``grid`` directions), its q/p from
    :func:`continuum.stress` (closed form (2.13)).

    ``params`` a :class:`continuum.ModelParams` (a result's
    ``result.params``); ``eps`` (2, 2) ε_qr, ``kappa`` (2,) 1/m, ``nu`` (None: ν0);
    ``coordination`` None: N(ν), or the N of Φ and of a = (1 − ν)N/(2πR)
    (:func:`continuum.stress`).

    >>> s = model_sample(continuum.paper_params(), np.zeros((2, 2)))
    >>> round(s.total, 6) == round(float(continuum.coordination_number(0.2)), 6), s.q_over_p
    (True, 0.0)
    """
    nu = params.nu0 if nu is None else float(nu)
    eps = np.asarray(eps, dtype=float)
    kappa = np.asarray(kappa, dtype=float)
    th = (np.arange(grid) + 0.5) * TWO_PI / grid
    fn, ft, _, mode = continuum.contact_force_levels(params, th - params.m_angle, eps, kappa)
    n = continuum.coordination_law(params).n(nu) if coordination is None else float(coordination)
    phi = continuum.contact_density(params, th - params.m_angle, n)
    sig = continuum.stress(params, eps, kappa, nu, coordination=coordination).sigma
    names = np.asarray(continuum.MODE_NAMES)[np.asarray(mode, dtype=int)]
    return density_sample(phi, fn, ft, names, nu=nu,
                          q_over_p=float(q_over_p(sig[0, 0], sig[1, 1])) + 0.0,
                          level_weights=continuum.force_levels(params)[1])


def dem_history(run: dem.Run | CachedRun) -> pd.DataFrame:
    """The loading path of a DEM run (:class:`dem.Run`), columns
    :data:`LOADING_PATH_COLUMNS`: the specimen's (boundary) strains, q/p of the
    boundary stresses (time averages over the output interval that ends at
    each row, so half an interval behind the row's strain; the q/p at a
    snapshot's instant is :func:`compare.love_weber`'s), ν of the
    whole specimen (1 − Σ disk area / specimen area) and Z of the
    compressive disk–disk contacts."""
    h = run.history
    return pd.DataFrame({"axial_strain": -h["eps22"].to_numpy(dtype=float) + 0.0,
                         "eps11": h["eps11"], "eps22": h["eps22"], "q_over_p": h["q_over_p"],
                         "nu": h["void_fraction"], "Z": h["Z"]}, columns=list(LOADING_PATH_COLUMNS))


def model_history(result: continuum.BiaxialResult) -> pd.DataFrame:
    """The homogeneous stage of a model result (:class:`continuum.BiaxialResult`),
    columns :data:`LOADING_PATH_COLUMNS` (Z = N_active, ∫Φ over the contact regions)."""
    h = result.history
    return pd.DataFrame({"axial_strain": -h["eps22"].to_numpy(dtype=float) + 0.0,
                         "eps11": h["eps11"], "eps22": h["eps22"],
                         "q_over_p": q_over_p(h["sigma11"], h["sigma22"]), "nu": h["nu"],
                         "Z": h["N_active"]}, columns=list(LOADING_PATH_COLUMNS))


def model_stage_sample(result: continuum.BiaxialResult, stage: int, grid: int = MODEL_GRID) -> Sample:
    """:func:`model_sample` at the state of stage ``stage`` (1, 2, 3) of a
    :class:`continuum.BiaxialResult` (its ``stages["states"]`` row: ε_qr,
    κ, ν)."""
    st = result.stages["states"]
    rows = st[st["stage"] == stage]
    if not len(rows):
        raise ValueError(f"the model result has no stage {stage} (stages: "
                         f"{sorted(st['stage'].tolist())})")
    r = rows.iloc[0]
    eps = np.array([[r["eps11"], r["eps12"]], [r["eps21"], r["eps22"]]], dtype=float)
    return model_sample(result.params, eps, np.array([r["kappa1"], r["kappa2"]], dtype=float),
                        float(r["nu"]), grid)
