"""Stage 2 → 3 of the biaxial test: the evolution of the shear band.

Past bifurcation the outside is rigid; the band mode ``ω̇ = Ω e^{αy} cos k y``
on ``|y| ≤ d_b`` (:func:`continuum._band.eigenmode`) is applied increment by
increment with its amplitude set by the prescribed band-centre shear
increment (equivalently by ΔV2*, which is recorded); strain, curvature,
rotation and void ratio are accumulated on a y-grid across the band, and the
band thickness ``D = π/k`` (reading "half"; ``2π/k`` for "full") is updated
from the band-centre state each increment (method and its open points:
docs/band-method.md).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from . import _band
from ._homogeneous import effective_blocks
from ._tensors import EPS
from ._void_ratio import void_ratio, void_ratio_gradient

__all__ = ["band_stage"]


class _Centre(NamedTuple):
    """The evaluated state at the band centre (y = 0)."""

    eps: np.ndarray      # Cosserat strain ε = H + e ω (2, 2)
    kappa: np.ndarray    # curvature κ (2,), 1/m
    nu: float            # void ratio
    state: Any           # the material's evaluated state (σ, μ, tangent)
    char: _band.Characteristic  # of (3.5) at the band angle


class _BandFields:
    """The fields on the y-grid across the band (m, centre at index ``ic``),
    accumulated since the bifurcation: ``dU`` = V' = du/dy (n, 2); rotation
    ``theta_p`` (n,), the Cosserat rotation ω (the particles', θ_p), rad;
    ``dom`` = dω/dy (n,), 1/m; ``u`` (n, 2), m, displacement
    relative to the centre; ``V`` (2,), m, the motion of the y > 0 block
    relative to the y < 0 block.  ``sn``, ``eb``: band normal and direction."""

    def __init__(self, y, ic: int, th_b: float, eps0, nu0: float, nu_form: str, d: float):
        self.y, self.ic, self.d = y, ic, d
        self.sn = _band.band_normal(th_b)
        self.eb = _band.band_direction(th_b)
        self.eps0, self.nu0, self.nu_form = eps0, nu0, nu_form
        self.dU = np.zeros((y.size, 2))
        self.theta_p = np.zeros(y.size)
        self.dom = np.zeros(y.size)
        self.u = np.zeros((y.size, 2))
        self.V = np.zeros(2)

    def gradient(self, dUy):
        """H = H_bif + u'⊗s (additive displacement gradient) for V' = ``dUy`` (..., 2)."""
        return self.eps0 + dUy[..., :, None] * self.sn

    def nu(self, dUy):
        """The same ν(H) as in the homogeneous stage, so that the band stage
        starts from the very tangent that detected the onset."""
        return void_ratio(self.nu0, self.gradient(dUy), self.nu_form)

    def centre_strain(self):
        """(H, ε, κ) at the band centre."""
        H = self.eps0 + np.outer(self.dU[self.ic], self.sn)
        return H, H + EPS * self.theta_p[self.ic], self.sn * self.dom[self.ic]

    def advance(self, Om: float, w, dw, dVshape, Vunit):
        """Add the band mode of amplitude ``Om`` (ω̇ = Om w, ω̇' = Om dw,
        V' = Om dVshape, ΔV* = Om Vunit); return ΔV*."""
        dUp = Om * dVshape
        self.dU += dUp
        self.theta_p += Om * w
        self.dom += Om * dw
        y = self.y
        du = np.concatenate([[np.zeros(2)],
                             np.cumsum(0.5 * (dUp[1:] + dUp[:-1]) * np.diff(y)[:, None], 0)])
        self.u += du - du[self.ic]
        dV = Om * Vunit
        self.V += dV
        return dV

    def row(self, step: int, gamma: float, D: float, D_full: float, c: _Centre) -> dict:
        """One row of ``BiaxialResult.band``: thickness ``D`` (m, capped) and
        ``D_full`` (uncapped), band-centre shear ``gamma``, state ``c``."""
        d, y, ic, eb, sn, dU, V = self.d, self.y, self.ic, self.eb, self.sn, self.dU, self.V
        d_b = 0.5 * D
        inside = np.abs(y) <= d_b if np.isfinite(d_b) else np.zeros(y.shape, bool)
        nu_y = self.nu(dU)
        sig, ch, eps_c, kap_c = c.state.sigma, c.char, c.eps, c.kappa
        gsign = 1.0 if (self.u[-1] - self.u[0]) @ eb >= 0 else -1.0   # report the shear as positive
        return {"increment": step, "shear": gamma, "shear_signed": gsign * gamma,
                "thickness": D, "thickness_d": D / d, "thickness_uncapped_d": D_full / d,
                "nu_centre": c.nu,
                "nu_band_mean": float(np.mean(nu_y[inside])) if inside.any() else np.nan,
                "V1_star": float(V[0]), "V2_star": float(V[1]),
                "slip": float(V @ eb), "opening": float(V @ sn),
                "shear_band_mean": float(np.mean(dU[inside] @ eb)) if inside.any() else np.nan,
                "theta_p_centre": float(self.theta_p[ic]),
                "sigma11": float(sig[0, 0]), "sigma22": float(sig[1, 1]),
                "sigma12": float(sig[0, 1]), "sigma21": float(sig[1, 0]),
                "couple1": float(c.state.couple[0]), "couple2": float(c.state.couple[1]),
                "eps11": float(eps_c[0, 0]), "eps22": float(eps_c[1, 1]),
                "eps12": float(eps_c[0, 1]), "eps21": float(eps_c[1, 0]),
                "kappa1": float(kap_c[0]), "kappa2": float(kap_c[1]),
                "a2": float(ch.a2), "a1": float(ch.a1), "a0": float(ch.a0), "disc": float(ch.disc),
                "alpha": float(ch.alpha), "k": float(ch.k), "b1": float(ch.b[0]),
                "b2": float(ch.b[1]), "dV1_star": np.nan, "dV2_star": np.nan, "Omega": np.nan}

    def profile(self, step: int, gamma: float, D: float) -> list:
        """The rows of ``BiaxialResult.profiles`` of this state (thickness ``D``, m)."""
        d, y, dU, u, sn, eb = self.d, self.y, self.dU, self.u, self.sn, self.eb
        return pd.DataFrame({
            "increment": step, "shear": gamma, "y": y, "y_d": y / d, "theta_p": self.theta_p,
            "kappa": self.dom, "shear_strain": dU @ eb, "normal_strain": dU @ sn,
            "u_t": u @ eb, "u_n": u @ sn, "nu": self.nu(dU), "thickness_d": D / d}).to_dict("records")


def _mode_integrals(ch, d_b, reading, n=2001):
    """Shape of the band mode on [−d_b, d_b] and ∫ω̇ dy, ∫ω̇' dy (unit Ω)."""
    yy = np.linspace(-d_b, d_b, n)
    w, dw, _ = _band.eigenmode(ch, yy, d_b, reading)
    return np.trapezoid(w, yy), np.trapezoid(dw, yy)



def band_increments(s) -> int:
    """The most increments of the band stage: band-centre shear ``s.d_gamma``
    each (the last one shorter) to ``s.max_band_shear``; it ends earlier
    when the band mode is lost.

    >>> from continuum import BiaxialSettings
    >>> band_increments(BiaxialSettings()), band_increments(BiaxialSettings(max_band_shear=0.005))
    (400, 3)
    """
    return int(math.ceil(s.max_band_shear / s.d_gamma - 1e-9))


def band_stage(mat, params, s, onset, th_b, progress=None):
    """Post-bifurcation increments (docs/band-method.md, steps 1–7).

    ``onset``: the refined onset state (``_state`` = (ε, ν)); ``th_b`` (rad):
    the band angle; ``progress``: None or ``progress("band", done, total,
    shear=...)`` after every increment, ``total`` = :func:`band_increments`,
    and once more with ``total = done`` when the stage ends.  Returns
    ``(band, profiles, final)``: the DataFrames of ``BiaxialResult`` and the
    last state with a band mode, ``{"reason", "eps", "kappa", "nu"}``.
    """
    total = band_increments(s)
    d = 2.0 * params.R
    cap = s.max_thickness_d * d
    ymax = 0.5 * cap
    ny = int(round(ymax / (s.dy_d * d)))
    y = np.linspace(-ymax, ymax, 2 * ny + 1)
    eps0, nu_bif = onset["_state"]
    f = _BandFields(y, ny, th_b, eps0, params.nu0, s.nu_form, d)
    ic, sn, eb = f.ic, f.sn, f.eb
    rows, prof = [], []
    targets = sorted(set(float(t) for t in s.profile_shears if t <= s.max_band_shear)
                     | {float(s.max_band_shear)})
    reason = "max_band_shear"
    gamma = 0.0
    step = 0
    sense = 0.0
    last_ok = (eps0, np.zeros(2), nu_bif)
    while True:
        H_c, eps_c, kap_c = f.centre_strain()
        nu_c = float(f.nu(f.dU[ic]))
        try:
            st = mat.evaluate(eps_c, kap_c, nu_c)
        except ValueError as exc:   # ν out of the range of (2.16)
            reason = f"void ratio out of range at the band centre: {exc}"
            break
        last_ok = (eps_c, kap_c, nu_c)
        dnu = void_ratio_gradient(params.nu0, H_c, s.nu_form)
        L, K, G, Hh = effective_blocks(st, dnu, s.nu_in_tangent)
        ch = _band.characteristic(_band.a_coefficients(L, K, G, Hh, st.sigma, th_b))
        disc = float(ch.disc)
        D_full = float(_band.band_thickness(ch.k, s.reading)) if disc < 0 else np.inf
        D = min(D_full, cap)
        if disc >= 0 and step > 0:
            D = D_full = np.nan     # no band mode at this state (recorded, then stop)
        d_b = 0.5 * D
        rows.append(f.row(step, gamma, D, D_full, _Centre(eps_c, kap_c, nu_c, st, ch)))
        if s.shooting_check:
            H_y = f.gradient(f.dU)
            rows[-1]["thickness_shooting_d"] = _shooting_thickness(
                mat, params, s, th_b, y, ic, H_y + EPS * f.theta_p[:, None, None],
                f.dom[:, None] * sn, f.nu(f.dU), H_y) / d
        if step == 0 or (targets and gamma >= targets[0] - 1e-9):
            prof.extend(f.profile(step, gamma, D))
            while targets and gamma >= targets[0] - 1e-9:
                targets.pop(0)
        if gamma >= s.max_band_shear - 1e-12:
            break
        if disc >= 0 and step > 0:
            reason = "mode lost (disc >= 0)"
            break
        # mode shape; amplitude from the prescribed centre shear increment, with the
        # sense fixed by the prescribed compression of the rigid blocks (ΔV2* < 0)
        w, dw, dVshape = _band.eigenmode(ch, y, d_b, s.reading)
        I0, I1 = _mode_integrals(ch, d_b, s.reading)
        Vunit = -(np.asarray(ch.b) * I0 + np.asarray(ch.c) * I1)      # ΔV* per unit Ω
        g0 = float(eb @ dVshape[ic])                                  # Δγ(0) per unit Ω
        if not (np.isfinite(g0) and g0 != 0.0 and np.isfinite(Vunit[1]) and Vunit[1] != 0.0):
            reason = "degenerate mode"
            break
        # V* is the motion of the y > 0 block relative to the y < 0 block; the
        # y > 0 block is the upper one when s2 > 0.  Compression (V2* prescribed):
        # the upper block moves down, i.e. sign(ΔV2*) = −sign(s2), every increment.
        sense_now = -np.sign(Vunit[1] * sn[1]) * np.sign(g0)
        if sense == 0.0:
            sense = sense_now
        elif sense_now != sense:
            reason = "shear sense reversed (the prescribed compression would unload the band)"
            break
        dgam = min(s.d_gamma, s.max_band_shear - gamma)
        Om = sense * dgam / g0
        dV = f.advance(Om, w, dw, dVshape, Vunit)
        rows[-1]["dV1_star"], rows[-1]["dV2_star"], rows[-1]["Omega"] = float(dV[0]), float(dV[1]), float(Om)
        gamma += dgam
        step += 1
        if progress is not None:
            progress("band", step, total, shear=gamma)
    if prof and prof[-1]["increment"] != step:   # always keep the last state's profile
        prof.extend(f.profile(step, gamma, rows[-1]["thickness"] if rows else np.inf))
    final = {"reason": reason, "eps": last_ok[0], "kappa": last_ok[1], "nu": last_ok[2]}
    if progress is not None:
        progress("band", step, step, shear=gamma)
    band = pd.DataFrame(rows)
    profiles = pd.DataFrame(prof)
    return band, profiles, final


def _expm2(A, h):
    """exp(A h) for a batch of 2×2 real matrices (closed form), shape (..., 2, 2)."""
    tr = A[..., 0, 0] + A[..., 1, 1]
    det = A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]
    mu = np.sqrt((0.25 * tr**2 - det).astype(complex))
    x = mu * h
    small = np.abs(x) < 1e-8
    sinc = np.where(small, h * (1 + x**2 / 6), np.sinh(x) / np.where(small, 1.0, mu))
    cosh = np.cosh(x)
    N = A - 0.5 * tr[..., None, None] * np.eye(2)
    out = np.exp(0.5 * tr * h)[..., None, None] * (cosh[..., None, None] * np.eye(2)
                                                     + sinc[..., None, None] * N)
    return out.real


def _prefix_products(T):
    """Cumulative products P_j = T_j ⋯ T_1 (batched, log-depth scan; no per-cell loop)."""
    P = T.copy()
    n = P.shape[0]
    off = 1
    while off < n:
        P[off:] = P[off:] @ P[:-off]
        off *= 2
    return P


def _shooting_thickness(mat, params, s, th_b, y, ic, eps_y, kap_y, nu_y, H_y):
    """The method's "exact variant" (docs/band-method.md): band thickness with y-dependent coefficients.

    Tangents at every grid point (one batched core call), the integrated (3.1)
    ``V' = −(b ω̇ + c ω̇')`` and the moment balance in first-order form
    ``ω̇' = (m − m1 ω̇)/a2``, ``m' = −(a0 ω̇ + q1 ω̇')`` with
    ``m1 = s·(G_·12 − G_·21) − r1·b``, ``q1 = −r2·c − s·(K_12· − K_21·)``,
    integrated cell by cell with exact 2×2 exponentials (coefficients averaged
    over the cell) from the centre (ω̇ = 1, ω̇' = 0) outward; D is the distance
    between the first zeros of ω̇ on either side (NaN if none on the grid).
    """
    st = mat.evaluate(eps_y, kap_y, nu_y)
    dnu = void_ratio_gradient(params.nu0, H_y, s.nu_form)
    L, K, G, Hh = effective_blocks(st, dnu, s.nu_in_tangent)
    coef = _band.a_coefficients(L, K, G, Hh, st.sigma, th_b)
    ch = _band.characteristic(coef)
    sn = _band.band_normal(th_b)
    gw = ((G[..., :, 0, 1] - G[..., :, 1, 0]) * sn).sum(-1)
    ks = ((K[..., 0, 1, :] - K[..., 1, 0, :]) * sn).sum(-1)
    m1 = gw - (coef.r1 * ch.b).sum(-1)
    q1 = -(coef.r2 * ch.c).sum(-1) - ks
    a2, a0 = ch.a2, ch.a0
    A = np.empty(y.shape + (2, 2))
    A[:, 0, 0] = -m1 / a2
    A[:, 0, 1] = 1.0 / a2
    A[:, 1, 0] = -a0 + q1 * m1 / a2
    A[:, 1, 1] = -q1 / a2
    Am = 0.5 * (A[1:] + A[:-1])           # cell (j, j+1)
    h = np.diff(y)
    x0 = np.array([1.0, m1[ic]])          # ω̇ = 1, ω̇' = 0 at the centre
    half = []
    for cells, hs in ((Am[ic:], h[ic:]), (Am[:ic][::-1], -h[:ic][::-1])):
        Pj = _prefix_products(_expm2(cells, hs))
        w = np.concatenate([[1.0], (Pj @ x0)[:, 0]])
        ypos = np.concatenate([[0.0], np.cumsum(np.abs(hs))])
        neg = np.nonzero(w <= 0)[0]
        if neg.size == 0:
            return np.nan
        j = neg[0]
        half.append(ypos[j - 1] + (ypos[j] - ypos[j - 1]) * w[j - 1] / (w[j - 1] - w[j]))
    return float(half[0] + half[1])
