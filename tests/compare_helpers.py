"""Shared helpers for the compare tests (synthetic contact sets, strict JSON)."""

from __future__ import annotations

import json

import numpy as np


def strict_loads(text: str):
    """``json.loads`` that refuses NaN, Infinity and -Infinity (not JSON)."""
    def refuse(c):
        raise ValueError(f"non-strict JSON constant {c}")
    return json.loads(text, parse_constant=refuse)


def sample_directions(rng, n, a, theta0):
    """n directions from E(θ) = (1/2π)[1 + a cos 2(θ − θ0)] on [0, 2π) (rejection)."""
    out = np.empty(0)
    while out.size < n:
        th = rng.uniform(0.0, 2 * np.pi, 2 * n)
        keep = rng.uniform(0.0, 1.0 + a, th.size) < 1.0 + a * np.cos(2 * (th - theta0))
        out = np.concatenate([out, th[keep]])
    return out[:n]
