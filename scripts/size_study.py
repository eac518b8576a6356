"""The specimen size of the like-for-like DEM: the band's angle and thickness
in mean diameters against N (docs/findings.md, "Specimen size").

    mpdem sweep like-for-like --set dem.n_particles=2000,4000 \\
          --set dem.seed=0,1,2 --set dem.axial_strain_max=0.15 \\
          --set compare.moduli=false --jobs 1 --out A
    mpdem sweep like-for-like --set dem.n_particles=8000 \\
          --set dem.seed=0,1,2 --set dem.axial_strain_max=0.15 \\
          --set compare.moduli=false --jobs 1 --out B
    python scripts/size_study.py A B --out OUT

The sweeps run the like-for-like material (scenarios/like-for-like.toml, at
the shipped inertial number 1e-4) to 15 % axial strain, so that the band
has 5–7 % of strain after the peak; each variant's band analysis is its
``compare/band.json`` (:func:`compare.analyse_band`).  The script pools the
variants of every sweep directory by N and writes OUT/size_band.csv (per N
the seeds' rows and the mean, 95 % confidence half-width and n rows of
:func:`compare.ensemble_band`) and OUT/size_band.png (the band's angle to
x1, its FWHM and erf thicknesses in mean diameters, the peak q/p and its
strain against N, each seed and the mean ± 95 % interval), and prints the
table.  A variant that did not complete is left out with a line on stderr.
Small: the same sweeps with a few hundred disks and ``--set dem.axial_strain_max=0.01``
(tests/test_study_scripts.py runs the script on planted sweep directories).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

import compare

SHOWN = (("angle_to_x1_deg", "band angle to x1 (deg)"), ("thickness_d", "FWHM thickness (d)"),
         ("thickness_erf_d", "erf thickness (d)"), ("peak_q_over_p", "peak q/p"),
         ("peak_axial_strain", "strain at the peak"))


def band_by_size(dirs: list[Path]) -> pd.DataFrame:
    """:func:`compare.ensemble_band` of the completed variants of the sweeps
    ``dirs``, one block per N (column ``n_particles``)."""
    bands: dict[int, dict] = {}
    for out in dirs:
        table = pd.read_csv(out / "sweep.csv").drop_duplicates("variant")
        for _, r in table.iterrows():
            d = out / f"{int(r['variant']):03d}"
            if r["status"] != "ok" or not (d / "compare" / "band.json").is_file():
                print(f"{d}: {r['status']}, left out", file=sys.stderr)
                continue
            n, seed = int(r["dem.n_particles"]), int(r["dem.seed"])
            seeds = bands.setdefault(n, {})
            if seed in seeds:
                raise ValueError(f"size_study: {d}: a second variant with N = {n} and seed {seed} "
                                 "(the sweeps must differ only in N and the seed)")
            seeds[seed] = json.loads((d / "compare" / "band.json").read_text())
    return pd.concat([compare.ensemble_band(b).assign(n_particles=n)
                      for n, b in sorted(bands.items())], ignore_index=True)


def figure(table: pd.DataFrame, file: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(SHOWN), figsize=(3.3 * len(SHOWN), 3.2))
    stats = table[table["seed"].isin(["mean", "ci95"])]
    runs = table[~table["seed"].isin(["mean", "ci95", "n"])]
    for ax, (m, label) in zip(axes, SHOWN):
        ax.plot(runs["n_particles"], runs[m].astype(float), "o", color="0.6", ms=4,
                label="one specimen")
        mean = stats[stats["seed"] == "mean"].set_index("n_particles")[m].astype(float)
        ci = stats[stats["seed"] == "ci95"].set_index("n_particles")[m].astype(float)
        ax.errorbar(mean.index, mean, yerr=ci.reindex(mean.index), fmt="s-", color="k",
                    capsize=3, label="mean ± 95 % interval")
        ax.set_xscale("log")
        ax.minorticks_off()
        ax.set_xticks(sorted(table["n_particles"].unique()))
        ax.set_xticklabels([str(n) for n in sorted(table["n_particles"].unique())])
        ax.set_xlabel("N (disks)")
        ax.set_title(label, fontsize=10)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(file, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", type=Path, nargs="+", help="mpdem sweep directories")
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args(argv)
    try:
        table = band_by_size(a.dirs)
    except (ValueError, FileNotFoundError) as exc:
        print(exc if isinstance(exc, ValueError) else f"size_study: {exc}", file=sys.stderr)
        return 2
    a.out.mkdir(parents=True, exist_ok=True)
    table.to_csv(a.out / "size_band.csv", index=False)
    figure(table, a.out / "size_band.png")
    pd.set_option("display.width", 200)
    print(table.to_string(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
