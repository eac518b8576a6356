"""The comparison's coordination check (compare.coordination_check) evaluates
the model's coordination law and the report names it: (2.16) by default,
the jamming law when the model uses it."""

from __future__ import annotations

import html
from types import SimpleNamespace

import pandas as pd

import compare
import continuum
from compare.report._inputs import _coordination


def _data(params):
    path = pd.DataFrame([{"snapshot": 0, "nu_dem": 0.116, "nu_true_dem": 0.122, "Z_dem": 4.7,
                          "Z_mech_dem": 4.8}])
    model = SimpleNamespace(params=params)
    check = compare.coordination_check(model, path, pd.DataFrame())
    return SimpleNamespace(model=model, comparison=SimpleNamespace(path=path, coordination=check))


def test_jamming_law_is_the_one_shown():
    """Z_c = 4, z0 = 3.5, φ_c = 0.84, β = 0.5 at ν0 = 0.12 (φ = 0.88):
    N = 4 + 3.5·0.04^0.5 = 4.7, so N(ν0)/Z = 1 with the DEM's Z = 4.7."""
    p = continuum.paper_params(coordination="jamming", nu0=0.12, z_c=4.0, z0=3.5, phi_c=0.84,
                               beta=0.5)
    page = html.unescape(_coordination(_data(p)))
    assert "N(ν0) of the jamming law against the DEM's coordination" in page
    assert "N(ν0)/Z = 1.000" in page and "(2.16)" not in page


def test_paper_law_by_default():
    """(2.16) at ν0 = 0.2: N = 3.396698 (continuum.coordination_number)."""
    page = html.unescape(_coordination(_data(continuum.paper_params())))
    assert "N(ν0) of (2.16) against the DEM's coordination" in page
    assert f"N(ν0)/Z = {3.396698 / 4.7:.3f}" in page
