"""Every output of a small paired run is what it was before the workbench
was reshaped (issue "one shape"): tests/validation/like_for_like_ee8565f
holds the run of commit ee8565f (its README), and today's code, given the
same scenario and DEM run, must write the same model and comparison files
and the same DEM for the first output interval.

"The same": every key and column of then is there now (under its new name,
tests/output_files.RENAMED), text and integers equal, and every
floating-point value within the tolerance of its class
(output_files.TOLERANCE) — about 50 times the change one rounding
difference makes, measured by scripts/outputs_unchanged_ulp.py.  Not
bitwise: the reference was written on one CPU and the test runs on any (on
the machine that wrote it, the whole DEM rerun is bit-identical:
``python scripts/outputs_unchanged_ulp.py --full``).  Additions (new
files, keys and columns) are not differences.

Changed on purpose since ee8565f, and left out here (each has its own test):
the ladder's sliding fraction at the first snapshot (the DEM's contacts on
their Coulomb cap were labelled by rounding: compare's DEM_CAP_RTOL,
test_attribution_changed_only_at_the_first_snapshot here) and the band widths fitted by least
squares (the fits now reach the optimum: exact Jacobians and tight
tolerances, up to 0.3 % from the old values here; tests/test_compare_band.py).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

import compare
import dem
from output_files import (REF, TOLERANCE, differences, dem_prefix, nudge_floats, stored_prefix,
                          stored_run_copy, tolerance_class)

#: (file, key) changed on purpose since ee8565f (module docstring)
CHANGED = {"compare/attribution.csv": ("sliding_fraction",),
           "compare/attribution_alone.csv": ("sliding_fraction",),
           "compare/band.json": ("thickness",)}


def _changed(d) -> bool:
    return any(k in d.key for k in CHANGED.get(d.file, ()))


def _check(found) -> None:
    bad = [d for d in found if d.relative is None
           or d.relative > TOLERANCE[tolerance_class(d.file, d.key)]]
    assert not bad, "\n".join(f"{d.file} {d.key}: {d.what or f'{d.relative:.2e}'}" for d in bad)


@pytest.fixture(scope="module")
def rerun(tmp_path_factory):
    """The stored scenario and DEM run, the rest computed by today's code
    (``mpdem run --resume``: the moduli probe, calibration, model, comparison)."""
    out = stored_run_copy(tmp_path_factory.mktemp("outputs") / "run")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dem.RenamedWarning)   # the stored run's old names
        compare.run_scenario(compare.load_scenario(out / "scenario.toml"), out, resume=True,
                             progress=False, log=lambda *_: None)
    return out


def test_model_and_comparison_outputs_are_unchanged(rerun):
    _check([d for d in differences(REF, rerun, ("model", "compare")) if not _changed(d)])


def test_attribution_changed_only_at_the_first_snapshot(rerun):
    """The ladder's sliding fraction differs from ee8565f's at snapshot 0
    only, where the DEM's own network at zero strain now gives the DEM's
    own sliding fraction (the residual row 0)."""
    old = pd.read_csv(REF / "compare" / "attribution.csv")
    new = pd.read_csv(rerun / "compare" / "attribution.csv")
    later = old["snapshot"] > 0
    assert (new["sliding_fraction"][later] - old["sliding_fraction"][later]).abs().max() \
        <= TOLERANCE["exact"] * old["sliding_fraction"].abs().max()
    first = new[new["snapshot"] == 0].set_index("step")["sliding_fraction"]
    assert first["network"] == first["sliding"] == first["kinematics"] == first["dem"]
    assert first["residual"] == 0.0


def test_band_analysis_is_the_same_with_every_float_one_ulp_off(tmp_path):
    """The band scans of the stored run and of its copy with every float of
    every snapshot moved by one ulp: the same directions, positions and
    widths.  Before the tie rules (band_scan's TIE_RTOL, strip_index's
    EDGE_TOL) and the exact-Jacobian fits, one window's direction moved by
    2° (equal strip means over several directions, decided by the last bit)
    and another's width by 0.3 % (the disk of least ξ on a bin edge)."""
    runs = []
    for name in ("same", "nudged"):
        d = stored_run_copy(tmp_path / name) / "dem"
        if name == "nudged":
            nudge_floats(d)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", dem.RenamedWarning)
            runs.append(compare.analyse_band(compare.cached_run(dem.load_run(d))))
    a, b = runs
    for wa, wb in zip(a.windows + (a.band,), b.windows + (b.band,)):
        assert wa.beta_deg == wb.beta_deg
        np.testing.assert_allclose(wb.xi0, wa.xi0, rtol=TOLERANCE["exact"])
        np.testing.assert_allclose(wb.thickness_d, wa.thickness_d, rtol=TOLERANCE["fit"])


def test_dem_first_output_interval_is_unchanged(tmp_path):
    sc = compare.load_scenario(REF / "scenario.toml")
    assert sc.dem is not None
    new = dem_prefix(sc.dem, tmp_path / "new", dem.load_packing(REF / "dem" / "packing.npz"))
    old = stored_prefix(tmp_path / "old", 2)
    _check(differences(old, new, ("dem",)))
