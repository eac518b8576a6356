"""pymunk disk-assembly biaxial test (DEM side of the workbench).

SI units at the API (2D: forces in N per unit thickness, stress in N/m,
2D density in kg/m^2); pymunk works in scaled units internally
(:class:`dem.Units`, docs/dem.md).  Sign convention of the paper: tension
positive, a compressive contact has f^n < 0.

Typical use::

    import dem
    cfg = dem.BiaxialConfig(n_particles=4000)
    run = dem.run_biaxial(cfg, "/tmp/dem_runs/default")
    run.history[["eps22", "sigma22", "q_over_p"]]
    snap = run.snapshot(-1); snap.particles; snap.contacts

See docs/architecture.md ("Run-directory layout") for the data layout.
"""

from ._config import RENAMED_FIELDS, BiaxialConfig, RenamedWarning, renamed_fields
from ._io import DemFileError, atomic_write_text, jsonable, strict_json
from ._packing import Packing, load_packing, make_packing, tune_void_fraction
from ._run import HISTORY_COLUMNS, Run, load_run, run_biaxial
from ._biaxial import SimulationError
from ._probe import ProbeResult, ProbeSettings, bulk_shear_moduli, hexagonal_packing, strain_probe
from ._snapshot import (BOUNDARY_IDS, CONTACT_COLUMNS, MODES, OPTIONAL_CONTACT_COLUMNS, RENAMED_PARTICLE_COLUMNS,
                        PARTICLE_COLUMNS, SPRING_COLUMNS, Snapshot)
from ._units import Units

__all__ = [
    "BiaxialConfig", "RENAMED_FIELDS", "RenamedWarning", "renamed_fields", "run_biaxial", "load_run", "Run", "Snapshot",
    "make_packing", "load_packing", "tune_void_fraction", "Packing", "Units",
    "SimulationError", "DemFileError", "atomic_write_text", "jsonable", "strict_json",
    "HISTORY_COLUMNS", "PARTICLE_COLUMNS", "CONTACT_COLUMNS", "SPRING_COLUMNS", "BOUNDARY_IDS",
    "MODES", "OPTIONAL_CONTACT_COLUMNS", "RENAMED_PARTICLE_COLUMNS",
    "strain_probe", "ProbeSettings", "ProbeResult", "hexagonal_packing", "bulk_shear_moduli",
]
