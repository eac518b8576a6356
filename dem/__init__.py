"""pymunk disk-assembly biaxial test (DEM side of the workbench).

See DESIGN.md ("dem") for the data layout; units are SI at the API.
"""

__all__: list[str] = []
