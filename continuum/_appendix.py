"""Closed form (2.13)–(2.14): the Appendix's w-functions and coefficients
P, Q, R, S, T, with the corrections documented in docs/ERRATA.md.

θ is measured from m. Each w_i(x, y) is the integral over [x, y] of
(1 + χ cos 2θ) times a product of cos θ and sin θ (and, for w1–w3 and
w17–w18, the force weight 1 + χ* cos(2θ + φ)):

  w1, w2, w3     ∫ g c², g s c, g s²                 g = (1 + χ cos 2θ)(1 + χ* cos(2θ+φ))
  w4 … w8        ∫ h c⁴, h c³s, h c²s², h c s³, h s⁴  h = 1 + χ cos 2θ
  w9, w10, w11   ∫ h c², h s c, h s²
  w12 … w16      = w4 … w8 (printed in other forms)
  w17, w18       ∫ g c, g s                    (not in the paper: E3)
  w19 … w22      ∫ h c³, h c²s, h c s², h s³   (not in the paper: E3)

All are evaluated on the intervals between sorted bounds; w(x, x) = 0 exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ._contact import GS_MINUS, GS_PLUS, MS, NC
from ._params import ModelParams
from ._tensors import DELTA, EPS, m_frame, w_tensors

__all__ = ["w_functions", "Coefficients", "coefficients"]


def w_functions(p: ModelParams, bounds) -> np.ndarray:
    """w1 … w22 of the Appendix (+ E3) on the intervals [x, y] = [bounds[k], bounds[k+1]].

    bounds (..., K+1), rad from m. Returns shape (22, ..., K). Printed forms,
    except w3 (erratum E1: sin(π − 2x) → sin(φ − 2x)). Each sin(kθ + a),
    cos(kθ + a) is evaluated once per bound and differenced.
    """
    c, cs, ph = p.chi, p.chi_star, p.phi
    cf, sf = np.cos(ph), np.sin(ph)
    bounds = np.asarray(bounds, float)
    x, y = bounds[..., :-1], bounds[..., 1:]
    d = y - x
    cache = {}

    def at_bounds(fun, k, a):
        key = (fun, k, a)
        if key not in cache:
            v = fun(k * bounds + a)
            cache[key] = v[..., 1:] - v[..., :-1]
        return cache[key]

    def ds(k, a=0.0):  # sin(kθ + a) from x to y
        return at_bounds(np.sin, k, a)

    def dc(k, a=0.0):  # cos(kθ + a) from x to y
        return at_bounds(np.cos, k, a)

    w = np.empty((22,) + x.shape)
    w[0] = (12 * (2 + c + (1 + c) * cs * cf) * d + 3 * (c + 4) * cs * sf * dc(2)
            + 3 * (c + 1) * cs * sf * dc(4) + c * cs * sf * dc(6)
            + 3 * (4 * (c + 1) + (3 * c + 4) * cs * cf) * ds(2)
            + 3 * (c + (c + 1) * cs * cf) * ds(4) + c * cs * cf * ds(6)) / 48
    w[1] = (-12 * cs * sf * d - 3 * c * cs * dc(-2, ph) - 12 * dc(2) - 3 * c * dc(4)
            - 3 * cs * dc(4, ph) - c * cs * dc(6, ph)) / 48
    w[2] = (12 * (2 - c + (c - 1) * cs * cf) * d + 12 * (c - 1) * ds(2)
            + 3 * c * cs * ds(-2, ph)                      # E1: printed sin(π − 2x)
            + 6 * cs * (2 - c) * ds(2, ph) - 3 * c * ds(4)
            + 3 * cs * (c - 1) * ds(4, ph) - c * cs * ds(6, ph)) / 48
    w[3] = (3 * (8 * c + 12) * d + 3 * (7 * c + 8) * ds(2) + 3 * (2 * c + 1) * ds(4)
            + c * ds(6)) / 96
    w[4] = -(3 * (c + 4) * dc(2) + 3 * (c + 1) * dc(4) + c * dc(6)) / 96
    w[5] = (12 * d + 3 * c * ds(2) - 3 * ds(4) - c * ds(6)) / 96
    w[6] = (3 * (c - 4) * dc(2) - 3 * (c - 1) * dc(4) + c * dc(6)) / 96
    w[7] = (3 * (-8 * c + 12) * d - 3 * (-7 * c + 8) * ds(2) + 3 * (-2 * c + 1) * ds(4)
            + c * ds(6)) / 96
    w[8] = (4 * (2 + c) * d + 4 * (1 + c) * ds(2) + c * ds(4)) / 16
    c2x, c2y = np.cos(2 * x), np.cos(2 * y)   # w10, w13 and w15 are printed as products
    w[9] = (c2x - c2y) * (2 + c * (c2x + c2y)) / 8
    w[10] = (4 * (2 - c) * d + 4 * (c - 1) * ds(2) - c * ds(4)) / 16
    w[11] = ((36 + 24 * c) * d + 3 * (8 + 7 * c) * ds(2) + 3 * (1 + 2 * c) * ds(4)
             + c * ds(6)) / 96
    w[12] = ((c2x - c2y) * (6 + 2 * c + 3 * (1 + c) * (c2x + c2y)
                            + c * (np.cos(4 * x) + np.cos(4 * y))
                            + c * np.cos(2 * (x - y)) + c * np.cos(2 * (x + y)))) / 48
    w[13] = (12 * d + 3 * c * ds(2) - 3 * ds(4) - c * ds(6)) / 96
    w[14] = (6 * c * (c2x**2 - c2y**2) + 3 * (c - 4) * dc(2) + 3 * dc(4) + c * dc(6)) / 96
    w[15] = ((36 - 24 * c) * d + 3 * (7 * c - 8) * ds(2) - 3 * (2 * c - 1) * ds(4)
             + c * ds(6)) / 96
    # E3: odd moments, needed once κ ≠ 0 breaks the θ → θ + π symmetry of the regions
    w[16] = (60 * (2 + c) * ds(1) + 20 * c * ds(3)
             + cs * (2 + c) * (10 * ds(3, ph) + 30 * ds(1, ph))
             + c * cs * (6 * ds(5, ph) + 30 * ds(1, -ph))) / 120
    w[17] = -(60 * (2 - c) * dc(1) + 20 * c * dc(3)
              + cs * (2 - c) * (10 * dc(3, ph) - 30 * dc(1, ph))
              + c * cs * (6 * dc(5, ph) + 30 * dc(1, -ph))) / 120
    w[18] = ((90 + 60 * c) * ds(1) + (10 + 15 * c) * ds(3) + 3 * c * ds(5)) / 120
    w[19] = -(30 * dc(1) + (10 + 5 * c) * dc(3) + 3 * c * dc(5)) / 120
    w[20] = (30 * ds(1) + (5 * c - 10) * ds(3) - 3 * c * ds(5)) / 120
    w[21] = -((90 - 60 * c) * dc(1) + (15 * c - 10) * dc(3) - 3 * c * dc(5)) / 120
    return w


@dataclass(frozen=True)
class Coefficients:
    """Coefficients of the closed form on given regions (batch axes first).

    σ_αβ = a(ν)[P_αβ + Q_αβmn ε_mn + R_βj ε_αj + S_αβsj ε_sj + U_αβφ κ_φ]   (2.13) + E3
    μ_α  = a(ν)[Pc_α + Gc_αqr ε_qr + T_αψ κ_ψ]                             (2.14) + E3

    P (..., 2, 2) N; Q, S (..., 2, 2, 2, 2) N; R (..., 2, 2) N (printed R_αβj,
    which does not depend on α: E2); U (..., 2, 2, 2) N·m; Pc (..., 2) N·m;
    Gc (..., 2, 2, 2) N·m; T (..., 2, 2) N·m².
    U, Pc and Gc are absent from the paper (E3): they vanish when the regions
    are symmetric under θ → θ + π, i.e. always when κ = 0.
    """

    P: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    S: np.ndarray
    U: np.ndarray
    T: np.ndarray
    Pc: np.ndarray
    Gc: np.ndarray


def coefficients(p: ModelParams, bounds: np.ndarray, modes: np.ndarray) -> Coefficients:
    """P, Q, R, S, T of the Appendix (and U, Pc, Gc of E3) on mode intervals.

    bounds (..., K+1): sorted interval ends (rad from m); modes (..., K) codes.
    The paper's sums over i = 1..x of a_i…e_i are sums over intervals:
    contact (a_i–d_i) carries the normal terms, GS+ (a_i–b_i) and GS− (b_i–c_i)
    the ±μ terms, MS (c_i–d_i) the k^t terms.

    Non-affine closure (ModelParams alpha_n, alpha_t): σ and μ are linear in
    the spring elongations kn α_n Δu^n and kt α_t Δu^t (the ±μ|f^n| of gross
    slip included), so every kn of Q and Gc becomes α_n kn and every kt of
    R, S, T, U and Gc becomes α_t kt (:attr:`ModelParams.kn_eff`, ``kt_eff``);
    P and Pc (the initial force) and the k_GS, k_MS of T (the rolling moments
    (2.11)–(2.12)) are unchanged. α = 1: the paper's coefficients bit for bit.
    """
    w = w_functions(p, bounds)                             # (22, ..., K)
    contact = (modes != NC).astype(float)
    micro = (modes == MS).astype(float)
    gross = ((modes == GS_PLUS) | (modes == GS_MINUS)).astype(float)
    sg = np.where(modes == GS_PLUS, 1.0, 0.0) - np.where(modes == GS_MINUS, 1.0, 0.0)

    def total(mask, idx):  # Σ_intervals mask · w_idx  -> (len(idx), ...)
        return np.einsum("i...k,...k->i...", w[list(idx)], mask)

    W, eW, B4, eB4, S4, B3 = _basis(p.m_angle)
    m, mp = m_frame(p.m_angle)

    f_n = total(contact, range(0, 3))
    f_t = -p.mu * total(sg, range(0, 3))                    # (w(b,c) − w(a,b)) μ
    P = p.f_initial / np.pi * (np.einsum("k...,kab->...ab", f_n, W)
                               + np.einsum("k...,kab->...ab", f_t, eW))
    q_n = total(contact, range(3, 8))
    q_t = -p.mu * total(sg, range(3, 8))
    Q = 2 * p.R * p.kn_eff / np.pi * (np.einsum("k...,kabmn->...abmn", q_n, B4)
                                  + np.einsum("k...,kabmn->...abmn", q_t, eB4))
    r = total(micro, range(8, 11))
    R = 2 * p.R * p.kt_eff / np.pi * np.einsum("k...,kjb->...bj", r, W)   # R_βj (E2)
    S = -2 * p.R * p.kt_eff / np.pi * np.einsum("k...,kabsj->...absj", total(micro, range(11, 16)), S4)
    t_gs, t_ms = total(gross, range(8, 11)), total(micro, range(8, 11))
    T = 2 * p.R / np.pi * np.einsum("k...,kap->...ap",
                                    p.k_gs * t_gs + (p.k_ms + p.R**2 * p.kt_eff) * t_ms, W)

    # E3: odd moments. n_a n_b n_c = Σ_k c^(3-k) s^k B3[k]; n = c m + s m⊥
    C_ms = np.einsum("k...,kabc->...abc", total(micro, range(18, 22)), B3)
    C_sg = np.einsum("k...,kabc->...abc", total(sg, range(18, 22)), B3)
    lin_sg = total(sg, range(16, 18))
    U = -2 * p.R**2 * p.kt_eff / np.pi * np.einsum("sa,...fsb->...abf", EPS, C_ms)
    Gc = (-2 * p.R**2 * p.kt_eff / np.pi * np.einsum("sq,...rsa->...aqr", EPS, C_ms)
          + 2 * p.R**2 * p.kn_eff * p.mu / np.pi * C_sg)
    Pc = p.R * p.mu * p.f_initial / np.pi * (lin_sg[0][..., None] * m + lin_sg[1][..., None] * mp)
    return Coefficients(P, Q, R, S, U, T, Pc, Gc)


@lru_cache(maxsize=32)
def _basis(m_angle: float):
    """Constant tensors for a direction m (cached):

    W (3, 2, 2) of the Appendix; eW[k] = e_sα3 W_sβk; B4 (5, 2, 2, 2, 2) with
    n_α n_β n_m n_n = Σ_k c^(4−k) s^k B4[k]; eB4[k] = e_sα3 B4[k]_sβmn; S4 (5, …)
    the tensors multiplying w12 … w16 in S as printed; B3 (4, 2, 2, 2) with
    n_a n_b n_c = Σ_k c^(3−k) s^k B3[k].
    """
    W = w_tensors(m_angle)
    W1, W2, W3 = W
    o = lambda a, b: np.einsum("ab,mn->abmn", a, b)  # noqa: E731
    B4 = np.stack([o(W1, W1), o(W1, W2) + o(W2, W1), o(W1, W3) + o(W2, W2) + o(W3, W1),
                   o(W2, W3) + o(W3, W2), o(W3, W3)])
    eW = np.einsum("sa,ksb->kab", EPS, W)
    eB4 = np.einsum("sa,ksbmn->kabmn", EPS, B4)
    m, mp = m_frame(m_angle)
    out = (W, eW, B4, eB4, _s_tensors(W1, W3), _cubic_basis(m, mp))
    for a in out:          # cached: shared by every caller, so read-only
        a.flags.writeable = False
    return out


def _s_tensors(W1, W3):
    """The tensors of S_αβsj as printed (multiplying w12 … w16), shape (5, 2, 2, 2, 2)."""
    d = DELTA
    t12 = np.einsum("ab,sj->absj", W1, W1)
    t13 = (np.einsum("ha,hb,sj->absj", EPS, W1, W1) + np.einsum("hs,ab,hj->absj", EPS, W1, W1)
           + np.einsum("hb,ah,sj->absj", EPS, W1, W1) + np.einsum("hj,ab,sh->absj", EPS, W1, W1))
    t14 = (np.einsum("jb,sa->absj", W1, d) + np.einsum("js,ba->absj", W1, d)
           + np.einsum("sb,ja->absj", W1, d) + np.einsum("ab,js->absj", W1, d)
           + np.einsum("aj,bs->absj", W1, d) + np.einsum("as,bj->absj", W1, d) - 6 * t12)
    t15 = (np.einsum("hb,jh,sa->absj", EPS, W1, W3) + np.einsum("hj,hb,sa->absj", EPS, W1, W3)
           + np.einsum("ha,sh,jb->absj", EPS, W1, W3) + np.einsum("hs,ha,jb->absj", EPS, W1, W3))
    t16 = (t12 + np.einsum("jb,sa->absj", d, d) - np.einsum("jb,sa->absj", W1, d)
           - np.einsum("jb,as->absj", d, W1))
    return np.stack([t12, t13, t14, t15, t16])


def _cubic_basis(m, mp):
    """B3[k]: the symmetric sums of m⊗m⊗m with k factors m⊥ (k = 0…3)."""
    o = lambda a, b, c: np.einsum("a,b,c->abc", a, b, c)  # noqa: E731
    return np.stack([o(m, m, m), o(m, m, mp) + o(m, mp, m) + o(mp, m, m),
                     o(m, mp, mp) + o(mp, m, mp) + o(mp, mp, m), o(mp, mp, mp)])
