"""Sources: the one front door of compare to the DEM's and the model's
outputs (the bottom layer; imports continuum and dem, and of compare only its
angle vocabulary).  A DEM snapshot region or the model at a state becomes a
:class:`Sample`; a DEM run or a model result a loading path
(:data:`LOADING_PATH_COLUMNS`); a run directory on disk a :class:`dem.Run`
(:func:`open_run`; read once per comparison through :class:`CachedRun`) and a ``--snapshots`` text its snapshot indices
(:func:`parse_snapshots`)."""

from ._region import DEFAULT_EXCLUDE, ids_to_index, region_mask
from ._run_dir import open_run, parse_snapshots
from ._snapshot_cache import CachedRun, cached_run
from ._samples import (CONTACT_MODES, LOADING_PATH_COLUMNS, MODEL_GRID, ContactSides, Sample,
                       contact_sides, density_sample, dem_history, dem_sample, model_history, model_sample,
                       model_stage_sample, q_over_p)

__all__ = ["DEFAULT_EXCLUDE", "ids_to_index", "region_mask", "CONTACT_MODES", "LOADING_PATH_COLUMNS",
           "MODEL_GRID", "ContactSides", "contact_sides", "Sample", "density_sample", "dem_history", "dem_sample",
           "model_history", "model_sample", "model_stage_sample", "q_over_p",
           "open_run", "parse_snapshots", "CachedRun", "cached_run"]
