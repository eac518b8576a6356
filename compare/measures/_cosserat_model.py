"""The model's side of the Cosserat fields across the band, in the columns of
:func:`compare.band_profiles`, and the rolling laws of the two sides.

The model's state across its band comes from :func:`continuum.band_state`;
σ and μ from :func:`continuum.stress` ((2.13)–(2.14), closed form with the
E3 terms); the rolling part of μ is a(ν) T_roll κ with T_roll the Appendix's
T without its R²k^t term.  :func:`dem_rolling_law` and
:func:`model_rolling_law` state the two sides' rolling laws in one form, and
:func:`same_rolling_law` whether they are one (only then is a couple-stress
comparison a test of (2.14)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

import continuum
import dem
from continuum import coefficients

from ._cosserat import PROFILE_COLUMNS
from ._records import Record
from ._strain import shear_strain

__all__ = ["model_band_profiles", "model_cosserat_modulus", "model_rolling_modulus",
           "RollingLaw", "dem_rolling_law", "model_rolling_law", "same_rolling_law"]


@dataclass(frozen=True, kw_only=True)
class RollingLaw(Record):
    """A rolling law of either side in one form (:func:`dem_rolling_law`,
    :func:`model_rolling_law`).

    law : str
        ``none``, ``elastic_plastic``, ``ms_gs`` or ``ms_gs_capped``.
    k_ms, k_gs : float
        Rolling stiffness on a sticking and on a sliding contact (N·m/rad).
    eta : float or None
        The cap η R_eff |f_n| of the moment (None: uncapped).
    """

    law: str
    k_ms: float
    k_gs: float
    eta: float | None

    @classmethod
    def from_dict(cls, d: dict) -> "RollingLaw":
        """Inverse of :meth:`to_dict` (``eta`` null: uncapped, not NaN)."""
        return cls(**d)


def _t_roll(params, reg):
    """The rolling part of the Appendix's T on regions ``reg``: T less its
    R²k^t term (T is linear in k_GS, k_MS and R²k^t on given regions); for
    the regions of a force distribution (:func:`continuum.regions`) the
    weighted sum over its levels (level x_j's rolling moments are those of
    the paper's model at κ/x_j, times x_j: its T itself)."""
    full = coefficients(params, reg.bounds, reg.modes).T
    return _over_levels(full - coefficients(replace(params, k_gs=0.0, k_ms=0.0), reg.bounds,
                                            reg.modes).T, reg)


def _over_levels(T, reg):
    """A coefficient T (..., 2, 2) of regions ``reg``; for the regions of a
    force distribution (..., J, 2, 2), their weighted sum over the levels."""
    if reg.weights is None:
        return T
    return np.tensordot(np.moveaxis(T, -3, -1), reg.weights, axes=([-1], [0]))


def model_band_profiles(result: continuum.BiaxialResult, increment: int | None = None) -> pd.DataFrame:
    """The model's band profile (continuum's band stage) in the columns of
    :func:`band_profiles` (``_se`` nan, n_particles nan), at ``increment``
    (default: the last stored, the model's stage 3).

    The state on the y-grid is rebuilt from the profile: H = H_bif + u'⊗s_λ
    with u' = (shear_strain) e_b + (normal_strain) s_λ, ε = H + e ω,
    κ = s_λ ω' (:func:`continuum.band_state`), with H_bif the first band row's
    strain; σ and μ are continuum's (2.13)–(2.14) (closed form, with the
    E3 terms); the rolling part of μ is a(ν) T_roll κ with T_roll the T of
    the Appendix without its R²k^t term.  gamma is :func:`compare.shear_strain`
    of sym(u'⊗s_λ) (½√(Γ² + δ²)), omega the continuum rotation ½(H21 − H12)
    of u'⊗s_λ, theta_p the model's rotation ω, kappa its ω'.
    """
    bs = continuum.band_state(result, increment)
    params, p, eps, kap, nu, dH, sn = (bs.params, bs.rows, bs.eps, bs.kappa, bs.nu, bs.dH,
                                       bs.normal)
    st = continuum.stress(params, eps, kap, nu)
    reg = st.regions
    t_roll = _t_roll(params, reg)
    a = continuum.coordination_law(params).a(nu)
    m_roll = a[:, None] * np.einsum("yap,yp->ya", t_roll, kap)
    sym = 0.5 * (dH + np.swapaxes(dH, 1, 2))
    omega = 0.5 * (dH[:, 1, 0] - dH[:, 0, 1])
    theta = p["theta_p"].to_numpy(dtype=float)
    out = {"xi_d": p["y_d"].to_numpy(dtype=float), "u_t": p["u_t"].to_numpy(dtype=float),
           "gamma": shear_strain(sym), "theta_p": theta, "omega": omega,
           "theta_rel": theta - omega, "kappa": p["kappa"].to_numpy(dtype=float), "nu": nu,
           "nu_true": nu,
           "sigma11": st.sigma[:, 0, 0], "sigma22": st.sigma[:, 1, 1],
           "sigma12": st.sigma[:, 0, 1], "sigma21": st.sigma[:, 1, 0],
           "sigma_anti": 0.5 * (st.sigma[:, 0, 1] - st.sigma[:, 1, 0]),
           "m1": st.couple[:, 0], "m2": st.couple[:, 1],
           "m1_roll": m_roll[:, 0], "m2_roll": m_roll[:, 1]}
    df = pd.DataFrame({c: (out[c] if c in out else np.full(len(p), np.nan))
                       for name in PROFILE_COLUMNS for c in (name, name + "_se")
                       if not c.startswith(("xi_d_", "n_particles_"))})
    df.attrs.update({"beta_deg": math.degrees(math.atan2(-sn[0], sn[1])),
                     "increment": int(p["increment"].iloc[0]), "shear": float(p["shear"].iloc[0]),
                     "d": 2.0 * params.R})
    return df


def model_cosserat_modulus(result: continuum.BiaxialResult, increment: int | None = None) -> dict:
    """The model's (2.14) modulus across its band at the band centre of
    ``increment`` (default the last profile): B = a(ν) s_λ·T·s_λ (N·m), and
    its rolling part (k_MS, k_GS only, without the R²k^t term of T)."""
    bs = continuum.band_state(result, increment)
    params, p, eps, kap, nu, sn = bs.params, bs.rows, bs.eps, bs.kappa, bs.nu, bs.normal
    c = int(np.argmin(np.abs(p["y"].to_numpy())))
    reg = continuum.regions(params, eps[c], kap[c])
    a = float(continuum.coordination_law(params).a(nu[c]))
    full = _over_levels(coefficients(params, reg.bounds, reg.modes).T, reg)
    roll = _t_roll(params, reg)
    return {"modulus": a * float(sn @ full @ sn), "modulus_roll": a * float(sn @ roll @ sn),
            "nu": float(nu[c]), "increment": int(p["increment"].iloc[0])}


def model_rolling_modulus(params: continuum.ModelParams, eps: ArrayLike, nu: float, normal: ArrayLike,
                          coordination: float | None = None) -> float:
    """The model's rolling modulus B_roll = a(ν) s·T_roll·s of (2.14) (N·m)
    at strain ``eps`` (2, 2), κ = 0, void ratio ``nu`` along the unit
    ``normal`` s (a band normal): T_roll the Appendix's T without its R²k^t
    term (:func:`_t_roll`, k_MS on the microslip and k_GS on the gross-slip
    directions of (2.11)–(2.12)), a(ν) = (1 − ν) N/(2πR) of (2.15) with
    N = N(ν) of the parameters' law ((2.16) or the jamming law,
    :func:`continuum.coordination_law`), or N = ``coordination`` (e.g. a
    DEM's Z) when given.
    Isotropic and all in microslip: (1 − ν) N k_MS/π."""
    reg = continuum.regions(params, eps, np.zeros(2))
    law = continuum.coordination_law(params)
    a = float(law.a(nu))
    if coordination is not None:
        a *= float(coordination) / float(law.n(nu))
    s = np.asarray(normal, dtype=float)
    return a * float(s @ _t_roll(params, reg) @ s)


def dem_rolling_law(config: dem.BiaxialConfig) -> RollingLaw:
    """The DEM's rolling law (a :class:`dem.BiaxialConfig`, docs/dem.md) as
    a :class:`RollingLaw`: k in N·m/rad on a sticking
    (``k_ms``) and a sliding (``k_gs``) contact, ``eta`` the cap
    η R_eff |f_n| (None: uncapped).  ``none``: 0, 0; ``elastic_plastic``:
    one spring k_r whatever the contact does, always capped; ``ms_gs``:
    the model's (2.11)–(2.12), uncapped; ``ms_gs_capped``: capped.  The
    viscous rolling damping is left out (no moment at quasi-static rates)."""
    law = getattr(config, "rolling", "none")
    if law == "none":
        return RollingLaw(law=law, k_ms=0.0, k_gs=0.0, eta=None)
    if law == "elastic_plastic":
        k = float(config.rolling_stiffness_resolved)
        return RollingLaw(law=law, k_ms=k, k_gs=k, eta=float(config.rolling_eta))
    if law in ("ms_gs", "ms_gs_capped"):
        return RollingLaw(law=law, k_ms=float(config.k_ms), k_gs=float(config.k_gs),
                          eta=float(config.rolling_eta) if law == "ms_gs_capped" else None)
    raise ValueError(f"rolling = {law!r}; expected none, elastic_plastic, ms_gs or ms_gs_capped")


def model_rolling_law(params: continuum.ModelParams) -> RollingLaw:
    """The model's rolling law (2.11)–(2.12) as a :class:`RollingLaw`:
    ``ms_gs`` with its k_MS, k_GS (N·m), uncapped."""
    return RollingLaw(law="ms_gs", k_ms=float(params.k_ms), k_gs=float(params.k_gs), eta=None)


def same_rolling_law(a: RollingLaw, b: RollingLaw, rtol: float = 1e-9) -> bool:
    """Whether two rolling laws (:class:`RollingLaw`) are one: the same
    law, no cap on either, k_ms and k_gs equal within ``rtol`` relative."""
    return (a.law == b.law and a.eta is None and b.eta is None
            and all(math.isclose(getattr(a, k), getattr(b, k), rel_tol=rtol, abs_tol=0.0)
                    for k in ("k_ms", "k_gs")))
