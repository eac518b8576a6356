"""``mpdem animate``: a DEM run's snapshots as an animation, one frame per
snapshot (GIF through Pillow, MP4 through ffmpeg).

Each frame draws the specimen's disks at the snapshot (one
EllipseCollection, :func:`compare.report._snapshot_plot.draw_disks`)
coloured by a field of :data:`FIELDS`, and its force chains over them
(every disk–disk contact in compression, width ∝ |f_n|/⟨|f_n|⟩ of the
frame, :func:`compare.report._snapshot_plot.draw_force_chains`):

``rotation``
    θ_p = θ_k − θ_0, each disk's rotation since snapshot 0 of the run (rad,
    accumulated, counter-clockwise > 0; the snapshots' ``theta_p`` column).
``shear``
    γ = √(((ε11 − ε22)/2)² + ε12²), the deviatoric shear strain of each
    disk's best-fit local deformation from snapshot 0 to the frame
    (:func:`compare.snapshot_strain`, Falk & Langer, neighbours within
    :data:`compare.NEIGHBOUR_RADIUS` mean diameters; accumulated, not
    incremental).
``force``
    the force chains coloured by |f_n| (N per unit thickness) over grey
    disks.

The colour limits are fixed over the animation (the colourbar states them
with their units): ±L for ``rotation`` and [0, L] otherwise, L the largest
over the frames of the 98th percentile of |θ_p|, γ or |f_n| (a few spinning
rattlers or a single peak force do not wash the field out; larger values
take the end colour).  The title gives the snapshot, its axial strain −ε22
(the platens', %) and q/p = (σ11 − σ22)/(−σ11 − σ22) of the interior at
the snapshot's instant (:func:`compare.love_weber` of
:func:`compare.region_mask`).  Everything per frame is array by array
(one collection each for the disks, the chains and the platens).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..measures._strain import _aligned, snapshot_strain
from ..measures._stress import love_weber
from ..sources._region import region_mask
from ..sources._run_dir import open_run, parse_snapshots
from ._figures import _figure
from ._snapshot_plot import ForceChains, draw_disks, draw_force_chains, force_chains

__all__ = ["FIELDS", "SUFFIXES", "FRAME_INCHES", "Frame", "animation_frames", "colour_limits",
           "animate"]

#: the fields a frame's disks can be coloured by (module text)
FIELDS = ("rotation", "shear", "force")
#: the animation files :func:`animate` writes
SUFFIXES = (".gif", ".mp4")
#: the size of a frame (inches; times ``dpi`` in pixels)
FRAME_INCHES = (6.0, 7.5)
#: the percentile of the field over each frame that sets the colour limit
LIMIT_PERCENTILE = 98.0
_CMAPS = {"rotation": "coolwarm", "shear": "YlOrRd", "force": "viridis_r"}
_LABELS = {"rotation": "disk rotation θ_p since snapshot 0 (rad, ccw > 0)",
           "shear": "local shear strain γ since snapshot 0 (–)",
           "force": "normal contact force |f_n| (N per unit thickness)"}
_COLOURED = {"rotation": "disks coloured by θ_p", "shear": "disks coloured by γ",
             "force": "force chains coloured by |f_n|"}


@dataclass(frozen=True, eq=False)
class Frame:
    """One snapshot as an animation frame.

    snapshot : int
        The snapshot index.
    xy : (N, 2) ndarray, m
        Disk centres (the rows of snapshot 0's particles).
    r : (N,) ndarray, m
        Radii.
    values : (N,) ndarray or None
        The field on the disks (rad for ``rotation``, – for ``shear``;
        None for ``force``).
    chains : ForceChains
        The force chains of the snapshot.
    eps_axial : float
        −ε22 of the platens at the snapshot (the history's).
    q_over_p : float
        q/p of the interior at the snapshot's instant (Love–Weber).
    platens : tuple of float
        ``y_bottom``, ``y_top`` (m) where the snapshot has them.
    """

    snapshot: int
    xy: np.ndarray
    r: np.ndarray
    values: np.ndarray | None
    chains: ForceChains
    eps_axial: float
    q_over_p: float
    platens: tuple


def _check_field(field: str) -> None:
    if field not in FIELDS:
        raise ValueError(f"--field {field!r}; expected one of {list(FIELDS)}")


def animation_frames(run, field: str, snapshots) -> list[Frame]:
    """The :class:`Frame` of each snapshot index in ``snapshots`` of the
    :class:`dem.Run` ``run``, the field ``field`` (:data:`FIELDS`) on the
    disks, against snapshot 0."""
    _check_field(field)
    s0 = run.snapshot(0)
    r = s0.particles["r"].to_numpy(dtype=float)
    d = 2.0 * float(run.config.radius)
    eps22 = run.history["eps22"].to_numpy(dtype=float)
    frames = []
    for k in snapshots:
        s = s0 if k == 0 else run.snapshot(k)
        _, xy, a0, a1 = _aligned(s0, s)
        if field == "rotation":
            values = a1 - a0
        elif field == "shear":
            values = snapshot_strain(s0, s, d)[0].gamma
        else:
            values = None
        frames.append(Frame(snapshot=int(k), xy=xy, r=r, values=values, chains=force_chains(s),
                            eps_axial=0.0 - float(eps22[k]),
                            q_over_p=love_weber(s, region_mask(s)).q_over_p,
                            platens=tuple(float(s.boundary[key]) for key in ("y_bottom", "y_top")
                                          if key in s.boundary)))
    return frames


def colour_limits(frames: list[Frame], field: str) -> tuple[float, float]:
    """(vmin, vmax) of the colour scale over all ``frames`` (module text):
    ±L for ``rotation``, (0, L) for ``shear`` and ``force``, L the largest
    :data:`LIMIT_PERCENTILE` percentile of |values| (of |f_n| for
    ``force``) over the frames; L = 1 where that is 0 or undefined."""
    per = []
    for f in frames:
        if field == "force":
            v = f.chains.fn
        else:
            assert f.values is not None         # None for force only
            v = np.abs(f.values)
        v = v[np.isfinite(v)]
        if v.size:
            per.append(float(np.percentile(v, LIMIT_PERCENTILE)))
    top = max(per, default=0.0)
    top = top if top > 0 else 1.0
    return (-top, top) if field == "rotation" else (0.0, top)


def _writer(out: Path, fps: float):
    from matplotlib import animation

    if out.suffix.lower() == ".gif":
        return animation.PillowWriter(fps=fps)  # type: ignore[arg-type]  # stub says int; a float rate works
    return animation.FFMpegWriter(fps=fps)  # type: ignore[arg-type]  # stub says int; a float rate works


def _check_out(out: Path) -> None:
    if out.suffix.lower() not in SUFFIXES:
        raise ValueError(f"--out {out}: expected a file ending in {' or '.join(SUFFIXES)}")
    if out.suffix.lower() == ".mp4":
        from matplotlib import animation

        if not animation.FFMpegWriter.isAvailable():
            raise ValueError(f"--out {out}: an .mp4 needs ffmpeg, which is not installed; "
                             "write a .gif instead (Pillow, no ffmpeg needed)")
    if out.is_dir():
        raise ValueError(f"--out {out}: is a directory; expected a file")


def animate(run_dir: str | os.PathLike, out: str | os.PathLike, field: str = "rotation",
            snapshots: str | Iterable[int] | None = None, *, fps: float = 4.0,
            dpi: int = 100) -> Path:
    """Write the animation of the DEM run of ``run_dir`` (an ``mpdem run``
    directory or its ``dem/``, :func:`compare.sources.open_run`) to ``out``
    (.gif through Pillow; .mp4 needs ffmpeg) and return its path.

    ``field``: one of :data:`FIELDS` (module text); ``snapshots``: None
    (all), a ``--snapshots`` text (:func:`compare.sources.parse_snapshots`:
    indices and ranges START:STOP[:STEP]) or a sequence of indices; one
    frame per chosen snapshot, in order, ``fps`` frames per second, each
    :data:`FRAME_INCHES` × ``dpi`` pixels.  Every input is checked before
    any work (ValueError naming it; FileNotFoundError for a missing run).
    Written to a temporary file beside ``out``, then renamed.
    """
    _check_field(field)
    out = Path(out)
    _check_out(out)
    run = open_run(run_dir)
    if run.n_snapshots == 0:
        raise ValueError(f"{run.path}: the run has no snapshots yet")
    text = snapshots if snapshots is None or isinstance(snapshots, str) else ",".join(
        str(int(k)) for k in snapshots)
    ks = parse_snapshots(text, run.n_snapshots)
    frames = animation_frames(run, field, ks)
    lo, hi = colour_limits(frames, field)

    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    fig = _figure(*FRAME_INCHES)
    ax = fig.add_subplot(1, 1, 1)
    norm = Normalize(lo, hi)
    cb = fig.colorbar(ScalarMappable(norm, _CMAPS[field]), ax=ax, fraction=0.06, pad=0.03,
                      extend="both" if field == "rotation" else "max")
    cb.set_label(f"{_LABELS[field]}; limits fixed over the animation", fontsize=7)
    cb.ax.tick_params(labelsize=7)
    xy = np.concatenate([f.xy for f in frames])
    pad = 2.0 * float(frames[0].r.max())
    (x0, y0), (x1, y1) = xy.min(axis=0) - pad, xy.max(axis=0) + pad
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x1 (m)", fontsize=8)
    ax.set_ylabel("x2 (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    fig.subplots_adjust(left=0.13, right=0.86, bottom=0.07, top=0.9)

    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(f".{out.stem}.partial{out.suffix}")
    writer = _writer(out, fps)
    drawn: list = []
    try:
        with writer.saving(fig, str(part), dpi):
            for f in frames:
                for artist in drawn:
                    artist.remove()
                if field == "force":
                    disks = draw_disks(ax, f.xy, f.r, face="0.88", fit=False)
                    chains = draw_force_chains(ax, f.chains, cmap=_CMAPS[field], norm=norm)
                else:
                    disks = draw_disks(ax, f.xy, f.r, f.values, _CMAPS[field], lo, hi, fit=False)
                    chains = draw_force_chains(ax, f.chains)
                drawn = [disks, chains]
                if f.platens:
                    drawn.append(ax.hlines(f.platens, x0, x1, colors="0.4", lw=2))
                q = f"{f.q_over_p:.3f}" if math.isfinite(f.q_over_p) else "—"
                ax.set_title(f"snapshot {f.snapshot}: −ε22 = {100 * f.eps_axial:.2f} %, "
                             f"q/p = {q} (interior, at the snapshot)\n{_COLOURED[field]}; "
                             f"chain width ∝ |f_n|/⟨|f_n|⟩, ⟨|f_n|⟩ = {f.chains.mean:.0f} N",
                             fontsize=8)
                writer.grab_frame()
        os.replace(part, out)
    finally:
        part.unlink(missing_ok=True)
    return out
