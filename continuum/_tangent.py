"""Tangent moduli of the model: the derivatives of σ and μ with respect to
ε (all four components), κ and ν, as used in (3.3)–(3.4).

Within a fixed set of mode regions σ and μ are linear in (ε, κ) (the closed
form (2.13)–(2.14) with the E3 terms), so the interior part of each modulus
is a coefficient of the closed form. The regions move with the state; the
contact force f is continuous across every transition, so σ has no boundary
term, but the rolling moment M of (2.11)–(2.12) jumps where contact is lost
(k → 0) and between gross slip and microslip when k_GS ≠ k_MS. Its boundary
term is  Σ_b [F(θb−) − F(θb+)] ∂θb/∂p  with  ∂θb/∂p = −(∂g/∂p)/(∂g/∂θ),
g the transition condition that defines θb (f^n = 0 or k^tΔu^t ± μ f^n = 0).
With the non-affine closure (ModelParams alpha_n, alpha_t) both the interior
part (the coefficients) and ∂g/∂p carry α_n kn and α_t kt.  With a force
distribution (ModelParams ``force_distribution``) the moduli are the weighted
sums over its levels of the paper's at (ε/x_j, κ/x_j): L = Σ w_j L₁, also
K, G, H, and ∂/∂ν = Σ w_j x_j ∂/∂ν₁ (:mod:`continuum._force_distribution`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._appendix import coefficients
from ._contact import GS_PLUS, NC, directions, eval_harmonics
from ._coordination import coordination_law
from ._force_distribution import force_levels, level_states, level_sum, uniform_params
from ._params import ModelParams
from ._regions import Regions, mode_regions
from ._state import as_state
from ._stress import closed_form
from ._tensors import DELTA

__all__ = ["Tangent", "tangent"]


@dataclass(frozen=True)
class Tangent:
    """Tangent moduli at a state (batch axes first).

    L (..., 2, 2, 2, 2) N/m   L[a, b, e, l] = ∂σ_ab/∂ε_el      (3.3)
    K (..., 2, 2, 2)   N      K[a, b, l]    = ∂σ_ab/∂κ_l
    G (..., 2, 2, 2)   N      G[l, a, b]    = ∂μ_l/∂ε_ab       (3.4)
    H (..., 2, 2)      N·m    H[l, a]       = ∂μ_l/∂κ_a        (3.4)
    dsigma_dnu (..., 2, 2) N/m, dcouple_dnu (..., 2) N: ∂/∂ν at fixed ε, κ.
    sigma, couple, regions: the state itself.
    """

    L: np.ndarray
    K: np.ndarray
    G: np.ndarray
    H: np.ndarray
    dsigma_dnu: np.ndarray
    dcouple_dnu: np.ndarray
    sigma: np.ndarray
    couple: np.ndarray
    regions: Regions


def tangent(params: ModelParams, eps: ArrayLike, kappa: ArrayLike,
            nu: ArrayLike | None = None) -> Tangent:
    """Analytical tangent moduli of (2.13)–(2.14) (corrected) at (ε, κ, ν).

    >>> import numpy as np, continuum
    >>> t = continuum.tangent(continuum.paper_params(), np.zeros((2, 2)), np.zeros(2))
    >>> round(float(t.L[0, 0, 0, 0]) / 1e7, 6)   # a(ν0)·2R(3kn + kt)/4 at ε = 0
    3.459848
    """
    p = params
    eps, kappa, nu = as_state(p, eps, kappa, nu)
    if p.force_distribution != "uniform":
        return _level_tangent(p, eps, kappa, nu)
    reg = mode_regions(p, eps, kappa)
    law = coordination_law(p)    # (2.16) or the jamming law: N(ν) and a(ν) of (2.15)
    a = law.a(nu)
    c = coefficients(p, reg.bounds, reg.modes)
    L = c.Q + np.einsum("ae,...bl->...abel", DELTA, c.R) + c.S
    G_bnd, H_bnd = _boundary_terms(p, eps, kappa, reg)
    sigma, couple = closed_form(c, eps, kappa, a)
    ratio = law.da_dnu(nu) / a
    a4, a3, a2 = a[..., None, None, None, None], a[..., None, None, None], a[..., None, None]
    return Tangent(L=a4 * L, K=a3 * c.U, G=a3 * (c.Gc + G_bnd), H=a2 * (c.T + H_bnd),
                   dsigma_dnu=ratio[..., None, None] * sigma,
                   dcouple_dnu=ratio[..., None] * couple, sigma=sigma, couple=couple,
                   regions=reg)


def _level_tangent(p: ModelParams, eps, kappa, nu) -> Tangent:
    """tangent() of a force distribution: the weighted sums over its levels."""
    x, w = force_levels(p)
    t = tangent(uniform_params(p), *level_states(x, eps, kappa, nu))
    wx = w * x
    return Tangent(L=level_sum(w, t.L, 4), K=level_sum(w, t.K, 3), G=level_sum(w, t.G, 3),
                   H=level_sum(w, t.H, 2), dsigma_dnu=level_sum(wx, t.dsigma_dnu, 2),
                   dcouple_dnu=level_sum(wx, t.dcouple_dnu, 1), sigma=level_sum(wx, t.sigma, 2),
                   couple=level_sum(wx, t.couple, 1),
                   regions=Regions(t.regions.bounds, t.regions.modes, t.regions.harmonics, x, w))


def _boundary_terms(p: ModelParams, eps, kappa, reg: Regions):
    """Boundary terms of ∂μ/∂ε and ∂μ/∂κ from the jumps of M (divided by a(ν))."""
    lo, modes = reg.lower, reg.modes
    k_count = modes.shape[-1]
    filled = (reg.upper - lo) > 0
    idx = np.where(filled, np.arange(k_count), -1)
    last = np.maximum.accumulate(idx, axis=-1)               # last non-empty ≤ j
    prev = np.concatenate([np.full(last.shape[:-1] + (1,), -1), last[..., :-1]], -1)
    prev = np.where(prev < 0, last[..., -1:], prev)          # cyclic wrap
    left = np.take_along_axis(modes, prev, -1)
    right = modes
    k_of = np.array([0.0, p.k_ms, p.k_gs, p.k_gs])           # indexed by mode code
    jump_k = k_of[left] - k_of[right]
    active = filled & (left != right) & (jump_k != 0)
    # condition defining the boundary: 0 f^n, 1 ktΔu^t + μ f^n (GS+), 2 ktΔu^t − μ f^n (GS−)
    cond = np.where((left == NC) | (right == NC), 0,
                    np.where((left == GS_PLUS) | (right == GS_PLUS), 1, 2))
    cond = np.where(active, cond, 0)
    n, t = directions(p, lo)
    assert reg.harmonics is not None        # set by mode_regions
    h = reg.harmonics[..., :3, :]                            # (..., 3, 5)
    dg = np.stack([eval_harmonics(h[..., i, :], lo, derivative=True) for i in range(3)], -1)
    dg_theta = np.take_along_axis(dg, cond[..., None], -1)[..., 0]
    sgn = np.where(cond == 1, 1.0, np.where(cond == 2, -1.0, 0.0))
    nn = np.einsum("...q,...r->...qr", n, n)
    tn = np.einsum("...q,...r->...qr", t, n)
    kn, kt = p.kn_eff, p.kt_eff                              # α_n kn, α_t kt (the closure)
    dg_eps = np.where((cond == 0)[..., None, None], 2 * p.R * kn * nn,
                      2 * p.R * kt * tn + sgn[..., None, None] * p.mu * 2 * p.R * kn * nn)
    dg_kap = np.where((cond == 0)[..., None], 0.0, -2 * p.R**2 * kt * n)
    # F = (1/π) k 2R (κ·n) n_λ (1 + χ cos 2θ): the M n_λ part of (1.2) per unit a(ν)
    roll = 2 * p.R * np.einsum("...f,...kf->...k", kappa, n)
    jump = (jump_k * roll * (1 + p.chi * np.cos(2 * lo)) / np.pi)[..., None] * n
    weight = np.where(active, -1.0 / np.where(active, dg_theta, 1.0), 0.0)
    G = np.einsum("...k,...kl,...kqr->...lqr", weight, jump, dg_eps)
    H = np.einsum("...k,...kl,...kf->...lf", weight, jump, dg_kap)
    return G, H

