"""Measures, pairing, scores and report: the model against the DEM.

Layers (a module imports only from the layers above it in this list):

* :mod:`compare.sources` — the one front door to the outputs of dem and
  continuum: a DEM snapshot region (:func:`dem_sample`) or the model at a
  state (:func:`model_sample`, :func:`model_stage_sample`) becomes a
  :class:`Sample` (contact directions θ from x1, weights, f^n, f^t, mode,
  particles, independent contacts); a DEM run or a model result a loading
  path (:func:`dem_history`, :func:`model_history`, :data:`LOADING_PATH_COLUMNS`);
  :func:`q_over_p`; :func:`region_mask`.
* :mod:`compare.measures` — every contact measure takes a sample: fabric
  (:func:`fabric`, :func:`direction_density`, :func:`mode_fractions`),
  forces (:func:`force_anisotropy`, :func:`q_over_p_from_anisotropy`), voids
  (:func:`void_fraction`, :func:`power_tessellation`), the Love–Weber
  stress of a region at a snapshot's instant (:func:`love_weber`); local strain
  (:func:`local_strain`, :func:`snapshot_strain`, :func:`homogeneous_strain`),
  the shear band (:func:`analyse_band`) and the contact kinematics
  (:func:`contact_kinematics`) take DEM snapshots.
* :mod:`compare.pairing` — stage rows (:func:`stage_row`), the stage
  pairing (:func:`stage_snapshots`), scores (:func:`score_stages`), the
  path comparison (:func:`path_table` = :func:`model_path_curves` on
  :func:`dem_path_table`, :func:`score_path`) and the whole
  comparison (:func:`compare_runs` → :class:`Comparison`).
  The small-strain moduli: the DEM strain probe against the model's tangent
  (:func:`model_moduli`, :func:`compare_moduli` → :class:`ModuliComparison`).
  The model's inputs calibrated from a DEM snapshot
  (:func:`calibrate_model` → :class:`Calibration`).
  The attribution ladder: which of the model's assumptions costs what share
  of the model–DEM gap along the path (:func:`attribute` → :class:`Attribution`).
* :mod:`compare.report` — the HTML page (:func:`write_report`) and the
  animation of a DEM run's snapshots (:func:`animate`).
* :mod:`compare.workbench` — scenarios (:func:`load_scenario`), runs
  (:func:`run_scenario`, :func:`compare_dir`, :func:`sweep`, in processes or
  on a Dask cluster), seed ensembles (:func:`ensemble` → :class:`Ensemble`:
  the DEM's mean, spread and 95 % confidence interval over seeds,
  :func:`ensemble_path`, :func:`ensemble_scores`, :func:`ensemble_band`) and the
  ``mpdem`` command line (:mod:`compare.workbench._cli`; also ``python -m compare``).

SI units, angles in radians counter-clockwise from x1 (``_deg`` names hold
degrees), the paper's sign (tension positive, f_n < 0 in compression).
Every DEM contact is counted from both particles, so direction densities
integrate to the coordination number Z and compare with the model's Φ.
q/p is ``q_over_p`` = (σ11 − σ22)/(−σ11 − σ22) on both sides.
"""

import continuum as _continuum

from . import measures, pairing, report, sources, workbench
from ._angles import wrap_axial
from .measures import *  # noqa: F401,F403 (the names of measures.__all__)
from .pairing import *  # noqa: F401,F403
from .report import *  # noqa: F401,F403
from .sources import *  # noqa: F401,F403
from .workbench import *  # noqa: F401,F403

__citation__ = _continuum.__citation__

#: the public names: each layer's own ``__all__`` (none defined twice), and wrap_axial
__all__ = ["wrap_axial", *sources.__all__, *measures.__all__, *pairing.__all__,
           *report.__all__, *workbench.__all__]
