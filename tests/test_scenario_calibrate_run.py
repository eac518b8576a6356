"""The like-for-like wiring end to end on a tiny run: DEM first, then the
calibration from its first snapshot, then the model with the calibrated
inputs; the moduli file (the strain probe replaced by a planted result, so
that the model's side is checked against the hexagonal closed form); the
report's inputs, coordination and moduli tables."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

import dem
from compare.workbench._cli import main as mpdem
from compare_helpers import small_scenario

#: the hexagonal void fraction, where (2.16) gives N = 6 and the model's
#: tangent is K = √3 kn/2, G = √3 (kn + kt)/4 (compare.pairing._moduli)
NU_HEX = 1 - math.pi / (2 * math.sqrt(3))


def tiny_like_for_like(tmp_path):
    """like-for-like with 200 disks to 0.3 % (:func:`compare_helpers.small_scenario`)."""
    return small_scenario(tmp_path, "like-for-like", "0.003", "0.001")


@pytest.fixture(scope="module")
def calibrated_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("lfl")
    seen = {}

    def planted_probe(packing, config, *_a, **_k):
        seen["packing"], seen["config"] = packing, config
        K_hex, G_hex = math.sqrt(3) / 2 * config.kn, math.sqrt(3) / 4 * (config.kn + config.kt)
        return dem.ProbeResult(K=0.5 * K_hex, G=0.25 * G_hex, K_plus=0.0, K_minus=0.0,
                               G_plus=0.0, G_minus=0.0, K_se=0.01 * K_hex, G_se=0.01 * G_hex,
                               C=np.eye(2), K_affine=0.9 * K_hex, G_affine=0.8 * G_hex,
                               pressure=8.65e5, fn_mean=-1e4, nu=NU_HEX, Z=4.0, Z_mech=4.2,
                               n_window=50, ke_ratio_max=0.0, sliding_max=0.0)

    mp = pytest.MonkeyPatch()
    mp.setattr(dem, "strain_probe", planted_probe)
    try:
        out = tmp / "run"
        assert mpdem(["run", str(tiny_like_for_like(tmp)), "--out", str(out), "--quiet"]) == 0
    finally:
        mp.undo()
    return out, seen


def test_the_model_runs_with_the_inputs_calibrated_on_the_dem(calibrated_run):
    out, _ = calibrated_run
    assert json.loads((out / "status.json").read_text())["state"] == "completed"
    cal = pd.read_csv(out / "compare" / "calibration.csv")
    assert list(cal["parameter"]) == ["nu0", "chi", "m", "f_initial"]
    # every input measured with its SE, except a direction m the DEM's
    # near-isotropic fabric does not determine (kept, SE nan, said why)
    undetermined = cal["measure"].str.startswith("not determined")
    assert (cal["value_se"][~undetermined] > 0).all()
    assert cal["value_se"][undetermined].isna().all() and set(cal["parameter"][undetermined]) <= {"m"}
    ran = json.loads((out / "model" / "result.json").read_text())["params"]
    for key, field in (("nu0", "nu0"), ("chi", "chi"), ("m", "m_angle"), ("f_initial", "f_initial")):
        assert ran[field] == cal.set_index("parameter").loc[key, "value"]
    assert (ran["chi_star"], ran["phi"], ran["mu"], ran["k_ms"]) == (0.0, 0.0, 0.5, 250.0)
    t = pd.read_csv(out / "compare" / "model_inputs.csv").set_index("parameter")
    assert t.loc["nu0", "source"] == "calibrated" and t.loc["nu0", "scenario_value"] == 0.2
    assert (t.loc["m_angle", "source"] == "calibrated") == (not undetermined.any())
    assert t.loc["mu", "entry"] == "[material] mu" and t.loc["mu", "dem_value"] == 0.5


def test_the_moduli_file_and_the_report(calibrated_run):
    out, seen = calibrated_run
    # the probe got the run's own packing and DEM configuration
    pk = dem.load_packing(out / "dem" / "packing.npz")
    np.testing.assert_array_equal(seen["packing"].positions, pk.positions)
    assert seen["config"] == dem.load_run(out / "dem").config
    m = json.loads((out / "compare" / "moduli.json").read_text())
    c = m["comparison"]
    # at the hexagonal ν the model's tangent is the closed form: planted halves and quarters
    assert c["K_ratio"] == pytest.approx(0.5, rel=1e-9) and c["G_ratio"] == pytest.approx(0.25, rel=1e-9)
    assert c["N_model"] == pytest.approx(6.0, rel=1e-12) and m["probe"]["Z"] == 4.0
    page = (out / "compare" / "report.html").read_text()
    assert "They use the same values for every material quantity." in page
    assert ('<td class="num">0.500 ± 0.01</td>' in page
            and '<td class="num">0.250 ± 0.01</td>' in page)
    assert "kn/p = 46.2" in page
    # ν0, χ, f_initial and m, unless the tiny packing's fabric leaves m undetermined
    cal = pd.read_csv(out / "compare" / "calibration.csv")
    n_determined = int((~cal["measure"].str.startswith("not determined")).sum())
    assert page.count("<td>calibrated</td>") == n_determined >= 3


def test_calibrating_without_a_dem_run_is_refused_before_any_work(tmp_path, capsys):
    f = tiny_like_for_like(tmp_path)
    out = tmp_path / "run"
    assert mpdem(["run", str(f), "--out", str(out), "--only", "model", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"mpdem run: {f}: [compare] calibrate needs the DEM's first snapshot, and "
                   f"{out / 'dem'} holds no DEM run: run the DEM first (--only dem)")
    assert not out.exists()
