"""Shear band of a DEM biaxial run: local strain, band scan and the figure.

Usage::

    python scripts/dem_band_figure.py RUN_DIR [--out docs/figures/dem_band.png]
        [--window 0.01] [--json band.json]

Small: a short run with a window below its strain, e.g. ``--window 0.001``
on 200 disks to 0.3 % (seconds; tests/test_scripts.py).

Reads a run directory written by ``dem.run_biaxial``, runs
``compare.analyse_band`` (windows of axial strain ``window``, default
1 %: incremental best-fit local strain of Falk & Langer over neighbours
within 1.5 mean diameters, band scans against the shuffled field, the
onset of localisation, and the band of the strain accumulated after the
peak with its two thickness estimators; see that module for the
definitions), prints the windows, writes the analysis as JSON (``--json``)
and draws stress ratio, volumetric strain and the localisation ratio vs
axial strain, the incremental shear strain in the onset window, the
accumulated shear strain after the peak, and the disk rotation relative to
the local continuum rotation after the peak, coloured on the disks.

Only numpy, scipy, pandas and matplotlib are needed besides ``dem`` (to
read the run directory) and ``compare``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from compare import LOCALISATION_ONSET, BandAnalysis, analyse_band, snapshot_strain


def figure(run, result: BandAnalysis, out: Path) -> None:
    """Stress ratio and volume change; incremental shear strain at the
    onset window; accumulated shear strain after the peak with the band
    line; rotation relative to the local continuum rotation after the peak."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = run.history
    d = 2.0 * run.config.radius
    eps = -h["eps22"].to_numpy()
    fig = plt.figure(figsize=(13, 6.4))
    gs = fig.add_gridspec(2, 4, width_ratios=[1.3, 1, 1, 1])
    ax = fig.add_subplot(gs[0, 0])
    ax.plot(100 * eps, h["q_over_p"], "k-")
    ax.set_ylabel("q/p = (σ11 − σ22)/(−σ11 − σ22)")
    ax.grid(alpha=0.3)
    ax2 = fig.add_subplot(gs[1, 0], sharex=ax)
    ev = (1 + h["eps11"]) * (1 + h["eps22"]) - 1
    ax2.plot(100 * eps, 100 * ev, "b-", label="volumetric strain (dilation > 0)")
    ax2.plot(100 * eps, 100 * h["void_fraction"], "g--", label="void fraction ν")
    ax2.set_xlabel("axial strain −ε22 (%)")
    ax2.set_ylabel("%")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    ws, on, band = result.windows, result.onset, result.band
    loc = [w.localisation for w in ws]
    ax3 = ax.twinx()
    ax3.step([100 * w.eps_to for w in ws], loc, "r-", where="pre", lw=0.8)
    ax3.axhline(LOCALISATION_ONSET, color="r", ls=":", lw=0.8)
    ax3.set_ylabel("localisation ratio (red)", color="r", fontsize=8)
    if on is not None:
        for a in (ax, ax2):
            a.axvspan(100 * on.eps_from, 100 * on.eps_to, color="orange", alpha=0.3)
    w = on if on is not None else ws[0]
    x1, r1, strain, _ = _fields(run, w.k0, w.k1, d)
    gamma = strain.gamma
    _disks(fig.add_subplot(gs[:, 1]), x1, r1, gamma, "viridis", 0, np.nanpercentile(gamma, 98),
           f"incremental shear strain, −ε22 {100*w.eps_from:.1f}→{100*w.eps_to:.1f} %\n"
           f"({'onset window' if on is not None else 'first window'}; strip scan: "
           f"{w.angle_to_x1_deg:.0f}° to x1)")
    x1, _, strain, rel = _fields(run, band.k0, band.k1, d)
    gamma = strain.gamma
    _disks(fig.add_subplot(gs[:, 2]), x1, r1, gamma, "viridis", 0, np.nanpercentile(gamma, 98),
           f"shear strain after the peak, {100*band.eps_from:.1f}→{100*band.eps_to:.1f} %\n"
           f"band {band.angle_to_x1_deg:.0f}° to x1, FWHM {band.thickness_d:.1f} d "
           f"(erf {band.thickness_erf_d:.1f} d)")
    lim = np.nanpercentile(np.abs(rel), 95)
    _disks(fig.add_subplot(gs[:, 3]), x1, r1, rel, "coolwarm", -lim, lim,
           f"rotation − local continuum rotation (rad)\n{100*band.eps_from:.1f}→"
           f"{100*band.eps_to:.1f} %, ccw > 0")
    cfg = run.config
    txt = (f"N = {cfg.n_particles}, μ = {cfg.mu}, rolling {cfg.rolling} (η = {cfg.rolling_eta}), "
           f"platen μ = {cfg.platen_friction}, {cfg.lateral_boundary} boundary, I = {cfg.inertial_number:g}; "
           f"peak q/p {result.peak_q_over_p:.3f} at {100*result.peak_axial_strain:.2f} %; "
           + (f"localised in −ε22 {100*on.eps_from:.1f}–{100*on.eps_to:.1f} %" if on
              else "no localisation detected"))
    fig.suptitle(txt, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=80)
    plt.close(fig)


