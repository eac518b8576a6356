"""Stage 1 → 2 of the biaxial test: the homogeneous path and its bifurcation.

The homogeneous stage prescribes ε22 in increments (compression negative),
ε12 = ε21 = κ = 0, and solves ε11 by Newton on the tangent so that σ11 keeps
its initial value (:class:`Homogeneous`); ν follows the Appendix's last
formula (:mod:`continuum._void_ratio`).  At every increment the coefficients
(3.5) are built from the tangent (3.3)–(3.4), with ``∂σ/∂ν · ∂ν/∂ε`` added,
and the current stress, for band angles on a grid with a parabolic
refinement around the minimum; the Cosserat localisation condition
``disc < 0`` of the characteristic polynomial is tested
(:mod:`continuum._band`).  The first crossing is refined by bisection in ε22
(:func:`locate_bifurcation`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from . import _band
from ._void_ratio import void_ratio, void_ratio_gradient

__all__ = ["Homogeneous", "HomogeneousPath", "effective_blocks", "homogeneous_path",
           "homogeneous_increments", "locate_bifurcation"]


def effective_blocks(state, dnu_deps, include: bool):
    """L, K, G, H with the void-ratio feedback ∂(σ, μ)/∂ν ⊗ ∂ν/∂ε added."""
    L, G = state.L, state.G
    if include:
        L = L + state.dsigma_dnu[..., :, :, None, None] * dnu_deps[..., None, None, :, :]
        G = G + state.dcouple_dnu[..., :, None, None] * dnu_deps[..., None, :, :]
    return L, state.K, G, state.H


def _scan(L, K, G, H, sigma, theta):
    """Indicator disc/a2² (1/m²) on the angle grid, with parabolic refinement.

    Returns (indicator_min, theta_min, char_at_min).  Vectorised over theta.
    """
    ch = _band.characteristic(_band.a_coefficients(L, K, G, H, sigma, theta))
    with np.errstate(divide="ignore", invalid="ignore"):
        ind = ch.disc / ch.a2**2
    ind = np.where(np.isfinite(ind), ind, np.inf)
    j = int(np.argmin(ind))
    n = theta.size
    h = theta[1] - theta[0]
    fm, f0, fp = ind[(j - 1) % n], ind[j], ind[(j + 1) % n]
    den = fp - 2 * f0 + fm
    shift = 0.0
    if np.isfinite(den) and den > 0:
        shift = float(np.clip(-0.5 * h * (fp - fm) / den, -h, h))
    th = theta[j] + shift
    ch1 = _band.characteristic(_band.a_coefficients(L, K, G, H, sigma, th))
    with np.errstate(divide="ignore", invalid="ignore"):
        ind1 = float(ch1.disc / ch1.a2**2)
    if not (np.isfinite(ind1) and ind1 <= f0):
        th, ind1 = float(theta[j]), float(f0)
    return ind1, float(th), ind


def _at_angle(L, K, G, H, sigma, theta_b):
    ch = _band.characteristic(_band.a_coefficients(L, K, G, H, sigma, theta_b))
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(ch.disc / ch.a2**2), ch



class Homogeneous:
    """Mixed control σ11 = const by Newton on ε11 at prescribed ε22."""

    def __init__(self, mat, nu0, settings):
        self.mat, self.nu0, self.s = mat, nu0, settings
        st = mat.evaluate(np.zeros((2, 2)), np.zeros(2), nu0)
        self.sigma11_0 = float(st.sigma[0, 0])
        self.state0 = st
        self.newton_iterations = 0

    def solve(self, e22, e11_guess):
        s = self.s
        e11 = e11_guess
        target = self.sigma11_0
        for _ in range(60):
            H = np.diag([e11, e22])
            nu = float(void_ratio(self.nu0, H, s.nu_form))
            st = self.mat.evaluate(H, np.zeros(2), nu)
            res = float(st.sigma[0, 0]) - target
            dnu = void_ratio_gradient(self.nu0, H, s.nu_form)
            if abs(res) <= s.newton_rtol * abs(target):
                return e11, nu, st, dnu
            self.newton_iterations += 1
            deriv = float(st.L[0, 0, 0, 0] + st.dsigma_dnu[0, 0] * dnu[0, 0])
            e11 = e11 - res / deriv
        raise RuntimeError(f"mixed control did not converge at eps22 = {e22:.6g} "
                           f"(residual {res:.3g} N/m)")


@dataclass
class HomogeneousPath:
    """The homogeneous stage as computed by :func:`homogeneous_path`.

    history : one row per increment (the columns of ``BiaxialResult.history``)
    bifurcation_bracket : (ε22 before, ε22 at) the first ``disc < 0`` at the
        critical angle, or None
    onset_bracket : the same for the band that is followed (at the fixed band
        angle, if any), or None
    stop_reason : why the stage ended, if not at the onset
    scan_time : s spent in the band-angle scans
    """

    history: pd.DataFrame
    bifurcation_bracket: tuple | None
    onset_bracket: tuple | None
    stop_reason: str
    scan_time: float


def homogeneous_path(mat, hom: Homogeneous, s, theta, user_th, progress=None) -> HomogeneousPath:
    """Increments of ε22 by ``s.d_eps22`` from 0 until the onset of the band that
    is followed, ``s.eps22_limit`` or ν leaving the range of the coordination
    law (N of (2.16) outside [0, 6], or the jamming law unjammed or above 6:
    :func:`continuum.coordination_law`).

    ``theta`` (rad): the band-angle grid scanned for the critical angle;
    ``user_th`` (rad): the fixed band angle, or None (the band forms at the
    critical angle of the first bifurcation); ``progress``: None or
    ``progress("homogeneous", done, total, eps22=...)`` after every
    increment, ``total`` the increments to ``s.eps22_limit``
    (:func:`homogeneous_increments`), and once more with ``total = done``
    when the stage ends.
    """
    total = homogeneous_increments(s)
    rows = []
    stop_reason = "eps22_limit"
    t_scan = 0.0
    bif = None       # (e22_prev, e22_cur) bracketing the first crossing (critical angle)
    onset = None     # bracketing the crossing at the band angle actually used
    e11 = 0.0
    hist_e11 = []
    e22_prev = 0.0
    i = 0
    rows.append(_history_row(mat, 0.0, 0.0, hom.nu0, hom.state0, s, None, None, None))
    while True:
        i += 1
        e22 = i * s.d_eps22
        if e22 < s.eps22_limit:
            break
        # quadratic extrapolation of ε11(ε22) from the last three increments
        hist_e11.append(e11)
        if len(hist_e11) >= 3:
            guess = 3 * hist_e11[-1] - 3 * hist_e11[-2] + hist_e11[-3]
        elif len(hist_e11) == 2:
            guess = 2 * hist_e11[-1] - hist_e11[-2]
        else:
            guess = e11
        try:
            e11_new, nu, st, dnu = hom.solve(e22, guess)
        except ValueError as exc:   # ν left the range of the coordination law
            stop_reason = f"void ratio out of range at eps22 = {e22:.4g}: {exc}"
            break
        e11 = e11_new
        ts = time.perf_counter()
        L, K, G, H = effective_blocks(st, dnu, s.nu_in_tangent)
        ind, thm, _ = _scan(L, K, G, H, st.sigma, theta)
        ind_u = _at_angle(L, K, G, H, st.sigma, user_th)[0] if user_th is not None else None
        t_scan += time.perf_counter() - ts
        rows.append(_history_row(mat, e11, e22, nu, st, s, ind, thm, ind_u))
        if progress is not None:
            progress("homogeneous", i, total, eps22=e22)
        if bif is None and ind < 0:
            bif = (e22_prev, e22)
        if user_th is None and bif is not None:
            onset = bif
            break
        if user_th is not None and ind_u is not None and ind_u < 0:
            onset = (e22_prev, e22)
            if bif is None:      # the band angle lies between grid angles
                bif = onset
            break
        e22_prev = e22
    if progress is not None:
        progress("homogeneous", len(rows) - 1, len(rows) - 1, eps22=rows[-1]["eps22"])
    return HomogeneousPath(history=pd.DataFrame(rows), bifurcation_bracket=bif,
                           onset_bracket=onset, stop_reason=stop_reason, scan_time=t_scan)


def homogeneous_increments(s) -> int:
    """The most increments of the homogeneous stage: ε22 = i d_eps22 down to
    ``s.eps22_limit`` (it ends earlier at the onset of the band).

    >>> from continuum import BiaxialSettings
    >>> homogeneous_increments(BiaxialSettings()), homogeneous_increments(BiaxialSettings(d_eps22=-0.3))
    (2000, 1)
    """
    return int(math.floor(s.eps22_limit / s.d_eps22 + 1e-9))


def locate_bifurcation(hom: Homogeneous, path: HomogeneousPath, theta, user_th, s):
    """Refine the bifurcation (critical angle) and the onset at the band angle.

    Returns ``(bifurcation, critical, onset)``: the ``BiaxialResult.bifurcation``
    dict without the band-stage keys, and the refined states (dicts of
    :func:`_refine`, with ``_state`` = (ε, ν)) of the first bifurcation and of
    the onset of the band that is followed (each None if not found).
    """
    bif, onset = path.bifurcation_bracket, path.onset_bracket
    bifurcation = {"found": bif is not None, "sigma11_0": hom.sigma11_0,
                   "homogeneous_stop": "bifurcation" if onset is not None else path.stop_reason}
    crit = None
    if bif is not None:
        crit = _refine(hom, path.history, bif, theta, None, s)
        bifurcation.update({k: v for k, v in crit.items() if k != "_state"})
    onset_info = None
    if onset is not None:
        onset_info = crit if (user_th is None) else _refine(hom, path.history, onset, theta,
                                                            user_th, s)
        bifurcation["band_angle_deg"] = (bifurcation.get("theta_deg") if user_th is None
                                         else s.band_angle_deg)
        bifurcation["onset_eps22"] = onset_info["eps22"]
        bifurcation["onset_eps11"] = onset_info["eps11"]
        bifurcation["onset_nu"] = onset_info["nu"]
        bifurcation["onset_delta_nu"] = onset_info["nu"] - hom.nu0
    return bifurcation, crit, onset_info


def _history_row(mat, e11, e22, nu, st, s, ind, thm, ind_u):
    w = np.degrees(np.asarray(mat.mode_widths(st), dtype=float))
    sig = st.sigma
    row = {"eps11": e11, "eps22": e22, "sigma11": float(sig[0, 0]), "sigma22": float(sig[1, 1]),
           "sigma22_over_sigma11": float(sig[1, 1] / sig[0, 0]),
           "q_over_p": float((sig[0, 0] - sig[1, 1]) / (-sig[0, 0] - sig[1, 1])),
           "nu": nu, "N": float(mat.coordination_number(nu)), "N_active": float(mat.n_active(st, nu)),
           "width_NC_deg": w[0], "width_MS_deg": w[1], "width_GSp_deg": w[2], "width_GSm_deg": w[3],
           "indicator": np.nan if ind is None else ind,
           "theta_min_deg": np.nan if thm is None else math.degrees(thm),
           "indicator_band_angle": np.nan if ind_u is None else ind_u}
    return row


def _refine(hom, history, bracket, theta, user_th, s):
    """Bisection in ε22 on the indicator (critical angle, or at user_th)."""
    lo, hi = bracket  # indicator(lo) >= 0, indicator(hi) < 0
    h = history.set_index("eps22")
    e11_lo = float(h.loc[lo, "eps11"]) if lo in h.index else 0.0
    e11_hi = float(h.loc[hi, "eps11"])

    def evaluate(e22, guess):
        e11, nu, st, dnu = hom.solve(e22, guess)
        L, K, G, H = effective_blocks(st, dnu, s.nu_in_tangent)
        if user_th is None:
            ind, th, _ = _scan(L, K, G, H, st.sigma, theta)
        else:
            ind, th = _at_angle(L, K, G, H, st.sigma, user_th)[0], user_th
        return (e22, e11, nu, st, th, ind)

    best = None
    for _ in range(s.bisection_steps):
        mid = 0.5 * (lo + hi)
        state = evaluate(mid, e11_lo + (e11_hi - e11_lo) * (mid - lo) / (hi - lo))
        if state[-1] < 0:
            hi, e11_hi, best = mid, state[1], state
        else:
            lo, e11_lo = mid, state[1]
    if best is None:  # keep the bracket's upper end
        best = evaluate(hi, e11_hi)
    e22, e11, nu, st, th, ind = best
    sig = st.sigma
    return {"eps11": float(e11), "eps22": float(e22), "nu": float(nu),
            "delta_nu": float(nu - hom.nu0), "theta_deg": float(math.degrees(th)),
            "conjugate_theta_deg": float(180.0 - math.degrees(th)),
            "indicator": float(ind), "sigma11": float(sig[0, 0]), "sigma22": float(sig[1, 1]),
            "sigma22_over_sigma11": float(sig[1, 1] / sig[0, 0]),
            "_state": (np.diag([e11, e22]), nu)}
