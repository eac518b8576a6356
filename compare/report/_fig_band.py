"""The report's band figures: the band thickness, the rotations across the
band (the comparison's ``rotation``) and the Cosserat fields across it (its
``band_profiles`` and ``cosserat``, :func:`plot_band_profiles`)."""

from __future__ import annotations

import numpy as np
import pandas as pd

import continuum

from ..pairing import CosseratSummary, ModelCosseratSide, like_for_like_label
from ._data import DEM_COLOUR, MODEL_COLOUR, Data, finite, not_reached, num, pct
from ._figures import _figure, _note
from ._snapshot_plot import draw_disks

__all__ = ["fig_band_thickness", "fig_rotation", "fig_band_profiles", "plot_band_profiles"]


def fig_band_thickness(data: Data):
    fig = _figure(11, 4.2)
    ax_d, ax_m = fig.subplots(1, 2, sharey=True)
    bd = data.comparison.band.to_dict() if data.comparison.band is not None else {}
    wins = bd.get("windows") or []
    thr = float(bd.get("localisation_onset", 2.0))
    if wins:
        e = np.array([100 * float(w["eps_from"]) + 0.0 for w in wins])
        t = np.array([float(w["thickness_d"]) if finite(w["thickness_d"]) else np.nan
                      for w in wins])
        loc = np.array([float(w["localisation"]) >= thr for w in wins])
        ax_d.plot(e, t, "-", color="0.6", lw=0.8)
        ax_d.plot(e[loc], t[loc], "o", color=DEM_COLOUR, ms=5,
                  label=f"window, localisation ratio ≥ {thr:g}")
        ax_d.plot(e[~loc], t[~loc], "o", mfc="white", mec=DEM_COLOUR, ms=5,
                  label=f"window, ratio < {thr:g}")
        on = bd.get("onset")
        if on:
            ax_d.axvspan(100 * float(on["eps_from"]), 100 * float(on["eps_to"]), color="orange",
                         alpha=0.3, label="onset window (stage 2)")
    else:
        ax_d.text(0.5, 0.6, "no strain windows (the run is shorter than one window)",
                  ha="center", transform=ax_d.transAxes, fontsize=8, color="0.3")
        h = data.run.history
        if len(h):
            ax_d.set_xlim(0, max(100 * float(-h["eps22"].min()), 1e-3))
    b = bd.get("band") or {}
    styles = (("thickness_d", "after-peak band, FWHM", "--"),
              ("thickness_erf_d", "after-peak band, erf fit", ":"),
              ("thickness_windows_median_d", "median of the windows after the peak", "-."))
    for key, lab, ls in styles:
        v = b.get(key)
        if finite(v) and float(v) > 0:
            ax_d.axhline(float(v), color="#2471a3", ls=ls, lw=1.2, label=f"{lab}: {float(v):.1f} d")
    ax_d.set_xlabel("axial strain −ε22 at the window start (%)")
    ax_d.set_ylabel("band thickness / mean particle diameter  (–)")
    ax_d.set_title("DEM: FWHM of the incremental shear strain across the band, per "
                   f"{100 * float(bd.get('window', np.nan)):g} % window", fontsize=9)
    if data.snaps[2] is None:
        ax_d.text(0.5, 0.52, "no localisation onset: stage 2 not reached", ha="center",
                  transform=ax_d.transAxes, fontsize=8, color="0.3")

    mb = data.model.band
    if len(mb):
        continuum.fig5_thickness(data.model, ax=ax_m)  # the model's curve and the paper's 4–5 d
        ax_m.lines[0].set(color=MODEL_COLOUR, lw=1.3)
        cap_d = (data.model.settings or {}).get("max_thickness_d")
        if finite(cap_d):
            ax_m.axhline(float(cap_d), color="0.6", ls=":", lw=1, label=f"cap {float(cap_d):g} d")
        last = mb["thickness_d"].dropna()
        if len(last):
            ax_m.plot([mb.loc[last.index[-1], "shear"]], [last.iloc[-1]], "x",
                      color=MODEL_COLOUR, ms=7,
                      label=f"last band mode, Γ = {float(mb.loc[last.index[-1], 'shear']):.3f}")
    else:
        _note(ax_m, "the model has no band stage (no bifurcation)")
    med = b.get("thickness_windows_median_d")
    if ax_m.axison and finite(med):
        ax_m.axhline(float(med), color="#2471a3", ls="-.", lw=1, label="DEM window median")
    if ax_m.axison:
        ax_m.set_xlabel("band-centre shear strain Γ = du_t/dy since the bifurcation (–)")
        ax_m.set_title("model: band thickness vs band shear", fontsize=9)
        ax_m.tick_params(labelleft=True)
    ax_d.set_yscale("log")
    vals = [float(w["thickness_d"]) for w in wins if finite(w["thickness_d"])]
    vals += [float(v) for v in (mb["thickness_d"] if len(mb) else []) if finite(v)]
    vals += [float(b[k]) for k, _, _ in styles if finite(b.get(k))]
    vals = [v for v in vals if v > 0] or [1.0, 10.0]
    lo, hi = 0.7 * min(vals), 1.4 * max(vals)
    from matplotlib.ticker import FixedLocator, FormatStrFormatter, NullFormatter
    ticks = [t for t in (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200) if lo <= t <= hi]
    ax_d.set_ylim(lo, hi)
    ax_d.yaxis.set_major_locator(FixedLocator(ticks))
    ax_d.yaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax_d.yaxis.set_minor_formatter(NullFormatter())
    for ax, where in ((ax_d, "best"), (ax_m, "lower left")):
        if ax.axison:
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=7, loc=where)
    fig.tight_layout()
    cap = ("Band thickness in mean particle diameters (log scale): DEM left, per window of "
           "axial strain (FWHM of a Gaussian fitted to the incremental shear strain across "
           "the band; filled where the band stands out from the shuffled field), with the "
           "values of the band accumulated after the peak (blue lines); model right, against "
           "its band-centre shear (an engineering shear Γ; the DEM pairs stage 3 at the tensor "
           "shear γ of the model's centre strain since the bifurcation, ½√(Γ² + δ²) with the "
           "band's dilation δ).")
    return fig, cap


