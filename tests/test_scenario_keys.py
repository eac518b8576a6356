"""The scenario-key reference and ``mpdem init``: docs/scenario-keys.md is
what :func:`compare.workbench.scenario_keys_markdown` writes now; its keys
are exactly those the scenario loader accepts (found by trying every name
in every table); the template of ``mpdem init`` loads as the defaults, or as
the ``--from`` scenario; an existing file is not replaced without
``--overwrite``."""

from __future__ import annotations

import copy
import dataclasses
import tomllib
from pathlib import Path

import pytest

import compare
import continuum
import dem
from compare.workbench import scenario_keys, scenario_keys_markdown, scenario_template
from compare.workbench._cli import main as mpdem
from compare.workbench._scenario import MATERIAL_NAMES, SCENARIO_TABLES
from compare.workbench._scenario_keys import default_tables, field_docs

REPO = Path(__file__).resolve().parents[1]
ROWS = scenario_keys()
#: a value each key without a default accepts (for trying it)
UNSET_EXAMPLES = {("biaxial", "band_angle_deg"): 65.0, ("dem", "rolling_stiffness"): 100.0,
                  ("dem", "membrane_update_every"): 20}


def test_the_reference_in_docs_is_the_generated_one():
    text = (REPO / "docs" / "scenario-keys.md").read_text(encoding="utf-8")
    assert text == scenario_keys_markdown(), "stale: run python scripts/scenario_keys.py"


def test_every_key_has_a_meaning_and_the_rows_are_unique():
    assert all(r.meaning for r in ROWS), [r.key for r in ROWS if not r.meaning]
    keys = [(r.table, r.key) for r in ROWS]
    assert len(keys) == len(set(keys))
    by = {(r.table, r.key): r for r in ROWS}
    # units and defaults as the definitions state them (SI; the DEM's older names not listed)
    assert (by["material", "radius"].unit, by["model", "f_initial"].unit,
            by["dem", "confining_pressure"].unit, by["biaxial", "angle_step_deg"].unit,
            by["compare", "theta_c"].unit) == ("m", "N", "N/m", "deg", "rad")
    assert by["dem", "mu"].default == 0.5 and ("dem", "friction") not in by
    assert by["compare", "theta_c"].default == pytest.approx(0.0872664626, abs=1e-10)  # 5°
    assert by["model", "R"].required and not by["model", "alpha_n"].required
    assert by["dem", "contact_law"].type == "string: rigid, spring"
    assert by["dem", "rolling_stiffness"].type == "number or unset"


def test_field_docs_reads_a_numpy_attributes_section():
    @dataclasses.dataclass
    class Planted:
        """Planted.

        Attributes
        ----------
        length : float, m
            The length, > 0.  A second sentence not in the meaning.
        mode : {"a", "b"}
            Which mode. ``a`` is the first.
        n : int
            Count of :func:`things`, 1 ... 5 (e.g. 3).

        Examples
        --------
        x : not an entry
        """

        length: float = 1.0
        mode: str = "a"
        n: int = 3

    assert field_docs(Planted) == {"length": ((), "m", "The length, > 0"),
                                   "mode": (("a", "b"), "", "Which mode"),
                                   "n": ((), "", "Count of things, 1 ... 5 (e.g. 3)")}


def _loads(tables: dict) -> bool:
    try:
        compare.scenario_from_dict(tables, name="probe")
    except ValueError:
        return False
    return True


def test_the_reference_lists_exactly_the_keys_the_loader_accepts():
    base = default_tables()
    assert _loads(base)
    value = {(r.table, r.key): (UNSET_EXAMPLES.get((r.table, r.key), r.default)
                                if not r.required else base["model"].get(r.key))
             for r in ROWS}
    for key, (field, _) in MATERIAL_NAMES.items():
        value["material", key] = base["material"][key]
        if field:
            value["model", field] = base["material"][key]
    # a material key's side names: written there, the [material] value must go
    side_of = {("model", f): k for k, (f, _) in MATERIAL_NAMES.items() if f}
    side_of.update({("dem", dem_field): k for k, (_, dem_field) in MATERIAL_NAMES.items()})
    names = ({k for _, k in value} | set(MATERIAL_NAMES)
             | {f.name for c in (continuum.ModelParams, continuum.BiaxialSettings,
                                 dem.BiaxialConfig) for f in dataclasses.fields(c)}
             | {"no_such_key"})   # (the DEM's older names, read as the new: test_cli_errors)
    accepted = set()
    for table in SCENARIO_TABLES:
        for name in sorted(names):
            v = value.get((table, name), next((v for (t, k), v in value.items() if k == name), 1.0))
            tables = copy.deepcopy(base)
            if (table, name) in side_of:  # the value moves to each side's table
                key = side_of[table, name]
                shared, field = tables["material"].pop(key), MATERIAL_NAMES[key][0]
                if field:
                    tables["model"][field] = shared
            tables[table][name] = v
            if _loads(tables):
                accepted.add((table, name))
    assert accepted == set(value)


