"""The attribution ladder: which of the model's assumptions costs what share
of the model–DEM gap, snapshot by snapshot along the loading path.

The model (sections 1–2 of the paper) is a uniform-strain (Voigt) estimate
on a mean-field contact network: Φ(θ) = N(ν)/(2π)(1 + χ cos 2(θ − m)) contacts
per radian (1.3) with N(ν) of (2.16), all with the initial force
f_initial(1 + χ* cos(2θ + φ)) (2.3), moved affinely (2.4), (2.6) (κ = 0
here), cut at no tension (2.2) and capped at μ|f^n| (2.7), summed into
σ = a(ν)[P + Qε + …] (2.13), a = (1 − ν)N/(2πR) (2.15).  The same estimate
on the real packing's own network is the one of Kruyt & Rothenburg (2002),
"Micromechanical bounds for the effective elastic moduli of granular
materials", Int. J. Solids Struct. 39, 311–324, and Agnolin & Kruyt (2008),
"On the elastic moduli of two-dimensional assemblies of disks: relevance
and modeling of fluctuations in particle displacements and rotations",
Comput. Math. Appl. 55, 245–256: the contacts of a real assembly do not
follow the average strain, and the fluctuations relax the stiffness (in
the tangential direction mostly through rotations).

:func:`attribute` evaluates, at every DEM snapshot k, with E_k the interior
region's best-fit strain since snapshot 0 (sym H_k, :func:`compare.region_strain`,
as :func:`compare.path_table`), a ladder of states, each step adding one
substitution to the step before (:data:`ATTRIBUTION_STEPS`):

* ``model`` — the model at E_k, ν = void_ratio(ν0, E_k) (the path's
  ``model_kinematic``: :func:`compare.model_sample`, closed form (2.13)).
* ``coordination`` — N(ν) → the DEM's Z_k (compressive contact sides per
  region disk) in Φ and in a = (1 − ν)N/(2πR), and the ν left in a → the
  DEM's measured void fraction, the nominal one (:func:`compare.void_fraction`
  ``nu``): with N given, the only ν left is the (1 − ν)/(πR) of (1.1), the
  disks per unit area πR²/A_cell, which counts every overlap twice as the
  nominal ν does (the true void fraction is what N(ν) of (2.16) would read,
  and N is no longer read from ν); the closed form again, so that only p
  moves (by (1 − ν_dem)Z/((1 − ν)N(ν))).  The DEM's
  Z counts active contacts, N all contacts of Φ: where the model has lost
  contacts (f^n ≥ 0 over some θ) the active coordination of this step is
  below Z_k.
* ``network`` — the DEM's own contact network of snapshot 0: every interior
  contact side (as :func:`compare.dem_sample` counts them) with its
  direction n, branch length ℓ = |x_j − x_i|, its own f^n_0, f^t_0 and lever
  x_c − x_p, moved affinely by E_k (Δu^n = ℓ n·E n, Δu^t = ℓ t·E n: (2.4),
  (2.6) with 2R → ℓ), with the model's kn, kt and the no-tension rule and no
  Coulomb cap; σ by Love–Weber Σ f ⊗ (x_c − x_p) / A_k over the disks
  :func:`compare.love_weber` sums at snapshot 0 (its interior cells), with
  A_k = A_0 det(I + H_k), A_0 the Σ of their power-cell areas at snapshot 0
  (so at E = 0 this is the DEM's own Love–Weber stress of snapshot 0; the
  network is not re-tessellated as it deforms).  Modes by the Coulomb criterion on the
  uncapped force (|f^t| ≥ μ|f^n| → GS±): the sliding fraction is "what would
  slide".
* ``sliding`` — as ``network`` with the cap f^t = sign μ|f^n| on each
  contact's own force (the model's full law, :func:`continuum.contact_law`).
* ``kinematics`` — as ``sliding`` with Δu^n, Δu^t scaled by the DEM's
  measured mean affinities α_n, α_t over the same increment
  (:func:`compare.contact_kinematics` from snapshot 0 to k; 1 where the
  increment has no strain to scale).
* ``dem`` — the DEM at snapshot k: q/p and p of :func:`compare.love_weber` of
  the interior at the snapshot instant, a_n, a_t, the sliding fraction and Z
  of :func:`compare.dem_sample`.
* ``residual`` — dem − kinematics (values are differences): what the
  mean-field description of the contact motion misses — the contacts'
  scatter about the mean affinity, contacts made and lost, the rotation and
  stretch of the network (σ of the ladder uses snapshot 0's geometry, as
  the small-strain model does) and the dashpots.

Measures (:data:`ATTRIBUTION_MEASURES`, the same estimators on every step):
q/p = (σ11 − σ22)/(−σ11 − σ22), p = −(σ11 + σ22)/2 (N/m), a_n, a_t of
:func:`compare.force_anisotropy`, the sliding fraction (GS+ and GS−) of
:func:`compare.mode_fractions`, Z = active sides per region disk (the model:
∫Φ over its active directions).  ``share_<m>`` of a step is (value after the
step − value before) / (dem − model) at that snapshot (the residual's:
residual / (dem − model)), so the shares of the five rows ``coordination``
… ``residual`` add up to 1; NaN at snapshot 0 (no strain, no gap), where
the model is not defined (ν outside the range of (2.16)) and where
|dem − model| ≤ :data:`SHARE_FLOOR` max(|dem|, |model|) (a gap below 1 % of
the measure is no gap to share).

:attr:`Attribution.alone` applies each substitution alone to ``model``
(:data:`ALONE_STEPS`), so the order dependence is visible: ``coordination``
(the ladder's first step), ``network`` (the DEM network with the model's full
law, cap included: the ladder's ``sliding`` step), ``kinematics`` (the
model's own mean-field contacts, Φ on the direction grid of
:func:`compare.model_sample`, through the same per-contact evaluator, with
α_n, α_t) and ``grid`` (that evaluator at α = 1): ``grid`` − ``model`` is the
grid's quadrature error (the midpoint rule on an integrand with kinks at the
mode transitions, O(Δθ²)), which ``kinematics`` alone carries too.  Two more
rows split the ladder's ``kinematics`` step into its normal and tangential
parts: ``kinematics_normal`` (the ``sliding`` state with α_n alone) and
``kinematics_tangential`` (with α_t alone), their shares taken from
``sliding`` (so the two add up to the ``kinematics`` share but for the
interaction of the two slopes).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import continuum
import dem

from .._angles import TWO_PI
from ..measures import (contact_kinematics, fabric, force_anisotropy, love_weber,
                        mode_fractions, region_strain, void_fraction)
from ..measures._voids import interior_cells

if TYPE_CHECKING:
    from ..sources import CachedRun
from ..sources import (DEFAULT_EXCLUDE, MODEL_GRID, Sample, contact_sides, dem_sample,
                       model_sample, q_over_p, region_mask)

__all__ = ["ATTRIBUTION_STEPS", "ALONE_STEPS", "ATTRIBUTION_MEASURES", "ATTRIBUTION_COLUMNS",
           "SHARE_FLOOR", "Attribution", "attribute"]

#: the ladder's rows, in order (module docstring)
#: the DEM's contacts are classified with this margin below the Coulomb cap
#: (``continuum.contact_law(cap_rtol=)``): one that slides sits on its cap to
#: the last bits, and without the margin the model's law labelled about half
#: of them sliding, by rounding (the ladder's network at zero strain gave a
#: sliding fraction of 0.086 where the DEM's is 0.185)
DEM_CAP_RTOL = 1e-12
ATTRIBUTION_STEPS = ("model", "coordination", "network", "sliding", "kinematics", "dem",
                     "residual")
#: the substitutions applied alone to the model (module docstring)
ALONE_STEPS = ("coordination", "network", "kinematics", "grid", "kinematics_normal",
               "kinematics_tangential")
#: the measures of every step
ATTRIBUTION_MEASURES = ("q_over_p", "p", "a_n", "a_t", "sliding_fraction", "Z")
#: columns of both tables
ATTRIBUTION_COLUMNS = (("snapshot", "eps22_boundary", "eps22", "alpha_n", "alpha_t", "step")
                       + ATTRIBUTION_MEASURES
                       + tuple(f"share_{m}" for m in ATTRIBUTION_MEASURES))
#: shares are NaN where |dem − model| is at most this fraction of max(|dem|, |model|)
SHARE_FLOOR = 0.01
_NAMES = np.asarray(continuum.MODE_NAMES)
_NAN = float("nan")


@dataclass(frozen=True, eq=False)
class _Network:
    """Contact sides at the reference state: unit normal n and tangent t
    (S, 2) from the side's disk, branch length ℓ (S,) m, initial forces
    f^n_0, f^t_0 (S,) N, lever x_c − x_p (S, 2) m, weight (S,) contacts
    per side (the measures' weights), stress_weight (S,) (the stress's: a
    DEM side counts where its disk's cell is one of ``area``), area m² (the
    reference area of the stress: cells of the DEM, one cell of the model);
    particles behind the weights, independent contacts, source, and the
    margin below the Coulomb cap that counts as sliding (:data:`DEM_CAP_RTOL`
    for the DEM's contacts, 0 for the model's)."""

    n: np.ndarray
    t: np.ndarray
    ell: np.ndarray
    fn0: np.ndarray
    ft0: np.ndarray
    lever: np.ndarray
    weight: np.ndarray
    stress_weight: np.ndarray
    area: float
    n_particles: int
    n_independent: float
    source: str
    cap_rtol: float = 0.0


def _dem_network(snapshot, mask) -> _Network:
    """The sides :func:`compare.dem_sample` counts in the region ``mask``;
    the stress sums the sides of the disks :func:`compare.love_weber` sums
    (its interior cells) over their cells' area."""
    cells, use = interior_cells(snapshot, mask)
    cs = contact_sides(snapshot, mask)
    C, P = cs.contacts, snapshot.particles
    x = P[["x", "y"]].to_numpy(dtype=float)
    nrm = C[["nx", "ny"]].to_numpy(dtype=float)
    point = C[["cx", "cy"]].to_numpy(dtype=float)
    ell = np.linalg.norm(x[cs.j] - x[cs.i], axis=1)
    si, sj = np.flatnonzero(cs.in_i), np.flatnonzero(cs.in_j)
    n = np.concatenate([nrm[si], -nrm[sj]])      # j sees the contact along −n, −t
    lever = np.concatenate([point[si] - x[cs.i[si]], point[sj] - x[cs.j[sj]]])
    side = cs.sides
    disk = np.concatenate([cs.i[si], cs.j[sj]])
    return _Network(n=n, t=np.column_stack([-n[:, 1], n[:, 0]]), ell=ell[side],
                    fn0=C["fn"].to_numpy(dtype=float)[side], ft0=C["ft"].to_numpy(dtype=float)[side],
                    lever=lever, weight=np.ones(side.size), stress_weight=use[disk].astype(float),
                    area=float(np.sum(cells.area[use])), n_particles=int(np.count_nonzero(mask)),
                    n_independent=cs.n_independent, source="dem", cap_rtol=DEM_CAP_RTOL)


