"""The report's section "Why the model differs": the attribution ladder
(:func:`compare.attribute`) drawn and worded.

Everything shown comes from the ladder's table (compare/attribution.csv):
the report computes nothing but the differences of its rows.  A share is
(value after a step − value before it) / (DEM − model) at one snapshot, so
the shares of the steps ``coordination`` … ``kinematics`` and of the
``residual`` add up to 1 wherever the gap is resolved.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..pairing import ATTRIBUTION_STEPS
from ._data import finite, num, pct

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["fig_attribution", "attribution_text", "STEP_LABELS", "TEXT_STRAINS"]

#: what each step substitutes, for legends and sentences
STEP_LABELS = {"model": "the model (mean field, affine, N(ν) of (2.16))",
               "coordination": "N(ν) → the DEM's Z (and its measured ν in 1 − ν)",
               "network": "the DEM's own contact network, affine, no Coulomb cap",
               "sliding": "+ the Coulomb cap on each contact's own force",
               "kinematics": "+ the DEM's measured affinity slopes α_n, α_t",
               "dem": "the DEM",
               "residual": "residual: the contact motion's fluctuations about its mean"}
#: boundary axial strains −ε22 of the sentences (the snapshot nearest each)
TEXT_STRAINS = (0.0025, 0.005, 0.01, 0.02)
_STEP_COLOURS = {"model": "#c0392b", "coordination": "#e67e22", "network": "#8e44ad",
                 "sliding": "#2471a3", "kinematics": "#16a085", "dem": "k", "residual": "0.6"}
#: the steps whose shares partition the gap
_SHARE_STEPS = tuple(s for s in ATTRIBUTION_STEPS if s not in ("model", "dem"))


def _wide(table: pd.DataFrame, column: str) -> pd.DataFrame:
    """``column`` with one row per snapshot and one column per step."""
    w = table.pivot(index="snapshot", columns="step", values=column)
    return w[[s for s in ATTRIBUTION_STEPS if s in w.columns]]


def _strain(table: pd.DataFrame) -> pd.Series:
    return -table.groupby("snapshot")["eps22_boundary"].first() + 0.0


def fig_attribution(table: pd.DataFrame) -> tuple[Figure, str]:
    """q/p of every step against the boundary axial strain, and the shares
    of the q/p gap by step, stacked at each snapshot; (figure, caption)."""
    from ._figures import _figure

    fig = _figure(13, 4.6)
    ax_q, ax_s = fig.subplots(1, 2)
    x = 100 * _strain(table)
    q = _wide(table, "q_over_p")
    for step in q.columns:
        if step == "residual":
            continue
        ax_q.plot(x, q[step], "-" if step in ("model", "dem") else "--",
                  color=_STEP_COLOURS[step], lw=1.6 if step in ("model", "dem") else 1.1,
                  label=f"{step}: {STEP_LABELS[step]}")
    ax_q.set_xlabel("axial strain −ε22, boundary (%)")
    ax_q.set_ylabel("q/p")
    ax_q.legend(fontsize=6.5, loc="lower right")
    ax_q.grid(alpha=0.3)
    share = _wide(table, "share_q_over_p")
    steps = [s for s in _SHARE_STEPS if s in share.columns]
    ok = share[steps].notna().all(axis=1).to_numpy()
    xs, width = x.to_numpy()[ok], 0.8 * float(np.min(np.diff(x))) if len(x) > 1 else 0.2
    pos = np.zeros(int(ok.sum()))
    neg = np.zeros(int(ok.sum()))
    for step in steps:
        v = 100 * share[step].to_numpy(dtype=float)[ok]
        base = np.where(v >= 0, pos, neg)
        ax_s.bar(xs, v, width, bottom=base, color=_STEP_COLOURS[step], label=step)
        pos, neg = np.where(v >= 0, pos + v, pos), np.where(v < 0, neg + v, neg)
    ax_s.axhline(100, color="k", lw=0.8, ls=":")
    ax_s.axhline(0, color="k", lw=0.8)
    ax_s.set_xlabel("axial strain −ε22, boundary (%)")
    ax_s.set_ylabel("share of the q/p gap DEM − model (%)")
    ax_s.legend(fontsize=7, loc="best")
    ax_s.grid(alpha=0.3)
    fig.tight_layout()
    cap = ("Why the model differs (compare/attribution.csv). Left: q/p at every DEM snapshot "
           "for each step of the attribution ladder, all at the DEM interior's measured "
           "best-fit strain; each step adds one substitution of the DEM's own description to "
           "the step before, from the model (red) to the DEM measured at the snapshot instant "
           "(black). Right: each step's share of the gap DEM − model (stacked; the shares and "
           "the residual add up to 100 %, dotted); snapshots where the gap is not resolved are "
           "left out.")
    return fig, cap


def _share_text(row: pd.Series, steps) -> str:
    parts = [f"{s} {round(100 * float(row[s])) + 0:+d} %" for s in steps if finite(row.get(s))]
    return ", ".join(parts)


def attribution_text(table: pd.DataFrame, strains: Sequence[float] = TEXT_STRAINS,
                     alone: pd.DataFrame | None = None) -> list[str]:
    """Sentences generated from the ladder's table: the gap and its shares
    at the snapshots nearest ``strains`` (boundary −ε22), the step with the
    largest share at each, and what the coordination step does to the
    ratios and to p along the whole path; with ``alone`` (the ladder's
    alone table) the kinematics share split into its normal and tangential
    parts."""
    if not len(table):
        return ["The attribution ladder was not computed."]
    x = _strain(table)
    q, share = _wide(table, "q_over_p"), _wide(table, "share_q_over_p")
    steps = [s for s in _SHARE_STEPS if s in share.columns]
    split = (alone.pivot(index="snapshot", columns="step", values="share_q_over_p")
             if alone is not None and len(alone) else None)
    out = []
    seen = set()
    for target in strains:
        if target > float(x.max()) + 1e-12:
            continue
        k = int((x - target).abs().idxmin())
        if k in seen or not finite(q.loc[k, "dem"]):
            continue
        seen.add(k)
        gap = float(q.loc[k, "dem"] - q.loc[k, "model"])
        row = share.loc[k]
        text = (f"At −ε22 = {pct(float(x.loc[k]))} (snapshot {k}): q/p of the model "
                f"{num(q.loc[k, 'model'], '.3f')}, of the DEM {num(q.loc[k, 'dem'], '.3f')} "
                f"(DEM − model {num(gap, '+.3f')}).")
        if row[steps].notna().all():
            big = max(steps, key=lambda s: abs(float(row[s])))
            text += (f" Shares of that gap: {_share_text(row, steps)}; the largest is "
                     f"{big} ({STEP_LABELS[big]}).")
            if split is not None and k in split.index and {"kinematics_normal",
                                                           "kinematics_tangential"} <= set(split):
                parts = _share_text(split.loc[k], ("kinematics_normal", "kinematics_tangential"))
                text += f" The kinematics share splits into {parts.replace('kinematics_', '')}."
        else:
            text += " The gap is too small to share out."
        out.append(text)
    if "coordination" in q.columns:
        dq = float(np.nanmax(np.abs(q["coordination"] - q["model"])))
        p = _wide(table, "p")
        ratio = (p["coordination"] / p["model"]).to_numpy(dtype=float)
        ratio = ratio[np.isfinite(ratio)]
        span = (f"scales p by {ratio.min():.3f}–{ratio.max():.3f}" if ratio.size else
                "leaves p undefined")
        out.append(f"The coordination step (N(ν) of (2.16) → the DEM's Z, and the DEM's "
                   f"measured ν in the 1 − ν of (1.1)) {span} and changes q/p by at most "
                   f"{dq:.1e}: N(ν) is one scalar factor of (2.13)–(2.14) and moves magnitudes, "
                   "never a ratio.")
    if not out:
        out.append("No snapshot with a DEM value to attribute.")
    return out
