"""The loading rate of the like-for-like DEM, justified (docs/dem.md, "The
loading rate").

The like-for-like material (scenarios/like-for-like.toml, the model's
springs, friction and rolling law) at three inertial numbers
I ∈ {1e-3, 3e-4, 1e-4} and three seeds each, every other input the same:

    python scripts/loading_rate_study.py run DIR [--n 2000] [--jobs 2]
           [--rates 1e-3,3e-4,1e-4] [--seeds 0,1,2] [--small]
    python scripts/loading_rate_study.py summary DIR [DIR ...] [--out OUT]

``run`` is one ``mpdem sweep`` (seeds × inertial numbers; the moduli probe
off, since it does not depend on the loading; a packing per seed, shared by
the rates; ``--small``: the sweep of DIR/like-for-like-small.toml, the
scenario with 200 disks to 0.3 % in 3 snapshots and the model coarse,
:data:`SMALL`, about 15 s a variant; tests/test_scripts.py runs
``run --small --rates 1e-3,3e-4 --seeds 0`` and ``summary``).  ``summary``
reads the variants' run directories of every DIR (several sweeps pooled,
e.g. a slower rate run later with ``--rates 3e-5``) and writes OUT
(default: the first DIR)/rate_path.csv, rate_band.csv, rate_verdict.csv
and loading_rate.png, and prints the verdict table and the largest
inertial number whose every measure stays within the spread.

What is compared, per inertial number I against the slowest present,
I_ref: for every path measure of path.csv
(q/p at the snapshot instants, Z, the sliding fraction, the volumetric
strain ε_vol = ε11 + ε22 of the history at the snapshot, …) the difference
of the seed means at each snapshot, Δ_k = x̄_I,k − x̄_ref,k, against the
seed-to-seed spread there, the pooled standard deviation
s_k = √((s_I,k² + s_ref,k²)/2) of single runs; a measure "stays within the
spread" over a part of the path (before or after the peak of the slowest
rate's mean q/p) when RMS_k Δ_k ≤ RMS_k s_k.  For the scalars of the band
analysis (peak q/p and its strain, the onset of localisation, the band's
inclination and thickness) the same with one value per seed.  The shipped
inertial number is the largest I whose every measure stays within the
spread, before and after the peak.

With one seed per rate (``--seeds 0``, as for the N = 8000 set) the
differences are printed without a spread (``within`` empty).

This is a statement about means of three seeds: with n = 3 the pooled
spread is itself uncertain (its 95 % range is about 0.4–2 times the true
one for 4 degrees of freedom), so a measure at the border says "cannot tell
apart", not "equal".
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

import compare

RATES = (1e-3, 3e-4, 1e-4)
SEEDS = (0, 1, 2)
#: path measures compared (the path table's DEM columns) and ε_vol
MEASURES = ("q_over_p", "Z", "sliding_fraction", "a_c", "a_n", "nu_true", "eps_vol")
BAND = ("peak_q_over_p", "peak_axial_strain", "onset_strain", "angle_to_x1_deg", "thickness_d")
#: ``run --small``: the number of disks and what else changes in the scenario's tables
SMALL_N = 200
SMALL = {"dem": {"hold_steps": 200, "axial_strain_max": 0.003, "output_every": 0.001},
         "biaxial": {"max_band_shear": 0.02, "d_eps22": -1.0e-3, "angle_step_deg": 0.5},
         "compare": {"figure_files": ["png"]}}


def small_scenario(out: Path) -> Path:
    """like-for-like with :data:`SMALL`, written to out/like-for-like-small.toml."""
    from compare.workbench import dump_scenario
    tables = copy.deepcopy(compare.load_scenario("like-for-like").tables)
    for table, values in SMALL.items():
        tables.setdefault(table, {}).update(values)
    out.mkdir(parents=True, exist_ok=True)
    (out / "like-for-like-small.toml").write_text(dump_scenario(tables), encoding="utf-8")
    return out / "like-for-like-small.toml"


def run(out: Path, n: int, jobs: int, rates=RATES, seeds=SEEDS, small: bool = False) -> int:
    from compare.workbench._cli import main
    return main(["sweep", str(small_scenario(out)) if small else "like-for-like",
                 "--set", "dem.seed=" + ",".join(map(str, seeds)),
                 "--set", "dem.inertial_number=" + ",".join(f"{r:g}" for r in rates),
                 "--set", f"dem.n_particles={n}", "--set", "compare.moduli=false",
                 "--jobs", str(jobs), "--out", str(out), "--quiet"])


def _variants(out: Path) -> pd.DataFrame:
    """One row per completed variant: its directory, seed and inertial number."""
    table = pd.read_csv(out / "sweep.csv")
    rows = []
    for tag, g in table.groupby("variant"):
        d = out / f"{int(tag):03d}"
        if g["status"].iloc[0] != "ok" or not (d / "compare" / "path.csv").is_file():
            print(f"variant {d.name}: {g['status'].iloc[0]}, left out", file=sys.stderr)
            continue
        rows.append({"dir": d, "seed": int(g["dem.seed"].iloc[0]),
                     "rate": float(g["dem.inertial_number"].iloc[0])})
    return pd.DataFrame(rows)


def _path(d: Path) -> pd.DataFrame:
    """A variant's path table with ε_vol of its history at the snapshots."""
    p = pd.read_csv(d / "compare" / "path.csv")
    h = pd.read_csv(d / "dem" / "history.csv")
    if len(h) != len(p):  # one history row per snapshot (dem.HISTORY_COLUMNS)
        raise ValueError(f"{d}: {len(h)} history rows for {len(p)} snapshots")
    return p.assign(eps_vol_dem=(h["eps11"] + h["eps22"]).to_numpy(), eps_vol_dem_se=0.0)


