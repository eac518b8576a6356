"""Model scenario files: the ``[material]``, ``[model]`` and ``[biaxial]`` tables of a TOML file.

``[model]`` holds the ModelParams fields (SI; angles in rad; ``alpha_n``,
``alpha_t``, the non-affine closure, are optional and 1 when absent). ``[material]``
(optional) holds what the model shares with the DEM of a paired scenario,
written once: the keys of :data:`MATERIAL_KEYS` (``radius`` is the model's
R; ``mu``, ``kn``, ``kt``, ``k_ms``, ``k_gs`` its fields of the same name;
``density`` is the DEM's only); a value given in ``[material]`` and again in
``[model]`` is an error naming both.  ``[biaxial]`` holds the keyword
options of :func:`continuum.biaxial` (BiaxialSettings fields;
``band_angle_deg`` and ``max_band_shear`` included). The model reads
only these three tables; the paired scenario format of the workbench
(``compare.workbench``) adds ``[dem]`` and ``[compare]``, which the model
ignores (any other table is an error).

The shipped scenarios live in :data:`SCENARIO_DIR` (``continuum/scenarios``,
installed with the package; in the repository a link to the top-level
``scenarios/``, their one source) and are found by name:
``load_model_scenario("paper")``.
"""

from __future__ import annotations

import os
import tempfile
import tomllib
import typing
from dataclasses import MISSING, fields
from pathlib import Path

from tqdm.auto import tqdm

from ._biaxial import BiaxialResult, BiaxialSettings, biaxial
from ._params import ModelParams

__all__ = ["load_model_scenario", "model_scenario_from_dict", "read_scenario_tables",
           "biaxial_from_scenario", "scenario_path", "shipped_scenarios", "check_output_dir",
           "SCENARIO_DIR", "MODEL_TABLES", "MATERIAL_KEYS"]

#: the scenarios shipped with the package
SCENARIO_DIR = Path(__file__).parent / "scenarios"
#: the tables of a scenario file the model reads: the shared material and its own two
MODEL_TABLES = ("material", "model", "biaxial")
#: the tables of the workbench's paired format, which the model does not read
_PAIRED_TABLES = ("dem", "compare")
#: the keys of ``[material]`` (all numbers, SI) and the ModelParams field
#: each sets (None: not a model input; ``density``, kg/m², is the DEM's)
MATERIAL_KEYS = {"radius": "R", "mu": "mu", "kn": "kn", "kt": "kt", "k_ms": "k_ms",
                 "k_gs": "k_gs", "density": None}


def shipped_scenarios() -> list[Path]:
    """The scenario files in :data:`SCENARIO_DIR`, sorted by name.

    >>> [p.stem for p in shipped_scenarios()]
    ['different-materials', 'like-for-like', 'like-for-like-corrected', 'like-for-like-mu01', 'paper', 'quick']
    """
    return sorted(SCENARIO_DIR.glob("*.toml"), key=lambda p: p.stem)


def scenario_path(name: str | os.PathLike) -> Path:
    """``name`` if it is a file, else the shipped scenario of that name
    (``"paper"`` or ``"paper.toml"``); FileNotFoundError naming the missing
    file, or for a bare name the shipped ones."""
    p = Path(name)
    if p.is_file():
        return p
    if p.parent != Path("."):
        raise FileNotFoundError(f"scenario file {p} does not exist")
    shipped = SCENARIO_DIR / (p.name if p.suffix == ".toml" else f"{p.name}.toml")
    if shipped.is_file():
        return shipped
    names = [s.stem for s in shipped_scenarios()]
    raise FileNotFoundError(f"scenario {str(name)!r} is neither a file nor a shipped scenario "
                            f"(shipped: {names})")


def load_model_scenario(path: str | os.PathLike) -> tuple[ModelParams, dict]:
    """Read a scenario file, or a shipped scenario by name; return
    (ModelParams, biaxial options).

    Raises FileNotFoundError if the file is missing and ValueError naming the
    file and the offending table, key and value otherwise (TOML syntax, a
    missing ``[model]`` table, unknown keys, wrong types, out-of-range values).

    >>> p, opts = load_model_scenario("paper")
    >>> p.mu, opts["band_angle_deg"]
    (0.1, 65.0)
    """
    path = scenario_path(path)
    return model_scenario_from_dict(read_scenario_tables(path), where=str(path))


