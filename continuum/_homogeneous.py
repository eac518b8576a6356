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

Batched evaluation.  The model's σ, μ and tangent are functions of the
state (ε, κ, ν) alone, with no history variable, so the increments are
independent problems; only the Newton start of each (extrapolated from the
three previous ε11) links them.  The increments are solved in blocks of
:data:`BLOCK`, every Newton iteration one tangent call for the whole block,
and the block is re-solved from the starts its own solution gives until
every start agrees with the one of the increment-by-increment chain
(:func:`_solve_block`): the ε11 are that chain's to rounding, not merely
within the Newton tolerance of them.  The band-angle scans of a block are
one batched screening of the grid (the characteristic's numerators are
trigonometric polynomials in θb, fixed by 13 angles) with the least
re-evaluated directly (:func:`_scan`); its history rows are batched too.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from . import _band
from ._void_ratio import void_ratio, void_ratio_gradient

__all__ = ["BLOCK", "Homogeneous", "HomogeneousPath", "effective_blocks", "homogeneous_path",
           "homogeneous_increments", "locate_bifurcation"]

#: Increments of the homogeneous stage solved together (one tangent call per
#: Newton iteration for all of them); past the onset of the band the rest of
#: the last block is discarded.
BLOCK = 64

#: Degree of the numerators a_k det P (k = 2, 1, 0) of the characteristic
#: polynomial of (3.5) as trigonometric polynomials in the band angle θb: s =
#: (−sin θb, cos θb) enters P, A_α31, A_3η1 and A331 twice, A_α32, A_3η2 and
#: A332 once, so det P has degree 4, adj P degree 2, and a2 det P = A331 det P −
#: A_3η1·adj(P) A_α31 degree 6 (a1 det P 5, a0 det P 4).
_DEGREE = 6

#: 2 _DEGREE + 1 band angles (rad) that fix them (turned off the axes, where
#: symmetric states have their extremes).
_SAMPLES = 0.1234 + 2.0 * np.pi * np.arange(2 * _DEGREE + 1) / (2 * _DEGREE + 1)

#: Grid values of a scan within this many times their terms of the least are
#: evaluated again directly (:func:`_scan`).
_NEAR_LEAST = 1e-8

#: Most evaluations of one mixed-control Newton solve.
_NEWTON_ITERATIONS = 60

#: Two Newton starts closer than this many roundings of σ11(0), divided by
#: ∂σ11/∂ε11, lead after a Newton step to the same ε11 to rounding
#: (:func:`_solve_block`).
_START_ROUNDINGS = 1e4


def effective_blocks(state, dnu_deps, include: bool):
    """L, K, G, H with the void-ratio feedback ∂(σ, μ)/∂ν ⊗ ∂ν/∂ε added."""
    L, G = state.L, state.G
    if include:
        L = L + state.dsigma_dnu[..., :, :, None, None] * dnu_deps[..., None, None, :, :]
        G = G + state.dcouple_dnu[..., :, None, None] * dnu_deps[..., None, :, :]
    return L, state.K, G, state.H


def _indicator(coef):
    """The localisation indicator disc/a2² (1/m²) of the coefficients (3.5), +inf where
    it is not finite."""
    ch = _band.characteristic(coef)
    with np.errstate(divide="ignore", invalid="ignore"):
        ind = ch.disc / ch.a2**2
    return np.where(np.isfinite(ind), ind, np.inf)


def _trig_basis(theta):
    """1, cos kθ, sin kθ (k = 1 … :data:`_DEGREE`) at the angles ``theta`` (rad),
    shape (..., 2 _DEGREE + 1)."""
    k = np.arange(1, _DEGREE + 1)
    kt = np.asarray(theta, dtype=float)[..., None] * k
    return np.concatenate([np.ones(kt.shape[:-1] + (1,)), np.cos(kt), np.sin(kt)], -1)


def synthesis(theta):
    """W (m, 2 _DEGREE + 1): the values at the angles ``theta`` (rad, m of them)
    of the trigonometric polynomial of degree :data:`_DEGREE` whose values at
    :data:`_SAMPLES` are given: ``f(theta) = W @ f(_SAMPLES)`` for every such f."""
    return _trig_basis(theta) @ np.linalg.inv(_trig_basis(_SAMPLES))


