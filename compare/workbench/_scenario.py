"""Paired scenario files: the model and the DEM of one biaxial test.

A scenario is a TOML file (``scenarios/*.toml``) with the tables

* ``[material]`` — what both sides share, written once
  (:data:`MATERIAL_NAMES`: ``radius`` = the model's R = the DEM's radius,
  ``mu``, ``kn``, ``kt``, ``k_ms``, ``k_gs`` the fields of that name on
  both sides, ``density`` the DEM's only); required with a ``[dem]`` table.  A value the two sides
  do not share (a pairing with deliberately different values, such as the
  paper's model μ = 0.1 against the DEM's μ = 0.5) is left out of
  ``[material]`` and written in each side's table;
* ``[model]`` — the rest of :class:`continuum.ModelParams` (SI, rad);
* ``[biaxial]`` — options of :func:`continuum.biaxial` (optional);
* ``[dem]`` — the rest of :class:`dem.BiaxialConfig` (optional; omitted
  fields take their defaults; without the table the scenario is
  model-only, run with ``mpdem run --only model``); an older name of a
  field (:data:`dem.RENAMED_FIELDS`: ``radius_mean``, ``friction``,
  ``rolling_k_ms``, ``rolling_k_gs``) is read as the new one with a
  one-line message;
* ``[compare]`` — tolerances overriding :data:`compare.DEFAULT_TOLERANCES`,
  ``calibrate`` (model inputs set from the DEM's first biaxial snapshot
  before the model runs, any of :data:`compare.CALIBRATION_KEYS`) and ``moduli``
  (true: the runner measures the small-strain moduli with
  :func:`dem.strain_probe`; spring law only) and ``figure_files`` (the
  files each report figure is also written as, a subset of ["png", "svg"])
  (optional).

A value in ``[material]`` and again in a side's table (under the material
key or either side's name) is an error naming both; a file of the older
format (no ``[material]``) gets one line saying what moved where.  The first comment line is the scenario's
description.  Errors name the file, the table and the key.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np
import pandas as pd

import continuum
import dem

from ..pairing._calibrate import CALIBRATION_KEYS
from ..pairing._scores import DEFAULT_TOLERANCES

__all__ = ["Scenario", "load_scenario", "scenario_from_dict", "dump_scenario", "shipped_scenarios",
           "model_inputs", "SCENARIO_DIR", "SCENARIO_TABLES", "MATERIAL_NAMES",
           "CALIBRATION_FIELDS", "INPUT_COLUMNS", "PAPER_STATED", "COMPARE_OPTIONS",
           "RENAMED_TOLERANCES"]

#: the scenarios shipped with the package (:data:`continuum.SCENARIO_DIR`)
SCENARIO_DIR = continuum.SCENARIO_DIR
shipped_scenarios = continuum.shipped_scenarios
#: the tables of a paired scenario: the model's (:data:`continuum.MODEL_TABLES`:
#: the shared material, the model's and the biaxial test's), the DEM's and the comparison's
SCENARIO_TABLES = (*continuum.MODEL_TABLES, "dem", "compare")
#: [material] key -> (the model's field or None, the DEM's BiaxialConfig field):
#: the DEM's field has the key's name; the rolling stiffnesses map 1:1 (docs/dem.md,
#: "The rolling mapping")
MATERIAL_NAMES = {k: (f, k) for k, f in continuum.MATERIAL_KEYS.items()}
#: the [compare] tolerances' older names (scenarios written before the rename): old -> new
RENAMED_TOLERANCES = {"frac_GS": "sliding_fraction", "frac_MS": "microslip_fraction"}
#: the ModelParams field of each model input [compare] calibrate may set
#: from the DEM (:data:`compare.CALIBRATION_KEYS`)
CALIBRATION_FIELDS = {k: "m_angle" if k == "m" else k for k in CALIBRATION_KEYS}
#: the [compare] keys besides the tolerances: {key: (type, default, meaning)}
#: (docs/scenario-keys.md)
COMPARE_OPTIONS: dict[str, tuple[str, Any, str]] = {
    "calibrate": ("list of strings: " + ", ".join(CALIBRATION_KEYS), [],
                  "Model inputs measured on the DEM's first biaxial snapshot before the model "
                  "runs (compare.calibrate_model); needs [dem]"),
    "moduli": ("boolean", False,
               "Measure the DEM's small-strain moduli (dem.strain_probe) against the model's "
               "tangent; needs [dem] contact_law = \"spring\" and rolling other than "
               "\"elastic_plastic\""),
    "figure_files": ("list of strings: png, svg", ["png", "svg"],
                     "The files each report figure is also written as, beside report.html in "
                     "compare/figures/ (the page embeds the PNG either way; an SVG costs a "
                     "second drawing of the figure)"),
}


@dataclass(frozen=True)
class Scenario:
    """A loaded scenario (see the module docstring)."""

    name: str
    path: Path | None
    description: str
    params: continuum.ModelParams
    biaxial: dict
    dem: dem.BiaxialConfig | None
    tolerances: dict
    tables: dict  # the parsed tables ([dem] under the fields' names), for variants (sweeps)
    calibrate: tuple = ()  # CALIBRATION_KEYS set from the DEM before the model runs
    moduli: bool = False   # measure the DEM's small-strain moduli (dem.strain_probe)
    figure_files: tuple = ("png", "svg")  # the report's figure files (compare/figures/)


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Read and validate a paired scenario file, or a shipped scenario by
    name (:func:`continuum.scenario_path`).

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` naming
    the file and the offending table or key otherwise.

    >>> s = load_scenario("paper")
    >>> s.name, s.params.mu, s.dem.mu, s.dem.n_particles
    ('paper', 0.1, 0.5, 4000)
    >>> s = load_scenario("like-for-like")
    >>> s.params.mu == s.dem.mu, s.params.R == s.dem.radius, s.calibrate
    (True, True, ('nu0', 'chi', 'm', 'f_initial'))
    """
    path = continuum.scenario_path(path)
    tables = continuum.read_scenario_tables(path)  # named errors: missing file, bad TOML
    lines = path.read_text().splitlines()
    first = lines[0] if lines else ""
    return scenario_from_dict(tables, name=path.stem, path=path,
                              description=first.lstrip("# ").strip() if first.startswith("#") else "")


