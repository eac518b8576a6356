"""One name per quantity: every column of every CSV file of a paired run
and every field of every public dataclass of continuum, dem and compare is
in the glossary of docs/architecture.md (a table: name, symbol, unit, sign,
reference direction, meaning; ``<m>`` in a name stands for another name of
the table)."""

from __future__ import annotations

import csv
import dataclasses
import re
from pathlib import Path

import pytest

import compare
import continuum
import dem

ARCH = (Path(__file__).resolve().parents[1] / "docs" / "architecture.md").read_text()
COLUMNS = ("name", "symbol", "unit", "sign", "reference direction", "meaning")


def _glossary() -> tuple[list[list[str]], list[str]]:
    """(rows as cells, the header's cells) of the glossary table."""
    section = ARCH.split("\n## Glossary", 1)[1].split("\n## ", 1)[0]
    lines = [line for line in section.splitlines() if line.startswith("|")]
    cells = [[c.strip() for c in re.split(r"(?<!\\)\|", line.strip()[1:-1])] for line in lines]
    return cells[2:], cells[0]


ROWS, HEADER = _glossary()
NAMES = [n for row in ROWS for n in re.findall(r"`([^`]+)`", row[0])]
LITERAL = {n for n in NAMES if "<m>" not in n}
PATTERNS = [re.compile(re.escape(n).replace(re.escape("<m>"), "(.+)")) for n in NAMES if "<m>" in n]


def in_glossary(name: str) -> bool:
    """A literal name of the table, or a pattern's with each ``<m>`` a name
    of the table (``a_c_dem_se``: ``<m>_se`` of ``<m>_dem`` of ``a_c``)."""
    if name in LITERAL:
        return True
    return any((m := p.fullmatch(name)) and all(in_glossary(g) for g in m.groups())
               for p in PATTERNS)


def test_the_glossary_is_a_table_of_six_columns_with_each_name_once():
    assert HEADER == list(COLUMNS)
    assert all(len(row) == len(COLUMNS) and all(row) for row in ROWS), \
        [row[0] for row in ROWS if len(row) != len(COLUMNS) or not all(row)]
    assert len(NAMES) == len(set(NAMES)), sorted({n for n in NAMES if NAMES.count(n) > 1})


def test_patterns_match_only_names_built_from_the_table():
    assert in_glossary("a_c_dem_se") and in_glossary("share_sliding_fraction")
    assert in_glossary("theta_c_se") and not in_glossary("no_such_name_se")
    assert not in_glossary("se_a_c") and not in_glossary("frac_GS")


def _public_dataclasses():
    for pkg in (continuum, dem, compare):
        for name in pkg.__all__:
            obj = getattr(pkg, name)
            if isinstance(obj, type) and dataclasses.is_dataclass(obj):
                yield f"{pkg.__name__}.{name}", obj


def test_every_field_of_a_public_dataclass_is_in_the_glossary():
    classes = dict(_public_dataclasses())
    assert {"continuum.ModelParams", "dem.BiaxialConfig", "compare.Fabric"} <= set(classes)
    missing = sorted(f"{where}.{f.name}" for where, cls in classes.items()
                     for f in dataclasses.fields(cls) if not in_glossary(f.name))
    assert not missing, missing


def test_every_csv_column_of_a_paired_run_is_in_the_glossary(tiny_run):
    files = sorted(tiny_run.rglob("*.csv"))
    names = {p.relative_to(tiny_run).as_posix() for p in files}
    assert {"dem/history.csv", "model/band.csv", "compare/stages.csv", "compare/path.csv",
            "compare/attribution.csv"} <= names
    missing = []
    for f in files:
        with f.open(newline="") as fh:
            header = next(csv.reader(fh), [])
        missing += [f"{f.relative_to(tiny_run)}: {c}" for c in header if not in_glossary(c)]
    assert not missing, missing


@pytest.mark.parametrize("old", ["se_a_c", "frac_GS", "radius_mean", "rolling_k_ms",
                                 "angular_velocity", "stiffness_number"])
def test_the_older_names_are_gone_from_the_glossary(old):
    assert old not in LITERAL


def test_every_column_of_a_dem_snapshot_and_history_is_in_the_glossary():
    """The snapshot frames (what ``mpdem export csv`` writes) and history.csv."""
    names = dem.PARTICLE_COLUMNS + dem.CONTACT_COLUMNS + dem.HISTORY_COLUMNS
    assert [c for c in names if not in_glossary(c)] == []
