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
* scans band directions beta (1 degree steps, band at beta to x1,
  counter-clockwise): the mean of gamma in strips parallel to the band
  (5 d wide for the windows, 8 d for the accumulated field; disks within
  3 d of a platen excluded); contrast = max strip mean / overall mean; the
  same scan of the field with gamma shuffled among the disks gives the
  contrast that heterogeneity alone produces;
* calls the deformation localised from the first window that starts two
  consecutive windows each with a contrast at least ``LOCALISATION_ONSET``
  (= 2) times the shuffled one and the same band (direction within 10
  degrees, position within 5 d): one window alone is not enough, since
  transient microbands give high contrasts before the peak;
* measures the band of the accumulated strain from the peak of q/p to the
  end: direction, and thickness two ways, the FWHM of a Gaussian fitted to
  the 0.5 d strain profile and the erf fit of the tangential non-affine
  displacement across the band (FWHM = 2.355 w), in mean diameters; both
  are near the resolution of the 1.5 d neighbourhood;
* draws stress ratio, volumetric strain and the localisation ratio vs
  axial strain, the incremental shear strain in the onset window, the
  accumulated shear strain after the peak, and the disk rotation relative
  to the local continuum rotation after the peak, coloured on the disks.

Only numpy, scipy, pandas and matplotlib are needed besides ``dem``
(to read the run directory).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np
from scipy.optimize import curve_fit
from scipy.spatial import cKDTree

LOCALISATION_ONSET = 2.0  # band contrast / contrast of the shuffled field
PERSIST_ANGLE = 10.0  # degrees: the same band in two consecutive windows ...
PERSIST_SHIFT = 5.0  # ... and within 5 mean diameters
STRIP_WIDTH = 5  # mean diameters, strips of the window scans
BAND_STRIP_WIDTH = 8  # mean diameters, strips of the scan of the accumulated field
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


def _strip_profile(xi: np.ndarray, v: np.ndarray, d: float, width: int):
    """Mean of v in strips ``width`` d wide (moving sum of 1 d bins); returns
    (centres, means) of strips holding at least 5 disks per bin."""
    k = np.floor((xi - xi.min()) / d).astype(int)
    cnt = np.bincount(k)
    s = np.bincount(k, weights=v)
    ker = np.ones(width)
    cs = np.convolve(s, ker, "valid")
    cc = np.convolve(cnt, ker, "valid")
    m = cc >= 5 * width
    centre = xi.min() + (np.arange(cs.shape[0]) + 0.5 * width) * d
    return centre[m], cs[m] / cc[m]


def band_scan(x: np.ndarray, value: np.ndarray, d: float, keep: np.ndarray,
              strip: int = STRIP_WIDTH, betas_deg: np.ndarray | None = None) -> dict[str, float]:
    """Direction and position of the band of ``value`` (N,) at positions x (m).

    For each direction beta (band at beta to x1, counter-clockwise, in
    [0, 180)), the mean of ``value`` in strips ``strip`` d wide parallel to
    the band; contrast = max strip mean / overall mean.  Returns dict with
    ``beta_deg``, ``angle_to_x1_deg`` (acute angle, 0 ... 90), ``contrast``,
    ``xi0`` (band position along its normal n = (-sin beta, cos beta), m)
    and ``thickness_d`` (FWHM of a Gaussian fitted to the 0.5 d profile,
    mean diameters; nan if the fit fails)."""
    if betas_deg is None:
        betas_deg = np.arange(0.0, 180.0, 1.0)
    xs, vs = x[keep], value[keep]
    good = np.isfinite(vs)
    xs, vs = xs[good], vs[good]
    mean = vs.mean()
    best = (-1.0, 0.0, 0.0)
    for b in np.radians(betas_deg):
        nrm = np.array([-math.sin(b), math.cos(b)])
        c_xi, prof = _strip_profile(xs @ nrm, vs, d, strip)
        if prof.size and prof.max() / mean > best[0]:
            best = (prof.max() / mean, b, c_xi[np.argmax(prof)])
    c, b, xi0 = best
    nrm = np.array([-math.sin(b), math.cos(b)])
    xi = xs @ nrm
    sel = np.abs(xi - xi0) < 10 * d
    h = 0.5 * d
    k = np.floor((xi[sel] - (xi0 - 10 * d)) / h).astype(int)
    cnt = np.bincount(k)
    sm = np.bincount(k, weights=vs[sel])
    m = cnt >= 3
    xc = xi0 - 10 * d + (np.nonzero(m)[0] + 0.5) * h
    prof = sm[m] / cnt[m]
    thick = float("nan")
    try:
        p0 = (prof.min(), prof.max() - prof.min(), xi0, 1.5 * d)
        with warnings.catch_warnings():  # covariance not needed
            warnings.simplefilter("ignore")
            popt, _ = curve_fit(lambda z, c0, a, z0, w: c0 + a * np.exp(-0.5 * ((z - z0) / w) ** 2),
                                xc, prof, p0=p0, maxfev=5000)
        fwhm = 2.3548 * abs(popt[3]) / d
        if popt[1] > 0 and abs(popt[2] - xi0) < 5 * d and 0.3 < fwhm < 15.0:
            thick = fwhm
    except (RuntimeError, ValueError):
        pass
    bd = float(np.degrees(b))
    return {"beta_deg": bd, "angle_to_x1_deg": min(bd, 180.0 - bd), "contrast": float(c),
            "xi0": float(xi0), "thickness_d": thick}