def scenario_from_dict(cfg: dict, name: str, path: Path | None = None,
                       description: str = "") -> Scenario:
    """A :class:`Scenario` from parsed tables ``cfg`` (errors name ``path``
    or ``name``)."""
    where = str(path) if path is not None else name
    if not cfg:
        raise ValueError(f"{where}: the scenario is empty (no tables); a scenario needs [model] "
                         "(the model alone), or [material], [model] and [dem] (model and DEM)")
    unknown = sorted(set(cfg) - set(SCENARIO_TABLES))
    if unknown:
        raise ValueError(f"{where}: unknown table(s) {unknown}; allowed: {list(SCENARIO_TABLES)}")
    if "dem" in cfg and "material" not in cfg:
        raise ValueError(_older_format(where, cfg))
    if isinstance(cfg.get("compare"), dict):   # an older tolerance name read as the new
        cfg = {**cfg, "compare": dem.renamed_fields(cfg["compare"], f"{where}: [compare]",
                                                    RENAMED_TOLERANCES)}
    # [material], [model], [biaxial] checked; the model's [material] values read once, there
    params, biaxial = continuum.model_scenario_from_dict(cfg, where=where)
    cfg_dem = _dem_config(cfg, where) if "dem" in cfg else None
    calibrate, moduli, figure_files, tol = _compare_table(cfg, where, cfg_dem)
    tables = dict(cfg)
    if cfg_dem is not None:  # kept under the fields' names (an older name read as the new)
        tables["dem"] = {dem.RENAMED_FIELDS.get(k, k): v for k, v in cfg["dem"].items()}
    return Scenario(name=name, path=path, description=description, params=params,
                    biaxial=biaxial, dem=cfg_dem, tolerances=tol, tables=tables,
                    calibrate=calibrate, moduli=moduli, figure_files=figure_files)


