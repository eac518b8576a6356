"""The report's figures of the stages: the stress ratio, the contact density
and the normal force by direction (the comparison's ``directions``), the void
ratio and the DEM's force chains."""

from __future__ import annotations

import numpy as np

from ..pairing import DENSITY_COLUMNS
from ..sources import DEFAULT_EXCLUDE, q_over_p
from .._angles import TWO_PI
from ._data import (DEM_COLOUR, MODE_COLOURS, MODEL_COLOUR, MODES, Data, finite, not_reached, pct,
                    stage_list)
from ._figures import _figure, _note, _settle_marks, _stage_marks
from ._snapshot_plot import MEAN_WIDTH, draw_disks, draw_force_chains, force_chains, width_legend

__all__ = ["fig_q_over_p", "fig_contact_density", "fig_normal_force", "fig_void_ratio",
           "fig_force_chains"]


def _dem_history(ax, data: Data, column: str, label: str, prefix: str) -> None:
    """A DEM history column against −ε22 (%), the paired snapshots marked."""
    h = data.run.history
    ax.plot(100 * -h["eps22"], h[column], "-", color=DEM_COLOUR, lw=1.2, label=label)
    ks = [(s, data.snaps[s]) for s in (1, 2, 3) if data.snaps[s] is not None]
    _stage_marks(ax, [100 * data.eps(k) for _, k in ks], [float(h[column].iloc[k]) for _, k in ks],
                 [f"{prefix}{s}" for s, _ in ks], DEM_COLOUR)


def _model_stage_marks(ax, data: Data, value, prefix: str) -> None:
    """The model's stages at their −ε22 (%), ``value(row)`` of the stage row;
    stage 3 (the band centre) at the onset strain of stage 2."""
    xs, ys, labs = [], [], []
    s2 = data.model_state(2)
    for s in (1, 2, 3):
        row = data.model_state(s)
        if row is None:
            continue
        x = -float(row["eps22"]) if s < 3 else (-float(s2["eps22"]) if s2 is not None else np.nan)
        xs.append(100 * x)
        ys.append(float(value(row)))
        labs.append(f"{prefix}{s}" + (" (band centre)" if s == 3 else ""))
    _stage_marks(ax, xs, ys, labs, MODEL_COLOUR)


def _dem_q_over_p(ax, data: Data) -> None:
    """The DEM's q/p against −ε22 (%): the history's boundary q/p, an average
    over each output interval, drawn at the interval's mid-strain (row 0,
    the hold, at its own); the interior Love–Weber q/p ± SE at each
    snapshot's instant (the path's); the stages at their rows' q/p."""
    h = data.run.history
    e = -h["eps22"].to_numpy(dtype=float) + 0.0
    mid = np.concatenate([e[:1], 0.5 * (e[:-1] + e[1:])])
    ax.plot(100 * mid, h["q_over_p"], "-", color="0.55", lw=1.0,
            label="boundary, average over each output interval (at its mid-strain)")
    path = data.comparison.path
    if len(path):
        ax.errorbar(100 * -path["eps22_boundary"].to_numpy(dtype=float), path["q_over_p_dem"],
                    yerr=path["q_over_p_dem_se"], fmt=".-", color=DEM_COLOUR, ms=4, lw=1.2,
                    capsize=0, label="interior, Love–Weber at each snapshot (± SE)")
    st = data.comparison.stages
    dem_rows = st[st["source"] == "dem"] if len(st) else st
    _stage_marks(ax, [100 * data.eps(int(k)) for k in dem_rows.get("snapshot", [])],
                 [float(v) for v in dem_rows.get("q_over_p", [])],
                 [f"stage {int(k)}" for k in dem_rows.get("stage", [])], DEM_COLOUR)


def _finish_strain_panels(fig, ax_d, ax_m, legend_loc: str) -> None:
    """The model's panel of a DEM | model pair against −ε22: title, labels,
    legend, grid; then the stage labels of both settled and the layout."""
    ax_m.set_title("model", fontsize=10)
    ax_m.set_xlabel("axial strain −ε22 (%)")
    ax_m.legend(fontsize=8, loc=legend_loc)
    ax_m.grid(alpha=0.3)
    ax_m.tick_params(labelleft=True)
    _settle_marks(ax_d, ax_m)
    fig.tight_layout()


