"""The report's path figures: every path measure of both sides along the DEM's
path (the comparison's ``path``) and the kinematic test (its ``kinematics``)."""

from __future__ import annotations

import math

import numpy as np

from ._data import DEM_COLOUR, MODEL_COLOUR, REFERENCE_COLOUR, Data, finite, num, pct
from ._figures import _figure, _note

__all__ = ["PATH_PANELS", "fig_path", "fig_kinematics"]


#: panels of the path figure: (measure, axis label, scale to the plotted unit)
PATH_PANELS = (("q_over_p", "q/p  (–)", 1.0), ("Z", "Z, active contacts per particle", 1.0),
               ("a_c", "fabric anisotropy a_c  (–)", 1.0),
               ("theta_c", "fabric direction θ_c  (deg from x1, in [0, 180))", 180.0 / math.pi),
               ("sliding_fraction", "fraction of contacts sliding  (–)", 1.0),
               ("empty_fraction", "fraction of 10° bins without contact", 1.0),
               ("a_n", "normal-force anisotropy a_n  (–)", 1.0),
               ("theta_n", "normal-force direction θ_n  (deg from x1, in [0, 180))",
                180.0 / math.pi),
               ("fn_mean", "mean |f_n|  (kN)", 1e-3),
               ("nu_true", "ν_true (outside the union of the disks)", 1.0))


_AMPLITUDE_OF = {"theta_c": "a_c", "theta_n": "a_n"}


def _marks(ax, lines: dict) -> None:
    """Vertical lines at the DEM's peak and onset and the model's bifurcation
    (those in range); their labels go in the legend panel, not on the data."""
    for x, style in lines.values():
        ax.axvline(x, **style)


def fig_path(data: Data):
    """Every path measure, both sides on the same axes, against the boundary
    axial strain −ε22 (%)."""
    path = data.comparison.path
    reference = data.comparison.reference
    ref = reference.path if reference is not None and len(reference.path) else None
    fig = _figure(13, 13.5)
    axes = fig.subplots(4, 3).ravel()
    x = 100 * -path["eps22_boundary"].to_numpy(dtype=float) + 0.0
    lines: dict[str, tuple[float, dict]] = {}   # name: (−ε22 %, line style)
    peak = data.comparison.pairing.peak_snapshot
    if peak is not None:
        lines["DEM peak of q/p"] = (x[int(peak)], {"color": "0.45", "ls": "-", "lw": 0.8})
    if data.snaps.get(2) is not None:
        lines["DEM onset of localisation"] = (x[data.snaps[2]],
                                              {"color": "orange", "ls": "-", "lw": 1.0})
    b = data.model.bifurcation or {}
    bif = -100 * float(b["eps22"]) if finite(b.get("eps22")) else math.nan
    if finite(bif) and bif <= x.max():
        lines["model bifurcation"] = (bif, {"color": MODEL_COLOUR, "ls": "-.", "lw": 1.0})
    for ax, (m, label, scale) in zip(axes, PATH_PANELS):
        # axial directions in [0°, 180°): the compression axis (90°) does not wrap
        shown = (lambda v: np.mod(v * scale, 180.0)) if m.startswith("theta") else (
            lambda v: v * scale)
        d = shown(path[f"{m}_dem"].to_numpy(dtype=float))
        se = path[f"{m}_dem_se"].to_numpy(dtype=float) * scale
        ax.fill_between(x, d - se, d + se, color=DEM_COLOUR, alpha=0.15, lw=0)
        ax.plot(x, d, "-", color=DEM_COLOUR, lw=1.3)
        for curve, style, colour, lw in (("kinematic", "--", MODEL_COLOUR, 1.3),
                                         ("test", ":", "#2471a3", 1.6)):
            v = shown(path[f"{m}_model_{curve}"].to_numpy(dtype=float))
            if m in _AMPLITUDE_OF:  # no direction without an amplitude (isotropic model)
                v = np.where(path[f"{_AMPLITUDE_OF[m]}_model_{curve}"] > 1e-6, v, np.nan)
            ax.plot(x, v, style, color=colour, lw=lw)
        if ref is not None:  # the paper's model, closures off, on the DEM's kinematics
            v = shown(ref[f"{m}_model_kinematic"].to_numpy(dtype=float))
            if m in _AMPLITUDE_OF:
                v = np.where(ref[f"{_AMPLITUDE_OF[m]}_model_kinematic"] > 1e-6, v, np.nan)
            ax.plot(x, v, "-.", color=REFERENCE_COLOUR, lw=1.2)
        if m == "Z":
            ax.plot(x, path["Z_mech_dem"], "-", color="0.55", lw=0.9)
        if m == "nu_true":  # the nominal one counts every overlap twice
            ax.plot(x, path["nu_dem"], "-", color="0.55", lw=0.9)
        _marks(ax, lines)
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    ax = axes[len(PATH_PANELS)]
    for col, lab, st, c in (("eps22", "−ε22 region fit", "-", DEM_COLOUR),
                            ("eps11", "ε11 region fit", "-", "0.5"),
                            ("eps_vol", "ε11 + ε22 region fit (dilation > 0)", "-", "#27ae60"),
                            ("eps11_boundary", "ε11 boundary", "--", "0.5")):
        v = path[col].to_numpy(dtype=float) * (-100 if col == "eps22" else 100)
        ax.plot(x, v, st, color=c, lw=1.1, label=lab)
    ax.plot(x, x, "--", color=DEM_COLOUR, lw=0.8, label="−ε22 boundary")
    _marks(ax, lines)
    ax.set_ylabel("DEM strain (%)", fontsize=8)
    ax.legend(fontsize=6.5, loc="upper left")
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)
    leg = axes[-1]
    leg.set_axis_off()
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=DEM_COLOUR, lw=1.3), Line2D([], [], color="0.55", lw=0.9),
               Line2D([], [], color=MODEL_COLOUR, ls="--", lw=1.3),
               Line2D([], [], color="#2471a3", ls=":", lw=1.6)]
    labels = ["DEM, interior region (band: ± standard error)",
              "DEM Z_mech (no rattlers); DEM ν (nominal, 1 − Σπr²/ΣA_cell)",
              "model, DEM's kinematics (region's best-fit strain)",
              "model, same test (its own path at the same −ε22)"]
    if ref is not None:
        handles.append(Line2D([], [], color=REFERENCE_COLOUR, ls="-.", lw=1.2))
        labels.append("the paper's model (closures off), DEM's kinematics")
    for name, (_, line_style) in lines.items():
        handles.append(Line2D([], [], **line_style))
        labels.append(name)
    leg.legend(handles, labels, loc="center", fontsize=8, frameon=False)
    for ax in axes[:-1]:
        ax.set_xlabel("axial strain −ε22, boundary (%)", fontsize=8)
    fig.tight_layout()
    out = ("" if "model bifurcation" in lines else
           f" The model's bifurcation (−ε22 = {pct(bif / 100)}) lies beyond the DEM's range." if
           finite(bif) else " The model does not bifurcate.")
    cap = ("The path comparison: every measure at every DEM snapshot, DEM solid (the interior "
           "region, boundary layer of 2 mean diameters excluded; grey band ± one standard error "
           "where there is one), the model at the region's best-fit strain with κ = 0 and ν of "
           "the exact form dashed, the model's own stress-controlled path at the same boundary "
           "axial strain dotted (absent beyond its homogeneous stage). Angles in degrees from "
           "x1; the model's θ_n and a_n are undefined (not drawn) where a_c ≥ 1."
           + (f" Dash-dot: the paper's model with the same inputs and its closures "
              f"({', '.join(reference.closures)}) off, on the DEM's kinematics."
              if reference is not None and ref is not None else "") + out)
    return fig, cap


