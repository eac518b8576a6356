"""Small-strain moduli: the DEM strain probe against the model's tangent.

The model's tangent (3.3), ``continuum.tangent`` at the isotropic state
(eps = 0, kappa = 0, chi = chi* = 0), is the uniform-strain (affine)
prediction: every contact of direction n moves with the continuum, so the
stiffness is the direction average of ``kn (n.eps.n) n + kt (t.eps.n) t``
over the N(nu) contacts of (2.16).  With a(nu) = (1 - nu) N / (2 pi R) of
(2.15) and the block ``C[a, b] = d sigma_aa / d eps_bb``: C11 = C22 =
a 2R (3 kn + kt) / 4, C12 = C21 = a 2R (kn - kt) / 4, hence (2D, N/m)

    K_model = (1 - nu) N(nu) kn / (2 pi),
    G_model = (1 - nu) N(nu) (kn + kt) / (4 pi),

independent of f_initial (which only has to be compressive, so that every
direction is in contact) and of mu (no direction slides at eps = 0).  At the
hexagonal void fraction nu = 1 - pi / (2 sqrt 3), N = 6 and these are the
exact moduli of the hexagonal lattice without its prestress terms (see
:mod:`dem._probe`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

import continuum
from dem import bulk_shear_moduli

__all__ = ["ModuliComparison", "model_moduli", "compare_moduli"]


def model_moduli(*, kn: float, kt: float, R: float, nu: float, f_initial: float,
                 mu: float) -> tuple[float, float]:
    """(K, G) in N/m of the model's tangent ``continuum.tangent`` at the
    isotropic state, chi = chi* = 0, for kn, kt (N/m), R (m), nu (the paper's
    void ratio), f_initial (N, < 0) and mu.

    >>> K, G = model_moduli(kn=4e7, kt=4e7, R=0.005, nu=1 - math.pi / (2 * math.sqrt(3)),
    ...                     f_initial=-1e4, mu=0.5)
    >>> round(K / (math.sqrt(3) / 2 * 4e7), 12), round(G / (math.sqrt(3) / 4 * 8e7), 12)
    (1.0, 1.0)
    """
    if not (isinstance(f_initial, (int, float)) and f_initial < 0):
        raise ValueError(f"f_initial = {f_initial!r}; expected a compressive (negative) force in N")
    params = continuum.ModelParams(R=R, nu0=nu, chi=0.0, chi_star=0.0, phi=0.0, f_initial=f_initial,
                                   kn=kn, kt=kt, mu=mu, k_gs=0.0, k_ms=0.0, m_angle=math.pi / 2)
    L = continuum.tangent(params, np.zeros((2, 2)), np.zeros(2)).L
    return bulk_shear_moduli([[L[0, 0, 0, 0], L[0, 0, 1, 1]], [L[1, 1, 0, 0], L[1, 1, 1, 1]]])


@dataclass(frozen=True)
class ModuliComparison:
    """DEM probe moduli beside the model's (N/m), their ratios with errors
    (the model's numbers are exact: ratio error = DEM error / model), and
    the model's N(nu) of (2.16) beside the DEM's Z and Z_mech."""

    K_dem: float
    G_dem: float
    K_dem_se: float
    G_dem_se: float
    K_model: float
    G_model: float
    K_ratio: float
    G_ratio: float
    K_ratio_se: float
    G_ratio_se: float
    N_model: float
    Z: float
    Z_mech: float
    nu: float
    f_initial: float

    def to_dict(self) -> dict:
        return asdict(self)


def compare_moduli(K_dem: float, G_dem: float, *, K_se: float, G_se: float, kn: float, kt: float,
                   R: float, nu: float, f_initial: float, mu: float, Z: float = float("nan"),
                   Z_mech: float = float("nan")) -> ModuliComparison:
    """The DEM's K, G (with errors, N/m) against :func:`model_moduli` with
    the model's inputs taken at the DEM's state (nu, f_initial = the DEM's
    mean normal force, kn, kt, R = the mean radius, mu).

    >>> c = compare_moduli(2.0e7, 1.0e7, K_se=1e5, G_se=1e5, kn=4e7, kt=4e7, R=0.005,
    ...                    nu=1 - math.pi / (2 * math.sqrt(3)), f_initial=-1e4, mu=0.5, Z=4.0)
    >>> round(c.K_ratio, 6), round(c.N_model, 9), round(c.G_ratio_se / c.G_ratio, 6)
    (0.57735, 6.0, 0.01)
    """
    K_m, G_m = model_moduli(kn=kn, kt=kt, R=R, nu=nu, f_initial=f_initial, mu=mu)
    return ModuliComparison(K_dem=float(K_dem), G_dem=float(G_dem), K_dem_se=float(K_se),
                            G_dem_se=float(G_se), K_model=K_m, G_model=G_m,
                            K_ratio=float(K_dem) / K_m, G_ratio=float(G_dem) / G_m,
                            K_ratio_se=float(K_se) / K_m, G_ratio_se=float(G_se) / G_m,
                            N_model=float(continuum.coordination_number(nu)), Z=float(Z),
                            Z_mech=float(Z_mech), nu=float(nu), f_initial=float(f_initial))