def fig_q_over_p(data: Data):
    fig = _figure(11, 4.2)
    ax_d, ax_m = fig.subplots(1, 2, sharex=True, sharey=True)  # one strain range, one scale
    _dem_q_over_p(ax_d, data)
    band = data.comparison.band
    pk, pq = (band.peak_axial_strain, band.peak_q_over_p) if band is not None else (None, None)
    if finite(pk) and finite(pq):
        ax_d.plot([100 * pk], [pq], "v", color="0.4", ms=6, label=f"peak q/p = {pq:.3f}")
    # the note goes in the title, not over the data
    ax_d.set_title("DEM" + (f" ({stage_list(data.unreached)} not reached)" if data.unreached
                            else ""), fontsize=10)
    ax_d.set_xlabel("axial strain −ε22 (%)")
    ax_d.set_ylabel("q/p = (σ11 − σ22)/(−σ11 − σ22)  (–)")
    ax_d.legend(fontsize=8, loc="lower right")  # the DEM peaks early, at the upper left
    ax_d.grid(alpha=0.3)

    mh = data.model.history
    ax_m.plot(100 * -mh["eps22"], mh["q_over_p"], "-",
              color=MODEL_COLOUR, lw=1.2, label="model, homogeneous stage")
    _model_stage_marks(ax_m, data, lambda r: q_over_p(r["sigma11"], r["sigma22"]), "stage ")
    b = data.model.bifurcation or {}
    if finite(b.get("eps22")) and abs(float(b["eps22"]) - float(b.get("onset_eps22", np.nan))) > 1e-9:
        ax_m.axvline(-100 * float(b["eps22"]), color="0.5", ls=":", lw=1,
                     label=f"first bifurcation (θ = {float(b.get('theta_deg', np.nan)):.1f}°)")
    _finish_strain_panels(fig, ax_d, ax_m, "lower right")
    cap = ("Stress ratio q/p against the axial strain: DEM left (black: the interior's "
           "Love–Weber stress of each snapshot's own contacts, at its instant, ± SE, as the "
           "path and the stages use it; grey: the engineering stresses from the boundaries "
           "of the run history, each an average over the output interval before a snapshot, "
           "drawn at the interval's mid-strain), model right (σ11, σ22 of the homogeneous "
           "stage). "
           "Open circles: the stages. After its bifurcation the model's "
           "outside is rigid, so its stage 3 (the band-centre state) is drawn at the "
           "onset strain.")
    return fig, cap


def _closed(theta, r):
    return np.append(theta, theta[0] + TWO_PI), np.append(r, r[0])


def _rows(data: Data, stage: int, source: str):
    """The comparison's direction rows of one stage and side (None without)."""
    t = data.comparison.directions
    r = t[(t["stage"] == stage) & (t["source"] == source)] if len(t) else t
    return r if len(r) else None


def _mode_bars(ax, rows) -> float:
    """The density by mode stacked on the direction bins; the top bar's height."""
    theta = np.radians(rows["theta_deg"].to_numpy(dtype=float))
    width = np.radians(float(rows["bin_width_deg"].iloc[0]))
    bottom = np.zeros(theta.size)
    for m in MODES:
        v = rows[DENSITY_COLUMNS[m]].to_numpy(dtype=float)
        ax.bar(theta, v, width=width, bottom=bottom, color=MODE_COLOURS[m],
               edgecolor="0.35", linewidth=0.3, align="center")
        bottom = bottom + v
    return float(np.max(bottom)) if bottom.size else 0.0


def _stage_title(data: Data, side: str, stage: int) -> str:
    if side == "dem":
        k = data.snaps[stage]
        extra = ", band particles" if stage == 3 else ""
        return f"DEM stage {stage}: snapshot {k}, −ε22 = {pct(data.eps(k), 1)}{extra}"
    st = data.model_state(stage)
    if stage == 3:
        return f"model stage {stage}: band centre"
    return f"model stage {stage}: −ε22 = {pct(-float(st['eps22']), 1)}"


def _polar_style(ax):
    from matplotlib.ticker import MaxNLocator
    ax.set_thetagrids(range(0, 360, 45), fontsize=7)
    ax.yaxis.set_major_locator(MaxNLocator(4))
    ax.tick_params(axis="y", labelsize=6, labelcolor="0.2")
    ax.set_rlabel_position(22.5)
    ax.set_axisbelow(False)  # radial tick labels above the rose bars, on a light box
    for label in ax.get_yticklabels():
        label.set_bbox({"boxstyle": "round,pad=0.1", "facecolor": "white", "alpha": 0.7,
                        "edgecolor": "none"})


def _bins(data: Data) -> int:
    t = data.comparison.directions
    return int(round(360.0 / float(t["bin_width_deg"].iloc[0]))) if len(t) else 0