def displacement_width(x0: np.ndarray, x1: np.ndarray, d: float, keep: np.ndarray,
                       beta_deg: float, xi0: float) -> float:
    """Band thickness from the tangential displacement across the band.

    Fits u_t = u0 + g1 xi + g2 zeta + (D/2)[1 + erf((xi - xi0)/(sqrt(2) w))]
    to the displacement along the band (s = (cos beta, sin beta)) of the
    disks within 12 d of it (xi across, zeta along the band; the linear
    terms take the homogeneous part) and returns the strain FWHM 2.355 w in
    mean diameters (nan if the fit fails)."""
    from scipy.special import erf
    b = math.radians(beta_deg)
    s = np.array([math.cos(b), math.sin(b)])
    nrm = np.array([-math.sin(b), math.cos(b)])
    x0k, x1k = x0[keep], x1[keep]
    xi = x0k @ nrm
    sel = np.abs(xi - xi0) < 12 * d
    ut = (x1k[sel] - x0k[sel]) @ s
    z, zeta = xi[sel], x0k[sel] @ s
    zeta = zeta - zeta.mean()

    def model(q, u0, g1, g2, D, q0, w):
        xi_, ze_ = q
        return u0 + g1 * (xi_ - xi0) + g2 * ze_ + 0.5 * D * (1 + erf((xi_ - q0) / (math.sqrt(2) * w)))

    try:
        p0 = (np.percentile(ut, 5), 0.0, 0.0, np.percentile(ut, 95) - np.percentile(ut, 5), xi0, d)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            popt, _ = curve_fit(model, np.vstack([z, zeta]), ut, p0=p0, maxfev=10000)
        fwhm = 2.3548 * abs(popt[5]) / d
        return float(fwhm) if 0.3 < fwhm < 20.0 and abs(popt[4] - xi0) < 6 * d else float("nan")
    except (RuntimeError, ValueError):
        return float("nan")


def _keep(x0: np.ndarray, boundary: dict, d: float) -> np.ndarray:
    yb, yt = boundary["y_bottom"], boundary["y_top"]
    return (x0[:, 1] > yb + PLATEN_EXCLUSION * d) & (x0[:, 1] < yt - PLATEN_EXCLUSION * d)


