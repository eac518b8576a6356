"""The scenarios ship with the distribution: one source (the top-level
``scenarios/``; ``continuum/scenarios`` links to it), and the wheel's copy
equals it byte for byte; the wheel holds every module, subpackages
included."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import continuum
import compare

REPO = Path(__file__).resolve().parents[1]


def test_the_package_finds_the_one_source():
    link = REPO / "continuum" / "scenarios"
    assert link.is_symlink() and os.readlink(link) == "../scenarios"
    assert continuum.SCENARIO_DIR.resolve() == (REPO / "scenarios").resolve()
    assert compare.shipped_scenarios() == continuum.shipped_scenarios()
    assert [p.name for p in continuum.shipped_scenarios()] == sorted(
        (p.name for p in (REPO / "scenarios").glob("*.toml")), key=lambda n: n.removesuffix(".toml"))


def test_the_wheel_ships_the_scenarios_unchanged(tmp_path):
    src = tmp_path / "src"  # a copy, so that the build leaves nothing in the repository
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, src / name)
    for name in ("continuum", "dem", "compare", "scenarios"):
        shutil.copytree(REPO / name, src / name, symlinks=True,
                        ignore=shutil.ignore_patterns("__pycache__"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w",
                    str(tmp_path / "dist"), str(src)], check=True, capture_output=True,
                   timeout=300)
    (wheel,) = (tmp_path / "dist").glob("micropolar_dem-*.whl")
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        shipped = {Path(n).name: z.read(n) for n in names if n.startswith("continuum/scenarios/")}
    source = {p.name: p.read_bytes() for p in (REPO / "scenarios").glob("*.toml")}
    assert shipped == source and len(source) >= 2
    # every module of the three packages, subpackages included, is in the wheel
    modules = {str(p.relative_to(REPO)) for name in ("continuum", "dem", "compare")
               for p in (REPO / name).rglob("*.py")}
    assert modules <= set(names), sorted(modules - set(names))
