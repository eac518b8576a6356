"""The micropolar constitutive model of the paper (Tordesillas et al.).

Contact laws with microslip, gross slip, rolling resistance and loss of
contact; stress and couple stress as integrals over contact directions
(quadrature) and in the closed form of the Appendix; tangent moduli; the
biaxial test of sections 3–4 (homogeneous stage, Cosserat bifurcation, band
evolution) and the paper's Figures 5–9.
Equation numbers are the paper's; see docs/ERRATA.md for its corrections.
The paper: ``continuum.__citation__``.
"""

from . import _citation

__citation__ = _citation.CITATION

from ._contact import (GS_MINUS, GS_PLUS, MODE_NAMES, MS, NC, contact_density, contact_forces,
                       contact_force_levels, contact_law, directions, initial_normal_force)
from ._params import (CLOSURES_OFF, COORDINATION_LAWS, NU_RANGE, ModelParams, a_factor,
                      coordination_number,
                      da_factor_dnu, dcoordination_number_dnu, paper_params)
from ._force_distribution import FORCE_DISTRIBUTIONS, force_levels
from ._jamming import (JAMMING_FIT, jamming_coordination, jamming_dcoordination_dnu,
                       jamming_nu_range)
from ._coordination import Coordination, coordination_law
from ._regions import Regions, regions, transition_angles
from ._stress import StressState, stress
from ._appendix import coefficients
from ._regions import mode_regions
from ._tensors import EPS
from ._tangent import Tangent, tangent
from ._band import (BandCoefficients, Characteristic, a_coefficients, a_coefficients_printed,
                    band_direction, band_normal, band_thickness, characteristic, eigenmode,
                    geometric_matrix, isotropic_cosserat_tangent, symbol_matrix)
from ._void_ratio import void_ratio, void_ratio_gradient
from ._band_state import BandState, band_state
from ._biaxial import BiaxialResult, BiaxialSettings, CoreMaterial, biaxial
from ._scenario import (MATERIAL_KEYS, MODEL_TABLES, SCENARIO_DIR, biaxial_from_scenario,
                        check_output_dir, load_model_scenario, model_scenario_from_dict,
                        read_scenario_tables, scenario_path, shipped_scenarios)
from ._figures import (MODE_COLOURS, fig5_thickness, fig6_contact_modes, fig7_normal_force, fig8_void_ratio,
                       fig9_rotation, paper_figures)

__all__ = ["ModelParams", "CLOSURES_OFF", "paper_params", "coordination_number", "a_factor", "da_factor_dnu",
           "dcoordination_number_dnu", "NU_RANGE", "COORDINATION_LAWS", "JAMMING_FIT",
           "FORCE_DISTRIBUTIONS", "force_levels", "contact_force_levels",
           "jamming_coordination", "jamming_dcoordination_dnu", "jamming_nu_range",
           "Coordination", "coordination_law", "contact_density", "contact_forces", "contact_law", "initial_normal_force", "directions", "regions", "Regions", "transition_angles",
           "stress", "StressState", "tangent", "Tangent", "NC", "MS", "GS_PLUS", "GS_MINUS", "MODE_NAMES",
           # section 3: band mathematics and the biaxial test
           "biaxial", "BiaxialResult", "BiaxialSettings", "CoreMaterial", "void_ratio",
           "void_ratio_gradient", "a_coefficients", "a_coefficients_printed", "characteristic",
           "symbol_matrix", "band_thickness", "eigenmode", "geometric_matrix", "band_normal",
           "band_direction", "isotropic_cosserat_tangent", "BandCoefficients", "Characteristic",
           "paper_figures", "fig5_thickness", "fig6_contact_modes", "fig7_normal_force",
           "fig8_void_ratio", "fig9_rotation", "load_model_scenario", "biaxial_from_scenario",
           "model_scenario_from_dict", "read_scenario_tables", "MODE_COLOURS",
           "SCENARIO_DIR", "MODEL_TABLES", "scenario_path", "shipped_scenarios",
           "check_output_dir", "MATERIAL_KEYS",
           "coefficients", "mode_regions", "EPS", "BandState", "band_state"]