def analyse(run, window: float = 0.01, seed: int = 0) -> dict:
    """Band scan for consecutive windows of axial strain, the localisation
    onset, and the band of the accumulated strain from the peak stress to
    the end of the run."""
    h = run.history
    eps = -h["eps22"].to_numpy()
    d = 2.0 * run.config.radius_mean
    step = max(1, int(round(window / run.config.output_every)))
    rng = np.random.default_rng(seed)
    windows = []
    for k0 in range(0, run.n_snapshots - step, step):
        k1 = k0 + step
        s0, s1 = run.snapshot(k0), run.snapshot(k1)
        x0 = s0.particles[["x", "y"]].to_numpy()
        x1 = s1.particles[["x", "y"]].to_numpy()
        gamma, _ = local_strain(x0, x1, d)
        keep = _keep(x0, s0.boundary, d)
        res = band_scan(x0, gamma, d, keep)
        shuffled = gamma.copy()
        shuffled[keep] = rng.permutation(gamma[keep])
        ref = band_scan(x0, shuffled, d, keep)["contrast"]
        res.update({"k0": k0, "k1": k1, "eps_from": float(eps[k0]), "eps_to": float(eps[k1]),
                    "contrast_shuffled": ref, "localisation": res["contrast"] / ref})
        windows.append(res)
    q = h["stress_ratio"].to_numpy()
    kpk = int(np.nanargmax(q))
    onset = None
    for w0, w1 in zip(windows, windows[1:]):
        db = abs((w1["beta_deg"] - w0["beta_deg"] + 90.0) % 180.0 - 90.0)
        if (w0["localisation"] >= LOCALISATION_ONSET and w1["localisation"] >= LOCALISATION_ONSET
                and db <= PERSIST_ANGLE and abs(w1["xi0"] - w0["xi0"]) <= PERSIST_SHIFT * d):
            onset = w0
            break
    # the band of the accumulated strain after the peak
    k0, k1 = kpk, run.n_snapshots - 1
    s0, s1 = run.snapshot(k0), run.snapshot(k1)
    x0 = s0.particles[["x", "y"]].to_numpy()
    x1 = s1.particles[["x", "y"]].to_numpy()
    gamma, _ = local_strain(x0, x1, d)
    keep = _keep(x0, s0.boundary, d)
    band = band_scan(x0, gamma, d, keep, strip=BAND_STRIP_WIDTH)
    shuffled = gamma.copy()
    shuffled[keep] = rng.permutation(gamma[keep])
    band["contrast_shuffled"] = band_scan(x0, shuffled, d, keep, strip=BAND_STRIP_WIDTH)["contrast"]
    band["localisation"] = band["contrast"] / band["contrast_shuffled"]
    band["thickness_erf_d"] = displacement_width(x0, x1, d, keep, band["beta_deg"], band["xi0"])
    band.update({"k0": k0, "k1": k1, "eps_from": float(eps[k0]), "eps_to": float(eps[k1])})
    after = [w["thickness_d"] for w in windows
             if w["eps_from"] >= eps[kpk] - 1e-12 and np.isfinite(w["thickness_d"])]
    band["thickness_windows_median_d"] = float(np.median(after)) if after else float("nan")
    return {"windows": windows, "onset": onset, "band": band,
            "peak_stress_ratio": float(q[kpk]), "peak_axial_strain": float(eps[kpk]),
            "window": window, "localisation_onset": LOCALISATION_ONSET,
            "strip_width_d": STRIP_WIDTH, "band_strip_width_d": BAND_STRIP_WIDTH,
            "neighbour_radius_d": NEIGHBOUR_RADIUS}


