"""Model scenario files: the ``[model]`` and ``[biaxial]`` tables of a TOML file.

``[model]`` holds the ModelParams fields (SI; angles in rad). ``[biaxial]``
holds the keyword options of :func:`continuum.biaxial` (BiaxialSettings
fields; ``band_angle_deg`` and ``max_band_shear`` included). The paired
scenario format of the workbench (``[model]`` + ``[dem]``) extends this.
"""

from __future__ import annotations

import tomllib
from dataclasses import fields
from pathlib import Path

from ._biaxial import BiaxialResult, BiaxialSettings, biaxial
from ._params import ModelParams

__all__ = ["load_model_scenario", "model_scenario_from_dict", "read_scenario_tables",
           "biaxial_from_scenario"]


def load_model_scenario(path) -> tuple[ModelParams, dict]:
    """Read a scenario file; return (ModelParams, biaxial options).

    Raises FileNotFoundError if the file is missing and ValueError naming the
    file and the offending table or key otherwise (TOML syntax, a missing
    ``[model]`` table, unknown keys, out-of-range values).
    """
    return model_scenario_from_dict(read_scenario_tables(path), where=str(path))


def read_scenario_tables(path) -> dict:
    """The parsed TOML tables of a scenario file; FileNotFoundError if it is
    missing, ValueError naming the file for bad TOML."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"scenario file {path} does not exist")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path}: not valid TOML: {err}") from None


def model_scenario_from_dict(cfg: dict, where: str = "scenario") -> tuple[ModelParams, dict]:
    """:func:`load_model_scenario` of the parsed tables ``cfg``; errors start
    with ``where`` (the file name)."""
    if "model" not in cfg or not isinstance(cfg["model"], dict):
        raise ValueError(f"{where}: no [model] table")
    model, opts = cfg["model"], cfg.get("biaxial", {})
    for table, given, allowed in (("model", model, {f.name for f in fields(ModelParams)}),
                                  ("biaxial", opts, {f.name for f in fields(BiaxialSettings)})):
        unknown = sorted(set(given) - allowed)
        if unknown:
            raise ValueError(f"{where}: unknown key(s) {unknown} in [{table}]; "
                             f"allowed: {sorted(allowed)}")
    missing = sorted({f.name for f in fields(ModelParams)} - set(model))
    if missing:
        raise ValueError(f"{where}: [model] lacks {missing}")
    try:
        params = ModelParams(**model)
        BiaxialSettings(**opts)
    except (ValueError, TypeError) as err:
        raise ValueError(f"{where}: {err}") from None
    return params, dict(opts)


def biaxial_from_scenario(params: ModelParams, options: dict) -> BiaxialResult:
    """:func:`continuum.biaxial` with the ``[biaxial]`` options of a scenario
    (as returned by :func:`load_model_scenario`)."""
    opts = dict(options)
    band_angle = opts.pop("band_angle_deg", None)
    max_shear = opts.pop("max_band_shear", 0.8)
    return biaxial(params, band_angle=band_angle, max_band_shear=max_shear, **opts)
