"""The Cosserat fields across the band, DEM beside model: the profiles, their
summary and the couple stress like for like (:func:`cosserat_comparison`),
and the sentences that state them (:func:`cosserat_summary_line`,
:func:`couple_stress_line`, :func:`like_for_like_label`).

Profiles: :func:`compare.band_profiles` (the DEM's) and
:func:`compare.model_band_profiles` (the model's, same columns).  The couple
stress like for like puts the DEM band's rolling modulus beside the model's
(2.14) rolling modulus at the DEM's own state
(:func:`compare.model_rolling_modulus`: its strain, ν, and N = Z), both
over one p d² (the DEM interior's p), with both rolling laws
(:func:`compare.dem_rolling_law`, :func:`compare.model_rolling_law`) and
whether they are one (:func:`compare.same_rolling_law`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import continuum
import dem

from ..measures._contact_sums import contact_sums
from ..measures._cosserat import (affine_rolling_modulus, band_profiles, cosserat_modulus,
                                  rolling_moments)
from ..measures._cosserat_model import (dem_rolling_law, model_band_profiles,
                                        model_cosserat_modulus, model_rolling_law,
                                        model_rolling_modulus, same_rolling_law)
from ..measures._fabric import fabric
from ..measures._strain import region_strain
from ..measures._stress import love_weber
from ..measures._voids import void_fraction
from ..sources._region import region_mask
from ..sources._samples import dem_sample
from ._cosserat_types import (CosseratSummary, CoupleStressComparison, DemCosseratSide,
                              DemRollingModulus, ModelCosseratSide, ModelRollingModulus)

if TYPE_CHECKING:
    from ..measures._band import ShearBand
    from ..measures._cosserat_model import RollingLaw
    from ..measures._strain import LocalStrain
    from ..sources._snapshot_cache import CachedRun

__all__ = ["cosserat_comparison", "cosserat_summary_line", "couple_stress_line", "like_for_like_label"]


def _couple_stress(dem_run, params, dem_df, k1: int, band_roll=None) -> CoupleStressComparison:
    """The couple stress like for like: the DEM band's rolling modulus and the
    model's (2.14) expectation at the DEM's own state at snapshot ``k1``,
    over one p d² (the DEM interior's p at k1, d the DEM's mean diameter).

    The DEM's state: the interior region's best-fit strain from snapshot 0
    (:func:`compare.region_strain`, symmetric part, as the path comparison),
    κ = 0, its ν (:func:`compare.void_fraction`) and Z (active contacts,
    :func:`compare.fabric`) at k1.  The model's expectation three ways:
    with N = Z (``at_z``: the DEM's active contacts, on which the model's
    own contact loss at that strain then acts a second time), with N such
    that the model's active contacts equal the DEM's Z (``at_active_z``:
    N = Z / the model's contact fraction) and with N(ν) (``at_n``).  Beside
    the DEM band's measured B_roll, :func:`affine_rolling_modulus` of the
    DEM's own network at k1 (interior region) and their ratio, the band's
    rotational affinity.  ``band_roll``: the model's (2.14) rolling modulus
    at its own band centre (N·m), when it has a band stage."""
    s0, s1 = dem_run.snapshot(0), dem_run.snapshot(k1)
    H = region_strain(s0, s1, region_mask(s0))
    eps = 0.5 * (H + H.T)
    sample = dem_sample(s1)
    nu, z = float(void_fraction(sample).nu), float(fabric(sample).Z)
    p = float(love_weber(s1, region_mask(s1)).p)
    d = float(dem_df.attrs["d"])
    pd2 = p * d * d

    def over(x):
        return x / pd2 if pd2 > 0 else float("nan")

    beta_deg = float(dem_df.attrs["beta_deg"])
    normal = np.array([-math.sin(math.radians(beta_deg)), math.cos(math.radians(beta_deg))])
    b, b_se = cosserat_modulus(dem_df, beta_deg, part="roll")
    at_z = model_rolling_modulus(params, eps, nu, normal, coordination=z)
    at_n = model_rolling_modulus(params, eps, nu, normal)
    # the directions the model keeps in contact at that strain (Φ-weighted)
    law = continuum.coordination_law(params)
    active = float(continuum.stress(params, eps, np.zeros(2)).n_active / law.n(params.nu0))
    at_active = model_rolling_modulus(params, eps, nu, normal, coordination=z / active)
    dem_law, model_law = dem_rolling_law(dem_run.config), model_rolling_law(params)
    affine = affine_rolling_modulus(s1, region_mask(s1), normal, dem_law)
    model = ModelRollingModulus(
        modulus_roll_at_z=at_z, modulus_roll_at_n=at_n, modulus_roll_at_z_over_p_d2=over(at_z),
        modulus_roll_at_n_over_p_d2=over(at_n), modulus_roll_at_active_z=at_active,
        modulus_roll_at_active_z_over_p_d2=over(at_active), contact_fraction=active,
        rolling_law=model_law, modulus_roll_band=band_roll,
        modulus_roll_band_over_p_d2=None if band_roll is None else over(band_roll))
    dem_side = DemRollingModulus(
        modulus_roll=b, modulus_roll_se=b_se, modulus_roll_over_p_d2=over(b),
        modulus_roll_over_p_d2_se=over(b_se), rolling_law=dem_law, modulus_roll_affine=affine,
        modulus_roll_affine_over_p_d2=over(affine),
        rotational_affinity=b / affine if affine else float("nan"),
        rotational_affinity_se=b_se / affine if affine else float("nan"))
    return CoupleStressComparison(
        k1=int(k1), p=p, d=d, p_d2=pd2,
        eps=tuple(tuple(float(v) for v in row) for row in eps), nu=nu, Z=z,
        N_nu=float(law.n(nu)), nu_in_range=not bool(law.out_of_range(nu)),
        band_normal=tuple(normal.tolist()), dem=dem_side, model=model,
        like_for_like=same_rolling_law(dem_law, model_law))


def _fwhm(xi, v):
    """Full width at half maximum (units of xi) of |v − v_far| about the
    extremum nearest ξ = 0, v_far the mean of the two outermost finite values;
    nan if a half level is not crossed."""
    ok = np.isfinite(v)
    xi, v = np.asarray(xi)[ok], np.asarray(v)[ok]
    if v.size < 5:
        return float("nan")
    w = np.abs(v - 0.5 * (v[0] + v[-1]))
    c = int(np.argmax(np.where(np.abs(xi) <= 3.0 * np.min(np.abs(np.diff(xi))) + np.min(np.abs(xi)),
                               w, -np.inf)))
    half = 0.5 * w[c]
    edges = []
    for step in (-1, 1):
        k = c
        while 0 <= k + step < w.size and w[k + step] > half:
            k += step
        if not 0 <= k + step < w.size:
            return float("nan")
        a, b = w[k], w[k + step]
        edges.append(xi[k] + (xi[k + step] - xi[k]) * (a - half) / (a - b))
    return float(abs(edges[1] - edges[0]))


def _side_summary(df, beta_deg) -> dict:
    """Centre values, shear sense, rotation widths and the measured modulus of
    one side's profiles (the fields of both sides' summary, :class:`compare.DemCosseratSide`)."""
    c = int(np.argmin(np.abs(df["xi_d"].to_numpy())))
    ut = df["u_t"].to_numpy()
    fin = np.flatnonzero(np.isfinite(ut))
    sense = float(np.sign(ut[fin[-1]] - ut[fin[0]])) if fin.size >= 2 else float("nan")
    p = -0.5 * float(df["sigma11"].iloc[c] + df["sigma22"].iloc[c])
    d = float(df.attrs["d"])
    B, Bse = cosserat_modulus(df, beta_deg)
    Br, Brse = cosserat_modulus(df, beta_deg, part="roll")
    return {"beta_deg": float(beta_deg), "shear_sense": sense,
            "theta_p_centre": float(df["theta_p"].iloc[c]), "omega_centre": float(df["omega"].iloc[c]),
            "theta_p_centre_se": float(df["theta_p_se"].iloc[c]),
            "omega_centre_se": float(df["omega_se"].iloc[c]),
            "theta_rel_centre": float(df["theta_rel"].iloc[c]),
            "kappa_max_abs": float(np.nanmax(np.abs(df["kappa"]))),
            "sigma_anti_max_abs": float(np.nanmax(np.abs(df["sigma_anti"]))),
            "pressure_centre": p,
            "theta_p_fwhm_d": _fwhm(df["xi_d"].to_numpy(), df["theta_p"].to_numpy()),
            "gamma_fwhm_d": _fwhm(df["xi_d"].to_numpy(), df["gamma"].to_numpy()),
            "modulus": B, "modulus_se": Bse, "modulus_roll": Br, "modulus_roll_se": Brse,
            "p_d2": p * d * d,
            "modulus_over_p_d2": B / (p * d * d) if p > 0 else float("nan"),
            "modulus_roll_over_p_d2": Br / (p * d * d) if p > 0 else float("nan")}


def cosserat_comparison(dem_run: dem.Run | CachedRun, model: continuum.BiaxialResult,
                        band: ShearBand, k0: int, k1: int, *,
                        strip: float = 1.0,
                        rolling: str = "replay",
                        strain: LocalStrain | None = None) -> tuple[pd.DataFrame, CosseratSummary]:
    """DEM band profiles (:func:`band_profiles`, interval k0 → k1) and, when
    the model has a band stage, the model's (:func:`model_band_profiles`,
    its last profile) in one DataFrame (column ``source``: "dem" / "model";
    the band_profiles.csv of a run), and a :class:`compare.CosseratSummary`:

    * ``dem`` (and ``model`` with a band stage; :class:`compare.DemCosseratSide`,
      :class:`compare.ModelCosseratSide`): per side the centre values,
      shear sense (sign of the jump of u_t across the band; ω = −Γ/2 in
      simple shear), FWHM of the rotation and strain profiles (d), the
      measured modulus B = m_n/κ (:func:`cosserat_modulus`, total and
      rolling part, N·m, and over each side's own centre-strip p d²); the
      model's (2.14) modulus at its band centre (:func:`model_cosserat_modulus`);
      ``dem`` also the axial strains −ε22 at k0 and k1 (run history).
    * ``couple_stress`` (:func:`_couple_stress`, :class:`compare.CoupleStressComparison`):
      the DEM band's rolling
      modulus and the model's (2.14) rolling modulus at the DEM's own state
      (N = Z and N = N(ν)), both in N·m and over ONE p d², both rolling laws
      (:func:`dem_rolling_law`, :func:`model_rolling_law`) and
      ``like_for_like`` (:func:`same_rolling_law`).

    ``rolling`` and ``strain`` as in :func:`band_profiles`.  The summary's ``dem.rolling``
    says which moments were used and ``dem.balance_rms`` the RMS per-disk imbalance Σ_c M^c + Σ_c l×f over
    the RMS Σ_c l×f of the profiled disks (0 for moments that balance).
    """
    moments, how = rolling_moments(dem_run, k1, rolling)
    s1 = dem_run.snapshot(k1)
    dem_df = band_profiles(dem_run, band, k0, k1, strip=strip, rolling=moments, strain=strain)
    dem_df.attrs["rolling"] = how
    sums = contact_sums(s1, moments)
    inner = region_mask(s1)
    tq = sums.torque[inner]
    balance = float(np.sqrt(np.mean((sums.rolling[inner] + tq) ** 2)) / np.sqrt(np.mean(tq ** 2)))
    e22 = dem_run.history["eps22"]
    dem_side = DemCosseratSide(**_side_summary(dem_df, dem_df.attrs["beta_deg"]), rolling=how,
                               balance_rms=balance, k0=int(k0), k1=int(k1),
                               axial_strain_k0=-float(e22.iloc[k0]),
                               axial_strain_k1=-float(e22.iloc[k1]))
    frames = [dem_df.assign(source="dem")]
    model_side, band_roll = None, None
    if len(model.profiles):
        mod_df = model_band_profiles(model)
        side = _side_summary(mod_df, mod_df.attrs["beta_deg"])
        m = model_cosserat_modulus(model)
        p, d = side["pressure_centre"], float(mod_df.attrs["d"])
        model_side = ModelCosseratSide(**side, increment=int(mod_df.attrs["increment"]),
                                       band_shear=float(mod_df.attrs["shear"]),
                                       modulus_2_14=m["modulus"], modulus_2_14_roll=m["modulus_roll"],
                                       modulus_2_14_over_p_d2=m["modulus"] / (p * d * d),
                                       modulus_2_14_roll_over_p_d2=m["modulus_roll"] / (p * d * d))
        frames.append(mod_df.assign(source="model"))
        band_roll = m["modulus_roll"]
    summary = CosseratSummary(dem=dem_side, model=model_side,
                              couple_stress=_couple_stress(dem_run, model.params, dem_df, k1,
                                                           band_roll))
    df = pd.concat(frames, ignore_index=True)
    return df[["source"] + [c for c in df.columns if c != "source"]], summary


def _num(x, fmt: str = ".3g") -> str:
    """A number of a summary for a sentence: NaN or ±inf (null in strict JSON) → n/a."""
    return "n/a" if not math.isfinite(x) else format(x, fmt)


def _law_text(law: RollingLaw) -> str:
    """A rolling law of :func:`dem_rolling_law` in words."""
    if law.law == "none":
        return "none"
    k = (f"k = {law.k_ms:.4g} N·m" if law.k_ms == law.k_gs else
         f"k_MS = {law.k_ms:.4g}, k_GS = {law.k_gs:.4g} N·m")
    cap = "uncapped" if law.eta is None else f"capped at η R_eff|f_n|, η = {law.eta:.3g}"
    return f"{law.law} ({k}, {cap})"


def couple_stress_line(c: CoupleStressComparison) -> str:
    """The couple-stress clause of :func:`cosserat_summary_line` from a summary's
    ``couple_stress``: both rolling moduli over one p d², and the label
    when the two rolling laws differ (then not a verdict on (2.14))."""
    dm, mm = c.dem, c.model
    text = (f"couple stress over one p d² (p = {_num(c.p)} N/m, the DEM interior's at snapshot "
            f"{c.k1}; d = {_num(c.d)} m): the DEM band's B_roll = {_num(dm.modulus_roll)} ± "
            f"{_num(dm.modulus_roll_se, '.2g')} N·m = {_num(dm.modulus_roll_over_p_d2)} ± "
            f"{_num(dm.modulus_roll_over_p_d2_se, '.2g')} p d², the model's (2.14) rolling modulus "
            f"at the DEM's state (its strain, ν = {_num(c.nu)}) {_num(mm.modulus_roll_at_z)} N·m "
            f"= {_num(mm.modulus_roll_at_z_over_p_d2)} p d² with N = Z = {_num(c.Z)}, "
            f"{_num(mm.modulus_roll_at_active_z_over_p_d2)} p d² with its active contacts equal "
            f"to Z ({_num(mm.modulus_roll_at_n_over_p_d2)} p d² with N(ν) = {_num(c.N_nu)}); "
            f"the DEM's own network under an affine rotation field "
            f"{_num(dm.modulus_roll_affine_over_p_d2)} p d², so the band's rotational affinity "
            f"is {_num(dm.rotational_affinity)} ± {_num(dm.rotational_affinity_se, '.2g')}")
    if mm.modulus_roll_band_over_p_d2 is not None:  # the model has a band stage
        text += f", at its own band centre {_num(mm.modulus_roll_band_over_p_d2)} p d²"
    return text + "; " + like_for_like_label(c)


def like_for_like_label(c: CoupleStressComparison) -> str:
    """What a summary's ``couple_stress`` compares: "like for like" with the
    one rolling law, or "NOT like for like" with both laws and "not a
    verdict on (2.14)"."""
    if c.like_for_like:
        return f"like for like (both rolling {_law_text(c.dem.rolling_law)})"
    return (f"NOT like for like (DEM rolling {_law_text(c.dem.rolling_law)}, model "
            f"{_law_text(c.model.rolling_law)}): two materials, not a verdict on (2.14)")


def cosserat_summary_line(summary: CosseratSummary) -> str:
    """One sentence for a report (from :func:`cosserat_comparison`): per side
    (the model only with a band stage) the rotation at the band centre
    relative to the shear sense and the width of the rotation profile, then
    :func:`couple_stress_line`."""
    parts = []
    for name, s in (("DEM", summary.dem), ("model", summary.model)):
        if s is None:
            parts.append("model: no band stage")
            continue
        parts.append(f"{name}: θ_p(0)·sense = {_num(s.theta_p_centre * s.shear_sense, '+.3g')} rad, "
                     f"ω(0)·sense = {_num(s.omega_centre * s.shear_sense, '+.3g')} rad, FWHM of θ_p "
                     f"{_num(s.theta_p_fwhm_d, '.1f')} d")
    return "; ".join(parts) + "; " + couple_stress_line(summary.couple_stress) + "."