def _fields(run, k0: int, k1: int, d: float):
    """Positions (N, 2) m and radii (N,) m of the disks in snapshot k1, the
    local strain k0 → k1 and the rotation relative to the continuum rotation
    (rad), all in the row order of snapshot k0."""
    s0, s1 = run.snapshot(k0), run.snapshot(k1)
    strain, rel = snapshot_strain(s0, s1, d)
    p1 = s1.particles.set_index("id").loc[s0.particles["id"].to_numpy()]
    return p1[["x", "y"]].to_numpy(), p1["r"].to_numpy(), strain, rel


def _disks(ax, x, r, c, cmap, vmin, vmax, title):
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    pc = PatchCollection([Circle((a, b), rr) for (a, b), rr in zip(x, r)], cmap=cmap,
                         linewidths=0)
    pc.set_array(np.nan_to_num(c))
    pc.set_clim(vmin, vmax)
    ax.add_collection(pc)
    ax.set_xlim(x[:, 0].min() - 2 * r.max(), x[:, 0].max() + 2 * r.max())
    ax.set_ylim(x[:, 1].min() - 2 * r.max(), x[:, 1].max() + 2 * r.max())
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=8)
    ax.figure.colorbar(pc, ax=ax, fraction=0.05, pad=0.02)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--out", default="docs/figures/dem_band.png")
    ap.add_argument("--window", type=float, default=0.01, help="axial strain window")
    ap.add_argument("--json", default=None, help="write the analysis as JSON here")
    a = ap.parse_args(argv)
    import dem
    run = dem.load_run(a.run_dir)
    result = analyse_band(run, a.window)
    for w in result.windows:
        print(f"-eps22 {100*w.eps_from:5.2f} -> {100*w.eps_to:5.2f} %: beta {w.beta_deg:5.1f} deg, "
              f"concentration {w.concentration:5.2f} (shuffled {w.concentration_shuffled:4.2f}, "
              f"ratio {w.localisation:4.2f}), FWHM {w.thickness_d:5.2f} d")
    on, b = result.onset, result.band
    print("peak q/p", round(result.peak_q_over_p, 4), "at -eps22", result.peak_axial_strain)
    print("onset:", "none" if on is None else f"-eps22 {100*on.eps_from:.2f} -> {100*on.eps_to:.2f} %")
    print(f"band after the peak: beta {b.beta_deg:.0f} deg ({b.angle_to_x1_deg:.0f} deg to x1), "
          f"localisation ratio {b.localisation:.2f}, FWHM {b.thickness_d:.2f} d, "
          f"erf FWHM {b.thickness_erf_d:.2f} d; median FWHM of the 1 % windows after the peak "
          f"{b.thickness_windows_median_d:.2f} d")
    if a.json:
        Path(a.json).write_text(json.dumps(result.to_dict(), indent=2))
    figure(run, result, Path(a.out))
    print("wrote", a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
