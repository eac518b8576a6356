"""The outputs of a run compared file by file with those of an older commit
(tests/validation/like_for_like_ee8565f/README.md): the names renamed since,
what is left out, and the differences.

:func:`differences` reads two run directories and lists, for every CSV, JSON
and NPZ file of the older one, what differs from the newer one: a key or
column the newer lacks (after :data:`RENAMED`), text or integers that
differ, and for floating-point values the largest difference over the
largest magnitude of the column (CSV, NPZ array, JSON list) or of the value
(a JSON number).  Keys and columns the newer one adds are additions, not
differences.  Used by tests/test_outputs_unchanged.py and
scripts/outputs_unchanged_ulp.py.
"""

from __future__ import annotations

import dataclasses
import json
import re
import shutil
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

import dem
from compare import wrap_axial

#: the stored run of commit ee8565f
REF = Path(__file__).parent / "validation" / "like_for_like_ee8565f"

#: keys and columns renamed since commit ee8565f (the glossary of
#: docs/architecture.md), per file: {old: new}; a file's renames apply at
#: every level of a JSON file and to the values of its ``measure`` column.
RENAMED: dict[str, dict[str, str]] = {
    "compare/calibration.csv": {"se": "value_se"},
    "compare/model_inputs.csv": {"se": "value_se"},
    "compare/moduli.json": {f"{m}_{w}_err": f"{m}_{w}_se" for m in "KG" for w in ("dem", "ratio")},
    "compare/scores.csv": {"sigma": "error_se", "frac_MS": "microslip_fraction",
                           "frac_GS": "sliding_fraction"},
    "compare/stages.csv": {"frac_MS": "microslip_fraction", "frac_GS": "sliding_fraction",
                           **{f"se_{m}": f"{m}_se" for m in
                              ("a_c", "theta_c", "a_n", "theta_n", "a_t", "theta_t")}},
    "dem/config.json": dict(dem.RENAMED_FIELDS),
    "dem/packing.npz": dict(dem.RENAMED_FIELDS),
    "dem/stiffness.json": {"kappa": "kn_over_p"},
    "dem/checkpoint.npz": dict(dem.RENAMED_PARTICLE_COLUMNS),
    "dem/snapshots": {"p_" + o: "p_" + n for o, n in dem.RENAMED_PARTICLE_COLUMNS.items()},
}

#: what is not compared, per file (a JSON key path joined by "."): the
#: format versions of the comparison and of the model's result, and the
#: model's solver record (wall times and the counts of tangent calls and
#: Newton iterations, which the batched driver changed by design:
#: tests/test_biaxial.py checks its results).
LEFT_OUT: dict[str, tuple[str, ...]] = {
    "compare/comparison.json": ("format",),
    "model/result.json": ("format", "info"),
}


#: a direction θ_X (rad, axial: θ and θ ± π are one direction) is compared
#: modulo π, and only where its amplitude a_X is at least this: below it the
#: direction is rounding (the model's isotropic start has a_n = 2e-17 and a
#: θ_n of 0 or 45° by the last bit; the scores never use such a direction)
AMPLITUDE_MIN = 1e-6
#: scores.csv: the row of each direction's amplitude
_AMPLITUDE_ROW = {"theta_c": "fabric", "theta_n": "normal_force", "theta_t": "tangential_force"}


#: relative tolerances per class of value (:func:`tolerance_class`), each
#: about 50 times the largest change one rounding difference makes in it
#: (``python scripts/outputs_unchanged_ulp.py``: every disk position, or
#: every float of every snapshot, moved by one ulp): the DEM's first output
#: interval 7.4e-12; the moduli probe (a DEM run of its own) 1.4e-8; the
#: band widths fitted by least squares 5.7e-10; every other output of the
#: model and the comparison 4.8e-14
TOLERANCE = {"dem": 4e-10, "probe": 7e-7, "fit": 3e-8, "exact": 2.5e-12}


def tolerance_class(file: str, key: str) -> str:
    """The class of :data:`TOLERANCE` of a value (file relative to the run
    directory, key or column)."""
    if file.startswith("dem/"):
        return "dem"
    if file == "compare/moduli.json":
        return "probe"
    if file == "compare/band.json" and "thickness" in key:
        return "fit"
    return "exact"


class Difference(NamedTuple):
    """One difference: the file (relative to the run directory), the key or
    column, and either a relative size (floats) or None (a missing key, or
    text or integers that differ) with a description."""

    file: str
    key: str
    relative: float | None
    what: str = ""


