"""Void-ratio kinematics of the biaxial test: the Appendix's last formula.

ν is the paper's "void ratio", which is a porosity (void area / total area),
not the void ratio e = void / solid of soil mechanics.  It is fed back into
N(ν) and a(ν) of (2.15)–(2.16) by the biaxial driver.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["void_ratio", "void_ratio_gradient"]


def void_ratio(nu0: float, H: ArrayLike, form: str = "exact") -> np.ndarray:
    """Void ratio ν from the displacement gradient, the Appendix's last formula.

    ``form="exact"``: ``ν = 1 − (1 − ν0)/J``, ``J = det(I + H)`` — the exact
    content of ``ν − ν0 = (1 − ν)(Area − Area0)/Area0`` (particle area
    constant), reading H as a displacement gradient on the initial cell.
    ``form="approx"``: ``ν = ν0 + (1 − ν0)(H11 + H22)`` (the Appendix's
    approximation).  ``form="log"``: ``ν = 1 − (1 − ν0) exp(−(H11 + H22))``,
    the integral of the rate form ``dν = (1 − ν) d(tr ε)`` of the same
    formula (area changes accumulated on the current cell).  All three agree
    to first order in H.

    Parameters
    ----------
    nu0 : float
    H : ((..., 2, 2) ndarray)  displacement gradient ``∂_r u_q`` (dimensionless)
    form : {"exact", "approx", "log"}

    >>> round(float(void_ratio(0.2, np.diag([0.0, -0.01]))), 6)
    0.191919
    >>> round(float(void_ratio(0.2, np.diag([0.0, -0.01]), "approx")), 6)
    0.192
    """
    H = np.asarray(H, dtype=float)
    if form == "exact":
        J = (1 + H[..., 0, 0]) * (1 + H[..., 1, 1]) - H[..., 0, 1] * H[..., 1, 0]
        return 1.0 - (1.0 - nu0) / J
    if form == "approx":
        return nu0 + (1.0 - nu0) * (H[..., 0, 0] + H[..., 1, 1])
    if form == "log":
        return 1.0 - (1.0 - nu0) * np.exp(-(H[..., 0, 0] + H[..., 1, 1]))
    raise ValueError(f"nu_form = {form!r}; expected 'exact', 'approx' or 'log'")


def void_ratio_gradient(nu0: float, H: ArrayLike, form: str = "exact") -> np.ndarray:
    """``∂ν/∂H_qr`` (symmetrised), shape ``(..., 2, 2)``, for the tangent feedback.

    Exact: ``(1 − ν0)/J · sym((I + H)^{-T})``; approximate: ``(1 − ν0) I``;
    log: ``(1 − ν) I``.
    Since the Cosserat strain differs from H by ``e_qr ω`` and ``tr e = 0``,
    the symmetric part is what multiplies ``ε̇`` (exact for diagonal H).
    """
    H = np.asarray(H, dtype=float)
    if form == "approx":
        return np.broadcast_to((1.0 - nu0) * np.eye(2), H.shape).copy()
    if form == "log":
        c = (1.0 - nu0) * np.exp(-(H[..., 0, 0] + H[..., 1, 1]))
        return c[..., None, None] * np.eye(2)
    F = np.eye(2) + H
    J = F[..., 0, 0] * F[..., 1, 1] - F[..., 0, 1] * F[..., 1, 0]
    cof = np.stack([np.stack([F[..., 1, 1], -F[..., 1, 0]], -1),
                    np.stack([-F[..., 0, 1], F[..., 0, 0]], -1)], -2)  # J F^{-T}
    g = (1.0 - nu0) / J[..., None, None] ** 2 * cof
    return 0.5 * (g + np.swapaxes(g, -1, -2))
