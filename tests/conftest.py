"""Fixtures shared by several test modules."""

from __future__ import annotations

import pytest

import dem
from dem_helpers import small_config


@pytest.fixture(scope="session")
def small_run_dir(tmp_path_factory):
    """An mpdem-like run directory whose ``dem/`` holds 200 disks, 5
    snapshots (the tests that use it read it, or write only below
    ``export/``)."""
    root = tmp_path_factory.mktemp("small-run") / "run"
    dem.run_biaxial(small_config(n_particles=200), root / "dem", progress=False)
    return root
