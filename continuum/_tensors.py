"""The small tensor vocabulary of the paper (2D): permutation symbol e_αβ3,
Kronecker δ, the m-frame and the Appendix's W tensors.

All arrays are plain numpy; indices follow the paper's order.
"""

from __future__ import annotations

import numpy as np

__all__ = ["EPS", "DELTA", "m_frame", "w_tensors", "rotation"]

#: Permutation symbol e_αβ3: e_12 = +1, e_21 = −1.
EPS = np.array([[0.0, 1.0], [-1.0, 0.0]])
#: Kronecker delta δ_αβ.
DELTA = np.eye(2)


def m_frame(m_angle: float) -> tuple[np.ndarray, np.ndarray]:
    """(m, m⊥): m = (cos, sin) of m_angle and m⊥ = m rotated by +90°.

    m⊥_β = e_φβ3 m_φ, so a contact normal at angle θ from m is
    n = cos θ m + sin θ m⊥ and its tangent t = (−n2, n1) = −sin θ m + cos θ m⊥.
    """
    m = np.array([np.cos(m_angle), np.sin(m_angle)])
    return m, np.array([-m[1], m[0]])


def w_tensors(m_angle: float) -> np.ndarray:
    """The Appendix's W_αβ1, W_αβ2, W_αβ3 stacked as W[k-1, α, β].

    W_αβ1 = m_α m_β, W_αβ2 = e_φβ3 W_αφ1 + e_φα3 W_φβ1, W_αβ3 = δ_αβ − W_αβ1,
    so that n_α n_β = cos²θ W1 + sinθ cosθ W2 + sin²θ W3.
    """
    m, _ = m_frame(m_angle)
    w1 = np.outer(m, m)
    w2 = np.einsum("pb,ap->ab", EPS, w1) + np.einsum("pa,pb->ab", EPS, w1)
    return np.stack([w1, w2, DELTA - w1])


def rotation(angle) -> np.ndarray:
    """Rotation matrix Q(angle) (counter-clockwise), shape (..., 2, 2)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