def _older_format(where: str, cfg: dict) -> str:
    """The one-line message for a paired scenario without [material]: what
    moves where."""
    model, dem_t = cfg.get("model", {}), cfg.get("dem", {})
    written = {dem.RENAMED_FIELDS.get(k, k): k for k in dem_t}   # the field -> as written
    moves = []
    for key, (field, dem_field) in MATERIAL_NAMES.items():
        as_written = written.get(dem_field)
        if field in model and as_written is not None and model[field] == dem_t[as_written]:
            moves.append(f"[model] {field} and [dem] {as_written} -> [material] {key}")
    todo = ("move " + "; ".join(moves) if moves else
            "add one (empty if the sides share nothing)")
    return (f"{where}: no [material] table (an older scenario format): what both sides share "
            "is now written once in [material] and a value the sides do not share stays in "
            f"its side's table; {todo}")


def _dem_table(cfg: dict, where: str) -> tuple[dict, dict]:
    """The ``[dem]`` table, its older names read as the new ones
    (:func:`dem.renamed_fields`, a one-line :class:`dem.RenamedWarning`
    each), with the ``[material]`` values (checked by
    :func:`continuum.model_scenario_from_dict`) added, and {field:
    "[material] key" or "[dem] <older name>"} of the fields not written
    under their own name in ``[dem]``.  A value given in ``[material]`` and
    again in ``[dem]`` (under the field's name, an older one or the
    model's) raises ValueError naming the file, both tables and both keys.

    >>> _dem_table({"material": {"radius": 0.005}, "dem": {"seed": 1}}, "f.toml")
    ({'seed': 1, 'radius': 0.005}, {'radius': '[material] radius'})
    """
    for key, value in cfg["material"].items():
        field = continuum.MATERIAL_KEYS[key]
        given = [n for n in cfg["dem"] if n in (key, field) or dem.RENAMED_FIELDS.get(n) == key]
        if given:
            raise ValueError(f"{where}: {key} is given twice, [material] {key} = {value!r} and "
                             f"[dem] {given[0]} = {cfg['dem'][given[0]]!r}; give it once: in "
                             "[material] for both sides, or in each side's table")
    table = dem.renamed_fields(cfg["dem"], f"{where}: [dem]")
    origin = {new: f"[dem] {old}" for old, new in dem.RENAMED_FIELDS.items() if old in cfg["dem"]}
    table.update(cfg["material"])
    origin.update({key: f"[material] {key}" for key in cfg["material"]})
    return table, origin


def _dem_config(cfg: dict, where: str) -> dem.BiaxialConfig:
    """The [dem] table with [material] merged in, as a BiaxialConfig; a
    field's error is located where its value was written (``[material]
    mu (the DEM's mu): ...``)."""
    if not isinstance(cfg["dem"], dict):
        raise ValueError(f"{where}: dem = {cfg['dem']!r}: expected a [dem] table")
    table, origin = _dem_table(cfg, where)
    try:
        return dem.BiaxialConfig.from_dict(table)
    except (ValueError, TypeError) as err:
        field = str(err).split(" ", 1)[0]   # the field's error starts "<field> = ..."
        at = f"{origin[field]} (the DEM's {field}):" if field in origin else "[dem]:"
        raise ValueError(f"{where}: {at} {err}") from None