def fig_rotation(data: Data):
    fig = _figure(13.5, 5.6)
    gs = fig.add_gridspec(1, 3, width_ratios=[1.0, 1.15, 1.15])
    ax_map, ax_dp, ax_m = (fig.add_subplot(gs[i]) for i in range(3))
    k2, k3 = data.snaps[2], data.snaps[3]
    if k2 is None or k3 is None:
        msg = not_reached(data, 2 if k2 is None else 3) + "\n(no onset → stage 3 rotations)"
        _note(ax_map, msg, 8)
        _note(ax_dp, msg, 8)
    else:
        rot = data.comparison.rotation
        assert rot is not None                  # measured when stages 2 and 3 are reached
        s1 = data.snapshot(k3)
        ids = rot.disks["id"].to_numpy()
        rel = rot.disks["theta_rel"].to_numpy(dtype=float)
        p1 = s1.particles.set_index("id").loc[ids]
        xy, r = p1[["x", "y"]].to_numpy(), p1["r"].to_numpy()
        lim = float(np.nanpercentile(np.abs(rel), 95)) if np.any(np.isfinite(rel)) else 1.0
        lim = lim if lim > 0 else 1.0
        ec = draw_disks(ax_map, xy, r, rel, "coolwarm", -lim, lim)
        cb = fig.colorbar(ec, ax=ax_map, fraction=0.05, pad=0.02)
        cb.set_label("θ_p − ω (rad, ccw > 0)", fontsize=8)
        cb.ax.tick_params(labelsize=7)
        ax_map.set_xlabel("x1 (m)")
        ax_map.set_ylabel("x2 (m)")
        ax_map.tick_params(labelsize=7)
        ax_map.set_title(f"DEM: particle rotation θ_p − local continuum rotation ω\n"
                         f"snapshots {k2} → {k3} "
                         f"(onset → stage 3, −ε22 {pct(data.eps(k2), 1)} → "
                         f"{pct(data.eps(k3), 1)})\ncolour scale ±95th percentile of |·|",
                         fontsize=8)
        st = rot.strips
        if data.band is not None and len(st):
            for f, lab, c, style in (
                    ("theta_rel_abs", "mean |θ_p − ω|", "#2471a3", "o-"),
                    ("theta_p", "mean particle rotation θ_p (signed)", "0.35", "s-"),
                    ("omega", "mean continuum rotation ω = ½(F21 − F12)", "#27ae60", "^--")):
                ax_dp.errorbar(st["xi_d"], st[f], yerr=st[f + "_se"], fmt=style, color=c, ms=3.5,
                               lw=1, capsize=0, label=lab)
            if finite(data.band.thickness_d):
                hw = 0.5 * data.band.thickness_d
                ax_dp.axvspan(-hw, hw, color="0.9",
                              label=f"band FWHM {data.band.thickness_d:.1f} d")
            ax_dp.axhline(0, color="0.6", lw=0.5)
            ax_dp.set_xlabel("distance across the DEM band (ξ − ξ0)/d  (–)")
            ax_dp.set_ylabel(f"rotation, mean over {rot.strip_d:g} d strips (rad, ccw > 0)")
            ax_dp.set_title(f"DEM: rotations across the band, onset → stage 3\n(band at "
                            f"β = {data.band.beta_deg:.0f}° from x1, as scanned after the peak)",
                            fontsize=8)
            ax_dp.legend(fontsize=7, loc="best")
            ax_dp.grid(alpha=0.3)
        else:
            _note(ax_dp, "no DEM band analysis")
    p = data.model.profiles
    if len(p):
        last = p[p["increment"] == p["increment"].max()]
        continuum.fig9_rotation(data.model, ax=ax_m)  # the model's profile, its axes
        ax_m.lines[0].set(color=MODEL_COLOUR, lw=1.3,
                          label="particle rotation θ_p (the paper's Cosserat ω)")
        D = float(last["thickness_d"].iloc[0])
        note = ""
        if not finite(D) and len(data.model.band):
            fin = data.model.band["thickness_d"].dropna()
            if len(fin):
                D = float(fin.iloc[-1])
                note = ", the last band mode's"
        if finite(D):
            ax_m.axvspan(-0.5 * D, 0.5 * D, color="0.85",
                         label=f"band thickness {D:.2f} d{note}")
        ax_m.axhline(0, color="0.6", lw=0.5)
        ang = (data.model.bifurcation or {}).get("band_angle_deg")
        ax_m.set_title(f"model: rotation across its band (θb = {num(ang, '.0f')}° from x1)\n"
                       f"at band shear Γ = {float(last['shear'].iloc[0]):.3f} (last profile)",
                       fontsize=8)
        ax_m.set_xlabel("y / particle diameter, across the band (–)")
        ax_m.set_ylabel("particle rotation since the bifurcation θ_p (rad, ccw > 0)")
        ax_m.legend(fontsize=7, loc="upper left")
        ax_m.grid(alpha=0.3)
    else:
        _note(ax_m, "the model has no band profiles (no band stage)")
    fig.tight_layout()
    rot = data.comparison.rotation
    strip, min_disks, segment = ((rot.strip_d, rot.min_disks, rot.segment_d) if rot is not None
                                 else (np.nan, 0, np.nan))
    cap = ("Rotations. Left: each DEM disk's rotation θ_p from the onset (stage 2) to stage 3 "
           "minus the local continuum rotation ω = ½(F21 − F12) of the best-fit deformation of its "
           "neighbourhood (Falk & Langer), drawn on the disks at stage 3. Middle: the "
           f"magnitude of that relative rotation, the disks' rotation and the continuum "
           f"rotation averaged over {strip:g} d strips parallel to the DEM band (positions "
           "and band line of the band scanned after the peak; interior disks; strips with at "
           f"least {min_disks} disks; bars ± one standard error over "
           f"{segment:g} d segments along the band). Right: the model's particle rotation θ_p (its Cosserat rotation, "
           "the paper's ω) across its band at the last stored increment. Bands of conjugate orientation (β and 180° − β) rotate in "
           "opposite senses.")
    return fig, cap


