"""The figure of ``mpdem sweep``: the stage scores of sweep.csv against each
swept parameter (``sweep.png`` and ``sweep.svg`` beside sweep.csv).

For each swept parameter, one panel of the number of stage scores passed
and failed per variant, then one panel per measure of sweep.csv (its
``measure`` column): the DEM's value (solid, filled) and the model's
(dashed, open) at each stage (one colour per stage) against the
parameter's value.  With several swept parameters, the variants that share
the values of the others are joined by one line.  Angles (``unit`` rad) in
degrees; a parameter with non-numeric values (a string, a bool) at evenly
spaced positions labelled with the values.  A failed or model-only variant
has no scores and no points, nor a stage the DEM did not reach (its one
row, measure ``all``, has no values).  Each line's gid names what it draws:
``"<measure>|<stage>|<dem or model>|<parameter>|<others>"`` or
``"scores|<passed or failed>|<parameter>|<others>"``, ``<others>`` the
values of the other swept parameters (``k=v`` joined by ``,``).
"""

from __future__ import annotations

import math
import os
from numbers import Real
from typing import TYPE_CHECKING, Literal

import pandas as pd

from ._figures import _figure, _note, save_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["fig_sweep", "sweep_figure"]

_COLUMNS = 4
_STAGE_COLOURS = {1: "#1f77b4", 2: "#ff7f0e", 3: "#2ca02c"}
_SIDES: tuple[tuple[str, str, str, Literal["full", "none"]], ...] = (
    ("dem", "-", "o", "full"), ("model", "--", "s", "none"))


def _positions(values: pd.Series) -> tuple[dict, list | None]:
    """{value: x} of a parameter's values, and the tick labels when they are
    not numbers (then x = 0, 1, … in order of first appearance)."""
    unique = list(dict.fromkeys(values.tolist()))
    if all(isinstance(v, Real) and not isinstance(v, bool) for v in unique):
        return {v: float(v) for v in unique}, None
    return {v: float(k) for k, v in enumerate(unique)}, [str(v) for v in unique]


def _groups(frame: pd.DataFrame, others: list[str]):
    """(label "k=v,...", rows) of ``frame`` per combination of the other
    parameters' values."""
    if not others:
        yield "", frame
        return
    for key, rows in frame.groupby(others, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        yield ",".join(f"{k}={v}" for k, v in zip(others, key)), rows


def _passed(p) -> str:
    """"pass", "fail" or "" of a ``passed`` cell (bool, None/NaN, or the
    strings a CSV round trip gives)."""
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return ""
    return "pass" if str(p).lower() in ("true", "1", "1.0") else "fail"


def fig_sweep(table: pd.DataFrame, params: list[str]) -> Figure:
    """The figure of a sweep table (``sweep.csv``: :data:`compare.SWEEP_COLUMNS`,
    the swept ``params``, then :data:`compare.SCORE_COLUMNS`; module text)."""
    if "measure" in table:  # a stage not reached has one row "all" without values
        value = table[["dem", "model"]].apply(pd.to_numeric, errors="coerce")
        scored = table[table["measure"].notna() & value.notna().any(axis=1)]
    else:
        scored = table.iloc[0:0]
    if not len(scored):
        fig = _figure(8.0, 2.5)
        _note(fig.add_subplot(1, 1, 1), "No stage scores in sweep.csv (model-only variants, "
              "or every variant failed): nothing to draw against the swept parameters.")
        return fig
    measures = list(dict.fromkeys(scored["measure"]))
    panels = [(p, m) for p in params for m in [None, *measures]]
    rows = -(-len(panels) // _COLUMNS)
    fig = _figure(4.0 * _COLUMNS, 3.0 * rows)
    axes = fig.subplots(rows, _COLUMNS, squeeze=False).ravel()
    for ax in axes[len(panels):]:
        ax.set_axis_off()
    for ax, (param, m) in zip(axes, panels):
        others = [q for q in params if q != param]
        where, ticks = _positions(table[param])
        if m is None:
            verdict = scored["passed"].map(_passed)
            counts = scored.assign(n_passed=verdict == "pass", n_failed=verdict == "fail")
            counts = counts.groupby("variant", sort=False).agg(
                {param: "first", **{q: "first" for q in others}, "n_passed": "sum",
                 "n_failed": "sum"})
            for n, (label, g) in enumerate(_groups(counts, others)):
                g = g.assign(_x=g[param].map(where)).sort_values("_x")
                for col, colour, what in (("n_passed", "#27ae60", "passed"),
                                          ("n_failed", "#c0392b", "failed")):
                    ax.plot(g["_x"], g[col].astype(float), "o-", color=colour, lw=1.1, ms=4,
                            label=what if n == 0 else None, gid=f"scores|{what}|{param}|{label}")
            ax.set_title("stage scores passed and failed", fontsize=9)
            ax.set_ylabel("scores per variant", fontsize=8)
            ax.legend(fontsize=7, loc="best")
        else:
            sub = scored[scored["measure"] == m]
            deg = (sub["unit"] == "rad").all() if "unit" in sub else False
            f = 180.0 / math.pi if deg else 1.0
            unit = "deg" if deg else str(sub["unit"].iloc[0]) if "unit" in sub else ""
            for stage, st in sub.groupby("stage", sort=True):
                colour = _STAGE_COLOURS.get(int(stage), "0.4")
                for label, g in _groups(st, others):
                    g = g.assign(_x=g[param].map(where)).sort_values("_x")
                    for side, ls, marker, fill in _SIDES:
                        ax.plot(g["_x"], f * g[side].astype(float), ls, marker=marker, ms=4,
                                fillstyle=fill, color=colour, lw=1.0,
                                gid=f"{m}|{int(stage)}|{side}|{param}|{label}")
            ax.set_title(f"{m}" + (f" ({unit})" if unit and unit != "-" else ""), fontsize=9)
        ax.set_xlabel(param + (f" (lines: one per {', '.join(others)})" if others else ""),
                      fontsize=8)
        if ticks is not None:
            ax.set_xticks(range(len(ticks)), ticks)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=c, lw=1.5) for c in _STAGE_COLOURS.values()] + [
        Line2D([], [], color="0.3", ls=ls, marker=mk, fillstyle=fill) for _, ls, mk, fill in _SIDES]
    fig.legend(handles, [f"stage {s}" for s in _STAGE_COLOURS] + ["DEM", "model"],
               loc="upper center", ncol=5, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / (3.0 * rows)))
    return fig


def sweep_figure(table: pd.DataFrame, params: list[str], directory: str | os.PathLike,
                 dpi: int = 100) -> bytes:
    """:func:`fig_sweep` written as ``directory/sweep.png`` and ``sweep.svg``
    (:func:`compare.report._figures.save_figure`); returns the PNG's bytes."""
    return save_figure(fig_sweep(table, params), directory, "sweep", dpi)
