"""The size study's pooling (scripts/size_study.py) on planted sweep
directories: the band table per N is the seeds' planted values, their mean
and the 95 % half-width t_{0.975, n−1} s/√n; a variant that did not
complete is left out; two variants with the same N and seed are refused."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("size_study", REPO / "scripts" / "size_study.py")
size_study = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(size_study)


def _sweep(out: Path, rows: list[tuple]) -> Path:
    """A sweep directory: (N, seed, status, band angle, thickness) per variant."""
    table = []
    for k, (n, seed, status, angle, thick) in enumerate(rows):
        table.append({"variant": k, "status": status, "dem.n_particles": n, "dem.seed": seed})
        if status == "ok":
            d = out / f"{k:03d}" / "compare"
            d.mkdir(parents=True)
            (d / "band.json").write_text(json.dumps({
                "band": {"beta_deg": angle, "angle_to_x1_deg": angle, "thickness_d": thick,
                         "thickness_erf_d": thick + 1.0},
                "onset": {"eps_from": 0.08}, "peak_q_over_p": 0.6, "peak_axial_strain": 0.09}))
    out.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(table).to_csv(out / "sweep.csv", index=False)
    return out


def test_bands_pooled_by_size_with_their_interval(tmp_path):
    a = _sweep(tmp_path / "a", [(2000, 0, "ok", 40.0, 5.0), (2000, 1, "ok", 50.0, 7.0),
                                (4000, 0, "failed: planted", 0.0, 0.0)])
    b = _sweep(tmp_path / "b", [(8000, 0, "ok", 44.0, 8.0), (8000, 1, "ok", 46.0, 8.0),
                                (8000, 2, "ok", 48.0, 11.0)])
    t = size_study.band_by_size([a, b])
    assert sorted(t["n_particles"].unique()) == [2000, 8000]  # the failed 4000 is left out
    big = t[t["n_particles"] == 8000].set_index("seed")
    assert float(big.loc["mean", "angle_to_x1_deg"]) == pytest.approx(46.0, rel=1e-12)
    # s = 2 (44, 46, 48); t_{0.975, 2} = 4.303 (Student's t table)
    assert float(big.loc["ci95", "angle_to_x1_deg"]) == pytest.approx(4.3027 * 2 / math.sqrt(3),
                                                                      rel=1e-4)
    assert float(big.loc["mean", "thickness_erf_d"]) == pytest.approx(10.0, rel=1e-12)
    small = t[t["n_particles"] == 2000].set_index("seed")
    assert float(small.loc["n", "thickness_d"]) == 2.0
    size_study.figure(t, tmp_path / "size_band.png")
    assert (tmp_path / "size_band.png").read_bytes()[:4] == b"\x89PNG"


def test_two_variants_of_one_size_and_seed_are_refused(tmp_path):
    a = _sweep(tmp_path / "a", [(2000, 0, "ok", 40.0, 5.0), (2000, 0, "ok", 50.0, 7.0)])
    with pytest.raises(SystemExit, match="a second variant with N = 2000 and seed 0"):
        size_study.band_by_size([a])


def test_corrected_model_force_table_is_the_first_snapshots_quantiles(small_run_dir):
    # scripts/corrected_model.py's +table distribution: the quantiles of f_n/<f_n> of the
    # interior contacts of the first biaxial snapshot, at u = i/32 (planted: the ends are
    # the smallest and largest contact, the middle knot the median), a valid model table
    import numpy as np

    import compare
    import continuum
    import dem

    spec = importlib.util.spec_from_file_location("corrected_model",
                                                  REPO / "scripts" / "corrected_model.py")
    corrected = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(corrected)
    snap = dem.load_run(small_run_dir / "dem").snapshot(0)
    fn = compare.dem_sample(snap, exclude=2.0).fn
    x = fn / fn.mean()
    table = corrected.force_table(snap)
    assert len(table) == corrected.TABLE_KNOTS == 33
    assert table[0] == x.min() and table[-1] == x.max()
    assert abs(table[16] - np.median(x)) <= 1e-14 * abs(np.median(x))
    p = continuum.paper_params(force_distribution="table", force_table=table)
    lv, w = continuum.force_levels(p)
    assert abs(w @ lv - 1) < 1e-14 and lv[0] > x.min() and lv[-1] < x.max()