def _kinematics_row(axes, kin, label, lost_model):
    """One increment of :func:`compare.contact_kinematics` on three panels."""
    t = kin.table
    deg = np.degrees(t["theta"].to_numpy())
    width = 180.0 / len(t)
    for ax, q in zip(axes[:2], ("du_n", "du_t")):
        ax.plot(deg, t[q] * 1e6, "o-", color=DEM_COLOUR, ms=3, lw=1.1, label="DEM, measured")
        ax.plot(deg, t[f"{q}_affine"] * 1e6, "--", color=MODEL_COLOUR, lw=1.3,
                label="affine (the model's assumption)")
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set_ylabel(f"mean Δu_{q[-1]} per contact (µm)", fontsize=8)
        slope = kin.affinity_n if q == "du_n" else kin.affinity_t
        ax.set_title(f"{label}\nΔu_{q[-1]}: slope measured/affine = {num(slope, '.2f')}",
                     fontsize=8)
    ax = axes[2]
    for lo, hi in lost_model:
        ax.axvspan(lo, hi, color=MODEL_COLOUR, alpha=0.15, lw=0)
    ax.bar(deg, t["lost"], width=0.45 * width, align="edge", color="0.3", label="DEM lost")
    ax.bar(deg - 0.45 * width, t["gained"], width=0.45 * width, align="edge", color="0.7",
           label="DEM gained")
    ax.set_ylabel("contacts per 10° bin", fontsize=8)
    ax.set_title(f"{label}\n{kin.n_lost} lost, {kin.n_gained} gained of "
                 f"{kin.n_persisting + kin.n_lost}" + ("" if lost_model else
                                                       "; the model has contacts everywhere"),
                 fontsize=8)
    for a in axes:
        a.set_xlabel("contact direction θ (deg from x1, axial)", fontsize=8)
        a.set_xlim(0, 180)
        a.tick_params(labelsize=7)
        a.grid(alpha=0.3)
        a.legend(fontsize=6.5, loc="best")


def fig_kinematics(data: Data):
    """The comparison's kinematic test (:class:`compare.KinematicTests`): one
    row of three panels per increment, a note for one not measured."""
    kt = data.comparison.kinematics
    items = [(t.label, t) for t in kt.tests] or [("kinematic test", kt.why or "not computed")]
    fig = _figure(13, 4.0 * len(items))
    axes = fig.subplots(len(items), 3, squeeze=False)
    for row, (label, item) in zip(axes, items):
        why = item if isinstance(item, str) else item.why
        if why is not None:
            for ax in row:
                _note(ax, f"{label}: {why}", 8)
            continue
        assert not isinstance(item, str)        # a note has its why
        _kinematics_row(row, item, label, item.model_no_contact_deg)
    fig.tight_layout()
    cap = ("The kinematic test of the model: for the disk–disk contacts present at both ends "
           "of one output increment (0.25 % of axial strain by default), the measured relative "
           "displacement of the contact points (translations and rotations of both disks) "
           "against the affine prediction of the increment's best-fit strain E of the region, "
           "Δu_n = ℓ n·E n and Δu_t = ℓ t·E n (centres follow the strain, spins equal its "
           "rotation, as the model's contact law (2.4), (2.6) with κ = 0 assumes), mean per "
           "axial direction bin; the slope is the least-squares slope of measured on affine "
           "over all those contacts (1 affine, 0 no relative motion). Right: contacts lost and "
           "gained in the increment by direction; shaded: the directions in which the model, "
           "at the region's strain at the end of the increment, has no contact.")
    return fig, cap
