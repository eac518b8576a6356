"""The model's coordination law against the DEM's coordination at its first snapshot.

The model's contacts per particle N(ν) ((2.16), or the jamming law of
``ModelParams.coordination``, :func:`continuum.coordination_law`) at its
ν0, and at the DEM's true and nominal void fractions, beside the DEM's Z
and Z_mech at its first biaxial snapshot: over the interior region of the
path comparison, or without one over the whole specimen (the run history).
A ratio N(ν0)/Z of 1 is what the law claims for the assembly.
"""

from __future__ import annotations

import math

import pandas as pd

import continuum

__all__ = ["coordination_check"]


def _n(law, nu) -> float:
    return float(law.n(float(nu))) if nu is not None and math.isfinite(float(nu)) else math.nan


def coordination_check(model: continuum.BiaxialResult, path: pd.DataFrame,
                       history: pd.DataFrame) -> dict:
    """{"law", "z_c", "z0", "phi_c", "beta" (the jamming law's, NaN for
    (2.16)), "nu0", "N_model" (N(ν0)), "where", "dem" {nu, nu_true, Z,
    Z_mech}, "N_at_nu_true", "N_at_nu"} of ``model`` (a
    :class:`continuum.BiaxialResult`) against the DEM's first snapshot:
    the row of snapshot 0 of ``path`` (:func:`compare.path_table`) or,
    without it, row 0 of the DEM's ``history``."""
    p = model.params
    law = continuum.coordination_law(p)
    nan = math.nan
    if len(path) and (path["snapshot"] == 0).any():
        r = path[path["snapshot"] == 0].iloc[0]
        dem = {"nu": float(r["nu_dem"]), "nu_true": float(r["nu_true_dem"]),
               "Z": float(r["Z_dem"]), "Z_mech": float(r["Z_mech_dem"])}
        where = "the interior region of the path comparison"
    elif len(history):
        dem = {"nu": float(history["void_fraction"].iloc[0]), "nu_true": nan,
               "Z": float(history["Z"].iloc[0]), "Z_mech": float(history["Z_mech"].iloc[0])}
        where = "the whole specimen (history)"
    else:
        dem = {"nu": nan, "nu_true": nan, "Z": nan, "Z_mech": nan}
        where = "no DEM snapshot"
    jam = p.coordination != "paper"
    return {"law": p.coordination, **{k: float(getattr(p, k)) if jam else nan
                                      for k in ("z_c", "z0", "phi_c", "beta")},
            "nu0": float(p.nu0), "N_model": _n(law, p.nu0), "where": where, "dem": dem,
            "N_at_nu_true": _n(law, dem["nu_true"]), "N_at_nu": _n(law, dem["nu"])}
