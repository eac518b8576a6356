"""The three packages type-check with the pinned mypy of the ``test`` extra
(``[tool.mypy]`` in pyproject.toml), as .ci/run checks them before the
tests; the cache is the repository's ``.mypy_cache``, warm after that step."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def test_mypy_passes():
    pytest.importorskip("mypy", reason="mypy is in the test extra")
    done = subprocess.run([sys.executable, "-m", "mypy"], cwd=REPO, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stdout + done.stderr
