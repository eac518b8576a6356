"""The model's state across its band at one stored increment of the band stage.

The band stage (section 3) stores, per increment, the profile across the
band on its y-grid (``BiaxialResult.profiles``: the displacement gradients
``shear_strain`` = u_t' and ``normal_strain`` = u_n', the micro-rotation
ω, its gradient ω' and ν).  :func:`band_state` rebuilds the full state at
each grid point from them: with s_λ the band normal and e_b the band
direction of (3.5), u' = u_t' e_b + u_n' s_λ, H = H_bif + u' ⊗ s_λ,
ε = H + e ω (e the 2D permutation) and κ = s_λ ω', H_bif the strain of the
first band row (the bifurcation).  That is the state the band stage itself
evaluates (continuum/_band_stage.py), so σ, μ and the tangent follow from
:func:`continuum.stress` and :func:`continuum.tangent` of these states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ._band import band_direction, band_normal
from ._biaxial_result import BiaxialResult
from ._params import ModelParams
from ._tensors import EPS

__all__ = ["BandState", "band_state"]


@dataclass(frozen=True, eq=False)
class BandState:
    """:func:`band_state`'s result, one entry per grid point Y of the profile.

    params : ModelParams
    rows : DataFrame
        The profile rows of the increment (``BiaxialResult.profiles``).
    eps : (Y, 2, 2) ε_qr;  kappa : (Y, 2) κ_q (1/m);  nu : (Y,) ν
    dH : (Y, 2, 2)
        u' ⊗ s_λ, the displacement gradient since the bifurcation.
    normal : (2,)
        s_λ = (−sin θb, cos θb).
    """

    params: ModelParams
    rows: pd.DataFrame
    eps: np.ndarray
    kappa: np.ndarray
    nu: np.ndarray
    dH: np.ndarray
    normal: np.ndarray


def band_state(result: BiaxialResult, increment: int | None = None) -> BandState:
    """The state across the band of ``result`` (a :class:`continuum.BiaxialResult`
    with a band stage) at profile ``increment`` (None: the last stored);
    ValueError without profiles or for an increment not stored."""
    params = result.params
    prof = result.profiles
    if not len(prof):
        raise ValueError("the model result has no band profiles (no band stage)")
    inc = int(prof["increment"].max()) if increment is None else int(increment)
    p = prof[prof["increment"] == inc]
    if not len(p):
        raise ValueError(f"increment = {inc}; the profiles have {sorted(prof['increment'].unique())}")
    th_b = math.radians(float(result.bifurcation["band_angle_deg"]))
    sn, eb = band_normal(th_b), band_direction(th_b)
    b0 = result.band.iloc[0]
    eps0 = np.array([[b0["eps11"], b0["eps12"]], [b0["eps21"], b0["eps22"]]], dtype=float)
    dU = p["shear_strain"].to_numpy()[:, None] * eb + p["normal_strain"].to_numpy()[:, None] * sn
    dH = dU[:, :, None] * sn[None, None, :]
    eps = eps0 + dH + EPS * p["theta_p"].to_numpy()[:, None, None]
    kap = p["kappa"].to_numpy()[:, None] * sn
    return BandState(params=params, rows=p, eps=eps, kappa=kap,
                     nu=p["nu"].to_numpy(dtype=float), dH=dH, normal=sn)