def read_scenario_tables(path: str | os.PathLike) -> dict:
    """The parsed TOML tables of a scenario file; FileNotFoundError if it is
    missing, ValueError naming the file for bad TOML."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"scenario file {path} does not exist")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path}: not valid TOML: {err}") from None
    except UnicodeDecodeError as err:
        raise ValueError(f"{path}: not a text file: {err}") from None


_TYPE_NAMES = {float: "a number", int: "an integer", str: "a string", bool: "true or false",
               tuple: "a list", list: "a list"}


def _accepts(tp, value) -> bool:
    if tp is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if tp is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if tp in (tuple, list):
        return isinstance(value, (list, tuple))
    return isinstance(value, tp)


def _check_table_types(where: str, table: str, given: dict, cls) -> None:
    """Check the values of a scenario table against the field types of the
    dataclass ``cls``; ValueError ``"<where>: [table] key = value: expected
    <type>"`` for the first mismatch (unknown keys are checked elsewhere)."""
    hints = typing.get_type_hints(cls)
    for key, value in given.items():
        if key not in hints:
            continue
        tp = hints[key]
        options = [a for a in typing.get_args(tp) if a is not type(None)] or [tp]
        options = [typing.get_origin(a) or a for a in options]
        if not any(_accepts(a, value) for a in options):
            allowed = " or ".join(_TYPE_NAMES.get(a, a.__name__) for a in options)
            raise ValueError(f"{where}: [{table}] {key} = {value!r}: expected {allowed}")


def _model_table(cfg: dict, where: str) -> tuple[dict, dict]:
    """The ``[model]`` table with the model's ``[material]`` values added
    under its field names (:data:`MATERIAL_KEYS`), and {field: "[material]
    key"} of those added.  ``[material]`` is checked (only
    :data:`MATERIAL_KEYS`, every value a number; ranges are checked by each
    side, naming the ``[material]`` key); a value given in ``[material]`` and
    again in ``[model]`` (under the material key or the field's name) raises
    ValueError naming the file, both tables and both keys.

    >>> _model_table({"material": {"radius": 0.005}, "model": {"nu0": 0.2}}, "f.toml")
    ({'nu0': 0.2, 'R': 0.005}, {'R': '[material] radius'})
    """
    mat = cfg.get("material", {})
    if not isinstance(mat, dict):
        raise ValueError(f"{where}: material = {mat!r}: expected a [material] table")
    unknown = sorted(set(mat) - set(MATERIAL_KEYS))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown} in [material]; "
                         f"allowed: {list(MATERIAL_KEYS)}")
    table, origin = dict(cfg["model"]), {}
    for key, value in mat.items():
        if not _accepts(float, value):
            raise ValueError(f"{where}: [material] {key} = {value!r}: expected a number")
        given = [n for n in dict.fromkeys([key, MATERIAL_KEYS[key]]) if n is not None and n in table]
        if given:
            raise ValueError(f"{where}: {key} is given twice, [material] {key} = {value!r} and "
                             f"[model] {given[0]} = {table[given[0]]!r}; give it once: in "
                             "[material] for both sides, or in each side's table")
        if MATERIAL_KEYS[key] is not None:
            table[MATERIAL_KEYS[key]] = value
            origin[MATERIAL_KEYS[key]] = f"[material] {key}"
    return table, origin


