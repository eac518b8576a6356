"""One shape for compare: one coarse-graining in band coordinates (planted
strips), the rotations and direction tables the report draws (planted
answers), each snapshot read once per comparison and report (counted), the
report importing nothing from compare.measures, and no module over 600 lines."""

from __future__ import annotations

import ast
import math
import shutil
from collections import Counter
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

import compare
import dem

ROOT = Path(__file__).resolve().parents[1]
R = 0.005
D = 2 * R


# ----------------------------------------------------------------------------
# band_strips: the one coarse-graining
def test_strip_means_of_a_linear_field_are_its_values_at_the_strip_means():
    """v = 2 + 3ξ averaged over strips of width 1: the strip value is 2 + 3 ξ̄
    of the strip's points (a mean is linear), counts per strip planted."""
    xi = np.array([0.1, 0.4, 0.9, 1.2, 1.3, 2.5, 2.6, 2.7, 2.8])
    s = compare.band_strips(xi, 2 + 3 * xi, origin=0.0, bin_width=1.0, n_bins=3)
    assert s.count.tolist() == [3, 2, 4]
    np.testing.assert_allclose(s.value, 2 + 3 * np.array([1.4 / 3, 1.25, 2.65]), rtol=1e-14)
    np.testing.assert_allclose(s.centre, [0.5, 1.5, 2.5], rtol=0, atol=1e-15)
    assert np.all(np.isnan(s.value_se))  # one segment: no error from the spread along the band


def test_weighted_strips_and_the_segment_standard_error():
    """Extensive values v = q w (q = 1 in segment 0 with w = 1, q = 3 in
    segment 1 with w = 3, one point of q = 100 alone in segment 2): the
    strip value is Σv/Σw = (3·1 + 9·3 + 100)/(3 + 9 + 1) = 10, the segment
    values are 1 and 3 and the lone point's segment does not count (fewer
    than MIN_PER_SEGMENT points), so the standard error is sd([1, 3])/√2 = 1."""
    n = compare.MIN_PER_SEGMENT
    assert n == 3
    xi = np.full(2 * n + 1, 0.5)
    w = np.array([1.0] * n + [3.0] * n + [1.0])
    q = np.array([1.0] * n + [3.0] * n + [100.0])
    seg = np.array([0] * n + [1] * n + [2])
    s = compare.band_strips(xi, q * w, origin=0.0, bin_width=1.0, n_bins=1, weights=w,
                            segment=seg, n_segments=3)
    assert s.value[0] == pytest.approx(10.0, rel=1e-14)
    assert s.value_se[0] == pytest.approx(1.0, rel=1e-14)
    np.testing.assert_allclose(s.segment_value[0, :2], [1.0, 3.0], rtol=1e-14)
    assert math.isnan(s.segment_value[0, 2])


def test_moving_windows_are_sums_of_whole_bins():
    """window = 2 over bins of counts 1, 2, 3: strips of 3 and 5 points,
    means of the bins' values weighted by their counts."""
    xi = np.array([0.5, 1.5, 1.5, 2.5, 2.5, 2.5])
    v = np.array([1.0, 2.0, 2.0, 3.0, 3.0, 3.0])
    s = compare.band_strips(xi, v, origin=0.0, bin_width=1.0, n_bins=3, window=2, min_count=4)
    assert s.count.tolist() == [3, 5] and s.count.dtype.kind == "i"
    assert math.isnan(s.value[0])  # below min_count
    assert s.value[1] == pytest.approx((2 * 2.0 + 3 * 3.0) / 5, rel=1e-14)
    np.testing.assert_allclose(s.centre, [1.0, 2.0])


def test_strip_profile_and_the_band_scan_use_the_one_coarse_graining():
    """strip_profile's strips are band_strips' moving windows from min ξ."""
    rng = np.random.default_rng(3)
    xi = rng.uniform(0.0, 30.0, 3000)
    v = np.sin(xi)
    c, m = compare.strip_profile(xi, v, 1.0, 3)
    s = compare.band_strips(xi, v, origin=xi.min(), bin_width=1.0,
                            n_bins=int(np.floor((xi.max() - xi.min()))) + 1, window=3)
    keep = s.count >= 15
    np.testing.assert_array_equal(c, s.centre[keep])
    np.testing.assert_array_equal(m, s.value[keep])


