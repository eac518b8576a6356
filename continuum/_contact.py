"""Contact laws of the paper, eqs (1.3), (2.1)–(2.7), (2.11)–(2.12).

Everything is vectorised over contact directions θ (angle of the contact
normal n counter-clockwise from m) and over leading batch axes of the state:
``eps`` has shape (..., 2, 2) with eps[..., q, r] = ε_qr exactly as in (2.4)
and (2.6) (a general, non-symmetric Cosserat strain), ``kappa`` has shape
(..., 2), κ_φ in 1/m. ``theta_m`` (angles from m) has shape (..., K): the same leading axes
(or broadcastable) and K directions.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ._force_distribution import force_levels, level_states, level_sum, uniform_params
from ._params import ModelParams
from ._state import as_strain
from ._tensors import rotation

__all__ = ["NC", "MS", "GS_PLUS", "GS_MINUS", "MODE_NAMES", "contact_density", "directions",
           "contact_forces", "contact_force_levels", "contact_law", "initial_normal_force",
           "normal_force_harmonics",
           "tangential_displacement_harmonics", "eval_harmonics"]

#: Mode codes: no contact, microslip (sticking), gross slip with Δu^t > 0 / < 0.
NC, MS, GS_PLUS, GS_MINUS = 0, 1, 2, 3
MODE_NAMES = ("NC", "MS", "GS+", "GS-")


def contact_density(p: ModelParams, theta_m: float | np.ndarray, N: float | np.ndarray) -> np.ndarray:
    """Φ(θ) = N/(2π) (1 + χ cos 2θ), eq. (1.3), contacts per radian."""
    return N / (2 * np.pi) * (1 + p.chi * np.cos(2 * theta_m))


def directions(p: ModelParams, theta_m: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Global unit normal n and tangent t = (−n2, n1) for angles θ from m.

    Returns (n, t), each of shape theta_m.shape + (2,).
    """
    g = np.asarray(theta_m) + p.m_angle
    n = np.stack([np.cos(g), np.sin(g)], -1)
    return n, np.stack([-n[..., 1], n[..., 0]], -1)


def initial_normal_force(p: ModelParams, theta_m: float | np.ndarray) -> np.ndarray:
    """f_initial (1 + χ* cos(2θ + φ)), the initial normal force of (2.3), N,
    at angles θ (rad) from m."""
    return p.f_initial * (1 + p.chi_star * np.cos(2 * theta_m + p.phi))


