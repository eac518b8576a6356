"""Mapping between SI and the scaled units pymunk works in.

Internal units: length L0 = mean diameter 2 R, mass M0 = rho L0^2 (rho the
2D density), force F0 = p L0 (p the confining pressure), hence time
T0 = L0 sqrt(rho / p), stress S0 = p and torque F0 L0.  In these units the
mean disk has diameter 1, the confining pressure is 1 and the inertial
number equals the scaled strain rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Units"]


@dataclass(frozen=True)
class Units:
    """Scale factors (SI per internal unit).

    Examples
    --------
    >>> u = Units.from_si(radius=0.005, density=2650.0, pressure=1e5)
    >>> u.length, u.stress
    (0.01, 100000.0)
    >>> round(u.time / (0.01 * (2650.0 / 1e5) ** 0.5), 12)
    1.0
    """

    length: float  # m
    mass: float  # kg
    time: float  # s
    force: float  # N
    stress: float  # N/m
    torque: float  # N m
    velocity: float  # m/s
    energy: float  # J

    @classmethod
    def from_si(cls, radius: float, density: float, pressure: float) -> "Units":
        """Units for a mean radius (m), 2D density (kg/m^2), pressure (N/m)."""
        L = 2.0 * radius
        M = density * L * L
        T = L * math.sqrt(density / pressure)
        F = pressure * L
        return cls(length=L, mass=M, time=T, force=F, stress=pressure,
                   torque=F * L, velocity=L / T, energy=F * L)