def _model_network(p: continuum.ModelParams, nu: float, grid: int) -> _Network:
    """The model's mean-field contacts of one particle at ν: the grid of
    :func:`compare.model_sample`, weights Φ(θ_k) 2π/K with N(ν), ℓ = 2R,
    lever R n, f^n_0 of (2.3), f^t_0 = 0 (N(ν) of the law of ``p``,
    :func:`continuum.coordination_law`)."""
    th = (np.arange(grid) + 0.5) * TWO_PI / grid - p.m_angle
    n, t = continuum.directions(p, th)
    w = continuum.contact_density(p, th, continuum.coordination_law(p).n(nu)) * TWO_PI / grid
    return _Network(n=n, t=t, ell=np.full(grid, 2 * p.R),
                    fn0=continuum.initial_normal_force(p, th), ft0=np.zeros(grid),
                    lever=p.R * n, weight=w, stress_weight=w,
                    area=math.pi * p.R ** 2 / (1.0 - nu), n_particles=1,
                    n_independent=float("inf"), source="model")


def _stress_measures(sigma, sample) -> dict:
    """:data:`ATTRIBUTION_MEASURES` of a stress (2, 2) N/m and a sample."""
    s11, s22 = float(sigma[0, 0]), float(sigma[1, 1])
    fa = force_anisotropy(sample) if sample.n_sides and fabric(sample).a_c < 1 else None
    frac = mode_fractions(sample)
    return {"q_over_p": float(q_over_p(s11, s22)) + 0.0, "p": -0.5 * (s11 + s22),
            "a_n": fa.a_n if fa else _NAN, "a_t": fa.a_t if fa else _NAN,
            "sliding_fraction": frac["GS+"] + frac["GS-"],
            "Z": sample.total / sample.n_particles}