# ----------------------------------------------------------------------------
# the rotations the report draws
def _lattice(nx=40, ny=40):
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    xy = np.column_stack([((2 * i + (j % 2)) * R).ravel(), (j * math.sqrt(3) * R).ravel()])
    return xy


def _snapshot(xy, angle):
    n = len(xy)
    p = pd.DataFrame({"id": np.arange(n), "x": xy[:, 0], "y": xy[:, 1], "r": R, "theta_p": angle,
                      "vx": 0.0, "vy": 0.0, "spin": 0.0})
    c = pd.DataFrame(columns=["i", "j", "cx", "cy", "nx", "ny", "fn", "ft"])
    return dem.Snapshot.from_frames(p, c)


def test_rotation_profile_of_a_planted_rotation_field():
    """Disks that do not move (ω = 0) but turn by θ_p = c ξ/d across a band at
    β = 30°: every disk's θ_p − ω is c ξ/d, and each strip holds the mean
    of c ξ/d over its disks (computed here by masks), |θ_p − ω| the mean of
    its magnitude; strips of fewer than 5 disks are NaN."""
    xy = _lattice()
    beta = math.radians(30.0)
    xi0 = float(np.mean(xy @ [-math.sin(beta), math.cos(beta)]))
    xi_d = (xy @ [-math.sin(beta), math.cos(beta)] - xi0) / D
    c = 0.01
    s0, s1 = _snapshot(xy, 0.0), _snapshot(xy, c * xi_d)
    band = SimpleNamespace(beta_deg=30.0, xi0=xi0, k0=0)
    rot = compare.rotation_profile(s0, s1, D, band, s0, 0, 1, exclude=0.0)
    np.testing.assert_allclose(rot.disks["theta_p"], c * xi_d, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(rot.disks["omega"], 0.0, atol=1e-12)
    st = rot.strips
    edges = -compare.ROTATION_SPAN + compare.ROTATION_STRIP * np.arange(len(st) + 1)
    for k, row in st.iterrows():
        inside = (xi_d >= edges[k]) & (xi_d < edges[k + 1])
        assert row["n_particles"] == inside.sum()
        if inside.sum() < compare.ROTATION_MIN_DISKS:
            assert math.isnan(row["theta_p"])
            continue
        assert row["theta_p"] == pytest.approx(c * xi_d[inside].mean(), rel=1e-9, abs=1e-12)
        assert row["theta_rel_abs"] == pytest.approx(np.abs(c * xi_d[inside]).mean(), rel=1e-9)
        assert abs(row["omega"]) < 1e-12
    assert st["n_particles"].sum() > 0.5 * len(xy)


def test_direction_table_of_a_planted_snapshot():
    """Two contacts of |f_n| 2 and 6 N along x1 and one of 4 N along x2 among
    3 disks: the table's mean |f_n| per bin is 4 N at 0° and 180° (both
    sides), 4 N at 90° and 270°, NaN elsewhere; the densities integrate to
    Z = 2·3/3 = 2."""
    p = pd.DataFrame({"id": [0, 1, 2], "x": [0.0, 0.01, 0.0], "y": [0.0, 0.0, 0.01], "r": R,
                      "theta_p": 0.0, "vx": 0.0, "vy": 0.0, "spin": 0.0})
    c = pd.DataFrame({"i": [0, 0, 0], "j": [1, 1, 2], "cx": 0.0, "cy": 0.0,
                      "nx": [1.0, 1.0, 0.0], "ny": [0.0, 0.0, 1.0], "fn": [-2.0, -6.0, -4.0],
                      "ft": 0.0})
    sample = compare.dem_sample(dem.Snapshot.from_frames(p, c))
    t = compare.stage_directions({(1, "dem"): sample}, bins=4)
    assert t["theta_deg"].tolist() == [0.0, 90.0, 180.0, 270.0]
    np.testing.assert_allclose(t["fn_mean"], [4.0, 4.0, 4.0, 4.0], rtol=1e-14)
    assert float((t["density"] * np.radians(t["bin_width_deg"])).sum()) == pytest.approx(2.0)
    assert (t["Z"] == 2.0).all()
    t8 = compare.stage_directions({(1, "dem"): sample}, bins=8)
    assert t8["fn_mean"].isna().sum() == 4


# ----------------------------------------------------------------------------
# one read of each snapshot file
def test_a_cached_run_reads_each_snapshot_once(small_run_dir):
    run = compare.cached_run(dem.load_run(small_run_dir / "dem"))
    assert compare.cached_run(run) is run
    a, b = run.snapshot(1), run.snapshot(1 - run.n_snapshots)
    assert a is b and run.loads == 1
    with pytest.raises(IndexError, match="out of range"):
        run.snapshot(run.n_snapshots)
    assert run.config is run._run.config and run.history is run._run.history


def test_mpdem_report_reads_each_snapshot_file_once(tiny_run, tmp_path, monkeypatch):
    """The comparison (path, band analysis, stages, Cosserat profiles,
    kinematic test, rotations) and the report of ``mpdem report`` (the
    comparison step of ``mpdem run``): every snapshot file of the run read,
    each exactly once."""
    out = tmp_path / "run"
    shutil.copytree(tiny_run, out)
    reads = Counter()
    load = dem.Snapshot.load.__func__

    def counted(cls, path):
        reads[Path(path).name] += 1
        return load(cls, path)

    monkeypatch.setattr(dem.Snapshot, "load", classmethod(counted))
    compare.compare_dir(out)
    files = {f.name for f in (out / "dem" / "snapshots").iterdir()}
    assert set(reads) == files and set(reads.values()) == {1}, reads


# ----------------------------------------------------------------------------
# layers and sizes
def _imports(path: Path) -> set[str]:
    """The modules a file imports, relative imports resolved against its package."""
    tree = ast.parse(path.read_text())
    pkg = ".".join(path.relative_to(ROOT).with_suffix("").parts[:-1])
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = pkg.rsplit(".", node.level - 1)[0] if node.level else ""
            out.add(".".join(x for x in (base, node.module or "") if x))
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def test_the_report_page_imports_nothing_from_measures():
    """write_report draws what the Comparison holds: none of the modules of
    the page imports compare.measures (the animation, ``mpdem animate``,
    measures its frames itself and is not part of the page)."""
    page = [f for f in (ROOT / "compare" / "report").glob("*.py") if f.name != "_animate.py"]
    assert len(page) >= 10
    bad = {f.name: sorted(m for m in _imports(f) if m.startswith("compare.measures"))
           for f in page}
    assert not any(bad.values()), bad
    # the check sees a relative import of measures
    probe = ROOT / "compare" / "report" / "_animate.py"
    assert any(m.startswith("compare.measures") for m in _imports(probe))


def test_no_module_of_the_three_packages_is_over_600_lines():
    long = {str(f.relative_to(ROOT)): n for pkg in ("continuum", "dem", "compare")
            for f in (ROOT / pkg).rglob("*.py")
            if (n := len(f.read_text().splitlines())) > 600}
    assert not long, long


def test_the_comparison_summary_and_mpdem_show_read_its_files(tiny_run, capsys):
    """Comparison.summary (sweep.csv's dem_ columns) holds the values of
    band.json and kinematics.json, read here as plain JSON; ``mpdem show``
    prints the kinematic test and the Cosserat line."""
    import json

    from compare.workbench._cli import main

    c = compare.Comparison.load(tiny_run / "compare")
    s = c.summary()
    assert tuple(s) == compare.COMPARISON_SUMMARY_KEYS
    band = json.loads((tiny_run / "compare" / "band.json").read_text())
    kin = json.loads((tiny_run / "compare" / "kinematics.json").read_text())["tests"]
    assert s["peak_q_over_p"] == band["peak_q_over_p"]
    assert s["band_angle_deg"] == band["band"]["angle_to_x1_deg"]
    assert kin[0]["label"].startswith("DEM peak") and s["affinity_t_peak"] == kin[0]["affinity_t"]
    assert main(["show", str(tiny_run)]) == 0
    out = capsys.readouterr().out
    assert f"Δu_t {kin[0]['affinity_t']:.2f}" in out
    assert "Cosserat fields across the band (compare/cosserat.json): " in out


def test_the_coordination_check_of_a_planted_path():
    """(2.16) at ν = 0.2: N = [36 − 4π√3 − π²/(1 − ν)]/(6 − π√3);
    the DEM's values are the path's snapshot-0 row, planted."""
    import continuum
    model = SimpleNamespace(params=continuum.paper_params(nu0=0.2))
    path = pd.DataFrame({"snapshot": [0, 1], "nu_dem": [0.19, 0.0], "nu_true_dem": [0.2, 0.0],
                         "Z_dem": [4.0, 0.0], "Z_mech_dem": [4.5, 0.0]})
    c = compare.coordination_check(model, path, pd.DataFrame())
    n = (36 - 4 * math.pi * math.sqrt(3) - math.pi ** 2 / 0.8) / (6 - math.pi * math.sqrt(3))
    assert c["N_model"] == pytest.approx(n, rel=1e-12)
    assert c["N_at_nu_true"] == pytest.approx(n, rel=1e-12)
    assert c["dem"] == {"nu": 0.19, "nu_true": 0.2, "Z": 4.0, "Z_mech": 4.5}
    assert c["law"] == "paper" and math.isnan(c["z_c"])


@pytest.fixture(scope="module")
def closure_pair():
    """The paper's model (coarse) and the same with the tangential affinity
    closure α_t = 0.85."""
    import continuum
    opts = {"max_band_shear": 0.02, "d_eps22": -1e-3, "angle_step_deg": 0.5}
    paper = continuum.biaxial(continuum.paper_params(), **opts)
    closed = continuum.biaxial(continuum.paper_params(alpha_t=0.85), **opts)
    return paper, closed


def test_the_paper_model_beside_a_model_with_closures(small_run_dir, closure_pair, tmp_path):
    """compare_runs with a reference: the paper model's path curves are those
    of its own path table on the same DEM rows, its scores those of
    score_path, and each ratio the quotient of the two RMS errors; the
    reference compared with itself gives ratio 1 wherever it is scored."""
    paper, closed = closure_pair
    run = compare.cached_run(dem.load_run(small_run_dir / "dem"))
    c = compare.compare_runs(run, closed, reference=paper)
    ref = c.reference
    assert ref.closures == ("alpha_t",)
    own = compare.path_table(run, paper)
    pd.testing.assert_frame_equal(ref.path, own)
    scores = compare.score_path(own, c.pairing.peak_snapshot)
    pd.testing.assert_frame_equal(ref.path_scores, scores)
    # q/p on the DEM's kinematics before the peak, recomputed from the two path tables
    # over the snapshots where both models are defined
    pre = c.path["snapshot"].to_numpy() <= c.pairing.peak_snapshot
    dem_q = c.path["q_over_p_dem"].to_numpy()
    mod_q, ref_q = (t["q_over_p_model_kinematic"].to_numpy() for t in (c.path, own))
    both = pre & np.isfinite(mod_q) & np.isfinite(ref_q)
    row = ref.ratios.query("measure == 'q_over_p' and model == 'kinematic' and part == 'pre-peak'")
    assert int(row["n"].iloc[0]) == both.sum() > 0
    a = math.sqrt(np.mean((dem_q - mod_q)[both] ** 2))
    b = math.sqrt(np.mean((dem_q - ref_q)[both] ** 2))
    assert float(row["rms_error"].iloc[0]) == pytest.approx(a, rel=1e-12)
    assert float(row["rms_error_reference"].iloc[0]) == pytest.approx(b, rel=1e-12)
    assert float(row["error_ratio"].iloc[0]) == pytest.approx(a / b, rel=1e-12)
    # the common snapshots are no more than either model's own scored ones
    key = ["measure", "model", "part"]
    n = ref.ratios.merge(c.path_scores[key + ["n"]], on=key, suffixes=("", "_model")).merge(
        ref.path_scores[key + ["n"]].rename(columns={"n": "n_reference"}), on=key)
    assert (n["n"] <= n["n_model"]).all() and (n["n"] <= n["n_reference"]).all()
    back = compare.Comparison.load(c.save(tmp_path / "compare")).reference
    assert back.closures == ("alpha_t",)
    pd.testing.assert_frame_equal(back.ratios, ref.ratios, check_dtype=False)
    text = " ".join(compare.summary(c, run, closed))
    q = ref.ratios.query("measure == 'q_over_p' and model == 'kinematic' and part == 'pre-peak'")
    assert f"q/p {float(q['error_ratio'].iloc[0]):.2f}" in text
    same = compare.reference_comparison(ref.path, ref.path_scores, paper, (),
                                        c.pairing.peak_snapshot)
    finite = same.ratios["error_ratio"].dropna()
    assert len(finite) and (finite == 1.0).all()
