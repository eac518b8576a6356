"""Atomic file writes, strict JSON and readable-file helpers (no pickles)."""

from __future__ import annotations

import json
import math
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_write_text", "atomic_save_npz", "load_npz", "DemFileError", "jsonable",
           "strict_json"]


def _new_file_mode() -> int:
    """0o666 & ~umask, the mode ``open(path, "w")`` gives a new file.  The
    umask can only be read by setting it: this sets 0o077 for the instant
    (a file another thread creates then is private, never wider) and
    restores it.  Called once, at import."""
    umask = os.umask(0o077)
    os.umask(umask)
    return 0o666 & ~umask


#: the mode of every file written here (a temporary file of mkstemp is 0600)
_FILE_MODE = _new_file_mode()


class DemFileError(ValueError):
    """A DEM file or run directory is missing or corrupted (names the file)."""


def _tmp_in(path: Path) -> tuple[int, str]:
    path.parent.mkdir(parents=True, exist_ok=True)
    return tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)


@contextmanager
def _atomic(path: Path, mode: str, **kw):
    """Open a temporary file beside ``path`` with the mode :data:`_FILE_MODE`;
    on success fsync and rename it to ``path`` (``os.replace``), on any
    error remove it."""
    fd, tmp = _tmp_in(path)
    try:
        with os.fdopen(fd, mode, **kw) as fh:
            os.chmod(tmp, _FILE_MODE)
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file and ``os.replace``; a
    new ``path`` gets the mode of ``open(path, "w")`` (0o666 & ~umask)."""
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
        out["_meta"] = np.array(strict_json(meta, sort_keys=True))
    with _atomic(path, "wb") as fh:
        np.savez_compressed(fh, **out)  # type: ignore[arg-type]  # numpy's stub binds **kwds to allow_pickle


def jsonable(x: Any) -> Any:
    """``x`` as plain JSON data: dicts (keys as str), lists (from tuples and
    arrays), Python numbers and bools; a NaN or ±inf becomes None."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


def strict_json(obj: Any, **kw: Any) -> str:
    """Strict JSON text of :func:`jsonable` ``(obj)`` (null for NaN/±inf;
    ``allow_nan=False``); ``kw`` as :func:`json.dumps`."""
    return json.dumps(jsonable(obj), allow_nan=False, **kw)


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