def _evaluate(net: _Network, E, J: float, p: continuum.ModelParams, *, cap: bool,
              alpha_n: float = 1.0, alpha_t: float = 1.0) -> dict:
    """The network moved affinely by the strain E (2, 2), scaled by α_n, α_t:
    Δu^n = α_n ℓ n·E n, Δu^t = α_t ℓ t·E n (+ f^t_0/kt, the initial spring),
    forces by :func:`continuum.contact_law` (the cap μ|f^n| with ``cap``, none
    without; modes by the Coulomb criterion either way); σ = Σ w_σ f ⊗ lever /
    (A J), J the area ratio; the measures of the active sides."""
    du_n = alpha_n * net.ell * np.einsum("ka,ab,kb->k", net.n, E, net.n)
    du_t = alpha_t * net.ell * np.einsum("ka,ab,kb->k", net.t, E, net.n) + net.ft0 / p.kt
    fn, ft, mode = continuum.contact_law(net.fn0, du_n, du_t, p.kn, p.kt, p.mu,
                                         cap_rtol=net.cap_rtol)
    if not cap:
        _, ft, _ = continuum.contact_law(net.fn0, du_n, du_t, p.kn, p.kt, math.inf)
    f = fn[:, None] * net.n + ft[:, None] * net.t
    sigma = np.einsum("k,ka,kb->ab", net.stress_weight, f, net.lever) / (net.area * J)
    on = mode != continuum.NC
    theta = np.mod(np.arctan2(net.n[on, 1], net.n[on, 0]), TWO_PI)
    sample = Sample(theta=theta, weight=net.weight[on], fn=fn[on], ft=ft[on],
                    mode=_NAMES[mode[on]], n_particles=net.n_particles,
                    n_independent=net.n_independent, degree=None, source=net.source)
    return _stress_measures(sigma, sample)


