"""The jamming coordination law, an alternative to (2.16) (issue #16).

Z(φ) = Z_c + z0 (φ − φ_c)^β for φ = 1 − ν ≥ φ_c (ν the true void fraction,
a porosity): the coordination number of frictionless disks above jamming
(O'Hern, Silbert, Liu & Nagel, PRE 68, 011306 (2003): Z_c = 4, φ_c ≈ 0.84,
β ≈ 1/2 in 2D).  The defaults :data:`JAMMING_FIT` are the fit of
``scripts/jamming_fit.py`` to frictionless spring-law DEM packings
(docs/data/jamming_fit.json; docs/findings.md, "A jamming coordination
law").

Below φ_c the law is not defined (an unjammed packing has no contact
network that carries a stress): :func:`jamming_coordination` is NaN there
and the model's range of ν ends at 1 − φ_c, open because dZ/dν = −β z0
(φ − φ_c)^(β−1) is infinite there for β < 1; the homogeneous stage stops
when ν reaches it, as it stops where N of (2.16) leaves [0, 6].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["JAMMING_FIT", "jamming_coordination", "jamming_dcoordination_dnu",
           "jamming_nu_range"]

#: the fitted parameters (docs/data/jamming_fit.json, rounded as their
#: standard errors allow): Z_c, z0, φ_c, β
JAMMING_FIT = {"z_c": 3.9, "z0": 7.2, "phi_c": 0.834, "beta": 0.7}


def jamming_coordination(nu: ArrayLike, z_c: float, z0: float, phi_c: float,
                         beta: float) -> np.ndarray:
    """Z = Z_c + z0 (φ − φ_c)^β, φ = 1 − ν, dimensionless; NaN for φ < φ_c.

    >>> float(jamming_coordination(0.16, 4.0, 3.5, 0.84, 0.5))
    4.0
    >>> round(float(jamming_coordination(0.12, 4.0, 3.5, 0.84, 0.5)), 12)   # 4 + 3.5·0.2
    4.7
    """
    x = 1.0 - np.asarray(nu, dtype=float) - phi_c
    with np.errstate(invalid="ignore"):
        return np.where(x >= 0.0, z_c + z0 * np.maximum(x, 0.0) ** beta, np.nan)


def jamming_dcoordination_dnu(nu: ArrayLike, z_c: float, z0: float, phi_c: float,
                              beta: float) -> np.ndarray:
    """dZ/dν = −β z0 (φ − φ_c)^(β − 1), φ = 1 − ν; NaN for φ < φ_c (and
    −∞ at φ = φ_c for β < 1).  ``z_c`` is unused (the law's parameters in
    one order).

    >>> round(float(jamming_dcoordination_dnu(0.12, 4.0, 3.5, 0.84, 0.5)), 12)   # −0.5·3.5/√0.04
    -8.75
    """
    x = 1.0 - np.asarray(nu, dtype=float) - phi_c
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(x >= 0.0, -beta * z0 * np.maximum(x, 0.0) ** (beta - 1.0), np.nan)


def jamming_nu_range(z_c: float, z0: float, phi_c: float, beta: float) -> tuple[float, float]:
    """(lo, hi): the void fractions lo ≤ ν < hi = 1 − φ_c where the law is
    defined with a finite dZ/dν and Z ≤ 6, lo = max(0, 1 − φ_6),
    φ_6 = φ_c + ((6 − Z_c)/z0)^(1/β) (Z(φ_6) = 6).

    >>> jamming_nu_range(4.0, 4.0, 0.84, 0.5)   # φ_6 = 0.84 + 0.25 = 1.09
    (0.0, 0.16000000000000003)
    """
    phi_6 = phi_c + ((6.0 - z_c) / z0) ** (1.0 / beta)
    return max(0.0, 1.0 - phi_6), 1.0 - phi_c

