"""The workbench: paired scenario files (:func:`load_scenario`), runs of
them into a run directory (:func:`run_scenario`, :func:`compare_dir`), grids
of variants in processes or on a Dask cluster (:func:`sweep`), seed
ensembles with confidence intervals (:func:`ensemble` → :class:`Ensemble`) and the
``mpdem`` command line (:mod:`compare.workbench._cli`); every scenario key
with its type, default, unit and meaning (:func:`scenario_keys`,
docs/scenario-keys.md) and the commented template of ``mpdem init``
(:func:`scenario_template`); a DEM run's
snapshots as VTK, LAMMPS-dump or CSV files (:func:`export_run`, ``mpdem
export``).  Imports the other layers of compare, never the other way
round."""

from ._ensemble import Ensemble, ensemble
from ._export import export_run
from ._runs import SWEEP_COLUMNS, compare_dir, run_scenario, sweep
from ._scenario import Scenario, dump_scenario, load_scenario, scenario_from_dict, shipped_scenarios
from ._scenario_keys import ScenarioKey, scenario_keys, scenario_keys_markdown, scenario_template

__all__ = ["SWEEP_COLUMNS", "compare_dir", "run_scenario", "sweep", "Scenario", "dump_scenario",
           "load_scenario", "scenario_from_dict", "shipped_scenarios", "export_run", "ScenarioKey",
           "scenario_keys", "scenario_keys_markdown", "scenario_template", "Ensemble", "ensemble"]
