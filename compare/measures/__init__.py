"""Measures: fabric, forces, voids, the stress at a snapshot's instant,
local strain, shear band, contact kinematics, the one coarse-graining in band
coordinates (:func:`band_strips`) and the profiles across the band (import sources only).  Every contact measure takes a
:class:`compare.Sample`."""

from ._band import (BAND_STRIP_WIDTH, LOCALISATION_ONSET, PERSIST_ANGLE,
                    PERSIST_SHIFT, PLATEN_EXCLUSION, STRIP_WIDTH, BandAnalysis, BandScan,
                    ShearBand, StrainWindow, analyse_band, away_from_platens, band_scan,
                    localisation_onset, shuffled_contrast, strip_profile,
                    SHUFFLES, shuffled_scan)
from ._band_width import FWHM_PER_SIGMA, displacement_width
from ._cosserat import (CURVATURE_HALF_WINDOW, PROFILE_COLUMNS, PROFILE_HALF_WIDTH,
                        affine_rolling_modulus, band_profiles, cosserat_modulus, curvature_fit,
                        replay_rolling_moments, rolling_moments)
from ._cosserat_model import (RollingLaw, dem_rolling_law, model_band_profiles, model_cosserat_modulus,
                              model_rolling_law, model_rolling_modulus, same_rolling_law)
from ._fabric import DirectionDensity, Fabric, direction_density, fabric, mode_fractions
from ._forces import ForceAnisotropy, force_anisotropy, q_over_p_from_anisotropy
from ._kinematics import KINEMATICS_COLUMNS, ContactKinematics, contact_kinematics
from ._strain import (NEIGHBOUR_RADIUS, LocalStrain, homogeneous_strain, local_strain,
                      region_strain, relative_rotation, shear_strain, snapshot_strain)
from ._stress import SnapshotStress, love_weber
from ._rotation import (ROTATION_FIELDS, ROTATION_MIN_DISKS, ROTATION_SPAN, ROTATION_STRIP,
                        RotationProfile, rotation_profile)
from ._strips import MIN_PER_SEGMENT, SEGMENT_LENGTH, Strips, band_strips, segment_se, strip_index
from ._voids import PowerCells, VoidFraction, power_tessellation, void_fraction

__all__ = ["BAND_STRIP_WIDTH", "FWHM_PER_SIGMA", "LOCALISATION_ONSET", "PERSIST_ANGLE",
           "PERSIST_SHIFT", "PLATEN_EXCLUSION", "STRIP_WIDTH", "BandAnalysis", "BandScan",
           "ShearBand", "StrainWindow", "analyse_band", "away_from_platens", "band_scan",
           "displacement_width", "localisation_onset", "shuffled_contrast", "strip_profile",
           "SHUFFLES", "shuffled_scan",
           "DirectionDensity", "Fabric", "direction_density", "fabric", "mode_fractions",
           "ForceAnisotropy", "force_anisotropy", "q_over_p_from_anisotropy",
           "NEIGHBOUR_RADIUS", "LocalStrain", "local_strain", "relative_rotation",
           "shear_strain", "snapshot_strain", "homogeneous_strain", "region_strain",
           "KINEMATICS_COLUMNS", "ContactKinematics", "contact_kinematics", "PowerCells", "VoidFraction",
           "power_tessellation", "void_fraction", "SnapshotStress", "love_weber",
           "CURVATURE_HALF_WINDOW", "PROFILE_COLUMNS", "PROFILE_HALF_WIDTH",
           "affine_rolling_modulus", "band_profiles", "cosserat_modulus", "curvature_fit",
           "replay_rolling_moments", "rolling_moments", "RollingLaw", "dem_rolling_law", "model_band_profiles",
           "model_cosserat_modulus", "model_rolling_law", "model_rolling_modulus",
           "same_rolling_law",
           "ROTATION_FIELDS", "ROTATION_MIN_DISKS", "ROTATION_SPAN", "ROTATION_STRIP",
           "RotationProfile", "rotation_profile", "MIN_PER_SEGMENT", "SEGMENT_LENGTH", "Strips",
           "band_strips", "segment_se", "strip_index"]
