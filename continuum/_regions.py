"""Transition angles and contact-mode regions (section 2, after (2.10)).

The transition angles are the roots on [0, 2π) of
  f^n = 0                       (loss of contact: a_i, d_i, e_i),
  k^t Δu^t ± μ f^n = 0          (k^t|Δu^t| = μ|f^n| with f^n < 0: a_i, c_i, d_i),
  Δu^t = 0                      (sign change of the slip: b_i).
Each is a trigonometric polynomial c0 + a1 cos θ + b1 sin θ + a2 cos 2θ + b2 sin 2θ
(harmonic 1 only from the curvature), so the roots are found exactly: in closed
form when only one non-zero harmonic is present, otherwise as the unit-circle
roots of the quartic z²·g(z) in z = e^{iθ} (companion-matrix eigenvalues),
polished by Newton steps on g(θ). No grid search: a region of any width is
found. Between consecutive roots the mode is constant; it is read off the
contact laws at the interval midpoint. With the non-affine closure
(ModelParams alpha_n, alpha_t) f^n and Δu^t are those of the scaled
displacements α_n Δu^n, α_t Δu^t, so the angles move with α.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
import pandas as pd

from ._contact import (MODE_NAMES, contact_laws, eval_harmonics,
                       normal_force_harmonics, tangential_displacement_harmonics)
from ._force_distribution import force_levels, level_states, level_sum, uniform_params
from ._params import ModelParams
from ._state import as_strain

__all__ = ["Regions", "regions", "transition_angles", "harmonic_roots"]

TWO_PI = 2 * np.pi
_TOL = 1e-14        # relative size below which a harmonic is treated as absent
_CIRCLE = 1e-6      # |z| − 1 accepted as "on the unit circle" (extra roots are harmless)


@dataclass(frozen=True)
class Regions:
    """Contact-mode regions covering [0, 2π) (angles from m, rad).

    bounds (..., K+1): sorted, bounds[..., 0] = 0, bounds[..., -1] = 2π; may
    contain repeated values (empty intervals). modes (..., K): mode code of
    each interval [bounds[k], bounds[k+1]] (NC, MS, GS_PLUS, GS_MINUS).
    harmonics (..., 4, 5), when built by :func:`regions`: the transition
    conditions whose roots are the bounds (see :func:`transition_harmonics`).
    levels, weights (J,): for a force distribution (ModelParams
    ``force_distribution``, :func:`continuum.force_levels`), the levels x_j
    and their weights; the regions of level j are axis −2 of bounds
    (..., J, K+1) and modes (..., J, K). None: the paper's one level.
    """

    bounds: np.ndarray
    modes: np.ndarray
    harmonics: np.ndarray | None = None
    levels: np.ndarray | None = None
    weights: np.ndarray | None = None

    @property
    def lower(self) -> np.ndarray:
        return self.bounds[..., :-1]

    @property
    def upper(self) -> np.ndarray:
        return self.bounds[..., 1:]

    def mode_widths(self) -> np.ndarray:
        """Total angular width of each mode (..., 4), rad, in the order of
        MODE_NAMES; for a force distribution the weighted mean over its levels."""
        w = self.upper - self.lower
        widths = np.stack([np.where(self.modes == k, w, 0.0).sum(-1) for k in range(4)], -1)
        return widths if self.weights is None else level_sum(self.weights, widths, 1)

    def to_frame(self, index: int | tuple = ()) -> pd.DataFrame:
        """The regions of one state as a table: ``start_from_m``,
        ``end_from_m`` (rad), ``start_from_m_deg``, ``end_from_m_deg``, mode:
        the angles measured from m, as the contact laws take them (a
        ``start_deg`` is always from x1: the stage tables of
        :func:`continuum.biaxial`).

        Adjacent intervals of the same mode are merged and empty ones dropped;
        the split at θ = 0 is kept (the paper's a_1 = 0).  For a force
        distribution, the regions of each level (columns ``level`` j,
        ``x`` x_j and ``weight`` w_j first), weakest first.
        """
        b, m = self.bounds[index], self.modes[index]
        if self.weights is not None and b.ndim == 2:
            assert self.levels is not None      # set with the weights (force_levels)
            frames = [Regions(b[j], m[j]).to_frame() for j in range(len(self.weights))]
            for j, df in enumerate(frames):
                df.insert(0, "weight", float(self.weights[j]))
                df.insert(0, "x", float(self.levels[j]))
                df.insert(0, "level", j)
            return pd.concat(frames, ignore_index=True)
        if b.ndim != 1:
            raise ValueError(f"to_frame needs one state; bounds.shape = {b.shape}, pass index=")
        rows: list[list] = []
        for lo, hi, code in zip(b[:-1], b[1:], m):
            if hi <= lo:
                continue
            if rows and rows[-1][2] == code:
                rows[-1][1] = hi
            else:
                rows.append([lo, hi, int(code)])
        df = pd.DataFrame(rows, columns=["start_from_m", "end_from_m", "code"])
        df["mode"] = [MODE_NAMES[c] for c in df["code"]]
        df["start_from_m_deg"] = np.degrees(df["start_from_m"])
        df["end_from_m_deg"] = np.degrees(df["end_from_m"])
        return df[["start_from_m", "end_from_m", "start_from_m_deg", "end_from_m_deg", "mode"]]


def harmonic_roots(h) -> np.ndarray:
    """Roots on [0, 2π) of c0 + a1 cos θ + b1 sin θ + a2 cos 2θ + b2 sin 2θ.

    h: (..., 5) coefficients [c0, a1, b1, a2, b2]. Returns (..., 4) angles,
    NaN where there is no root (at most 4 roots). A double (tangent) root may
    appear twice.
    """
    h = np.asarray(h, dtype=float)
    shape = h.shape[:-1]
    h = h.reshape(-1, 5)
    out = np.full((h.shape[0], 4), np.nan)
    c0 = h[:, 0]
    r1, r2 = np.hypot(h[:, 1], h[:, 2]), np.hypot(h[:, 3], h[:, 4])
    scale = np.abs(c0) + r1 + r2
    has1, has2 = r1 > _TOL * scale, r2 > _TOL * scale
    # one harmonic: ρ cos(kθ − ψ) = −c0
    for k, sel, rho, a, b in ((2, has2 & ~has1, r2, h[:, 3], h[:, 4]),
                              (1, has1 & ~has2, r1, h[:, 1], h[:, 2])):
        if not sel.any():
            continue
        ratio = -c0[sel] / rho[sel]
        ok = np.abs(ratio) <= 1 + 1e-12
        psi = np.arctan2(b[sel], a[sel])
        ac = np.arccos(np.clip(ratio, -1, 1))
        base = np.stack([psi + ac, psi - ac], -1) / k
        roots = base if k == 1 else np.concatenate([base, base + np.pi], -1)
        roots = np.where(ok[:, None], np.mod(roots, TWO_PI), np.nan)
        out[sel, : roots.shape[1]] = roots
    both = has1 & has2
    if both.any():
        out[both] = _quartic_roots(h[both])
    return out.reshape(shape + (4,))


def _quartic_roots(h):
    """Unit-circle roots of z² g(z), z = e^{iθ}, by companion eigenvalues + Newton.

    Eigenvalues within _CIRCLE of |z| = 1 are kept (a spurious near-circle root only
    adds a breakpoint, which is harmless); two Newton steps on the real g(θ), each
    clipped to 1e-3 rad, polish them. Accuracy is set by the conditioning of the
    root: ~1e-16/|g'| relative to the coefficients, i.e. ~1e-16/w rad for the ends
    of a region of width w near a double root; regions narrower than ~1e-8 rad at
    1 ulp from their onset are below what double precision resolves.
    """
    p4 = (h[:, 3] - 1j * h[:, 4]) / 2
    p3 = (h[:, 1] - 1j * h[:, 2]) / 2
    coeffs = np.stack([p3, h[:, 0] + 0j, np.conj(p3), np.conj(p4)], -1) / p4[:, None]
    comp = np.zeros((h.shape[0], 4, 4), complex)
    comp[:, 0, :] = -coeffs
    comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1
    z = np.linalg.eigvals(comp)
    theta = np.where(np.abs(np.abs(z) - 1) < _CIRCLE, np.mod(np.angle(z), TWO_PI), np.nan)
    for _ in range(2):  # Newton polish on the real function
        g = eval_harmonics(h, np.nan_to_num(theta))
        dg = eval_harmonics(h, np.nan_to_num(theta), derivative=True)
        step = np.where(np.abs(dg) > 0, g / np.where(dg == 0, 1, dg), 0.0)
        theta = theta - np.clip(step, -1e-3, 1e-3)
    return np.mod(theta, TWO_PI)


def transition_harmonics(p: ModelParams, eps, kappa) -> np.ndarray:
    """The four conditions as harmonics (..., 4, 5): f^n, k^tΔu^t + μf^n,
    k^tΔu^t − μf^n, Δu^t (in that order)."""
    fn = normal_force_harmonics(p, eps)
    dut = tangential_displacement_harmonics(p, eps, kappa)
    return np.stack([fn, p.kt * dut + p.mu * fn, p.kt * dut - p.mu * fn, dut], -2)


def transition_angles(p: ModelParams, eps: ArrayLike, kappa: ArrayLike) -> np.ndarray:
    """Roots on [0, 2π) of each transition condition, shape (..., 4, 4), NaN-padded.

    Row order: f^n = 0; k^tΔu^t + μ f^n = 0 (GS+ limit); k^tΔu^t − μ f^n = 0
    (GS− limit); Δu^t = 0. Angles from m, rad. Only roots where the named
    condition holds are returned; whether a root separates two modes is read
    off the regions.
    """
    eps, kappa = as_strain(p, eps, kappa)
    return harmonic_roots(transition_harmonics(p, eps, kappa))


def regions(p: ModelParams, eps: ArrayLike, kappa: ArrayLike) -> Regions:
    """Ordered contact-mode regions covering [0, 2π) for states (eps, kappa).

    eps (..., 2, 2), kappa (..., 2). Returns Regions with bounds (..., 18)
    and modes (..., 17) (fixed size: 16 possible roots plus 0 and 2π); for a
    force distribution (ModelParams ``force_distribution``) those of each
    level x_j, the paper's at (ε/x_j, κ/x_j) (:mod:`continuum._force_distribution`):
    bounds (..., J, 18), with the levels and weights.
    """
    eps, kappa = as_strain(p, eps, kappa)
    if p.force_distribution == "uniform":
        return mode_regions(p, eps, kappa)
    x, w = force_levels(p)
    shape = np.broadcast_shapes(eps.shape[:-2], kappa.shape[:-1])
    e, k, _ = level_states(x, np.broadcast_to(eps, shape + (2, 2)),
                           np.broadcast_to(kappa, shape + (2,)), np.zeros(shape))
    r = mode_regions(uniform_params(p), e, k)
    return Regions(r.bounds, r.modes, r.harmonics, x, w)


def mode_regions(p: ModelParams, eps: np.ndarray, kappa: np.ndarray) -> Regions:
    """regions() without the input checks, for callers that validated
    already; the paper's single force level (the uniform law, whatever
    ``p.force_distribution``: f_initial(1 + χ* cos(2θ + φ)) of (2.3))."""
    shape = np.broadcast_shapes(eps.shape[:-2], kappa.shape[:-1])
    eps = np.broadcast_to(eps, shape + (2, 2))
    kappa = np.broadcast_to(kappa, shape + (2,))
    h = transition_harmonics(p, eps, kappa)
    roots = harmonic_roots(h).reshape(shape + (16,))
    roots = np.where(np.isnan(roots), TWO_PI, roots)
    zero, full = np.zeros(shape + (1,)), np.full(shape + (1,), TWO_PI)
    bounds = np.sort(np.concatenate([zero, roots, full], -1), -1)
    mid = 0.5 * (bounds[..., :-1] + bounds[..., 1:])
    _, _, _, modes = contact_laws(p, mid, eps, kappa)
    return Regions(bounds, modes, h)


