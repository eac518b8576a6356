"""Axial (period-π) phasors and periodic trapezoid integrals: the small
vocabulary shared by the fabric and force measures."""

from __future__ import annotations

import numpy as np

__all__ = ["wrap_axial", "axial_from_phasor", "periodic_grid", "periodic_integral"]

TWO_PI = 2.0 * np.pi


def wrap_axial(theta: float | np.ndarray) -> np.ndarray:
    """An axial direction (rad) mapped into (−π/2, π/2].

    >>> float(wrap_axial(-np.pi / 2)), float(wrap_axial(2.0))
    (1.5707963267948966, -1.1415926535897931)
    """
    return np.pi / 2 - np.mod(np.pi / 2 - np.asarray(theta, dtype=float), np.pi)


def axial_from_phasor(z: complex) -> tuple[float, float]:
    """(a, θ0) of a second-order density from its phasor Z = ⟨e^{2iθ}⟩:
    a = 2|Z|, θ0 = ½ arg Z in (−π/2, π/2] (Rothenburg & Bathurst 1989)."""
    return 2.0 * float(abs(z)), float(wrap_axial(0.5 * np.angle(z)))


def periodic_grid(theta, *values):
    """Close a grid of directions over one period for the trapezoid rule.

    ``theta`` (K,) rad, strictly increasing, spanning at most 2π.  If its last
    point is not θ_0 + 2π the first point is appended at θ_0 + 2π (with its
    values; real or complex), so the trapezoid rule integrates over exactly one period.
    Returns (theta (K or K+1,), *values) as float arrays.
    """
    th = np.asarray(theta, dtype=float)
    if th.ndim != 1 or th.size < 3:
        raise ValueError(f"theta.shape = {th.shape}; expected (K,) with K >= 3")
    if not np.all(np.diff(th) > 0):
        raise ValueError("theta must be strictly increasing")
    span = th[-1] - th[0]
    tol = 1e-9 * TWO_PI
    if span > TWO_PI + tol:
        raise ValueError(f"theta spans {span!r} rad; expected at most 2π")
    out = []
    for v in values:
        v = np.asarray(v)
        v = v.astype(np.result_type(v.dtype, float))
        if v.shape != th.shape:
            raise ValueError(f"values.shape = {v.shape}; expected {th.shape} like theta")
        out.append(v)
    if span < TWO_PI - tol:
        th = np.append(th, th[0] + TWO_PI)
        out = [np.append(v, v[0]) for v in out]
    return (th, *out)


def periodic_integral(theta, y) -> float | complex:
    """∫ y dθ over one period by the trapezoid rule on a periodic grid
    (spectrally accurate for smooth periodic y on a uniform grid; exact for
    trigonometric polynomials of degree below the number of intervals).

    >>> th = np.linspace(0.0, 2 * np.pi, 8, endpoint=False)
    >>> round(periodic_integral(th, np.cos(th) ** 2), 12)
    3.14159265359
    """
    th, yy = periodic_grid(theta, y)
    r = np.trapezoid(yy, th)
    return complex(r) if np.iscomplexobj(r) else float(r)
