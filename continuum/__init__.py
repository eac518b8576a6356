"""The micropolar constitutive model of the paper (Tordesillas et al.).

Contact laws with microslip, gross slip, rolling resistance and loss of
contact; stress and couple stress as integrals over contact directions
(quadrature) and in the closed form of the Appendix; tangent moduli.
Equation numbers are the paper's; see docs/ERRATA.md for its corrections.
"""

from ._contact import (GS_MINUS, GS_PLUS, MODE_NAMES, MS, NC, contact_density, contact_forces,
                       directions)
from ._params import (NU_RANGE, ModelParams, a_factor, coordination_number, da_factor_dnu,
                      paper_params)
from ._regions import Regions, regions, transition_angles
from ._stress import StressState, stress
from ._tangent import Tangent, tangent

__all__ = ["ModelParams", "paper_params", "coordination_number", "a_factor", "da_factor_dnu",
           "NU_RANGE", "contact_density", "contact_forces", "directions", "regions", "Regions", "transition_angles",
           "stress", "StressState", "tangent", "Tangent", "NC", "MS", "GS_PLUS", "GS_MINUS", "MODE_NAMES"]
