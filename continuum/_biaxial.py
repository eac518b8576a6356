"""The paper's biaxial test (sections 3–4): homogeneous path, bifurcation, band.

Three stages (Fig. 4 of the paper):

1. **Homogeneous compression.**  ε22 is prescribed in increments
   (compression negative), ε12 = ε21 = κ = 0, and ε11 is solved by Newton
   on the tangent so that σ11 keeps its initial value.  The void ratio
   follows the Appendix's last formula, either exactly,
   ``ν = 1 − (1 − ν0)/J`` with ``J = det(I + ∇u)`` (the exact form of
   ``ν − ν0 = (1 − ν)(Area − Area0)/Area0``), or in its approximate form
   ``ν − ν0 = (1 − ν0)(ε11 + ε22)``; it is fed back into N(ν), a(ν).
2. **Bifurcation.**  At every increment the coefficients (3.5) are built
   from the tangent (with ``∂σ/∂ν · ∂ν/∂ε`` added) and the current stress,
   for band angles on a fine grid with a parabolic refinement around the
   minimum, and the Cosserat localisation condition ``disc < 0`` of the
   characteristic polynomial is tested (:mod:`continuum._band`).  The
   first crossing is refined by bisection in ε22.
3. **Band evolution.**  Past bifurcation the outside is rigid; the band
   mode ``ω̇ = Ω e^{αy} cos k y`` on ``|y| ≤ d_b`` is applied increment by
   increment with its amplitude set by the prescribed band-centre shear
   increment (equivalently by ΔV2*, which is recorded), strain, curvature,
   rotation and void ratio are accumulated on a y-grid, and the band
   thickness ``D = π/k`` is updated from the band-centre state each
   increment (docs/band-method.md).

The one call is :func:`biaxial`; it returns a :class:`BiaxialResult`.  The
modules: :mod:`continuum._void_ratio` (ν, kinematics), :mod:`continuum._homogeneous`
(stage 1 → 2 and the bifurcation), :mod:`continuum._band_stage` (stage 2 → 3),
:mod:`continuum._biaxial_result` (the result and its files); this one holds
the settings, the material adapter, the driver and the stage tables.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
import pandas as pd

from ._band_stage import band_stage
from ._biaxial_result import BiaxialResult
from ._contact import MODE_NAMES, contact_forces
from ._coordination import coordination_law
from ._homogeneous import Homogeneous, homogeneous_path, locate_bifurcation
from ._regions import regions
from ._stress import active_contacts
from ._params import ModelParams
from ._tangent import Tangent, tangent

__all__ = ["BiaxialSettings", "BiaxialResult", "CoreMaterial", "biaxial"]



# ----------------------------------------------------------------------------
# material adapter
# ----------------------------------------------------------------------------

class CoreMaterial:
    """Adapter from the constitutive core (``continuum.tangent``) to the biaxial driver.

    ``evaluate(eps, kappa, nu)`` returns the core's ``Tangent`` (sigma,
    couple, L, K, G, H, dsigma_dnu, dcouple_dnu, regions) of one state or of
    a stack of states (leading axes); the calls are counted in ``n_tangent``
    and the states they evaluate in ``n_states``.  Any object with the
    same ``evaluate`` (and, for the homogeneous stage, ``admissible``,
    ``mode_widths``, ``n_active`` and ``coordination_number``, all over a
    stack of states; for the stage data, ``forces``/``regions_frame``) can be
    passed to :func:`biaxial` as ``material=`` (tests use toy laws).
    """

    def __init__(self, params: ModelParams) -> None:
        self.params = params
        self.law = coordination_law(params)
        self.n_tangent = 0
        self.n_states = 0

    def evaluate(self, eps: ArrayLike, kappa: ArrayLike, nu: ArrayLike) -> Tangent:
        self.n_tangent += 1
        self.n_states += int(np.prod(np.shape(eps)[:-2], dtype=int))
        return tangent(self.params, eps, kappa, nu=nu)

    def admissible(self, eps: ArrayLike, nu: ArrayLike) -> np.ndarray:
        """Where ``evaluate`` accepts the states (bool array): ε and ν finite and
        ν in the range of the coordination law (its ValueError elsewhere)."""
        eps, nu = np.asarray(eps, dtype=float), np.asarray(nu, dtype=float)
        finite = np.isfinite(eps).all(axis=(-2, -1)) & np.isfinite(nu)
        return finite & ~self.law.out_of_range(np.where(finite, nu, self.params.nu0))

    def mode_widths(self, state: Tangent) -> np.ndarray:
        """Widths (rad) of NC, MS, GS+, GS− of evaluated states, shape (..., 4)."""
        return state.regions.mode_widths()

    def coordination_number(self, nu: ArrayLike) -> np.ndarray:
        """N(ν) of the coordination law of the parameters (2.16 or the jamming law)."""
        return self.law.n(nu)

    def n_active(self, state: Tangent, nu: ArrayLike) -> np.ndarray:
        """Active contacts per particle ∫Φ over the contact regions, shape (...)."""
        return active_contacts(self.params, state.regions, np.asarray(nu, dtype=float))

    def forces(self, theta_x1: ArrayLike, eps: ArrayLike, kappa: ArrayLike
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """fn, ft, M, mode at directions measured from x1 (rad)."""
        return contact_forces(self.params, np.asarray(theta_x1) - self.params.m_angle, eps, kappa)

    def regions_frame(self, eps: ArrayLike, kappa: ArrayLike) -> pd.DataFrame:
        df = regions(self.params, eps, kappa).to_frame()
        off = np.degrees(self.params.m_angle)
        df["start_deg"] = (df["start_from_m_deg"] + off) % 360.0
        df["end_deg"] = df["start_deg"] + (df["end_from_m_deg"] - df["start_from_m_deg"])
        return df


# ----------------------------------------------------------------------------
# settings
# ----------------------------------------------------------------------------

@dataclass(frozen=True)
class BiaxialSettings:
    """Numerical and reading choices of :func:`biaxial` (SI, angles in degrees where `_deg`).

    (The entries below, in numpy's format, are the reference of the
    scenario keys of ``[biaxial]``: ``mpdem init``, docs/scenario-keys.md.)

    Attributes
    ----------
    band_angle_deg : float or None, deg
        The fixed band angle θb from x1; None: the band forms at the
        critical angle of the first bifurcation.
    max_band_shear : float
        Band-centre shear strain at which the band stage stops.
    d_eps22 : float
        Axial strain increment of the homogeneous stage, < 0.
    eps22_limit : float
        Axial strain beyond which the search gives up (no bifurcation).
    nu_form : {"exact", "approx", "log"}
        Void-ratio formula of the Appendix (see :func:`void_ratio`).
    nu_in_tangent : bool
        Whether the tangent used for the bifurcation includes ∂σ/∂ν ∂ν/∂ε.
    reading : {"half", "full"}
        Band-thickness reading D = π/k ("half") or D = 2π/k ("full"), OPEN 1.
    angle_step_deg : float, deg
        Step of the band-angle grid on (0°, 180°).
    bisection_steps : int
        Bisection steps refining the bifurcation strain.
    d_gamma : float
        Band-centre shear increment of the band stage, > 0.
    max_thickness_d : float, particle diameters
        Cap of the band thickness.
    dy_d : float, particle diameters
        Spacing of the y-grid across the band.
    profile_shears : tuple of float
        Band shears at which the profiles are stored (the last is the largest).
    newton_rtol : float
        Relative tolerance on σ11 of the mixed control.
    shooting_check : bool
        Whether to also compute the thickness with y-dependent coefficients
        (column ``thickness_shooting_d``; costs one batched tangent call
        over the y-grid per band increment).
    """

    band_angle_deg: float | None = None
    max_band_shear: float = 0.8
    d_eps22: float = -2.5e-4
    eps22_limit: float = -0.5
    nu_form: str = "exact"
    nu_in_tangent: bool = True
    reading: str = "half"
    angle_step_deg: float = 0.1
    bisection_steps: int = 20
    d_gamma: float = 2e-3
    max_thickness_d: float = 40.0
    dy_d: float = 0.05
    profile_shears: tuple = (0.01, 0.02, 0.04, 0.06, 0.1, 0.2, 0.4, 0.6, 0.8)
    newton_rtol: float = 1e-11
    shooting_check: bool = False

    def __post_init__(self):
        if not self.d_eps22 < 0:
            raise ValueError(f"d_eps22 = {self.d_eps22}; expected < 0 (compression)")
        if self.nu_form not in ("exact", "approx", "log"):
            raise ValueError(f"nu_form = {self.nu_form!r}; expected 'exact', 'approx' or 'log'")
        if self.reading not in ("half", "full"):
            raise ValueError(f"reading = {self.reading!r}; expected 'half' or 'full'")
        if not self.max_band_shear >= 0:
            raise ValueError(f"max_band_shear = {self.max_band_shear}; expected ≥ 0")
        if self.band_angle_deg is not None and not 0 < self.band_angle_deg < 180:
            raise ValueError(f"band_angle_deg = {self.band_angle_deg}; expected in (0, 180)")
        if not 0 < self.d_gamma:
            raise ValueError(f"d_gamma = {self.d_gamma}; expected > 0")


# ----------------------------------------------------------------------------
# the driver
# ----------------------------------------------------------------------------

def biaxial(params: ModelParams, band_angle_deg: float | None = None, max_band_shear: float = 0.8,
            *, material: Any = None, progress: Callable[..., None] | None = None,
            **options: Any) -> BiaxialResult:
    """The paper's biaxial test: homogeneous path, Cosserat bifurcation, band evolution.

    Parameters
    ----------
    params : ModelParams (``continuum.paper_params(...)``)
    band_angle_deg : float or None, degrees
        None: the band forms at the critical angle of the first bifurcation;
        a number: the band angle is fixed (the paper shows θb = 65°) and the
        band forms when the localisation condition first holds at that angle.
    max_band_shear : float
        Band-centre shear strain at which the band stage stops (paper: 0.8).
    material : object, optional
        Replacement for the core (see :class:`CoreMaterial`); for tests.
    progress : callable, optional
        ``progress(stage, done, total, **state)`` after every increment of
        the homogeneous stage (``"homogeneous"``, ``eps22=``; total: the
        increments to ``eps22_limit``) and of the band stage (``"band"``,
        ``shear=``; total: the increments to ``max_band_shear``), and once
        more with ``total = done`` when a stage ends (the progress bars of
        :func:`continuum.biaxial_from_scenario`).
    **options
        Fields of :class:`BiaxialSettings` (``d_eps22``, ``nu_form``,
        ``reading``, ``d_gamma``, ...).

    Returns
    -------
    BiaxialResult
    """
    s = BiaxialSettings(band_angle_deg=band_angle_deg, max_band_shear=max_band_shear, **options)
    mat = CoreMaterial(params) if material is None else material
    timing = {}
    t0 = time.perf_counter()
    hom = Homogeneous(mat, params.nu0, s)
    theta = np.radians(np.arange(s.angle_step_deg / 2, 180.0, s.angle_step_deg))
    user_th = None if s.band_angle_deg is None else math.radians(s.band_angle_deg)
    path = homogeneous_path(mat, hom, s, theta, user_th, progress)
    history = path.history
    timing["homogeneous"] = time.perf_counter() - t0 - path.scan_time
    timing["angle_scan"] = path.scan_time

    t1 = time.perf_counter()
    bifurcation, crit, onset_info = locate_bifurcation(hom, path, theta, user_th, s)
    timing["refine"] = time.perf_counter() - t1

    t2 = time.perf_counter()
    if onset_info is not None:
        band, profiles, final = band_stage(mat, params, s, onset_info,
                                           math.radians(bifurcation["band_angle_deg"]), progress)
        bifurcation.update(_band_summary(band, final))
    else:
        band, profiles, final = pd.DataFrame(), pd.DataFrame(), None
    timing["band"] = time.perf_counter() - t2

    t3 = time.perf_counter()
    stage_states = [(1, np.zeros((2, 2)), np.zeros(2), params.nu0)]
    if onset_info is not None:   # stage 2: onset of the band actually followed
        stage_states.append((2, onset_info["_state"][0], np.zeros(2), onset_info["nu"]))
    elif crit is not None:
        stage_states.append((2, crit["_state"][0], np.zeros(2), crit["nu"]))
    if final is not None and final.get("eps") is not None:
        stage_states.append((3, final["eps"], final["kappa"], final["nu"]))
    stages = _stages(mat, stage_states)
    timing["stages"] = time.perf_counter() - t3
    timing["total"] = time.perf_counter() - t0

    info = {"timing_s": timing,
            "n_tangent": getattr(mat, "n_tangent", None),
            "n_tangent_states": getattr(mat, "n_states", None),
            "newton_iterations": hom.newton_iterations,
            "n_increments": int(len(history) - 1),
            "n_band_increments": int(len(band)),
            "n_angles": int(theta.size)}
    return BiaxialResult(history=history, bifurcation=bifurcation, band=band, profiles=profiles,
                         stages=stages, params=params, settings=asdict(s), info=info)


def _band_summary(band, final) -> dict:
    """The band-stage keys of ``BiaxialResult.bifurcation``."""
    out = {}
    if len(band):
        Dd = band["thickness_d"].dropna()
        out["thickness_initial_d"] = float(Dd.iloc[0])
        out["thickness_final_d"] = float(Dd.iloc[-1])   # last state with a band mode
        out["thickness_min_d"] = float(Dd.min())
        out["band_shear_final"] = float(band["shear"].iloc[-1])
    out["band_stop_reason"] = final["reason"]
    return out


def _stages(mat, stage_states, n_theta=721):
    """The stage tables: the states (one batched evaluation), and for each stage its
    regions and the contact forces on ``n_theta`` directions."""
    theta = np.linspace(0.0, 2 * np.pi, n_theta)
    eps = np.array([e for _, e, _, _ in stage_states], dtype=float)
    kap = np.array([c for _, _, c, _ in stage_states], dtype=float)
    nu = np.array([v for _, _, _, v in stage_states], dtype=float)
    st = mat.evaluate(eps, kap, nu)
    w = np.degrees(np.asarray(mat.mode_widths(st), dtype=float))
    states = pd.DataFrame({
        "stage": [k for k, _, _, _ in stage_states], "eps11": eps[:, 0, 0], "eps12": eps[:, 0, 1],
        "eps21": eps[:, 1, 0], "eps22": eps[:, 1, 1], "kappa1": kap[:, 0], "kappa2": kap[:, 1],
        "nu": nu, "sigma11": st.sigma[:, 0, 0], "sigma22": st.sigma[:, 1, 1],
        "sigma12": st.sigma[:, 0, 1], "sigma21": st.sigma[:, 1, 0],
        "width_NC_deg": w[:, 0], "width_MS_deg": w[:, 1], "width_GSp_deg": w[:, 2],
        "width_GSm_deg": w[:, 3], "N_active": np.asarray(mat.n_active(st, nu), dtype=float)})
    reg_frames, force_frames = [], []
    for (k, _, _, _), e, c in zip(stage_states, eps, kap):
        if hasattr(mat, "regions_frame"):
            rf = mat.regions_frame(e, c)
            rf.insert(0, "stage", k)
            reg_frames.append(rf)
        if hasattr(mat, "forces"):
            fn, ft, M, mode = mat.forces(theta, e, c)
            force_frames.append(pd.DataFrame({
                "stage": k, "theta": theta, "theta_deg": np.degrees(theta), "fn": fn, "ft": ft,
                "M": M, "mode": np.asarray(MODE_NAMES)[np.asarray(mode, dtype=int)]}))
    out = {"states": states}
    if reg_frames:
        out["regions"] = pd.concat(reg_frames, ignore_index=True)
    if force_frames:
        out["forces"] = pd.concat(force_frames, ignore_index=True)
    return out
