"""The like-for-like study: the cluster model against a DEM with the same
contact law, stiffness, friction and rolling law (issue 10; docs/findings.md).

    python scripts/like_for_like_study.py run OUT_DIR [CASE ...]
        Run the DEM cases (all of :data:`CASES` by default) into
        OUT_DIR/CASE/dem; a run that exists is resumed.
    python scripts/like_for_like_study.py model OUT_DIR [CASE ...]
        The model side of each finished DEM case: inputs calibrated from the
        DEM's first biaxial snapshot (ν0 its TRUE void fraction, the area
        outside the union of the disks), continuum.biaxial, the comparison
        (path, stages, the attribution ladder, the couple stress across the
        band) and its kinematic test (``Comparison.kinematics``: into the DEM's
        peak and in the band), with the contact kinematics of every output
        increment along the path; the same for the diagnostic model
        ``nu0_from_Z`` (:data:`NU0_FROM_Z`); writes OUT_DIR/CASE/study.json.
    python scripts/like_for_like_study.py figures OUT_DIR [CASE ...]
        The figures of docs/findings.md into docs/figures/.
    python scripts/like_for_like_study.py summary OUT_DIR [CASE ...]
        The numbers of docs/findings.md: prints them as Markdown tables,
        writes OUT_DIR/summary.csv.

``--small`` (after the command, for ``run`` and ``model``): the cases with
200 disks to 0.3 % in 3 snapshots (:data:`SMALL`), the model coarse
(:data:`SMALL_MODEL`) and no HTML report, a case in about 20 s;
tests/test_scripts.py runs ``run``, ``model``, ``figures`` and ``summary``
of ``mu0.5_k46`` so.

Timing: the DEM history's stresses average the output interval that ends at
a snapshot, half an interval behind its strain; every DEM q/p here is the
interior's Love–Weber q/p at the snapshot's instant (:func:`compare.love_weber`,
the comparison path's ``q_over_p_dem``), its peak the band analysis's.

The DEM cases: N = 1000, seed 0, aspect ratio 2, flexible membrane, platen
friction 0.1, I = 1e-4, to 10 % axial strain (15 % at μ = 0.5, kn/p = 46), radius 5 mm (ratio 1.5),
μ ∈ {0.1, 0.5} × {spring kn/p = 46 (kn = kt = 4e7 N/m, p = 8.65e5 N/m: the
model's stiffness number), spring kn/p = 462 (p = 8.65e4 N/m), rigid law
(p = 8.65e5 N/m)}, all compacted without friction (dense), and
``mu0.5_k46_loose``: compacted with friction 0.5 (looser); ``*_s1``: the
kn/p = 46 pairs with seed 1.  Rolling: the model's law, a linear rotational spring
k = 250 N m/rad on the relative rotation of each pair (``ms_gs`` with
k_ms = k_gs = k for the spring law; the rigid law has no ``ms_gs``, so
``elastic_plastic`` with the same stiffness and its cap at η = 10, i.e.
off: the cap would need a relative rotation of about 1 rad).  k = 250 N m
= R² kt / 4 is the model's default and below kt r_min² = 640 N m
(docs/dem.md "Rolling stiffness and the time step").
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

import compare
import continuum
import dem

ROLLING_K = 250.0            # N m / rad, both sides (docs/dem.md "The rolling mapping")
P_MODEL = 8.65e5             # N/m: the model's isotropic stress, kn/p = 46
COMMON = dict(n_particles=1000, radius=0.005, radius_ratio=1.5, aspect_ratio=2.0,
              lateral_boundary="flexible", platen_friction=0.1, inertial_number=1.0e-4,
              axial_strain_max=0.10, output_every=0.0025, seed=0, kn=4.0e7, kt=4.0e7)
_SPRING = dict(contact_law="spring", rolling="ms_gs", k_ms=ROLLING_K, k_gs=ROLLING_K)
_RIGID = dict(contact_law="rigid", rolling="elastic_plastic", rolling_stiffness=ROLLING_K,
              rolling_eta=10.0, confining_pressure=P_MODEL)


def _cases() -> dict[str, dict]:
    out = {}
    for mu in (0.5, 0.1):
        out[f"mu{mu}_k46"] = dict(COMMON, **_SPRING, mu=mu, confining_pressure=P_MODEL)
        out[f"mu{mu}_rigid"] = dict(COMMON, **_RIGID, mu=mu)
        out[f"mu{mu}_k460"] = dict(COMMON, **_SPRING, mu=mu, confining_pressure=P_MODEL / 10)
    out["mu0.5_k46"]["axial_strain_max"] = 0.15   # its peak comes late (9 % in a 10 % run)
    # a looser packing (compacted with friction 0.5), inside the range where
    # the model's N(ν) of (2.16) is below 6 for longer
    out["mu0.5_k46_loose"] = dict(out["mu0.5_k46"], compaction_friction=0.5, axial_strain_max=0.10)
    for name in ("mu0.5_k46", "mu0.1_k46"):   # a second seed of the like-for-like pairs
        out[f"{name}_s1"] = dict(out[name], seed=1)
    return out


#: The DEM configurations of the study, by case name.
CASES = _cases()
#: ``--small``: what changes in a DEM case, and the model's options (continuum.biaxial)
SMALL = dict(n_particles=200, hold_steps=200, axial_strain_max=0.003, output_every=0.001)
SMALL_MODEL = dict(max_band_shear=0.02, d_eps22=-1.0e-3, angle_step_deg=0.5)


def _case(name: str, small: bool) -> dict:
    """The DEM configuration of a case (``small``: with :data:`SMALL`)."""
    return dict(CASES[name], **SMALL) if small else CASES[name]


def run(out_dir: str, names: list[str], small: bool = False) -> None:
    for name in names or list(CASES):
        cfg = dem.BiaxialConfig(**_case(name, small))
        t0 = time.monotonic()
        r = dem.run_biaxial(cfg, Path(out_dir) / name / "dem", progress=False, resume=True)
        print(f"{name}: {time.monotonic() - t0:.0f} s, status {r.status.get('state')}", flush=True)


#: Model inputs calibrated from the DEM's first biaxial snapshot (the rest:
#: the paper's χ* = 0, φ = 0 and the shared material).
MODEL_KEYS = ("nu0", "chi", "m", "f_initial")


def model_inputs(cfg: dem.BiaxialConfig) -> continuum.ModelParams:
    """The shared material of a DEM case as model parameters (R, μ, kn, kt,
    k_ms = k_gs); the calibrated fields are replaced afterwards."""
    return continuum.paper_params(R=cfg.radius, kn=cfg.kn, kt=cfg.kt, mu=cfg.mu,
                                  k_ms=ROLLING_K, k_gs=ROLLING_K)


def _kinematic(k, snapshot: int) -> dict:
    """The study.json entry of one increment of the contact kinematics: a
    :class:`compare.ContactKinematics` or a :class:`compare.KinematicTest`
    (the comparison's), ending at ``snapshot``."""
    return {"affinity_n": k.affinity_n, "affinity_t": k.affinity_t, "n_persisting": k.n_persisting,
            "n_lost": k.n_lost, "n_gained": k.n_gained, "snapshot": snapshot}


def _band_state(run, band) -> dict:
    """The DEM band (a :class:`compare.ShearBand`) at the end of the run:
    void fraction of the band particles (power cells) against the rest of
    the interior, and the mean particle rotation of the band particles
    relative to the interior's local continuum rotation
    (:func:`compare.snapshot_strain`), since the peak."""
    ref, last = run.snapshot(band.k0), run.snapshot(run.n_snapshots - 1)
    inside = compare.band_particles(last, band, ref)
    interior = compare.region_mask(last, None, compare.DEFAULT_EXCLUDE)
    nu_in = compare.void_fraction(compare.dem_sample(last, inside & interior))
    nu_out = compare.void_fraction(compare.dem_sample(last, interior & ~inside))
    rel = compare.snapshot_strain(ref, last)[1]      # rows of ref: disk − local continuum rotation
    in_ref = compare.band_particles(ref, band, ref)
    return {"nu_band": nu_in.nu, "nu_band_se": nu_in.nu_se, "nu_outside": nu_out.nu,
            "nu_outside_se": nu_out.nu_se, "nu_true_band": nu_in.nu_true,
            "nu_true_outside": nu_out.nu_true,
            "rotation_rel_band_mean": float(np.mean(rel[in_ref])),
            "rotation_rel_band_rms": float(np.sqrt(np.mean(rel[in_ref] ** 2))),
            "rotation_rel_outside_rms": float(np.sqrt(np.mean(rel[~in_ref] ** 2)))}


def nu_of_coordination(z: float) -> float:
    """The ν at which (2.16) gives N(ν) = z (N decreases with ν)."""
    from scipy.optimize import brentq
    lo, hi = continuum.NU_RANGE
    return float(brentq(lambda nu: float(continuum.coordination_number(nu)) - z, lo, hi))


#: What the diagnostic model ``nu0_from_Z`` (out/nuZ) isolates.
NU0_FROM_Z = ("ν0 set so that N(ν0) of (2.16) equals the DEM's measured Z at the start, all else "
              "as the calibrated model. N(ν) is one scalar factor of (2.13)–(2.14) (through Φ and "
              "a(ν) of (2.15)), so this changes the stress magnitude and where the model's "
              "homogeneous stage ends (N(ν) reaching 6 as ν falls) but no ratio at a given "
              "strain: q/p, a_n, a_c and the sliding fraction of the two models on the DEM's "
              "kinematics agree wherever both are defined (ratio_check).")
#: measures of :func:`_ratio_check`: ratios, independent of N(ν) at a given strain
RATIO_MEASURES = ("q_over_p", "a_n", "a_c", "sliding_fraction", "empty_fraction")
#: boundary axial strains −ε22 of the attribution rows kept in study.json (with the DEM's peak)
ATTRIBUTION_STRAINS = (0.0025, 0.005, 0.01, 0.02, 0.03)


def _ratio_check(path: pd.DataFrame, path_z: pd.DataFrame) -> dict:
    """max |Δ| of :data:`RATIO_MEASURES` between the two models on the DEM's
    kinematics (path columns ``<m>_model_kinematic``) over the snapshots where
    both are defined, and the number of those snapshots."""
    out = {}
    for m in RATIO_MEASURES:
        a = path[f"{m}_model_kinematic"].to_numpy(dtype=float)
        b = path_z[f"{m}_model_kinematic"].to_numpy(dtype=float)
        ok = np.isfinite(a) & np.isfinite(b)
        out[m] = {"max_abs_diff": float(np.max(np.abs(a[ok] - b[ok]))) if ok.any() else None,
                  "n_snapshots": int(ok.sum())}
    return out


def _instant(path: pd.DataFrame, k: int) -> dict:
    """The DEM at snapshot k at its instant (the path's row k): q/p of
    :func:`compare.love_weber` of the interior with its SE, the boundary
    axial and volumetric strains."""
    row = path.iloc[k]
    assert int(row["snapshot"]) == k, "path rows are the snapshots in order"
    return {"snapshot": k, "q_over_p": float(row["q_over_p_dem"]),
            "q_over_p_se": float(row["q_over_p_dem_se"]),
            "axial_strain": float(-row["eps22_boundary"]) + 0.0,
            "eps_vol": float(row["eps11_boundary"] + row["eps22_boundary"])}


def _attribution_at(table: pd.DataFrame, peak: int) -> list[dict]:
    """The ladder's rows (all steps, measures and shares) at the snapshots
    nearest :data:`ATTRIBUTION_STRAINS` (boundary −ε22) and at the DEM's
    peak, with the DEM's mean affinities α_n, α_t from snapshot 0 there."""
    x = -table.groupby("snapshot")["eps22_boundary"].first() + 0.0
    picks = [(t, int((x - t).abs().idxmin())) for t in ATTRIBUTION_STRAINS
             if t <= float(x.max()) + 1e-12] + [("peak", peak)]
    out = []
    for target, k in picks:
        rows = table[table["snapshot"] == k]
        out.append({"target": target, "snapshot": k, "axial_strain": float(x.loc[k]),
                    "alpha_n": float(rows["alpha_n"].iloc[0]),
                    "alpha_t": float(rows["alpha_t"].iloc[0]),
                    "rows": rows.drop(columns=["snapshot", "alpha_n", "alpha_t"]).to_dict("records")})
    return out


def _model_run(run, params, out: Path, options: dict, report: bool = True):
    """continuum.biaxial of ``params`` (with ``options``), compared with the
    DEM run (path comparison, stages, attribution ladder, and the report
    unless not ``report``) into out/model and out/compare; (its study.json
    entry, the :class:`compare.Comparison`)."""
    model = continuum.biaxial(params, **options)
    model.save(out / "model")
    c = compare.compare_runs(run, model, forces_paired="f_initial" in MODEL_KEYS)
    c.save(out / "compare")
    if report:
        compare.write_report(out / "compare" / "report.html", c, run, model)
    h = model.history
    entry = {"params": dict(vars(params)), "bifurcation": model.bifurcation,
             "homogeneous_end": {"axial_strain": float(-h["eps22"].iloc[-1]),
                                 "q_over_p": float(h["q_over_p"].iloc[-1]),
                                 "nu": float(h["nu"].iloc[-1]), "N": float(h["N"].iloc[-1]),
                                 "eps_vol": float(h["eps11"].iloc[-1] + h["eps22"].iloc[-1]),
                                 "sigma11_0": float(h["sigma11"].iloc[0]),
                                 "why": model.bifurcation.get("homogeneous_stop")},
             "path_scores": c.path_scores.to_dict("records"), "pairing": c.pairing.to_dict(),
             "attribution": _attribution_at(c.attribution.table, c.pairing.peak_snapshot)}
    if c.cosserat.summary is not None:
        entry["couple_stress"] = c.cosserat.summary.couple_stress.to_dict()
    return entry, c


def model_side(out_dir: str, names: list[str], small: bool = False) -> None:
    """The model side of each finished DEM case (module docstring), plus the
    diagnostic variant ``nu0_from_Z`` (:data:`NU0_FROM_Z`; out/nuZ).  Every
    DEM stress set against a snapshot's strain is the interior's Love–Weber
    stress at that snapshot's instant (the comparison's path), never the
    history's average over the interval ending there."""
    for name in names or list(CASES):
        case = Path(out_dir) / name
        run = dem.load_run(case / "dem")
        if run.status.get("state") != "completed":
            print(f"{name}: DEM {run.status.get('state')}, skipped", flush=True)
            continue
        t0 = time.monotonic()
        base = model_inputs(run.config)
        s0 = run.snapshot(0)
        cal = compare.calibrate_model(base, s0, MODEL_KEYS)
        measured = compare.calibrate_model(base, s0, compare.CALIBRATION_KEYS,
                                           next_snapshot=run.snapshot(1)).table
        sample0 = compare.dem_sample(s0)
        sf, vf = compare.fabric(sample0), compare.void_fraction(sample0)
        nu0_z = nu_of_coordination(sf.Z)
        options = SMALL_MODEL if small else {}
        cal_entry, c = _model_run(run, cal.params, case, options, report=not small)
        z_entry, cz = _model_run(run, cal.params.replace(nu0=nu0_z), case / "nuZ", options,
                                 report=not small)
        z_entry.pop("couple_stress", None)   # the calibrated model's is the one reported
        z_entry["what_it_isolates"] = NU0_FROM_Z
        z_entry["ratio_check"] = _ratio_check(c.path, cz.path)
        peak = c.pairing.peak_snapshot
        dem_peak = _instant(c.path, peak)
        assert dem_peak["q_over_p"] == c.band.peak_q_over_p, "the band analysis's peak"
        # the comparison's kinematic test: into the peak, and in the band (the
        # increment after stage 3, else the last one; kept when the band has strain)
        into_peak, in_band = c.kinematics.tests
        kin = {"peak": _kinematic(into_peak, into_peak.k1)}
        band = c.band.band
        if band.k1 > band.k0 and in_band.why is None:
            kin["band"] = _kinematic(in_band, in_band.k1)
        h = run.history
        kin["path"] = [dict(_kinematic(compare.contact_kinematics(run.snapshot(k - 1),
                                                                   run.snapshot(k)), k),
                            axial_strain=float(-h["eps22"].iloc[k]))
                       for k in range(1, run.n_snapshots)]
        band_dict = {k: v for k, v in c.band.to_dict().items() if k != "windows"}
        out = {"case": name, "dem_config": _case(name, small), "calibrated": MODEL_KEYS,
               "calibration": measured.to_dict("records"),
               "dem_start": {**_instant(c.path, 0), "Z": sf.Z, "Z_mech": sf.Z_mech,
                             "nu_nominal": vf.nu, "nu_nominal_se": vf.nu_se,
                             "nu_true": vf.nu_true, "nu_true_se": vf.nu_true_se,
                             "N_of_nu0": float(continuum.coordination_number(cal.params.nu0)),
                             "nu0_from_Z": nu0_z, "a_c_noise_floor": sf.noise_floor},
               "dem_peak": dem_peak, "dem_end": _instant(c.path, run.n_snapshots - 1),
               "dem_band": band_dict,
               "dem_band_state": _band_state(run, band) if band.k1 > band.k0 else {},
               "kinematic_test": kin, "models": {"calibrated": cal_entry, "nu0_from_Z": z_entry},
               "wall_time_s": time.monotonic() - t0}
        (case / "study.json").write_text(json.dumps(_strict(out), indent=1, allow_nan=False))
        dq = z_entry["ratio_check"]["q_over_p"]["max_abs_diff"]
        print(f"{name}: model side {out['wall_time_s']:.0f} s; max |Δ q/p| calibrated vs "
              f"nu0_from_Z on the DEM's kinematics {dq}; " + "; ".join(
                  f"{k}: bifurcation {v['bifurcation'].get('found')} at eps22 "
                  f"{v['bifurcation'].get('eps22')}" for k, v in out["models"].items()), flush=True)


def _strict(x):
    """``x`` as strict JSON data: numpy scalars and arrays as Python ones,
    non-finite floats as None, anything else unknown as its str."""
    if isinstance(x, dict):
        return {str(k): _strict(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_strict(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x if x is None or isinstance(x, str) else str(x)


FIGURES = Path("docs/figures")
_STYLE = {"k46": ("tab:red", "spring kn/p = 46"), "k460": ("tab:blue", "spring kn/p = 462"),
          "rigid": ("k", "rigid")}
DIRECTION_STRAIN = 0.025


def _save(fig, title: str, name: str) -> Path:
    import matplotlib.pyplot as plt
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out = FIGURES / name
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _style(name: str) -> tuple[str, str]:
    colour, label = _STYLE[name.split("_")[1]]
    if name.endswith("_s1"):
        return colour, label + ", seed 1"
    return ("tab:orange", label + ", loose") if name.endswith("_loose") else (colour, label)


def _load(out_dir: str, name: str):
    case = Path(out_dir) / name
    study = json.loads((case / "study.json").read_text())
    path = pd.read_csv(case / "compare" / "path.csv")
    path_z = pd.read_csv(case / "nuZ" / "compare" / "path.csv")
    models = {k: continuum.BiaxialResult.load(case / d) for k, d in
              (("calibrated", "model"), ("nu0_from_Z", "nuZ/model"))}
    return dem.load_run(case / "dem"), study, path, path_z, models


def figure_stress(out_dir: str, names: list[str]) -> Path:
    """q/p and volumetric strain against axial strain per friction: the DEM
    cases (q/p of the interior at each snapshot's instant, ±2 SE shaded;
    thin: the history's boundary q/p, an average over the output interval,
    drawn at the interval's mid-strain) and the model's own test (dashed: ν0
    calibrated; dotted: ``nu0_from_Z``)."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.5), sharex=True)
    for col, mu in enumerate((0.5, 0.1)):
        for name in [n for n in names if n.startswith(f"mu{mu}_")]:
            run, study, path, _, models = _load(out_dir, name)
            colour, label = _style(name)
            eps = -100 * path["eps22_boundary"].to_numpy()
            q, se = path["q_over_p_dem"].to_numpy(), path["q_over_p_dem_se"].to_numpy()
            axes[0, col].fill_between(eps, q - 2 * se, q + 2 * se, color=colour, alpha=0.15, lw=0)
            axes[0, col].plot(eps, q, color=colour, label=f"DEM {label}")
            h = run.history
            he = -100 * h["eps22"].to_numpy()
            axes[0, col].plot(0.5 * (he[1:] + he[:-1]), h["q_over_p"].to_numpy()[1:], color=colour,
                              lw=0.6, alpha=0.5)
            axes[1, col].plot(he, 100 * (h["eps11"] + h["eps22"]), color=colour)
            for key, ls in (("calibrated", "--"), ("nu0_from_Z", ":")):
                mh = models[key].history
                me = -mh["eps22"].to_numpy()
                tag = "model" if key == "calibrated" else "model, N(ν0) = Z"
                axes[0, col].plot(100 * me, mh["q_over_p"], ls, color=colour, lw=1.2,
                                  label=f"{tag} ({label})")
                axes[1, col].plot(100 * me, 100 * (mh["eps11"] + mh["eps22"]), ls, color=colour,
                                  lw=1.2)
        axes[0, col].set_title(f"μ = {mu}")
        axes[0, col].set_ylabel("q/p")
        axes[1, col].set_ylabel("volumetric strain ε11 + ε22 (%)")
        axes[1, col].set_xlabel("axial strain −ε22 (%)")
        axes[0, col].legend(fontsize=7)
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
    return _save(fig, "Like-for-like, N = 1000, seed 0: DEM (solid: interior q/p at the snapshot "
                 "instants, ±2 SE; thin: boundary q/p averaged over each output interval, at its "
                 "mid-strain)\nand the model's own biaxial test (dashed: ν0 calibrated; dotted: ν0 "
                 "with N(ν0) = Z)", "findings_stress.png")


_PATH_PANELS = (("Z", "Z (active contacts per particle)", 1.0),
                ("a_n", "normal-force anisotropy a_n", 1.0),
                ("a_c", "contact anisotropy a_c", 1.0),
                ("sliding_fraction", "fraction of contacts sliding", 1.0),
                ("empty_fraction", "fraction of 10° bins without contact", 1.0),
                ("fn_mean", "mean |f_n| (kN)", 1e-3))


def figure_path(out_dir: str, name: str) -> Path:
    """The path comparison of one case: the DEM (±2 SE) against the model
    on the DEM's kinematics and in its own test, both calibrations."""
    import matplotlib.pyplot as plt
    run, study, path, path_z, _ = _load(out_dir, name)
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    eps = -100 * path["eps22_boundary"]
    for ax, (m, label, scale) in zip(axes.ravel(), _PATH_PANELS):
        d, se = scale * path[f"{m}_dem"], scale * path[f"{m}_dem_se"]
        ax.fill_between(eps, d - 2 * se, d + 2 * se, color="0.8")
        ax.plot(eps, d, "k-", label="DEM (±2 SE)")
        ax.plot(eps, scale * path[f"{m}_model_kinematic"], "r-", label="model, DEM's kinematics")
        ax.plot(eps, scale * path[f"{m}_model_test"], "r--", label="model, same test")
        ax.plot(eps, scale * path_z[f"{m}_model_kinematic"], "b-", lw=1,
                label="N(ν0) = Z: DEM's kinematics")
        ax.plot(eps, scale * path_z[f"{m}_model_test"], "b--", lw=1, label="N(ν0) = Z: same test")
        if m == "Z":
            ax.plot(eps, path["Z_mech_dem"], "k:", label="DEM Z_mech")
        ax.axvline(100 * study["dem_peak"]["axial_strain"], color="0.5", lw=0.8)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("axial strain (%)")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    return _save(fig, f"Path comparison, {name} (grey line: the DEM's peak of q/p)",
                 f"findings_path_{name}.png")


def figure_affinity(out_dir: str, names: list[str]) -> Path:
    """Affinity slopes of the contact kinematics (measured on affine relative
    displacement at the contacts, per output increment) along the path."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    for name in names:
        _, study, _, _, _ = _load(out_dir, name)
        colour, label = _style(name)
        mu = name.split("_")[0][2:]
        ls = "-" if mu == "0.5" else "--"
        rows = pd.DataFrame(study["kinematic_test"]["path"])
        for ax, key in zip(axes, ("affinity_n", "affinity_t")):
            ax.plot(100 * rows["axial_strain"], rows[key], ls, color=colour,
                    label=f"{label}, μ = {mu}")
            ax.plot(100 * study["dem_peak"]["axial_strain"],
                    float(np.interp(study["dem_peak"]["axial_strain"], rows["axial_strain"],
                                    rows[key])), "o", color=colour)
    for ax, t in zip(axes, ("normal: Δu_n measured / affine", "tangential: Δu_t measured / affine")):
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_title(t, fontsize=10)
        ax.set_xlabel("axial strain (%)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("affinity slope (1 = the model's assumption)")
    axes[0].set_ylim(-0.5, 2.0)
    axes[1].legend(fontsize=7)
    return _save(fig, "Kinematic test along the path (dots: the DEM's peak), interior, "
                 "increments of 0.25 % axial strain", "findings_affinity.png")


def _model_at(params, row) -> "compare.Sample | None":
    e = np.array([[row["eps11"], row["eps12"]], [row["eps12"], row["eps22"]]])
    nu = float(continuum.void_ratio(params.nu0, e))
    lo, hi = continuum.NU_RANGE
    return compare.model_sample(params, e, nu=nu) if lo <= nu <= hi else None


def figure_directions(out_dir: str, names: list[str]) -> Path:
    """Contacts per direction and the sliding fraction per direction at
    DIRECTION_STRAIN: the DEM against the model on the DEM's kinematics."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, len(names), figsize=(4.2 * len(names), 6.5), squeeze=False)
    for col, name in enumerate(names):
        run, study, path, path_z, models = _load(out_dir, name)
        k = int(np.argmin(np.abs(-path["eps22_boundary"] - DIRECTION_STRAIN)))
        row = path.iloc[k]
        dd = compare.direction_density(compare.dem_sample(run.snapshot(k)), 36, by_mode=True)
        th = np.degrees(dd.theta)
        half = th < 180
        slide = dd.mode_fraction["GS+"] + dd.mode_fraction["GS-"]
        axes[0, col].step(th[half], dd.density[half], where="mid", color="k", label="DEM")
        axes[1, col].step(th[half], slide[half], where="mid", color="k", label="DEM")
        for key, colour in (("calibrated", "r"), ("nu0_from_Z", "b")):
            p = models[key].params
            ms = _model_at(p, row)
            if ms is None:
                continue
            md = compare.direction_density(ms, 36, by_mode=True)
            ms_slide = md.mode_fraction["GS+"] + md.mode_fraction["GS-"]
            tag = "model" if key == "calibrated" else "model, N(ν0) = Z"
            axes[0, col].step(th[half], md.density[half], where="mid", color=colour, label=tag)
            axes[1, col].step(th[half], ms_slide[half], where="mid", color=colour, label=tag)
        axes[0, col].set_title(f"{name}, −ε22 = {100 * -row['eps22_boundary']:.2f} %", fontsize=9)
        axes[0, col].set_ylabel("contacts per particle per rad")
        axes[1, col].set_ylabel("sliding fraction")
        axes[1, col].set_xlabel("contact direction θ (deg from x1; compression along 90°)")
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
            ax.set_xlim(0, 180)
        axes[0, col].legend(fontsize=7)
    return _save(fig, "By direction, model on the DEM's kinematics", "findings_directions.png")


#: the cases of figure_attribution: like for like (kn/p = 46), both frictions, both seeds
ATTRIBUTION_CASES = ("mu0.5_k46", "mu0.1_k46", "mu0.5_k46_s1", "mu0.1_k46_s1")


def figure_attribution(out_dir: str, names: list[str]) -> Path:
    """The attribution ladder of the calibrated model, one row per case: q/p
    of every step against −ε22 and the stacked shares of the q/p gap, each
    row the report's own figure (compare.report's ``fig_attribution`` of the
    case's compare/attribution.csv) with the case as its title, stacked."""
    import matplotlib.image
    from compare.report._attribution import fig_attribution

    images = []
    for name in names:
        table = compare.Attribution.load(Path(out_dir) / name / "compare").table
        fig, _ = fig_attribution(table)
        fig.suptitle(f"{name} ({_style(name)[1]}, μ = {name.split('_')[0][2:]})", fontsize=10)
        fig.subplots_adjust(top=0.9)
        fig.canvas.draw()
        images.append(np.asarray(fig.canvas.buffer_rgba()))
    out = FIGURES / "findings_attribution.png"
    matplotlib.image.imsave(out, np.concatenate(images, axis=0))
    return out


def figures(out_dir: str, names: list[str]) -> None:
    import matplotlib
    matplotlib.use("Agg")
    done = [n for n in (names or list(CASES)) if (Path(out_dir) / n / "study.json").is_file()]
    seed0 = [n for n in done if not n.endswith("_s1")]   # the figures show seed 0
    FIGURES.mkdir(parents=True, exist_ok=True)
    print(figure_stress(out_dir, seed0))
    print(figure_affinity(out_dir, seed0))
    for name in [n for n in seed0 if n.endswith("_k46")]:
        print(figure_path(out_dir, name))
    print(figure_directions(out_dir, [n for n in seed0 if not n.endswith("_rigid")] or seed0))
    ladder = [n for n in ATTRIBUTION_CASES if n in done]
    if ladder:
        print(figure_attribution(out_dir, ladder))


def _at(path: pd.DataFrame, column: str, strain: float) -> float:
    """A path-table column at the snapshot nearest to an axial strain."""
    k = int(np.argmin(np.abs(-path["eps22_boundary"].to_numpy() - strain)))
    return float(path[column].iloc[k])


#: the ladder's strains in the summary (boundary −ε22), a subset of ATTRIBUTION_STRAINS
SUMMARY_STRAINS = (0.0025, 0.005, 0.01, 0.02)
_LADDER_Q = ("model", "coordination", "network", "sliding", "kinematics", "dem")
_LADDER_SHARE = ("coordination", "network", "sliding", "kinematics", "residual")


def _num(x, fmt: str) -> str:
    """``x`` formatted; n/a for None or NaN, and never a negative zero."""
    if x is None or not math.isfinite(x):
        return "n/a"
    text = format(x, fmt)
    return format(0.0, fmt) if float(text) == 0.0 else text


def _pm(x, se, fmt: str) -> str:
    return f"{_num(x, fmt)} ± {_num(se, fmt)}"


def _markdown(rows: list[dict]) -> str:
    """A Markdown table of rows of strings (the keys of the first row)."""
    keys = list(rows[0])
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    return "\n".join(lines + ["| " + " | ".join(str(r[k]) for k in keys) + " |" for r in rows])


def _why(end: dict) -> str:
    """Why a model's homogeneous stage ended, short."""
    why = end.get("why") or ""
    if why.startswith("void ratio out of range"):
        return "N(ν) = 6" if end["N"] > 3 else "N(ν) = 0"
    return "strain limit" if why == "eps22_limit" else why


def _ladder(study: dict, target) -> dict | None:
    """The attribution block of study.json at a target strain (or "peak")."""
    blocks = study["models"]["calibrated"]["attribution"]
    return next((b for b in blocks if b["target"] == target), None)


def _summary_row(name: str, run, st: dict, path, path_z, models) -> dict:
    """One case's numbers (summary.csv)."""
    cal = {r["parameter"]: r for r in st["calibration"]}
    start, peak, end = st["dem_start"], st["dem_peak"], st["dem_end"]
    band = st["dem_band"].get("band") or {}
    onset = st["dem_band"].get("onset") or {}
    kin = pd.DataFrame(st["kinematic_test"]["path"])
    early = kin[kin["axial_strain"] <= 0.0101]
    bs = st["dem_band_state"]
    r = {"case": name, "strain_reached": end["axial_strain"],
         "nu0": cal["nu0"]["value"], "nu0_se": cal["nu0"]["value_se"],
         "nu_nominal": start["nu_nominal"], "nu_nominal_se": start["nu_nominal_se"],
         "chi": cal["chi"]["value"], "chi_se": cal["chi"]["value_se"],
         "chi_star": cal["chi_star"]["value"], "chi_star_se": cal["chi_star"]["value_se"],
         "f_initial": cal["f_initial"]["value"], "f_initial_se": cal["f_initial"]["value_se"],
         "Z": start["Z"], "Z_mech": start["Z_mech"], "N_of_nu0": start["N_of_nu0"],
         "nu0_from_Z": start["nu0_from_Z"],
         "start_q_over_p": start["q_over_p"], "start_q_over_p_se": start["q_over_p_se"],
         "peak_q_over_p": peak["q_over_p"], "peak_q_over_p_se": peak["q_over_p_se"],
         "peak_strain": peak["axial_strain"], "peak_eps_vol": peak["eps_vol"],
         "end_q_over_p": end["q_over_p"], "end_q_over_p_se": end["q_over_p_se"],
         "end_eps_vol": end["eps_vol"],
         "onset_from": onset.get("eps_from"), "onset_to": onset.get("eps_to"),
         "onset_angle_deg": onset.get("angle_to_x1_deg"),
         "band_angle_deg": band.get("angle_to_x1_deg"), "band_fwhm_d": band.get("thickness_d"),
         "band_erf_d": band.get("thickness_erf_d"), "band_localisation": band.get("localisation"),
         "nu_band": bs.get("nu_band"), "nu_outside": bs.get("nu_outside"),
         "rot_rms_band": bs.get("rotation_rel_band_rms"),
         "rot_rms_outside": bs.get("rotation_rel_outside_rms"),
         "affinity_n_to_1pct": float(early["affinity_n"].mean()),
         "affinity_t_to_1pct": float(early["affinity_t"].mean()),
         "affinity_n_peak": st["kinematic_test"]["peak"]["affinity_n"],
         "affinity_t_peak": st["kinematic_test"]["peak"]["affinity_t"],
         "affinity_n_band": st["kinematic_test"].get("band", {}).get("affinity_n"),
         "affinity_t_band": st["kinematic_test"].get("band", {}).get("affinity_t"),
         "ratio_check_q_over_p": st["models"]["nu0_from_Z"]["ratio_check"]["q_over_p"][
             "max_abs_diff"]}
    for tag, m in st["models"].items():
        he, b = m["homogeneous_end"], m["bifurcation"]
        r[f"{tag}_end_strain"] = he["axial_strain"]
        r[f"{tag}_end_q_over_p"] = he["q_over_p"]
        r[f"{tag}_end_N"] = he["N"]
        r[f"{tag}_end_why"] = _why(he)
        r[f"{tag}_sigma11_0"] = he["sigma11_0"]
        r[f"{tag}_bifurcation"] = b.get("found")
        r[f"{tag}_bif_strain"] = -b["eps22"] if b.get("found") else None
        r[f"{tag}_bif_angle_deg"] = (min(b["theta_deg"], 180.0 - b["theta_deg"])
                                     if b.get("found") else None)
        r[f"{tag}_bif_delta_nu"] = b.get("delta_nu")
        band_m = models[tag].band
        for g in (0.02, 0.05):
            hit = band_m[np.isclose(band_m["shear"], g)] if len(band_m) else band_m
            r[f"{tag}_thickness_d_at_{g}"] = float(hit["thickness_d"].iloc[0]) if len(hit) else None
    for target in SUMMARY_STRAINS + ("peak",):
        blk = _ladder(st, target)
        tag = "peak" if target == "peak" else f"{100 * target:g}pct"
        if blk is None:
            continue
        rows = {row["step"]: row for row in blk["rows"]}
        r[f"ladder_{tag}_strain"] = blk["axial_strain"]
        r[f"ladder_{tag}_alpha_n"], r[f"ladder_{tag}_alpha_t"] = blk["alpha_n"], blk["alpha_t"]
        for step in _LADDER_Q:
            r[f"ladder_{tag}_{step}_q_over_p"] = rows[step]["q_over_p"]
            r[f"ladder_{tag}_{step}_p"] = rows[step]["p"]
        for step in _LADDER_SHARE:
            r[f"ladder_{tag}_{step}_share_q_over_p"] = rows[step]["share_q_over_p"]
    cs = st["models"]["calibrated"].get("couple_stress")
    if cs:
        dm, mm = cs["dem"], cs["model"]
        r.update({"cs_k1": cs["k1"], "cs_p": cs["p"], "cs_nu": cs["nu"], "cs_Z": cs["Z"],
                  "cs_N_nu": cs["N_nu"], "cs_dem_B_roll_over_p_d2": dm["modulus_roll_over_p_d2"],
                  "cs_dem_B_roll_over_p_d2_se": dm["modulus_roll_over_p_d2_se"],
                  "cs_dem_affine_over_p_d2": dm["modulus_roll_affine_over_p_d2"],
                  "cs_rotational_affinity": dm["rotational_affinity"],
                  "cs_rotational_affinity_se": dm["rotational_affinity_se"],
                  "cs_model_at_z_over_p_d2": mm["modulus_roll_at_z_over_p_d2"],
                  "cs_model_at_active_z_over_p_d2": mm["modulus_roll_at_active_z_over_p_d2"],
                  "cs_model_at_n_over_p_d2": mm["modulus_roll_at_n_over_p_d2"],
                  "cs_model_band_over_p_d2": mm.get("modulus_roll_band_over_p_d2"),
                  "cs_model_contact_fraction": mm["contact_fraction"],
                  "cs_like_for_like": cs["like_for_like"]})
    for e in (0.01, 0.02):
        for col in ("q_over_p", "Z", "a_c", "a_n", "sliding_fraction", "empty_fraction"):
            r[f"{col}_dem_{e}"] = _at(path, f"{col}_dem", e)
            r[f"{col}_kin_{e}"] = _at(path, f"{col}_model_kinematic", e)
            r[f"{col}_test_{e}"] = _at(path, f"{col}_model_test", e)
            r[f"{col}_kinZ_{e}"] = _at(path_z, f"{col}_model_kinematic", e)
    return r


def _tables(t: pd.DataFrame) -> list[tuple[str, list[dict]]]:
    """The Markdown tables of the summary from its rows."""
    rec = t.to_dict("records")
    cal = [{"case": r["case"], "ν0 (true)": _pm(r["nu0"], r["nu0_se"], ".4f"),
            "ν nominal": _pm(r["nu_nominal"], r["nu_nominal_se"], ".4f"),
            "χ = a_c": _pm(r["chi"], r["chi_se"], ".3f"),
            "f_initial (N)": _pm(r["f_initial"], r["f_initial_se"], ".0f"),
            "Z": _num(r["Z"], ".2f"), "Z_mech": _num(r["Z_mech"], ".2f"),
            "N(ν0)": _num(r["N_of_nu0"], ".2f"), "N(ν0)/Z": _num(r["N_of_nu0"] / r["Z"], ".3f"),
            "ν0 with N(ν0) = Z": _num(r["nu0_from_Z"], ".4f")} for r in rec]
    dem_rows = [{"case": r["case"], "start q/p": _pm(r["start_q_over_p"], r["start_q_over_p_se"], ".3f"),
                 "peak q/p": _pm(r["peak_q_over_p"], r["peak_q_over_p_se"], ".3f"),
                 "peak −ε22 (%)": _num(100 * r["peak_strain"], ".2f"),
                 "ε_vol at peak (%)": _num(100 * r["peak_eps_vol"], ".2f"),
                 "end q/p": _pm(r["end_q_over_p"], r["end_q_over_p_se"], ".3f"),
                 "end −ε22 (%)": _num(100 * r["strain_reached"], ".2f"),
                 "band angle (deg)": _num(r["band_angle_deg"], ".1f")} for r in rec]
    mod = []
    for r in rec:
        for tag in ("calibrated", "nu0_from_Z"):
            mod.append({"case": r["case"], "model": tag,
                        "σ11(0) (N/m)": _num(r[f"{tag}_sigma11_0"], ".4g"),
                        "homogeneous end −ε22 (%)": _num(100 * r[f"{tag}_end_strain"], ".2f"),
                        "why": r[f"{tag}_end_why"], "q/p there": _num(r[f"{tag}_end_q_over_p"], ".3f"),
                        "bifurcation −ε22 (%)": (_num(100 * r[f"{tag}_bif_strain"], ".2f")
                                                 if r[f"{tag}_bifurcation"] else "none"),
                        "angle to x1 (deg)": (_num(r[f"{tag}_bif_angle_deg"], ".1f")
                                              if r[f"{tag}_bifurcation"] else "–")})
    lad = []
    for r in rec:
        for target in SUMMARY_STRAINS:
            tag = f"{100 * target:g}pct"
            if f"ladder_{tag}_strain" not in r or not math.isfinite(r[f"ladder_{tag}_strain"]):
                continue
            row = {"case": r["case"], "−ε22 (%)": _num(100 * r[f"ladder_{tag}_strain"], ".2f")}
            row.update({f"q/p {s}": _num(r[f"ladder_{tag}_{s}_q_over_p"], ".3f") for s in _LADDER_Q})
            row.update({f"share {s} (%)": _num(100 * r[f"ladder_{tag}_{s}_share_q_over_p"], ".0f")
                        for s in _LADDER_SHARE})
            row.update({"α_n": _num(r[f"ladder_{tag}_alpha_n"], ".3f"),
                        "α_t": _num(r[f"ladder_{tag}_alpha_t"], ".3f")})
            lad.append(row)
    cs = [{"case": r["case"], "k1": int(r["cs_k1"]), "p (N/m)": _num(r["cs_p"], ".4g"),
           "ν": _num(r["cs_nu"], ".4f"), "Z": _num(r["cs_Z"], ".2f"),
           "DEM B_roll/(p d²)": _pm(r["cs_dem_B_roll_over_p_d2"], r["cs_dem_B_roll_over_p_d2_se"], ".3f"),
           "DEM affine/(p d²)": _num(r["cs_dem_affine_over_p_d2"], ".3f"),
           "rotational affinity": _pm(r["cs_rotational_affinity"], r["cs_rotational_affinity_se"], ".3f"),
           "model N = Z": _num(r["cs_model_at_z_over_p_d2"], ".3f"),
           "model active = Z": _num(r["cs_model_at_active_z_over_p_d2"], ".3f"),
           "model N(ν)": _num(r["cs_model_at_n_over_p_d2"], ".3f"),
           "model band centre": _num(r["cs_model_band_over_p_d2"], ".3f"),
           "like for like": r["cs_like_for_like"]}
          for r in rec if r["case"].split("_")[1] == "k46" and "cs_k1" in r and math.isfinite(r["cs_k1"])]
    return [("Calibration (start of loading, interior)", cal),
            ("The DEM at the snapshot instants (interior Love–Weber q/p ± SE)", dem_rows),
            ("The model's homogeneous stage and bifurcation", mod),
            ("Attribution ladder of the calibrated model: q/p per step and shares of the q/p gap",
             lad), ("Couple stress (kn/p = 46 cases; over one p d²)", cs)]


def summary(out_dir: str, names: list[str]) -> None:
    """Markdown tables of the study (docs/findings.md) and OUT_DIR/summary.csv
    (one row per case, every number of :func:`_summary_row`)."""
    rows = []
    for name in [n for n in (names or list(CASES)) if (Path(out_dir) / n / "study.json").is_file()]:
        run, st, path, path_z, models = _load(out_dir, name)
        rows.append(_summary_row(name, run, st, path, path_z, models))
    t = pd.DataFrame(rows)
    t.to_csv(Path(out_dir) / "summary.csv", index=False)
    for title, table in _tables(t):
        if table:
            print(f"\n{title}\n\n{_markdown(table)}")
    q = t["ratio_check_q_over_p"]
    print(f"\nmax |Δ q/p| calibrated vs nu0_from_Z on the DEM's kinematics: {q.max():.3g} "
          f"(per case {dict(zip(t['case'], q))})")
    print("\nThe kinematics step split (shares of the q/p gap, %, at −ε22 = "
          + " / ".join(f"{100 * s:g} %" for s in SPLIT_STRAINS) + "): normal (α_n alone) and "
          "tangential (α_t alone), each from the sliding step\n")
    print("| case | kinematics | normal | tangential |\n|---|---|---|---|")
    for name in t["case"]:
        print(f"| {name} | " + " | ".join(_split_shares(out_dir, name)) + " |")


#: boundary axial strains −ε22 of the kinematics split in the summary
SPLIT_STRAINS = (0.0025, 0.005, 0.01, 0.02)


def _split_shares(out_dir: str, name: str) -> list[str]:
    """The ladder's kinematics share and its normal and tangential parts
    (compare/attribution*.csv of the case) at :data:`SPLIT_STRAINS`."""
    a = compare.Attribution.load(Path(out_dir) / name / "compare")
    x = -a.table.groupby("snapshot")["eps22_boundary"].first()
    ks = [int((x - s).abs().idxmin()) for s in SPLIT_STRAINS]
    lad = a.table.pivot(index="snapshot", columns="step", values="share_q_over_p")
    alone = a.alone.pivot(index="snapshot", columns="step", values="share_q_over_p")
    cols = [lad["kinematics"], alone["kinematics_normal"], alone["kinematics_tangential"]]
    return ["/".join(f"{100 * c.loc[k]:.0f}" if np.isfinite(c.loc[k]) else "—" for k in ks)
            for c in cols]


def main(argv: list[str]) -> None:
    if len(argv) < 2 or argv[0] not in ("run", "model", "figures", "summary"):
        sys.exit(__doc__)
    small = "--small" in argv
    cmd, out, *names = [a for a in argv if a != "--small"]
    if small and cmd not in ("run", "model"):
        print(f"like_for_like_study.py {cmd}: --small is an option of run and model only",
              file=sys.stderr)
        sys.exit(2)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        sys.exit(f"unknown case(s) {unknown}; allowed: {list(CASES)}")
    if cmd in ("run", "model"):
        {"run": run, "model": model_side}[cmd](out, names, small)
    else:
        {"figures": figures, "summary": summary}[cmd](out, names)


if __name__ == "__main__":
    main(sys.argv[1:])
