"""A distribution of initial normal forces among the contacts of one direction.

The paper gives every contact of direction θ the same initial normal force
f_initial(1 + χ* cos(2θ + φ)) of (2.3), so all of them reach the Coulomb
limit of (2.5) at once.  With ModelParams ``force_distribution`` other than
``"uniform"`` (the paper's model, the default) the contacts of a direction
carry x f_initial(1 + χ* cos(2θ + φ)), with x = f_n⁰/⟨f_n⁰⟩ ≥ 0 distributed
with a density p(x) of mean 1, all with the same relative displacement
(2.4), (2.6) (times α_n, α_t of the non-affine closure); each obeys the
contact law (2.2)–(2.7), (2.11)–(2.12) with its own force, and a direction's
force and moment are the p-weighted means, so that its weak contacts slide
and separate first.  The distributions:

* ``"exponential"``: p(x) = e^(−x), the exponential weak–strong force
  distribution of 2D granular packings (Radjai, Jean, Moreau & Roux 1996,
  "Force distributions in dense two-dimensional granular systems", Phys.
  Rev. Lett. 77, 274–277; Radjai, Wolf, Jean & Moreau 1998, "Bimodal
  character of stress transmission in granular packings", Phys. Rev. Lett.
  80, 61–64: exponential above the mean, nearly flat below it);
* ``"table"``: a measured one, ModelParams ``force_table``: the quantile
  function Q(u) of x at u_i = i/(n − 1), i = 0 … n − 1, linear between
  (normalised here to mean 1, so f_initial stays the mean force).

**The x-average** is a quadrature over J = ``force_levels`` cells of the
quantile u = F(x) ∈ [0, 1]: the cells end at the cumulative Gauss–Legendre
weights U_j on [0, 1] (finest at both ends, ≈ 3.6/J² of the contacts:
0.0035 at J = 32, so the weakest contacts, which slide first, are
resolved), and cell j is represented by
its probability w_j = U_j − U_{j−1} and its conditional mean
x_j = ∫ Q(u) du / w_j over the cell (:func:`force_levels`).  So Σ w_j = 1,
Σ w_j x_j = 1 exactly (the mean force is f_initial), and the average of any
function linear in x on each cell is exact.  A contact's force is piecewise
linear in x, with breaks where contact is lost and where the Coulomb cap
begins: only the (at most two) cells holding a break err, each by at most
w_j (Q(U_j) − Q(U_{j−1})) times the slope (N per unit x) of the force; the
rolling moment and the shares of the modes jump there, by at most w_j
times the jump (tests/test_force_distribution.py checks both against the
closed forms of the exponential).

**Homogeneity.**  The law (2.2)–(2.7) is homogeneous of degree one in
(f_initial, Δu^n, Δu^t), and M = 2kRκ·n of (2.11)–(2.12) is linear in κ
with k set by the mode: the contacts of level x at (ε, κ) carry x times
the forces and moments, in the same modes, of the paper's contacts at
(ε/x, κ/x).  Hence, with σ₁, μ₁, L₁ … the paper's,
σ(ε, κ) = Σ_j w_j x_j σ₁(ε/x_j, κ/x_j), μ likewise (1.1)–(1.2), and the
tangent moduli (3.3)–(3.4) L = Σ_j w_j L₁(ε/x_j, κ/x_j) (also K, G, H),
∂σ/∂ν = Σ_j w_j x_j ∂σ₁/∂ν; the active contacts and the mode widths are the
w-weighted means of the levels'.  :func:`level_states` makes the scaled
states, :func:`level_sum` adds the levels up.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np
from scipy.special import xlogy

if TYPE_CHECKING:   # _params imports this module
    from ._params import ModelParams

__all__ = ["FORCE_DISTRIBUTIONS", "force_levels", "level_states", "level_sum",
           "uniform_params"]

#: the values of ModelParams ``force_distribution``
FORCE_DISTRIBUTIONS = ("uniform", "exponential", "table")


def force_levels(p: ModelParams) -> tuple[np.ndarray, np.ndarray]:
    """(x, w): the levels x_j = f_n⁰/⟨f_n⁰⟩ (conditional means of the cells)
    and their weights w_j (probabilities) of the force distribution of
    ModelParams ``p``, each of shape (J,), x increasing, Σ w = Σ w x = 1
    (module docstring); ``(array([1.]), array([1.]))`` for ``"uniform"``.
    Read-only arrays, cached per distribution.

    >>> import continuum
    >>> x, w = force_levels(continuum.paper_params(force_distribution="exponential",
    ...                                            force_levels=8))
    >>> round(float(w.sum()), 14), round(float(w @ x), 14), round(float(x[0]), 5)
    (1.0, 1.0, 0.02575)
    """
    if p.force_distribution == "uniform":
        return _UNIFORM
    return _levels(p.force_distribution, p.force_levels, p.force_table)


_UNIFORM = (np.ones(1), np.ones(1))
for _a in _UNIFORM:
    _a.flags.writeable = False


@functools.lru_cache(maxsize=64)
def _levels(kind: str, n: int, table: tuple):
    nodes, weights = np.polynomial.legendre.leggauss(n)
    edges = np.concatenate([[0.0], np.cumsum(weights / 2.0)])
    edges[-1] = 1.0                                  # U_J = 1: the last cell ends at u = 1
    w = np.diff(edges)
    if kind == "exponential":
        # ∫_u^1 Q(v) dv with Q(v) = −ln(1 − v): (1 − u)(1 − ln(1 − u)) = E[x; x > Q(u)]
        upper = (1.0 - edges) - xlogy(1.0 - edges, 1.0 - edges)
        x = (upper[:-1] - upper[1:]) / w
    else:  # "table": Q linear between the knots u_i = i/(n − 1)
        q = np.asarray(table, dtype=float)
        knots = np.linspace(0.0, 1.0, q.size)
        below = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(knots))])
        k = np.clip(np.searchsorted(knots, edges, side="right") - 1, 0, q.size - 2)
        qe = np.interp(edges, knots, q)
        cumulative = below[k] + 0.5 * (q[k] + qe) * (edges - knots[k])   # ∫_0^U Q
        x = np.diff(cumulative) / w / cumulative[-1]                      # mean 1
    x = x / (w @ x)          # the rounding of the sums: Σ w x = 1 to the last bit or two
    for a in (x, w):
        a.flags.writeable = False
    return x, w


@functools.lru_cache(maxsize=64)
def uniform_params(p):
    """``p`` with the paper's single force level (``force_distribution =
    "uniform"``): the law each level of :func:`level_states` obeys."""
    return p.replace(force_distribution="uniform", force_table=())


def level_states(x, eps, kappa, nu):
    """The scaled states of the levels x (J,): ε/x_j (..., J, 2, 2),
    κ/x_j (..., J, 2) and ν (..., J) (the same ν for every level: it is the
    specimen's)."""
    eps, kappa, nu = np.asarray(eps), np.asarray(kappa), np.asarray(nu)
    return (eps[..., None, :, :] / x[:, None, None], kappa[..., None, :] / x[:, None],
            np.broadcast_to(nu[..., None], nu.shape + x.shape))


def level_sum(weights, values, core_ndim: int):
    """Σ_j weights_j values[..., j, <core>]: the level axis is the one before
    the last ``core_ndim`` axes."""
    values = np.asarray(values)
    return np.tensordot(np.moveaxis(values, values.ndim - core_ndim - 1, -1), weights,
                        axes=([-1], [0]))