def _screen(L, K, G, H, sigma, W):
    """disc/a2² (1/m²) of (3.5) on the band angles of ``W`` (:func:`synthesis`) for a
    stack of n states, and the size of its terms (a1² + 4|a2 a0|)/a2², shape (n, m):
    from the numerators a_k det P of the characteristic at :data:`_SAMPLES`,
    synthesised (exact up to rounding), disc/a2² = (N1² − 4 N2 N0)/N2² with
    N_k = a_k det P."""
    ch = _band.characteristic(_band.a_coefficients(L[:, None], K[:, None], G[:, None],
                                                   H[:, None], sigma[:, None], _SAMPLES))
    num = np.stack([ch.a2 * ch.detP, ch.a1 * ch.detP, ch.a0 * ch.detP])    # (3, n, samples)
    n2, n1, n0 = (num.reshape(-1, _SAMPLES.size) @ W.T).reshape(3, len(L), len(W))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ind = (n1 * n1 - 4 * n2 * n0) / (n2 * n2)
        terms = (n1 * n1 + 4 * np.abs(n2 * n0)) / (n2 * n2)
    return np.where(np.isfinite(ind), ind, np.inf), terms


def _scan(L, K, G, H, sigma, theta, W):
    """The least indicator disc/a2² (1/m²) over the band-angle grid ``theta`` (rad,
    evenly spaced; ``W`` its :func:`synthesis`), refined by a parabola through the
    least grid value and its neighbours, for a stack of n states.

    The grid is screened with :func:`_screen`; the grid values within
    :data:`_NEAR_LEAST` of the least (in units of their terms) and their
    neighbours are evaluated directly (:func:`continuum._band.a_coefficients`
    at those angles), and the least (the first of equal ones), its neighbours
    and the parabola are taken from these: the result is the direct
    evaluation's on the whole grid, as long as the screening's rounding stays
    below _NEAR_LEAST there (< 1e-12 of the terms along the paper's and the
    corrected model's paths).  Returns (indicator_min (n,), theta_min (n,), rad).
    """
    ind, terms = _screen(L, K, G, H, sigma, W)
    rows = np.arange(len(ind))
    j = np.argmin(ind, -1)
    with np.errstate(invalid="ignore"):
        near = ind <= (ind[rows, j] + _NEAR_LEAST * terms[rows, j])[:, None] + _NEAR_LEAST * terms
    s_idx, a_idx = np.nonzero(near | np.roll(near, 1, -1) | np.roll(near, -1, -1))
    direct = np.full(ind.shape, np.inf)
    direct[s_idx, a_idx] = _indicator(_band.a_coefficients(
        L[s_idx], K[s_idx], G[s_idx], H[s_idx], sigma[s_idx], theta[a_idx]))
    n = theta.size
    h = theta[1] - theta[0]
    j = np.argmin(np.where(near, direct, np.inf), -1)
    fm, f0, fp = (direct[rows, (j + d) % n] for d in (-1, 0, 1))
    den = fp - 2 * f0 + fm
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(np.isfinite(den) & (den > 0),
                         np.clip(-0.5 * h * (fp - fm) / den, -h, h), 0.0)
    th = theta[j] + shift
    ind1 = _indicator(_band.a_coefficients(L, K, G, H, sigma, th))
    keep = np.isfinite(ind1) & (ind1 <= f0)
    return np.where(keep, ind1, f0), np.where(keep, th, theta[j])


def _at_angle(L, K, G, H, sigma, theta_b):
    """The indicator disc/a2² (1/m²) of a stack of states at the band angle θb (rad)."""
    return _indicator(_band.a_coefficients(L, K, G, H, sigma, theta_b))


def _gradient(e11, e22):
    """H = diag(ε11, ε22), shape (n, 2, 2)."""
    H = np.zeros(np.shape(e11) + (2, 2))
    H[..., 0, 0], H[..., 1, 1] = e11, e22
    return H


