"""The jamming coordination law Z(φ) = Z_c + z0 (φ − φ_c)^β fitted to a
series of frictionless spring-law DEM packings (issue #16 item 1).

    python scripts/jamming_fit.py run [--n 1000] [--packings DIR] [--small] [--out DIR]
        compacts the series (:data:`KN_OVER_P` × :data:`SEEDS`, N disks,
        friction 0, spring law, kn = kt = 4e7 N/m, the confining pressure
        p = kn / kn_over_p), measures each packing (:func:`measure_packing`), writes
        docs/data/jamming_series.csv, then does ``fit``.  ``--packings``
        keeps the packings there (and reuses them).  ``--small``: 200 disks,
        seed 0 only (:data:`SMALL`; six packings, about 30 s).
    python scripts/jamming_fit.py fit [--out DIR]
        fits Z_mech(φ) of docs/data/jamming_series.csv (:func:`fit_series`),
        writes docs/data/jamming_fit.json and docs/figures/jamming_fit.png
        (the data, the fit, (2.16)) and prints the fit.

``--out DIR`` reads and writes DIR/data/ and DIR/figures/ instead of the
repository's docs/ (``fit --out DIR`` of a copy of the series takes a
second; tests/test_scripts.py runs that, and ``run --small`` as a slow
test).

The measures are compare's, on the interior of the packing (2 mean
diameters from the compaction walls, :data:`compare.DEFAULT_EXCLUDE`):
φ = 1 − ν_true (the area outside the union of the disks over the power
cells, :func:`compare.void_fraction`), Z (compressive disk–disk contacts
per interior disk) and Z_mech with its rattlers (Thornton's: disks with 0
or 1 contact, :func:`compare.fabric`).  docs/findings.md, "A jamming
coordination law", states the result.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import curve_fit
from scipy.spatial import cKDTree

import compare
import continuum
import dem

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
SERIES_CSV, FIT_JSON, FIGURE = (DOCS / "data" / "jamming_series.csv",
                                DOCS / "data" / "jamming_fit.json",
                                DOCS / "figures" / "jamming_fit.png")

#: the stiffness numbers kn/p of the series (p = KN / kn_over_p) and the seeds of each
KN_OVER_P = (20.0, 46.0, 100.0, 220.0, 460.0, 1000.0)
SEEDS = (0, 1, 2)
#: ``run --small``: disks per packing and the seeds
SMALL = {"n": 200, "seeds": (0,)}
KN = 4.0e7  # N/m, kn = kt (the paper's)
#: the columns of docs/data/jamming_series.csv
SERIES_COLUMNS = ("kn_over_p", "seed", "n_particles", "confining_pressure", "phi", "nu_true",
                  "nu_true_se", "nu", "nu_box", "n_region", "Z", "Z_mech", "rattler_fraction",
                  "delta_mean_over_R", "cpu_s")
#: the literature: 2D frictionless disks (O'Hern, Silbert, Liu & Nagel,
#: PRE 68, 011306 (2003)): isostatic Z_c = 2d, φ_c ≈ 0.84, Z − Z_c ∝ (φ − φ_c)^½
LITERATURE = {"z_c": 4.0, "phi_c": 0.84, "beta": 0.5}
#: start of the least-squares iteration (z_c, z0, phi_c, beta)
P0 = (4.0, 3.5, 0.83, 0.5)
NAMES = ("z_c", "z0", "phi_c", "beta")


def series_config(kn_over_p: float, seed: int, n: int) -> dem.BiaxialConfig:
    """The packing of one point of the series: frictionless compaction under
    the spring law at the stiffness number ``kn_over_p`` (p = KN / kn_over_p, N/m)."""
    return dem.BiaxialConfig(n_particles=n, contact_law="spring", kn=KN, kt=KN, mu=0.0,
                             compaction_friction=0.0, platen_friction=0.0, rolling="none",
                             confining_pressure=KN / kn_over_p, seed=seed)


def packing_snapshot(packing: dem.Packing, kn: float) -> dem.Snapshot:
    """The packing as a :class:`dem.Snapshot` at rest under the spring law:
    every overlapping pair (δ = r_i + r_j − |x_j − x_i| > 0) is a contact of
    f_n = −kn δ (N; the dashpot is zero at rest, f_t = 0 without friction),
    normal n from i to j, contact point x_i + (r_i − δ/2) n; a disk crossing a
    compaction wall touches it (kind ``wall_left``, ``wall_right``,
    ``platen_bottom``, ``platen_top``; its ``boundary`` holds the walls'
    inner surfaces x_left, x_right, y_bottom, y_top, m, and the area)."""
    r, x = packing.radii, packing.positions
    n = r.size
    pairs = cKDTree(x).query_pairs(2.0 * float(r.max()), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    d = x[j] - x[i]
    dist = np.hypot(d[:, 0], d[:, 1])
    delta = r[i] + r[j] - dist
    keep = delta > 0
    i, j, d, dist, delta = i[keep], j[keep], d[keep], dist[keep], delta[keep]
    nvec = d / dist[:, None]
    cpt = x[i] + (r[i] - 0.5 * delta)[:, None] * nvec
    xl, xr, yb, yt = (float(v) for v in packing.box)
    walls = []   # (boundary id, axis, surface, outward sign)
    for name, axis, surf, sign in (("wall_left", 0, xl, -1), ("wall_right", 0, xr, 1),
                                   ("platen_bottom", 1, yb, -1), ("platen_top", 1, yt, 1)):
        dw = r - sign * (surf - x[:, axis])
        k = np.flatnonzero(dw > 0)
        nw = np.zeros((k.size, 2))
        nw[:, axis] = sign
        walls.append((np.full(k.size, dem.BOUNDARY_IDS[name]), k, nw, dw[k]))
    ci = np.concatenate([i] + [w[1] for w in walls])
    cj = np.concatenate([j] + [w[0] for w in walls])
    cn = np.concatenate([nvec] + [w[2] for w in walls])
    cd = np.concatenate([delta] + [w[3] for w in walls])
    cc = np.concatenate([cpt] + [x[w[1]] + (r[w[1]] - w[3])[:, None] * w[2] for w in walls])
    particles = pd.DataFrame({"id": np.arange(n), "x": x[:, 0], "y": x[:, 1], "r": r,
                              "theta_p": 0.0, "vx": 0.0, "vy": 0.0, "spin": 0.0})
    contacts = pd.DataFrame({"i": ci, "j": cj, "cx": cc[:, 0], "cy": cc[:, 1], "nx": cn[:, 0],
                             "ny": cn[:, 1], "fn": -kn * cd, "ft": 0.0, "delta": cd,
                             "us": 0.0, "fn_dashpot": 0.0, "ft_dashpot": 0.0, "mr": 0.0})
    boundary = {"x_left": xl, "x_right": xr, "y_bottom": yb, "y_top": yt,
                "area": (xr - xl) * (yt - yb)}
    return dem.Snapshot.from_frames(particles, contacts, boundary)


def measure_packing(packing: dem.Packing, kn: float) -> dict:
    """φ = 1 − ν_true, ν_true and its standard error, the nominal ν, the box
    void fraction, the interior disk count, Z, Z_mech, the rattler fraction
    (n0 + n1)/n_region of Thornton's Z_mech and the mean pair overlap ⟨δ⟩/R
    of the interior of ``packing`` (:func:`packing_snapshot`)."""
    snap = packing_snapshot(packing, kn)
    sample = compare.dem_sample(snap)
    vf = compare.void_fraction(sample)
    fab = compare.fabric(sample)
    delta = sample.snapshot.contacts.query("kind == 'particle'")["delta"].to_numpy()
    return {"phi": 1.0 - vf.nu_true, "nu_true": vf.nu_true, "nu_true_se": vf.nu_true_se,
            "nu": vf.nu, "nu_box": packing.void_fraction, "n_region": sample.n_particles,
            "Z": fab.Z, "Z_mech": fab.Z_mech,
            "rattler_fraction": (fab.n0 + fab.n1) / fab.n_particles,
            "delta_mean_over_R": float(np.mean(delta) / np.mean(packing.radii))}


def run_series(n: int, packings: Path | None = None, seeds=SEEDS) -> pd.DataFrame:
    """Compact and measure every packing of the series (:data:`KN_OVER_P` ×
    ``seeds``); one row each (:data:`SERIES_COLUMNS`; ``cpu_s`` the
    compaction's process time)."""
    rows = []
    for kn_over_p in KN_OVER_P:
        for seed in seeds:
            cfg = series_config(kn_over_p, seed, n)
            path = None if packings is None else packings / f"k{kn_over_p:g}_s{seed}_n{n}.npz"
            t0 = time.process_time()
            pk = dem.make_packing(cfg, path)
            cpu = time.process_time() - t0
            row = {"kn_over_p": kn_over_p, "seed": seed, "n_particles": n,
                   "confining_pressure": cfg.confining_pressure, **measure_packing(pk, KN),
                   "cpu_s": cpu}
            print(f"kn_over_p {kn_over_p:6g} seed {seed}: phi {row['phi']:.4f}  Z {row['Z']:.3f}  "
                  f"Z_mech {row['Z_mech']:.3f}  rattlers {row['rattler_fraction']:.3f}  "
                  f"({cpu:.0f} s CPU)", flush=True)
            rows.append(row)
    return pd.DataFrame(rows, columns=list(SERIES_COLUMNS))


def jamming_law(phi, z_c, z0, phi_c, beta):
    """Z(φ) of the model's jamming law (:func:`continuum.jamming_coordination`
    at ν = 1 − φ; NaN below φ_c)."""
    return continuum.jamming_coordination(1.0 - np.asarray(phi, dtype=float), z_c, z0, phi_c, beta)


def round_to_se(value: float, se: float) -> float:
    """``value`` rounded at the second significant digit of its standard
    error ``se`` (3.896 ± 0.45 → 3.90; 0.83424 ± 0.0129 → 0.834).

    >>> round_to_se(3.89606, 0.45006), round_to_se(0.834241, 0.012877)
    (3.9, 0.834)
    """
    return round(value, 1 - math.floor(math.log10(se)))


def fit_series(table: pd.DataFrame, fixed: dict | None = None) -> dict:
    """Nonlinear least squares of Z_mech(φ) = Z_c + z0 (φ − φ_c)^β over the
    packings of ``table`` (scipy.optimize.curve_fit from :data:`P0`,
    unweighted, φ_c bounded by the smallest φ of the series, where the law
    is defined; ``fixed`` {name: value} holds parameters fixed): the values,
    their standard errors (√diag of the covariance scaled by the residual
    variance), the correlations, the RMS residual and the number of points;
    without ``fixed`` also the values rounded by :func:`round_to_se` (the
    defaults of the model's law, :data:`continuum.JAMMING_FIT`) and their
    RMS residual."""
    fixed = dict(fixed or {})
    phi, z = table["phi"].to_numpy(float), table["Z_mech"].to_numpy(float)
    free = [k for k in NAMES if k not in fixed]
    lo = {"z_c": 0.0, "z0": 0.0, "phi_c": 0.5, "beta": 0.05}
    hi = {"z_c": 6.0, "z0": 50.0, "phi_c": float(phi.min()), "beta": 3.0}

    def law(x, *p):
        return jamming_law(x, **{**fixed, **dict(zip(free, p))})

    popt, pcov = curve_fit(law, phi, z, p0=[dict(zip(NAMES, P0))[k] for k in free],
                           bounds=([lo[k] for k in free], [hi[k] for k in free]))
    se = np.sqrt(np.diag(pcov))
    corr = pcov / np.outer(se, se)
    values = {**fixed, **dict(zip(free, map(float, popt)))}
    rms = float(np.sqrt(np.mean((z - jamming_law(phi, **values)) ** 2)))
    out = {"values": {k: float(values[k]) for k in NAMES}, "se": dict(zip(free, map(float, se))),
           "fixed": fixed,
           "correlation": {a: dict(zip(free, map(float, corr[k]))) for k, a in enumerate(free)},
           "rms_residual": rms, "n_points": int(phi.size)}
    if not fixed:
        rounded = {k: round_to_se(values[k], out["se"][k]) for k in NAMES}
        out.update({"rounded": rounded, "rms_residual_rounded": float(
            np.sqrt(np.mean((z - jamming_law(phi, **rounded)) ** 2)))})
    return out


def _shown(path: Path) -> str:
    """``path`` relative to the repository when inside it."""
    return str(path.relative_to(REPO)) if path.is_relative_to(REPO) else str(path)


def fits(table: pd.DataFrame, series: Path = SERIES_CSV) -> dict:
    """The free fit (:func:`fit_series`) with what jamming_fit.json records
    beside it: the fits with Z_c = 4 and with β = 1/2 held (the literature's)
    and the file of the series."""
    return {**fit_series(table), "fit_z_c_4": fit_series(table, {"z_c": 4.0}),
            "fit_beta_half": fit_series(table, {"beta": 0.5}),
            "quantity": "Z_mech", "x": "phi = 1 - nu_true", "literature": LITERATURE,
            "series": _shown(series)}


def figure(table: pd.DataFrame, fit: dict, out: Path = FIGURE) -> None:
    """The packings' Z and Z_mech against φ, the fit and (2.16)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    v = fit["values"]
    phi = np.linspace(v["phi_c"], max(0.9, float(table["phi"].max()) + 0.01), 300)
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    ax.plot(table["phi"], table["Z_mech"], "o", ms=4, label="DEM $Z_{mech}$ (fitted)")
    ax.plot(table["phi"], table["Z"], "x", ms=4, color="grey", label="DEM $Z$ (with rattlers)")
    ax.plot(phi, jamming_law(phi, **v), "-",
            label=(f"fit $Z_c + z_0(\\phi-\\phi_c)^\\beta$: $Z_c$={v['z_c']:.2f}, "
                   f"$z_0$={v['z0']:.2f}, $\\phi_c$={v['phi_c']:.4f}, $\\beta$={v['beta']:.2f}"))
    ax.plot(phi, continuum.coordination_number(1.0 - phi), "--", label="(2.16)")
    ax.axhline(4.0, color="k", lw=0.5, ls=":")
    ax.set_xlabel(r"$\phi = 1 - \nu_{true}$")
    ax.set_ylabel("contacts per disk")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    plt.close(fig)


def _files(docs: Path) -> tuple[Path, Path, Path]:
    """The series, the fit and the figure under ``docs`` (default :data:`DOCS`)."""
    return (docs / SERIES_CSV.relative_to(DOCS), docs / FIT_JSON.relative_to(DOCS),
            docs / FIGURE.relative_to(DOCS))


def do_fit(docs: Path = DOCS) -> dict:
    """``fit``: the fit of the stored series, its JSON, its figure, printed."""
    series, fit_json, fig = _files(docs)
    table = pd.read_csv(series)
    fit = fits(table, series)
    fit_json.parent.mkdir(parents=True, exist_ok=True)
    fit_json.write_text(json.dumps(fit, indent=2) + "\n", encoding="utf-8")
    fig.parent.mkdir(parents=True, exist_ok=True)
    figure(table, fit, fig)
    for k in NAMES:
        print(f"{k:6s} = {fit['values'][k]:.5f} ± {fit['se'][k]:.5f}   "
              f"(rounded: {fit['rounded'][k]:g})")
    print(f"RMS residual {fit['rms_residual']:.4f} over {fit['n_points']} packings "
          f"({fit['rms_residual_rounded']:.4f} with the rounded values)")
    for name, f in (("Z_c = 4 held", fit["fit_z_c_4"]), ("beta = 1/2 held", fit["fit_beta_half"])):
        print(f"{name}: " + ", ".join(f"{k} = {f['values'][k]:.4f} ± {f['se'][k]:.4f}"
                                      for k in f["se"]) + f"; RMS {f['rms_residual']:.4f}")
    print(f"wrote {_shown(fit_json)}, {_shown(fig)}")
    return fit


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    run = sub.add_parser("run", help="compact and measure the series, then fit")
    run.add_argument("--n", type=int, default=None,
                     help="disks per packing (default 1000; 200 with --small)")
    run.add_argument("--packings", type=Path, default=None, help="keep the packings here")
    run.add_argument("--small", action="store_true", help="200 disks, seed 0 only")
    fit = sub.add_parser("fit", help="fit the stored series")
    for p in (run, fit):
        p.add_argument("--out", type=Path, default=DOCS,
                       help="read and write OUT/data/ and OUT/figures/ (default docs/)")
    a = ap.parse_args(argv)
    series = _files(a.out)[0]
    if a.cmd == "run":
        if a.packings is not None:
            a.packings.mkdir(parents=True, exist_ok=True)
        t0 = time.process_time()
        n = a.n or (SMALL["n"] if a.small else 1000)
        table = run_series(n, a.packings, SMALL["seeds"] if a.small else SEEDS)
        series.parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(series, index=False, float_format="%.10g")
        print(f"series: {len(table)} packings, {time.process_time() - t0:.0f} s CPU; "
              f"wrote {_shown(series)}")
    elif not series.is_file():
        ap.exit(2, f"jamming_fit.py fit: {series} does not exist (jamming_fit.py run writes it)\n")
    do_fit(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
