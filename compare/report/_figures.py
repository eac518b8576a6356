"""What every figure of the report shares: a :class:`matplotlib.figure.Figure`
with the Agg canvas (pyplot's state and the caller's backend are untouched),
its files (:func:`save_figure`), a panel replaced by a statement
(:func:`_note`) and the stage marks.  The figures themselves, one module per
page section: :mod:`._fig_path` (the path and the kinematic test),
:mod:`._fig_stages` (stress ratio, directions, void ratio, force chains),
:mod:`._fig_band` (band thickness, rotations, the Cosserat fields); each
``fig_*`` returns (figure, caption) and draws only what the
:class:`compare.Comparison` holds (and, for pictures of particles, the run's
snapshots)."""

from __future__ import annotations

import io
from pathlib import Path

from ._data import finite

__all__ = ["png", "render", "save_figure", "FIGURE_FORMATS"]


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