def _closed_form(p, E, nu, coordination=None) -> dict:
    """The model's measures at (E, ν) (closed form; NaN where ν leaves the
    range of the coordination law of ``p`` ((2.16) or the jamming law), unless
    ``coordination`` gives N)."""
    if (coordination is None and continuum.coordination_law(p).out_of_range(nu)) \
            or not 0.0 <= nu < 1.0:
        return dict.fromkeys(ATTRIBUTION_MEASURES, _NAN)
    s = model_sample(p, E, nu=nu, coordination=coordination)
    sigma = continuum.stress(p, E, np.zeros(2), nu, coordination=coordination).sigma
    return _stress_measures(sigma, s)   # q/p: the path's model_kinematic, the same stress


def _dem_measures(s, exclude) -> tuple[dict, float]:
    """The DEM's measures at snapshot ``s`` and its nominal void fraction
    1 − Σπr²/ΣA_cell (the disks per unit area of the (1 − ν) of (1.1))."""
    sample = dem_sample(s, None, exclude)
    assert sample.mask is not None              # a DEM sample holds its region
    lw = love_weber(s, sample.mask)
    out = _stress_measures(lw.sigma, sample)
    out["q_over_p"], out["p"] = float(lw.q_over_p), float(lw.p)
    return out, float(void_fraction(sample).nu)


