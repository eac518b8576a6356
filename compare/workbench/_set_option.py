"""The values of ``--set TABLE.KEY=VALUES`` (``mpdem sweep``, ``mpdem ensemble``).

VALUES is one TOML value first (so an array, ``["png", "svg"]``, is one
value: a list-valued key's); else a list ``V1,V2,...`` of TOML values read
as a TOML array's items (``["png"],["png", "svg"]``); else split at its
commas, each part a TOML value or a bare word (a string).  A sweep takes the
list (:func:`set_grid`), an ensemble one value per key (:func:`set_values`).
"""

from __future__ import annotations

import tomllib

__all__ = ["set_grid", "set_values"]


def _value(text: str):
    """A --set value: a TOML value, or else the bare word as a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _values(text: str) -> list:
    """The values of ``--set TABLE.KEY=TEXT`` (module text)."""
    for text_of, many in (("v = {}", False), ("v = [{}]", True)):
        try:
            v = tomllib.loads(text_of.format(text))["v"]
        except tomllib.TOMLDecodeError:
            continue
        return v if many else [v]
    return [_value(v.strip()) for v in text.split(",")]


def set_grid(settings: list[str]) -> dict:
    """{TABLE.KEY: [values]} of the ``--set TABLE.KEY=V1,V2,...`` (:func:`_values`)."""
    grid = {}
    for s in settings:
        key, eq, values = s.partition("=")
        if not eq or not values.strip():
            raise ValueError(f"--set {s!r}: expected TABLE.KEY=V1,V2,... (each V a TOML value "
                             "or a bare word)")
        if key.strip() in grid:
            raise ValueError(f"--set {s!r}: {key.strip()} is set twice; give its values in "
                             "one --set")
        grid[key.strip()] = _values(values.strip())
    return grid


def set_values(settings: list[str]) -> dict:
    """{TABLE.KEY: value} of ``--set TABLE.KEY=V`` (:func:`_values`; one value
    each, which may be a TOML array)."""
    out = {}
    for s, (key, values) in zip(settings, set_grid(settings).items()):
        if len(values) != 1:
            raise ValueError(f"--set {s.strip()}: one value per key in an ensemble (a grid of "
                             "values is mpdem sweep)")
        out[key] = values[0]
    return out
