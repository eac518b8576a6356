"""The band's thickness fitted by least squares (compare/measures/_band.py's
module text): a Gaussian to the strain profile across the band
(:func:`gaussian_fwhm`, :func:`band_scan`'s thickness) and an erf step to the
displacement along it (:func:`displacement_width`).  Both fits use their
exact Jacobians and tolerances far below scipy's defaults, so that a width
is the least-squares optimum to rounding (with finite differences and the
default 1.5e-8 the iterations stopped up to 0.3 % away from it, and where
they stopped depended on the last bits of the data).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.optimize import curve_fit
from scipy.special import erf

from ._strips import band_strips

__all__ = ["FWHM_PER_SIGMA", "displacement_width"]

#: FWHM / σ of a Gaussian, 2√(2 ln 2) = 2.35482 rounded to 2.3548 (the value
#: every published number of this project was computed with)
FWHM_PER_SIGMA = 2.3548
#: relative tolerances (ftol, xtol, gtol) of the band fits, far below
#: scipy's 1.5e-8, so that a fitted width is the optimum to rounding and not
#: where the iterations happened to stop
_FIT_TOL = 1e-13
_PROFILE_BIN = 0.5  # mean diameters: bin of the strain profile across the band
_PROFILE_HALF = 10.0  # mean diameters: the profile spans ξ₀ ± this
_PROFILE_MIN = 3  # disks in a 0.5 d bin of the profile for the bin to count
_GAUSS_SHIFT = 5.0  # mean diameters: accepted |z₀ − ξ₀| of the Gaussian fit
_GAUSS_FWHM = (0.3, 15.0)  # mean diameters: accepted FWHM of the Gaussian fit (open)
_ERF_HALF = 12.0  # mean diameters: disks within this of the band enter the erf fit
_ERF_SHIFT = 6.0  # mean diameters: accepted |ξ₀' − ξ₀| of the erf fit
_ERF_FWHM = (0.3, 20.0)  # mean diameters: accepted FWHM of the erf fit (open)
_GAUSS_SIGMA0 = 1.5  # mean diameters: initial σ of the Gaussian fit


def _normal(beta: float) -> np.ndarray:
    """Band normal n(β) = (−sin β, cos β), β in rad."""
    return np.array([-math.sin(beta), math.cos(beta)])


def gaussian_fwhm(xi: np.ndarray, v: np.ndarray, xi0: float, d: float) -> float:
    """FWHM (mean diameters) of c₀ + a exp(−½((ξ − z₀)/σ)²) fitted (with its
    exact Jacobian, to :data:`_FIT_TOL`) to the 0.5 d profile of v over
    ξ₀ ± 10 d; nan unless a > 0, |z₀ − ξ₀| < 5 d and 0.3 < FWHM < 15 d.
    (:func:`band_scan`'s ξ₀ is a whole or half number of diameters from the
    disk of least ξ, so that disk lies on a bin edge: the tie rule of
    :func:`compare.strip_index` puts it in the bin above, as exact arithmetic
    would.)"""
    h = _PROFILE_BIN * d
    s = band_strips(xi, v, origin=xi0 - _PROFILE_HALF * d, bin_width=h,
                    n_bins=int(round(2 * _PROFILE_HALF / _PROFILE_BIN)), min_count=_PROFILE_MIN)
    m = s.count >= _PROFILE_MIN
    xc, prof = s.centre[m], s.value[m]
    try:
        p0 = (prof.min(), prof.max() - prof.min(), xi0, _GAUSS_SIGMA0 * d)
        with warnings.catch_warnings():  # covariance not needed
            warnings.simplefilter("ignore")
            popt, _ = curve_fit(_gaussian, xc, prof, p0=p0, jac=_gaussian_jacobian, maxfev=5000,
                                ftol=_FIT_TOL, xtol=_FIT_TOL, gtol=_FIT_TOL)
        fwhm = FWHM_PER_SIGMA * abs(popt[3]) / d
        if popt[1] > 0 and abs(popt[2] - xi0) < _GAUSS_SHIFT * d and _GAUSS_FWHM[0] < fwhm < _GAUSS_FWHM[1]:
            return float(fwhm)
    except (RuntimeError, ValueError):
        pass
    return float("nan")


def _gaussian(z, c0, a, z0, w):
    """c₀ + a exp(−½((z − z₀)/w)²)."""
    return c0 + a * np.exp(-0.5 * ((z - z0) / w) ** 2)


def _gaussian_jacobian(z, c0, a, z0, w):
    """∂/∂(c₀, a, z₀, w) of :func:`_gaussian`, (len(z), 4)."""
    u = (z - z0) / w
    e = np.exp(-0.5 * u * u)
    return np.column_stack([np.ones_like(z), e, a * e * u / w, a * e * u * u / w])


def displacement_width(x0: np.ndarray, x1: np.ndarray, d: float, keep: np.ndarray, beta_deg: float,
                       xi0: float) -> float:
    """Band thickness from the tangential displacement across the band.

    Fits (with its exact Jacobian, to :data:`_FIT_TOL`)

    .. math::

        u_t = u_0 + g_1 (ξ − ξ_0) + g_2 ζ + (Δ/2)[1 + erf((ξ − ξ_0')/(√2 w))]

    to the displacement along the band, u_t = (x1 − x0) · s with
    s = (cos β, sin β), of the ``keep`` disks within 12 d of the band
    (ξ = x0 · n across, ζ = x0 · s along the band, centred; the linear terms
    take the homogeneous part of the deformation).  Returns the FWHM of the
    strain, 2.355 w, in mean diameters: nan if the fit fails, or unless
    0.3 < FWHM < 20 d and |ξ₀' − ξ₀| < 6 d.  The fit does not tell whether
    there is a band (on a homogeneous field it may return any width): use
    the localisation ratio of :func:`band_scan` for that.

    ``x0``, ``x1`` ((N, 2), m), ``d`` (m), ``keep`` (N,) bool, ``beta_deg``
    (degrees) and ``xi0`` (m): the band of :func:`band_scan` (or the model's).
    """
    b = math.radians(beta_deg)
    s = np.array([math.cos(b), math.sin(b)])
    nrm = _normal(b)
    x0 = np.asarray(x0, dtype=float)
    x1 = np.asarray(x1, dtype=float)
    keep = np.asarray(keep, dtype=bool)
    x0k, x1k = x0[keep], x1[keep]
    xi = x0k @ nrm
    sel = np.abs(xi - xi0) < _ERF_HALF * d
    ut = (x1k[sel] - x0k[sel]) @ s
    z, zeta = xi[sel], x0k[sel] @ s
    zeta = zeta - zeta.mean()

    def model(q, u0, g1, g2, D, q0, w):
        xi_, ze_ = q
        return u0 + g1 * (xi_ - xi0) + g2 * ze_ + 0.5 * D * (1 + erf((xi_ - q0) / (math.sqrt(2) * w)))

    def jacobian(q, u0, g1, g2, D, q0, w):
        """∂ model / ∂(u0, g1, g2, D, ξ₀', w)."""
        xi_, ze_ = q
        r = (xi_ - q0) / (math.sqrt(2) * w)
        bump = D * np.exp(-r * r) / math.sqrt(math.pi)   # D/2 · d erf(r)/dr
        return np.column_stack([np.ones_like(xi_), xi_ - xi0, ze_, 0.5 * (1 + erf(r)),
                                -bump / (math.sqrt(2) * w), -bump * r / w])

    try:
        p0 = (np.percentile(ut, 5), 0.0, 0.0, np.percentile(ut, 95) - np.percentile(ut, 5), xi0, d)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            popt, _ = curve_fit(model, np.vstack([z, zeta]), ut, p0=p0, jac=jacobian, maxfev=10000,
                                ftol=_FIT_TOL, xtol=_FIT_TOL, gtol=_FIT_TOL)
        fwhm = FWHM_PER_SIGMA * abs(popt[5]) / d
        if _ERF_FWHM[0] < fwhm < _ERF_FWHM[1] and abs(popt[4] - xi0) < _ERF_SHIFT * d:
            return float(fwhm)
        return float("nan")
    except (RuntimeError, ValueError, IndexError):
        return float("nan")