def _shares(rows: dict, pairs, defined: bool) -> None:
    """Set share_<m> on every row of ``rows`` {step: measures} (in place):
    (value − value of ``before``) / (dem − model) for each (step, before) of
    ``pairs`` (``before`` None: the value is a difference already), NaN
    elsewhere, and everywhere unless ``defined`` and the gap is above the floor."""
    model, dem = rows["model"], rows["dem"]
    for m in ATTRIBUTION_MEASURES:
        for r in rows.values():
            r[f"share_{m}"] = _NAN
        gap = dem[m] - model[m]
        if not (defined and math.isfinite(gap)
                and abs(gap) > SHARE_FLOOR * max(abs(dem[m]), abs(model[m]))):
            continue
        for step, before in pairs:
            rows[step][f"share_{m}"] = (rows[step][m] - (rows[before][m] if before else 0.0)) / gap


def _snapshot_rows(p, net0, mask0, s0, s, k, exclude, grid):
    """The ladder's and the alone rows of snapshot ``s`` (index k) as
    lists of row dicts (the measures and their shares)."""
    H = region_strain(s0, s, mask0)
    E = 0.5 * (H + H.T)
    J = float(np.linalg.det(np.eye(2) + H))
    nu = float(continuum.void_ratio(p.nu0, E))
    dem_m, nu_dem = _dem_measures(s, exclude)
    alpha: tuple[float, ...] = (1.0, 1.0)
    if k != 0:
        kin = contact_kinematics(s0, s, exclude=exclude)
        alpha = tuple(a if math.isfinite(a) else 1.0 for a in (kin.affinity_n, kin.affinity_t))
    lad = {"model": _closed_form(p, E, nu),
           "coordination": _closed_form(p, E, nu_dem, coordination=dem_m["Z"]),
           "network": _evaluate(net0, E, J, p, cap=False),
           "sliding": _evaluate(net0, E, J, p, cap=True),
           "kinematics": _evaluate(net0, E, J, p, cap=True, alpha_n=alpha[0], alpha_t=alpha[1]),
           "dem": dem_m}
    lad["residual"] = {m: dem_m[m] - lad["kinematics"][m] for m in ATTRIBUTION_MEASURES}
    alone = {st: dict(lad[src]) for st, src in (("model", "model"), ("dem", "dem"),
                                                ("coordination", "coordination"),
                                                ("network", "sliding"))}
    nan = dict.fromkeys(ATTRIBUTION_MEASURES, _NAN)
    alone["kinematics"], alone["grid"] = nan, dict(nan)
    if math.isfinite(lad["model"]["p"]):  # the model is defined at ν
        grid_net = _model_network(p, nu, grid)   # its cell at ν already
        alone["kinematics"] = _evaluate(grid_net, E, 1.0, p, cap=True, alpha_n=alpha[0],
                                        alpha_t=alpha[1])
        alone["grid"] = _evaluate(grid_net, E, 1.0, p, cap=True)
    steps = ATTRIBUTION_STEPS
    _shares(lad, [(steps[i], steps[i - 1]) for i in range(1, 5)] + [("residual", None)], k != 0)
    _shares(alone, [(st, "model") for st in ALONE_STEPS[:4]], k != 0)
    # the ladder's kinematics step split: from `sliding`, α_n alone and α_t alone
    split = {"model": dict(lad["model"]), "dem": dict(lad["dem"]), "sliding": dict(lad["sliding"]),
             "kinematics_normal": _evaluate(net0, E, J, p, cap=True, alpha_n=alpha[0]),
             "kinematics_tangential": _evaluate(net0, E, J, p, cap=True, alpha_t=alpha[1])}
    _shares(split, [(st, "sliding") for st in ALONE_STEPS[4:]], k != 0)
    alone.update({st: split[st] for st in ALONE_STEPS[4:]})
    head = {"snapshot": int(k), "eps22": float(E[1, 1]), "alpha_n": alpha[0],
            "alpha_t": alpha[1]}
    return ([{**head, "step": st, **lad[st]} for st in ATTRIBUTION_STEPS],
            [{**head, "step": st, **alone[st]} for st in ALONE_STEPS])


