"""The summary of the report: what agrees and what does not along the path, why
(the attribution ladder), the two sides' material differences, the Cosserat
fields across the band, the stages not scored (plain text, from the
:class:`compare.Comparison`)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd

import continuum
import dem

from ..pairing import PATH_MEASURES, Comparison, CosseratComparison, like_for_like_label
from ..sources import CachedRun
from ._attribution import attribution_text
from ._data import (ANGLE_MEASURES, MEASURE_LABELS, finite, gather, num, pct, verdict,
                    why_not)

__all__ = ["summary", "cosserat_text"]


def _parts(path_scores: pd.DataFrame, curve: str, passed: bool) -> list[str]:
    """"measure (part[, RMS error]; ...)" of the path scores of one model
    curve that pass (or fail)."""
    rows = path_scores[(path_scores["model"] == curve) & (path_scores["n"] > 0)]
    rows = rows[rows["passed"].map(verdict) == ("pass" if passed else "fail")]
    out = []
    for m in PATH_MEASURES:
        bits = []
        for _, x in rows[rows["measure"] == m].iterrows():  # two parts at most
            err = math.degrees(x["rms_error"]) if m in ANGLE_MEASURES else x["rms_error"]
            unit = "°" if m in ANGLE_MEASURES else (" relative" if m == "fn_mean" else "")
            bits.append(x["part"] if passed else f"{x['part']} {err:.2g}{unit}")
        if bits:
            out.append(f"{MEASURE_LABELS.get(m, m)} ({', '.join(bits)})")
    return out


def cosserat_text(cos: CosseratComparison) -> str:
    """The summary's sentence on the Cosserat fields across the band (from a
    :class:`compare.Comparison`'s ``cosserat``): the sense of the disk
    rotation at the band centre against the continuum rotation's, the widths
    of the rotation profiles (the model's only with a band stage), and the
    DEM's measured rolling modulus B_roll = m_n/κ against the model's (2.14)
    rolling modulus at the DEM's state (both over one p d², the DEM
    interior's; the summary's ``couple_stress``), labelled like for like or
    not (:func:`compare.like_for_like_label`): "not
    distinguishable from zero" when |B| < 2 SE, a rotation "not resolved"
    when |θ_p(0)| < 2 SE."""
    if cos.summary is None:
        return f"Cosserat fields across the band: none ({cos.why or 'not computed'})."
    d, m = cos.summary.dem, cos.summary.model

    def resolved(s):
        se, th = s.theta_p_centre_se, s.theta_p_centre
        return not (finite(se) and finite(th) and abs(th) < 2.0 * float(se))

    def width(s):
        return num(s.theta_p_fwhm_d, ".2g") + " d" if resolved(s) else "not resolved"

    def sense(s):
        if not (finite(s.theta_p_centre) and finite(s.omega_centre)):
            return "undetermined"
        if not resolved(s):
            return (f"by an amount not resolved from the noise (θ_p(0) = {s.theta_p_centre:.2g} "
                    f"± {s.theta_p_centre_se:.1g} rad)")
        same = np.sign(s.theta_p_centre) == np.sign(s.omega_centre)
        return ("in the sense of the continuum rotation" if same else
                "against the continuum rotation") + (
            f", θ_p/ω = {s.theta_p_centre / s.omega_centre:.2g}" if s.omega_centre else "")
    c = cos.summary.couple_stress
    b, se_n = c.dem.modulus_roll_over_p_d2, c.dem.modulus_roll_over_p_d2_se
    if not finite(b):
        mod = "the DEM's rolling modulus is not available"
    elif finite(se_n) and abs(b) < 2.0 * abs(se_n):
        mod = (f"the DEM's couple stress across the band does not follow its curvature: its rolling "
               f"modulus B_roll/(p d²) = {b:.2g} ± {abs(se_n):.1g} is not distinguishable from zero")
    else:
        mod = f"the DEM's rolling modulus is B_roll/(p d²) = {b:.3g} ± {abs(se_n):.1g}"
    mm = c.model
    own = (f", {num(mm.modulus_roll_band_over_p_d2, '.3g')} at its own band centre"
           if mm.modulus_roll_band is not None else "")
    model_side = (f" and {sense(m)} in the model" if m else " (the model has no band stage)")
    widths = (f"{width(d)} (DEM) and {width(m)} (model), of the shear strain "
              f"{num(d.gamma_fwhm_d, '.2g')} d and {num(m.gamma_fwhm_d, '.2g')} d" if m else
              f"{width(d)}, of the shear strain {num(d.gamma_fwhm_d, '.2g')} d")
    return (f"Cosserat fields across the band (DEM snapshots {cos.k0} → {cos.k1}, "
            f"{cos.interval}; rolling moments {d.rolling}): at the band centre the disks "
            f"rotate {sense(d)} in the DEM{model_side}; the FWHM of the rotation "
            f"profile is {widths}; {mod} (p the DEM interior's at snapshot {c.k1}, "
            f"{num(c.p, '.3g')} N/m), against the model's (2.14) rolling modulus (without R²k^t) "
            f"at the DEM's strain and ν of {num(mm.modulus_roll_at_z_over_p_d2, '.3g')} with "
            f"N = Z = {num(c.Z, '.3g')} ({num(mm.modulus_roll_at_n_over_p_d2, '.3g')} with "
            f"N(ν) = {num(c.N_nu, '.3g')}){own}; {like_for_like_label(c)}.")


def summary(comparison: Comparison, dem_run: dem.Run | CachedRun, model: continuum.BiaxialResult) -> list[str]:
    """The summary paragraphs of the report, generated from the path scores
    and the two sides' materials (plain text)."""
    ps = comparison.path_scores
    h, cfg, prm = dem_run.history, dem_run.config, dataclasses.asdict(model.params)
    out = []
    if len(ps):
        top = float(-h["eps22"].min())
        band = comparison.band
        qpk, epk = ((band.peak_q_over_p, band.peak_axial_strain) if band is not None
                    else (None, None))
        pk = (f", peak q/p = {float(qpk):.3f} (interior, at the snapshot) at −ε22 = {pct(epk)}"
              if finite(qpk) and finite(epk) else "")
        for curve, what in (("kinematic", "The model driven by the DEM's kinematics (the "
                             "region's best-fit strain, κ = 0)"),
                            ("test", "The model's own test (its stress-controlled path at the "
                             "same boundary axial strain)")):
            good = _parts(ps, curve, True)
            bad = _parts(ps, curve, False)
            text = (f"{what}, along the DEM's path (−ε22 from 0 to {pct(top)}{pk}): agrees "
                    "within tolerance (RMS z ≤ 1) for " + (", ".join(good) if good else "no "
                    "measure") + "; disagrees (RMS error) for " + (", ".join(bad) if bad else
                                                                  "no measure") + ".")
            out.append(text)
        if comparison.reference is not None:
            out.append(_reference_text(comparison.reference))
        att = comparison.attribution.table
        if len(att):
            out.append("Why, measured by the attribution ladder (section 3b): "
                       + " ".join(attribution_text(att, strains=(0.01,))))
    else:
        out.append("No path comparison (the comparison was computed without it).")
    diffs = []
    mu = prm.get("mu")
    if finite(mu) and abs(float(mu) - cfg.mu) > 1e-12:
        diffs.append(f"friction μ = {cfg.mu:g} (DEM) vs {float(mu):g} (model): the "
                     "sliding fraction and the stress ratio at which contacts slide differ by "
                     "construction")
    s11 = float(model.history["sigma11"].iloc[0]) if len(model.history) else math.nan
    if finite(s11):
        diffs.append(f"confining stress {cfg.confining_pressure:.4g} N/m (DEM) vs "
                     f"{-s11:.4g} N/m (model, −σ11 at the start): the mean normal contact "
                     "forces are set independently (f_initial on the model side), so fn_mean "
                     "is scored as a relative error")
    law = getattr(cfg, "contact_law", "rigid")
    if finite(prm.get("kn")) and finite(prm.get("f_initial")) and finite(prm.get("R")):
        scale = abs(float(prm["f_initial"])) / (float(prm["kn"]) * 2 * float(prm["R"]))
        diffs.append(f"contacts {law} (DEM) vs linear springs kn = {float(prm['kn']):.3g} N/m, "
                     f"kt = {float(prm.get('kt', math.nan)):.3g} N/m (model): the model's "
                     f"contact strain scale |f_initial|/(2R kn) = {100 * scale:.2f} % sets the "
                     "strain at which its contacts open, independently of the DEM's")
    if diffs:
        out.append("Differences of the two sides: " + "; ".join(diffs) + ".")
    out.append(cosserat_text(comparison.cosserat))
    st = comparison.scores
    if "status" in st:
        off = st[~st["status"].isin(["scored", "not scored"])].drop_duplicates("stage")
        if len(off):
            data = gather(comparison, dem_run, model)
            out.append("Stages not scored: " + "; ".join(
                f"stage {int(r['stage'])}, {why_not(data, int(r['stage']), r['status'])}"
                for _, r in off.iterrows()) + ".")
    return out


def _reference_text(ref) -> str:
    """One sentence: the RMS error against the DEM of the model with closures
    over the paper model's, before the peak, on the DEM's kinematics."""
    r = ref.ratios[(ref.ratios["model"] == "kinematic") & (ref.ratios["part"] == "pre-peak")]
    parts = [f"{MEASURE_LABELS.get(x['measure'], x['measure'])} "
             f"{num(x['error_ratio'], '.2f')}" for _, x in r.iterrows() if finite(x["error_ratio"])]
    return (f"With its closures ({', '.join(ref.closures)}), the model's RMS error against the "
            "DEM before the peak (on the DEM's kinematics) is, as a fraction of the paper "
            "model's with the same inputs: " + (", ".join(parts) or "not scored") + " (section 3).")
