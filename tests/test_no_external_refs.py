"""Nothing in the repository points to a file outside it, and the packages
import one way (docs/architecture.md, "Checks").

The design notes the project was started from live outside the repository;
a user with only the repository cannot follow a pointer to them, so every
text file is searched for one (README, docs, docstrings, comments, scenario
files, scripts, CI)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# built from pieces so that this file does not match itself
FORBIDDEN = ("../" + "shared", "DESIGN" + ".md", "shared" + "/notes", "STYLE" + ".md",
             "/work/" + "shared", "/" + "shared" + "/")
SKIP_DIRS = {".git", ".venv", "venv", "__pycache__", ".pytest_cache", "build", "dist", "runs",
             ".eggs", "node_modules"}
BINARY = {".png", ".npz", ".npy", ".pyc", ".so", ".whl", ".gz", ".zip", ".pdf", ".jpg"}


def _text_files():
    for path in sorted(ROOT.rglob("*")):
        rel = path.relative_to(ROOT)
        if (not path.is_file() or any(part in SKIP_DIRS or part.endswith(".egg-info")
                                      for part in rel.parts) or path.suffix in BINARY):
            continue
        try:
            yield rel, path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue


def test_the_search_sees_the_repository():
    seen = {str(rel) for rel, _ in _text_files()}
    assert {"README.md", "docs/architecture.md", "continuum/_biaxial.py",
            "scenarios/quick.toml"} <= seen


def test_no_file_points_outside_the_repository():
    hits = [f"{rel}:{n}: {line.strip()}"
            for rel, text in _text_files()
            for n, line in enumerate(text.splitlines(), 1)
            if any(f in line for f in FORBIDDEN)]
    assert not hits, "pointers to files outside the repository:\n" + "\n".join(hits)


def _imported_packages(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package, others", [("continuum", {"dem", "compare"}),
                                             ("dem", {"continuum", "compare"})])
def test_packages_import_one_way(package, others):
    bad = {str(p.relative_to(ROOT)): sorted(_imported_packages(p) & others)
           for p in sorted((ROOT / package).rglob("*.py"))}
    assert not {k: v for k, v in bad.items() if v}


def _private_uses(source: str, own: str | None) -> list[tuple[int, str]]:
    """(line, name) of every use in ``source`` of a private module (a
    ``_``-prefixed part of the name) of one of the three packages other than
    ``own``: ``import pkg._x``, ``from pkg._x import …``, ``from pkg import
    _x`` and attribute chains ``pkg._x``."""
    hits = []
    for node in ast.walk(ast.parse(source)):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = ([node.module] if "._" in node.module
                     else [f"{node.module}.{a.name}" for a in node.names])
        elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            names = [f"{node.value.id}.{node.attr}"]
        for name in names:
            parts = name.split(".")
            if (parts[0] in PACKAGES and parts[0] != own and len(parts) > 1
                    and parts[1].startswith("_") and not parts[1].startswith("__")):
                hits.append((node.lineno, name))
    return hits


PACKAGES = ("continuum", "dem", "compare")


@pytest.mark.parametrize("folder", PACKAGES + ("scripts", "examples"))
def test_no_private_module_of_another_package_is_used(folder):
    """Each package reaches the others through their public names only, and
    so do the scripts and examples (benchmarks/ time internals on purpose)."""
    own = folder if folder in PACKAGES else None
    hits = [f"{p.relative_to(ROOT)}:{line}: {name}"
            for p in sorted((ROOT / folder).rglob("*.py"))
            for line, name in _private_uses(p.read_text(encoding="utf-8"), own)]
    assert not hits, "\n".join(hits)


def test_the_private_use_check_sees_each_form():
    """A planted source with the four forms is caught four times, public names never."""
    source = ("import continuum._tensors\nfrom dem._probe import x\nfrom compare import _angles\n"
              "import continuum\ny = continuum._regions.mode_regions\n"
              "from continuum import stress\nz = continuum.EPS\n")
    assert _private_uses(source, None) == [(1, "continuum._tensors"), (2, "dem._probe"),
                                          (3, "compare._angles"), (5, "continuum._regions")]
    assert _private_uses(source, "continuum") == [(2, "dem._probe"), (3, "compare._angles")]