@dataclass(frozen=True, eq=False)
class Attribution:
    """Result of :func:`attribute` (module docstring).

    table : DataFrame, :data:`ATTRIBUTION_COLUMNS`, one row per (snapshot,
        step of :data:`ATTRIBUTION_STEPS`): ``snapshot``, ``eps22_boundary``
        (the run history's), ``eps22`` (the region's best-fit strain E_k),
        ``alpha_n``, ``alpha_t`` (the DEM's affinities from snapshot 0), the
        measures (q/p, p in N/m, a_n, a_t, sliding fraction, Z) and their
        shares of the gap.
    alone : DataFrame, the same columns, one row per (snapshot, step of
        :data:`ALONE_STEPS`); shares (value − model) / (dem − model).
    """

    table: pd.DataFrame
    alone: pd.DataFrame

    @classmethod
    def empty(cls) -> "Attribution":
        """No snapshot (a comparison without the path)."""
        cols = list(ATTRIBUTION_COLUMNS)
        return cls(pd.DataFrame(columns=cols), pd.DataFrame(columns=cols))

    def save(self, out_dir: str | os.PathLike) -> Path:
        """``attribution.csv`` and ``attribution_alone.csv`` in ``out_dir``."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        self.table.to_csv(out / "attribution.csv", index=False)
        self.alone.to_csv(out / "attribution_alone.csv", index=False)
        return out

    @classmethod
    def load(cls, out_dir: str | os.PathLike) -> "Attribution":
        """Read what :meth:`save` wrote."""
        out = Path(out_dir)
        return cls(pd.read_csv(out / "attribution.csv"),
                   pd.read_csv(out / "attribution_alone.csv"))


def attribute(dem_run: dem.Run | CachedRun, model: continuum.BiaxialResult, *,
              snapshots: Sequence[int] | None = None,
              exclude: float = DEFAULT_EXCLUDE,
              grid: int = MODEL_GRID) -> Attribution:
    """The attribution ladder of a DEM run (:class:`dem.Run`, or anything
    with ``snapshot(k)``, ``n_snapshots`` and ``history`` with ``eps22``)
    against the calibrated model ``model`` (a :class:`continuum.BiaxialResult`,
    as passed to :func:`compare.compare_runs`; only its parameters are used),
    at the snapshots ``snapshots`` (indices, default all), interior region
    with a boundary layer of ``exclude`` mean diameters, ``grid`` directions
    of the model's mean-field contacts (module docstring)."""
    p = model.params
    s0 = dem_run.snapshot(0)
    mask0 = region_mask(s0, None, exclude)
    net0 = _dem_network(s0, mask0)
    eps22 = dem_run.history["eps22"]
    ks = range(dem_run.n_snapshots) if snapshots is None else [int(k) for k in snapshots]
    table, alone = [], []
    for k in ks:  # one pass per output state
        s = s0 if k == 0 else dem_run.snapshot(k)
        lad, al = _snapshot_rows(p, net0, mask0, s0, s, k, exclude, grid)
        e22 = {"eps22_boundary": float(eps22.iloc[k])}
        table += [{**r, **e22} for r in lad]
        alone += [{**r, **e22} for r in al]
    cols = list(ATTRIBUTION_COLUMNS)
    return Attribution(pd.DataFrame(table, columns=cols), pd.DataFrame(alone, columns=cols))