def _polar_grid():
    """A figure of 3 × 2 polar panels: a row per stage, DEM left, model right."""
    fig = _figure(8.5, 12.5)
    return fig, np.array([[fig.add_subplot(3, 2, 2 * r + c + 1, projection="polar")
                           for c in (0, 1)] for r in range(3)])


def fig_contact_density(data: Data):
    fig, axes = _polar_grid()
    for r, stage in enumerate((1, 2, 3)):
        ax_d, ax_m = axes[r]
        top = 0.0
        rows = _rows(data, stage, "dem")
        if data.snaps[stage] is None:
            _note(ax_d, not_reached(data, stage))
        elif rows is not None:
            top = max(top, _mode_bars(ax_d, rows))
            ax_d.set_title(_stage_title(data, "dem", stage) + f"\nZ = {rows['Z'].iloc[0]:.2f}",
                           fontsize=8)
        rows = _rows(data, stage, "model")
        if rows is None:
            _note(ax_m, f"model stage {stage}: no stage table")
        else:
            top = max(top, _mode_bars(ax_m, rows))
            ax_m.set_title(_stage_title(data, "model", stage)
                           + f"\nZ = ∫Φ dθ = {rows['Z'].iloc[0]:.2f}", fontsize=8)
        for ax in (ax_d, ax_m):
            if ax.axison:
                ax.set_ylim(0, 1.08 * top if top > 0 else 1)
                _polar_style(ax)
    from matplotlib.patches import Patch
    bins = _bins(data)
    fig.legend([Patch(facecolor=MODE_COLOURS[m], edgecolor="0.35") for m in MODES],
               ["MS (sticking / microslip)", "GS+ (gross slip, Δu_t > 0 / f_t > 0)",
                "GS− (gross slip, < 0)"], loc="lower center", ncol=3, fontsize=8)
    fig.suptitle("contact density by mode (contacts per particle per rad; θ from x1, "
                 "counter-clockwise; x2 = compression axis at 90°)\nleft: DEM, right: model; "
                 f"{bins} bins of {360 / max(bins, 1):g}°, same radial scale in each row",
                 fontsize=9)
    fig.tight_layout(rect=(0, 0.03, 1, 0.95))
    cap = ("Contact density by direction and mode, Φ(θ) with ∫Φ dθ = Z, stacked by mode: "
           "DEM left (disk–disk contacts with f_n < 0 counted from both particles, the region "
           f"compare measures: {DEFAULT_EXCLUDE:g} mean diameters of boundary layer excluded; "
           "stage 3 the band particles), model right (its density of active contacts binned "
           "on the same bins). The radial scale is shared by the two panels of a stage.")
    return fig, cap


def _force_panel(ax, rows, colour, title: str) -> None:
    th = np.radians(rows["theta_deg"].to_numpy(dtype=float))
    fn = rows["fn_mean"].to_numpy(dtype=float) / 1e3
    t, v = _closed(th, fn)
    ax.plot(t, v, "-", color=colour, lw=1.3)
    ax.fill(t, np.nan_to_num(v), color=colour, alpha=0.12)
    vmax = np.nanmax(fn) if np.any(np.isfinite(fn)) else np.nan
    ax.set_title(f"{title}\nmean |f_n| per bin (kN), max {vmax:.2f} kN", fontsize=8)
    ax.set_ylim(0, 1.1 * vmax if np.isfinite(vmax) and vmax > 0 else 1)
    _polar_style(ax)


