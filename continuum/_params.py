"""Model parameters of the paper and the void-ratio relations (2.15)–(2.16).

The coordination law the model uses (ModelParams ``coordination``: (2.16)
or the jamming law of :mod:`continuum._jamming`) is given, with a(ν) of
(2.15) and the derivatives, by :func:`continuum.coordination_law`.

Units (SI, plane problem, per unit thickness as in the paper): lengths in m,
contact forces in N, stiffnesses kn, kt in N/m, rolling stiffnesses k_gs,
k_ms in N·m (M = 2 k R κ·n is a moment, κ in 1/m), stress in N/m, couple
stress in N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._force_distribution import FORCE_DISTRIBUTIONS
from ._jamming import JAMMING_FIT, jamming_nu_range

__all__ = ["ModelParams", "paper_params", "coordination_number", "a_factor", "da_factor_dnu",
           "dcoordination_number_dnu", "NU_RANGE", "COORDINATION_LAWS", "FORCE_DISTRIBUTIONS"]

_SQ3PI = math.pi * math.sqrt(3.0)
_DEN = 6.0 - _SQ3PI          # 6 − π√3
_C36 = 36.0 - 4.0 * _SQ3PI   # 36 − 4π√3


def coordination_number(nu: ArrayLike) -> np.ndarray:
    """Contacts per particle N(ν), eq. (2.16) (Hinrichsen et al.).

    N = [36 − 4π√3 − π²/(1 − ν)] / (6 − π√3), dimensionless; ν is the void
    ratio of the paper (void area / total area, a porosity).

    >>> round(float(coordination_number(0.2)), 6)
    3.396698
    """
    nu = np.asarray(nu, dtype=float)
    return (_C36 - math.pi**2 / (1.0 - nu)) / _DEN


def a_factor(nu: ArrayLike, R: float) -> np.ndarray:
    """a(ν) = (1 − ν) N(ν) / (2πR), eq. (2.15), in 1/m.

    Equivalently (1/2πR)[(1 − ν)(36 − 4π√3) − π²]/(6 − π√3). It is the
    factor (1 − ν)/(πR) · N/(2π) that multiplies ∫ f n (1 + χ cos 2θ) dθ/π.

    >>> round(float(a_factor(0.2, 0.005)), 4)
    86.4962
    """
    nu = np.asarray(nu, dtype=float)
    return ((1.0 - nu) * _C36 - math.pi**2) / (_DEN * 2.0 * math.pi * R)


def da_factor_dnu(R: float) -> float:
    """da/dν = −(36 − 4π√3)/((6 − π√3) 2πR), in 1/m (a is linear in ν)."""
    return -_C36 / (_DEN * 2.0 * math.pi * R)


def dcoordination_number_dnu(nu: ArrayLike) -> np.ndarray:
    """dN/dν of (2.16), −π²/((6 − π√3)(1 − ν)²), dimensionless.

    >>> round(float(dcoordination_number_dnu(0.2)), 6)
    -27.606882
    """
    nu = np.asarray(nu, dtype=float)
    return -math.pi**2 / (_DEN * (1.0 - nu) ** 2)


#: Void ratios for which 0 ≤ N(ν) ≤ 6 (the range the paper allows for (2.16)).
NU_RANGE = (1.0 - math.pi**2 / (_C36 - 6.0 * _DEN), 1.0 - math.pi**2 / _C36)
#: the values of ModelParams ``coordination``: N(ν) of (2.16), or the
#: jamming law Z_c + z0 (1 − ν − φ_c)^β (:mod:`continuum._jamming`)
COORDINATION_LAWS = ("paper", "jamming")
#: the ModelParams fields that are not real numbers
_NOT_REAL = ("coordination", "force_distribution", "force_levels", "force_table")


@dataclass(frozen=True)
class ModelParams:
    """Parameters of the micropolar contact model (paper, sections 1–2).

    θ in the contact laws is measured counter-clockwise from m.
    A bad value raises ValueError naming the field, its value and the range.
    (The entries below, in numpy's format, are the reference of the
    scenario keys of ``[model]``: ``mpdem init``, docs/scenario-keys.md.)

    Attributes
    ----------
    R : float, m
        Particle radius (> 0).
    nu0 : float
        Initial void ratio ν0, void area / total area (a porosity), in the
        range of the coordination law: for (2.16) N(ν0) in [0, 6], i.e. in
        NU_RANGE = [0.0931, 0.3066]; for the jamming law
        max(0, 1 − φ_6) ≤ ν0 < 1 − phi_c (:attr:`nu_range`).
    chi : float
        Initial contact anisotropy χ of Φ (1.3), 0 ≤ χ ≤ 1.
    chi_star : float
        Initial normal-force anisotropy χ* of (2.3), 0 ≤ χ* ≤ 1.
    phi : float, rad
        Phase φ of the normal-force anisotropy in (2.3).
    f_initial : float, N
        Initial normal contact force, ≤ 0 (compression negative).
    kn : float, N/m
        Normal contact stiffness of (2.3), > 0.
    kt : float, N/m
        Tangential contact stiffness of (2.5), > 0.
    mu : float
        Interparticle friction coefficient μ, ≥ 0.
    k_gs : float, N·m
        Rolling stiffness k_GS in gross slip (2.11), ≥ 0.
    k_ms : float, N·m
        Rolling stiffness k_MS in microslip (2.12), ≥ 0.
    m_angle : float, rad
        Angle from x1 of m, the direction of maximum contact probability.
    alpha_n : float
        Normal affinity factor α_n of the non-affine closure, > 0 (default 1:
        the paper's model exactly).  The contacts move by
        Δu^n = α_n 2R ε_αβ n_α n_β instead of (2.4); see :attr:`kn_eff`.
    alpha_t : float
        Tangential affinity factor α_t of the non-affine closure, > 0
        (default 1: the paper's model exactly).  The contacts move by
        Δu^t = α_t 2R(ε_qr n_r t_q − R n_φ κ_φ) instead of (2.6).
    coordination : {"paper", "jamming"}
        Coordination law N(ν) in Φ (1.3) and a(ν) (2.15): ``paper``, (2.16)
        (the paper's model exactly); ``jamming``, N = z_c + z0 (1 − ν −
        phi_c)^beta with ν the true void fraction, defined only jammed
        (ν < 1 − phi_c: the homogeneous stage stops there) and for N ≤ 6.
        The defaults of z_c, z0, phi_c, beta are the fit of docs/findings.md,
        "A jamming coordination law".
    z_c : float
        Coordination number of the jamming law at phi_c, 0 ≤ z_c < 6 (the
        isostatic 4 of frictionless disks; default: the fit to the DEM).
    z0 : float
        Prefactor z0 of the jamming law, > 0 (default: the fit to the DEM).
    phi_c : float
        Jamming packing fraction φ_c of the jamming law, 0 < phi_c < 1
        (default: the fit to the DEM).
    beta : float
        Exponent β of the jamming law, 0 < beta ≤ 3 (1/2 for frictionless
        disks; default: the fit to the DEM).
    force_distribution : {"uniform", "exponential", "table"}
        Distribution of the initial normal forces among the contacts of one
        direction, x = f_n⁰/⟨f_n⁰⟩ with mean 1: ``uniform``, every contact
        x = 1 (the paper's model exactly); ``exponential``, density e^(−x)
        (Radjai et al. 1996); ``table``, the quantile function force_table.
        Each contact obeys (2.2)–(2.7), (2.11)–(2.12) with its own force,
        so the weak ones slide first (:mod:`continuum._force_distribution`).
    force_levels : int
        Cells J of the quadrature over x of a force distribution, 2 ≤ J ≤
        256 (not used by ``uniform``).
    force_table : tuple of float
        For force_distribution ``table`` (and only then): the quantile
        function of x = f_n/⟨f_n⟩ at u_i = i/(n − 1), i = 0 … n − 1, linear
        between; n ≥ 2 values, 0 ≤ first, strictly increasing (normalised
        to mean 1).
    """

    R: float
    nu0: float
    chi: float
    chi_star: float
    phi: float
    f_initial: float
    kn: float
    kt: float
    mu: float
    k_gs: float
    k_ms: float
    m_angle: float
    alpha_n: float = 1.0
    alpha_t: float = 1.0
    coordination: str = "paper"
    z_c: float = JAMMING_FIT["z_c"]
    z0: float = JAMMING_FIT["z0"]
    phi_c: float = JAMMING_FIT["phi_c"]
    beta: float = JAMMING_FIT["beta"]
    force_distribution: str = "uniform"
    force_levels: int = 32
    force_table: tuple = ()

    def __post_init__(self):
        if self.coordination not in COORDINATION_LAWS:
            raise ValueError(f"coordination = {self.coordination!r}; expected one of "
                             f"{list(COORDINATION_LAWS)}")
        self._check_force_distribution()
        for f in fields(self):
            if f.name in _NOT_REAL:
                continue
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
                raise ValueError(f"{f.name} = {v!r}; expected a real number")
            if not math.isfinite(v):
                raise ValueError(f"{f.name} = {v!r}; expected a finite number")
            object.__setattr__(self, f.name, float(v))
        _check("R", self.R, self.R > 0, "R > 0 (m)")
        _check("kn", self.kn, self.kn > 0, "kn > 0 (N/m)")
        _check("kt", self.kt, self.kt > 0, "kt > 0 (N/m)")
        _check("chi", self.chi, 0 <= self.chi <= 1, "0 ≤ chi ≤ 1")
        _check("chi_star", self.chi_star, 0 <= self.chi_star <= 1, "0 ≤ chi_star ≤ 1")
        _check("mu", self.mu, self.mu >= 0, "mu ≥ 0")
        _check("k_gs", self.k_gs, self.k_gs >= 0, "k_gs ≥ 0 (N·m)")
        _check("k_ms", self.k_ms, self.k_ms >= 0, "k_ms ≥ 0 (N·m)")
        _check("alpha_n", self.alpha_n, self.alpha_n > 0, "alpha_n > 0 (1: affine, eq. 2.4)")
        _check("alpha_t", self.alpha_t, self.alpha_t > 0, "alpha_t > 0 (1: affine, eq. 2.6)")
        _check("f_initial", self.f_initial, self.f_initial <= 0,
               "f_initial ≤ 0 (N, compression negative)")
        _check("z_c", self.z_c, 0 <= self.z_c < 6, "0 ≤ z_c < 6 (contacts per particle at phi_c)")
        _check("z0", self.z0, self.z0 > 0, "z0 > 0")
        _check("phi_c", self.phi_c, 0 < self.phi_c < 1, "0 < phi_c < 1 (a packing fraction)")
        _check("beta", self.beta, 0 < self.beta <= 3, "0 < beta ≤ 3")
        lo, hi = self.nu_range   # N decreases with ν under both laws
        if self.coordination == "paper":   # 0 ≤ N(ν0) ≤ 6 of (2.16)
            _check("nu0", self.nu0, self.nu0 >= lo, f"nu0 ≥ {lo:.6f} (N(nu0) ≤ 6, eq. 2.16)")
            _check("nu0", self.nu0, self.nu0 <= hi, f"nu0 ≤ {hi:.6f} (N(nu0) ≥ 0, eq. 2.16)")
        else:
            _check("nu0", self.nu0, self.nu0 >= lo,
                   f"nu0 ≥ {lo:.6f} (N(nu0) ≤ 6, the jamming law)")
            _check("nu0", self.nu0, self.nu0 < hi,
                   f"nu0 < {hi:.6f} = 1 − phi_c (jammed, the jamming law)")

    def _check_force_distribution(self):
        """Validate force_distribution, force_levels, force_table; the table a tuple of floats."""
        if self.force_distribution not in FORCE_DISTRIBUTIONS:
            raise ValueError(f"force_distribution = {self.force_distribution!r}; expected one of "
                             f"{list(FORCE_DISTRIBUTIONS)}")
        n = self.force_levels
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 2 <= n <= 256:
            raise ValueError(f"force_levels = {n!r}; expected an integer, 2 ≤ force_levels ≤ 256")
        object.__setattr__(self, "force_levels", int(n))
        t = self.force_table
        if isinstance(t, (str, bytes)) or not isinstance(t, (tuple, list, np.ndarray)) or any(
                isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer))
                for v in t):
            raise ValueError(f"force_table = {t!r}; expected a list of numbers")
        t = tuple(float(v) for v in t)
        object.__setattr__(self, "force_table", t)
        if self.force_distribution != "table":
            if t:
                raise ValueError(f"force_table = {list(t)!r} is given with force_distribution = "
                                 f"{self.force_distribution!r}; it is read only with 'table'")
            return
        q = np.asarray(t)
        if q.size < 2 or not np.all(np.isfinite(q)) or q[0] < 0 or np.any(np.diff(q) <= 0):
            raise ValueError(f"force_table = {list(t)!r}; expected at least 2 finite values, "
                             "0 ≤ the first, strictly increasing (the quantiles of f_n/<f_n>)")

    @property
    def nu_range(self) -> tuple[float, float]:
        """(lo, hi): the void ratios where the coordination law is defined:
        (2.16) lo ≤ ν ≤ hi, :data:`NU_RANGE`; the jamming law lo ≤ ν < hi = 1 −
        phi_c (:func:`continuum.jamming_nu_range`)."""
        if self.coordination == "paper":
            return NU_RANGE
        return jamming_nu_range(self.z_c, self.z0, self.phi_c, self.beta)

    @property
    def m(self) -> np.ndarray:
        """Unit vector m = (cos m_angle, sin m_angle)."""
        return np.array([math.cos(self.m_angle), math.sin(self.m_angle)])

    @property
    def kn_eff(self) -> float:
        """α_n kn, N/m: the stiffness that multiplies the affine Δu^n of (2.4).

        The non-affine closure moves each contact by α_n (resp. α_t) times
        the affine relative displacement, so f^n = f_initial(1 + χ* cos(2θ+φ))
        + kn α_n Δu^n (2.3) and, in microslip, f^t = kt α_t Δu^t (2.5); in
        gross slip f^t = ±μ|f^n| carries α_n. Every term of the closed form
        (2.13)–(2.14) and of the tangent moduli that comes from a spring
        elongation therefore has kn → α_n kn, kt → α_t kt; the initial force
        (P, Pc) and the rolling moments (2.11)–(2.12) (k_GS, k_MS) are not
        scaled. Source of α_n, α_t: the DEM's measured mean contact
        affinities (compare.contact_kinematics); the contacts of a real
        assembly do not follow the mean strain (Kruyt & Rothenburg 2002, Int.
        J. Solids Struct. 39, 311–324; Agnolin & Kruyt 2008, Comput. Math.
        Appl. 55, 245–256).  α_n = 1 gives kn itself, bit for bit.
        """
        return self.alpha_n * self.kn

    @property
    def kt_eff(self) -> float:
        """α_t kt, N/m: the stiffness that multiplies the affine Δu^t of (2.6)
        (see :attr:`kn_eff`)."""
        return self.alpha_t * self.kt

    def replace(self, **changes: Any) -> "ModelParams":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    @property
    def closures(self) -> tuple[str, ...]:
        """The DEM-informed closures in use: the fields of :data:`CLOSURES_OFF`
        whose value differs from the paper's (empty: the paper's model)."""
        return tuple(k for k, off in CLOSURES_OFF.items() if getattr(self, k) != off)

    def without_closures(self) -> "ModelParams":
        """The paper's model with the same inputs: every closure switched off
        (:data:`CLOSURES_OFF`), the other fields kept."""
        return replace(self, **CLOSURES_OFF)


#: the closures of ModelParams and the value that switches each off (the paper's model)
CLOSURES_OFF: dict[str, Any] = {"alpha_n": 1.0, "alpha_t": 1.0, "coordination": "paper",
                "force_distribution": "uniform"}


def _check(name, value, ok, allowed):
    if not ok:
        raise ValueError(f"{name} = {value!r} is out of range; allowed: {allowed}")


def paper_params(**overrides: Any) -> ModelParams:
    """The paper's section-4 parameters, with overrides.

    χ = χ* = 0, m = (0, 1) (m_angle = π/2), ν0 = 0.2, φ = 0,
    f_initial = −R kn/20, kn = kt = 4e7 N/m, R = 0.005 m, and the affine
    kinematics of (2.4), (2.6): alpha_n = alpha_t = 1, and the coordination
    number of (2.16): coordination = "paper" (the jamming law's z_c, z0,
    phi_c, beta at their defaults, unused), and one initial force per
    direction: force_distribution = "uniform".

    The paper does not state μ, k_GS or k_MS. Defaults here: μ = 0.5,
    k_gs = k_ms = R² kt / 4 (= 250 N·m), chosen as a moderate rolling stiffness
    (a quarter of the R² kt that the tangential spring adds to the couple
    stress in (A.T)); scenarios/paper.toml holds the values calibrated
    against the paper's results. f_initial follows R and kn unless given.

    >>> p = paper_params()
    >>> p.f_initial, p.m_angle == math.pi / 2
    (-10000.0, True)
    """
    R = overrides.get("R", 0.005)
    kn = overrides.get("kn", 4e7)
    kt = overrides.get("kt", 4e7)
    base = dict(R=R, nu0=0.2, chi=0.0, chi_star=0.0, phi=0.0, f_initial=-R * kn / 20.0,
                kn=kn, kt=kt, mu=0.5, k_gs=R**2 * kt / 4.0, k_ms=R**2 * kt / 4.0,
                m_angle=math.pi / 2, alpha_n=1.0, alpha_t=1.0, coordination="paper",
                **JAMMING_FIT, force_distribution="uniform", force_levels=32, force_table=())
    unknown = set(overrides) - set(base)
    if unknown:
        raise ValueError(f"unknown parameter(s) {sorted(unknown)}; allowed: {sorted(base)}")
    base.update(overrides)
    return ModelParams(**base)
