"""scenarios/like-for-like-corrected.toml end to end on a small copy (200
disks to 1 %): it loads, the calibration measures α_n, α_t on the DEM's
first increment (the slopes of compare.contact_kinematics over snapshots
0 → 1 of that run), the model runs with those α and the jamming law (its N
the law's closed form at the model's ν), and the report is written."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import compare
import continuum
import dem
from compare.workbench._cli import main as mpdem
from compare_helpers import small_scenario


def small_corrected(tmp_path):
    """like-for-like-corrected with 200 disks to 0.5 % (:func:`compare_helpers.small_scenario`)."""
    return small_scenario(tmp_path, "like-for-like-corrected", "0.005")


def test_the_shipped_scenario_loads_with_both_closures():
    s = compare.load_scenario("like-for-like-corrected")
    lfl = compare.load_scenario("like-for-like")
    assert s.params.coordination == "jamming" and lfl.params.coordination == "paper"
    assert (s.params.z_c, s.params.z0, s.params.phi_c, s.params.beta) == tuple(
        continuum.JAMMING_FIT[k] for k in ("z_c", "z0", "phi_c", "beta"))
    assert s.calibrate == lfl.calibrate + ("alpha_n", "alpha_t")
    assert s.dem == lfl.dem and s.biaxial == lfl.biaxial
    # the same material; the model's other inputs as like-for-like's, nu0 in the law's range
    assert s.params.replace(nu0=lfl.params.nu0, coordination="paper") == lfl.params


@pytest.fixture(scope="module")
def corrected_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("corrected")
    out = tmp / "run"
    assert mpdem(["run", str(small_corrected(tmp)), "--out", str(out), "--quiet"]) == 0
    return out


def test_alpha_is_the_first_increments_affinity(corrected_run):
    out = corrected_run
    assert json.loads((out / "status.json").read_text())["state"] == "completed"
    cal = pd.read_csv(out / "compare" / "calibration.csv").set_index("parameter")
    assert list(cal.index) == ["nu0", "chi", "m", "f_initial", "alpha_n", "alpha_t"]
    run = dem.load_run(out / "dem")
    kin = compare.contact_kinematics(run.snapshot(0), run.snapshot(1))
    assert cal.loc["alpha_n", "value"] == pytest.approx(kin.affinity_n, rel=1e-12)
    assert cal.loc["alpha_t", "value"] == pytest.approx(kin.affinity_t, rel=1e-12)
    assert cal.loc["alpha_n", "value_se"] == pytest.approx(kin.affinity_n_se, rel=1e-12)
    # a real assembly is not affine: the slopes are measured, not 1
    assert kin.affinity_n != 1.0 and kin.affinity_t != 1.0


def test_the_model_runs_with_the_jamming_law_and_the_calibrated_alpha(corrected_run):
    out = corrected_run
    cal = pd.read_csv(out / "compare" / "calibration.csv").set_index("parameter")["value"]
    ran = json.loads((out / "model" / "result.json").read_text())["params"]
    assert ran["coordination"] == "jamming"
    for key in ("nu0", "alpha_n", "alpha_t", "f_initial"):
        assert ran[key] == pytest.approx(cal[key], rel=1e-12)
    res = continuum.BiaxialResult.load(out / "model")
    h = res.history
    # N along the model's path is Z_c + z0 (1 − ν − φ_c)^β of the fitted defaults
    f = continuum.JAMMING_FIT
    nu = h["nu"].to_numpy(dtype=float)
    np.testing.assert_allclose(h["N"], f["z_c"] + f["z0"] * (1 - nu - f["phi_c"]) ** f["beta"],
                               rtol=1e-12)
    assert nu[0] == pytest.approx(cal["nu0"], rel=1e-12)
    # (2.16) would give another N at the same ν0
    assert abs(h["N"].iloc[0] - float(continuum.coordination_number(cal["nu0"]))) > 0.1


def test_the_report_is_written_and_names_the_jamming_law(corrected_run):
    out = corrected_run
    page = (out / "compare" / "report.html").read_text()
    assert "N(ν0) of the jamming law against the DEM" in page
    inputs = pd.read_csv(out / "compare" / "model_inputs.csv").set_index("parameter")
    assert inputs.loc["alpha_n", "source"] == "calibrated"
    assert not (out / "compare" / "moduli.json").exists()
