"""The paper's Figures 5–9 drawn from a :class:`~continuum._biaxial.BiaxialResult`.

Matplotlib with the Agg backend (no display needed).  Each ``fig*`` function
takes a result and an optional ``ax`` and returns the Axes; :func:`paper_figures`
writes all five as PNG files.

* Fig. 5 — band thickness (particle diameters) vs band-centre shear strain;
* Fig. 6 — contact modes at stages 1, 2, 3 as concentric polar rings;
* Fig. 7 — normal contact force |f^n(θ)| at the three stages (polar);
* Fig. 8 — void ratio: global (stage 1 → 2) and local in the band (stage 3);
* Fig. 9 — particle rotation θ_p (the paper's Cosserat rotation ω) across the
  band at the last stored band shear.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ._biaxial_result import BiaxialResult

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.projections.polar import PolarAxes

__all__ = ["MODE_COLOURS", "fig5_thickness", "fig6_contact_modes", "fig7_normal_force",
           "fig8_void_ratio", "fig9_rotation", "paper_figures"]

#: colours of the contact modes in every figure of the project (compare's too)
MODE_COLOURS = {"NC": "#ffffff", "MS": "#1f77b4", "GS+": "#d62728", "GS-": "#ff9896"}


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _new(ax, polar=False):
    if ax is not None:
        return ax
    plt = _plt()
    fig = plt.figure(figsize=(5.5, 4.5))
    return fig.add_subplot(111, projection="polar" if polar else None)


def fig5_thickness(result: BiaxialResult, ax: Axes | None = None) -> Axes:
    """Fig. 5: band thickness D/d vs band-centre shear strain."""
    ax = _new(ax)
    b = result.band
    if len(b):
        ax.plot(b["shear"], b["thickness_d"], "k-", label="model (D = π/k, capped)")
        ax.axhspan(4, 5, color="0.85", label="paper: 4–5 d")
        cap = result.settings.get("max_thickness_d", np.nan)
        ax.set_ylim(0, min(float(cap), max(10.0, float(np.nanmax(b["thickness_d"])))) * 1.05)
    ang = result.bifurcation.get("band_angle_deg", np.nan)
    ax.set_xlabel("shear strain at the band centre")
    ax.set_ylabel("band thickness / particle diameter")
    ax.set_title(f"Fig. 5 — band at θb = {ang:.1f}°")
    if len(b):
        ax.legend(loc="upper right", fontsize=8)
    else:  # no bifurcation: say so instead of an empty legend
        ax.text(0.5, 0.5, "no bifurcation: no band stage", transform=ax.transAxes,
                ha="center", va="center", color="0.4")
    return ax


def fig6_contact_modes(result: BiaxialResult, ax: Axes | None = None) -> Axes:
    """Fig. 6: contact modes of stages 1–3 as rings (inner = stage 1), θ from x1;
    with a force distribution each ring is split radially into its levels,
    weakest innermost, each as thick as its share of the contacts."""
    ax = _new(ax, polar=True)
    reg = result.stages.get("regions")
    if reg is None or not len(reg):
        return ax
    for k, (stage, df) in enumerate(reg.groupby("stage")):
        r0 = 1.0 + k
        if "weight" in df:   # the levels' shares, stacked from the weakest
            share = df.drop_duplicates("level").set_index("level")["weight"]
            below = share.cumsum() - share
        for _, row in df.iterrows():
            start = np.radians(row["start_deg"])
            width = np.radians(row["end_deg"] - row["start_deg"])
            height, bottom = ((0.8 * row["weight"], r0 + 0.8 * below[row["level"]])
                              if "weight" in df else (0.8, r0))
            ax.bar(start, height, width=width, bottom=bottom, align="edge",
                   color=MODE_COLOURS.get(row["mode"], "0.5"), edgecolor="0.3",
                   linewidth=0.3 if "weight" not in df else 0.0)
    handles = [_plt().Rectangle((0, 0), 1, 1, facecolor=c, edgecolor="0.3") for c in MODE_COLOURS.values()]
    ax.legend(handles, list(MODE_COLOURS), loc="lower left", bbox_to_anchor=(-0.15, -0.12), fontsize=8)
    ax.set_yticks([])
    ax.set_title("Fig. 6 — contact modes, stages 1 (inner), 2, 3 (outer)")
    return ax


def fig7_normal_force(result: BiaxialResult, ax: PolarAxes | None = None) -> PolarAxes:
    """Fig. 7: |f^n(θ)| at the three stages (θ from x1, kN), at most four
    radial ticks, their labels small and clear of each other."""
    from matplotlib.ticker import MaxNLocator

    ax = _new(ax, polar=True)
    f = result.stages.get("forces")
    if f is None or not len(f):
        return ax
    for stage, df in f.groupby("stage"):
        ax.plot(df["theta"], np.abs(df["fn"]) / 1e3, label=f"stage {stage}")
    ax.yaxis.set_major_locator(MaxNLocator(4))
    ax.tick_params(axis="y", labelsize=7)
    ax.set_rlabel_position(22.5)
    ax.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.12), fontsize=8)
    ax.set_title("Fig. 7 — normal contact force |f^n| (kN)")
    return ax


def fig8_void_ratio(result: BiaxialResult, ax: Axes | None = None) -> Axes:
    """Fig. 8: global void ratio vs axial strain (stage 1 → 2), band void ratio vs shear."""
    ax = _new(ax)
    h = result.history
    ax.plot(-h["eps22"], h["nu"], "k-", label="global (homogeneous), vs −ε22")
    ax.set_xlabel("−ε22 (homogeneous) / band-centre shear (band)")
    b = result.band
    if len(b):
        ax.plot(b["shear"], b["nu_band_mean"], "r-", label="in band (mean over |y| ≤ d_b), vs shear")
        ax.plot(b["shear"], b["nu_centre"], "r--", label="band centre, vs shear")
    ax.set_ylabel("void ratio ν (void area / total area)")
    ax.set_title("Fig. 8 — void ratio")
    ax.legend(fontsize=8)
    return ax


def fig9_rotation(result: BiaxialResult, ax: Axes | None = None) -> Axes:
    """Fig. 9: the accumulated particle rotation θ_p across the band (last
    stored profile; the paper's Cosserat rotation ω, ``profiles.theta_p``)."""
    ax = _new(ax)
    p = result.profiles
    if len(p):
        last = p[p["increment"] == p["increment"].max()]
        ax.plot(last["y_d"], last["theta_p"], "k-")
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.set_title(f"Fig. 9 — particle rotation at band shear {float(last['shear'].iloc[0]):.3f}")
    ax.set_xlabel("y / particle diameter (across the band)")
    ax.set_ylabel("particle rotation θ_p (rad)")
    return ax


def paper_figures(result: BiaxialResult, directory: str | os.PathLike, prefix: str = "paper_fig",
                  dpi: int = 120) -> list[Path]:
    """Write Figs 5–9 as PNG files ``{prefix}{5..9}.png`` into ``directory``."""
    plt = _plt()
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for num, fn, polar in [(5, fig5_thickness, False), (6, fig6_contact_modes, True),
                           (7, fig7_normal_force, True), (8, fig8_void_ratio, False),
                           (9, fig9_rotation, False)]:
        fig = plt.figure(figsize=(6, 5))
        ax = fig.add_subplot(111, projection="polar" if polar else None)
        fn(result, ax=ax)
        fig.tight_layout()
        path = d / f"{prefix}{num}.png"
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        out.append(path)
    return out
