"""Cosserat shear-band mathematics of the paper's section 3 (pure functions).

The rate equilibrium equations (3.1)–(3.2) of a micropolar continuum whose
fields depend on the across-band coordinate ``y = s·x`` only are

.. math::

    A_{\\alpha\\eta} V''_\\eta + A_{\\alpha 31}\\dot\\omega''
        + A_{\\alpha 32}\\dot\\omega' = 0,

    A_{3\\eta 1} V''_\\eta + A_{3\\eta 2} V'_\\eta + A_{331}\\dot\\omega''
        + A_{332}\\dot\\omega' + A_{333}\\dot\\omega = 0,

with the coefficients (3.5) built from the tangent moduli of (3.3)–(3.4)
and the current stress.  This module builds them for *any* tangent blocks
(``L``, ``K`` = stress vs curvature, ``G``, ``H``) and any, possibly
non-symmetric, stress (:func:`a_coefficients`); it also transcribes the
paper's printed (3.5) literally (:func:`a_coefficients_printed`) so the two
can be compared; it reduces the 3×3 symbol to the characteristic polynomial
``det P · λ⁴ (a2 λ² + a1 λ + a0)`` (:func:`characteristic`) and gives the
band eigen-mode and thickness (:func:`eigenmode`, :func:`band_thickness`).

Index conventions (those of the constitutive core, ``continuum._stress``):

* ``L[..., a, b, q, r] = ∂σ_ab/∂ε_qr`` with the Cosserat strain
  ``ε_qr = ∂_r V_q + e_qr ω`` (``e_12 = +1``): first index component,
  second index derivative direction;
* ``K[..., a, b, l] = ∂σ_ab/∂κ_l`` (the "M" block of docs/band-method.md);
* ``G[..., l, a, b] = ∂μ_l/∂ε_ab``; ``H[..., l, a] = ∂μ_l/∂κ_a``;
* band angle ``θb`` from x1, band normal ``s = (−sin θb, cos θb)`` (the
  paper's ``s_λ``), ``σ = σ11 − σ22`` in the printed geometric terms.

Everything broadcasts over leading axes: pass ``L`` of shape
``(n_states, 1, 2, 2, 2, 2)`` and ``theta_b`` of shape ``(1, n_angles)`` to
evaluate every state at every band angle in one call.

Examples
--------
An isotropic elastic Cosserat solid has real boundary-layer roots
``λ = ±δ``, ``δ² = 4 G Gc / ((G + Gc) B)`` (``B`` the bending modulus):

>>> import numpy as np
>>> L, K, G, H = isotropic_cosserat_tangent(lam=2.0, G=1.0, Gc=0.5, B=3.0)
>>> ch = characteristic(a_coefficients(L, K, G, H, np.zeros((2, 2)), 0.3))
>>> bool(ch.disc > 0)
True
>>> roots = np.sort(np.real(ch.roots))
>>> np.allclose(roots, [-np.sqrt(4 * 0.5 / (1.5 * 3)), np.sqrt(4 * 0.5 / (1.5 * 3))])
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._tensors import EPS

__all__ = [
    "BandCoefficients",
    "Characteristic",
    "band_normal",
    "band_direction",
    "geometric_matrix",
    "a_coefficients",
    "a_coefficients_printed",
    "characteristic",
    "symbol_matrix",
    "band_thickness",
    "eigenmode",
    "isotropic_cosserat_tangent",
]



def band_normal(theta_b: ArrayLike) -> np.ndarray:
    """Band normal ``s = (−sin θb, cos θb)`` (the paper's ``s_λ``, below (3.5)).

    Parameters
    ----------
    theta_b : array_like, rad
        Band angle from the x1 axis.

    Returns
    -------
    s : ((..., 2) ndarray)
    """
    th = np.asarray(theta_b, dtype=float)
    return np.stack([-np.sin(th), np.cos(th)], axis=-1)


def band_direction(theta_b: ArrayLike) -> np.ndarray:
    """Unit vector along the band ``(cos θb, sin θb)``, shape ``(..., 2)``."""
    th = np.asarray(theta_b, dtype=float)
    return np.stack([np.cos(th), np.sin(th)], axis=-1)


def geometric_matrix(sigma: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Initial-stress (geometric) matrix of the rate equilibrium, any σ.

    From the nominal stress rate with the Jaumann rate and the macroscopic
    spin, for fields depending on ``y = s·x`` only:

    .. math::

        g_{\\alpha\\eta} = \\tfrac12\\delta_{\\alpha\\eta}(s\\cdot\\sigma\\cdot s)
            - \\tfrac12 s_\\alpha(\\sigma s)_\\eta
            + \\tfrac12 (\\sigma s)_\\alpha s_\\eta - \\tfrac12\\sigma_{\\alpha\\eta},
        \\qquad (\\sigma s)_\\eta = \\sigma_{\\eta\\beta}s_\\beta .

    For ``σ12 = σ21 = 0`` this is ``½(σ11 − σ22)[[−s2², s1 s2], [−s1 s2, s1²]]``,
    the geometric terms of the paper's (3.5).

    Parameters
    ----------
    sigma : ((..., 2, 2) ndarray, N/m)
    s : ((..., 2) ndarray)
        Band normal.

    Returns
    -------
    g : ((..., 2, 2) ndarray, N/m)
    """
    sigma = np.asarray(sigma, dtype=float)
    s = np.asarray(s, dtype=float)
    ss = np.einsum("...a,...ab,...b->...", s, sigma, s)
    sig_s = np.einsum("...ab,...b->...a", sigma, s)
    eye = np.eye(2)
    return 0.5 * (
        ss[..., None, None] * eye
        - s[..., :, None] * sig_s[..., None, :]
        + sig_s[..., :, None] * s[..., None, :]
        - sigma
    )


@dataclass(frozen=True)
class BandCoefficients:
    """The coefficients of (3.1)–(3.2) for one or many (state, angle) pairs.

    Attributes (leading shape ``...`` = broadcast of states and angles)
    ----------------------------------------------------------------------
    P : ((..., 2, 2) ndarray, N/m)      ``A_αη``
    A32 : ((..., 2) ndarray, N/m)       ``A_α32`` (ω̇' in (3.1))
    A31 : ((..., 2) ndarray, N)         ``A_α31`` (ω̇'' in (3.1))
    r1 : ((..., 2) ndarray, N)          ``A_3η1`` (V'' in (3.2))
    r2 : ((..., 2) ndarray, N/m)        ``A_3η2`` (V' in (3.2))
    A331 : ((...) ndarray, N·m)         ω̇'' in (3.2)
    A332 : ((...) ndarray, N)           ω̇' in (3.2)
    A333 : ((...) ndarray, N/m)         ω̇ in (3.2)
    """

    P: np.ndarray
    A32: np.ndarray
    A31: np.ndarray
    r1: np.ndarray
    r2: np.ndarray
    A331: np.ndarray
    A332: np.ndarray
    A333: np.ndarray


def _broadcast_blocks(L, K, G, H, sigma, theta_b):
    L = np.asarray(L, dtype=float)
    H = np.asarray(H, dtype=float)
    K = np.zeros(L.shape[:-4] + (2, 2, 2)) if K is None else np.asarray(K, dtype=float)
    G = np.zeros(L.shape[:-4] + (2, 2, 2)) if G is None else np.asarray(G, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    s = band_normal(theta_b)
    return L, K, G, H, sigma, s


def a_coefficients(L: np.ndarray, K: np.ndarray, G: np.ndarray, H: np.ndarray, sigma: np.ndarray,
                   theta_b: float | np.ndarray) -> BandCoefficients:
    """Generic coefficients of (3.1)–(3.2) from the tangent blocks and σ.

    With ``σ̊ = L ε̇ + K κ̇``, ``μ̊ = G ε̇ + H κ̇`` ((3.3)–(3.4), ``K`` added),
    ``ε̇_ηλ = s_λ V'_η + e_ηλ ω̇`` and ``κ̇_λ = s_λ ω̇'``:

    .. math::

        A_{\\alpha\\eta} &= s_\\beta s_\\lambda L_{\\alpha\\beta\\eta\\lambda} + g_{\\alpha\\eta},\\quad
        A_{\\alpha32} = s_\\beta(L_{\\alpha\\beta12} - L_{\\alpha\\beta21}),\\quad
        A_{\\alpha31} = s_\\beta s_\\lambda K_{\\alpha\\beta\\lambda},\\\\
        A_{3\\eta1} &= s_\\lambda s_\\kappa G_{\\lambda\\eta\\kappa},\\quad
        A_{3\\eta2} = -s_\\kappa(L_{12\\eta\\kappa} - L_{21\\eta\\kappa}),\\quad
        A_{331} = s_\\lambda s_\\alpha H_{\\lambda\\alpha},\\\\
        A_{332} &= s_\\lambda(G_{\\lambda12} - G_{\\lambda21}) - s_\\lambda(K_{12\\lambda} - K_{21\\lambda}),\\quad
        A_{333} = -(L_{1212} - L_{1221} - L_{2112} + L_{2121}).

    The moment balance used is ``∂_λ μ_λ + σ21 − σ12 = 0``; ``g`` is
    :func:`geometric_matrix` (valid for non-symmetric σ).  No geometric term
    is added to the moment equation (the paper has none; it vanishes for
    symmetric σ).

    Parameters
    ----------
    L : ((..., 2, 2, 2, 2) ndarray, N/m)
    K : ((..., 2, 2, 2) ndarray, N) or None (zero)
    G : ((..., 2, 2, 2) ndarray, N) or None (zero)
    H : ((..., 2, 2) ndarray, N·m)
    sigma : ((..., 2, 2) ndarray, N/m)
    theta_b : array_like, rad

    Returns
    -------
    BandCoefficients
    """
    L, K, G, H, sigma, s = _broadcast_blocks(L, K, G, H, sigma, theta_b)
    # matmul-based contractions (einsum with broadcast ellipses is ~10x slower here)
    ss = (s[..., :, None] * s[..., None, :]).reshape(s.shape[:-1] + (4, 1))     # s_b s_j
    Lr = np.swapaxes(L, -3, -2).reshape(L.shape[:-4] + (4, 4))                   # (a i),(b j)
    Pv = (Lr @ ss)[..., 0]
    P = Pv.reshape(Pv.shape[:-1] + (2, 2)) + geometric_matrix(sigma, s)
    Lw = L[..., 0, 1] - L[..., 1, 0]  # (..., a, b): L_ab12 − L_ab21
    A32 = (Lw @ s[..., :, None])[..., 0]
    A31 = (K.reshape(K.shape[:-3] + (2, 4)) @ ss)[..., 0]
    r1 = (np.swapaxes(G, -3, -2).reshape(G.shape[:-3] + (2, 4)) @ ss)[..., 0]
    Lskew = L[..., 0, 1, :, :] - L[..., 1, 0, :, :]  # (..., e, k): L_12ek − L_21ek
    r2 = -(Lskew @ s[..., :, None])[..., 0]
    A331 = (H.reshape(H.shape[:-2] + (1, 4)) @ ss)[..., 0, 0]
    Gw = G[..., :, 0, 1] - G[..., :, 1, 0]
    Kskew = K[..., 0, 1, :] - K[..., 1, 0, :]
    A332 = ((Gw - Kskew) * s).sum(-1)
    A333 = -(Lw[..., 0, 1] - Lw[..., 1, 0])
    # broadcast everything to the common (states × angles) shape
    shape = np.broadcast_shapes(P.shape[:-2], A32.shape[:-1], A31.shape[:-1], r1.shape[:-1],
                                r2.shape[:-1], A331.shape, A332.shape, A333.shape)
    return BandCoefficients(
        P=np.broadcast_to(P, shape + (2, 2)),
        A32=np.broadcast_to(A32, shape + (2,)),
        A31=np.broadcast_to(A31, shape + (2,)),
        r1=np.broadcast_to(r1, shape + (2,)),
        r2=np.broadcast_to(r2, shape + (2,)),
        A331=np.broadcast_to(A331, shape),
        A332=np.broadcast_to(A332, shape),
        A333=np.broadcast_to(A333, shape),
    )


def a_coefficients_printed(L: np.ndarray, G: np.ndarray, H: np.ndarray, sigma_diff: float | np.ndarray,
                           theta_b: float | np.ndarray) -> BandCoefficients:
    """The paper's printed (3.5), transcribed term by term (``A_α31 = 0``).

    Kept separate from :func:`a_coefficients` so the two can be compared;
    ``sigma_diff`` is the paper's ``σ = σ11 − σ22`` (N/m).  Printed:

    ``A11 = s_λ s1 L_111λ + s_λ s2 L_121λ − ½ s2 s2 σ``,
    ``A12 = s_λ s1 L_112λ + s_λ s2 L_122λ + ½ s1 s2 σ``,
    ``A21 = s_λ s1 L_211λ + s_λ s2 L_221λ − ½ s1 s2 σ``,
    ``A22 = s_λ s1 L_212λ + s_λ s2 L_222λ + ½ s1 s1 σ``,
    ``A132 = e_ηλ3 s1 L_11ηλ + e_ηλ3 s2 L_12ηλ``,
    ``A232 = e_ηλ3 s2 L_22ηλ + e_ηλ3 s1 L_21ηλ``, ``A131 = A231 = 0``,
    ``A311 = s_λ s1 G_11λ + s_λ s2 G_21λ``, ``A321 = s_λ s1 G_12λ + s_λ s2 G_22λ``,
    ``A312 = s_λ L_211λ − s_λ L_121λ``, ``A322 = s_λ L_212λ − s_λ L_122λ``,
    ``A331 = H_1λ s_λ s1 + H_2λ s_λ s2``,
    ``A332 = e_ηλ3 s1 G_1ηλ + e_ηλ3 s2 G_2ηλ``,
    ``A333 = e_ηλ3 L_21ηλ − e_ηλ3 L_12ηλ``.

    Indices are 1-based in the text and 0-based below.
    """
    L = np.asarray(L, dtype=float)
    G = np.asarray(G, dtype=float)
    H = np.asarray(H, dtype=float)
    s = band_normal(theta_b)
    sig = np.asarray(sigma_diff, dtype=float)
    s1, s2 = s[..., 0], s[..., 1]
    e = EPS

    def sl(T):  # s_λ T_...λ  (contract the last index with s)
        return np.einsum("...l,...l->...", T, s)

    def eL(T):  # e_ηλ3 T_..ηλ
        return np.einsum("el,...el->...", e, T)

    A11 = s1 * sl(L[..., 0, 0, 0, :]) + s2 * sl(L[..., 0, 1, 0, :]) - 0.5 * s2 * s2 * sig
    A12 = s1 * sl(L[..., 0, 0, 1, :]) + s2 * sl(L[..., 0, 1, 1, :]) + 0.5 * s1 * s2 * sig
    A21 = s1 * sl(L[..., 1, 0, 0, :]) + s2 * sl(L[..., 1, 1, 0, :]) - 0.5 * s1 * s2 * sig
    A22 = s1 * sl(L[..., 1, 0, 1, :]) + s2 * sl(L[..., 1, 1, 1, :]) + 0.5 * s1 * s1 * sig
    A132 = s1 * eL(L[..., 0, 0, :, :]) + s2 * eL(L[..., 0, 1, :, :])
    A232 = s2 * eL(L[..., 1, 1, :, :]) + s1 * eL(L[..., 1, 0, :, :])
    A311 = s1 * sl(G[..., 0, 0, :]) + s2 * sl(G[..., 1, 0, :])
    A321 = s1 * sl(G[..., 0, 1, :]) + s2 * sl(G[..., 1, 1, :])
    A312 = sl(L[..., 1, 0, 0, :]) - sl(L[..., 0, 1, 0, :])
    A322 = sl(L[..., 1, 0, 1, :]) - sl(L[..., 0, 1, 1, :])
    A331 = sl(H[..., 0, :]) * s1 + sl(H[..., 1, :]) * s2
    A332 = s1 * eL(G[..., 0, :, :]) + s2 * eL(G[..., 1, :, :])
    A333 = eL(L[..., 1, 0, :, :]) - eL(L[..., 0, 1, :, :])
    shape = np.broadcast_shapes(A11.shape, A331.shape, A333.shape)
    P = np.stack([np.stack([A11, A12], -1), np.stack([A21, A22], -1)], -2)
    return BandCoefficients(
        P=np.broadcast_to(P, shape + (2, 2)),
        A32=np.broadcast_to(np.stack([A132, A232], -1), shape + (2,)),
        A31=np.zeros(shape + (2,)),
        r1=np.broadcast_to(np.stack([A311, A321], -1), shape + (2,)),
        r2=np.broadcast_to(np.stack([A312, A322], -1), shape + (2,)),
        A331=np.broadcast_to(A331, shape),
        A332=np.broadcast_to(A332, shape),
        A333=np.broadcast_to(A333, shape),
    )


@dataclass(frozen=True)
class Characteristic:
    """The reduced characteristic polynomial of the 3×3 symbol.

    ``det K(λ) = det(P) λ⁴ (a2 λ² + a1 λ + a0)``; non-trivial roots
    ``λ = (−a1 ± √disc)/(2 a2)``.  When ``disc < 0``: ``λ = α ± i k``.

    Attributes (leading shape ``...``)
    ----------------------------------
    a2 : N·m, a1 : N, a0 : N/m, disc : N², detP : (N/m)²
    alpha : 1/m  (``−a1/(2 a2)``; real part of the roots when disc < 0)
    k : 1/m  (``√(−disc)/(2|a2|)`` where disc < 0, else 0)
    b : ((..., 2) ndarray)   ``P⁻¹ A_α32`` (1/m·m = dimensionless·m? see below)
    c : ((..., 2) ndarray)   ``P⁻¹ A_α31``
    roots : ((..., 2) complex ndarray)

    ``b`` has units of m (velocity per rotation rate), ``c`` of m².
    """

    a2: np.ndarray
    a1: np.ndarray
    a0: np.ndarray
    disc: np.ndarray
    detP: np.ndarray
    alpha: np.ndarray
    k: np.ndarray
    b: np.ndarray
    c: np.ndarray
    roots: np.ndarray

    @property
    def localised(self) -> np.ndarray:
        """``disc < 0``: the oscillatory (band) mode exists (bool array)."""
        return self.disc < 0


def _solve2(P, v):
    det = P[..., 0, 0] * P[..., 1, 1] - P[..., 0, 1] * P[..., 1, 0]
    x0 = (P[..., 1, 1] * v[..., 0] - P[..., 0, 1] * v[..., 1]) / det
    x1 = (P[..., 0, 0] * v[..., 1] - P[..., 1, 0] * v[..., 0]) / det
    return np.stack([x0, x1], -1), det


def characteristic(coef: BandCoefficients) -> Characteristic:
    """Reduce the symbol of (3.1)–(3.2) to ``a2 λ² + a1 λ + a0``.

    With ``P = [A_αη]``, ``b = P⁻¹[A_α32]``, ``c = P⁻¹[A_α31]``,
    ``r1 = [A_3η1]``, ``r2 = [A_3η2]``:

    .. math::

        a_2 = A_{331} - r_1\\cdot c,\\quad
        a_1 = A_{332} - r_1\\cdot b - r_2\\cdot c,\\quad
        a_0 = A_{333} - r_2\\cdot b,\\quad
        \\mathrm{disc} = a_1^2 - 4 a_2 a_0 .

    (Schur complement of the 2×2 block ``λ² P`` of the symbol.)
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        b, detP = _solve2(coef.P, coef.A32)
        c, _ = _solve2(coef.P, coef.A31)
        a2 = coef.A331 - np.einsum("...i,...i->...", coef.r1, c)
        a1 = coef.A332 - np.einsum("...i,...i->...", coef.r1, b) - np.einsum("...i,...i->...", coef.r2, c)
        a0 = coef.A333 - np.einsum("...i,...i->...", coef.r2, b)
        disc = a1 * a1 - 4.0 * a2 * a0
        alpha = -a1 / (2.0 * a2)
        k = np.where(disc < 0, np.sqrt(np.abs(disc)) / (2.0 * np.abs(a2)), 0.0)
        sq = np.sqrt(disc.astype(complex))
        roots = np.stack([(-a1 - sq) / (2 * a2), (-a1 + sq) / (2 * a2)], -1)
    return Characteristic(a2=a2, a1=a1, a0=a0, disc=disc, detP=detP, alpha=alpha, k=k, b=b, c=c, roots=roots)


def symbol_matrix(coef: BandCoefficients, lam: complex | np.ndarray) -> np.ndarray:
    """The 3×3 symbol ``K(λ)`` of (3.1)–(3.2) for ``(V, ω̇) ∝ exp(λ y)``.

    Rows: (3.1) α = 1, 2 and (3.2); columns: V1, V2, ω̇.

    Parameters
    ----------
    coef : BandCoefficients
    lam : array_like (real or complex), 1/m, broadcast with the coefficients

    Returns
    -------
    K : ((..., 3, 3) ndarray)
    """
    lam = np.asarray(lam)
    l1 = lam[..., None]
    top_left = lam[..., None, None] ** 2 * coef.P
    top_right = l1**2 * coef.A31 + l1 * coef.A32
    bot_left = l1**2 * coef.r1 + l1 * coef.r2
    bot_right = lam**2 * coef.A331 + lam * coef.A332 + coef.A333
    shape = np.broadcast_shapes(top_left.shape[:-2], bot_right.shape)
    out = np.zeros(shape + (3, 3), dtype=np.result_type(lam, float))
    out[..., :2, :2] = top_left
    out[..., :2, 2] = top_right
    out[..., 2, :2] = bot_left
    out[..., 2, 2] = bot_right
    return out


def band_thickness(k: float | np.ndarray, reading: str = "half") -> np.ndarray:
    """Band thickness ``D`` from the wavenumber ``k`` of the band mode.

    ``reading="half"``: ``ω̇(±d_b) = 0`` with zero traction rate outside,
    first mode ``ω̇ ∝ cos k y``, ``D = 2 d_b = π/k`` (half a wavelength).
    ``reading="full"``: also ``ω̇'(±d_b) = 0``, mode ``1 + cos k y``,
    ``D = 2π/k``.  (OPEN 1 of the method;
    docs/band-method.md gives the choice.)

    Parameters
    ----------
    k : array_like, 1/m (``k = 0`` gives ``inf``)
    reading : {"half", "full"}

    Returns
    -------
    D : ndarray, m

    >>> float(band_thickness(np.pi, "half")), float(band_thickness(np.pi, "full"))
    (1.0, 2.0)
    """
    if reading not in ("half", "full"):
        raise ValueError(f"reading = {reading!r}; expected 'half' or 'full'")
    k = np.asarray(k, dtype=float)
    factor = np.pi if reading == "half" else 2.0 * np.pi
    with np.errstate(divide="ignore"):
        return np.where(k > 0, factor / np.where(k > 0, k, 1.0), np.inf)


def eigenmode(ch: Characteristic, y: np.ndarray, d_b: float | np.ndarray, reading: str = "half"
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Shape of the band mode on a y-grid (unit amplitude ``Ω = 1``).

    ``reading="half"``: ``ω̇ = e^{αy} cos k y`` on ``|y| ≤ d_b``;
    ``reading="full"``: ``ω̇ = e^{αy}(1 + cos k y)`` (with ``α = 0`` the
    exact solution for a constant traction rate; with ``α ≠ 0`` an
    approximation).  Zero outside the band.  The velocity gradient follows
    from the integrated (3.1) with zero traction rate outside:
    ``V' = −(b ω̇ + c ω̇')``.

    Parameters
    ----------
    ch : Characteristic (scalar leading shape)
    y : ((n,) ndarray, m)
    d_b : float, m (half-width)

    Returns
    -------
    omega, domega : ((n,) ndarray) rotation rate and its y-derivative (1/m)
    dV : ((n, 2) ndarray) velocity gradient ``V'`` (dimensionless per Ω, m)
    """
    y = np.asarray(y, dtype=float)
    alpha = float(ch.alpha) if np.isfinite(ch.alpha) else 0.0
    k = float(ch.k)
    inside = np.abs(y) <= d_b
    ex = np.exp(alpha * y)
    if reading == "half":
        w = ex * np.cos(k * y)
        dw = ex * (alpha * np.cos(k * y) - k * np.sin(k * y))
    elif reading == "full":
        w = ex * (1.0 + np.cos(k * y))
        dw = ex * (alpha * (1.0 + np.cos(k * y)) - k * np.sin(k * y))
    else:
        raise ValueError(f"reading = {reading!r}; expected 'half' or 'full'")
    w = np.where(inside, w, 0.0)
    dw = np.where(inside, dw, 0.0)
    b = np.asarray(ch.b, dtype=float)
    c = np.asarray(ch.c, dtype=float)
    dV = -(w[:, None] * b + dw[:, None] * c)
    return w, dw, dV


def isotropic_cosserat_tangent(lam: float, G: float, Gc: float, B: float
                               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Tangent blocks of the isotropic linear-elastic Cosserat solid.

    ``σ_ab = λ δ_ab ε_qq + (G + Gc) ε_ab + (G − Gc) ε_ba``, ``μ_l = B κ_l``
    (plane; ``Gc`` the Cosserat couple modulus, ``B`` the bending modulus),
    in the core's index convention ``L[a, b, q, r] = ∂σ_ab/∂ε_qr``.

    Returns
    -------
    L ((2,2,2,2)), K ((2,2,2) zeros), G ((2,2,2) zeros), H ((2,2))
    """
    d = np.eye(2)
    Lt = (
        lam * np.einsum("ab,qr->abqr", d, d)
        + (G + Gc) * np.einsum("aq,br->abqr", d, d)
        + (G - Gc) * np.einsum("ar,bq->abqr", d, d)
    )
    return Lt, np.zeros((2, 2, 2)), np.zeros((2, 2, 2)), B * d
