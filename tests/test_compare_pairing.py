"""Stage pairing: which DEM snapshots stand for the model's stages."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

import compare


def _grid(n=30, d=1.0):
    x, y = np.meshgrid(np.arange(n) * d, np.arange(n) * d)
    return np.column_stack([x.ravel(), y.ravel()])


def _snap(xy, ids=None):
    n = xy.shape[0]
    ids = np.arange(n) if ids is None else ids
    return SimpleNamespace(particles=pd.DataFrame({"id": ids, "x": xy[:, 0], "y": xy[:, 1],
                                                   "r": np.full(n, 0.5), "theta_p": np.zeros(n)}))


def test_band_particles_is_the_strip_of_the_reference_snapshot():
    """Band at β = 30° through ξ0 = 8 (ξ = x·(−sin β, cos β)), FWHM 4 d: the
    mask picks exactly the reference particles with |ξ − 8| ≤ 2, matched by
    id into a snapshot whose rows are permuted."""
    xy = _grid()
    beta = math.radians(30.0)
    xi = xy @ np.array([-math.sin(beta), math.cos(beta)])
    band = SimpleNamespace(beta_deg=30.0, xi0=8.0, thickness_d=4.0)
    ref = _snap(xy)
    perm = np.random.default_rng(0).permutation(xy.shape[0])
    later = _snap(xy[perm] + 0.1, ids=perm)
    mask = compare.band_particles(later, band, ref)
    np.testing.assert_array_equal(mask, (np.abs(xi - 8.0) <= 2.0)[perm])
    assert 100 < mask.sum() < 200


def test_model_band_shear_is_half_the_engineering_shear():
    """Simple shear Γ: ε12 = Γ/2, ε11 = ε22 = 0, so γ = Γ/2."""
    band = pd.DataFrame({"shear": [0.0, 0.04, 0.098]})
    assert compare.model_band_shear(band) == pytest.approx(0.049, rel=1e-12)
    assert compare.shear_strain(np.array([[0.0, 0.049], [0.049, 0.0]])) == pytest.approx(0.049)
    assert compare.model_band_shear(band.iloc[:0]) == 0.0


def test_model_band_shear_counts_the_band_dilation():
    """A band at β = 65° (normal n = (−sin β, cos β), direction t = (cos β,
    sin β)) with shear Γ = du_t/dy = 0.10 and dilation δ = du_n/dy = 0.06
    since the bifurcation: the centre strain increment is
    sym((Γ t + δ n) ⊗ n), whose tensor shear is ½√(Γ² + δ²) = 0.05831 (the
    DEM's γ of the same deformation), not Γ/2 = 0.05 (16.6 % low; the
    paper's model has δ/Γ ≈ 0.61 at the end of its band stage)."""
    beta = math.radians(65.0)
    n = np.array([-math.sin(beta), math.cos(beta)])
    t = np.array([math.cos(beta), math.sin(beta)])
    e0 = np.array([[0.29, 0.0], [0.0, -0.27]])             # the bifurcation state
    rows = []
    for G in (0.0, 0.05, 0.10):
        H = e0 + np.outer(G * t + 0.6 * G * n, n)
        H[0, 1], H[1, 0] = H[0, 1] + 0.01 * G, H[1, 0] - 0.01 * G   # a rotation part
        rows.append({"shear": G, "eps11": H[0, 0], "eps22": H[1, 1], "eps12": H[0, 1],
                     "eps21": H[1, 0]})
    band = pd.DataFrame(rows)
    expected = 0.5 * math.hypot(0.10, 0.06)
    assert compare.model_band_shear(band) == pytest.approx(expected, rel=1e-12)
    # the same as the Falk & Langer γ of that deformation of a lattice
    xy = _grid(10)
    F = np.eye(2) + np.outer(0.10 * t + 0.06 * n, n)
    assert compare.local_strain(xy, xy @ F.T, 1.0).gamma[55] == pytest.approx(expected, rel=1e-12)


def test_stage_snapshots_find_the_first_snapshot_at_the_model_shear():
    """Homogeneous simple shear u_x = Γ_k y with Γ_k = 0.02 k: the Falk &
    Langer γ between snapshots 3 and k is (Γ_k − Γ_3)/2 = 0.01 (k − 3), so
    the band particles reach γ = 0.04 first at k = 7; stage 2 is the onset
    window's first snapshot."""
    xy = _grid()
    snaps = [_snap(xy + np.column_stack([0.02 * k * xy[:, 1], 0 * xy[:, 1]])) for k in range(12)]
    run = SimpleNamespace(n_snapshots=len(snaps), snapshot=lambda k: snaps[k])
    ba = SimpleNamespace(onset=SimpleNamespace(k0=3),
                         band=SimpleNamespace(beta_deg=0.0, xi0=15.0, thickness_d=6.0, k0=3))
    out = compare.stage_snapshots(run, ba, target_shear=0.04 - 1e-9)
    assert (out[1], out[2], out[3]) == (0, 3, 7)
    ks, gs = zip(*out["band_shear"])
    assert ks == (3, 4, 5, 6, 7)
    np.testing.assert_allclose(gs, 0.01 * (np.array(ks) - 3), rtol=1e-9, atol=1e-15)
    # never reached: stage 3 is None; no onset: neither 2 nor 3
    assert compare.stage_snapshots(run, ba, target_shear=1.0)[3] is None
    none = compare.stage_snapshots(run, SimpleNamespace(onset=None, band=ba.band), 0.07)
    assert (none[2], none[3]) == (None, None)


def test_stages_the_model_does_not_reach_are_marked_not_scored():
    """A DEM that localises (stages 1–3) against a model that does not
    bifurcate (stage 1 only): stage 1 is scored as by score_stages, stages 2
    and 3 get one unscored row each saying why."""
    from compare.pairing._comparison import stage_scores
    dem_row = {"a_c": 0.10, "theta_c": 0.0, "a_c_se": 0.01, "theta_c_se": 0.05, "Z": 3.9}
    stages = pd.DataFrame([{"stage": k, "source": "dem", "axial_strain": 0.01 * (k - 1), **dem_row}
                           for k in (1, 2, 3)]
                          + [{"stage": 1, "source": "model", "axial_strain": 0.0, "a_c": 0.10,
                              "theta_c": np.pi / 2, "Z": 4.0}])
    t = stage_scores(stages, None, [])
    one = t[t["stage"] == 1].set_index("measure")
    assert (one["status"] == "scored").all()
    assert float(one.loc["Z", "z"]) == pytest.approx(0.4, rel=1e-12)   # |3.9 − 4.0| / 0.25
    rest = t[t["stage"] > 1]
    assert rest["stage"].tolist() == [2, 3] and (rest["measure"] == "all").all()
    assert (rest["status"] == "not reached by the model (no bifurcation)").all()
    assert rest["z"].isna().all() and rest["passed"].isna().all()


def test_stages_neither_side_reaches_say_so():
    """A DEM without localisation onset (stage 1 only) against a model without
    bifurcation (stage 1 only), as in the like-for-like runs at μ = 0.5:
    stages 2 and 3 say that neither side reaches them; one the model reaches
    but the DEM does not says the DEM alone."""
    from compare.pairing._comparison import stage_scores
    one = [{"stage": 1, "source": s, "axial_strain": 0.0, "Z": 4.0} for s in ("dem", "model")]
    t = stage_scores(pd.DataFrame(one), None, [2, 3])
    rest = t[t["stage"] > 1]
    assert rest["stage"].tolist() == [2, 3]
    assert (rest["status"] == "not reached by the DEM nor by the model (no bifurcation)").all()
    model2 = one + [{"stage": 2, "source": "model", "axial_strain": 0.02, "Z": 4.0}]
    t = stage_scores(pd.DataFrame(model2), None, [2, 3]).set_index("stage")["status"]
    assert (t[2], t[3]) == ("not reached by the DEM",
                            "not reached by the DEM nor by the model (no bifurcation)")