def _same_configuration(a: compare.Scenario, b: compare.Scenario) -> None:
    def settings(s):  # a TOML list reads as a list where the field's default is a tuple
        return continuum.BiaxialSettings(**{k: tuple(v) if isinstance(v, list) else v
                                            for k, v in s.biaxial.items()})
    assert a.params == b.params and a.dem == b.dem and settings(a) == settings(b)
    assert ({**compare.DEFAULT_TOLERANCES, **a.tolerances}
            == {**compare.DEFAULT_TOLERANCES, **b.tolerances})
    assert (a.calibrate, a.moduli) == (b.calibrate, b.moduli)


def test_init_writes_the_defaults(tmp_path, capsys):
    out = tmp_path / "mine.toml"
    assert mpdem(["init", "mine", "--out", str(out)]) == 0
    assert str(out) in capsys.readouterr().out
    s = compare.load_scenario(out)
    assert s.name == "mine" and s.description.startswith("mine:")
    assert s.params == continuum.paper_params()
    assert s.dem == dem.BiaxialConfig()
    assert continuum.BiaxialSettings(**dict(s.biaxial, profile_shears=tuple(
        s.biaxial["profile_shears"]))) == continuum.BiaxialSettings()
    assert s.tolerances == compare.DEFAULT_TOLERANCES and (s.calibrate, s.moduli) == ((), False)


def test_init_names_the_file_after_the_scenario(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert mpdem(["init", "--from", "quick"]) == 0
    assert compare.load_scenario(tmp_path / "quick.toml").tables == \
        compare.load_scenario("quick").tables


@pytest.mark.parametrize("name", [p.stem for p in compare.shipped_scenarios()])
def test_init_from_a_shipped_scenario_loads_as_it(tmp_path, name):
    out = tmp_path / "copy.toml"
    assert mpdem(["init", "--from", name, "--out", str(out)]) == 0
    got, shipped = compare.load_scenario(out), compare.load_scenario(name)
    assert got.tables == shipped.tables and got.description == shipped.description
    _same_configuration(got, shipped)


def test_every_key_is_on_a_line_of_the_template_with_its_meaning():
    text = scenario_template()
    table = None
    seen = set()
    for line in text.splitlines():
        body = line.removeprefix("# ")
        if body.startswith("[") and body.endswith("]"):
            table = body[1:-1]
        elif " = " in body and "  # " in body:
            key = body.split(" = ", 1)[0]
            seen.add((table, key))
            row = next(r for r in ROWS if (r.table, r.key) == (table, key))
            comment = f"  # {row.unit}; {row.meaning}" if row.unit else f"  # {row.meaning}"
            assert comment in body, line
    assert seen == {(r.table, r.key) for r in ROWS}
    tomllib.loads(text)  # valid TOML


def test_init_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "s.toml"
    out.write_text("# mine\n")
    assert mpdem(["init", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"mpdem init: {out} exists; add --overwrite to replace it"]
    assert out.read_text() == "# mine\n"
    assert mpdem(["init", "--out", str(out), "--overwrite"]) == 0
    assert compare.load_scenario(out).params == continuum.paper_params()


@pytest.mark.parametrize("args, message", [
    (["--from", "nope"], "scenario 'nope' is neither a file nor a shipped scenario"),
    (["--out", "{tmp}/no/s.toml"], "--out {tmp}/no/s.toml: directory {tmp}/no does not exist"),
    (["--out", "{tmp}"], "--out {tmp}: is a directory"),
])
def test_init_bad_input_is_one_line(tmp_path, capsys, args, message):
    args = [a.format(tmp=tmp_path) for a in args]
    assert mpdem(["init", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"mpdem init: {message.format(tmp=tmp_path)}")
