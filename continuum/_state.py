"""Input checks shared by the public functions of the core."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ._coordination import coordination_law
from ._params import ModelParams

__all__ = ["as_state", "as_strain"]


def as_strain(p: ModelParams, eps: ArrayLike, kappa: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Validate (eps (..., 2, 2), kappa (..., 2)): shapes and finiteness.

    Raises TypeError for a wrong params object, ValueError naming the argument.
    """
    if not isinstance(p, ModelParams):
        raise TypeError(f"params must be a ModelParams, got {type(p).__name__}")
    eps = np.asarray(eps, dtype=float)
    kappa = np.asarray(kappa, dtype=float)
    if eps.ndim < 2 or eps.shape[-2:] != (2, 2):
        raise ValueError(f"eps.shape = {eps.shape}; expected (..., 2, 2)")
    if kappa.ndim < 1 or kappa.shape[-1] != 2:
        raise ValueError(f"kappa.shape = {kappa.shape}; expected (..., 2)")
    for name, v in (("eps", eps), ("kappa", kappa)):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} contains non-finite values")
    return eps, kappa


def as_state(p: ModelParams, eps: ArrayLike, kappa: ArrayLike, nu: ArrayLike | None,
             n_given: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate and broadcast (eps (..., 2, 2), kappa (..., 2), nu (...)).

    nu=None means p.nu0.  ν must lie in the range of the coordination law
    of ``p`` (:func:`continuum.coordination_law`: 0 ≤ N(ν) ≤ 6 of (2.16),
    :data:`NU_RANGE`; or jammed for the jamming law), or, with ``n_given``
    (the coordination number is given, not read from ν), in [0, 1).
    Raises ValueError naming the argument.
    """
    eps, kappa = as_strain(p, eps, kappa)
    nu = np.asarray(p.nu0 if nu is None else nu, dtype=float)
    if not np.all(np.isfinite(nu)):
        raise ValueError("nu contains non-finite values")
    if n_given:
        if np.any((nu < 0.0) | (nu >= 1.0)):
            bad = float(nu.min() if np.any(nu < 0.0) else nu.max())
            raise ValueError(f"nu = {bad!r} is out of range; allowed 0 ≤ nu < 1 "
                             "(a void fraction; the coordination number is given)")
    else:
        law = coordination_law(p)
        if np.any(law.out_of_range(nu)):
            bad = float(nu.min() if np.any(nu < law.nu_range[0]) else nu.max())
            raise ValueError(f"nu = {bad!r} is out of range; allowed {law.range_text()}")
    shape = np.broadcast_shapes(eps.shape[:-2], kappa.shape[:-1], nu.shape)
    return (np.broadcast_to(eps, shape + (2, 2)), np.broadcast_to(kappa, shape + (2,)),
            np.broadcast_to(nu, shape))
