"""The measures of a stage, one row per :class:`compare.Sample` (a DEM
snapshot region or the model at a stage state), in one layout, so that every
score compares like with like.

Stages: 1 = start of the biaxial stage; 2 = the model's bifurcation vs the
DEM's onset of localisation; 3 = the band centre at the end of the model's
band stage vs the DEM band at the same accumulated band shear.  Which DEM
snapshot stands for a stage is chosen in :mod:`compare.pairing._pairing`.

Columns :data:`STAGE_COLUMNS`; the standard errors in ``<measure>_se``
columns (0 for the model, which has no sampling error).  Angles in radians
from x1 (axial directions in (−π/2, π/2]); forces in N (per unit
thickness), f0 < 0 in compression.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..measures._fabric import direction_density, fabric, mode_fractions
from ..measures._forces import force_anisotropy
from ..measures._stress import sample_q_over_p
from ..measures._voids import void_fraction
from ..sources._samples import Sample

__all__ = ["STAGE_COLUMNS", "DIRECTION_COLUMNS", "DIRECTION_BINS", "DENSITY_COLUMNS", "stage_row",
           "stage_directions"]

#: measures of a stage (and ``_se`` columns for a_c .. theta_t)
STAGE_COLUMNS = ("stage", "source", "Z", "a_c", "theta_c", "a_n", "theta_n", "a_t", "theta_t",
                 "f0", "microslip_fraction", "sliding_fraction", "nu", "nu_true", "q_over_p")
#: columns of :func:`stage_directions` (densities in contacts per particle per rad)
DIRECTION_COLUMNS = ("stage", "source", "theta_deg", "bin_width_deg", "density", "density_MS",
                     "density_GS_plus", "density_GS_minus", "fn_mean", "Z")
#: direction bins of :func:`stage_directions` over [0°, 360°)
DIRECTION_BINS = 36
#: the density column of each contact mode in :func:`stage_directions`
DENSITY_COLUMNS = {"MS": "density_MS", "GS+": "density_GS_plus", "GS-": "density_GS_minus"}
_SE = ("a_c", "theta_c", "a_n", "theta_n", "a_t", "theta_t")
_FORCES = ("a_n", "theta_n", "a_t", "theta_t", "f0")


def stage_row(sample: Sample, stage: int) -> dict:
    """The measures of one stage of ``sample`` (:data:`STAGE_COLUMNS` and the
    ``_se`` columns).

    Z, fabric (:func:`compare.fabric`), force anisotropy
    (:func:`compare.force_anisotropy`), the mode fractions (MS; GS+ and GS−
    together), ν and ν_true (:func:`compare.void_fraction`: the DEM region's
    power tessellation, nominal and true; the model's ν for both) and q/p (the model's stress; the DEM
    region's Love–Weber stress at the snapshot's instant,
    :func:`compare.love_weber`).  Where so few
    contacts are left that a_c ≥ 1 (the model after its bifurcation:
    contacts only within ±45° of the compression axis; a DEM region of very
    few contacts) the inverse-density weights w = 1 + a_c cos 2(θ − θ_c) of
    the force estimator change sign: f0, a_n, θ_n, a_t, θ_t are then NaN
    (not comparable by that estimator), not an error.
    """
    fab = fabric(sample)
    fa = force_anisotropy(sample) if fab.a_c < 1.0 else None

    def force(name):
        return float(getattr(fa, name)) if fa is not None else float("nan")

    frac = mode_fractions(sample)
    voids = void_fraction(sample)
    return {"stage": int(stage), "source": sample.source, "Z": float(fab.Z),
            "a_c": float(fab.a_c), "theta_c": float(fab.theta_c),
            **{k: force(k) for k in _FORCES}, "microslip_fraction": frac["MS"],
            "sliding_fraction": frac["GS+"] + frac["GS-"], "nu": float(voids.nu),
            "nu_true": float(voids.nu_true),
            "q_over_p": sample_q_over_p(sample)[0], "a_c_se": float(fab.a_c_se),
            "theta_c_se": float(fab.theta_c_se), **{f"{k}_se": force(f"{k}_se") for k in _SE[2:]}}


def stage_directions(samples: dict, bins: int = DIRECTION_BINS) -> pd.DataFrame:
    """The contact density by direction and mode and the mean |f_n| by
    direction of every stage sample, both sides on the same bins
    (:func:`compare.direction_density`: bins [θ_k − Δ/2, θ_k + Δ/2),
    θ_k = 360° k/B; Φ with ∫Φ dθ = Z; the DEM's sides and the model's grid
    nodes alike, the model's f_n Φ-weighted).  ``samples`` {(stage, source):
    :class:`compare.Sample`}; one row per (stage, source, bin),
    :data:`DIRECTION_COLUMNS`."""
    frames = []
    for (stage, source), sample in sorted(samples.items()):
        dd = direction_density(sample, bins, by_mode=True)
        frames.append(pd.DataFrame({
            "stage": int(stage), "source": source, "theta_deg": np.degrees(dd.theta),
            "bin_width_deg": math.degrees(dd.bin_width), "density": dd.density,
            **{c: dd.by_mode[m] for m, c in DENSITY_COLUMNS.items()}, "fn_mean": dd.fn_mean,
            "Z": float(dd.Z)}))
    return (pd.concat(frames, ignore_index=True)[list(DIRECTION_COLUMNS)] if frames
            else pd.DataFrame(columns=list(DIRECTION_COLUMNS)))
