"""The path comparison (compare.path_table = compare.model_path_curves on
compare.dem_path_table, compare.score_path) on planted
answers: an affinely deformed lattice as the DEM run (the region's best-fit
strain is the planted one), the closed-form ν of the exact form on the
"DEM's kinematics" curve, the model's history interpolated for "same test"
(NaN beyond it), and RMS z of planted errors."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

import compare
import continuum
import dem

R = 0.005
STRAINS = [(0.0, 0.0), (0.002, -0.005), (0.005, -0.01), (0.009, -0.015)]


class FakeRun:
    """A dem.Run stand-in: a square patch of a hexagonal lattice deformed
    homogeneously by diag(ε11, ε22) at each snapshot, contacts kept (at the
    midpoints, fn = −1 N); its history's q/p is not the snapshots' (the
    path must not take it: tests/test_compare_stress.py plants both)."""

    def __init__(self):
        i, j = np.meshgrid(np.arange(24), np.arange(24))
        self.x0 = np.column_stack([(2 * R * (i + 0.5 * (j % 2))).ravel(),
                                   (np.sqrt(3) * R * j).ravel()])
        self.pairs = cKDTree(self.x0).query_pairs(2 * R * (1 + 1e-9), output_type="ndarray")
        e11, e22 = np.array(STRAINS).T
        self.history = pd.DataFrame({"eps11": e11, "eps22": e22,
                                     "q_over_p": [0.0, 0.2, 0.3, 0.25]})
        self.n_snapshots = len(STRAINS)

    def snapshot(self, k):
        e11, e22 = STRAINS[k]
        x = self.x0 * np.array([1 + e11, 1 + e22])
        p = pd.DataFrame({"id": np.arange(len(x)), "x": x[:, 0], "y": x[:, 1], "r": R,
                          "theta_p": 0.0, "vx": 0.0, "vy": 0.0, "spin": 0.0})
        d = x[self.pairs[:, 1]] - x[self.pairs[:, 0]]
        n = d / np.linalg.norm(d, axis=1)[:, None]
        mid = 0.5 * (x[self.pairs[:, 0]] + x[self.pairs[:, 1]])
        c = pd.DataFrame({"i": self.pairs[:, 0], "j": self.pairs[:, 1],
                          "cx": mid[:, 0], "cy": mid[:, 1],
                          "nx": n[:, 0], "ny": n[:, 1], "fn": -1.0, "ft": 0.0, "mode": "MS",
                          "kind": "particle"})
        return dem.Snapshot(p, c)


class FakeModel:
    """The paper's parameters and a homogeneous history to −ε22 = 1.2 %."""

    def __init__(self):
        self.params = continuum.paper_params()
        e22 = np.linspace(0.0, -0.012, 13)
        self.history = pd.DataFrame({"eps22": e22, "eps11": -0.4 * e22, "nu": 0.2 - 0.5 * e22})


@pytest.fixture(scope="module")
def path():
    return compare.path_table(FakeRun(), FakeModel(), exclude=0, grid=360)


def test_path_strain_is_the_planted_homogeneous_strain(path):
    e11, e22 = np.array(STRAINS).T
    np.testing.assert_allclose(path["eps11"], e11, atol=1e-12)
    np.testing.assert_allclose(path["eps22"], e22, atol=1e-12)
    np.testing.assert_allclose(path["eps12"], 0.0, atol=1e-12)
    np.testing.assert_allclose(path["eps_vol"], e11 + e22, atol=1e-12)
    np.testing.assert_allclose(path["eps22_boundary"], e22)
    # the DEM's q/p: the Love–Weber stress of each snapshot's contacts, not the history's
    run = FakeRun()
    lw = [compare.love_weber(s, compare.region_mask(s, exclude=0))
          for s in map(run.snapshot, range(run.n_snapshots))]
    np.testing.assert_array_equal(path["q_over_p_dem"], [s.q_over_p for s in lw])
    np.testing.assert_array_equal(path["q_over_p_dem_se"], [s.q_over_p_se for s in lw])
    assert np.all(np.abs(path["q_over_p_dem"] - run.history["q_over_p"])[1:] > 0.1)
    for m in compare.PATH_MEASURES:
        for curve in compare.PATH_CURVES:
            assert f"{m}_{curve}" in path


