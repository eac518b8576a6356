"""The figures of the report, each drawn on a :class:`matplotlib.figure.Figure`
with the Agg canvas (pyplot's state and the caller's backend are untouched);
each ``fig_*`` returns (figure, caption)."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

import continuum

from .._angles import TWO_PI
from ..measures._cosserat import like_for_like_label, plot_band_profiles
from ..measures._fabric import direction_density
from ..measures._strain import snapshot_strain
from ..sources._region import DEFAULT_EXCLUDE, region_mask
from ..sources._samples import dem_sample, q_over_p
from ._data import (DEM_COLOUR, MODE_COLOURS, MODEL_COLOUR, MODES, Data, finite, not_reached,
                    num, pct, stage_list)
from ._snapshot_plot import MEAN_WIDTH, draw_disks, draw_force_chains, force_chains, width_legend

__all__ = ["png", "render", "save_figure", "FIGURE_FORMATS", "fig_q_over_p",
           "fig_contact_density", "fig_normal_force", "fig_void_ratio", "fig_band_thickness", "fig_rotation", "fig_force_chains", "fig_band_profiles"]


def _figure(w: float, h: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h))
    FigureCanvasAgg(fig)
    return fig


def render(fig, dpi: int, formats=("png",)) -> dict[str, bytes]:
    """``fig`` in each of ``formats`` (matplotlib's names: "png", "svg"), at
    ``dpi`` (PNG); the figure is cleared afterwards.  An SVG carries no
    date, so the same figure gives the same file."""
    out = {}
    for fmt in formats:
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=dpi, metadata={"Date": None} if fmt == "svg" else None)
        out[fmt] = buf.getvalue()
    fig.clear()
    return out


def png(fig, dpi: int) -> bytes:
    """``fig`` as PNG bytes (:func:`render`)."""
    return render(fig, dpi)["png"]


#: the files a figure may be saved as by :func:`save_figure` (the default:
#: both; the report's ``[compare] figure_files``)
FIGURE_FORMATS = ("png", "svg")


def save_figure(fig, directory, name: str, dpi: int, formats=FIGURE_FORMATS) -> bytes:
    """Write ``fig`` as ``directory/name.<fmt>`` for each of ``formats`` (a
    subset of :data:`FIGURE_FORMATS`; the directory is made when a file is
    written) and return the PNG's bytes, the same as the PNG file's.  The
    figure is drawn once per format: the PNG always (it is returned), the
    SVG only when asked for."""
    files = render(fig, dpi, ("png",) + tuple(f for f in formats if f != "png"))
    directory = Path(directory)
    if formats:
        directory.mkdir(parents=True, exist_ok=True)
    for fmt in formats:
        (directory / f"{name}.{fmt}").write_bytes(files[fmt])
    return files["png"]


def _note(ax, text: str, fontsize: float = 9) -> None:
    """Replace a panel by a statement (a stage not reached, no data)."""
    ax.set_axis_off()
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes,
            fontsize=fontsize, wrap=True, color="0.25",
            bbox={"boxstyle": "round", "facecolor": "0.95", "edgecolor": "0.7"})


#: fraction of the y range kept free above and below a stage mark for its marker and label
_MARK_ROOM = 0.12


_MARK_GID = "stage-mark"  # the gid of the stage labels of :func:`_stage_marks`


def _settle_marks(*axes) -> None:
    """Put the stage labels of ``axes`` left of their points in the right third
    of the final x range and right of them elsewhere (a shared x range is
    final only when every panel is drawn)."""
    for ax in axes:
        x0, x1 = ax.get_xlim()
        for a in ax.texts:
            if a.get_gid() == _MARK_GID:
                left = a.xy[0] > x0 + 0.67 * (x1 - x0)
                a.xyann = (-7 if left else 5, a.xyann[1])
                a.set_ha("right" if left else "left")


def _stage_marks(ax, xs, ys, labels, colour, marker="o") -> None:
    """Open markers with labels inside the panel's frame: a label left of its
    point in the right third of the panel's strain range, right of it
    elsewhere; of two points at the same strain (the model's stages 2 and 3)
    the lower one's label goes below, the upper one's above, a lone point's
    near the top below; the data limits grow by :data:`_MARK_ROOM` of the
    range above and below each point, so that its marker and label stay
    inside the frame."""
    pts = [(x, y, lab) for x, y, lab in zip(xs, ys, labels) if finite(x) and finite(y)]
    if not pts:
        return
    # the curve is drawn first: its x range decides where a label fits
    xmax = max(abs(ax.get_xlim()[1]), max(abs(x) for x, _, _ in pts)) or 1.0
    y0, y1 = ax.get_ylim()
    room_y = _MARK_ROOM * (y1 - y0)
    for x, y, lab in pts:  # three stages at most
        ax.plot([x], [y], marker=marker, ms=7, mfc="white", mec=colour, mew=1.5, ls="none",
                zorder=5)
        twins = [q for q in pts if q[2] != lab and abs(q[0] - x) < 1e-3 * xmax + 1e-12]
        below = any(q[1] > y for q in twins) or (not twins and y > y1 - room_y)
        left = x > 0.67 * xmax
        a = ax.annotate(lab, (x, y), textcoords="offset points", fontsize=8, color=colour,
                        xytext=(-7 if left else 5, -13 if below else 6),
                        ha="right" if left else "left", annotation_clip=True)
        a.set_gid(_MARK_GID)
        # room in the data limits, not fixed limits: autoscaling stays on for what
        # is drawn later (a shared axis' other panel)
        ax.update_datalim([(x, y - room_y), (x, y + room_y)])
    ax.autoscale_view()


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


def fig_q_over_p(data: Data):
    fig = _figure(11, 4.2)
    ax_d, ax_m = fig.subplots(1, 2, sharex=True, sharey=True)  # one strain range, one scale
    _dem_q_over_p(ax_d, data)
    pk = (data.comparison.band or {}).get("peak_axial_strain")
    pq = (data.comparison.band or {}).get("peak_q_over_p")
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
    ax_m.plot(100 * -mh["eps22"], q_over_p(mh["sigma11"], mh["sigma22"]), "-",
              color=MODEL_COLOUR, lw=1.2, label="model, homogeneous stage")
    _model_stage_marks(ax_m, data, lambda r: q_over_p(r["sigma11"], r["sigma22"]), "stage ")
    b = data.model.bifurcation or {}
    if finite(b.get("eps22")) and abs(float(b["eps22"]) - float(b.get("onset_eps22", np.nan))) > 1e-9:
        ax_m.axvline(-100 * float(b["eps22"]), color="0.5", ls=":", lw=1,
                     label=f"first bifurcation (θ = {float(b.get('theta_deg', np.nan)):.1f}°)")
    ax_m.set_title("model", fontsize=10)
    ax_m.set_xlabel("axial strain −ε22 (%)")
    ax_m.legend(fontsize=8, loc="lower right")
    ax_m.grid(alpha=0.3)
    ax_m.tick_params(labelleft=True)
    _settle_marks(ax_d, ax_m)
    fig.tight_layout()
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


def _dem_mean_fn(snapshot, particles, bins: int):
    """Mean |f_n| (N) of the contact sides of the region in each direction
    bin (the bins of :func:`compare.direction_density`); NaN where empty."""
    sides = dem_sample(snapshot, particles)
    width = TWO_PI / bins
    centres = width * np.arange(bins)
    k = np.floor((sides.theta + 0.5 * width) / width).astype(np.int64) % bins
    cnt = np.bincount(k, minlength=bins)
    tot = np.bincount(k, weights=np.abs(sides.fn), minlength=bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)
    return centres, mean


def _on_grid(sample, values):
    """A model sample's values on its whole uniform grid, closed over 2π,
    NaN at the directions without contact (gaps in a line plot)."""
    k = int(round(TWO_PI / np.min(np.diff(sample.theta)))) if sample.n_sides > 1 else 1
    full = np.full(k, np.nan)
    full[np.round(sample.theta / (TWO_PI / k) - 0.5).astype(int) % k] = values
    return _closed((np.arange(k) + 0.5) * TWO_PI / k, full)


def _closed(theta, r):
    return np.append(theta, theta[0] + TWO_PI), np.append(r, r[0])


def _mode_bars(ax, dd) -> float:
    bottom = np.zeros(dd.theta.size)
    for m in MODES:
        v = dd.by_mode.get(m)
        if v is None:
            continue
        ax.bar(dd.theta, v, width=dd.bin_width, bottom=bottom, color=MODE_COLOURS[m],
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


def fig_contact_density(data: Data, bins: int):
    fig = _figure(8.5, 12.5)
    axes = np.array([[fig.add_subplot(3, 2, 2 * r + c + 1, projection="polar") for c in (0, 1)]
                     for r in range(3)])
    for r, stage in enumerate((1, 2, 3)):
        ax_d, ax_m = axes[r]
        top = 0.0
        if data.snaps[stage] is None:
            _note(ax_d, not_reached(data, stage))
        else:
            dd = direction_density(dem_sample(data.snapshot(data.snaps[stage]),
                                              data.region(stage)), bins, by_mode=True)
            top = max(top, _mode_bars(ax_d, dd))
            ax_d.set_title(_stage_title(data, "dem", stage) + f"\nZ = {dd.Z:.2f}", fontsize=8)
        ms = data.model_sample(stage)
        if ms is None:
            _note(ax_m, f"model stage {stage}: no stage table")
        else:
            mm = direction_density(ms, bins, by_mode=True)
            top = max(top, _mode_bars(ax_m, mm))
            ax_m.set_title(_stage_title(data, "model", stage) + f"\nZ = ∫Φ dθ = {mm.Z:.2f}",
                           fontsize=8)
        for ax in (ax_d, ax_m):
            if ax.axison:
                ax.set_ylim(0, 1.08 * top if top > 0 else 1)
                _polar_style(ax)
    from matplotlib.patches import Patch
    fig.legend([Patch(facecolor=MODE_COLOURS[m], edgecolor="0.35") for m in MODES],
               ["MS (sticking / microslip)", "GS+ (gross slip, Δu_t > 0 / f_t > 0)",
                "GS− (gross slip, < 0)"], loc="lower center", ncol=3, fontsize=8)
    fig.suptitle("contact density by mode (contacts per particle per rad; θ from x1, "
                 "counter-clockwise; x2 = compression axis at 90°)\nleft: DEM, right: model; "
                 f"{bins} bins of {360 / bins:g}°, same radial scale in each row", fontsize=9)
    fig.tight_layout(rect=(0, 0.03, 1, 0.95))
    cap = ("Contact density by direction and mode, Φ(θ) with ∫Φ dθ = Z, stacked by mode: "
           "DEM left (disk–disk contacts with f_n < 0 counted from both particles, the region "
           f"compare measures: {DEFAULT_EXCLUDE:g} mean diameters of boundary layer excluded; "
           "stage 3 the band particles), model right (its density of active contacts binned "
           "on the same bins). The radial scale is shared by the two panels of a stage.")
    return fig, cap


def fig_normal_force(data: Data, bins: int):
    fig = _figure(8.5, 12.5)
    axes = np.array([[fig.add_subplot(3, 2, 2 * r + c + 1, projection="polar") for c in (0, 1)]
                     for r in range(3)])
    for r, stage in enumerate((1, 2, 3)):
        ax_d, ax_m = axes[r]
        if data.snaps[stage] is None:
            _note(ax_d, not_reached(data, stage))
        else:
            th, fn = _dem_mean_fn(data.snapshot(data.snaps[stage]), data.region(stage), bins)
            t, v = _closed(th, fn / 1e3)
            ax_d.plot(t, v, "-", color=DEM_COLOUR, lw=1.3)
            ax_d.fill(t, np.nan_to_num(v), color=DEM_COLOUR, alpha=0.12)
            ax_d.set_title(_stage_title(data, "dem", stage)
                           + f"\nmean |f̄_n| per bin (kN), max {np.nanmax(fn) / 1e3:.2f} kN",
                           fontsize=8)
            ax_d.set_ylim(0, 1.1 * np.nanmax(fn) / 1e3 if np.isfinite(np.nanmax(fn)) else 1)
            _polar_style(ax_d)
        ms = data.model_sample(stage)
        if ms is None:
            _note(ax_m, f"model stage {stage}: no stage table")
        else:
            th, v = _on_grid(ms, np.abs(ms.fn) / 1e3)
            ax_m.plot(th, v, "-", color=MODEL_COLOUR, lw=1.3)
            ax_m.fill(th, np.nan_to_num(v), color=MODEL_COLOUR, alpha=0.12)
            vmax = np.nanmax(v) if np.any(np.isfinite(v)) else np.nan
            ax_m.set_title(_stage_title(data, "model", stage)
                           + f"\n|f_n(θ)| where Φ > 0 (kN), max {vmax:.1f} kN", fontsize=8)
            ax_m.set_ylim(0, 1.1 * vmax if np.isfinite(vmax) and vmax > 0 else 1)
            _polar_style(ax_m)
    fig.suptitle("mean normal contact force |f̄_n(θ)| in kN per unit thickness (θ from x1, "
                 "counter-clockwise)\nleft: DEM, right: model (each panel its own radial "
                 "scale)", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    cap = ("Normal contact force by direction: DEM left, the mean |f_n| of the contact sides "
           f"in each of the {bins} direction bins (both sides of a contact counted, the same "
           "region as the density), model right, |f_n(θ)| of its contact law where the "
           "direction carries contacts (Φ > 0; gaps are the no-contact sectors). The scales "
           "differ: the model's forces are set by f_initial and kn, the DEM's by the "
           "confining pressure.")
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
    ax_m.set_title("model", fontsize=10)
    ax_m.set_xlabel("axial strain −ε22 (%)")
    ax_m.legend(fontsize=8, loc="upper right")
    ax_m.grid(alpha=0.3)
    ax_m.tick_params(labelleft=True)
    _settle_marks(ax_d, ax_m)
    fig.tight_layout()
    cap = ("Void ratio ν (the paper's: void area over total area, a porosity, not e = "
           "V_v/V_s) against the axial strain: DEM left (the history's specimen value, which "
           "includes the looser boundary layer; squares: the interior tessellation value "
           "that is scored), model right (the homogeneous stage; stage 3 is the band centre, "
           "drawn at the onset strain).")
    return fig, cap


def fig_band_thickness(data: Data):
    fig = _figure(11, 4.2)
    ax_d, ax_m = fig.subplots(1, 2, sharey=True)
    bd = data.comparison.band or {}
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


def _strip_means(xi, vals, edges, minimum=5):
    """Mean of ``vals`` in the strips ``edges`` of ``xi`` (NaN below ``minimum`` disks)."""
    ok = np.isfinite(vals) & np.isfinite(xi)
    kk = np.digitize(xi[ok], edges) - 1
    sel = (kk >= 0) & (kk < edges.size - 1)
    cnt = np.bincount(kk[sel], minlength=edges.size - 1)
    sm = np.bincount(kk[sel], weights=vals[ok][sel], minlength=edges.size - 1)
    return np.where(cnt >= minimum, sm / np.maximum(cnt, 1), np.nan)


_STRIP_D = 2.0   # mean diameters: strips of the DEM rotation profile
_PROFILE_D = 15.0  # mean diameters: the DEM profile spans ±this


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
        s0, s1 = data.snapshot(k2), data.snapshot(k3)
        ls, rel = snapshot_strain(s0, s1, data.d)
        ids = s0.particles["id"].to_numpy()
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
        if data.band is not None:
            ref = data.snapshot(data.band.k0).particles.set_index("id")
            present = np.isin(ids, ref.index.to_numpy())
            pr = ref.loc[ids[present]]
            beta = math.radians(data.band.beta_deg)
            xi = (pr["x"].to_numpy() * -math.sin(beta) + pr["y"].to_numpy() * math.cos(beta)
                  - data.band.xi0) / data.d
            inner = region_mask(s0)[present]
            xi = np.where(inner, xi, np.nan)
            tot = (p1["theta_p"].to_numpy() - s0.particles["theta_p"].to_numpy())[present]
            edges = np.arange(-_PROFILE_D, _PROFILE_D + 1e-9, _STRIP_D)
            mid = 0.5 * (edges[1:] + edges[:-1])
            for vals, lab, c, st in (
                    (np.abs(rel[present]), "mean |θ_p − ω|", "#2471a3", "o-"),
                    (tot, "mean particle rotation θ_p (signed)", "0.35", "s-"),
                    (ls.omega[present], "mean continuum rotation ω = ½(F21 − F12)",
                     "#27ae60", "^--")):
                ax_dp.plot(mid, _strip_means(xi, vals, edges), st, color=c, ms=3.5, lw=1,
                           label=lab)
            if finite(data.band.thickness_d):
                hw = 0.5 * data.band.thickness_d
                ax_dp.axvspan(-hw, hw, color="0.9",
                              label=f"band FWHM {data.band.thickness_d:.1f} d")
            ax_dp.axhline(0, color="0.6", lw=0.5)
            ax_dp.set_xlabel("distance across the DEM band (ξ − ξ0)/d  (–)")
            ax_dp.set_ylabel(f"rotation, mean over {_STRIP_D:g} d strips (rad, ccw > 0)")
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
    cap = ("Rotations. Left: each DEM disk's rotation θ_p from the onset (stage 2) to stage 3 "
           "minus the local continuum rotation ω = ½(F21 − F12) of the best-fit deformation of its "
           "neighbourhood (Falk & Langer), drawn on the disks at stage 3. Middle: the "
           f"magnitude of that relative rotation, the disks' rotation and the continuum "
           f"rotation averaged over {_STRIP_D:g} d strips parallel to the DEM band (positions "
           "and band line of the band scanned after the peak; interior disks; strips with at "
           "least 5 disks). Right: the model's particle rotation θ_p (its Cosserat rotation, "
           "the paper's ω) across its band at the last stored increment. Bands of conjugate orientation (β and 180° − β) rotate in "
           "opposite senses.")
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


# ----------------------------------------------------------------------------
# the path comparison and the kinematic test
# ----------------------------------------------------------------------------

#: panels of the path figure: (measure, axis label, scale to the plotted unit)
PATH_PANELS = (("q_over_p", "q/p  (–)", 1.0), ("Z", "Z, active contacts per particle", 1.0),
               ("a_c", "fabric anisotropy a_c  (–)", 1.0),
               ("theta_c", "fabric direction θ_c  (deg from x1, in [0, 180))", 180.0 / math.pi),
               ("sliding_fraction", "fraction of contacts sliding  (–)", 1.0),
               ("empty_fraction", "fraction of 10° bins without contact", 1.0),
               ("a_n", "normal-force anisotropy a_n  (–)", 1.0),
               ("theta_n", "normal-force direction θ_n  (deg from x1, in [0, 180))",
                180.0 / math.pi),
               ("fn_mean", "mean |f_n|  (kN)", 1e-3),
               ("nu_true", "ν_true (outside the union of the disks)", 1.0))


_AMPLITUDE_OF = {"theta_c": "a_c", "theta_n": "a_n"}


def _marks(ax, lines: dict) -> None:
    """Vertical lines at the DEM's peak and onset and the model's bifurcation
    (those in range); their labels go in the legend panel, not on the data."""
    for x, style in lines.values():
        ax.axvline(x, **style)


def fig_path(data: Data):
    """Every path measure, both sides on the same axes, against the boundary
    axial strain −ε22 (%)."""
    path = data.comparison.path
    fig = _figure(13, 13.5)
    axes = fig.subplots(4, 3).ravel()
    x = 100 * -path["eps22_boundary"].to_numpy(dtype=float) + 0.0
    lines = {}
    peak = (data.comparison.pairing or {}).get("peak_snapshot")
    if peak is not None:
        lines["DEM peak of q/p"] = (x[int(peak)], {"color": "0.45", "ls": "-", "lw": 0.8})
    if data.snaps.get(2) is not None:
        lines["DEM onset of localisation"] = (x[data.snaps[2]],
                                              {"color": "orange", "ls": "-", "lw": 1.0})
    b = data.model.bifurcation or {}
    bif = -100 * float(b["eps22"]) if finite(b.get("eps22")) else math.nan
    if finite(bif) and bif <= x.max():
        lines["model bifurcation"] = (bif, {"color": MODEL_COLOUR, "ls": "-.", "lw": 1.0})
    for ax, (m, label, scale) in zip(axes, PATH_PANELS):
        # axial directions in [0°, 180°): the compression axis (90°) does not wrap
        shown = (lambda v: np.mod(v * scale, 180.0)) if m.startswith("theta") else (
            lambda v: v * scale)
        d = shown(path[f"{m}_dem"].to_numpy(dtype=float))
        se = path[f"{m}_dem_se"].to_numpy(dtype=float) * scale
        ax.fill_between(x, d - se, d + se, color=DEM_COLOUR, alpha=0.15, lw=0)
        ax.plot(x, d, "-", color=DEM_COLOUR, lw=1.3)
        for curve, style, colour, lw in (("kinematic", "--", MODEL_COLOUR, 1.3),
                                         ("test", ":", "#2471a3", 1.6)):
            v = shown(path[f"{m}_model_{curve}"].to_numpy(dtype=float))
            if m in _AMPLITUDE_OF:  # no direction without an amplitude (isotropic model)
                v = np.where(path[f"{_AMPLITUDE_OF[m]}_model_{curve}"] > 1e-6, v, np.nan)
            ax.plot(x, v, style, color=colour, lw=lw)
        if m == "Z":
            ax.plot(x, path["Z_mech_dem"], "-", color="0.55", lw=0.9)
        if m == "nu_true":  # the nominal one counts every overlap twice
            ax.plot(x, path["nu_dem"], "-", color="0.55", lw=0.9)
        _marks(ax, lines)
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    ax = axes[len(PATH_PANELS)]
    for col, lab, st, c in (("eps22", "−ε22 region fit", "-", DEM_COLOUR),
                            ("eps11", "ε11 region fit", "-", "0.5"),
                            ("eps_vol", "ε11 + ε22 region fit (dilation > 0)", "-", "#27ae60"),
                            ("eps11_boundary", "ε11 boundary", "--", "0.5")):
        v = path[col].to_numpy(dtype=float) * (-100 if col == "eps22" else 100)
        ax.plot(x, v, st, color=c, lw=1.1, label=lab)
    ax.plot(x, x, "--", color=DEM_COLOUR, lw=0.8, label="−ε22 boundary")
    _marks(ax, lines)
    ax.set_ylabel("DEM strain (%)", fontsize=8)
    ax.legend(fontsize=6.5, loc="upper left")
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)
    leg = axes[-1]
    leg.set_axis_off()
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=DEM_COLOUR, lw=1.3), Line2D([], [], color="0.55", lw=0.9),
               Line2D([], [], color=MODEL_COLOUR, ls="--", lw=1.3),
               Line2D([], [], color="#2471a3", ls=":", lw=1.6)]
    labels = ["DEM, interior region (band: ± standard error)",
              "DEM Z_mech (no rattlers); DEM ν (nominal, 1 − Σπr²/ΣA_cell)",
              "model, DEM's kinematics (region's best-fit strain)",
              "model, same test (its own path at the same −ε22)"]
    for name, (_, style) in lines.items():
        handles.append(Line2D([], [], **style))
        labels.append(name)
    leg.legend(handles, labels, loc="center", fontsize=8, frameon=False)
    for ax in axes[:-1]:
        ax.set_xlabel("axial strain −ε22, boundary (%)", fontsize=8)
    fig.tight_layout()
    out = ("" if "model bifurcation" in lines else
           f" The model's bifurcation (−ε22 = {pct(bif / 100)}) lies beyond the DEM's range." if
           finite(bif) else " The model does not bifurcate.")
    cap = ("The path comparison: every measure at every DEM snapshot, DEM solid (the interior "
           "region, boundary layer of 2 mean diameters excluded; grey band ± one standard error "
           "where there is one), the model at the region's best-fit strain with κ = 0 and ν of "
           "the exact form dashed, the model's own stress-controlled path at the same boundary "
           "axial strain dotted (absent beyond its homogeneous stage). Angles in degrees from "
           "x1; the model's θ_n and a_n are undefined (not drawn) where a_c ≥ 1." + out)
    return fig, cap


def _kinematics_row(axes, kin, label, lost_model):
    """One increment of :func:`compare.contact_kinematics` on three panels."""
    t = kin.table
    deg = np.degrees(t["theta"].to_numpy())
    width = 180.0 / len(t)
    for ax, q in zip(axes[:2], ("du_n", "du_t")):
        ax.plot(deg, t[q] * 1e6, "o-", color=DEM_COLOUR, ms=3, lw=1.1, label="DEM, measured")
        ax.plot(deg, t[f"{q}_affine"] * 1e6, "--", color=MODEL_COLOUR, lw=1.3,
                label="affine (the model's assumption)")
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set_ylabel(f"mean Δu_{q[-1]} per contact (µm)", fontsize=8)
        slope = kin.affinity_n if q == "du_n" else kin.affinity_t
        ax.set_title(f"{label}\nΔu_{q[-1]}: slope measured/affine = {num(slope, '.2f')}",
                     fontsize=8)
    ax = axes[2]
    for lo, hi in lost_model:
        ax.axvspan(lo, hi, color=MODEL_COLOUR, alpha=0.15, lw=0)
    ax.bar(deg, t["lost"], width=0.45 * width, align="edge", color="0.3", label="DEM lost")
    ax.bar(deg - 0.45 * width, t["gained"], width=0.45 * width, align="edge", color="0.7",
           label="DEM gained")
    ax.set_ylabel("contacts per 10° bin", fontsize=8)
    ax.set_title(f"{label}\n{kin.n_lost} lost, {kin.n_gained} gained of "
                 f"{kin.n_persisting + kin.n_lost}" + ("" if lost_model else
                                                       "; the model has contacts everywhere"),
                 fontsize=8)
    for a in axes:
        a.set_xlabel("contact direction θ (deg from x1, axial)", fontsize=8)
        a.set_xlim(0, 180)
        a.tick_params(labelsize=7)
        a.grid(alpha=0.3)
        a.legend(fontsize=6.5, loc="best")


def fig_kinematics(data: Data, increments: dict):
    """``increments`` {label: (ContactKinematics, model no-contact sectors
    [(lo_deg, hi_deg)]) or a reason string}."""
    fig = _figure(13, 4.0 * max(len(increments), 1))
    axes = fig.subplots(max(len(increments), 1), 3, squeeze=False)
    for row, (label, item) in zip(axes, increments.items()):
        if isinstance(item, str):
            for ax in row:
                _note(ax, f"{label}: {item}", 8)
            continue
        _kinematics_row(row, item[0], label, item[1])
    fig.tight_layout()
    cap = ("The kinematic test of the model: for the disk–disk contacts present at both ends "
           "of one output increment (0.25 % of axial strain by default), the measured relative "
           "displacement of the contact points (translations and rotations of both disks) "
           "against the affine prediction of the increment's best-fit strain E of the region, "
           "Δu_n = ℓ n·E n and Δu_t = ℓ t·E n (centres follow the strain, spins equal its "
           "rotation, as the model's contact law (2.4), (2.6) with κ = 0 assumes), mean per "
           "axial direction bin; the slope is the least-squares slope of measured on affine "
           "over all those contacts (1 affine, 0 no relative motion). Right: contacts lost and "
           "gained in the increment by direction; shaded: the directions in which the model, "
           "at the region's strain at the end of the increment, has no contact.")
    return fig, cap


def fig_band_profiles(data: Data):
    """The Cosserat fields across the band (:func:`compare.plot_band_profiles`
    of the comparison's ``band_profiles``), or a note saying why there are none."""
    cos = data.comparison.cosserat or {}
    df = data.comparison.band_profiles
    if not cos.get("found") or not len(df):
        fig = _figure(8.0, 2.5)
        _note(fig.add_subplot(1, 1, 1), "No Cosserat profiles across the band: "
              + str(cos.get("why", "not computed")))
        return fig, "No DEM band to profile (see the note)."
    summ = cos["summary"]
    dem_s, mod_s = summ["dem"], summ.get("model")
    couple = summ["couple_stress"]["model"]
    right = (f"the model's last band profile (right, band shear Γ = "
             f"{num(mod_s.get('band_shear'), '.3g')})" if mod_s else
             "no model profile (right: the model has no band stage)")
    model_b = (f"model profile {num(mod_s['modulus_roll'], '.3g')} N·m (rolling), the model's (2.14) "
               f"value {num(mod_s['modulus_2_14_roll'], '.3g')} N·m (rolling part; total "
               f"{num(mod_s['modulus_2_14'], '.3g')}), " if mod_s else "")
    cap = (f"Profiles across the band against ξ (mean diameters from the band centre), in strips "
           f"1 d wide: DEM (left, ±1 SE over 10 d segments along the band) over snapshots "
           f"{cos['k0']} → {cos['k1']} ({cos['interval']}; rolling moments "
           f"{dem_s['rolling']}), {right}. u_t, γ, θ_p, ω and θ_p − ω over the interval; "
           "κ = ∂θ_p/∂ξ by a least-squares line over ±1.5 d; ν, σ and the couple stress at its end. "
           "Couple stress: the DEM's m = Σ l (M + l×f)/A is the whole moment of the contacts about "
           "the disk centre, whose force part has the opposite sign of the paper's (1.2) "
           "(docs/ERRATA.md (b)); the model's is μ of (2.14) with the paper's sign; the rolling parts "
           "(m_roll, dashed) are like for like. Cosserat modulus B = m_n/κ (least squares over the "
           f"strips): DEM {num(dem_s['modulus_roll'], '.3g')} ± {num(dem_s['modulus_roll_se'], '.2g')} "
           f"N·m (rolling part; total {num(dem_s['modulus'], '.3g')} ± "
           f"{num(dem_s['modulus_se'], '.2g')}), {model_b}the model's (2.14) rolling modulus at the "
           f"DEM's state {num(couple['modulus_roll_at_z'], '.3g')} N·m (N = Z; "
           f"{num(couple['modulus_roll_at_n'], '.3g')} with N(ν)); "
           f"{like_for_like_label(summ['couple_stress'])}.")
    return plot_band_profiles(df, summ), cap
