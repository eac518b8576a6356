"""Every scenario key, generated from the definitions: the reference
(:func:`scenario_keys`, docs/scenario-keys.md) and the commented template
of ``mpdem init`` (:func:`scenario_template`).

The keys are those :func:`compare.load_scenario` accepts, table by table:

* ``[model]`` — the fields of :class:`continuum.ModelParams`;
* ``[biaxial]`` — the fields of :class:`continuum.BiaxialSettings`;
* ``[dem]`` — the fields of :class:`dem.BiaxialConfig`;
* ``[material]`` — :data:`compare.workbench._scenario.MATERIAL_NAMES`, each
  documented by the field it sets (the model's, or the DEM's for
  ``density``);
* ``[compare]`` — the tolerances (:data:`compare.DEFAULT_TOLERANCES`,
  documented in :data:`compare.pairing._scores.TOLERANCE_DOCS`) and
  :data:`compare.workbench._scenario.COMPARE_OPTIONS`.

Meaning and unit of a dataclass field come from its entry in the class
docstring's numpy-format "Attributes" section (``name : type, unit`` and
an indented description whose first sentence is the meaning; ``{"a", "b"}``
as the type lists the allowed strings); its type and default from the field
itself (the type hints are what the loader checks).  Under ``python -OO``,
which strips docstrings, the meanings are empty.
"""

from __future__ import annotations

import dataclasses
import inspect
import itertools
import re
import textwrap
import typing
from dataclasses import dataclass

import continuum
import dem

from ..pairing._scores import DEFAULT_TOLERANCES, TOLERANCE_DOCS
from ._scenario import COMPARE_OPTIONS, MATERIAL_NAMES, SCENARIO_TABLES, Scenario, _toml_value

__all__ = ["ScenarioKey", "KEY_COLUMNS", "scenario_keys", "scenario_keys_markdown",
           "default_tables", "scenario_template", "field_docs"]

#: the columns of the reference (docs/scenario-keys.md)
KEY_COLUMNS = ("table", "key", "type", "default", "unit", "meaning")
#: the dataclass behind each side table
_CLASSES = {"model": continuum.ModelParams, "biaxial": continuum.BiaxialSettings,
            "dem": dem.BiaxialConfig}
_TYPES = {float: "number", int: "integer", str: "string", bool: "boolean",
          tuple: "list of numbers"}
_ENTRY = re.compile(r"^(\w+) : (.+)$")
_TABLE_NOTES = {
    "material": "what both sides share, written once: a key here sets the model's field and "
                "the DEM's, and may not be given again in [model] or [dem]",
    "model": "the model's inputs (continuum.ModelParams), SI, angles in rad",
    "biaxial": "options of continuum.biaxial (continuum.BiaxialSettings)",
    "dem": "the DEM (dem.BiaxialConfig; a key left out takes its default; without this table "
           "the scenario is model-only, mpdem run --only model)",
    "compare": "score tolerances (compare.DEFAULT_TOLERANCES), calibration, moduli probe",
}


@dataclass(frozen=True)
class ScenarioKey:
    """One key of a scenario table (a row of the reference)."""

    table: str
    key: str
    type: str
    default: typing.Any  # the value when the key is not written; None: unset
    unit: str            # "" for a dimensionless quantity
    meaning: str
    required: bool = False  # no default: written here (or, for a material field, in [material])


def _plain(text: str) -> str:
    """Docstring markup off: ``x`` and :role:`x` become x."""
    return re.sub(r":\w+:`~?([^`]+)`", r"\1", text).replace("``", "")


def field_docs(cls) -> dict[str, tuple[tuple[str, ...], str, str]]:
    """{field: (allowed strings, unit, meaning)} from the numpy-format
    "Attributes" section of the docstring of ``cls`` (module docstring).

    >>> field_docs(continuum.ModelParams)["f_initial"]
    ((), 'N', 'Initial normal contact force, ≤ 0 (compression negative)')
    """
    lines = inspect.cleandoc(cls.__doc__ or "").splitlines()
    rule = [i for i in range(1, len(lines)) if lines[i] and set(lines[i]) == {"-"}]
    start = next((i + 1 for i in rule if lines[i - 1] == "Attributes"), None)
    if start is None:
        return {}
    end = next((i - 1 for i in rule if i > start), len(lines))
    entries: dict[str, list] = {}
    name = None
    for line in lines[start:end]:
        m = _ENTRY.match(line)
        if m:
            name = m[1]
            entries[name] = [m[2], []]
        elif name is not None and line.startswith(" "):
            entries[name][1].append(line.strip())
    docs = {}
    for name, (head, body) in entries.items():
        choices: tuple[str, ...] = ()
        if head.startswith("{"):
            spec, _, unit = head.partition("}")
            choices = tuple(re.findall(r'"([^"]*)"', spec))
            unit = unit.lstrip(", ")
        else:
            unit = head.partition(", ")[2]
        # the first sentence: up to a full stop before two spaces or a capital
        first = re.split(r"(?<=\.)(?: {2,}| (?=[A-Z(`]))", " ".join(body), maxsplit=1)[0]
        docs[name] = (choices, unit.strip(), _plain(first).rstrip("."))
    return docs


