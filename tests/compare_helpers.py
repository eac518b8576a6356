"""Shared helpers for the compare tests (synthetic contact sets)."""

from __future__ import annotations

import numpy as np


def sample_directions(rng, n, a, theta0):
    """n directions from E(θ) = (1/2π)[1 + a cos 2(θ − θ0)] on [0, 2π) (rejection)."""
    out = np.empty(0)
    while out.size < n:
        th = rng.uniform(0.0, 2 * np.pi, 2 * n)
        keep = rng.uniform(0.0, 1.0 + a, th.size) < 1.0 + a * np.cos(2 * (th - theta0))
        out = np.concatenate([out, th[keep]])
    return out[:n]