def fig_normal_force(data: Data):
    fig, axes = _polar_grid()
    for r, stage in enumerate((1, 2, 3)):
        ax_d, ax_m = axes[r]
        rows = _rows(data, stage, "dem")
        if data.snaps[stage] is None:
            _note(ax_d, not_reached(data, stage))
        elif rows is not None:
            _force_panel(ax_d, rows, DEM_COLOUR, _stage_title(data, "dem", stage))
        rows = _rows(data, stage, "model")
        if rows is None:
            _note(ax_m, f"model stage {stage}: no stage table")
        else:
            _force_panel(ax_m, rows, MODEL_COLOUR, _stage_title(data, "model", stage))
    fig.suptitle("mean normal contact force |f̄_n(θ)| in kN per unit thickness (θ from x1, "
                 "counter-clockwise)\nleft: DEM, right: model (each panel its own radial "
                 "scale)", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    cap = ("Normal contact force by direction, the same estimator on both sides: the mean "
           f"|f_n| of the contacts in each of the {_bins(data)} direction bins, DEM left (both "
           "sides of a contact counted, the same region as the density), model right (its "
           "contact law's |f_n(θ)| weighted by Φ over the bin; empty where no direction of the "
           "bin carries contacts). The scales differ: the model's forces are set by f_initial "
           "and kn, the DEM's by the confining pressure.")
    return fig, cap


def fig_void_ratio(data: Data):
    fig = _figure(11, 4.2)
    ax_d, ax_m = fig.subplots(1, 2, sharex=True, sharey=True)  # one strain range, one scale
    _dem_history(ax_d, data, "void_fraction",
                 "ν of the specimen (history: 1 − Σπr²/specimen area)", "")
    st = data.comparison.stages
    dem_rows = st[st["source"] == "dem"] if "source" in st else st.iloc[0:0]
    xs, ys = [], []
    for _, row in dem_rows.iterrows():
        k = data.snaps.get(int(row["stage"]))
        if k is not None and finite(row.get("nu")):
            xs.append(100 * data.eps(k))
            ys.append(float(row["nu"]))
    if xs:
        ax_d.plot(xs, ys, "s", color="#2471a3", ms=6, mfc="none", mew=1.5,
                  label="ν (nominal, 1 − Σπr²/ΣA_cell; interior power cells, stage 3 the "
                        "band; scored)")
    ax_d.set_title("DEM" + (f" ({stage_list(data.unreached)} not reached)" if data.unreached
                            else ""), fontsize=10)
    ax_d.set_xlabel("axial strain −ε22 (%)")
    ax_d.set_ylabel("void ratio ν = void area / total area  (–)")
    ax_d.legend(fontsize=7, loc="lower right")
    ax_d.grid(alpha=0.3)

    mh = data.model.history
    ax_m.plot(100 * -mh["eps22"], mh["nu"], "-", color=MODEL_COLOUR, lw=1.2,
              label="model, homogeneous stage")
    _model_stage_marks(ax_m, data, lambda r: r["nu"], "")
    _finish_strain_panels(fig, ax_d, ax_m, "upper right")
    cap = ("Void ratio ν (the paper's: void area over total area, a porosity, not e = "
           "V_v/V_s) against the axial strain: DEM left (the history's specimen value, which "
           "includes the looser boundary layer; squares: the interior tessellation value "
           "that is scored), model right (the homogeneous stage; stage 3 is the band centre, "
           "drawn at the onset strain).")
    return fig, cap


def fig_force_chains(data: Data):
    """The DEM's force chains at each paired stage (its snapshot), one panel
    each (:func:`compare.report._snapshot_plot.draw_force_chains`)."""
    fig = _figure(13.5, 8.5)
    axes = fig.subplots(1, 3)
    for ax, stage in zip(axes, (1, 2, 3)):
        k = data.snaps[stage]
        if k is None:
            _note(ax, not_reached(data, stage), 8)
            continue
        s = data.snapshot(k)
        P = s.particles
        chains = force_chains(s)
        draw_disks(ax, P[["x", "y"]].to_numpy(), P["r"].to_numpy(), face="0.93")
        draw_force_chains(ax, chains)
        for key in ("y_bottom", "y_top"):
            if key in s.boundary:
                ax.axhline(float(s.boundary[key]), color="0.4", lw=2)
        width_legend(ax, chains, loc="upper center", bbox_to_anchor=(0.5, -0.07), ncol=2)
        ax.set_xlabel("x1 (m)", fontsize=8)
        ax.set_ylabel("x2 (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(f"DEM stage {stage}: snapshot {k}, −ε22 = {pct(data.eps(k), 1)}\n"
                     f"{chains.fn.size} disk–disk contacts, ⟨|f_n|⟩ = {chains.mean:.0f} N",
                     fontsize=8)
    fig.suptitle("DEM force chains at the three stages: segments between centres, width ∝ "
                 f"|f_n|/⟨|f_n|⟩ (a contact with its snapshot's mean |f_n| is {MEAN_WIDTH:g} pt "
                 "wide)", fontsize=9)
    fig.tight_layout(rect=(0, 0.07, 1, 0.96))
    cap = ("DEM force chains at the snapshots paired with the model's stages 1–3: every "
           "disk–disk contact in compression drawn as a segment between the two centres, line "
           "width proportional to |f_n|/⟨|f_n|⟩ (the mean over that snapshot's contacts, so "
           "the panels show where the force goes, not how large it is: the legends give each "
           "snapshot's scale in N per unit thickness); the disks in grey (stage 3: the whole "
           "specimen, not only the band particles), the platens as horizontal lines. The "
           "membrane loads are not drawn. The model has no counterpart (a continuum).")
    return fig, cap