def _type_text(hint, choices: tuple[str, ...]) -> str:
    args = typing.get_args(hint)
    options = [typing.get_origin(a) or a for a in args if a is not type(None)] or [hint]
    text = "string: " + ", ".join(choices) if choices else " or ".join(
        _TYPES.get(a, a.__name__) for a in options)
    return text + " or unset" if type(None) in args else text


def _field_rows(table: str, cls) -> list[ScenarioKey]:
    """The rows of the fields of dataclass ``cls`` as keys of ``table``."""
    docs, hints = field_docs(cls), typing.get_type_hints(cls)
    rows = []
    for f in dataclasses.fields(cls):
        choices, unit, meaning = docs.get(f.name, ((), "", ""))
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        default = None if required else (f.default if f.default_factory is dataclasses.MISSING
                                         else f.default_factory())
        rows.append(ScenarioKey(table, f.name,
                                _type_text(hints[f.name], choices), default, unit, meaning,
                                required))
    return rows


def scenario_keys() -> tuple[ScenarioKey, ...]:
    """Every key a scenario file may hold, table by table (module
    docstring), in the order of the definitions.

    >>> k = {(r.table, r.key): r for r in scenario_keys()}
    >>> k["dem", "mu"].default, k["dem", "radius"].unit, k["model", "R"].required
    (0.5, 'm', True)
    >>> k["material", "radius"].meaning
    "Particle radius (> 0); the model's R, the DEM's radius"
    """
    model = _field_rows("model", continuum.ModelParams)
    dem_rows = _field_rows("dem", dem.BiaxialConfig)
    by_field = {("model", r.key): r for r in model}
    by_field.update({("dem", f.name): r for f, r in zip(dataclasses.fields(dem.BiaxialConfig),
                                                        dem_rows)})
    material = []
    for key, (field, dem_field) in MATERIAL_NAMES.items():
        src = by_field["model", field] if field else by_field["dem", dem_field]
        sides = ([f"the model's {field}"] if field else []) + [f"the DEM's {dem_field}"]
        material.append(ScenarioKey("material", key, "number", None, src.unit,
                                    f"{src.meaning}; {', '.join(sides)}"))
    compare = [ScenarioKey("compare", k, "number", DEFAULT_TOLERANCES[k], TOLERANCE_DOCS[k][0],
                           f"Score tolerance {TOLERANCE_DOCS[k][1]}") for k in DEFAULT_TOLERANCES]
    compare += [ScenarioKey("compare", k, t, d, "", m) for k, (t, d, m) in COMPARE_OPTIONS.items()]
    return tuple(material + model + _field_rows("biaxial", continuum.BiaxialSettings)
                 + dem_rows + compare)


def _value_text(v) -> str | None:
    """A value as TOML (tuples as lists)."""
    return _toml_value(list(v) if isinstance(v, tuple) else v)


def _default_text(r: ScenarioKey) -> str:
    """The default column: a TOML value, or what leaving the key out means."""
    if r.required:
        return "required"
    if r.default is None:
        return "not shared" if r.table == "material" else "unset"
    return f"`{_value_text(r.default)}`"


def scenario_keys_markdown() -> str:
    """The text of docs/scenario-keys.md (written by scripts/scenario_keys.py)."""
    intro = ("Every key of a scenario file (`scenarios/*.toml`), generated from the definitions "
             "by `python scripts/scenario_keys.py` (`compare.workbench._scenario_keys`; "
             "`tests/test_scenario_keys.py` fails when this page is stale). `mpdem init` writes "
             "the same keys as a commented template. Units are SI (2D: forces in N on a slab "
             "of unit thickness, stress in N/m); a blank unit is a dimensionless number. "
             "Default \"required\": the model needs the key, in `[model]` or, when both "
             "sides share it, in `[material]` (`mpdem init` writes the paper's section-4 "
             "values, `continuum.paper_params()`); \"unset\": the key has no value unless "
             "written (its meaning says what that does); \"not shared\": a `[material]` key "
             "left out leaves each side its own value (its table's, or its default).")
    out = ["# Scenario keys", "", *textwrap.wrap(intro, width=78, break_on_hyphens=False,
                                                 break_long_words=False), ""]
    rows = scenario_keys()
    for table in SCENARIO_TABLES:
        note = _TABLE_NOTES[table][0].upper() + _TABLE_NOTES[table][1:] + "."
        out += [f"## [{table}]", "", *textwrap.wrap(note, width=78, break_on_hyphens=False),
                "", "| " + " | ".join(KEY_COLUMNS[1:]) + " |",
                "|" + "---|" * (len(KEY_COLUMNS) - 1)]
        for r in rows:
            if r.table == table:
                cells = (f"`{r.key}`", r.type, _default_text(r), r.unit, r.meaning)
                out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        out.append("")
    return "\n".join(out)