def contact_forces(p: ModelParams, theta_m: float | np.ndarray, eps: ArrayLike, kappa: ArrayLike
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Normal force, tangential force, rolling moment and mode per direction.

    (2.3)+(2.4): f^n = f_init(1 + χ* cos(2θ + φ)) + kn Δu^n, Δu^n = 2R ε_αβ n_α n_β,
    cut off to 0 where that is ≥ 0 (no contact).
    (2.5)–(2.7): Δu^t = 2R(ε_qr n_r t_q − R n_φ κ_φ); gross slip
    f^t = sign(Δu^t) μ|f^n| if k^t|Δu^t| ≥ μ|f^n|, microslip f^t = k^t Δu^t.
    Non-affine closure (ModelParams alpha_n, alpha_t; 1 by default): both
    displacements are scaled, Δu^n = α_n 2R ε n n, Δu^t = α_t 2R(ε t n − R n κ).
    (2.11)–(2.12): M = 2 k R κ_ψ n_ψ with k = k_GS or k_MS, 0 without contact
    (not scaled by the closure).
    The law itself (per contact, given Δu^n, Δu^t): :func:`contact_law`.
    With a force distribution (ModelParams ``force_distribution``): the
    means over the direction's contacts of fn, ft and M, weighted as
    :func:`continuum.force_levels` (the contacts of each level:
    :func:`contact_force_levels`), and the mode of the largest share of
    them.

    Returns fn (N), ft (N), M (N·m), mode (int codes NC, MS, GS_PLUS, GS_MINUS),
    each of shape theta_m.shape.
    """
    theta_m = np.asarray(theta_m, dtype=float)
    if not np.all(np.isfinite(theta_m)):
        raise ValueError("theta_m contains non-finite values")
    eps, kappa = as_strain(p, eps, kappa)
    if p.force_distribution == "uniform":
        return contact_laws(p, theta_m, eps, kappa)
    fn, ft, M, mode = _level_laws(p, theta_m, eps, kappa)
    _, w = force_levels(p)
    share = np.stack([level_sum(w, mode == k, 0) for k in range(len(MODE_NAMES))], -1)
    return (level_sum(w, fn, 0), level_sum(w, ft, 0), level_sum(w, M, 0),
            np.argmax(share, axis=-1))


def contact_force_levels(p: ModelParams, theta_m: float | np.ndarray, eps: ArrayLike, kappa: ArrayLike
                         ) -> tuple[np.ndarray, ...]:
    """The contacts of each force level of direction θ (rad from m):
    fn (N), ft (N), M (N·m), mode of the contacts of initial normal force
    x_j f_initial(1 + χ* cos(2θ + φ)) at the state (ε, κ), each of shape
    theta_m.shape + (J,), J the levels of :func:`continuum.force_levels`
    (their weights: its w); for ``force_distribution = "uniform"``, J = 1 and
    :func:`contact_forces` itself.  By the homogeneity of the law, x_j times
    the paper's contact at (ε/x_j, κ/x_j) (:mod:`continuum._force_distribution`).
    """
    theta_m = np.asarray(theta_m, dtype=float)
    if not np.all(np.isfinite(theta_m)):
        raise ValueError("theta_m contains non-finite values")
    eps, kappa = as_strain(p, eps, kappa)
    if p.force_distribution == "uniform":
        return tuple(a[..., None] for a in contact_laws(p, theta_m, eps, kappa))
    return _level_laws(p, theta_m, eps, kappa)


def _level_laws(p: ModelParams, theta_m, eps, kappa):
    """contact_force_levels of a force distribution, validated inputs."""
    x, _ = force_levels(p)
    shape = np.broadcast_shapes(eps.shape[:-2], kappa.shape[:-1])
    e, k, _ = level_states(x, np.broadcast_to(eps, shape + (2, 2)),
                           np.broadcast_to(kappa, shape + (2,)), np.zeros(shape))
    fn, ft, M, mode = contact_laws(uniform_params(p), theta_m[..., None, :], e, k)
    scale = x[:, None]                                   # (J, 1) against (..., J, K)
    return tuple(np.moveaxis(a, -2, -1) for a in (scale * fn, scale * ft, scale * M, mode))


def contact_law(fn_initial: float | np.ndarray, du_n: ArrayLike, du_t: ArrayLike, kn: float, kt: float,
                mu: float, cap_rtol: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The model's contact law for given relative displacements, elementwise.

    (2.2)–(2.3): f^n = f_initial + kn Δu^n where that is < 0, else no
    contact (f^n = f^t = 0, mode NC).  (2.5), (2.7): gross slip where
    kt|Δu^t| ≥ μ|f^n|(1 − ``cap_rtol``), f^t = sign(Δu^t) μ|f^n| (GS_PLUS for Δu^t ≥ 0,
    GS_MINUS for Δu^t < 0); microslip (MS) otherwise, f^t = kt Δu^t.
    ``mu = inf`` removes the cap (never gross slip).  A non-zero initial
    tangential force f^t_0 enters as Δu^t + f^t_0/kt (the spring's
    elongation).  ``cap_rtol`` (default 0, the law exactly) counts a contact
    within that relative margin below its cap as sliding: for contacts read
    from a DEM, whose sliding ones sit on their cap to rounding (the force
    is continuous there, only the mode is decided).

    fn_initial (N, ≤ 0), du_n, du_t (m; Δu^n > 0 opening), kn, kt (N/m), mu:
    arrays or scalars, broadcast.  Returns fn (N), ft (N), mode (int codes).

    >>> fn, ft, mode = contact_law(-10.0, [0.0, 1e-7, 1e-6], [1e-8, 1e-6, 0.0], 4e7, 4e7, 0.5)
    >>> fn.tolist(), ft.tolist(), [MODE_NAMES[m] for m in mode]
    ([-10.0, -6.0, 0.0], [0.4, 3.0, 0.0], ['MS', 'GS+', 'NC'])
    """
    trial = fn_initial + kn * np.asarray(du_n, dtype=float)
    dut = np.asarray(du_t, dtype=float)
    contact = trial < 0
    fn = np.where(contact, trial, 0.0)
    with np.errstate(invalid="ignore"):  # mu = inf: inf·0 where there is no contact
        gross = contact & (kt * np.abs(dut) >= mu * np.abs(fn) * (1.0 - cap_rtol))
        micro = contact & ~gross
        sign = np.where(dut > 0, 1.0, np.where(dut < 0, -1.0, 0.0))
        ft = np.where(gross, sign * mu * np.abs(fn), np.where(micro, kt * dut, 0.0))
    mode = np.where(micro, MS, np.where(gross, np.where(dut < 0, GS_MINUS, GS_PLUS), NC))
    return fn, ft, mode


def contact_laws(p: ModelParams, theta_m, eps, kappa):
    """contact_forces without the input checks, for callers that validated already."""
    eps, kappa = eps[..., None, :, :], kappa[..., None, :]
    n, t = directions(p, theta_m)
    dun = p.alpha_n * 2 * p.R * np.einsum("...a,...ab,...b->...", n, eps, n)
    dut = p.alpha_t * 2 * p.R * (np.einsum("...q,...qr,...r->...", t, eps, n)
                                 - p.R * np.einsum("...f,...f->...", n, kappa))
    fn, ft, mode = contact_law(initial_normal_force(p, theta_m), dun, dut, p.kn, p.kt, p.mu)
    roll = 2 * p.R * np.einsum("...f,...f->...", kappa, n)
    M = np.where((mode == GS_PLUS) | (mode == GS_MINUS), p.k_gs * roll,
                 np.where(mode == MS, p.k_ms * roll, 0.0))
    return fn, ft, M, mode


# --- the same laws as trigonometric polynomials in θ -------------------------
# A function c0 + a1 cos θ + b1 sin θ + a2 cos 2θ + b2 sin 2θ is stored as the
# coefficient vector [c0, a1, b1, a2, b2] (last axis). The transition angles
# are the roots of such functions (regions.py).

def _in_m_frame(p: ModelParams, eps, kappa):
    """ε and κ in the (m, m⊥) basis: ε' = Qᵀ ε Q, κ' = Qᵀ κ."""
    Q = rotation(p.m_angle)
    e = np.einsum("ia,...ij,jb->...ab", Q, np.asarray(eps, dtype=float), Q)
    k = np.einsum("ia,...i->...a", Q, np.asarray(kappa, dtype=float))
    return e, k


def normal_force_harmonics(p: ModelParams, eps):
    """Coefficients of the trial normal force of (2.3) (before the cut-off), N.

    f_init(1 + χ* cos(2θ+φ)) + 2R α_n kn (ε'11 cos²θ + (ε'12 + ε'21) sinθ cosθ + ε'22 sin²θ)
    (α_n of the non-affine closure, 1 by default).
    """
    e, _ = _in_m_frame(p, eps, np.zeros(np.shape(eps)[:-1]))
    rk = p.R * p.kn_eff
    c0 = p.f_initial + rk * (e[..., 0, 0] + e[..., 1, 1])
    a2 = p.f_initial * p.chi_star * np.cos(p.phi) + rk * (e[..., 0, 0] - e[..., 1, 1])
    b2 = -p.f_initial * p.chi_star * np.sin(p.phi) + rk * (e[..., 0, 1] + e[..., 1, 0])
    z = np.zeros_like(c0)
    return np.stack([c0, z, z, a2, b2], -1)


def tangential_displacement_harmonics(p: ModelParams, eps, kappa):
    """Coefficients of Δu^t of (2.6), m.

    2R t'_q ε'_qr n'_r = R[(ε'21 − ε'12) + (ε'21 + ε'12) cos 2θ + (ε'22 − ε'11) sin 2θ],
    −2R² n'·κ' = −2R²(κ'1 cos θ + κ'2 sin θ); all times α_t of the
    non-affine closure (1 by default).
    """
    e, k = _in_m_frame(p, eps, kappa)
    R = p.R
    return p.alpha_t * np.stack([R * (e[..., 1, 0] - e[..., 0, 1]), -2 * R**2 * k[..., 0],
                     -2 * R**2 * k[..., 1], R * (e[..., 1, 0] + e[..., 0, 1]),
                     R * (e[..., 1, 1] - e[..., 0, 0])], -1)


def eval_harmonics(h, theta, derivative=False):
    """Value (or dθ-derivative) of harmonics h (..., 5) at θ (..., K)."""
    h = np.asarray(h)[..., None, :]
    c1, s1, c2, s2 = np.cos(theta), np.sin(theta), np.cos(2 * theta), np.sin(2 * theta)
    if derivative:
        return -h[..., 1] * s1 + h[..., 2] * c1 - 2 * h[..., 3] * s2 + 2 * h[..., 4] * c2
    return h[..., 0] + h[..., 1] * c1 + h[..., 2] * s1 + h[..., 3] * c2 + h[..., 4] * s2


