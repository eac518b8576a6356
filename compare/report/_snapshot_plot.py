"""One DEM snapshot drawn on a matplotlib Axes: its disks
(:func:`draw_disks`, one EllipseCollection) and its force chains
(:func:`force_chains`, :func:`draw_force_chains`, one LineCollection),
shared by the report's figures and ``mpdem animate``
(:mod:`compare.report._animate`).

A force chain is drawn as every disk–disk contact in compression (f_n < 0)
as a segment between the two disk centres, of line width proportional to
|f_n|/⟨|f_n|⟩, the mean over the contacts drawn: a contact carrying the
snapshot's mean normal force is :data:`MEAN_WIDTH` points wide.  The
membrane's pressure loads and the platen contacts are not drawn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..sources._region import ids_to_index

__all__ = ["MEAN_WIDTH", "CHAIN_COLOUR", "ForceChains", "force_chains", "draw_force_chains",
           "draw_disks", "width_legend"]

#: line width (points) of a contact carrying the mean |f_n| of its snapshot
MEAN_WIDTH = 0.8
#: colour of the force-chain segments (when they are not coloured by |f_n|)
CHAIN_COLOUR = "#222222"


@dataclass(frozen=True, eq=False)
class ForceChains:
    """The disk–disk contacts in compression of one snapshot.

    segments : (C, 2, 2) ndarray, m
        From the centre of disk i to the centre of disk j.
    fn : (C,) ndarray, N
        |f_n| of each contact (per unit thickness).
    """

    segments: np.ndarray
    fn: np.ndarray

    @property
    def mean(self) -> float:
        """⟨|f_n|⟩ over the contacts (N; NaN without any)."""
        return float(self.fn.mean()) if self.fn.size else float("nan")

    def widths(self, mean_width: float = MEAN_WIDTH) -> np.ndarray:
        """Line widths (points): ``mean_width`` · |f_n|/⟨|f_n|⟩."""
        return mean_width * self.fn / self.mean if self.fn.size else np.zeros(0)


def force_chains(snapshot) -> ForceChains:
    """The :class:`ForceChains` of ``snapshot`` (a :class:`dem.Snapshot`, or
    anything with ``particles`` id, x, y and ``contacts`` i, j, fn, kind):
    the contacts of kind ``particle`` with f_n < 0, array by array."""
    P, C = snapshot.particles, snapshot.contacts
    C = C[(C["kind"].to_numpy() == "particle") & (C["fn"].to_numpy() < 0)]
    ids = P["id"].to_numpy()
    xy = P[["x", "y"]].to_numpy(dtype=float)
    xi = xy[ids_to_index(ids, C["i"].to_numpy(), "contacts.i")]
    xj = xy[ids_to_index(ids, C["j"].to_numpy(), "contacts.j")]
    return ForceChains(segments=np.stack([xi, xj], axis=1),
                       fn=np.abs(C["fn"].to_numpy(dtype=float)))


def draw_force_chains(ax, chains: ForceChains, mean_width: float = MEAN_WIDTH, *,
                      cmap=None, norm=None):
    """Add ``chains`` to ``ax`` as one LineCollection of widths
    :meth:`ForceChains.widths`; coloured :data:`CHAIN_COLOUR`, or by |f_n|
    (N) through ``cmap`` and ``norm`` when given.  Returns the collection."""
    from matplotlib.collections import LineCollection

    # the stub wants a sequence of (M, 2) arrays; a (C, 2, 2) array is documented
    lc = LineCollection(chains.segments, linewidths=chains.widths(mean_width),  # type: ignore[arg-type]
                        capstyle="round", zorder=3)
    if cmap is None:
        lc.set_color(CHAIN_COLOUR)
    else:
        lc.set_array(chains.fn)
        lc.set_cmap(cmap)
        lc.set_norm(norm)
    ax.add_collection(lc)
    return lc


def width_legend(ax, chains: ForceChains, mean_width: float = MEAN_WIDTH, **kw) -> None:
    """A legend of the line widths: the mean |f_n| and four times it (N)."""
    from matplotlib.lines import Line2D

    mean = chains.mean
    ax.legend([Line2D([], [], color=CHAIN_COLOUR, lw=mean_width),
               Line2D([], [], color=CHAIN_COLOUR, lw=4 * mean_width)],
              [f"|f_n| = {mean:.0f} N (mean)", f"|f_n| = {4 * mean:.0f} N"],
              title="line width", fontsize=7, title_fontsize=7, **kw)


def draw_disks(ax, xy, r, values=None, cmap=None, vmin=None, vmax=None, face=None,
               fit: bool = True):
    """Add the disks of centres ``xy`` (N, 2) and radii ``r`` (N,) (m) to
    ``ax`` as one EllipseCollection: of colour ``face``, or coloured by
    ``values`` (N,) through ``cmap`` between ``vmin`` and ``vmax`` (NaN as
    0).  With ``fit`` the axes span the disks (a margin of one diameter) at
    equal aspect.  Returns the collection (a mappable for a colourbar)."""
    from matplotlib.collections import EllipseCollection

    ec = EllipseCollection(2 * r, 2 * r, np.zeros(r.size), units="xy", offsets=xy,
                           offset_transform=ax.transData, linewidths=0)
    if values is None:
        ec.set_facecolor(face)
    else:
        ec.set_array(np.nan_to_num(values))
        ec.set_cmap(cmap)
        ec.set_clim(vmin, vmax)
    ax.add_collection(ec)
    if fit:
        pad = 2 * float(r.max())
        ax.set_xlim(xy[:, 0].min() - pad, xy[:, 0].max() + pad)
        ax.set_ylim(xy[:, 1].min() - pad, xy[:, 1].max() + pad)
        ax.set_aspect("equal")
    return ec
