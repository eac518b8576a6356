"""The corrected model against the DEM (issue #16, items 3 and 4): the
paper's model, with the affinity closure, with the jamming coordination
law, with both, and with a distribution of the initial normal forces, each
calibrated on the DEM run it is scored against.

    python scripts/corrected_model.py RUN_DIR [RUN_DIR ...] --out DIR

Small: one run of 200 disks to 0.3 % (seconds; tests/test_scripts.py runs it
on ``loading_rate_study.py run --small``'s).

Each RUN_DIR is a completed ``mpdem run`` directory (scenario.toml, dem/,
compare/); nothing is written into it.  For every run, eight models:

* ``paper`` — the run's scenario with its own ``[compare] calibrate`` (as
  ``mpdem run`` calibrated it), the paper's (2.16) and affine contacts;
* ``+alpha`` — the same keys and ``alpha_n``, ``alpha_t``: the DEM's
  affinity slopes over its first increment, snapshot 0 → 1
  (:func:`compare.calibrate_model`, ``next_snapshot``);
* ``+jamming`` — the ``paper`` calibration with ``coordination =
  "jamming"`` and the law's fitted defaults (frictionless packings,
  docs/findings.md "A jamming coordination law"); the calibration does
  not depend on the law (ν0 is measured, f_initial uses χ, χ*, φ only), so
  it is the one ``mpdem run`` makes of a scenario with the jamming law;
* ``+both`` — the ``+alpha`` calibration with the jamming law
  (scenarios/like-for-like-corrected.toml);
* ``+exponential`` — the ``paper`` model whose contacts of a direction
  carry initial forces x f_initial with x ~ e^(−x) (ModelParams
  ``force_distribution = "exponential"``, fixed a priori: the weak–strong
  distribution of 2D packings), so that the weak ones slide first;
* ``+table`` — the same with the DEM's own distribution of x = f_n/⟨f_n⟩:
  its quantiles at :data:`TABLE_KNOTS` equally spaced probabilities over
  the interior contacts of the first biaxial snapshot (the snapshot the
  calibration reads; the scores do not use its forces), ``force_table``;
* ``+both+exponential``, ``+both+table`` — ``+both`` with the same two.

The calibration does not depend on the distribution (its mean is 1, so
f_initial is the mean normal force either way).

Each model is :func:`continuum.biaxial_from_scenario` with the scenario's
``[biaxial]`` options; its two path curves (:func:`compare.model_path_curves`)
are set on ONE pass over the run's snapshots (:func:`compare.dem_path_table`,
the DEM side of :func:`compare.path_table`; the calibration reads snapshots
0 and 1 as ``mpdem run`` does) and scored by :func:`compare.score_path`
(``forces_paired`` as ``mpdem run``: f_initial calibrated), the peak the
DEM's largest q/p at the snapshot instants (as :func:`compare.analyse_band`).

Writes:

* DIR/corrected_scores.csv — per run, variant, measure (q/p, a_n, the
  sliding fraction, Z, ν_true; p is not a path measure of
  :func:`compare.path_table`, so it is not scored) and model curve
  (``test``: the model's own stress-controlled path; ``kinematic``: the
  model driven by the DEM's fitted strain), the pre-peak part: ``n``,
  ``strain_to`` (the last scored −ε22), ``rms_error`` and ``ratio`` =
  rms_error / the paper model's; and the same over the snapshots where
  all eight variants' curve is defined (``n_common``, ``rms_error_common``,
  ``ratio_common``), since a model whose homogeneous stage ends earlier is
  scored over fewer snapshots; ``ratio_to_base`` = rms_error_common / that
  of the variant without the force distribution (``paper`` for
  ``+exponential``, ``+table``; ``+both`` for ``+both+…``; 1 for the
  others);
* DIR/corrected_bifurcation.csv — per run and variant: the inputs (ν0,
  α_n, α_t, the law, the force distribution), bifurcation found, its −ε22 and angle (deg from x1),
  the end of the homogeneous stage (−ε22) and why it ended, the model's
  largest q/p there, its ν and q/p at the DEM's peak; the DEM's peak (q/p, −ε22),
  its smallest ν_true and where; the volumetric strain ε11 + ε22 (the
  boundary's for the DEM, the model's own at the same −ε22) at the DEM's
  peak, and the DEM's smallest and where; and its onset of localisation (from the
  run's compare/band.json, NaN where the run found none);
* DIR/corrected_path.csv — per run, variant and DEM snapshot: −ε22 of the
  boundaries (``axial_strain``) and, for q/p and the sliding fraction, the
  DEM's value at the snapshot and the model's two curves
  (``<m>_dem``, ``<m>_model_kinematic``, ``<m>_model_test``);
* DIR/corrected_model.png — q/p, the sliding fraction, Z and ν_true
  against −ε22 of the first run: the DEM (± 1 SE) and the eight models
  (solid: same test; dashed: on the DEM's kinematics), the other runs' DEM
  as thin grey lines;

and prints the two tables.  A RUN_DIR that is not a completed run is an
error (exit 2).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

import compare
import continuum
import dem

#: the eight models: (calibrate α_n, α_t; jamming law; force distribution)
VARIANTS = {"paper": (False, False, "uniform"), "+alpha": (True, False, "uniform"),
            "+jamming": (False, True, "uniform"), "+both": (True, True, "uniform"),
            "+exponential": (False, False, "exponential"), "+table": (False, False, "table"),
            "+both+exponential": (True, True, "exponential"), "+both+table": (True, True, "table")}
#: the variant each one adds its force distribution to
BASE = {"+exponential": "paper", "+table": "paper", "+both+exponential": "+both",
        "+both+table": "+both"}
#: knots of the measured quantile table of f_n/<f_n> (u = i/(TABLE_KNOTS − 1))
TABLE_KNOTS = 33
AFFINITY = ("alpha_n", "alpha_t")
#: the scored path measures (compare.PATH_MEASURES names)
MEASURES = ("q_over_p", "a_n", "sliding_fraction", "Z", "nu_true")
CURVES = ("test", "kinematic")
SCORE_COLUMNS = ("run", "variant", "measure", "model", "part", "n", "strain_to", "rms_error",
                 "ratio", "n_common", "rms_error_common", "ratio_common", "ratio_to_base")
COLOURS = {"paper": "tab:blue", "+alpha": "tab:green", "+jamming": "tab:orange",
           "+both": "tab:red", "+exponential": "tab:purple", "+table": "tab:brown",
           "+both+exponential": "tab:pink", "+both+table": "tab:olive"}


def _completed(d: Path) -> None:
    st = d / "status.json"
    if not st.is_file():
        raise ValueError(f"{d}: no status.json: not an mpdem run directory")
    state = json.loads(st.read_text()).get("state")
    if state != "completed":
        raise ValueError(f"{st}: state {state!r}; expected 'completed'")


def force_table(snapshot, knots: int = TABLE_KNOTS) -> tuple:
    """The quantiles of x = f_n/⟨f_n⟩ over the interior contacts of a DEM
    snapshot (:func:`compare.dem_sample`, the calibration's region) at
    u = i/(knots − 1): a ModelParams ``force_table``."""
    fn = compare.dem_sample(snapshot, exclude=2.0).fn
    x = fn / fn.mean()
    return tuple(float(v) for v in np.quantile(x, np.linspace(0.0, 1.0, knots)))


def variant_models(sc, s0, s1) -> dict:
    """{variant: (continuum.ModelParams, continuum.BiaxialResult)} of
    :data:`VARIANTS` for scenario ``sc`` calibrated on DEM snapshots ``s0``
    (the first biaxial snapshot; also the one of the ``table``
    distribution) and ``s1`` (the end of the first increment)."""
    base = sc.params.replace(alpha_n=1.0, alpha_t=1.0, coordination="paper",
                             force_distribution="uniform", force_table=())
    keys = [k for k in sc.calibrate if k not in AFFINITY]
    table = force_table(s0)
    out = {}
    for name, (alpha, jamming, dist) in VARIANTS.items():
        cal = compare.calibrate_model(base, s0, keys + (list(AFFINITY) if alpha else []), next_snapshot=s1)
        p = cal.params.replace(coordination="jamming") if jamming else cal.params
        if dist != "uniform":
            p = p.replace(force_distribution=dist, force_table=table if dist == "table" else ())
        out[name] = (p, continuum.biaxial_from_scenario(p, sc.biaxial))
    return out


def _scores(run_name: str, paths: dict, peak: int, sc, forces_paired: bool) -> pd.DataFrame:
    rows = []
    for curve in CURVES:
        common = np.logical_and.reduce([np.isfinite(p[f"q_over_p_model_{curve}"].to_numpy())
                                        for p in paths.values()])
        per = {}
        for name, path in paths.items():
            full = compare.score_path(path, peak, sc.tolerances, forces_paired)
            part = compare.score_path(path[common], peak, sc.tolerances, forces_paired)
            per[name] = [(full.set_index(["measure", "model", "part"]).loc[(m, curve, "pre-peak")],
                          part.set_index(["measure", "model", "part"]).loc[(m, curve, "pre-peak")])
                         for m in MEASURES]
        for name in paths:
            base = per[BASE.get(name, name)]
            for m, (f, c), (f0, c0), (_, cb) in zip(MEASURES, per[name], per["paper"], base):
                rows.append({"run": run_name, "variant": name, "measure": m, "model": curve,
                             "part": "pre-peak", "n": int(f["n"]), "strain_to": f["strain_to"],
                             "rms_error": f["rms_error"],
                             "ratio": f["rms_error"] / f0["rms_error"],
                             "n_common": int(c["n"]), "rms_error_common": c["rms_error"],
                             "ratio_common": c["rms_error"] / c0["rms_error"],
                             "ratio_to_base": c["rms_error"] / cb["rms_error"]})
    return pd.DataFrame(rows, columns=list(SCORE_COLUMNS))


#: the measures of DIR/corrected_path.csv
PATH_TABLE_MEASURES = ("q_over_p", "sliding_fraction")


def _path_rows(run_name: str, paths: dict) -> pd.DataFrame:
    """DIR/corrected_path.csv's rows of one run (module docstring)."""
    frames = []
    for name, path in paths.items():
        cols = {f"{m}_{side}": path[f"{m}_{side}"] for m in PATH_TABLE_MEASURES
                for side in ("dem", "model_kinematic", "model_test")}
        frames.append(pd.DataFrame({"run": run_name, "variant": name,
                                    "snapshot": path["snapshot"],
                                    "axial_strain": -path["eps22_boundary"], **cols}))
    return pd.concat(frames, ignore_index=True)


def _dem_onset(d: Path) -> float:
    """The run's onset of localisation (−ε22 at the start of its onset
    window, compare/band.json), NaN where it has none."""
    f = d / "compare" / "band.json"
    onset = json.loads(f.read_text()).get("onset") if f.is_file() else None
    return float(onset["eps_from"]) if onset else math.nan


def _bifurcation(run_name: str, d: Path, models: dict, paths: dict, peak: int) -> pd.DataFrame:
    side = next(iter(paths.values()))
    ax = -side["eps22_boundary"].to_numpy(dtype=float)
    nu_dem = side["nu_true_dem"].to_numpy(dtype=float)
    kmin = int(np.nanargmin(nu_dem))
    vol_dem = (side["eps11_boundary"] + side["eps22_boundary"]).to_numpy(dtype=float)
    vmin = int(np.nanargmin(vol_dem))
    rows = []
    for name, (p, res) in models.items():
        b, h = res.bifurcation, res.history
        e22 = h["eps22"].to_numpy(dtype=float)
        order = np.argsort(e22)
        vol_model = np.interp(-ax[peak], e22[order],
                              (h["eps11"] + h["eps22"]).to_numpy(dtype=float)[order],
                              left=math.nan, right=math.nan)
        rows.append({"run": run_name, "variant": name, "coordination": p.coordination,
                     "force_distribution": p.force_distribution,
                     "nu0": p.nu0, "alpha_n": p.alpha_n, "alpha_t": p.alpha_t,
                     "found": bool(b["found"]),
                     "strain": -b["eps22"] if b["found"] else math.nan,
                     "theta_deg": b["theta_deg"] if b["found"] else math.nan,
                     "homogeneous_end": -float(h["eps22"].iloc[-1]),
                     "homogeneous_stop": b["homogeneous_stop"],
                     "model_q_over_p_max": float(h["q_over_p"].max()),
                     "model_nu_at_dem_peak": float(paths[name]["nu_model_test"].iloc[peak]),
                     "model_q_over_p_at_dem_peak":
                         float(paths[name]["q_over_p_model_test"].iloc[peak]),
                     "dem_peak_strain": ax[peak],
                     "dem_peak_q_over_p": float(side["q_over_p_dem"].iloc[peak]),
                     "dem_nu_true_at_peak": nu_dem[peak],
                     "dem_nu_true_min": nu_dem[kmin], "dem_nu_true_min_strain": ax[kmin],
                     "model_eps_vol_at_dem_peak": float(vol_model),
                     "dem_eps_vol_at_peak": vol_dem[peak],
                     "dem_eps_vol_min": vol_dem[vmin], "dem_eps_vol_min_strain": ax[vmin],
                     "dem_onset_strain": _dem_onset(d)})
    return pd.DataFrame(rows)


def _figure(out: Path, first: tuple, others: list) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    name, paths, peak = first
    fig, axes = plt.subplots(1, 4, figsize=(18, 4.2), constrained_layout=True)
    side = next(iter(paths.values()))
    ax = -side["eps22_boundary"].to_numpy(dtype=float)
    for a, (m, label) in zip(axes, (("q_over_p", "q/p"), ("sliding_fraction", "sliding fraction"),
                                    ("Z", "Z"), ("nu_true", "ν_true (DEM), ν (model)"))):
        for other_name, other in others:
            a.plot(-other["eps22_boundary"], other[f"{m}_dem"], color="0.6", lw=0.8,
                   label=f"DEM {other_name}" if m == "q_over_p" else None)
        y, se = side[f"{m}_dem"].to_numpy(float), side[f"{m}_dem_se"].to_numpy(float)
        a.fill_between(ax, y - se, y + se, color="k", alpha=0.15, lw=0)
        a.plot(ax, y, "k-", lw=2, label=f"DEM {name}")
        for v, path in paths.items():
            a.plot(ax, path[f"{m}_model_test"], color=COLOURS[v], lw=1.5, label=f"model {v}")
            a.plot(ax, path[f"{m}_model_kinematic"], color=COLOURS[v], lw=1, ls="--")
        a.axvline(ax[peak], color="k", ls=":", lw=0.8)
        a.set_xlabel("axial strain −ε22")
        a.set_ylabel(label)
    axes[0].legend(fontsize=7, loc="lower right")
    axes[0].set_title("solid: model, same test; dashed: model, DEM's kinematics", fontsize=8)
    axes[3].set_title("dotted: the DEM's peak of q/p", fontsize=8)
    fig.savefig(out, dpi=130)
    plt.close(fig)


def corrected(run_dirs, out: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The two tables (and the figure) for ``run_dirs``; see the module docstring."""
    run_dirs = [Path(d) for d in run_dirs]
    for d in run_dirs:
        _completed(d)
    out.mkdir(parents=True, exist_ok=True)
    scores, bif, path_rows, figure_runs = [], [], [], []
    for d in run_dirs:
        sc = compare.load_scenario(d / "scenario.toml")
        run = dem.load_run(d / "dem")
        models = variant_models(sc, run.snapshot(0), run.snapshot(1))
        side = compare.dem_path_table(run)  # the one pass over the snapshots
        peak = int(np.nanargmax(side["q_over_p_dem"].to_numpy(dtype=float)))
        paths = {v: compare.model_path_curves(side, res) for v, (_, res) in models.items()}
        paired = "f_initial" in sc.calibrate
        name = d.name if d.name != "run" else d.parent.name
        scores.append(_scores(name, paths, peak, sc, paired))
        bif.append(_bifurcation(name, d, models, paths, peak))
        path_rows.append(_path_rows(name, paths))
        figure_runs.append((name, paths, peak))
    scores, bif = pd.concat(scores, ignore_index=True), pd.concat(bif, ignore_index=True)
    scores.to_csv(out / "corrected_scores.csv", index=False)
    bif.to_csv(out / "corrected_bifurcation.csv", index=False)
    pd.concat(path_rows, ignore_index=True).to_csv(out / "corrected_path.csv", index=False)
    _figure(out / "corrected_model.png", figure_runs[0],
            [(n, next(iter(p.values()))) for n, p, _ in figure_runs[1:]])
    return scores, bif


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path, help="completed mpdem run directories")
    ap.add_argument("--out", type=Path, required=True, help="directory of the tables and figure")
    a = ap.parse_args(argv)
    try:
        scores, bif = corrected(a.runs, a.out)
    except (ValueError, FileNotFoundError) as exc:
        print(f"corrected_model.py: {exc}", file=sys.stderr)
        return 2
    with pd.option_context("display.width", 200, "display.max_columns", 30,
                           "display.float_format", "{:.4g}".format):
        print("pre-peak RMS errors (ratio: to the paper model's; _common: over the snapshots "
              "where all eight are defined; ratio_to_base: to the same model without the force "
              "distribution); p is not a path measure, not scored")
        print(scores.drop(columns="part").to_string(index=False))
        print()
        print(bif.drop(columns="homogeneous_stop").to_string(index=False))
        for r in bif.itertuples():
            print(f"{r.run} {r.variant}: homogeneous stage ended at {r.homogeneous_end:.4g}: "
                  f"{r.homogeneous_stop}")
    print(f"wrote {a.out / 'corrected_scores.csv'}, {a.out / 'corrected_bifurcation.csv'}, "
          f"{a.out / 'corrected_path.csv'}, {a.out / 'corrected_model.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
