"""Measures, scoring, pairing and report (comparison layer; not built yet).

Planned in DESIGN.md ("compare"): measures from DEM snapshots, the same
measures from the continuum model, scores and an HTML report.
"""

__all__: list[str] = []
