"""One output step of a DEM run: particles, contacts and boundary (SI)."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import pandas as pd

from ._io import DemFileError, atomic_save_npz, load_npz

__all__ = ["Snapshot", "PARTICLE_COLUMNS", "CONTACT_COLUMNS", "SPRING_COLUMNS", "BOUNDARY_IDS",
           "MODES", "OPTIONAL_CONTACT_COLUMNS", "RENAMED_PARTICLE_COLUMNS"]

PARTICLE_COLUMNS = ("id", "x", "y", "r", "theta_p", "vx", "vy", "spin")
#: the particle columns' names in files written before the rename (read as the new
#: ones, and the same arrays of a checkpoint): old -> new
RENAMED_PARTICLE_COLUMNS = {"angle": "theta_p", "omega": "spin"}
CONTACT_COLUMNS = ("i", "j", "cx", "cy", "nx", "ny", "fn", "ft", "mode", "kind",
                   "delta", "us", "fn_dashpot", "ft_dashpot", "mr")
#: contact columns of the spring law, NaN for the rigid law (and filled with
#: NaN when absent: other codes' data, files written before they existed)
SPRING_COLUMNS = ("delta", "us", "fn_dashpot", "ft_dashpot")
#: contact columns filled with NaN when absent (NaN = not recorded): the
#: spring columns and ``mr``, which runs written before it existed lack
OPTIONAL_CONTACT_COLUMNS = SPRING_COLUMNS + ("mr",)
#: ``j`` of contacts with a boundary (negative, so never a particle id)
BOUNDARY_IDS = {"platen_bottom": -1, "platen_top": -2, "wall_left": -3,
                "wall_right": -4, "membrane": -5}
#: contact modes (docs/architecture.md): sticking, gross slip with f^t > 0 / < 0
MODES = ("MS", "GS+", "GS-")
KINDS = ("particle",) + tuple(BOUNDARY_IDS)
_INT_P = ("id",)
_INT_C = ("i", "j")
_STR_C = ("mode", "kind")


class Snapshot:
    """Particles and contacts at one output step.

    ``particles`` columns: id, x, y (m), r (m), theta_p (rad: the disk's
    rotation, accumulated, counter-clockwise), vx, vy (m/s), spin (rad/s:
    the angular velocity dθ_p/dt, counter-clockwise).  A file written
    before the rename has them as ``angle`` and ``omega``
    (:data:`RENAMED_PARTICLE_COLUMNS`), read as the new names.

    ``contacts`` columns: i, j (particle ids; j < 0 for a boundary, see
    :data:`BOUNDARY_IDS`), cx, cy (contact point, m), nx, ny (unit normal
    from i to j), fn, ft (N per unit thickness: components of the force j
    exerts on i in the basis n, t = (-ny, nx); fn < 0 in compression; the
    same numbers give the force on j in j's basis (-n, -t)), mode (``MS``,
    ``GS+``, ``GS-``; frictionless boundary contacts are ``MS``), kind
    (``particle`` or the boundary's name); spring law only (NaN otherwise):
    delta (overlap, m), us (tangential spring displacement, m, the paper's
    Delta u^t), fn_dashpot and ft_dashpot (N, the dashpot parts:
    fn = -kn delta + fn_dashpot, ft = kt us + ft_dashpot; ft_dashpot = 0
    where sliding, ft = +-mu |fn| there); mr (N m per unit thickness): the
    rolling moment on i (counter-clockwise positive; -mr acts on j) that the
    last step applied, the total of the rolling law (spring, viscous part,
    cap) for both contact laws, 0 for boundary contacts, for pairs that were
    not yet in contact at the start of that step and when the run has no
    rolling resistance (``rolling = "none"``); NaN = not recorded (a run
    written before the column existed, or frames without it).

    ``boundary``: dict of floats (platen surfaces ``y_bottom``, ``y_top``;
    lateral wall surfaces ``x_left``, ``x_right`` when walls; specimen
    ``area``) and arrays (``membrane_ids``: ids of the membrane disks).

    Examples
    --------
    >>> import pandas as pd
    >>> p = pd.DataFrame({"id": [0, 1], "x": [0.0, 0.01], "y": [0.0, 0.0],
    ...                   "r": [0.005, 0.005], "theta_p": [0.0, 0.0], "vx": [0.0, 0.0],
    ...                   "vy": [0.0, 0.0], "spin": [0.0, 0.0]})
    >>> c = pd.DataFrame({"i": [0], "j": [1], "cx": [0.005], "cy": [0.0], "nx": [1.0],
    ...                   "ny": [0.0], "fn": [-2.0], "ft": [0.5], "mode": ["MS"]})
    >>> s = Snapshot.from_frames(p, c)
    >>> s.contacts.loc[0, "kind"], s.n_particles, s.n_contacts
    ('particle', 2, 1)
    """

    def __init__(self, particles: pd.DataFrame, contacts: pd.DataFrame,
                 boundary: dict[str, Any] | None = None,
                 meta: dict[str, Any] | None = None) -> None:
        self._particles = particles
        self._contacts = contacts
        self.boundary: dict[str, Any] = dict(boundary or {})
        self.meta: dict[str, Any] = dict(meta or {})

    # -- views --------------------------------------------------------------
    @property
    def particles(self) -> pd.DataFrame:
        """DataFrame with :data:`PARTICLE_COLUMNS` (a copy)."""
        return self._particles.copy()

    @property
    def contacts(self) -> pd.DataFrame:
        """DataFrame with :data:`CONTACT_COLUMNS` (a copy)."""
        return self._contacts.copy()

    @property
    def n_particles(self) -> int:
        return int(len(self._particles))

    @property
    def n_contacts(self) -> int:
        return int(len(self._contacts))

    def __repr__(self) -> str:
        return (f"Snapshot(n_particles={self.n_particles}, n_contacts={self.n_contacts}, "
                f"meta={self.meta})")

    # -- construction ---------------------------------------------------------
    @classmethod
    def from_frames(cls, particles: pd.DataFrame, contacts: pd.DataFrame,
                    boundary: dict[str, Any] | None = None,
                    meta: dict[str, Any] | None = None) -> "Snapshot":
        """Build from plain DataFrames (e.g. another DEM code's data).

        ``contacts`` may omit ``mode`` (then ``MS``), ``kind`` (then
        inferred from ``j``) and :data:`OPTIONAL_CONTACT_COLUMNS` (then NaN).  Raises ``ValueError`` naming a missing column
        or a bad value.
        """
        p = pd.DataFrame(particles).reset_index(drop=True)
        c = pd.DataFrame(contacts).reset_index(drop=True)
        missing = [k for k in PARTICLE_COLUMNS if k not in p.columns]
        if missing:
            raise ValueError(f"particles is missing columns {missing}; expected {list(PARTICLE_COLUMNS)}")
        if "mode" not in c.columns:
            c["mode"] = "MS"
        for k in OPTIONAL_CONTACT_COLUMNS:
            if k not in c.columns:
                c[k] = np.nan
        if "kind" not in c.columns:
            names = {v: k for k, v in BOUNDARY_IDS.items()}
            c["kind"] = [names.get(int(j), "particle") if j < 0 else "particle" for j in c["j"]] \
                if len(c) else pd.Series([], dtype=str)
        missing = [k for k in CONTACT_COLUMNS if k not in c.columns]
        if missing:
            raise ValueError(f"contacts is missing columns {missing}; expected {list(CONTACT_COLUMNS)}")
        p = p[list(PARTICLE_COLUMNS)].astype({k: (np.int64 if k in _INT_P else np.float64)
                                             for k in PARTICLE_COLUMNS})
        c = c[list(CONTACT_COLUMNS)].astype({k: (np.int64 if k in _INT_C else
                                                 (str if k in _STR_C else np.float64))
                                             for k in CONTACT_COLUMNS})
        bad = sorted(set(c["mode"]) - set(MODES))
        if bad:
            raise ValueError(f"contacts.mode has values {bad}; expected one of {list(MODES)}")
        bad = sorted(set(c["kind"]) - set(KINDS))
        if bad:
            raise ValueError(f"contacts.kind has values {bad}; expected one of {list(KINDS)}")
        if len(c):
            norm = np.hypot(c["nx"].to_numpy(), c["ny"].to_numpy())
            if not np.allclose(norm, 1.0, rtol=0, atol=1e-9):
                row = int(np.argmax(np.abs(norm - 1.0)))
                raise ValueError(f"contacts normal row {row} has |n| = {norm[row]!r}; expected 1")
        if not np.all(p["r"].to_numpy() > 0):
            raise ValueError("particles.r must be > 0")
        return cls(p, c, boundary, meta)

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], boundary: dict[str, Any],
                    meta: dict[str, Any]) -> "Snapshot":
        """Build from arrays named ``p_<column>`` and ``c_<column>`` (no checks)."""
        p = pd.DataFrame({k: arrays["p_" + k] for k in PARTICLE_COLUMNS})
        nc = arrays["c_i"].shape[0]
        c = pd.DataFrame({k: (arrays["c_" + k].astype(str) if k in _STR_C else
                              arrays["c_" + k] if "c_" + k in arrays else np.full(nc, np.nan))
                          for k in CONTACT_COLUMNS})
        return cls(p, c, boundary, meta)

    # -- files ------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Write as a compressed NPZ (plain arrays, JSON metadata), atomically.

        Arrays: ``p_<column>``, ``c_<column>`` (mode and kind as fixed-width
        unicode), ``b_<name>`` for array-valued boundary entries.
        """
        arrays: dict[str, np.ndarray] = {}
        for k in PARTICLE_COLUMNS:
            arrays["p_" + k] = self._particles[k].to_numpy()
        for k in CONTACT_COLUMNS:
            v = self._contacts[k].to_numpy()
            arrays["c_" + k] = v.astype("U16") if k in _STR_C else v
        scalars = {}
        for k, v in self.boundary.items():
            if np.ndim(v) == 0:
                scalars[k] = float(v)
            else:
                arrays["b_" + k] = np.asarray(v)
        atomic_save_npz(path, arrays, meta={"format": "dem.snapshot/1", "boundary": scalars,
                                             "meta": self.meta})

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Snapshot":
        """Read a file written by :meth:`save`; a corrupted or missing file
        raises an error naming it."""
        req = tuple("p_" + k for k in PARTICLE_COLUMNS) + tuple("c_" + k for k in CONTACT_COLUMNS
                                                               if k not in OPTIONAL_CONTACT_COLUMNS)
        arrays, meta = load_npz(path)
        arrays = renamed_arrays(arrays, {"p_" + o: "p_" + n for o, n in RENAMED_PARTICLE_COLUMNS.items()})
        missing = [k for k in req if k not in arrays]
        if missing:
            raise DemFileError(f"{path}: corrupted NPZ file, missing arrays {missing}")
        if meta.get("format") != "dem.snapshot/1":
            raise DemFileError(f"{path}: not a dem snapshot file (format {meta.get('format')!r})")
        n = arrays["p_id"].shape[0]
        if any(arrays["p_" + k].shape != (n,) for k in PARTICLE_COLUMNS):
            raise DemFileError(f"{path}: corrupted snapshot (particle columns differ in length)")
        # the scalars are floats; a NaN is written null (strict JSON)
        boundary: dict[str, Any] = {k: np.nan if v is None else v
                                    for k, v in meta.get("boundary", {}).items()}
        for k, v in arrays.items():
            if k.startswith("b_"):
                boundary[k[2:]] = v
        return cls.from_arrays(arrays, boundary, meta.get("meta", {}))


def renamed_arrays(arrays: dict[str, np.ndarray], renamed: dict[str, str]) -> dict[str, np.ndarray]:
    """``arrays`` with the old names of ``renamed`` {old: new} read as the new
    ones (a file written before a rename; an array under its new name wins)."""
    return {renamed.get(k, k) if renamed.get(k) not in arrays else k: v for k, v in arrays.items()}
