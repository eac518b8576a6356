"""Pairing and scores: which DEM state stands for which model state, the
measures of both, their scores along the path and at the stages, and the
whole comparison; statistics over an ensemble of seeds (imports sources
and measures)."""

from ._attribution import (ALONE_STEPS, ATTRIBUTION_COLUMNS, ATTRIBUTION_MEASURES,
                           ATTRIBUTION_STEPS, SHARE_FLOOR, Attribution, attribute)
from ._calibrate import CALIBRATION_COLUMNS, CALIBRATION_KEYS, Calibration, calibrate_model
from ._comparison import COMPARISON_FORMAT, COMPARISON_SUMMARY_KEYS, STRAIN_FACTOR, Comparison, compare_runs
from ._ensemble_tables import (ENSEMBLE_BAND_COLUMNS, ENSEMBLE_SCORE_COLUMNS, ENSEMBLE_STATS,
                              VERDICTS, ci95_half_width, ensemble_band, ensemble_path,
                              ensemble_scores, seed_statistics, seed_verdict)
from ._coordination_check import coordination_check
from ._cosserat import cosserat_comparison, couple_stress_line, like_for_like_label, cosserat_summary_line
from ._cosserat_types import (CosseratComparison, CosseratSummary, CoupleStressComparison,
                              DemCosseratSide, DemRollingModulus, ModelCosseratSide,
                              ModelRollingModulus)
from ._kinematic_tests import KinematicTest, KinematicTests, kinematic_tests, no_contact_sectors
from ._reference import REFERENCE_COLUMNS, ReferenceModel, reference_comparison
from ._moduli import ModuliComparison, compare_moduli, model_moduli
from ._pairing import Pairing, band_particles, model_band_shear, stage_snapshots
from ._path import (EMPTY_BINS, FORCES_UNPAIRED, PATH_CURVES, PATH_MEASURES, PATH_SCORE_COLUMNS, path_measures,
                    path_table, dem_path_table, model_path_curves, score_path)
from ._scores import DEFAULT_TOLERANCES, SCORE_COLUMNS, score_stages
from ._stages import DENSITY_COLUMNS, DIRECTION_BINS, DIRECTION_COLUMNS, STAGE_COLUMNS, stage_directions, stage_row

__all__ = ["ATTRIBUTION_STEPS", "ALONE_STEPS", "ATTRIBUTION_MEASURES", "ATTRIBUTION_COLUMNS",
           "SHARE_FLOOR", "Attribution", "attribute", "CALIBRATION_COLUMNS", "CALIBRATION_KEYS", "Calibration", "calibrate_model",
           "COMPARISON_FORMAT", "COMPARISON_SUMMARY_KEYS", "STRAIN_FACTOR", "Comparison", "compare_runs", "Pairing", "band_particles",
           "model_band_shear", "stage_snapshots", "EMPTY_BINS", "PATH_CURVES", "PATH_MEASURES",
           "PATH_SCORE_COLUMNS", "FORCES_UNPAIRED", "path_measures", "path_table", "dem_path_table",
           "model_path_curves", "score_path",
           "DEFAULT_TOLERANCES", "SCORE_COLUMNS", "score_stages", "STAGE_COLUMNS", "stage_row",
           "ModuliComparison", "compare_moduli", "model_moduli",
           "ENSEMBLE_STATS", "ENSEMBLE_SCORE_COLUMNS", "ENSEMBLE_BAND_COLUMNS", "VERDICTS",
           "ci95_half_width", "seed_statistics", "ensemble_path", "ensemble_scores",
           "seed_verdict", "ensemble_band", "KinematicTest", "KinematicTests", "kinematic_tests",
           "no_contact_sectors", "coordination_check", "REFERENCE_COLUMNS", "ReferenceModel",
           "reference_comparison", "cosserat_comparison", "couple_stress_line", "like_for_like_label",
           "cosserat_summary_line", "CosseratComparison", "CosseratSummary",
           "CoupleStressComparison", "DemCosseratSide", "DemRollingModulus", "ModelCosseratSide",
           "ModelRollingModulus", "DENSITY_COLUMNS", "DIRECTION_BINS", "DIRECTION_COLUMNS", "stage_directions"]
