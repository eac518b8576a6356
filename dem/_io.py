"""Atomic file writes and readable-file helpers (no pickles)."""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_write_text", "atomic_save_npz", "load_npz", "DemFileError"]


class DemFileError(ValueError):
    """A DEM file or run directory is missing or corrupted (names the file)."""


def _tmp_in(path: Path) -> tuple[int, str]:
    path.parent.mkdir(parents=True, exist_ok=True)
    return tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)


@contextmanager
def _atomic(path: Path, mode: str, **kw):
    """Open a temporary file beside ``path``; on success fsync and rename it to
    ``path`` (``os.replace``), on any error remove it."""
    fd, tmp = _tmp_in(path)
    try:
        with os.fdopen(fd, mode, **kw) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file and ``os.replace``."""
    with _atomic(Path(path), "w", encoding="utf-8", newline="") as fh:
        fh.write(text)


def atomic_save_npz(path: str | os.PathLike, arrays: dict[str, np.ndarray],
                    meta: dict[str, Any] | None = None) -> None:
    """Save ``arrays`` as a compressed NPZ (no object arrays) atomically.

    ``meta`` is stored as JSON text in the 0-d unicode array ``_meta``.
    """
    path = Path(path)
    out = {k: np.asarray(v) for k, v in arrays.items()}
    for k, v in out.items():
        if v.dtype == object:
            raise TypeError(f"array {k!r} has dtype object; NPZ files here hold no pickles")
    if meta is not None:
        out["_meta"] = np.array(json.dumps(meta, sort_keys=True))
    with _atomic(path, "wb") as fh:
        np.savez_compressed(fh, **out)


def load_npz(path: str | os.PathLike, required: tuple[str, ...] = ()) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Load an NPZ written by :func:`atomic_save_npz`; return (arrays, meta).

    Raises :class:`DemFileError` naming the file when it is missing,
    unreadable, or lacks one of ``required``.
    """
    path = Path(path)
    if not path.is_file():
        raise DemFileError(f"{path}: file not found")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # zipfile.BadZipFile, ValueError, OSError, EOFError ...
        raise DemFileError(f"{path}: corrupted or unreadable NPZ file ({type(exc).__name__}: {exc})") from exc
    missing = [k for k in required if k not in arrays]
    if missing:
        raise DemFileError(f"{path}: corrupted NPZ file, missing arrays {missing}")
    meta: dict[str, Any] = {}
    if "_meta" in arrays:
        try:
            meta = json.loads(str(arrays.pop("_meta")))
        except json.JSONDecodeError as exc:
            raise DemFileError(f"{path}: corrupted metadata ({exc})") from exc
    return arrays, meta