def fig_band_profiles(data: Data):
    """The Cosserat fields across the band (:func:`compare.plot_band_profiles`
    of the comparison's ``band_profiles``), or a note saying why there are none."""
    cos = data.comparison.cosserat
    df = data.comparison.band_profiles
    if cos.summary is None or not len(df):
        fig = _figure(8.0, 2.5)
        _note(fig.add_subplot(1, 1, 1), "No Cosserat profiles across the band: "
              + str(cos.why or "not computed"))
        return fig, "No DEM band to profile (see the note)."
    summ = cos.summary
    dem_s, mod_s = summ.dem, summ.model
    couple = summ.couple_stress.model
    right = (f"the model's last band profile (right, band shear Γ = "
             f"{num(mod_s.band_shear, '.3g')})" if mod_s else
             "no model profile (right: the model has no band stage)")
    model_b = (f"model profile {num(mod_s.modulus_roll, '.3g')} N·m (rolling), the model's (2.14) "
               f"value {num(mod_s.modulus_2_14_roll, '.3g')} N·m (rolling part; total "
               f"{num(mod_s.modulus_2_14, '.3g')}), " if mod_s else "")
    cap = (f"Profiles across the band against ξ (mean diameters from the band centre), in strips "
           f"1 d wide: DEM (left, ±1 SE over 10 d segments along the band) over snapshots "
           f"{cos.k0} → {cos.k1} ({cos.interval}; rolling moments "
           f"{dem_s.rolling}), {right}. u_t, γ, θ_p, ω and θ_p − ω over the interval; "
           "κ = ∂θ_p/∂ξ by a least-squares line over ±1.5 d; ν, σ and the couple stress at its end. "
           "Couple stress: the DEM's m = Σ l (M + l×f)/A is the whole moment of the contacts about "
           "the disk centre, whose force part has the opposite sign of the paper's (1.2) "
           "(docs/ERRATA.md (b)); the model's is μ of (2.14) with the paper's sign; the rolling parts "
           "(m_roll, dashed) are like for like. Cosserat modulus B = m_n/κ (least squares over the "
           f"strips): DEM {num(dem_s.modulus_roll, '.3g')} ± {num(dem_s.modulus_roll_se, '.2g')} "
           f"N·m (rolling part; total {num(dem_s.modulus, '.3g')} ± "
           f"{num(dem_s.modulus_se, '.2g')}), {model_b}the model's (2.14) rolling modulus at the "
           f"DEM's state {num(couple.modulus_roll_at_z, '.3g')} N·m (N = Z; "
           f"{num(couple.modulus_roll_at_n, '.3g')} with N(ν)); "
           f"{like_for_like_label(summ.couple_stress)}.")
    return plot_band_profiles(df, summ), cap


