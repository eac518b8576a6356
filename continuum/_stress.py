"""Stress and couple stress, eqs (1.1)–(1.2) / (2.8)–(2.9), two ways.

``method="quadrature"`` integrates (1.1)–(1.2) directly with the contact laws
(contact.py), Gauss–Legendre on each mode interval: the reference.
``method="closed"`` evaluates the closed form (2.13)–(2.14) with the
Appendix coefficients (appendix.py), corrected as in docs/ERRATA.md.
Both follow the non-affine closure of ModelParams (alpha_n, alpha_t): the
quadrature through the scaled displacements of the contact laws, the closed
form through α_n kn, α_t kt in its coefficients.  With a force distribution
(ModelParams ``force_distribution``) both are the weighted sums over its
levels x_j of the paper's at (ε/x_j, κ/x_j), σ = Σ w_j x_j σ₁ and μ likewise
(:mod:`continuum._force_distribution`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._appendix import coefficients
from ._contact import NC, contact_density, contact_laws, directions
from ._coordination import coordination_law
from ._force_distribution import force_levels, level_states, level_sum, uniform_params
from ._params import ModelParams
from ._regions import Regions, mode_regions
from ._state import as_state
from ._tensors import EPS

__all__ = ["StressState", "stress"]

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(48)


@dataclass(frozen=True)
class StressState:
    """Result of stress(): batch axes first.

    sigma (..., 2, 2) N/m, σ_αβ in global axes (not symmetric in general);
    couple (..., 2) N, μ_α; n_active (...) contacts per particle in contact
    (∫Φ dθ over the contact regions; with a force distribution the weighted
    mean over its levels); nu (...); regions (Regions; one set per level
    with a force distribution).
    """

    sigma: np.ndarray
    couple: np.ndarray
    n_active: np.ndarray
    nu: np.ndarray
    regions: Regions


def stress(params: ModelParams, eps: ArrayLike, kappa: ArrayLike, nu: ArrayLike | None = None,
           method: str = "closed", coordination: ArrayLike | None = None) -> StressState:
    """σ and μ of the model for strain ε_qr (eps[..., q, r]) and curvature κ (1/m).

    ``coordination`` None: N(ν) of the law of ``params`` (its
    ``coordination``: (2.16) or the jamming law; :func:`continuum.coordination_law`)
    in Φ (1.3) and a(ν) (2.15); a
    number (or array broadcast with ν): that N instead, in Φ and in
    a = (1 − ν) N/(2πR) (a scalar factor: σ, μ and n_active scale with it,
    no ratio changes); ν then needs only 0 ≤ ν < 1, not the range of (2.16).
    A force distribution of ``params`` (``force_distribution``): σ, μ and
    n_active are the weighted sums over its levels (module docstring).

    >>> import numpy as np, continuum
    >>> s = continuum.stress(continuum.paper_params(), np.zeros((2, 2)), np.zeros(2))
    >>> np.round(s.sigma / 1e5, 4).tolist(), s.couple.tolist()
    ([[-8.6496, 0.0], [0.0, -8.6496]], [0.0, 0.0])
    """
    p = params
    eps, kappa, nu = as_state(p, eps, kappa, nu, n_given=coordination is not None)
    if p.force_distribution != "uniform":
        x, w = force_levels(p)
        e, k, v = level_states(x, eps, kappa, nu)
        c = None if coordination is None else np.asarray(coordination, dtype=float)[..., None]
        s = stress(uniform_params(p), e, k, v, method, c)
        return StressState(level_sum(w * x, s.sigma, 2), level_sum(w * x, s.couple, 1),
                           level_sum(w, s.n_active, 0), nu,
                           Regions(s.regions.bounds, s.regions.modes, s.regions.harmonics, x, w))
    reg = mode_regions(p, eps, kappa)
    if coordination is None:
        a = coordination_law(p).a(nu)
    else:
        coordination = np.asarray(coordination, dtype=float)
        a = (1.0 - nu) * coordination / (2.0 * np.pi * p.R)
    if method == "closed":
        sigma, couple = closed_form(coefficients(p, reg.bounds, reg.modes), eps, kappa, a)
    elif method == "quadrature":
        sigma, couple = _quadrature(p, eps, kappa, reg, a)
    else:
        raise ValueError(f"method = {method!r}; allowed: 'closed', 'quadrature'")
    return StressState(sigma, couple, active_contacts(p, reg, nu, coordination), nu, reg)


def active_contacts(p: ModelParams, reg: Regions, nu, coordination=None):
    """∫Φ dθ over the contact regions, N/(2π) Σ [(y − x) + χ/2 (sin 2y − sin 2x)],
    N = N(ν) of the law of ``p`` (:func:`continuum.coordination_law`) or ``coordination``;
    for the regions of a force distribution, the weighted mean over its levels."""
    lo, hi = reg.lower, reg.upper
    part = (hi - lo) + 0.5 * p.chi * (np.sin(2 * hi) - np.sin(2 * lo))
    n = coordination_law(p).n(nu) if coordination is None else coordination
    active = np.where(reg.modes != NC, part, 0.0).sum(-1)
    if reg.weights is not None:
        active = level_sum(reg.weights, active, 0)
    return n / (2 * np.pi) * active


def closed_form(c, eps, kappa, a):
    """(2.13)–(2.14) from the corrected coefficients c (incl. the E3 terms) and a(ν)."""
    sig = (c.P + np.einsum("...abmn,...mn->...ab", c.Q, eps)
           + np.einsum("...bj,...aj->...ab", c.R, eps)
           + np.einsum("...absj,...sj->...ab", c.S, eps)
           + np.einsum("...abf,...f->...ab", c.U, kappa))
    cpl = (c.Pc + np.einsum("...aqr,...qr->...a", c.Gc, eps)
           + np.einsum("...ap,...p->...a", c.T, kappa))
    return a[..., None, None] * sig, a[..., None] * cpl


def _quadrature(p, eps, kappa, reg, a):
    """Direct Gauss–Legendre integration of (1.1)–(1.2) on each mode interval."""
    lo, hi = reg.lower[..., None], reg.upper[..., None]
    half = 0.5 * (hi - lo)
    theta = (lo + half * (_GL_NODES + 1)).reshape(reg.lower.shape[:-1] + (-1,))
    weight = (half * _GL_WEIGHTS).reshape(theta.shape)
    fn, ft, M, _ = contact_laws(p, theta, eps, kappa)
    n, t = directions(p, theta)
    f = fn[..., None] * n + ft[..., None] * t                       # (2.1)
    w = weight * contact_density(p, theta, 1.0)                     # Φ/N dθ
    # (1 − ν)/(πR) · N = 2 a(ν), eq. (2.15)
    scale = 2 * np.asarray(a)
    sig = np.einsum("...k,...ka,...kb->...ab", w, f, n)
    lever = M[..., None] * n + p.R * np.einsum("bf,...kb,...kf,...ka->...ka", EPS, f, n, n)
    cpl = np.einsum("...k,...ka->...a", w, lever)
    return scale[..., None, None] * sig, scale[..., None] * cpl