def test_model_on_the_dem_kinematics(path):
    """ν of the exact form, 1 − (1 − ν0)/((1 + ε11)(1 + ε22)); at snapshot 0
    the model at rest: Z = N(ν0), q/p = 0, no sliding, no empty bin."""
    p = continuum.paper_params()
    e11, e22 = np.array(STRAINS).T
    np.testing.assert_allclose(path["nu_model_kinematic"],
                               1 - (1 - p.nu0) / ((1 + e11) * (1 + e22)), rtol=1e-12)
    r0 = path.iloc[0]
    assert r0["Z_model_kinematic"] == pytest.approx(float(continuum.coordination_number(p.nu0)))
    assert r0["q_over_p_model_kinematic"] == pytest.approx(0.0, abs=1e-12)
    assert r0["sliding_fraction_model_kinematic"] == 0.0
    assert r0["empty_fraction_model_kinematic"] == 0.0
    # the lattice's contacts: fn = −1 N everywhere, Z of its interior (6 at most)
    assert (path["fn_mean_dem"] == 1.0).all() and (path["Z_dem"] < 6).all()


def test_model_same_test_interpolates_its_history_and_stops_at_its_end(path):
    """The model's history ends at −ε22 = 1.2 %: the row at 1.5 % has NaN;
    at 1 % the state is (ε11, ε22) = (0.004, −0.01), ν = 0.205."""
    assert path["q_over_p_model_test"].isna().tolist() == [False, False, False, True]
    p = continuum.paper_params()
    s = compare.model_sample(p, np.diag([0.004, -0.01]), nu=0.205, grid=360)
    assert path["q_over_p_model_test"].iloc[2] == pytest.approx(s.q_over_p, rel=1e-9)
    assert path["nu_model_test"].iloc[2] == pytest.approx(0.205, rel=1e-12)


def test_model_kinematic_is_nan_where_nu_leaves_the_range_of_2_16():
    """ν0 0.002 above the lower end of NU_RANGE (N(ν) = 6): the first
    compressed snapshot takes the exact-form ν below it (det(I + ε) =
    1.002 · 0.995), where the model is undefined: NaN from there on, the
    measures at rest kept."""
    model = FakeModel()
    nu0 = continuum.NU_RANGE[0] + 0.002
    model.params = continuum.paper_params(nu0=nu0)
    assert 1 - (1 - nu0) / (1.002 * 0.995) < continuum.NU_RANGE[0]
    t = compare.path_table(FakeRun(), model, exclude=0, grid=360, snapshots=[0, 1, 3])
    for m in compare.PATH_MEASURES:
        assert t[f"{m}_model_kinematic"].iloc[1:].isna().all(), m
    assert t["nu_model_kinematic"].iloc[0] == pytest.approx(nu0, rel=1e-12)
    assert t["Z_model_kinematic"].iloc[0] == pytest.approx(
        float(continuum.coordination_number(nu0)))


def _planted():
    rows = []
    for k, (qd, qm, td, tm) in enumerate(((0.0, 0.0, 89.0, -89.0), (0.1, 0.15, 89.0, -89.0),
                                          (0.2, 0.3, 89.0, 80.0), (0.3, 0.35, 10.0, 10.0))):
        r = {"snapshot": k, "eps22_boundary": -0.005 * k}
        for m in compare.PATH_MEASURES:
            r.update({f"{m}_dem": 1.0, f"{m}_dem_se": 0.0, f"{m}_model_kinematic": 1.0,
                      f"{m}_model_test": 1.0})
        r.update(q_over_p_dem=qd, q_over_p_model_kinematic=qm, q_over_p_model_test=np.nan,
                 theta_c_dem=math.radians(td), theta_c_model_kinematic=math.radians(tm),
                 a_c_dem=0.3, a_c_dem_se=0.01 if k < 3 else 0.2, a_c_model_kinematic=0.3,
                 a_c_model_test=0.3, fn_mean_dem=1000.0, fn_mean_model_kinematic=1100.0)
        rows.append(r)
    return pd.DataFrame(rows)


