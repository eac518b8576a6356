"""The model's inputs calibrated from a DEM snapshot (issue 10): ν0, χ, m,
χ*, φ, f_initial from the interior of the DEM's first biaxial snapshot;
the affinity closure α_n, α_t from its first increment.

Definitions (θ counter-clockwise from x1, rad; forces N per unit thickness,
compression negative):

* ν0 — the TRUE void fraction of the interior (area outside the union of
  the disks over the power cells, ``nu_true`` of :func:`compare.void_fraction`).
  The model's one ν stands for two things that overlapping disks tell
  apart: N(ν) of (2.16), a law for rigid disks (Hinrichsen et al.), reads
  the true void fraction; the (1 − ν)/(πR) of (1.1) is the disks per unit
  area, πR²/A_cell, which is the nominal 1 − Σπr²/ΣA_cell (overlaps counted
  twice).  ν0 is calibrated for (2.16), the larger of the two effects: at
  the like-for-like overlaps (δ/R ≈ 1/29) the two differ by about 0.006,
  which moves N(ν0) by about 0.14 (2.6 %) and 1 − ν0 by 0.7 %.
* χ, m — the model's density (1.3), Φ(θ) = N/(2π)[1 + χ cos 2(θ − m)], is
  the Rothenburg–Bathurst form E(θ) = (1/2π)[1 + a_c cos 2(θ − θ_c)]:
  χ = a_c and m = θ_c (axial, reported in [0, π)) from :func:`compare.fabric`;
  m only where a_c > :data:`ISOTROPY_FLOORS` noise floors, since an
  isotropic fabric has no direction (else the given m is kept, SE nan).
* χ*, φ — the model's (2.3) at the initial state,
  f^n = f_initial[1 + χ* cos(2(θ − m) + φ)] = f_initial[1 + χ* cos 2(θ − (m − φ/2))],
  against the measured f̄_n(θ) = f₀[1 + a_n cos 2(θ − θ_n)]
  (:func:`compare.force_anisotropy`; f₀ and f_initial both < 0, so θ_n is
  the direction of the largest |f_n| on both sides): χ* = a_n and
  m − φ/2 = θ_n, i.e. φ = 2(θ_c − θ_n), wrapped to (−π, π].
* f_initial — from the plain mean normal force over the contacts, which
  the model gives as the Φ-weighted mean
  ⟨f^n⟩ = ∫Φ f^n dθ / ∫Φ dθ = f_initial[1 + (χχ*/2) cos φ]
  ((1/2π)∫cos 2u cos(2u + φ) du = cos φ / 2); inverted with the calibrated
  χ, χ*, φ where they are calibrated and the given parameters' otherwise.
* α_n, α_t — the non-affine closure of ModelParams (the factors on the
  affine normal and tangential relative contact displacements of (2.4),
  (2.6)): the DEM's least-squares affinity slopes over its first increment,
  the first snapshot to the second (:func:`compare.contact_kinematics`,
  the same interior).  The model does not predict them (it assumes 1); they
  are measured on the kinematics only, never on a stress.

Standard errors come from the measures' own (fabric: √(2/N); force
anisotropy: delta method; mean force: std/√N over the independent contacts;
void fraction: the cells' ratio estimator), propagated to φ and f_initial
with the delta method treating the measured terms as independent.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

import continuum
import dem

from .._angles import wrap_axial
from ..measures import contact_kinematics, fabric, force_anisotropy, void_fraction
from ..sources import dem_sample

__all__ = ["CALIBRATION_KEYS", "CALIBRATION_COLUMNS", "Calibration", "calibrate_model"]

#: The model inputs that can be calibrated, in the order of the table.
CALIBRATION_KEYS = ("nu0", "chi", "m", "chi_star", "phi", "f_initial", "alpha_n", "alpha_t")
#: Columns of :attr:`Calibration.table`.
CALIBRATION_COLUMNS = ("parameter", "value", "value_se", "measure")
_FIELD = {"m": "m_angle"}          # key → ModelParams field where they differ
#: m is calibrated only where a_c exceeds this many noise floors √(π/N): an
#: isotropic sample exceeds 3 with probability exp(−9π/4) = 8e-4
ISOTROPY_FLOORS = 3.0


@dataclass(frozen=True, eq=False)
class Calibration:
    """The model's parameters with the calibrated fields replaced.

    params : continuum.ModelParams
    table : pandas.DataFrame
        One row per calibrated key (:data:`CALIBRATION_COLUMNS`): the key,
        the value (SI: ν0 and χ, χ* dimensionless, m and φ rad, f_initial N),
        its standard error and a short text of what was measured.
    """

    params: continuum.ModelParams
    table: pd.DataFrame


def calibrate_model(params: continuum.ModelParams, snapshot: dem.Snapshot, keys: str | Sequence[str],
                    *, exclude: float = 2.0, next_snapshot: dem.Snapshot | None = None
                    ) -> Calibration:
    """Calibrate ``keys`` ⊆ :data:`CALIBRATION_KEYS` of ``params`` from the
    interior of a DEM snapshot (:class:`dem.Snapshot`; boundary layer
    ``exclude`` mean diameters, as :func:`compare.dem_sample`).  See the
    module docstring for the definitions.  ``alpha_n`` and ``alpha_t`` need
    ``next_snapshot``, the end of the increment they are measured over.

    Raises ``ValueError`` for an unknown key, naming it and the allowed set,
    and (from :class:`continuum.ModelParams`) for a calibrated value out of
    the model's range, e.g. ν0 outside the range where 0 ≤ N(ν0) ≤ 6.
    """
    keys = [keys] if isinstance(keys, str) else list(keys)
    unknown = [k for k in keys if k not in CALIBRATION_KEYS]
    if unknown:
        raise ValueError(f"calibrate key(s) {unknown} unknown; allowed: {list(CALIBRATION_KEYS)}")
    wanted = [k for k in CALIBRATION_KEYS if k in keys]
    affinity = [k for k in ("alpha_n", "alpha_t") if k in wanted]
    if affinity and next_snapshot is None:
        raise ValueError(f"calibrate {affinity} needs the DEM's second snapshot (the end of "
                         "its first increment): the run has one snapshot only")
    sample = dem_sample(snapshot, exclude=exclude)
    rows: dict[str, tuple[float, float, str]] = {}
    if "nu0" in wanted:
        v = void_fraction(sample)
        rows["nu0"] = (v.nu_true, v.nu_true_se,
                       f"true void fraction (outside the union of the disks) of the interior "
                       f"({v.n_cells} power cells; nominal 1 − Σπr²/ΣA_cell = {v.nu:.4f})")
    fab = force = None
    if {"chi", "m", "chi_star", "phi", "f_initial"} & set(wanted):
        fab = fabric(sample)
        force = force_anisotropy(sample)
    n_ind = f"{fab.n_independent:.0f} contacts" if fab is not None else ""
    if "chi" in wanted:
        assert fab is not None                  # measured for every wanted key that needs it
        rows["chi"] = (fab.a_c, fab.a_c_se, f"contact-fabric anisotropy a_c of the interior ({n_ind})")
    if "m" in wanted:
        assert fab is not None
        if fab.a_c > ISOTROPY_FLOORS * fab.noise_floor:
            rows["m"] = (float(np.mod(fab.theta_c, np.pi)), fab.theta_c_se,
                         "major contact direction θ_c of the interior, rad from x1")
        else:  # an isotropic fabric has no direction: keep the given m
            rows["m"] = (params.m_angle, math.nan,
                         f"not determined: a_c = {fab.a_c:.3g} is within {ISOTROPY_FLOORS:g} "
                         f"noise floors ({fab.noise_floor:.3g}) of isotropy; the given m kept")
    if "chi_star" in wanted:
        assert force is not None
        rows["chi_star"] = (force.a_n, force.a_n_se,
                            f"normal-force anisotropy a_n of the interior ({n_ind})")
    if "phi" in wanted:
        assert fab is not None and force is not None
        se = 2.0 * math.hypot(fab.theta_c_se, force.theta_n_se)
        rows["phi"] = (2.0 * float(wrap_axial(fab.theta_c - force.theta_n)), se,  # (−π, π]
                       "2(θ_c − θ_n): contact against normal-force direction, rad")
    if "f_initial" in wanted:
        rows["f_initial"] = _f_initial(params, sample, fab, force, rows)
    if affinity:
        assert next_snapshot is not None        # checked above
        kin = contact_kinematics(snapshot, next_snapshot, exclude=exclude)
        slopes = {"alpha_n": (kin.affinity_n, kin.affinity_n_se, "normal"),
                  "alpha_t": (kin.affinity_t, kin.affinity_t_se, "tangential")}
        for k in affinity:
            value, se, side = slopes[k]
            rows[k] = (value, se, f"affinity slope of the {side} relative contact displacement "
                                  f"over the first increment ({kin.n_persisting} persisting contacts)")
    changes = {_FIELD.get(k, k): rows[k][0] for k in wanted}
    table = pd.DataFrame([(k, *rows[k]) for k in wanted], columns=list(CALIBRATION_COLUMNS))
    return Calibration(params=params.replace(**changes), table=table)


def _f_initial(params, sample, fab, force, rows) -> tuple[float, float, str]:
    """f_initial = ⟨f_n⟩ / (1 + χχ* cos φ / 2) with its delta-method SE."""
    def term(key, value, se):
        return (rows[key][0], rows[key][1]) if key in rows else (value, se)

    chi, s_chi = term("chi", params.chi, 0.0)
    chs, s_chs = term("chi_star", params.chi_star, 0.0)
    phi, s_phi = term("phi", params.phi, 0.0)
    mean_fn = force.mean_fn
    s_mean = float(np.std(sample.fn) / math.sqrt(sample.n_independent))
    d = 1.0 + 0.5 * chi * chs * math.cos(phi)
    f = mean_fn / d
    g = -f / d * 0.5   # ∂f/∂(χχ* cos φ)
    se = math.sqrt((s_mean / d) ** 2 + (g * chs * math.cos(phi) * s_chi) ** 2
                   + (g * chi * math.cos(phi) * s_chs) ** 2
                   + (g * chi * chs * math.sin(phi) * s_phi) ** 2)
    return f, se, "mean normal force ⟨f_n⟩ / (1 + χχ* cos φ / 2) of the interior, N"
