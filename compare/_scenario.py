"""Paired scenario files: the model and the DEM of one biaxial test.

A scenario is a TOML file (``scenarios/*.toml``) with the tables

* ``[model]`` — :class:`continuum.ModelParams` (all fields, SI, rad);
* ``[biaxial]`` — options of :func:`continuum.biaxial` (optional);
* ``[dem]`` — fields of :class:`dem.BiaxialConfig` (optional; omitted
  fields take their defaults; without the table the scenario is model-only);
* ``[compare]`` — tolerances overriding :data:`compare.DEFAULT_TOLERANCES`
  (optional).

The first comment line is the scenario's description.  Errors name the file,
the table and the key.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import continuum
import dem

from ._scores import DEFAULT_TOLERANCES

__all__ = ["Scenario", "load_scenario", "shipped_scenarios", "SCENARIO_DIR"]

#: the scenarios shipped with the repository
SCENARIO_DIR = Path(__file__).resolve().parents[1] / "scenarios"
_TABLES = ("model", "biaxial", "dem", "compare")


@dataclass(frozen=True)
class Scenario:
    """A loaded scenario (see the module docstring)."""

    name: str
    path: Path
    description: str
    params: continuum.ModelParams
    biaxial: dict
    dem: dem.BiaxialConfig | None
    tolerances: dict


def load_scenario(path) -> Scenario:
    """Read and validate a paired scenario file.

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` naming
    the file and the offending table or key otherwise.

    >>> s = load_scenario(SCENARIO_DIR / "paper.toml")
    >>> s.name, s.params.mu, s.dem.n_particles
    ('paper', 0.1, 4000)
    """
    path = Path(path)
    params, biaxial = continuum.load_model_scenario(path)  # checks [model], [biaxial]
    cfg = tomllib.loads(path.read_text())
    unknown = sorted(set(cfg) - set(_TABLES))
    if unknown:
        raise ValueError(f"{path}: unknown table(s) {unknown}; allowed: {list(_TABLES)}")
    cfg_dem = None
    if "dem" in cfg:
        try:
            cfg_dem = dem.BiaxialConfig.from_dict(cfg["dem"])
        except (ValueError, TypeError) as err:
            raise ValueError(f"{path}: [dem]: {err}") from None
    tol = cfg.get("compare", {})
    bad = sorted(set(tol) - set(DEFAULT_TOLERANCES))
    if bad:
        raise ValueError(f"{path}: unknown key(s) {bad} in [compare]; "
                         f"allowed: {sorted(DEFAULT_TOLERANCES)}")
    for k, v in tol.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0:
            raise ValueError(f"{path}: [compare] {k} = {v!r}; expected a number > 0")
    first = path.read_text().splitlines()[0] if path.read_text() else ""
    return Scenario(name=path.stem, path=path,
                    description=first.lstrip("# ").strip() if first.startswith("#") else "",
                    params=params, biaxial=biaxial, dem=cfg_dem, tolerances=dict(tol))


def shipped_scenarios() -> list[Path]:
    """The scenario files in :data:`SCENARIO_DIR`, sorted by name."""
    return sorted(SCENARIO_DIR.glob("*.toml"))