def differences(old: Path, new: Path, parts: tuple[str, ...] = ("dem", "model", "compare")
                ) -> list[Difference]:
    """The differences of every CSV, JSON and NPZ file below ``old/<part>``
    (figures excepted) from the same file below ``new`` (module docstring).
    A relative size of 0 is not listed."""
    out: list[Difference] = []
    for part in parts:
        for f in sorted((old / part).rglob("*")):
            if f.suffix not in (".csv", ".json", ".npz") or "figures" in f.parts:
                continue
            rel = f.relative_to(old).as_posix()
            g = new / rel
            if not g.is_file():
                out.append(Difference(rel, "", None, "file missing"))
                continue
            names = RENAMED.get(rel, RENAMED.get(f.parent.relative_to(old).as_posix(), {}))
            found = {".csv": _csv, ".json": _json, ".npz": _npz}[f.suffix](f, g, names,
                                                                           LEFT_OUT.get(rel, ()))
            out += [Difference(rel, *d) for d in found if d[1] != 0.0]
    return out


def _relative(a: np.ndarray, b: np.ndarray, axial: Any = False) -> tuple[float | None, str]:
    """The largest |a − b| (modulo π where ``axial``, a bool or a bool per
    value) over the largest |a| for floats (NaN where both are); None for
    shapes, NaN patterns, integers or text that differ."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return None, f"shape {a.shape} -> {b.shape}"
    if a.dtype.kind != "f" or b.dtype.kind != "f":
        if a.dtype.kind in "iub" and b.dtype.kind in "iub" or a.dtype.kind == b.dtype.kind:
            return (0.0, "") if np.array_equal(a, b) else (None, "values differ")
        return None, f"type {a.dtype} -> {b.dtype}"
    if not np.array_equal(np.isnan(a), np.isnan(b)):
        return None, "NaN at other places"
    if not np.any(np.isfinite(a)):
        return 0.0, ""
    if not np.array_equal(np.isinf(a), np.isinf(b)) or np.any(a[np.isinf(a)] != b[np.isinf(a)]):
        return None, "infinities differ"
    fin = np.isfinite(a)
    scale = float(np.max(np.abs(a[fin])))
    diff = np.where(np.broadcast_to(axial, a.shape), wrap_axial(a - b), a - b)[fin]
    return float(np.max(np.abs(diff))) / (scale or 1.0), ""


def _csv(f: Path, g: Path, names: dict, left_out) -> list[tuple]:
    try:
        a = pd.read_csv(f, keep_default_na=True)
    except pd.errors.EmptyDataError:            # an empty table (a model with no band)
        return [] if g.read_text().strip() == "" else [("", None, "was empty")]
    b = pd.read_csv(g)
    if "measure" in a:
        a["measure"] = a["measure"].replace(names)
    a = a.rename(columns=names)
    if len(a) != len(b):
        return [("", None, f"{len(a)} rows -> {len(b)}")]
    directions = _directions(a)
    out: list[tuple] = []
    for c in a.columns:
        if c not in b:
            out.append((c, None, "column missing"))
        elif a[c].dtype.kind == "O" or b[c].dtype.kind == "O":
            if not a[c].fillna("").astype(str).equals(b[c].fillna("").astype(str)):
                out.append((c, None, "text differs"))
        else:
            x, y = a[c].to_numpy(), b[c].to_numpy()
            axial = np.zeros(len(a), dtype=bool)
            if c in directions:
                axial, undefined = directions[c]
                x, y = (np.where(undefined, np.nan, v.astype(float)) for v in (x, y))
            out.append((c, *_relative(x, y, axial)))
    return out


def _directions(t: pd.DataFrame) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{column: (rows holding a direction, rows where it is undefined)} for
    the columns of ``t`` that hold directions (rad) or their standard errors:
    ``theta_X…`` beside its amplitude ``a_X…`` (and ``theta_X…_se``, not a
    direction, undefined where the direction is), and in a score table (a
    ``measure`` column) the ``dem`` and ``model`` values of the θ_X rows,
    beside those of the amplitude's row of the same stage
    (:data:`AMPLITUDE_MIN`)."""
    out = {}
    for c in t.columns:
        amp = "a_" + c[len("theta_"):].removesuffix("_se")
        if c.startswith("theta_") and amp in t:
            small = ~(np.abs(t[amp].to_numpy(dtype=float)) >= AMPLITUDE_MIN)
            out[c] = (np.full(len(t), not c.endswith("_se")), small)
    if "measure" in t and "stage" in t:
        rows = t["measure"].isin(list(_AMPLITUDE_ROW)).to_numpy()
        for side in ("dem", "model"):
            value = dict(zip(zip(t["stage"], t["measure"]), t[side]))
            a = np.array([value.get((s, _AMPLITUDE_ROW.get(m, "")), np.nan)
                          for s, m in zip(t["stage"], t["measure"])], dtype=float)
            out[side] = (rows, rows & ~(np.abs(a) >= AMPLITUDE_MIN))
    return out


def _json(f: Path, g: Path, names: dict, left_out) -> list[tuple]:
    return _json_values(json.loads(f.read_text()), json.loads(g.read_text()), names, left_out)


