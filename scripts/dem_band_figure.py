"""Shear band of a DEM biaxial run: local strain, band scan and the figure.

Usage::

    python scripts/dem_band_figure.py RUN_DIR [--out docs/figures/dem_band.png]
        [--window 0.01] [--json band.json]

Reads a run directory written by ``dem.run_biaxial`` and

* computes, for each window of axial strain ``window`` (default 1 %),
  the incremental best-fit local strain of each disk (Falk & Langer 1998,
  neighbours within 1.5 mean diameters, small-strain deviatoric measure
  gamma = sqrt(((e11 - e22) / 2)^2 + e12^2)), and the disk rotation
  relative to the local continuum rotation;
* scans band directions beta (1 degree steps, angle of the band to x1):
  projects gamma on xi = x . n(beta) (n the band normal), bins the profile
  in 1 d bins (disks within 3 d of a platen excluded) and takes the beta of
  maximum contrast = max(bin mean) / mean;
* calls the deformation localised from the first window whose contrast
  exceeds ``CONTRAST_ONSET`` (= 3);
* measures the thickness as the FWHM of a Gaussian fitted to the profile
  (0.5 d bins) around the peak, in mean diameters (near the resolution of
  the 1.5 d neighbourhood; stated as such);
* draws stress ratio and volumetric strain vs axial strain, the
  incremental shear strain at the onset window and at a later window, and
  the rotation relative to the mean over the loading, coloured on the
  disks.

Only numpy, scipy, pandas and matplotlib are needed besides ``dem``
(to read the run directory).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import curve_fit
from scipy.spatial import cKDTree

CONTRAST_ONSET = 3.0
NEIGHBOUR_RADIUS = 1.5  # mean diameters
PLATEN_EXCLUSION = 3.0  # mean diameters


def local_strain(x0: np.ndarray, x1: np.ndarray, d: float,
                 radius: float = NEIGHBOUR_RADIUS) -> tuple[np.ndarray, np.ndarray]:
    """Best-fit incremental strain of each disk between positions x0 and x1
    ((N, 2), m).  Returns (gamma (N,), rotation (N,)): deviatoric strain
    sqrt(((e11-e22)/2)^2 + e12^2) and continuum rotation (F21 - F12)/2 of
    the best-fit deformation gradient over neighbours within radius * d
    (reference configuration).  Disks with fewer than 2 neighbours: nan."""
    n = x0.shape[0]
    pairs = cKDTree(x0).query_pairs(radius * d, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    r0 = x0[j] - x0[i]
    r1 = x1[j] - x1[i]
    X = np.zeros((n, 2, 2))
    Y = np.zeros((n, 2, 2))
    xr = np.einsum("ka,kb->kab", r1, r0)
    yr = np.einsum("ka,kb->kab", r0, r0)
    for a in (i, j):  # the pair counts for both disks (r -> -r leaves r r^T unchanged)
        np.add.at(X, a, xr)
        np.add.at(Y, a, yr)
    cnt = np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
    ok = (cnt >= 2) & (np.abs(np.linalg.det(Y)) > 1e-12 * d ** 4)
    F = np.full((n, 2, 2), np.nan)
    F[ok] = X[ok] @ np.linalg.inv(Y[ok])
    e = 0.5 * (F + np.transpose(F, (0, 2, 1))) - np.eye(2)
    gamma = np.sqrt((0.5 * (e[:, 0, 0] - e[:, 1, 1])) ** 2 + e[:, 0, 1] ** 2)
    rot = 0.5 * (F[:, 1, 0] - F[:, 0, 1])
    return gamma, rot


def band_scan(x: np.ndarray, value: np.ndarray, d: float, keep: np.ndarray,
              betas_deg: np.ndarray | None = None) -> dict[str, float]:
    """Direction and position of the band of ``value`` (N,) at positions x.

    Returns dict with ``angle_deg`` (band to x1, in [0, 180)), ``contrast``,
    ``xi0`` (band position along its normal, m) and ``thickness_d`` (FWHM in
    mean diameters)."""
    if betas_deg is None:
        betas_deg = np.arange(0.0, 180.0, 1.0)
    xs, vs = x[keep], value[keep]
    good = np.isfinite(vs)
    xs, vs = xs[good], vs[good]
    mean = vs.mean()
    best = (-1.0, 0.0, 0.0)
    for b in np.radians(betas_deg):
        nrm = np.array([-math.sin(b), math.cos(b)])
        xi = xs @ nrm
        k = np.floor((xi - xi.min()) / d).astype(int)
        cnt = np.bincount(k)
        s = np.bincount(k, weights=vs)
        m = cnt >= 5
        prof = s[m] / cnt[m]
        c = prof.max() / mean
        if c > best[0]:
            kk = np.nonzero(m)[0][np.argmax(prof)]
            best = (c, b, xi.min() + (kk + 0.5) * d)
    c, b, xi0 = best
    nrm = np.array([-math.sin(b), math.cos(b)])
    xi = xs @ nrm
    # thickness: Gaussian + offset fitted to the 0.5 d profile within 10 d
    sel = np.abs(xi - xi0) < 10 * d
    h = 0.5 * d
    k = np.floor((xi[sel] - (xi0 - 10 * d)) / h).astype(int)
    cnt = np.bincount(k)
    s = np.bincount(k, weights=vs[sel])
    m = cnt >= 3
    xc = xi0 - 10 * d + (np.nonzero(m)[0] + 0.5) * h
    prof = s[m] / cnt[m]
    thick = float("nan")
    try:
        p0 = (prof.min(), prof.max() - prof.min(), xi0, 1.5 * d)
        popt, _ = curve_fit(lambda z, c0, a, z0, w: c0 + a * np.exp(-0.5 * ((z - z0) / w) ** 2),
                            xc, prof, p0=p0, maxfev=5000)
        thick = 2.3548 * abs(popt[3]) / d
        xi0 = float(popt[2])
    except (RuntimeError, ValueError):
        pass
    return {"angle_deg": float(np.degrees(b)), "contrast": float(c), "xi0": float(xi0),
            "thickness_d": thick}


def analyse(run, window: float = 0.01) -> dict:
    """Band scan for consecutive windows of axial strain; returns a dict with
    per-window results and the onset."""
    h = run.history
    eps = -h["eps22"].to_numpy()
    d = 2.0 * run.config.radius_mean
    step = max(1, int(round(window / run.config.output_every)))
    windows = []
    for k0 in range(0, run.n_snapshots - step, step):
        k1 = k0 + step
        s0, s1 = run.snapshot(k0), run.snapshot(k1)
        p0, p1 = s0.particles, s1.particles
        x0 = p0[["x", "y"]].to_numpy()
        x1 = p1[["x", "y"]].to_numpy()
        gamma, rot = local_strain(x0, x1, d)
        yb, yt = s0.boundary["y_bottom"], s0.boundary["y_top"]
        keep = (x0[:, 1] > yb + PLATEN_EXCLUSION * d) & (x0[:, 1] < yt - PLATEN_EXCLUSION * d)
        res = band_scan(x0, gamma, d, keep)
        res.update({"k0": k0, "k1": k1, "eps_from": float(eps[k0]), "eps_to": float(eps[k1])})
        windows.append(res)
    onset = next((w for w in windows if w["contrast"] >= CONTRAST_ONSET), None)
    q = h["stress_ratio"].to_numpy()
    kpk = int(np.nanargmax(q))
    return {"windows": windows, "onset": onset, "peak_stress_ratio": float(q[kpk]),
            "peak_axial_strain": float(eps[kpk]), "window": window,
            "contrast_onset": CONTRAST_ONSET}


def figure(run, result: dict, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    h = run.history
    d = 2.0 * run.config.radius_mean
    eps = -h["eps22"].to_numpy()
    fig = plt.figure(figsize=(13, 6.2))
    gs = fig.add_gridspec(2, 4, width_ratios=[1.25, 1, 1, 1])
    ax = fig.add_subplot(gs[0, 0])
    ax.plot(100 * eps, h["stress_ratio"], "k-")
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
    ws = result["windows"]
    on = result["onset"]
    for a in (ax, ax2):
        if on is not None:
            a.axvspan(100 * on["eps_from"], 100 * on["eps_to"], color="orange", alpha=0.3)
    # panels: onset window, a late window, accumulated rotation
    late = ws[-1] if ws else None
    picks = [("onset" if on is not None else "first window", on if on is not None else ws[0]),
             ("last window", late)]
    for col, (label, w) in enumerate(picks, start=1):
        axm = fig.add_subplot(gs[:, col])
        s0, s1 = run.snapshot(w["k0"]), run.snapshot(w["k1"])
        p0, p1 = s0.particles, s1.particles
        x0 = p0[["x", "y"]].to_numpy()
        x1 = p1[["x", "y"]].to_numpy()
        gamma, _ = local_strain(x0, x1, d)
        _disks(axm, x1, p1["r"].to_numpy(), gamma, "viridis",
               np.nanpercentile(gamma, 1), np.nanpercentile(gamma, 99), PatchCollection, Circle,
               f"incremental shear strain\n−ε22 {100*w['eps_from']:.2f}→{100*w['eps_to']:.2f} % ({label})\n"
               f"band {w['angle_deg']:.0f}° to x1, contrast {w['contrast']:.1f}, "
               f"FWHM {w['thickness_d']:.1f} d")
    axr = fig.add_subplot(gs[:, 3])
    s0, s1 = run.snapshot(0), run.snapshot(-1)
    p0, p1 = s0.particles, s1.particles
    rot = p1["angle"].to_numpy() - p0["angle"].to_numpy()
    rel = rot - rot.mean()
    lim = np.nanpercentile(np.abs(rel), 98)
    _disks(axr, p1[["x", "y"]].to_numpy(), p1["r"].to_numpy(), rel, "coolwarm", -lim, lim,
           PatchCollection, Circle,
           f"rotation − mean (rad), 0→{100*eps[-1]:.1f} %\n(ccw > 0)")
    txt = (f"N = {run.config.n_particles}, μ = {run.config.friction}, rolling {run.config.rolling}"
           f" (η = {run.config.rolling_eta}), platen μ = {run.config.platen_friction}, "
           f"I = {run.config.inertial_number:g}; peak q/p {result['peak_stress_ratio']:.3f} "
           f"at {100*result['peak_axial_strain']:.2f} %; "
           + (f"localised at −ε22 ≤ {100*on['eps_to']:.2f} %" if on else "no localisation detected"))
    fig.suptitle(txt, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)


def _disks(ax, x, r, c, cmap, vmin, vmax, PatchCollection, Circle, title):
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
    result = analyse(run, a.window)
    for w in result["windows"]:
        print(f"-eps22 {100*w['eps_from']:5.2f} -> {100*w['eps_to']:5.2f} %: angle {w['angle_deg']:5.1f} deg, "
              f"contrast {w['contrast']:5.2f}, FWHM {w['thickness_d']:5.2f} d")
    on = result["onset"]
    print("onset:", "none" if on is None else f"-eps22 <= {100*on['eps_to']:.2f} %")
    if a.json:
        Path(a.json).write_text(json.dumps(result, indent=2))
    figure(run, result, Path(a.out))
    print("wrote", a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
