"""The figure of ``mpdem diff``: two runs' path measures against the
boundary axial strain, with their difference B − A below each."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..pairing import PATH_MEASURES
from ._data import DEM_COLOUR, MODEL_COLOUR
from ._figures import _figure, png

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["fig_diff", "diff_png"]

_DEGREES = ("theta_c", "theta_n")
_COLUMNS = 4


def fig_diff(table: pd.DataFrame, name_a: str, name_b: str) -> Figure:
    """One panel per measure of :data:`compare.PATH_MEASURES` present in
    ``table`` (the long table of :func:`compare.workbench._diff.diff_runs`):
    A's (solid) and B's (dashed) DEM values and model curves against the
    boundary −ε22 (%, A's strain of each pair), and below it a small panel
    of B − A (DEM with ±1 SE bars, model curves as lines); angles in degrees."""
    measures = [m for m in PATH_MEASURES if (table["measure"] == m).any()]
    rows = -(-len(measures) // _COLUMNS)
    fig = _figure(4.0 * _COLUMNS, 3.6 * rows)
    fig.subplots_adjust(left=0.05, right=0.98, top=0.93, bottom=0.06, wspace=0.28)
    grid = fig.add_gridspec(rows, _COLUMNS, hspace=0.4)
    for n, m in enumerate(measures):
        cell = grid[divmod(n, _COLUMNS)].subgridspec(2, 1, height_ratios=[3, 1], hspace=0.08)
        top = fig.add_subplot(cell[0])
        low = fig.add_subplot(cell[1], sharex=top)
        t = table[table["measure"] == m]
        f = np.degrees(1.0) if m in _DEGREES else 1.0
        x = 100 * t["strain_a"].to_numpy(dtype=float)
        for side, ls in (("a", "-"), ("b", "--")):
            name = name_a if side == "a" else name_b
            top.plot(x, f * t[f"dem_{side}"], ls, marker="o", ms=3, color=DEM_COLOUR,
                     label=f"DEM {side.upper()} ({name})")
            for curve, colour in (("model_kinematic", MODEL_COLOUR), ("model_test", "#2471a3")):
                top.plot(x, f * t[f"{curve}_{side}"], ls, color=colour, lw=1.0,
                         label=f"{curve.replace('_', ', ')} {side.upper()}")
        low.errorbar(x, f * t["dem_diff"], yerr=f * t["dem_diff_se"], fmt="o", ms=3,
                     color=DEM_COLOUR, lw=0.8)
        for curve, colour in (("model_kinematic", MODEL_COLOUR), ("model_test", "#2471a3")):
            low.plot(x, f * t[f"{curve}_diff"], color=colour, lw=1.0)
        low.axhline(0.0, color="0.5", lw=0.6)
        top.set_title(m + (" (°)" if m in _DEGREES else ""), fontsize=9)
        top.tick_params(labelbottom=False, labelsize=7)
        low.tick_params(labelsize=7)
        low.set_ylabel("B − A", fontsize=7)
        top.grid(alpha=0.3)
        low.grid(alpha=0.3)
        low.set_xlabel("axial strain −ε22, boundary (%)", fontsize=7, labelpad=1)
        if n == 0:
            top.legend(fontsize=6, loc="best")
    fig.suptitle(f"B − A: {name_b} − {name_a}", fontsize=10)
    return fig


def diff_png(table: pd.DataFrame, name_a: str, name_b: str, path: str | os.PathLike,
             dpi: int = 110) -> None:
    """:func:`fig_diff` written as a PNG file at ``path``."""
    with open(path, "wb") as fh:
        fh.write(png(fig_diff(table, name_a, name_b), dpi))