def _json_values(a: Any, b: Any, names: dict, left_out) -> list[tuple]:
    """The differences of two parsed JSON values (:func:`_json`)."""
    out: list[tuple] = []

    def walk(a: Any, b: Any, key: str) -> None:
        if key in left_out:
            return
        if isinstance(a, dict):
            if not isinstance(b, dict):
                out.append((key, None, "not a table any more"))
                return
            for k, v in a.items():
                new = names.get(k, k)
                sub = f"{key}.{new}" if key else new
                if new not in b:
                    out.append((sub, None, "key missing"))
                else:
                    walk(v, b[new], sub)
        elif isinstance(a, list) and a and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                               or v is None for v in a):
            if not isinstance(b, list):
                out.append((key, None, "not a list any more"))
                return
            out.append((key, *_relative(_floats(a), _floats(b))))
        elif isinstance(a, list):
            if not isinstance(b, list) or len(a) != len(b):
                out.append((key, None, "list differs in length"))
                return
            for i, (u, v) in enumerate(zip(a, b)):
                walk(u, v, f"{key}[{i}]")
        elif isinstance(a, float) and isinstance(b, (int, float)) and not isinstance(b, bool):
            out.append((key, *_relative(np.array([a]), np.array([float(b)]))))
        elif isinstance(a, str) and isinstance(b, str) and a != b:
            out.append((key, *_text(a, b)))
        elif a != b or type(a) is not type(b):
            out.append((key, None, f"{a!r:.60} -> {b!r:.60}"))

    walk(a, b, "")
    return out


_NUMBER = re.compile(r"([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)")


def _text(a: str, b: str) -> tuple[float | None, str]:
    """Two messages that differ: the same words and the numbers in them
    within a relative size (the largest over the numbers), or None."""
    pa, pb = _NUMBER.split(a), _NUMBER.split(b)
    if len(pa) != len(pb) or pa[::2] != pb[::2]:
        return None, f"{a!r:.60} -> {b!r:.60}"
    x, y = np.array(pa[1::2], dtype=float), np.array(pb[1::2], dtype=float)
    return float(np.max(np.abs(x - y) / np.maximum(np.abs(x), np.finfo(float).tiny))), ""


def _floats(values: list) -> np.ndarray:
    """A JSON list of numbers (null for NaN) as floats; integers stay integers."""
    if all(isinstance(v, int) for v in values):
        return np.asarray(values)
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _npz(f: Path, g: Path, names: dict, left_out) -> list[tuple]:
    out: list[tuple] = []
    with np.load(f) as a, np.load(g) as b:
        for k in a.files:
            new = names.get(k, k)
            if new not in b.files:
                out.append((new, None, "array missing"))
            elif k == "_meta":                    # JSON text: compared as JSON
                ma, mb = json.loads(str(a[k])), json.loads(str(b[new]))
                out += [(f"_meta.{d[0]}", *d[1:]) for d in _json_values(ma, mb, names, ())]
            else:
                out.append((new, *_relative(a[k], b[new])))
    return out



def stored_run_copy(dst: Path) -> Path:
    """``dst`` holding a copy of the stored run's scenario and DEM run only
    (what ``compare.run_scenario(..., resume=True)`` needs to compute the
    rest)."""
    dst.mkdir(parents=True)
    shutil.copyfile(REF / "scenario.toml", dst / "scenario.toml")
    shutil.copytree(REF / "dem", dst / "dem")
    return dst


def dem_prefix(config: dem.BiaxialConfig, out: Path, packing: dem.Packing) -> Path:
    """The run directory (``out/dem``) of ``config`` from ``packing`` stopped
    after its first output interval (−ε22 = ``output_every``)."""
    short = dataclasses.replace(config, axial_strain_max=config.output_every)
    dem.run_biaxial(short, out / "dem", progress=False, packing=packing)
    return out


def stored_prefix(dst: Path, n_snapshots: int) -> Path:
    """``dst/dem`` holding the stored DEM run's packing, stiffness, history
    rows and snapshots up to snapshot ``n_snapshots - 1`` (the files
    :func:`dem_prefix` writes that do not depend on where the run stops)."""
    d = dst / "dem"
    (d / "snapshots").mkdir(parents=True)
    for name in ("packing.npz", "stiffness.json"):
        shutil.copyfile(REF / "dem" / name, d / name)
    for k in range(n_snapshots):
        name = f"snapshots/snapshot_{k:05d}.npz"
        shutil.copyfile(REF / "dem" / name, d / name)
    lines = (REF / "dem" / "history.csv").read_text().splitlines(keepends=True)
    (d / "history.csv").write_text("".join(lines[:1 + n_snapshots]))  # a row per snapshot
    return dst


def nudge_floats(d: Path) -> None:
    """Every floating-point array of every snapshot and of the packing of the
    DEM run directory ``d`` moved by one ulp toward +inf, in place."""
    for f in [d / "packing.npz", *sorted((d / "snapshots").glob("*.npz"))]:
        with np.load(f) as z:
            arrays = {k: np.nextafter(z[k], np.inf) if z[k].dtype.kind == "f" else z[k]
                      for k in z.files}
        np.savez_compressed(f, **arrays)