def model_scenario_from_dict(cfg: dict, where: str = "scenario") -> tuple[ModelParams, dict]:
    """:func:`load_model_scenario` of the parsed tables ``cfg``; errors start
    with ``where`` (the file name) and name the table.  ``[material]``
    values enter ``[model]``; the paired format's ``[dem]`` and ``[compare]``
    are not read (``compare.load_scenario`` reads them)."""
    if not cfg:
        raise ValueError(f"{where}: the scenario is empty (no tables); a model scenario needs "
                         "a [model] table")
    allowed_tables = MODEL_TABLES + _PAIRED_TABLES
    unknown = sorted(set(cfg) - set(allowed_tables))
    if unknown:
        raise ValueError(f"{where}: unknown table(s) {unknown}; allowed: {list(allowed_tables)}")
    if "model" not in cfg or not isinstance(cfg["model"], dict):
        raise ValueError(f"{where}: no [model] table")
    if not isinstance(cfg.get("biaxial", {}), dict):
        raise ValueError(f"{where}: biaxial = {cfg['biaxial']!r}: expected a [biaxial] table")
    model, origin = _model_table(cfg, where)
    opts = cfg.get("biaxial", {})
    for table, given, cls in (("model", cfg["model"], ModelParams),
                              ("biaxial", opts, BiaxialSettings)):
        allowed = {f.name for f in fields(cls)}
        unknown = sorted(set(given) - allowed)
        if unknown:
            given_text = ", ".join(f"{k} = {given[k]!r}" for k in unknown)
            raise ValueError(f"{where}: unknown key(s) {unknown} in [{table}] ({given_text}); "
                             f"allowed: {sorted(allowed)}")
        _check_table_types(where, table, given, cls)
    missing = sorted({f.name for f in fields(ModelParams) if f.default is MISSING} - set(model))
    if missing:
        shared = [f"{n} ([material] {k})" for k, n in MATERIAL_KEYS.items() if n in missing]
        raise ValueError(f"{where}: [model] lacks {missing}"
                         + (f"; shared ones may be given in [material]: {', '.join(shared)}"
                            if shared else ""))
    try:
        params = ModelParams(**model)
    except (ValueError, TypeError) as err:
        field = str(err).split(" ", 1)[0]   # the field's error starts "<field> = ..."
        at = f"{origin[field]} (the model's {field}):" if field in origin else "[model]"
        raise ValueError(f"{where}: {at} {err}") from None
    try:
        BiaxialSettings(**opts)
    except (ValueError, TypeError) as err:
        raise ValueError(f"{where}: [biaxial] {err}") from None
    return params, dict(opts)


def check_output_dir(path: str | os.PathLike, what: str = "--out") -> Path:
    """Check, before any work, that directory ``path`` can be created or
    written; return it.  Writes nothing that stays (a temporary file in the
    nearest existing ancestor is created and removed).  ValueError
    ``"<what> <path>: ..."`` otherwise."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{what} {path}: exists and is not a directory")
    base = path
    while not base.exists():
        base = base.parent
    if not base.is_dir():
        raise ValueError(f"{what} {path}: cannot be created, {base} is not a directory")
    try:
        with tempfile.TemporaryFile(dir=base):
            pass
    except OSError as err:
        raise ValueError(f"{what} {path}: not writable ({base}: {err.strerror})") from None
    return path


class _ProgressBars:
    """The ``progress`` of :func:`continuum.biaxial` as one tqdm bar per
    stage, made as the DEM's loading bar is (total, ETA, the state as
    postfix); a stage's bar closes, complete, when the stage ends (its total
    set to the increments done: the homogeneous stage ends at the onset of
    the band, before its limit)."""

    _DESC = {"homogeneous": "model, homogeneous stage", "band": "model, band stage"}

    def __init__(self):
        self._bars = {}

    def __call__(self, stage, done, total, **state):
        bar = self._bars.get(stage)
        if bar is None:
            self.close()
            bar = self._bars[stage] = tqdm(total=total, unit=" increments",
                                           desc=self._DESC[stage], smoothing=0.1)
        bar.total = total
        bar.set_postfix({k: f"{v:.4f}" for k, v in state.items()}, refresh=False)
        bar.update(done - bar.n)
        if done >= total:
            bar.close()

    def close(self):
        for bar in self._bars.values():
            bar.close()


def biaxial_from_scenario(params: ModelParams, options: dict,
                          progress: bool = False) -> BiaxialResult:
    """:func:`continuum.biaxial` with the ``[biaxial]`` options of a scenario
    (as returned by :func:`load_model_scenario`); ``progress`` shows a tqdm
    bar per stage over its increments, with its total and ETA: the
    homogeneous stage (total: the increments to ``eps22_limit``, an upper
    bound, the stage ends at the onset of the band) and the band stage
    (total: the increments to ``max_band_shear``)."""
    bars = _ProgressBars() if progress else None
    try:
        return biaxial(params, progress=bars, **options)
    finally:
        if bars is not None:
            bars.close()
