"""The jamming coordination law: its closed forms, and the fit of
scripts/jamming_fit.py on its own data (docs/data/jamming_series.csv →
docs/data/jamming_fit.json → the defaults of continuum.JAMMING_FIT)."""

import dataclasses
import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import continuum

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("jamming_fit", REPO / "scripts" / "jamming_fit.py")
jamming_fit = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(jamming_fit)

LAW = dict(z_c=4.1, z0=6.0, phi_c=0.83, beta=0.6)   # planted


def test_the_law_is_z_c_at_phi_c_and_undefined_below():
    nu_c = 1.0 - LAW["phi_c"]
    assert continuum.jamming_coordination(nu_c - 1e-15, **LAW) == pytest.approx(4.1, abs=1e-7)
    assert np.isnan(continuum.jamming_coordination(nu_c + 1e-9, **LAW))
    # φ − φ_c = 0.06: Z = 4.1 + 6·0.06^0.6
    assert float(continuum.jamming_coordination(nu_c - 0.06, **LAW)) == pytest.approx(
        4.1 + 6.0 * 0.06**0.6, rel=1e-14)


def test_dz_dnu_is_minus_beta_z0_power_by_differences():
    nu = 1.0 - LAW["phi_c"] - np.array([0.002, 0.02, 0.1])
    h = 1e-8
    fd = (continuum.jamming_coordination(nu + h, **LAW)
          - continuum.jamming_coordination(nu - h, **LAW)) / (2 * h)
    closed = -0.6 * 6.0 * (1.0 - nu - 0.83) ** (0.6 - 1.0)
    np.testing.assert_allclose(continuum.jamming_dcoordination_dnu(nu, **LAW), closed, rtol=1e-14)
    np.testing.assert_allclose(closed, fd, rtol=1e-6)


def test_the_fit_recovers_a_planted_law():
    """Points on a planted law with a small seeded noise: the fit returns it
    within its standard errors, which shrink like the noise."""
    rng = np.random.default_rng(3)
    phi = np.repeat([0.836, 0.84, 0.85, 0.86, 0.88, 0.91], 3)
    z = 4.1 + 6.0 * (phi - 0.83) ** 0.6 + rng.normal(0.0, 0.002, phi.size)
    f = jamming_fit.fit_series(pd.DataFrame({"phi": phi, "Z_mech": z}))
    for k, v in LAW.items():
        assert abs(f["values"][k] - v) < 4 * f["se"][k], (k, f["values"][k], f["se"][k])
    assert f["rms_residual"] < 0.003


def test_the_fit_of_the_stored_series_is_the_stored_fit_and_the_defaults():
    table = pd.read_csv(REPO / "docs" / "data" / "jamming_series.csv")
    stored = json.loads((REPO / "docs" / "data" / "jamming_fit.json").read_text())
    assert list(table.columns) == list(jamming_fit.SERIES_COLUMNS) and len(table) == 18
    assert np.allclose(table["phi"], 1.0 - table["nu_true"], rtol=0, atol=1e-9)
    again = jamming_fit.fits(table)
    for key in ("values", "se"):
        for k, v in stored[key].items():
            assert again[key][k] == pytest.approx(v, rel=1e-6), (key, k)
    for name in ("fit_z_c_4", "fit_beta_half"):
        for k, v in stored[name]["values"].items():
            assert again[name]["values"][k] == pytest.approx(v, rel=1e-6), (name, k)
    assert again["rounded"] == stored["rounded"] == continuum.JAMMING_FIT
    defaults = {f.name: f.default for f in dataclasses.fields(continuum.ModelParams)}
    assert {k: defaults[k] for k in continuum.JAMMING_FIT} == continuum.JAMMING_FIT
    # the rounding keeps the law on the data (the parameters are strongly correlated)
    assert stored["rms_residual_rounded"] < 1.1 * stored["rms_residual"]


def test_round_to_se_keeps_two_significant_digits_of_the_error():
    assert jamming_fit.round_to_se(7.23815, 1.69636) == 7.2
    assert jamming_fit.round_to_se(0.70043, 0.18875) == 0.7
    assert jamming_fit.round_to_se(123.456, 12.0) == 123.0
    assert math.isclose(jamming_fit.round_to_se(0.0123456, 0.00012), 0.01235)


def test_packing_snapshot_contacts_of_a_planted_pair_and_walls():
    """Two disks of radius 1 mm at distance 1.9 mm (δ = 0.1 mm) in a box they
    touch on the left (δ 0.05 mm) and the bottom (δ 0.02 mm)."""
    import dem

    radii = np.array([1e-3, 1e-3])
    pos = np.array([[0.95e-3, 0.98e-3], [2.85e-3, 3.0e-3]])
    pos[1] = pos[0] + 1.9e-3 * np.array([0.6, 0.8])
    pk = dem.Packing(radii=radii, positions=pos, box=np.array([0.0, 0.02, 0.0, 0.02]), key={})
    s = jamming_fit.packing_snapshot(pk, kn=1e6)
    c = s.contacts.set_index("kind")
    np.testing.assert_allclose(c.loc["particle", ["nx", "ny", "delta", "fn"]].astype(float),
                               [0.6, 0.8, 1e-4, -100.0], rtol=1e-9)
    np.testing.assert_allclose(c.loc["wall_left", ["nx", "ny", "delta"]].astype(float),
                               [-1.0, 0.0, 5e-5], rtol=1e-9, atol=1e-18)
    np.testing.assert_allclose(c.loc["platen_bottom", ["nx", "ny", "delta"]].astype(float),
                               [0.0, -1.0, 2e-5], rtol=1e-9, atol=1e-18)
    assert sorted(c.index) == ["particle", "platen_bottom", "wall_left"]
