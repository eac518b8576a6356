"""docs/architecture.md and README.md against the code: every history
column, run state and run file the code defines is named in
docs/architecture.md (the lists are taken from the code, so a new one cannot
be left out), q/p is written with one formula everywhere, and no test count
is written down (it would go stale with the next test)."""

from __future__ import annotations

import re
from pathlib import Path

import compare
import continuum
import dem
from compare.pairing._comparison import _FILES as COMPARISON_FILES
from compare.workbench._provenance import PINNED, PROVENANCE_KEYS
from compare.workbench._runs import RUN_STATES

REPO = Path(__file__).resolve().parents[1]
ARCH = (REPO / "docs" / "architecture.md").read_text(encoding="utf-8")
LAYOUT = ARCH.split("## Run-directory layout", 1)[1].split("```", 2)[1]
Q_OVER_P = "(σ11 − σ22)/(−σ11 − σ22)"


def _part(directory: str) -> str:
    """The lines of the layout under ``directory/`` (up to the next top-level entry)."""
    text = LAYOUT.split(f"\n  {directory}/", 1)[1]
    return re.split(r"\n  \S", text, maxsplit=1)[0]


def test_every_history_column_is_named():
    for c in dem.HISTORY_COLUMNS + compare.LOADING_PATH_COLUMNS:
        assert f"`{c}`" in ARCH, c


def test_the_states_are_those_the_code_writes():
    top = LAYOUT.split("\n  model/", 1)[0]  # the run directory's own files
    run = re.search(r'state \(((?:"\w+"(?: \| )?)+)\)', top)
    assert tuple(re.findall(r'"(\w+)"', run[1])) == RUN_STATES
    written = set(re.findall(r'_write_status\(self\.out, "(\w+)"',
                             (REPO / "dem" / "_run.py").read_text()))
    dem_states = re.search(r'\{"state": ((?:"\w+"(?: \| )?)+)', _part("dem"))
    assert set(re.findall(r'"(\w+)"', dem_states[1])) == written == set(RUN_STATES)


def test_every_file_of_a_run_is_in_the_layout():
    for name in (*COMPARISON_FILES, "band_profiles.csv", "report.html", "model_inputs.csv",
                 "calibration.csv", "moduli.json", "rotation.json", "rotation_disks.csv",
                 "rotation_strips.csv"):
        assert f"\n    {name} " in _part("compare"), name
    for name in (*(f"{t}.csv" for t in continuum.BiaxialResult._TABLES), "result.json"):
        assert f"\n    {name} " in _part("model"), name
    for name in ("config.json", "packing.npz", "history.csv", "checkpoint.npz", "status.json",
                 "stiffness.json"):
        assert f"\n    {name} " in _part("dem"), name
    for key in (*PROVENANCE_KEYS, *PINNED):
        assert key in LAYOUT, key


def test_every_shipped_scenario_is_named():
    for p in compare.shipped_scenarios():
        assert f"`scenarios/{p.name}`" in ARCH, p.name


def test_q_over_p_has_one_formula():
    # > 0 under axial compression (σ22 the larger compression): q/p(−1, −3) = 2/4
    assert float(compare.q_over_p(-1.0, -3.0)) == 0.5
    for where, text in (("compare.q_over_p", compare.q_over_p.__doc__),
                        ("continuum.BiaxialResult", continuum.BiaxialResult.__doc__),
                        ("docs/architecture.md", ARCH)):
        assert Q_OVER_P in " ".join(text.split()), where
    assert "(σ11 − σ22)/(σ11 + σ22)" not in ARCH


def test_no_test_count_is_written_down():
    for path in (REPO / "README.md", *sorted((REPO / "docs").glob("*.md")), REPO / ".ci" / "run"):
        found = re.findall(r"\b\d[\d,]* (?:tests?|passed|test functions)\b", path.read_text())
        assert not found, (path.name, found)
