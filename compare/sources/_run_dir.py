"""A run directory on disk and a choice of its snapshots: the ``RUN``
argument of ``mpdem export`` and ``mpdem animate`` (:func:`open_run`: an
``mpdem run`` directory or a DEM run directory itself) and their
``--snapshots LIST`` (:func:`parse_snapshots`)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import dem

__all__ = ["parse_snapshots", "open_run"]

_INDEX = re.compile(r"^-?\d+$")
_RANGE = re.compile(r"^(-?\d+)?:(-?\d+)?(?::(-?\d+)?)?$")


def parse_snapshots(text: str | None, n: int) -> list[int]:
    """The snapshot indices of ``--snapshots`` TEXT for a run of ``n``
    snapshots, sorted, each once: None is all; else comma-separated items,
    each an index or a range START:STOP[:STEP] of Python's slice (STOP
    excluded, parts optional, negative counts from the end).  ValueError
    naming the item otherwise.

    >>> parse_snapshots("0:40:5,-1", 41)
    [0, 5, 10, 15, 20, 25, 30, 35, 40]
    >>> parse_snapshots(None, 3)
    [0, 1, 2]
    """
    if text is None:
        return list(range(n))
    chosen: set[int] = set()
    for item in text.split(","):
        item = item.strip()
        if _INDEX.match(item):
            k = int(item)
            if not -n <= k < n:
                raise ValueError(f"--snapshots {text!r}: snapshot {k} is out of range; the run "
                                 f"has {n} snapshots (0 to {n - 1})")
            chosen.add(k % n)
            continue
        m = _RANGE.match(item)
        if m is None:
            raise ValueError(f"--snapshots {text!r}: {item!r} is neither an index nor a range "
                             "START:STOP[:STEP]")
        start, stop, step = (None if g is None else int(g) for g in m.groups())
        if step == 0:
            raise ValueError(f"--snapshots {text!r}: {item!r} has step 0")
        picked = range(n)[slice(start, stop, step)]
        if not picked:
            raise ValueError(f"--snapshots {text!r}: {item!r} selects none of the run's {n} "
                             "snapshots")
        chosen.update(picked)
    return sorted(chosen)


def open_run(path: str | os.PathLike) -> dem.Run:
    """The DEM run of ``path``: an ``mpdem run`` directory (its ``dem/``) or
    a DEM run directory itself; FileNotFoundError naming ``path`` otherwise."""
    path = Path(path)
    if not path.is_dir():
        raise FileNotFoundError(f"{path}: run directory not found")
    for d in (path / "dem", path):
        if (d / "config.json").is_file():
            return dem.load_run(d)
    raise FileNotFoundError(f"{path}: neither an mpdem run directory (no dem/config.json) nor "
                            "a dem run directory (no config.json)")
