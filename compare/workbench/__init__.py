"""The workbench: paired scenario files (:func:`load_scenario`), runs of
them into a run directory (:func:`run_scenario`, :func:`compare_dir`), grids
of variants in processes or on a Dask cluster (:func:`sweep`), seed
ensembles with confidence intervals (:func:`ensemble` → :class:`Ensemble`) and the
``mpdem`` command line (:mod:`compare.workbench._cli`); a DEM run's
snapshots as VTK, LAMMPS-dump or CSV files (:func:`export_run`, ``mpdem
export``).  Imports the other layers of compare, never the other way
round."""

from ._ensemble import Ensemble, ensemble
from ._export import export_run
from ._runs import SWEEP_COLUMNS, compare_dir, run_scenario, sweep
from ._scenario import Scenario, dump_scenario, load_scenario, scenario_from_dict, shipped_scenarios

__all__ = ["SWEEP_COLUMNS", "compare_dir", "run_scenario", "sweep", "Scenario", "dump_scenario",
           "load_scenario", "scenario_from_dict", "shipped_scenarios", "export_run", "Ensemble",
           "ensemble"]
