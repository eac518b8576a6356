"""Fixtures shared by several test modules."""

from __future__ import annotations

import pytest

import dem
from compare_helpers import run_with_umask, tiny_paired_text
from dem_helpers import small_config


@pytest.fixture(scope="session")
def small_run_dir(tmp_path_factory):
    """An mpdem-like run directory whose ``dem/`` holds 200 disks, 5
    snapshots (the tests that use it read it, or write only below
    ``export/``)."""
    root = tmp_path_factory.mktemp("small-run") / "run"
    dem.run_biaxial(small_config(n_particles=200), root / "dem", progress=False)
    return root


@pytest.fixture(scope="session")
def tiny_scenario(tmp_path_factory):
    """:func:`compare_helpers.tiny_paired_text` with the tolerance of ν at 0.02."""
    f = tmp_path_factory.mktemp("scenario") / "tiny.toml"
    f.write_text(tiny_paired_text() + "nu = 0.02\n")
    return f


@pytest.fixture(scope="session")
def tiny_run_modes(tiny_scenario, tmp_path_factory):
    """The mpdem run of :func:`tiny_scenario` under umask 022 and the modes of
    its files right after it (tests that write into the run do so later; the
    others read it)."""
    out = tmp_path_factory.mktemp("mpdem") / "run"
    return out, run_with_umask(tiny_scenario, out, 0o022)


@pytest.fixture(scope="session")
def tiny_run(tiny_run_modes):
    """The run directory of :func:`tiny_run_modes`."""
    return tiny_run_modes[0]