def _compare_table(cfg: dict, where: str, cfg_dem) -> tuple[tuple, bool, tuple, dict]:
    """(calibrate, moduli, figure_files, tolerances) of the [compare] table, checked."""
    tab = cfg.get("compare", {})
    if not isinstance(tab, dict):
        raise ValueError(f"{where}: compare = {tab!r}: expected a [compare] table")
    allowed = sorted(DEFAULT_TOLERANCES) + list(COMPARE_OPTIONS)
    bad = sorted(set(tab) - set(allowed))
    if bad:
        raise ValueError(f"{where}: unknown key(s) {bad} in [compare]; allowed: {allowed}")
    tol = {k: v for k, v in tab.items() if k not in COMPARE_OPTIONS}
    for k, v in tol.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0:
            raise ValueError(f"{where}: [compare] {k} = {v!r}; expected a number > 0")
    cal = tab.get("calibrate", COMPARE_OPTIONS["calibrate"][1])
    if not isinstance(cal, list) or not all(isinstance(c, str) for c in cal):
        raise ValueError(f"{where}: [compare] calibrate = {cal!r}: expected a list of names "
                         f"from {list(CALIBRATION_KEYS)}")
    unknown = [c for c in cal if c not in CALIBRATION_KEYS]
    if unknown or len(set(cal)) < len(cal):
        what = f"unknown {unknown}" if unknown else "a name repeated"
        raise ValueError(f"{where}: [compare] calibrate = {cal!r}: {what}; allowed: "
                         f"{list(CALIBRATION_KEYS)}")
    if cal and cfg_dem is None:
        raise ValueError(f"{where}: [compare] calibrate = {cal!r} needs a [dem] table (the "
                         "model's inputs are measured on the DEM's first snapshot)")
    moduli = tab.get("moduli", COMPARE_OPTIONS["moduli"][1])
    if not isinstance(moduli, bool):
        raise ValueError(f"{where}: [compare] moduli = {moduli!r}: expected true or false")
    if moduli and (cfg_dem is None or not cfg_dem.spring or cfg_dem.rolling == "elastic_plastic"):
        got = ("no [dem] table" if cfg_dem is None else
               f"contact_law = {cfg_dem.contact_law!r}, rolling = {cfg_dem.rolling!r}")
        raise ValueError(f"{where}: [compare] moduli = true: the strain probe needs [dem] "
                         "contact_law = \"spring\" and rolling \"none\", \"ms_gs\" or "
                         f"\"ms_gs_capped\" ({got})")
    files = tab.get("figure_files", COMPARE_OPTIONS["figure_files"][1])
    allowed_files = COMPARE_OPTIONS["figure_files"][1]
    if (not isinstance(files, list) or not all(f in allowed_files for f in files)
            or len(set(files)) < len(files)):
        raise ValueError(f"{where}: [compare] figure_files = {files!r}: expected a list of "
                         f"distinct names from {allowed_files}")
    return tuple(cal), moduli, tuple(files), tol