def _dsigma11(st, dnu):
    """dσ11/dε11 at fixed ε22 (N/m): ∂σ11/∂ε11 + ∂σ11/∂ν ∂ν/∂ε11, of states (n,)."""
    return st.L[:, 0, 0, 0, 0] + st.dsigma_dnu[:, 0, 0] * dnu[:, 0, 0]


class Homogeneous:
    """Mixed control σ11 = const by Newton on ε11 at prescribed ε22."""

    def __init__(self, mat, nu0, settings):
        self.mat, self.nu0, self.s = mat, nu0, settings
        st = mat.evaluate(np.zeros((1, 2, 2)), np.zeros((1, 2)), np.full(1, nu0))
        self.sigma11_0 = float(st.sigma[0, 0, 0])
        self.state0 = st
        self.newton_iterations = 0

    def newton(self, e22, guess, admissible=None):
        """Newton on ε11 from ``guess`` at each ε22 (arrays (n,)), all at once.

        Each state's iterates are those of the one-state Newton: stop where
        |σ11 − σ11(0)| ≤ newton_rtol |σ11(0)|, else ε11 −= residual/(∂σ11/∂ε11
        + ∂σ11/∂ν ∂ν/∂ε11), at most 60 evaluations.  ``admissible(eps, nu)``
        (bool (n,)): where the material accepts the states; an iterate outside
        it stops its state, not converged (and the material is given ε = 0, ν0
        in its place); None: the material's own error is raised.  Returns
        (e11, nu, state, dnu, steps, ok, residual): the last iterates, the
        material's states and ∂ν/∂H there, the Newton steps, which converged,
        and the last residuals σ11 − σ11(0) (N/m).
        """
        s = self.s
        e22 = np.asarray(e22, dtype=float)
        e11 = np.array(guess, dtype=float)
        tol = s.newton_rtol * abs(self.sigma11_0)
        done = np.zeros(e11.shape, bool)
        failed = np.zeros(e11.shape, bool)
        steps = np.zeros(e11.shape, int)
        for _ in range(_NEWTON_ITERATIONS):
            H = _gradient(e11, e22)
            with np.errstate(invalid="ignore", over="ignore"):
                nu = void_ratio(self.nu0, H, s.nu_form)
            if admissible is not None:
                failed |= ~done & ~admissible(H, nu)
            st = self.mat.evaluate(np.where(failed[:, None, None], 0.0, H),
                                   np.zeros(e11.shape + (2,)), np.where(failed, self.nu0, nu))
            res = st.sigma[:, 0, 0] - self.sigma11_0
            dnu = void_ratio_gradient(self.nu0, H, s.nu_form)
            done |= ~failed & (np.abs(res) <= tol)
            active = ~done & ~failed
            if not active.any():
                break
            steps += active
            deriv = _dsigma11(st, dnu)
            with np.errstate(divide="ignore", invalid="ignore"):
                e11 = np.where(active, e11 - res / deriv, e11)
        return e11, nu, st, dnu, steps, done, res

    def solve(self, e22, guess):
        """ε11 at each ε22 (n,) from ``guess`` (n,): (e11, nu, state, dnu), the
        states a stack of n.  The material's ValueError (ν out of the range of
        the coordination law) passes through; RuntimeError if Newton does not
        converge."""
        e22 = np.asarray(e22, dtype=float)
        e11, nu, st, dnu, steps, ok, res = self.newton(e22, guess)
        self.newton_iterations += int(steps.sum())
        if not ok.all():
            k = int(np.argmin(ok))
            raise RuntimeError(f"mixed control did not converge at eps22 = {e22[k]:.6g} "
                               f"(residual {res[k]:.3g} N/m)")
        return e11, nu, st, dnu


def _guesses(tail, values, first):
    """The Newton starts of increments first, first + 1, … given ε11 ``values``
    (n,) of those increments and ``tail``, the ε11 of the (up to three)
    increments before ``first`` (increment 0 is ε = 0): the quadratic
    extrapolation 3e₋₁ − 3e₋₂ + e₋₃ of the three increments before, 2e₋₁ − e₋₂
    at the second, e₋₁ at the first."""
    seq = np.concatenate([tail, values[:-1]])
    k = len(tail) + np.arange(values.size)          # seq[k - 1]: the increment before
    i = first + np.arange(values.size)
    e1, e2, e3 = seq[k - 1], seq[np.maximum(k - 2, 0)], seq[np.maximum(k - 3, 0)]
    return np.where(i >= 3, 3 * e1 - 3 * e2 + e3, np.where(i == 2, 2 * e1 - e2, e1))