def default_tables() -> dict:
    """The tables of the defaults scenario: [material] the values the two
    sides' defaults share (:func:`continuum.paper_params`, the DEM's
    :class:`dem.BiaxialConfig`), [model] the rest of ``paper_params()``, and
    every other key with a default (an unset one left out).

    >>> default_tables()["material"]["radius"], default_tables()["model"]["nu0"]
    (0.005, 0.2)
    """
    paper, cfg = continuum.paper_params(), dem.BiaxialConfig()
    tables: dict = {t: {} for t in SCENARIO_TABLES}
    shared = {}
    for key, (field, dem_field) in MATERIAL_NAMES.items():
        if field is None or getattr(paper, field) == getattr(cfg, dem_field):
            shared[key] = getattr(cfg, dem_field)
    tables["material"] = shared
    set_by: dict[str, set] = {"model": {f for k, (f, _) in MATERIAL_NAMES.items() if k in shared},
              "dem": {dem_f for k, (_, dem_f) in MATERIAL_NAMES.items() if k in shared}}
    values = {"model": dataclasses.asdict(paper), "biaxial": dataclasses.asdict(
        continuum.BiaxialSettings()), "dem": cfg.to_dict()}
    for table, vals in values.items():
        tables[table] = {k: list(v) if isinstance(v, tuple) else v for k, v in vals.items()
                         if v is not None and k not in set_by.get(table, ())}
    tables["compare"] = {**DEFAULT_TOLERANCES, **{k: d for k, (_, d, _) in COMPARE_OPTIONS.items()}}
    return tables


def _set_by_material(tables: dict) -> dict:
    """{(side table, key): material key} of the side keys ``tables``'
    [material] sets."""
    mat = tables.get("material", {})
    out = {}
    for key, (field, dem_field) in MATERIAL_NAMES.items():
        if key in mat:
            if field:
                out["model", field] = key
            out["dem", dem_field] = key
    return out


def _leading_comments(source: Scenario) -> list[str]:
    """The comment lines at the top of ``source``'s file (its description
    first), or its description alone."""
    text = source.path.read_text().splitlines() if source.path is not None else []
    head = list(itertools.takewhile(lambda line: line.startswith("#"), text))
    return head or [f"# {source.description or source.name}"]


def scenario_template(source: Scenario | None = None, name: str = "scenario") -> str:
    """A commented TOML scenario: every key of :func:`scenario_keys` on a
    line of its own with a comment (unit; meaning).

    The keys of ``source`` (a loaded :class:`Scenario`; None: the tables of
    :func:`default_tables`) are written as they are; every other key is a
    commented line showing its default, or the value ``[material]`` sets for
    it; a table ``source`` does not have is commented whole.  The text
    therefore loads as ``source`` (the same tables), or as the defaults.
    The first lines are ``source``'s leading comments (its description
    first), or for the defaults ``"# <name>: ..."``.
    """
    tables = default_tables() if source is None else source.tables
    if source is None:
        origin = ("the defaults (continuum.paper_params(), dem.BiaxialConfig(), "
                  "compare.DEFAULT_TOLERANCES)")
        lines = [f"# {name}: a paired scenario, every key at its default", "#"]
    else:
        origin = f"the values of the scenario {source.name}"
        lines = _leading_comments(source) + ["#"]
    lines += textwrap.wrap(
        f"Written by `mpdem init` from {origin}. Every key of the five tables is on a line of "
        "its own, with its unit and meaning; a commented line is a key this scenario does not "
        "write, at its default. Units SI, angles in rad unless the key ends in _deg. "
        "Reference: docs/scenario-keys.md of micropolar-dem.", width=76,
        initial_indent="# ", subsequent_indent="# ", break_on_hyphens=False) + [""]
    set_by = _set_by_material(tables)
    rows = scenario_keys()
    for table in SCENARIO_TABLES:
        have = table in tables
        given = tables.get(table, {})
        lines += [f"{'' if have else '# '}[{table}]", f"# {_TABLE_NOTES[table]}"]
        entries = []
        for r in rows:
            if r.table != table:
                continue
            note = f"{r.unit}; {r.meaning}" if r.unit else r.meaning
            if r.key in given:
                entries.append(("" if have else "# ", f"{r.key} = {_value_text(given[r.key])}",
                                note))
                continue
            if (table, r.key) in set_by:
                mat = set_by[table, r.key]
                value = _value_text(tables["material"][mat])
                note = f"{note}; set by [material] {mat}"
            elif table == "material":
                value = "(not shared)"
            elif r.default is None:
                value = "(required)" if r.required else "(unset)"
            else:
                value = _value_text(r.default)
            entries.append(("# ", f"{r.key} = {value}", note))
        width = max((len(p + e) for p, e, _ in entries), default=0)
        lines += [f"{(p + e).ljust(width)}  # {n}" for p, e, n in entries]
        lines.append("")
    return "\n".join(lines)
