"""The band analysis of scripts/dem_band_figure.py on fields with known answers."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

_spec = importlib.util.spec_from_file_location(
    "dem_band_figure", Path(__file__).resolve().parents[1] / "scripts" / "dem_band_figure.py")
bf = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bf)


def _grid(n=40, d=1.0, seed=0):
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.arange(n) * d, np.arange(2 * n) * d * math.sqrt(3) / 2)
    x = x + 0.5 * d * (np.arange(2 * n)[:, None] % 2)
    pts = np.column_stack([x.ravel(), y.ravel()])
    return pts + rng.normal(0, 0.02 * d, pts.shape)


def test_local_strain_of_affine_map_is_exact():
    x0 = _grid()
    F = np.array([[1.01, 0.004], [-0.002, 0.985]])
    x1 = x0 @ F.T
    gamma, rot = bf.local_strain(x0, x1, 1.0)
    e = 0.5 * (F + F.T) - np.eye(2)
    want = math.hypot(0.5 * (e[0, 0] - e[1, 1]), e[0, 1])
    np.testing.assert_allclose(gamma, want, rtol=1e-9)
    np.testing.assert_allclose(rot, 0.5 * (F[1, 0] - F[0, 1]), rtol=1e-9)


@pytest.mark.parametrize("beta", [35.0, 128.0])
def test_band_scan_finds_planted_band(beta):
    """A Gaussian strain band of FWHM 3 d at angle beta through the centre."""
    d = 1.0
    x = _grid(seed=1)
    c = x.mean(axis=0)
    b = math.radians(beta)
    nrm = np.array([-math.sin(b), math.cos(b)])
    xi = (x - c) @ nrm
    w = 3.0 / 2.3548
    rng = np.random.default_rng(2)
    value = 0.01 + np.exp(-0.5 * (xi / w) ** 2) + rng.uniform(0, 0.05, len(x))
    keep = np.ones(len(x), bool)
    res = bf.band_scan(x, value, d, keep, strip=3)
    assert abs(res["beta_deg"] - beta) <= 2.0
    np.testing.assert_allclose(res["xi0"], c @ nrm, atol=1.0)
    np.testing.assert_allclose(res["thickness_d"], 3.0, rtol=0.15)
    assert res["angle_to_x1_deg"] == pytest.approx(min(res["beta_deg"], 180 - res["beta_deg"]))


def test_displacement_width_of_erf_profile():
    """Tangential displacement jumping across a band of strain FWHM 4 d, on
    top of a homogeneous deformation."""
    from scipy.special import erf
    d = 1.0
    x0 = _grid(seed=3)
    c = x0.mean(axis=0)
    b = math.radians(50.0)
    s = np.array([math.cos(b), math.sin(b)])
    nrm = np.array([-math.sin(b), math.cos(b)])
    xi = (x0 - c) @ nrm
    w = 4.0 / 2.3548
    u = 0.5 * (1 + erf(xi / (math.sqrt(2) * w)))
    x1 = x0 + 0.8 * u[:, None] * s + (x0 - c) @ np.array([[0.01, 0.003], [0.0, -0.02]]).T
    got = bf.displacement_width(x0, x1, d, np.ones(len(x0), bool), 50.0, float(c @ nrm))
    np.testing.assert_allclose(got, 4.0, rtol=0.05)