def _predict(tail, n):
    """A first ε11 for the next n increments: the parabola through the last three
    (constant while fewer are known)."""
    if len(tail) < 3:
        return np.full(n, tail[-1])
    e1, e2, e3 = tail[-1], tail[-2], tail[-3]
    t = np.arange(1, n + 1)
    return e1 + t * (e1 - e2) + 0.5 * t * (t + 1) * (e1 - 2 * e2 + e3)


class _Block(NamedTuple):
    """Increments first … first + n − 1 of the homogeneous stage, solved
    (:func:`_solve_block`): the first ``final`` are the chain's."""

    e11: np.ndarray       # (n,)
    nu: np.ndarray        # (n,) void ratio
    state: Any            # the material's states there (a stack of n)
    dnu: np.ndarray       # (n, 2, 2) ∂ν/∂H
    steps: np.ndarray     # (n,) Newton steps
    final: int
    refused: float | None  # the start of increment first + final if the material
    #                        refuses an iterate of it or its Newton does not converge


def _solve_block(hom, first, e22, tail) -> _Block:
    """ε11 of increments first … first + n − 1 (at ``e22``, (n,)) as the increment-by-
    increment chain gives them: Newton on each from :func:`_guesses` of the ε11
    before it (``tail``: the last three before ``first``).

    Sweeps: every increment is solved at once from the starts built on the
    previous sweep's ε11 (:func:`_predict` at first).  A result depends on its
    start alone, after a Newton step only at second order (ε11 − root ∝
    (start − root)²) and through the rounding of σ11, which fixes the root
    only to ~ε|σ11|/(dσ11/dε11); so an increment is final once its start
    agrees with the one built on this sweep's results for the increments
    before it, to :data:`_START_ROUNDINGS` such roundings if Newton stepped,
    exactly if it kept its start.  The first increment not final always is,
    so every sweep fixes at least one; the final ones are solved again from
    the same starts, so the last sweep's states are those of every increment.
    """
    n = e22.size
    v = _predict(tail, n)
    done = 0
    rounding = _START_ROUNDINGS * np.finfo(float).eps * abs(hom.sigma11_0)
    while True:
        g = _guesses(tail, v, first)
        e11, nu, st, dnu, steps, ok, _ = hom.newton(e22, g, hom.mat.admissible)
        v = np.where(ok, e11, v)
        start = _guesses(tail, v, first)
        with np.errstate(divide="ignore", invalid="ignore"):
            near = np.abs(start - g) * np.abs(_dsigma11(st, dnu)) <= rounding
        final = np.where(steps > 0, near, start == g)
        final[:done + 1] = True     # their starts are built on final values alone
        done = int(np.argmin(final)) if not final.all() else n
        if not ok[:done].all():
            bad = int(np.argmin(ok[:done]))
            return _Block(v, nu, st, dnu, steps, bad, float(g[bad]))
        if done == n:
            return _Block(v, nu, st, dnu, steps, n, None)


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
    when the stage ends.  The increments are solved and scanned in blocks of
    :data:`BLOCK` (module docstring).
    """
    total = homogeneous_increments(s)
    W = synthesis(theta)
    blocks = [_history_columns(mat, np.zeros(1), np.zeros(1), np.full(1, hom.nu0), hom.state0,
                               np.full(1, np.nan), np.full(1, np.nan), np.full(1, np.nan))]
    stop_reason = "eps22_limit"
    t_scan = 0.0
    bif = None       # (e22_prev, e22_cur) bracketing the first crossing (critical angle)
    onset = None     # bracketing the crossing at the band angle actually used
    known = [0.0]    # ε11 of the increments so far (increment 0: ε = 0)
    e22_prev = 0.0
    first = 1
    while onset is None:
        e22 = np.arange(first, first + BLOCK) * s.d_eps22
        e22 = e22[:int(np.argmax(e22 < s.eps22_limit))] if (e22 < s.eps22_limit).any() else e22
        if e22.size == 0:
            break
        b = _solve_block(hom, first, e22, np.array(known[-3:]))
        m = b.final
        if m:
            ts = time.perf_counter()
            L, K, G, Hh = (x[:m] for x in effective_blocks(b.state, b.dnu, s.nu_in_tangent))
            sigma = b.state.sigma[:m]
            ind, thm = _scan(L, K, G, Hh, sigma, theta, W)
            ind_u = (np.full(m, np.nan) if user_th is None
                     else _at_angle(L, K, G, Hh, sigma, user_th))
            t_scan += time.perf_counter() - ts
            before = np.concatenate([[e22_prev], e22[:m - 1]])
            cross = np.flatnonzero(ind < 0)
            stop = cross if user_th is None else np.flatnonzero(ind_u < 0)
            keep = m if stop.size == 0 else int(stop[0]) + 1
            if bif is None and cross.size and cross[0] < keep:
                bif = (float(before[cross[0]]), float(e22[cross[0]]))
            if stop.size:
                onset = (float(before[stop[0]]), float(e22[stop[0]]))
                bif = onset if bif is None else bif    # the band angle lies between grid angles
            hom.newton_iterations += int(b.steps[:keep].sum())
            blocks.append(_history_columns(mat, b.e11, e22, b.nu, b.state, ind, thm, ind_u, keep))
            known.extend(b.e11[:keep].tolist())
            if progress is not None:
                for k in range(keep):
                    progress("homogeneous", first + k, total, eps22=float(e22[k]))
            e22_prev = float(e22[keep - 1])
            first += keep
        if onset is None and b.refused is not None:
            try:   # the increment alone: the material's own error, as in the chain
                hom.solve(e22[m:m + 1], np.full(1, b.refused))
            except ValueError as exc:   # ν left the range of the coordination law
                stop_reason = f"void ratio out of range at eps22 = {e22[m]:.4g}: {exc}"
                break
            raise RuntimeError(f"{type(mat).__name__}.admissible refused eps22 = {e22[m]:.6g}, "
                               "which evaluate accepts")
    history = pd.concat([pd.DataFrame(rows) for rows in blocks], ignore_index=True)
    if progress is not None:
        progress("homogeneous", len(history) - 1, len(history) - 1,
                 eps22=float(history["eps22"].iloc[-1]))
    return HomogeneousPath(history=history, bifurcation_bracket=bif,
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
    jobs = {}        # name: (bracket, band angle or None for the critical angle)
    if bif is not None:
        jobs["critical"] = (bif, None)
    if onset is not None and user_th is not None:
        jobs["onset"] = (onset, user_th)
    refined = (dict(zip(jobs, _refine(hom, path.history, list(jobs.values()), theta, s)))
               if jobs else {})
    crit = refined.get("critical")
    if crit is not None:
        bifurcation.update({k: v for k, v in crit.items() if k != "_state"})
    onset_info = None
    if onset is not None:
        onset_info = crit if user_th is None else refined["onset"]
        assert onset_info is not None       # an onset bracket sets the bifurcation's
        bifurcation["band_angle_deg"] = (bifurcation.get("theta_deg") if user_th is None
                                         else s.band_angle_deg)
        bifurcation["onset_eps22"] = onset_info["eps22"]
        bifurcation["onset_eps11"] = onset_info["eps11"]
        bifurcation["onset_nu"] = onset_info["nu"]
        bifurcation["onset_delta_nu"] = onset_info["nu"] - hom.nu0
    return bifurcation, crit, onset_info


def _history_columns(mat, e11, e22, nu, st, ind, thm, ind_u, keep=None) -> dict:
    """The history rows of a stack of states (the first ``keep``; all if None) as columns."""
    nu = np.asarray(nu, dtype=float)
    w = np.degrees(np.asarray(mat.mode_widths(st), dtype=float))
    s11, s22 = st.sigma[:, 0, 0], st.sigma[:, 1, 1]
    cols = {"eps11": np.asarray(e11, dtype=float), "eps22": np.asarray(e22, dtype=float),
            "sigma11": s11, "sigma22": s22, "sigma22_over_sigma11": s22 / s11,
            "q_over_p": (s11 - s22) / (-s11 - s22), "nu": nu,
            "N": np.asarray(mat.coordination_number(nu), dtype=float),
            "N_active": np.asarray(mat.n_active(st, nu), dtype=float),
            "width_NC_deg": w[:, 0], "width_MS_deg": w[:, 1], "width_GSp_deg": w[:, 2],
            "width_GSm_deg": w[:, 3], "indicator": ind, "theta_min_deg": np.degrees(thm),
            "indicator_band_angle": ind_u}
    return {k: v[:keep] for k, v in cols.items()}


def _refine(hom, history, jobs, theta, s):
    """Bisection in ε22 on the indicator, for each (bracket, band angle) of ``jobs``:
    at the critical angle (scan of ``theta``) where the angle is None, else at
    that band angle (rad).  The bisections are independent and run side by side,
    one Newton on all of them per step (each one's iterates its own)."""
    h = history.set_index("eps22")
    lo = np.array([b[0] for b, _ in jobs])   # indicator(lo) >= 0, indicator(hi) < 0
    hi = np.array([b[1] for b, _ in jobs])
    e11_lo = np.array([float(h.loc[x, "eps11"]) if x in h.index else 0.0 for x in lo])
    e11_hi = np.array([float(h.loc[x, "eps11"]) for x in hi])
    angle = np.array([np.nan if a is None else a for _, a in jobs])
    scanned = np.isnan(angle)
    W = synthesis(theta) if scanned.any() else None

    def evaluate(e22, guess, which):
        """(e11, nu, σ, band angle, indicator) of the jobs ``which`` (bool) at ε22."""
        e11, nu, st, dnu = hom.solve(e22, guess)
        L, K, G, H = effective_blocks(st, dnu, s.nu_in_tangent)
        ind, th = np.empty(e22.size), angle[which].copy()
        scan, fixed = scanned[which], ~scanned[which]
        if scan.any():
            ind[scan], th[scan] = _scan(L[scan], K[scan], G[scan], H[scan], st.sigma[scan],
                                        theta, W)
        if fixed.any():
            ind[fixed] = _at_angle(L[fixed], K[fixed], G[fixed], H[fixed], st.sigma[fixed],
                                   th[fixed])
        return [(float(e22[k]), float(e11[k]), float(nu[k]), st.sigma[k], float(th[k]),
                 float(ind[k])) for k in range(e22.size)]

    best: list = [None] * len(jobs)     # per job (ε22, ε11, ν, σ, θ, indicator), filled below
    every = np.ones(len(jobs), bool)
    for _ in range(s.bisection_steps):
        mid = 0.5 * (lo + hi)
        states = evaluate(mid, e11_lo + (e11_hi - e11_lo) * (mid - lo) / (hi - lo), every)
        e11 = np.array([x[1] for x in states])
        below = np.array([x[-1] < 0 for x in states])
        best = [x if b else old for x, b, old in zip(states, below, best)]
        hi, e11_hi = np.where(below, mid, hi), np.where(below, e11, e11_hi)
        lo, e11_lo = np.where(below, lo, mid), np.where(below, e11_lo, e11)
    missing = np.array([b is None for b in best])
    if missing.any():  # keep the bracket's upper end
        upper = iter(evaluate(hi[missing], e11_hi[missing], missing))
        best = [next(upper) if b is None else b for b in best]
    out = []
    for e22, e11, nu, sig, th, ind in best:
        out.append({"eps11": e11, "eps22": e22, "nu": nu, "delta_nu": float(nu - hom.nu0),
                    "theta_deg": float(math.degrees(th)),
                    "conjugate_theta_deg": float(180.0 - math.degrees(th)),
                    "indicator": ind, "sigma11": float(sig[0, 0]), "sigma22": float(sig[1, 1]),
                    "sigma22_over_sigma11": float(sig[1, 1] / sig[0, 0]),
                    "_state": (np.diag([e11, e22]), nu)})
    return out