def figure(run, result: dict, out: Path) -> None:
    """Stress ratio and volume change; incremental shear strain at the
    onset window; accumulated shear strain after the peak with the band
    line; rotation relative to the local continuum rotation after the peak."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = run.history
    d = 2.0 * run.config.radius_mean
    eps = -h["eps22"].to_numpy()
    fig = plt.figure(figsize=(13, 6.4))
    gs = fig.add_gridspec(2, 4, width_ratios=[1.3, 1, 1, 1])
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
    ws, on, band = result["windows"], result["onset"], result["band"]
    loc = [w["localisation"] for w in ws]
    ax3 = ax.twinx()
    ax3.step([100 * w["eps_to"] for w in ws], loc, "r-", where="pre", lw=0.8)
    ax3.axhline(LOCALISATION_ONSET, color="r", ls=":", lw=0.8)
    ax3.set_ylabel("band contrast / shuffled (red)", color="r", fontsize=8)
    if on is not None:
        for a in (ax, ax2):
            a.axvspan(100 * on["eps_from"], 100 * on["eps_to"], color="orange", alpha=0.3)
    w = on if on is not None else ws[0]
    s0, s1 = run.snapshot(w["k0"]), run.snapshot(w["k1"])
    x0, x1 = s0.particles[["x", "y"]].to_numpy(), s1.particles[["x", "y"]].to_numpy()
    r1 = s1.particles["r"].to_numpy()
    gamma, _ = local_strain(x0, x1, d)
    _disks(fig.add_subplot(gs[:, 1]), x1, r1, gamma, "viridis", 0, np.nanpercentile(gamma, 98),
           f"incremental shear strain, −ε22 {100*w['eps_from']:.1f}→{100*w['eps_to']:.1f} %\n"
           f"({'onset window' if on is not None else 'first window'}; strip scan: "
           f"{w['angle_to_x1_deg']:.0f}° to x1)")
    s0, s1 = run.snapshot(band["k0"]), run.snapshot(band["k1"])
    x0, x1 = s0.particles[["x", "y"]].to_numpy(), s1.particles[["x", "y"]].to_numpy()
    gamma, rot = local_strain(x0, x1, d)
    _disks(fig.add_subplot(gs[:, 2]), x1, r1, gamma, "viridis", 0, np.nanpercentile(gamma, 98),
           f"shear strain after the peak, {100*band['eps_from']:.1f}→{100*band['eps_to']:.1f} %\n"
           f"band {band['angle_to_x1_deg']:.0f}° to x1, FWHM {band['thickness_d']:.1f} d "
           f"(erf {band['thickness_erf_d']:.1f} d)")
    rel = (s1.particles["angle"].to_numpy() - s0.particles["angle"].to_numpy()) - rot
    lim = np.nanpercentile(np.abs(rel), 95)
    _disks(fig.add_subplot(gs[:, 3]), x1, r1, rel, "coolwarm", -lim, lim,
           f"rotation − local continuum rotation (rad)\n{100*band['eps_from']:.1f}→"
           f"{100*band['eps_to']:.1f} %, ccw > 0")
    cfg = run.config
    txt = (f"N = {cfg.n_particles}, μ = {cfg.friction}, rolling {cfg.rolling} (η = {cfg.rolling_eta}), "
           f"platen μ = {cfg.platen_friction}, {cfg.lateral_boundary} boundary, I = {cfg.inertial_number:g}; "
           f"peak q/p {result['peak_stress_ratio']:.3f} at {100*result['peak_axial_strain']:.2f} %; "
           + (f"localised in −ε22 {100*on['eps_from']:.1f}–{100*on['eps_to']:.1f} %" if on
              else "no localisation detected"))
    fig.suptitle(txt, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=80)
    plt.close(fig)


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
    result = analyse(run, a.window)
    for w in result["windows"]:
        print(f"-eps22 {100*w['eps_from']:5.2f} -> {100*w['eps_to']:5.2f} %: beta {w['beta_deg']:5.1f} deg, "
              f"contrast {w['contrast']:5.2f} (shuffled {w['contrast_shuffled']:4.2f}, ratio "
              f"{w['localisation']:4.2f}), FWHM {w['thickness_d']:5.2f} d")
    on, b = result["onset"], result["band"]
    print("peak q/p", round(result["peak_stress_ratio"], 4), "at -eps22", result["peak_axial_strain"])
    print("onset:", "none" if on is None else f"-eps22 {100*on['eps_from']:.2f} -> {100*on['eps_to']:.2f} %")
    print(f"band after the peak: beta {b['beta_deg']:.0f} deg ({b['angle_to_x1_deg']:.0f} deg to x1), "
          f"contrast ratio {b['localisation']:.2f}, FWHM {b['thickness_d']:.2f} d, "
          f"erf FWHM {b['thickness_erf_d']:.2f} d; median FWHM of the 1 % windows after the peak "
          f"{b['thickness_windows_median_d']:.2f} d")
    if a.json:
        Path(a.json).write_text(json.dumps(result, indent=2))
    figure(run, result, Path(a.out))
    print("wrote", a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