_PANELS = (("u_t", ("u_t",), "m"), ("shear strain γ", ("gamma",), "—"),
           ("rotation", ("theta_p", "omega", "theta_rel"), "rad"),
           ("curvature κ", ("kappa",), "rad/m"), ("ν (nominal)", ("nu",), "—"),
           ("normal stress", ("sigma11", "sigma22"), "N/m"),
           ("shear stress", ("sigma12", "sigma21", "sigma_anti"), "N/m"),
           ("couple stress", ("m1", "m2", "m1_roll", "m2_roll"), "N"))


#: legend labels of the profile panels: symbols and words, never the column names
_LABELS = {"theta_p": "θ_p (particle rotation)", "omega": "ω (continuum rotation)",
           "theta_rel": "θ_p − ω", "sigma11": "σ11", "sigma22": "σ22", "sigma12": "σ12",
           "sigma21": "σ21", "sigma_anti": "½(σ12 − σ21)"}
#: legend labels of the couple-stress panel: which couple stress each side shows
_COUPLE_LABELS = {"dem": {"m1": "m1 = Σ l1(M + l×f)/A", "m2": "m2 (whole moment about the centre)",
                          "m1_roll": "m1_roll = Σ l1 M/A", "m2_roll": "m2_roll (rolling part)"},
                  "model": {"m1": "μ1 of (2.14)", "m2": "μ2 of (2.14) (the paper's sign)",
                            "m1_roll": "μ1 rolling part (k_MS, k_GS)",
                            "m2_roll": "μ2 rolling part"}}


