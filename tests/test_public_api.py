"""compare's public names are its layers' own lists, derived, not copied."""

from __future__ import annotations

import collections

import compare
from compare import measures, pairing, report, sources, workbench

LAYERS = (sources, measures, pairing, report, workbench)


def test_compare_all_is_the_union_of_its_layers():
    names = collections.Counter(n for layer in LAYERS for n in layer.__all__)
    assert [n for n, k in names.items() if k > 1] == []  # no name defined by two layers
    assert sorted(compare.__all__) == sorted([*names, "wrap_axial"])
    for layer in LAYERS:
        for name in layer.__all__:
            assert getattr(compare, name) is getattr(layer, name), name
