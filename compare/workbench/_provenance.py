"""Where a run came from: the package and its pinned dependencies, the git
commit of the code, the command, the host and the scenario file as run
(:func:`provenance`), and the run's terminal log (:func:`run_log`)."""

from __future__ import annotations

import datetime
import hashlib
import json
import os
import platform
import shlex
import socket
import subprocess
import sys
from importlib import metadata
from pathlib import Path

__all__ = ["provenance", "utc_now", "file_sha256", "tables_sha256", "package_version",
           "run_log", "stdout_to_devnull", "PINNED", "PROVENANCE_KEYS"]

#: the dependencies pinned in pyproject.toml whose versions a run records
PINNED = ("numpy", "scipy", "pandas", "matplotlib", "pymunk", "tqdm")
#: the keys of :func:`provenance`
PROVENANCE_KEYS = ("version", "git_commit", "git_dirty", "command", "started_utc", "host",
                   "python", "packages", "scenario_sha256")
_ROOT = Path(__file__).resolve().parents[2]  # the checkout holding compare/, if any


def utc_now() -> str:
    """The time now, UTC, ISO 8601 to the second (``2026-12-22T06:47:43Z``)."""
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def package_version() -> str:
    """micropolar-dem's installed version, or "unknown (not installed)"."""
    try:
        return metadata.version("micropolar-dem")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


def _git(*args: str) -> str | None:
    """``git -C <root> args`` stdout stripped; None without git or a checkout."""
    try:
        r = subprocess.run(["git", "-C", str(_ROOT), *args], capture_output=True, text=True,
                           timeout=20)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() if r.returncode == 0 else None


def _commit() -> tuple[str | None, bool | None]:
    """(HEAD, whether tracked files differ from it) of the checkout the code
    runs from; (None, None) when it is not a checkout's own top level (an
    installed package) or git is missing."""
    top = _git("rev-parse", "--show-toplevel")
    if top is None or Path(top).resolve() != _ROOT:
        return None, None
    head = _git("rev-parse", "HEAD")
    changes = _git("status", "--porcelain", "--untracked-files=no")
    return head, (None if changes is None else bool(changes))


def file_sha256(path) -> str:
    """The SHA-256 of the bytes of file ``path`` (hex)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def tables_sha256(tables: dict, names) -> str:
    """The SHA-256 (hex) of the tables ``names`` of a parsed scenario, as
    canonical JSON (sorted keys): equal for equal values, whatever the
    file's layout or comments."""
    part = {k: tables[k] for k in names if k in tables}
    return hashlib.sha256(json.dumps(part, sort_keys=True, default=str).encode()).hexdigest()


def provenance(scenario=None, argv: list[str] | None = None) -> dict:
    """The provenance of a run (strict-JSON-able), keys :data:`PROVENANCE_KEYS`:
    ``version`` (micropolar-dem), ``git_commit`` and ``git_dirty`` (None
    when not run from a checkout or without git), ``command`` (``argv``,
    default ``sys.argv``, shell-quoted; ``.../PACKAGE/__main__.py`` written
    ``python -m PACKAGE``), ``started_utc`` (ISO 8601),
    ``host``, ``python`` (its version), ``packages`` {name: version or None}
    of :data:`PINNED`, ``scenario_sha256`` of the file ``scenario`` (None
    without one)."""
    commit, dirty = _commit()
    args = list(sys.argv if argv is None else argv)
    if args and Path(args[0]).name == "__main__.py":  # python -m PACKAGE
        args[:1] = ["python", "-m", Path(args[0]).parent.name]
    packages: dict[str, str | None] = {}
    for name in PINNED:
        try:
            packages[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            packages[name] = None
    return {"version": package_version(), "git_commit": commit, "git_dirty": dirty,
            "command": shlex.join(args),
            "started_utc": utc_now(), "host": socket.gethostname(),
            "python": platform.python_version(), "packages": packages,
            "scenario_sha256": None if scenario is None else file_sha256(scenario)}


def stdout_to_devnull() -> None:
    """Send the rest of stdout (and the flush at exit) to /dev/null: its
    reader has gone (``| head``)."""
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def run_log(out, echo=print):
    """``log(text)``: ``echo(text)`` and each line of it, prefixed with the
    UTC time (:func:`utc_now`), appended to ``out/run.log``.  A closed
    stdout (``| head``) stops the echo, not the log nor the run."""
    path = Path(out) / "run.log"

    def log(text="") -> None:
        try:
            echo(text)
        except BrokenPipeError:
            stdout_to_devnull()
        stamp = utc_now()
        with open(path, "a", encoding="utf-8") as f:
            f.writelines(f"{stamp} {line}\n" for line in str(text).splitlines() or [""])
    return log
