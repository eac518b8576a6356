"""The README's ```python blocks run, each on its own (a user copies one at a
time), from a temporary directory: they must not depend on the repository
being the working directory.  A block that needs files of a run (marked
``<!-- example: examples/X.py -->``) is instead the code of that example,
which tests/test_examples.py runs.  The README cites the paper as
``continuum.__citation__`` does."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import pytest

import compare
import continuum

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
#: a block after "<!-- example: examples/X.py -->" is that example's code between its
#: "# README begin" and "# README end" lines (run by tests/test_examples.py), after the
#: imports and the assignments a user makes first
MARKED = re.findall(r"^<!-- example: (\S+) -->\n```python\n(.*?)^```", README.read_text(),
                    flags=re.S | re.M)
BLOCKS = [b for b in re.findall(r"^```python\n(.*?)^```", README.read_text(), flags=re.S | re.M)
          if b not in {code for _, code in MARKED}]


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 3


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_readme_block_runs_from_any_directory(k, tmp_path, monkeypatch):
    code = BLOCKS[k]
    monkeypatch.chdir(tmp_path)
    exec(compile(code, f"README.md block {k + 1}", "exec"), {"__name__": "readme"})


def test_an_example_block_of_the_readme_is_the_example_s_code():
    assert MARKED
    for name, code in MARKED:
        text = (REPO / name).read_text()
        region = textwrap.dedent(text.split("# README begin\n", 1)[1].split("# README end", 1)[0]
                                 .rsplit("\n", 1)[0] + "\n")
        assert code.endswith(region), name
        first = code[:-len(region)].splitlines()
        assert all(not line or line.startswith(("import ", "from ")) or " = " in line
                   for line in first), first


def test_readme_cites_the_paper_as_citation_does():
    text = " ".join(README.read_text().split())
    quoted = " ".join(continuum.__citation__.split())
    assert quoted in text.replace("> ", "")
    assert compare.__citation__ is continuum.__citation__
    assert "Micromechanical constitutive modelling of granular media" in continuum.__citation__
