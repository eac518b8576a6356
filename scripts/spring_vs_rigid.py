"""The spring-law DEM biaxial test at the model's stiffness number, and its
figure beside the rigid-law run at the same friction.

    python scripts/spring_vs_rigid.py run OUT_DIR [--small]
        N = 4000, kn = kt = 4e7 N/m, R = 5 mm, confining stress 8.65e5 N/m
        (the model's isotropic stress: kn/p = 46), mu = 0.5,
        everything else as the shipped ``paper`` scenario's DEM (rolling
        resistance eta = 0.1, platen friction 0.1, flexible membrane,
        I = 1e-4) to 15 % axial strain.  ``--small``: the same with 200 disks
        to 0.3 % in 3 snapshots (:data:`SMALL`, seconds; tests/test_scripts.py).
    python scripts/spring_vs_rigid.py figure SPRING_RUN RIGID_RUN [OUT_PNG] [JSON]
        q/p and volumetric strain against axial strain for both runs, and
        each run's shear-strain map after the peak (compare.analyse_band:
        strip scan, contrast over the shuffled field, onset of localisation);
        prints (and writes to JSON) peak q/p and its strain, the onset and
        the band.  Default OUT_PNG: docs/figures/dem_spring_vs_rigid.png.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

import dem
from compare import analyse_band
from dem_band_figure import _disks, _fields  # the band figure's helpers (same directory)

SPRING_4000 = dict(n_particles=4000, radius=0.005, mu=0.5, rolling="elastic_plastic",
                   rolling_eta=0.1, confining_pressure=8.65e5, platen_friction=0.1,
                   lateral_boundary="flexible", inertial_number=1.0e-4, axial_strain_max=0.15,
                   output_every=0.0025, seed=0, contact_law="spring", kn=4.0e7, kt=4.0e7)

#: ``run --small``: what changes for a run of seconds
SMALL = dict(n_particles=200, hold_steps=200, axial_strain_max=0.003, output_every=0.001)


def run(out: str, small: bool = False) -> None:
    cfg = dem.BiaxialConfig(**(dict(SPRING_4000, **SMALL) if small else SPRING_4000))
    t0 = time.monotonic()
    r = dem.run_biaxial(cfg, out, progress=True, resume=True)
    print(f"wall time {time.monotonic() - t0:.0f} s; status {r.status}; stiffness {r.stiffness}")


def summary(run, result) -> dict:
    """Peak, onset and band of one run's band analysis, plus its stiffness."""
    on, b = result.onset, result.band
    h = run.history
    return {"path": str(run.path), "contact_law": run.config.contact_law,
            "peak_q_over_p": result.peak_q_over_p, "peak_axial_strain": result.peak_axial_strain,
            "q_over_p_at_end": float(h["q_over_p"].iloc[-1]),
            "axial_strain_at_end": float(-h["eps22"].iloc[-1]),
            "onset": None if on is None else [on.eps_from, on.eps_to],
            "band_angle_to_x1_deg": b.angle_to_x1_deg, "band_contrast_ratio": b.localisation,
            "band_thickness_fwhm_d": b.thickness_d, "band_thickness_erf_d": b.thickness_erf_d,
            "void_fraction_start": float(h["void_fraction"].iloc[0]),
            "Z_start": float(h["Z"].iloc[0]), "stiffness": run.stiffness,
            "status": run.status.get("state")}


def figure(spring_dir: str, rigid_dir: str, out: str = "docs/figures/dem_spring_vs_rigid.png",
           json_out: str | None = None) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [dem.load_run(spring_dir), dem.load_run(rigid_dir)]
    results = [analyse_band(r) for r in runs]
    sums = [summary(r, res) for r, res in zip(runs, results)]
    for s in sums:
        print(json.dumps(s, indent=1))
    fig = plt.figure(figsize=(13, 6.4))
    gs = fig.add_gridspec(2, 3, width_ratios=[1.4, 1, 1])
    ax, ax2 = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[1, 0])
    for run, s, style in zip(runs, sums, ("r-", "k-")):
        h, cfg = run.history, run.config
        eps = -h["eps22"].to_numpy()
        if cfg.spring:
            label = (f"spring, kn/p = {cfg.kn_over_p:.0f}, "
                     f"⟨δ⟩/R = {s['stiffness'].get('delta_mean_over_R', float('nan')):.3f}")
        else:
            label = f"rigid (pymunk impulses), p = {cfg.confining_pressure:.3g} N/m"
        ax.plot(100 * eps, h["q_over_p"], style, lw=1, label=label)
        ev = (1 + h["eps11"]) * (1 + h["eps22"]) - 1
        ax2.plot(100 * eps, 100 * ev, style, lw=1, label=f"{cfg.contact_law}: ν0 = "
                 f"{s['void_fraction_start']:.3f}, Z0 = {s['Z_start']:.2f}")
        if s["onset"] is not None:
            ax.axvspan(100 * s["onset"][0], 100 * s["onset"][1], color=style[0], alpha=0.12)
    ax.set_ylabel("q/p = (σ11 − σ22)/(−σ11 − σ22)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax2.set_xlabel("axial strain −ε22 (%)")
    ax2.set_ylabel("volumetric strain (%) (dilation > 0)")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    d = 2.0 * runs[0].config.radius
    for col, (run, res, s) in enumerate(zip(runs, results, sums), start=1):
        b = res.band
        x1, r1, strain, _ = _fields(run, b.k0, b.k1, d)
        onset = ("no localisation detected" if s["onset"] is None else
                 f"onset −ε22 {100 * s['onset'][0]:.1f}–{100 * s['onset'][1]:.1f} %")
        _disks(fig.add_subplot(gs[:, col]), x1, r1, strain.gamma, "viridis", 0,
               np.nanpercentile(strain.gamma, 98),
               f"{run.config.contact_law}: shear strain {100 * b.eps_from:.1f}→{100 * b.eps_to:.1f} %\n"
               f"strip scan {b.angle_to_x1_deg:.0f}° to x1, contrast/shuffled {b.localisation:.2f}, "
               f"FWHM {b.thickness_d:.1f} d\n{onset}")
    cfg = runs[0].config
    fig.suptitle(f"N = {cfg.n_particles}, μ = {cfg.mu}, rolling {cfg.rolling} "
                 f"(η = {cfg.rolling_eta}), platen μ = {cfg.platen_friction}, {cfg.lateral_boundary} "
                 f"boundary, I = {cfg.inertial_number:g}; peak q/p spring "
                 f"{sums[0]['peak_q_over_p']:.3f} at {100 * sums[0]['peak_axial_strain']:.2f} %, rigid "
                 f"{sums[1]['peak_q_over_p']:.3f} at {100 * sums[1]['peak_axial_strain']:.2f} %", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=80)
    plt.close(fig)
    if json_out:
        Path(json_out).write_text(json.dumps(sums, indent=2))
    print("wrote", out)


if __name__ == "__main__":
    cmd, args = sys.argv[1:2], sys.argv[2:]
    if cmd == ["run"] and len(args) in (1, 2) and args[1:] in ([], ["--small"]):
        run(args[0], small=args[1:] == ["--small"])
    elif cmd == ["figure"] and 2 <= len(args) <= 4:
        figure(*args)
    else:
        print(f"spring_vs_rigid.py {' '.join(sys.argv[1:])}: expected run OUT_DIR [--small] "
              "or figure SPRING_RUN RIGID_RUN [OUT_PNG] [JSON]", file=sys.stderr)
        sys.exit(2)