def _toml_value(v) -> str | None:
    """A scalar (number, string, boolean) or a list of scalars as TOML; None
    for anything else."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # TOML basic strings escape as JSON
    if isinstance(v, list):
        items = [_toml_value(x) for x in v]
        if all(x is not None and not isinstance(y, list) for x, y in zip(items, v)):
            return "[" + ", ".join(cast(list[str], items)) + "]"
    return None


def dump_scenario(tables: dict) -> str:
    """TOML text of scenario tables of scalars (numbers, strings, booleans)
    and lists of scalars, readable by :func:`load_scenario`.

    >>> print(dump_scenario({"dem": {"n_particles": 300, "rolling": "none"},
    ...                      "compare": {"calibrate": ["nu0", "m"]}}))
    [dem]
    n_particles = 300
    rolling = "none"
    <BLANKLINE>
    [compare]
    calibrate = ["nu0", "m"]
    <BLANKLINE>
    """
    out = []
    for table, kv in tables.items():
        out.append(f"[{table}]")
        for k, v in kv.items():
            text = _toml_value(v)
            if text is None:
                raise ValueError(f"[{table}] {k} = {v!r}: only numbers, strings, booleans "
                                 "and lists of them")
            out.append(f"{k} = {text}")
        out.append("")
    return "\n".join(out)


#: columns of a run's compare/model_inputs.csv (:func:`model_inputs`)
INPUT_COLUMNS = ("parameter", "value", "unit", "source", "entry", "scenario_value", "value_se",
                 "measure", "dem_value")
_UNITS = {"R": "m", "f_initial": "N", "kn": "N/m", "kt": "N/m", "k_gs": "N·m", "k_ms": "N·m",
          "phi": "rad", "m_angle": "rad"}
#: the model inputs the paper states (section 4: R, ν0, χ = χ* = φ = 0,
#: f_initial = −R kn/20, kn = kt, m = (0, 1)); it does not state μ, k_GS, k_MS
PAPER_STATED = ("R", "nu0", "chi", "chi_star", "phi", "f_initial", "kn", "kt", "m_angle")


def _dem_uses(config, field: str | None) -> bool:
    """Whether the DEM ``config`` uses its material field ``field``."""
    if config is None or field is None:
        return False
    if field in ("kn", "kt"):
        return config.spring
    if field in ("k_ms", "k_gs"):
        return config.rolling.startswith("ms_gs")
    return True


def model_inputs(sc: Scenario, params: continuum.ModelParams,
                 calibration: pd.DataFrame | None = None) -> pd.DataFrame:
    """Every model input of a run of ``sc`` with its source (columns
    :data:`INPUT_COLUMNS`, one row per numeric ModelParams field the model
    uses, SI, angles in rad: the jamming law's ``z_c``, ``z0``, ``phi_c``,
    ``beta`` only when ``params.coordination`` is ``"jamming"``, and
    ``force_levels`` only with a force distribution; the law, the
    distribution and its table are in the result's parameters).

    ``params``: the inputs the model ran with; ``calibration``: the table of
    :func:`compare.calibrate_model` (parameter, value, value_se, measure).
    ``source``: "calibrated" (a ``[compare] calibrate`` input: measured on
    the DEM's first biaxial snapshot, with ``value_se`` and ``measure``), "paper"
    (the scenario's value is the one the paper states, :data:`PAPER_STATED`),
    "scenario" (chosen by the scenario) or "default" (an optional field the
    scenario does not write: the affinities alpha_n = alpha_t = 1 of the
    non-affine closure, i.e. the paper's affine kinematics; the jamming
    law's fitted parameters).  ``entry``: where the scenario
    writes it (``[material] radius``, ``[model] mu``); ``scenario_value``:
    its value there; ``dem_value``: the DEM's value of the same material
    quantity (NaN for what the DEM does not have or does not use: kn, kt
    with rigid contacts, k_ms, k_gs without the ``ms_gs`` rolling laws).

    >>> t = model_inputs(load_scenario("paper"), load_scenario("paper").params)
    >>> t.set_index("parameter").loc[["R", "mu"], ["source", "entry", "dem_value"]].values.tolist()
    [['paper', '[material] radius', 0.005], ['scenario', '[model] mu', 0.5]]
    """
    paper = continuum.paper_params()
    mat = sc.tables.get("material", {})
    by_field = {f: (k, dem_f) for k, (f, dem_f) in MATERIAL_NAMES.items() if f}
    calibrated = {CALIBRATION_FIELDS[k] for k in sc.calibrate}
    measured = {}
    if calibration is not None:
        for r in calibration.to_dict("records"):
            measured[CALIBRATION_FIELDS.get(r["parameter"], r["parameter"])] = r
    defaulted = {f.name for f in dataclasses.fields(continuum.ModelParams)
                 if f.default is not dataclasses.MISSING} - set(sc.tables.get("model", {}))
    used = [f.name for f in dataclasses.fields(continuum.ModelParams)
            if f.name not in ("coordination", "force_distribution", "force_table")
            and (params.coordination == "jamming" or f.name not in continuum.JAMMING_FIT)
            and (params.force_distribution != "uniform" or f.name != "force_levels")]
    rows = []
    for name in used:
        key, dem_field = by_field.get(name, (None, None))
        given = float(getattr(sc.params, name))
        m = measured.get(name, {}) if name in calibrated else {}
        if name in calibrated and math.isfinite(float(m.get("value_se", 0.0))):
            source = "calibrated"   # (an input the DEM does not determine keeps its source)
        elif name in defaulted:
            source = "default"      # not written: the field's default (alpha_n, alpha_t = 1)
        elif name in PAPER_STATED and math.isclose(given, getattr(paper, name), rel_tol=1e-12,
                                                   abs_tol=1e-15):
            source = "paper"
        else:
            source = "scenario"
        rows.append({"parameter": name, "value": float(getattr(params, name)),
                     "unit": _UNITS.get(name, ""), "source": source,
                     "entry": f"[material] {key}" if key in mat else f"[model] {name}",
                     "scenario_value": given, "value_se": float(m.get("value_se", np.nan)),
                     "measure": str(m.get("measure", "")),
                     "dem_value": float(getattr(sc.dem, dem_field))
                     if dem_field is not None and _dem_uses(sc.dem, dem_field) else np.nan})
    return pd.DataFrame(rows, columns=list(INPUT_COLUMNS))