def plot_band_profiles(df: pd.DataFrame, summary: CosseratSummary | None = None):
    """A matplotlib Figure (Agg canvas, pyplot untouched) of
    :func:`compare.cosserat_comparison`'s DataFrame: one row per quantity, the DEM
    (with ±SE bars) on the left and the model on the right, against ξ in
    mean diameters (the model's column empty without a band stage);
    ``summary`` (a :class:`compare.CosseratSummary`) adds the moduli to the column titles.  The
    couple-stress panels say which couple stress is shown: the DEM's m is
    the whole moment about the disk centre (its force part has the opposite
    sign of the paper's (1.2)), the model's is (2.14)'s μ; the rolling parts
    are like for like."""
    fig = _figure(10, 2.1 * len(_PANELS))
    axes = fig.subplots(len(_PANELS), 2, sharex="col")
    for col, source in enumerate(("dem", "model")):
        part = df[df["source"] == source]
        for row, (title, names, unit) in enumerate(_PANELS):
            ax = axes[row, col]
            if not len(part):
                ax.set_axis_off()  # no band stage: the title says so
                continue
            for name in names:
                style = "--" if name.endswith("_roll") or name in ("omega", "sigma_anti") else "-"
                label = _COUPLE_LABELS[source].get(name, _LABELS.get(name, name))
                if source == "dem":
                    ax.errorbar(part["xi_d"], part[name], yerr=part[name + "_se"], fmt="o" + style,
                                ms=2.5, lw=1, capsize=0, label=label)
                else:
                    ax.plot(part["xi_d"], part[name], style, lw=1.2, label=label)
            ax.axvline(0.0, color="0.8", lw=0.6)
            ax.set_ylabel(f"{title} ({unit})", fontsize=8)
            ax.tick_params(labelsize=7)
            if len(names) > 1:
                ax.legend(fontsize=6, loc="best")
        axes[-1, col].set_xlabel("ξ (mean diameters from the band centre)", fontsize=8)
        head = "DEM" if source == "dem" else "model"
        s = None if summary is None else summary.dem if source == "dem" else summary.model
        if s is not None:
            head += (f" (β = {num(s.beta_deg, '.0f')}°, shear sense {num(s.shear_sense, '+.0f')})"
                     f"  B = m_n/κ = {num(s.modulus, '.3g')} N·m (roll {num(s.modulus_roll, '.3g')})")
            if isinstance(s, ModelCosseratSide):
                head += f"\n(2.14): {num(s.modulus_2_14, '.3g')} N·m (roll {num(s.modulus_2_14_roll, '.3g')})"
        elif source == "model":
            head += ": no band stage, no profiles"
            if summary is not None:
                c = summary.couple_stress.model
                head += (f"\n(2.14) rolling modulus at the DEM's state: "
                         f"{num(c.modulus_roll_at_z, '.3g')} N·m (N = Z)")
        axes[0, col].set_title(head, fontsize=8)
    fig.tight_layout()
    return fig
