"""compare.contact_kinematics on planted answers: an affine deformation of a
packing (centres follow H, spins equal its rotation) gives slopes 1 and the
affine Δu exactly; rigid clusters (each translated with H at its centroid
and rotated rigidly, no contact between clusters) give slope 0; contacts
removed in the second snapshot are counted as lost in their direction."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

import compare
import dem

R = 0.005


TILT = np.radians(5.0)  # contact directions 5°, 65°, 125°: bin centres, off the bin edges


def lattice(n=16):
    """Hexagonal lattice of touching disks of radius R (ids 0 … n²−1), rows
    at TILT to x1."""
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    x = 2 * R * (i + 0.5 * (j % 2))
    y = 2 * R * np.sqrt(3) / 2 * j
    c, s = np.cos(TILT), np.sin(TILT)
    return np.column_stack([x.ravel(), y.ravel()]) @ np.array([[c, -s], [s, c]]).T


def snapshot(xy, angle, pairs):
    m = len(xy)
    p = pd.DataFrame({"id": np.arange(m), "x": xy[:, 0], "y": xy[:, 1], "r": R, "theta_p": angle,
                      "vx": 0.0, "vy": 0.0, "spin": 0.0})
    d = xy[pairs[:, 1]] - xy[pairs[:, 0]]
    n = d / np.linalg.norm(d, axis=1)[:, None]
    c = pd.DataFrame({"i": pairs[:, 0], "j": pairs[:, 1], "cx": 0.0, "cy": 0.0, "nx": n[:, 0],
                      "ny": n[:, 1], "fn": -1.0, "ft": 0.0, "mode": "MS", "kind": "particle"})
    return dem.Snapshot(p, c)


def touching(xy):
    return cKDTree(xy).query_pairs(2 * R * (1 + 1e-9), output_type="ndarray")


H = np.array([[0.004, 0.0015], [-0.0005, -0.006]])


def test_affine_deformation_gives_slopes_one():
    x0 = lattice()
    pairs = touching(x0)
    x1 = x0 @ (np.eye(2) + H).T + np.array([1e-4, -2e-4])
    omega = 0.5 * (H[1, 0] - H[0, 1])
    k = compare.contact_kinematics(snapshot(x0, 0.0, pairs), snapshot(x1, omega, pairs),
                                   exclude=0)
    np.testing.assert_allclose(k.strain, H, atol=1e-13)
    assert k.affinity_n == pytest.approx(1.0, abs=1e-9)
    assert k.affinity_t == pytest.approx(1.0, abs=1e-9)
    t = k.table
    assert list(t.columns) == list(compare.KINEMATICS_COLUMNS) and len(t) == 18
    filled = t["n_persisting"] > 0
    # the tilted hexagonal lattice has contacts at 5°, 65°, 125° only (bin centres)
    assert sorted(np.round(np.degrees(t.loc[filled, "theta"])).astype(int)) == [5, 65, 125]
    np.testing.assert_allclose(t.loc[filled, "du_n"], t.loc[filled, "du_n_affine"], atol=1e-15)
    np.testing.assert_allclose(t.loc[filled, "du_t"], t.loc[filled, "du_t_affine"], atol=1e-15)
    # the contacts along the rows (5°): Δu_n = ℓ n·E n, Δu_t = ℓ t·E n by hand
    n, tt, E = np.array([np.cos(TILT), np.sin(TILT)]), np.array([-np.sin(TILT), np.cos(TILT)]), \
        0.5 * (H + H.T)
    row = t.iloc[0]
    assert row["du_n"] == pytest.approx(2 * R * n @ E @ n, rel=1e-9)
    assert row["du_t"] == pytest.approx(2 * R * tt @ E @ n, rel=1e-9)
    assert (k.n_lost, k.n_gained, k.n_persisting) == (0, 0, len(pairs))
    assert k.affinity_n_se < 1e-9 and k.affinity_t_se < 1e-9  # no residual


def test_affinity_standard_error_of_planted_spin_noise():
    """The affine deformation with an independent random spin ε_i (spread σ)
    added to every disk: Δu_t gains −R(ε_i + ε_j), Δu_n and the fitted H
    nothing.  So the tangential slope stays 1 within its error, and its
    standard error is √(2R²σ² / Σa²) (the residual's variance is 2R²σ²) —
    to the sampling accuracy of a variance over ~700 contacts (10 %)."""
    x0 = lattice()
    pairs = touching(x0)
    x1 = x0 @ (np.eye(2) + H).T
    omega = 0.5 * (H[1, 0] - H[0, 1])
    sigma = 2e-4
    eps = np.random.default_rng(3).normal(0.0, sigma, len(x0))
    k = compare.contact_kinematics(snapshot(x0, 0.0, pairs), snapshot(x1, omega + eps, pairs),
                                   exclude=0)
    E = 0.5 * (H + H.T)
    d = x0[pairs[:, 1]] - x0[pairs[:, 0]]
    n = d / np.linalg.norm(d, axis=1)[:, None]
    tt = np.column_stack([-n[:, 1], n[:, 0]])
    a = 2 * R * np.einsum("ka,ab,kb->k", tt, E, n)
    expected = np.sqrt(2 * R * R * sigma ** 2 / np.sum(a * a))
    assert k.affinity_t_se == pytest.approx(expected, rel=0.10)
    assert abs(k.affinity_t - 1.0) < 4 * k.affinity_t_se
    assert k.affinity_n == pytest.approx(1.0, abs=1e-9) and k.affinity_n_se < 1e-9


def test_rigid_clusters_give_slope_zero():
    """Four quadrant clusters pulled apart (no contact between them), each
    moved by H at its centroid and rotated rigidly by ω about it: the region
    strain is about H, the contacts inside a cluster do not move relative to
    each other (|Δu| = ℓ |R(ω) − I| n − ℓ ω t = O(ℓ ω²)), so the slopes are 0."""
    x = lattice(20)
    centre = x.mean(axis=0)
    quad = (x[:, 0] > centre[0]).astype(int) + 2 * (x[:, 1] > centre[1])
    x0 = x + 3 * R * np.sign(x - centre)  # gaps of 6 R between the quadrants
    pairs = touching(x0)
    assert np.all(quad[pairs[:, 0]] == quad[pairs[:, 1]])
    omega = 0.002
    rot = np.array([[np.cos(omega), -np.sin(omega)], [np.sin(omega), np.cos(omega)]])
    x1 = np.empty_like(x0)
    for q in range(4):  # four clusters
        sel = quad == q
        c = x0[sel].mean(axis=0)
        x1[sel] = c + c @ H.T + (x0[sel] - c) @ rot.T
    k = compare.contact_kinematics(snapshot(x0, 0.0, pairs), snapshot(x1, omega, pairs),
                                   exclude=0)
    assert np.abs(k.strain - H).max() < 0.5 * np.abs(H).max()   # the clusters carry the strain
    assert abs(k.affinity_n) < 1e-3 and abs(k.affinity_t) < 1e-3
    filled = k.table["n_persisting"] > 0
    assert np.all(np.abs(k.table.loc[filled, "du_t"]) < 1e-3 * np.abs(
        k.table.loc[filled, "du_t_affine"]).max())


def test_lost_and_gained_contacts_by_direction():
    """Removing the horizontal contacts from the second snapshot loses them
    in the 0°–10° bin; nothing is gained; the region excludes boundary disks."""
    x0 = lattice()
    pairs = touching(x0)
    d = x0[pairs[:, 1]] - x0[pairs[:, 0]]
    horizontal = np.abs(np.arctan2(d[:, 1], d[:, 0]) - TILT) < 1e-9  # along the rows
    k = compare.contact_kinematics(snapshot(x0, 0.0, pairs), snapshot(x0, 0.0, pairs[~horizontal]),
                                   exclude=0)
    assert k.table["lost"].iloc[0] == horizontal.sum() and k.table["lost"].iloc[1:].sum() == 0
    assert k.n_lost == horizontal.sum() and k.n_gained == 0
    assert k.table["gained"].sum() == 0
    # the affine prediction of no deformation is zero: the slopes are undefined
    assert np.isnan(k.affinity_n) and np.isnan(k.affinity_t)
    sub = compare.contact_kinematics(snapshot(x0, 0.0, pairs), snapshot(x0, 0.0, pairs),
                                     particles=np.arange(40), exclude=0)
    assert sub.n_persisting < len(pairs)
