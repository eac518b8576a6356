"""Files others can read: strict JSON (a NaN is written null and read back as
NaN where a float is expected) and the mode of the atomic writes (0o666 &
~umask, set in a child process)."""

from __future__ import annotations

import math
import stat
import subprocess
import sys

import numpy as np
import pandas as pd

import compare
import dem
from compare_helpers import strict_loads
from dem._run import _write_history, _write_status, _write_stiffness

NAN = float("nan")


def test_jsonable_turns_non_finite_floats_into_none():
    x = {"a": np.float64(NAN), 1: (np.inf, np.int64(2), np.bool_(True), -math.inf),
         "arr": np.array([1.5, NAN]), "s": "NaN", "n": None}
    assert dem.jsonable(x) == {"a": None, "1": [None, 2, True, None], "arr": [1.5, None],
                               "s": "NaN", "n": None}
    assert dem.strict_json({"x": NAN, "y": [math.inf, 0.25]}) == '{"x": null, "y": [null, 0.25]}'


def test_atomic_writes_take_the_mode_of_the_umask(tmp_path):
    """Under umask 027 (neither 022 nor 077) a new file of atomic_write_text
    and of atomic_save_npz is 0640, and so is one that replaces a 0600 file
    (the rename puts a new file in its place)."""
    old = tmp_path / "old.txt"
    old.write_text("x")
    old.chmod(0o600)
    code = ("import os, sys; os.umask(0o027); import numpy as np; import dem; "
            "from dem._io import atomic_save_npz; d = sys.argv[1]; "
            "dem.atomic_write_text(d + '/a.txt', 'a'); dem.atomic_write_text(d + '/old.txt', 'b'); "
            "atomic_save_npz(d + '/z.npz', {'x': np.zeros(2)}, meta={'v': float('nan')})")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    modes = {f.name: stat.S_IMODE(f.stat().st_mode) for f in tmp_path.iterdir()}
    assert modes == {"a.txt": 0o640, "old.txt": 0o640, "z.npz": 0o640}  # no temporary file left
    assert dem._io.load_npz(tmp_path / "z.npz")[1] == {"v": None}


def _band_analysis() -> compare.BandAnalysis:
    """A band analysis whose thicknesses and peak are NaN (no fit, no peak)."""
    window = compare.StrainWindow(beta_deg=30.0, angle_to_x1_deg=30.0, contrast=2.0,
                                  concentration=3.0, xi0=0.01, thickness_d=NAN, k0=0, k1=1,
                                  eps_from=0.0, eps_to=0.01, contrast_shuffled=1.1,
                                  concentration_shuffled=1.2, localisation=2.5)
    band = compare.ShearBand(beta_deg=30.0, angle_to_x1_deg=30.0, contrast=2.0, concentration=3.0,
                             xi0=0.01, thickness_d=NAN, contrast_shuffled=1.1,
                             concentration_shuffled=1.2, localisation=2.5, thickness_erf_d=NAN,
                             k0=0, k1=1, eps_from=0.0, eps_to=0.01, thickness_windows_median_d=NAN)
    return compare.BandAnalysis(windows=(window,), onset=None, band=band, peak_q_over_p=NAN,
                                peak_axial_strain=0.01, window=0.01)


def test_a_comparison_with_nan_loads_back_with_nan(tmp_path):
    ba = _band_analysis()
    one = pd.DataFrame({"stage": [1], "nu": [NAN]})
    c = compare.Comparison(stages=one, scores=one, path=one, path_scores=one,
                           pairing=compare.Pairing.from_dict(
                               {"snapshots": {"1": 0, "2": None, "3": None},
                                "model_band_shear": NAN, "band_shear": [(0, NAN), (1, 0.02)],
                                "unreached": [2, 3], "peak_snapshot": 0}),
                           band=ba, cosserat=compare.CosseratComparison(why="planted"))
    out = c.save(tmp_path / "compare")
    for f in out.glob("*.json"):
        strict_loads(f.read_text())
    back = compare.Comparison.load(out)
    b = back.band
    assert math.isnan(b.peak_q_over_p) and b.peak_axial_strain == 0.01
    assert all(math.isnan(getattr(b.band, k)) for k in ("thickness_d", "thickness_erf_d",
                                                         "thickness_windows_median_d"))
    assert math.isnan(b.windows[0].thickness_d) and b.onset is None
    assert b.band.k1 == 1
    p = back.pairing
    assert math.isnan(p.model_band_shear) and math.isnan(p.band_shear[0][1])
    assert p.band_shear[1] == (1, 0.02) and p.snapshots == {1: 0, 2: None, 3: None}
    assert math.isnan(back.stages.loc[0, "nu"])
    assert not back.cosserat.found and back.cosserat.why == "planted"


def test_a_dem_run_with_nan_loads_back_with_nan(tmp_path):
    """stiffness.json (R/<delta> of a zero overlap is NaN), a snapshot's
    boundary scalar and a history value NaN: read back as NaN."""
    cfg = dem.BiaxialConfig(n_particles=100)
    dem.atomic_write_text(tmp_path / "config.json", cfg.to_json())
    _write_status(tmp_path, "completed", step=1, n_snapshots=1)
    _write_stiffness(tmp_path, cfg, {"delta_mean_over_R": 0.0})
    _write_history(tmp_path, [{c: (NAN if c == "q_over_p" else 0.0) for c in dem.HISTORY_COLUMNS}])
    p = pd.DataFrame({"id": [0], "x": [0.0], "y": [0.0], "r": [0.005], "theta_p": [0.0],
                      "vx": [0.0], "vy": [0.0], "spin": [0.0]})
    c = pd.DataFrame(columns=["i", "j", "cx", "cy", "nx", "ny", "fn", "ft"])
    dem.Snapshot.from_frames(p, c, boundary={"sigma22": NAN, "width": 0.1}).save(
        tmp_path / "snapshots" / "snapshot_00000.npz")
    for f in tmp_path.glob("*.json"):
        strict_loads(f.read_text())
    run = dem.load_run(tmp_path)
    assert run.config == cfg and run.status["state"] == "completed"
    st = run.stiffness
    assert math.isnan(st["R_over_delta_mean"]) and st["delta_mean_over_R"] == 0.0
    # a stiffness.json of before the rename: kn / p as kappa, read as kn_over_p
    f = tmp_path / "stiffness.json"
    f.write_text(f.read_text().replace('"kn_over_p"', '"kappa"'))
    old = run.stiffness
    assert list(old) == list(st) and old["kn_over_p"] == st["kn_over_p"] == cfg.kn_over_p
    assert math.isnan(run.history.loc[0, "q_over_p"])
    s = run.snapshot(0)
    assert math.isnan(s.boundary["sigma22"]) and s.boundary["width"] == 0.1