def test_several_models_on_one_pass_over_the_dem_snapshots(path):
    """dem_path_table reads each snapshot once; model_path_curves of any
    model on it is path_table of that model: the DEM columns unchanged, the
    model's kinematic ν the exact form of its own ν0."""
    class CountingRun(FakeRun):
        reads = 0

        def snapshot(self, k):
            CountingRun.reads += 1
            return super().snapshot(k)

    run = CountingRun()
    side = compare.dem_path_table(run, exclude=0)
    assert CountingRun.reads == run.n_snapshots
    assert not any(c.endswith(("_model_kinematic", "_model_test")) for c in side)
    other = FakeModel()
    nu0 = 0.21
    other.params = continuum.paper_params(nu0=nu0)
    for model, expected in ((FakeModel(), path),
                            (other, compare.path_table(FakeRun(), other, exclude=0, grid=360))):
        got = compare.model_path_curves(side, model, grid=360)
        assert list(got.columns) == list(expected.columns)
        pd.testing.assert_frame_equal(got, expected, check_exact=False, rtol=1e-12)
    e11, e22 = np.array(STRAINS).T
    np.testing.assert_allclose(compare.model_path_curves(side, other, grid=360)["nu_model_kinematic"],
                               1 - (1 - nu0) / ((1 + e11) * (1 + e22)), rtol=1e-12)
    assert CountingRun.reads == run.n_snapshots


def test_score_path_rms_z_of_planted_errors():
    """q/p errors 0, 0.05, 0.1, 0.05 (τ = 0.05, σ = 0): z = 0, 1, 2, 1; peak
    at snapshot 1: pre-peak RMS z = √½, post-peak √(5/2); the test curve
    (all NaN) has n = 0 and no verdict.  θ_c: 89° vs −89° is 2° (axial);
    the last row's a_c is below 3 noise floors (3 √(π/2) · 0.2): skipped.
    fn_mean (force scales paired): 10 % relative error, τ = 0.1: z = 1."""
    t = compare.score_path(_planted(), peak_snapshot=1, forces_paired=True)
    t = t.set_index(["measure", "model", "part"]).sort_index()
    assert list(t.reset_index().columns) == list(compare.PATH_SCORE_COLUMNS)
    q = t.loc[("q_over_p", "kinematic")]
    assert q.loc["pre-peak", "rms_z"] == pytest.approx(math.sqrt(0.5), rel=1e-12)
    assert q.loc["post-peak", "rms_z"] == pytest.approx(math.sqrt(2.5), rel=1e-12)
    assert q.loc["pre-peak", "passed"] and not q.loc["post-peak", "passed"]
    assert (q.loc["pre-peak", "strain_from"], q.loc["pre-peak", "strain_to"]) == (0.0, 0.005)
    assert t.loc[("q_over_p", "test", "pre-peak"), "n"] == 0
    assert t.loc[("q_over_p", "test", "pre-peak"), "passed"] is None
    th = t.loc[("theta_c", "kinematic")]
    assert th.loc["pre-peak", "rms_error"] == pytest.approx(math.radians(2.0), rel=1e-9)
    assert th.loc["post-peak", "n"] == 1     # snapshot 3 skipped
    # the strain range is that of the scored snapshot 2 alone; unscored: the part's
    assert (th.loc["post-peak", "strain_from"], th.loc["post-peak", "strain_to"]) == (0.01, 0.01)
    assert (q.loc["post-peak", "strain_from"], q.loc["post-peak", "strain_to"]) == (0.01, 0.015)
    assert th.loc["post-peak", "rms_error"] == pytest.approx(math.radians(9.0), rel=1e-9)
    fn = t.loc[("fn_mean", "kinematic", "pre-peak")]
    assert fn["rms_z"] == pytest.approx(1.0, rel=1e-12) and fn["passed"]
    assert fn["status"] == "scored" and q.loc["pre-peak", "status"] == "scored"
    assert t.loc[("q_over_p", "test", "pre-peak"), "status"].startswith("not scored: no snapshot")


def test_score_path_leaves_unpaired_force_scales_unscored():
    """Without calibrated f_initial the two force scales are set apart: the
    fn_mean rows have no snapshot scored, no verdict and say why; every
    other row is as with paired forces."""
    paired = compare.score_path(_planted(), peak_snapshot=1, forces_paired=True)
    t = compare.score_path(_planted(), peak_snapshot=1)
    fn = t[t["measure"] == "fn_mean"]
    assert len(fn) == 4 and (fn["n"] == 0).all() and fn["passed"].isna().all()
    assert (fn["status"] == compare.FORCES_UNPAIRED).all()
    assert "f_initial is not calibrated" in compare.FORCES_UNPAIRED
    rest = t["measure"] != "fn_mean"
    pd.testing.assert_frame_equal(t[rest], paired[rest])
