"""The one place the model reads its coordination number: N(ν), dN/dν,
a(ν) = (1 − ν) N(ν)/(2πR) of (2.15) and da/dν, for the law ModelParams
``coordination`` selects (:func:`coordination_law`).

* ``"paper"``: the paper's functions themselves, unchanged —
  :func:`continuum.coordination_number` (2.16), its derivative
  :func:`continuum._params.dcoordination_number_dnu`,
  :func:`continuum.a_factor` (2.15) and :func:`continuum.da_factor_dnu`;
  the range :data:`continuum.NU_RANGE` (0 ≤ N ≤ 6, closed).
* ``"jamming"``: N = Z_c + z0 (1 − ν − φ_c)^β
  (:func:`continuum.jamming_coordination`), dN/dν = −β z0 (1 − ν − φ_c)^(β−1),
  a = (1 − ν) N/(2πR), da/dν = [(1 − ν) dN/dν − N]/(2πR); the range
  max(0, 1 − φ_6) ≤ ν < 1 − φ_c (:func:`continuum.jamming_nu_range`).

Everything that needs N or a(ν) goes through here: the stress
(:mod:`continuum._stress`), the tangent's ∂/∂ν (:mod:`continuum._tangent`),
the state checks (:func:`continuum._state.as_state`: ν outside the range
raises, which ends the homogeneous stage) and the history's N column.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._jamming import jamming_coordination, jamming_dcoordination_dnu
from ._params import (ModelParams, a_factor, coordination_number, da_factor_dnu,
                      dcoordination_number_dnu)

__all__ = ["Coordination", "coordination_law"]


@dataclass(frozen=True)
class Coordination:
    """N(ν) and a(ν) of one coordination law for particles of radius R (m).

    law : {"paper", "jamming"}; R : m; jamming : (z_c, z0, phi_c, beta) of
    the jamming law (unused by ``paper``); nu_range : (lo, hi) of ν.
    """

    law: str
    R: float
    jamming: tuple[float, float, float, float]
    nu_range: tuple[float, float]

    def n(self, nu: ArrayLike) -> np.ndarray:
        """N(ν), contacts per particle (dimensionless)."""
        if self.law == "paper":
            return coordination_number(nu)
        return jamming_coordination(nu, *self.jamming)

    def dn_dnu(self, nu: ArrayLike) -> np.ndarray:
        """dN/dν (dimensionless)."""
        if self.law == "paper":
            return dcoordination_number_dnu(nu)
        return jamming_dcoordination_dnu(nu, *self.jamming)

    def a(self, nu: ArrayLike) -> np.ndarray:
        """a(ν) = (1 − ν) N(ν)/(2πR) of (2.15), 1/m."""
        if self.law == "paper":
            return a_factor(nu, self.R)
        nu = np.asarray(nu, dtype=float)
        return (1.0 - nu) * self.n(nu) / (2.0 * math.pi * self.R)

    def da_dnu(self, nu: ArrayLike) -> np.ndarray | float:
        """da/dν, 1/m: (2.16)'s constant :func:`continuum.da_factor_dnu`, or
        [(1 − ν) dN/dν − N]/(2πR) for the jamming law."""
        if self.law == "paper":
            return da_factor_dnu(self.R)
        nu = np.asarray(nu, dtype=float)
        return ((1.0 - nu) * self.dn_dnu(nu) - self.n(nu)) / (2.0 * math.pi * self.R)

    def out_of_range(self, nu: ArrayLike) -> np.ndarray:
        """Where ν (array) lies outside the law's range (bool array)."""
        lo, hi = self.nu_range
        nu = np.asarray(nu, dtype=float)
        return (nu < lo) | ((nu > hi) if self.law == "paper" else (nu >= hi))

    def range_text(self) -> str:
        """The allowed range, for error messages."""
        lo, hi = self.nu_range
        if self.law == "paper":
            return f"{lo:.6f} ≤ nu ≤ {hi:.6f} (0 ≤ N(nu) ≤ 6, eq. 2.16)"
        return f"{lo:.6f} ≤ nu < {hi:.6f} (jammed, N(nu) ≤ 6: the jamming law)"


def coordination_law(params: ModelParams) -> Coordination:
    """The :class:`Coordination` of ``params`` (its ``coordination`` field).

    >>> import continuum
    >>> law = coordination_law(continuum.paper_params())
    >>> float(law.n(0.2)) == float(continuum.coordination_number(0.2))
    True
    >>> j = coordination_law(continuum.paper_params(coordination="jamming", nu0=0.12,
    ...                                             z_c=4.0, z0=3.5, phi_c=0.84, beta=0.5))
    >>> round(float(j.n(0.12)), 12), round(float(j.dn_dnu(0.12)), 12)
    (4.7, -8.75)
    """
    return Coordination(law=params.coordination, R=params.R,
                        jamming=(params.z_c, params.z0, params.phi_c, params.beta),
                        nu_range=params.nu_range)
