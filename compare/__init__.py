"""Measures, pairing, scores and report: the model against the DEM.

Layers (a module imports only from the layers above it in this list):

* :mod:`compare.sources` — the one front door to the outputs of dem and
  continuum: a DEM snapshot region (:func:`dem_sample`) or the model at a
  state (:func:`model_sample`, :func:`model_stage_sample`) becomes a
  :class:`Sample` (contact directions θ from x1, weights, f^n, f^t, mode,
  particles, independent contacts); a DEM run or a model result a loading
  path (:func:`dem_history`, :func:`model_history`, :data:`HISTORY_COLUMNS`);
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

from ._angles import wrap_axial
from .measures import (BAND_STRIP_WIDTH, FWHM_PER_SIGMA, LOCALISATION_ONSET, PERSIST_ANGLE,
                       PERSIST_SHIFT, PLATEN_EXCLUSION, STRIP_WIDTH, BandAnalysis, BandScan,
                       DirectionDensity, Fabric, ForceAnisotropy, LocalStrain, NEIGHBOUR_RADIUS,
                       PowerCells, ShearBand, SnapshotStress, StrainWindow, VoidFraction,
                       analyse_band, love_weber,
                       away_from_platens, band_scan, direction_density, displacement_width,
                       fabric, force_anisotropy, local_strain, localisation_onset,
                       mode_fractions, power_tessellation, q_over_p_from_anisotropy,
                       relative_rotation, shear_strain, shuffled_contrast, snapshot_strain,
                       strip_profile, void_fraction, homogeneous_strain, region_strain,
                       KINEMATICS_COLUMNS, ContactKinematics, contact_kinematics, SHUFFLES,
                       shuffled_scan, band_profiles, cosserat_comparison, cosserat_modulus,
                       model_band_profiles, plot_band_profiles, cosserat_summary_line)
from .pairing import (ALONE_STEPS, ATTRIBUTION_COLUMNS, ATTRIBUTION_MEASURES, ATTRIBUTION_STEPS,
                      SHARE_FLOOR, Attribution, attribute, CALIBRATION_COLUMNS, CALIBRATION_KEYS, Calibration, calibrate_model,
                      COMPARISON_FORMAT, DEFAULT_TOLERANCES, PATH_CURVES, PATH_MEASURES,
                      PATH_SCORE_COLUMNS, FORCES_UNPAIRED, SCORE_COLUMNS, STAGE_COLUMNS, STRAIN_FACTOR,
                      Comparison, band_particles, compare_runs, model_band_shear, path_measures,
                      path_table, dem_path_table, model_path_curves, score_path, score_stages, stage_row,
                      stage_snapshots,
                      ModuliComparison, compare_moduli, model_moduli, ENSEMBLE_BAND_COLUMNS,
                      ENSEMBLE_SCORE_COLUMNS, ENSEMBLE_STATS, VERDICTS, ci95_half_width,
                      ensemble_band, ensemble_path, ensemble_scores, seed_statistics,
                      seed_verdict)
from .report import ANIMATE_FIELDS, REPORT_FIGURES, animate, format_scores, write_report
from .sources import (DEFAULT_EXCLUDE, HISTORY_COLUMNS, Sample, density_sample, dem_history,
                      dem_sample, model_history, model_sample, model_stage_sample, q_over_p,
                      region_mask)
from .workbench import (SWEEP_COLUMNS, Ensemble, Scenario, compare_dir, dump_scenario, ensemble,
                        load_scenario, run_scenario, scenario_from_dict, shipped_scenarios,
                        sweep)

__citation__ = _continuum.__citation__

__all__ = [
    "Sample", "dem_sample", "model_sample", "model_stage_sample", "density_sample",
    "HISTORY_COLUMNS", "dem_history", "model_history", "q_over_p",
    "region_mask", "DEFAULT_EXCLUDE",
    "Fabric", "fabric", "DirectionDensity", "direction_density", "mode_fractions",
    "ForceAnisotropy", "force_anisotropy", "q_over_p_from_anisotropy",
    "PowerCells", "power_tessellation", "VoidFraction", "void_fraction",
    "SnapshotStress", "love_weber",
    "STAGE_COLUMNS", "stage_row",
    "DEFAULT_TOLERANCES", "SCORE_COLUMNS", "score_stages", "wrap_axial",
    "NEIGHBOUR_RADIUS", "LocalStrain", "local_strain", "shear_strain", "relative_rotation",
    "snapshot_strain", "homogeneous_strain", "region_strain",
    "KINEMATICS_COLUMNS", "ContactKinematics", "contact_kinematics",
    "PATH_MEASURES", "PATH_CURVES", "PATH_SCORE_COLUMNS", "FORCES_UNPAIRED", "path_measures", "path_table",
    "dem_path_table", "model_path_curves", "score_path", "COMPARISON_FORMAT", "STRAIN_FACTOR",
    "LOCALISATION_ONSET", "PERSIST_ANGLE", "PERSIST_SHIFT", "STRIP_WIDTH", "BAND_STRIP_WIDTH",
    "PLATEN_EXCLUSION", "FWHM_PER_SIGMA", "BandScan", "StrainWindow", "ShearBand",
    "BandAnalysis", "strip_profile", "band_scan", "shuffled_contrast", "displacement_width",
    "SHUFFLES", "shuffled_scan",
    "away_from_platens", "localisation_onset", "analyse_band",
    "band_particles", "model_band_shear", "stage_snapshots",
    "Comparison", "compare_runs", "Scenario", "load_scenario", "shipped_scenarios",
    "scenario_from_dict", "dump_scenario", "run_scenario", "compare_dir", "sweep",
    "SWEEP_COLUMNS",
    "write_report", "format_scores", "REPORT_FIGURES", "animate", "ANIMATE_FIELDS",
    "band_profiles", "cosserat_comparison", "cosserat_modulus", "model_band_profiles",
    "plot_band_profiles", "cosserat_summary_line",
    "ModuliComparison", "compare_moduli", "model_moduli",
    "CALIBRATION_KEYS", "CALIBRATION_COLUMNS", "Calibration", "calibrate_model",
    "ATTRIBUTION_STEPS", "ALONE_STEPS", "ATTRIBUTION_MEASURES", "ATTRIBUTION_COLUMNS",
    "SHARE_FLOOR", "Attribution", "attribute",
    "Ensemble", "ensemble", "ENSEMBLE_STATS", "ENSEMBLE_SCORE_COLUMNS", "ENSEMBLE_BAND_COLUMNS",
    "VERDICTS", "ci95_half_width", "seed_statistics", "ensemble_path", "ensemble_scores",
    "seed_verdict", "ensemble_band",
]