def _stats(paths: dict, column: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, sd, n) over the seeds at each snapshot index."""
    k = min(len(p) for p in paths.values())
    values = np.column_stack([p[column].to_numpy(dtype=float)[:k] for p in paths.values()])
    return compare.seed_statistics(values, axial=column.startswith("theta"))


def summary(dirs: list[Path], out: Path | None = None) -> pd.DataFrame:
    out = dirs[0] if out is None else out
    v = pd.concat([_variants(d) for d in dirs], ignore_index=True)
    if v["rate"].nunique() < 2:
        raise ValueError(f"{', '.join(map(str, dirs))}: completed variants at "
                         f"{sorted(set(v['rate']))} only; the summary compares two inertial "
                         "numbers or more")
    out.mkdir(parents=True, exist_ok=True)
    ref_rate = float(v["rate"].min())
    paths = {rate: {int(s): _path(d) for s, d in zip(g["seed"], g["dir"])}
             for rate, g in v.groupby("rate")}
    bands = {rate: compare.ensemble_band({int(s): json.loads((d / "compare" / "band.json").read_text())
                                          for s, d in zip(g["seed"], g["dir"])})
             for rate, g in v.groupby("rate")}
    ref = paths[ref_rate]
    strain = -_stats(ref, "eps22_boundary")[0]
    q_ref = _stats(ref, "q_over_p_dem")[0]
    peak = int(np.nanargmax(q_ref))
    rows, verdict = [], []
    for rate in sorted(paths, reverse=True):
        for m in MEASURES:
            mean, sd, n = _stats(paths[rate], f"{m}_dem")
            mean_r, sd_r, _ = _stats(ref, f"{m}_dem")
            k = min(mean.size, mean_r.size)
            pooled = np.sqrt(0.5 * (sd[:k] ** 2 + sd_r[:k] ** 2))
            delta = mean[:k] - mean_r[:k]
            rows += [{"rate": rate, "measure": m, "snapshot": i, "axial_strain": strain[i],
                      "mean": mean[i], "sd": sd[i], "n": n[i], "delta": delta[i],
                      "pooled_sd": pooled[i]} for i in range(k)]
            if rate == ref_rate:
                continue
            for part, sel in (("pre-peak", np.arange(k) <= peak), ("post-peak", np.arange(k) > peak)):
                # one seed per rate (the N = 8000 set): the differences, no spread
                ok = sel & np.isfinite(delta)
                ok = ok & np.isfinite(pooled) if (ok & np.isfinite(pooled)).any() else ok
                rms_d = float(np.sqrt(np.mean(delta[ok] ** 2))) if ok.any() else np.nan
                rms_s = float(np.sqrt(np.mean(pooled[ok] ** 2))) if ok.any() else np.nan
                verdict.append({"rate": rate, "measure": m, "part": part, "n_snapshots": int(ok.sum()),
                                "rms_delta": rms_d, "rms_spread": rms_s,
                                "within": bool(rms_d <= rms_s) if np.isfinite(rms_s) else None})
        if rate == ref_rate:
            continue
        b, br = bands[rate].set_index("seed"), bands[ref_rate].set_index("seed")
        for m in BAND:
            x = b.loc[[s for s in b.index if isinstance(s, (int, np.integer))], m].astype(float)
            xr = br.loc[[s for s in br.index if isinstance(s, (int, np.integer))], m].astype(float)
            pooled = (float(np.sqrt(0.5 * (np.nanvar(x, ddof=1) + np.nanvar(xr, ddof=1))))
                      if min(x.notna().sum(), xr.notna().sum()) > 1 else np.nan)
            d = float(np.nanmean(x) - np.nanmean(xr))
            verdict.append({"rate": rate, "measure": m, "part": "band",
                            "n_snapshots": int(min(x.notna().sum(), xr.notna().sum())),
                            "rms_delta": abs(d), "rms_spread": pooled,
                            "within": bool(abs(d) <= pooled) if np.isfinite(d * pooled) else None})
    path_t, verdict_t = pd.DataFrame(rows), pd.DataFrame(verdict)
    band_t = pd.concat([t.assign(rate=r) for r, t in bands.items()], ignore_index=True)
    path_t.to_csv(out / "rate_path.csv", index=False)
    band_t.to_csv(out / "rate_band.csv", index=False)
    verdict_t.to_csv(out / "rate_verdict.csv", index=False)
    _figure(path_t, out / "loading_rate.png")
    pd.set_option("display.width", 200)
    print(band_t.to_string(index=False))
    print(verdict_t.to_string(index=False))
    ok = verdict_t[verdict_t["within"].notna()].groupby("rate")["within"].all()
    faster = [r for r in sorted(ok.index) if ok.loc[r]]
    print(f"reference I = {ref_rate:g}; every measure within the spread at: "
          + (", ".join(f"I = {r:g}" for r in faster) or "no faster rate"))
    return verdict_t


def _figure(path_t: pd.DataFrame, file: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    shown = ("q_over_p", "eps_vol", "Z", "sliding_fraction")
    fig, axes = plt.subplots(1, len(shown), figsize=(4 * len(shown), 3.4))
    for ax, m in zip(axes, shown):
        for rate, g in path_t[path_t["measure"] == m].groupby("rate"):
            x = 100 * g["axial_strain"]
            ax.plot(x, g["mean"], label=f"I = {rate:g}")
            ax.fill_between(x, g["mean"] - g["sd"], g["mean"] + g["sd"], alpha=0.2)
        ax.set_xlabel("−ε22 (%)")
        ax.set_title({"q_over_p": "q/p", "eps_vol": "ε_vol = ε11 + ε22", "Z": "Z",
                      "sliding_fraction": "sliding fraction"}[m])
    axes[0].legend(title="mean ± sd over seeds")
    fig.tight_layout()
    fig.savefig(file, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    r = sub.add_parser("run")
    r.add_argument("out", type=Path)
    r.add_argument("--n", type=int, default=None,
                   help=f"disks (default 2000; {SMALL_N} with --small)")
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--rates", default=",".join(f"{x:g}" for x in RATES))
    r.add_argument("--seeds", default=",".join(map(str, SEEDS)))
    r.add_argument("--small", action="store_true", help="variants of seconds (SMALL)")
    s = sub.add_parser("summary")
    s.add_argument("dirs", type=Path, nargs="+")
    s.add_argument("--out", type=Path, default=None)
    a = ap.parse_args(argv)
    if a.what == "run":
        return run(a.out, a.n or (SMALL_N if a.small else 2000), a.jobs,
                   [float(x) for x in a.rates.split(",")], [int(x) for x in a.seeds.split(",")],
                   a.small)
    try:
        summary(a.dirs, a.out)
    except (ValueError, FileNotFoundError) as exc:
        print(f"loading_rate_study.py summary: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
