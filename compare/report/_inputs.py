"""The report's section on the model's inputs: every input with its source,
the coordination check of (2.16) and the small-strain moduli.

* The inputs table (``compare/model_inputs.csv`` of a run,
  :func:`compare.workbench._scenario.model_inputs`): each ModelParams field
  with the value the model ran with, its source (paper, scenario,
  default, calibrated: with the measured value's standard error and what was
  measured), where the scenario writes it and the DEM's value of the same
  material quantity; a sentence names what the two sides share and where
  they differ.
* The coordination check: the model's N(ν0) of its coordination law ((2.16), or the
  jamming law of ``ModelParams.coordination``) beside the DEM's Z
  and Z_mech at its first snapshot (the interior region of the path
  comparison; without one, the whole specimen of the DEM's history).
* The moduli (``compare/moduli.json``: the strain probe, :mod:`dem._probe`,
  against the model's tangent at the probe's state,
  :mod:`compare.pairing._moduli`): K, G of both sides and their ratios.

Angles are shown in degrees, everything else SI (2D: N/m for moduli).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ._data import DASH, Data, esc, finite, num

__all__ = ["inputs_html", "material_differences", "SYMBOLS"]

#: the page's symbol of each model input
SYMBOLS = {"R": "R", "nu0": "ν0", "chi": "χ", "chi_star": "χ*", "phi": "φ",
           "f_initial": "f_initial", "kn": "kn", "kt": "kt", "mu": "μ", "k_gs": "k_GS",
           "k_ms": "k_MS", "m_angle": "m", "alpha_n": "α_n", "alpha_t": "α_t"}
_ANGLES = ("phi", "m_angle")


def _shown(name: str, x) -> str:
    """A value of input ``name`` as on the page (angles in degrees)."""
    if not finite(x):
        return DASH
    return f"{math.degrees(float(x)):.2f}°" if name in _ANGLES else num(x, ".4g")


def material_differences(inputs: pd.DataFrame, dem_config) -> tuple[list[str], list[str]]:
    """(shared, different): the material quantities written once in
    ``[material]``, and texts "μ: model 0.1, DEM 0.5" for those the two
    sides hold with different values or that one side does not use."""
    shared, diff = [], []
    for r in inputs.to_dict("records"):
        if str(r["entry"]).startswith("[material]"):
            shared.append(f"{SYMBOLS.get(r['parameter'], r['parameter'])} = "
                          f"{_shown(r['parameter'], r['value'])} {r['unit']}".strip())
        elif r["parameter"] in ("R", "mu", "kn", "kt", "k_ms", "k_gs"):
            sym, unit = SYMBOLS[r["parameter"]], f" {r['unit']}" if r["unit"] else ""
            if finite(r["dem_value"]):
                if not math.isclose(float(r["value"]), float(r["dem_value"]), rel_tol=1e-12):
                    diff.append(f"{sym}: model {num(r['value'])}{unit}, DEM "
                                f"{num(r['dem_value'])}{unit}")
            else:
                why = ("rigid contacts" if r["parameter"] in ("kn", "kt")
                       else f"rolling = {dem_config.rolling!r}")
                diff.append(f"{sym}: model {num(r['value'])}{unit}, DEM not used ({why})")
    return shared, diff


def _inputs_table(inputs: pd.DataFrame) -> str:
    head = ("<tr><th>input</th><th>value used</th><th>unit</th><th>source</th>"
            "<th>scenario entry</th><th>scenario value</th><th>standard error</th>"
            "<th>measured on the DEM</th><th>DEM's value</th></tr>")
    body = []
    for r in inputs.to_dict("records"):
        name = r["parameter"]
        unit = "deg" if name in _ANGLES else r["unit"]
        cal = r["source"] == "calibrated"
        body.append(
            f"<tr><td>{esc(SYMBOLS.get(name, name))}</td>"
            f'<td class="num">{esc(_shown(name, r["value"]))}</td><td>{esc(unit)}</td>'
            f"<td>{esc(r['source'])}</td><td>{esc(r['entry'])}</td>"
            f'<td class="num">{esc(_shown(name, r["scenario_value"]))}</td>'
            f'<td class="num">{esc(_shown(name, r["value_se"]) if cal else DASH)}</td>'
            f"<td>{esc(r['measure'] if cal and isinstance(r['measure'], str) else DASH)}</td>"
            f'<td class="num">{esc(_shown(name, r["dem_value"]))}</td></tr>')
    return f'<table id="inputs-table">{head}{"".join(body)}</table>'


def _coordination(data: Data) -> str:
    """The comparison's coordination check (:func:`compare.coordination_check`) as a table."""
    c = data.comparison.coordination
    if not c:
        return ""
    paper = c["law"] == "paper"
    name = "N(ν) of (2.16)" if paper else "N(ν) of the jamming law Z_c + z0 (φ − φ_c)^β"
    who = ("of (2.16) (Hinrichsen et al.)" if paper else
           f"of the jamming law (Z_c = {c['z_c']:g}, z0 = {c['z0']:g}, φ_c = {c['phi_c']:g}, "
           f"β = {c['beta']:g}; φ = 1 − ν)")
    d, n_model = c["dem"], c["N_model"]
    rows = [("ν true (void area outside the union of the disks / total area)",
             num(c["nu0"], ".4f"), num(d["nu_true"], ".4f")),
            ("ν nominal (1 − Σπr²/ΣA_cell, overlaps counted twice)", DASH, num(d["nu"], ".4f")),
            (f"{name}, true ν", num(n_model, ".3f"), num(c["N_at_nu_true"], ".3f")),
            (f"{name}, nominal ν", DASH, num(c["N_at_nu"], ".3f")),
            ("Z (contacts per particle)", DASH, num(d["Z"], ".3f")),
            ("Z_mech (rattlers removed)", DASH, num(d["Z_mech"], ".3f"))]
    body = "".join(f'<tr><th>{esc(a)}</th><td class="num">{esc(b)}</td>'
                   f'<td class="num">{esc(x)}</td></tr>' for a, b, x in rows)
    ratio = (f"N(ν0)/Z = {n_model / float(d['Z']):.3f}, N(ν0)/Z_mech = "
             f"{n_model / float(d['Z_mech']):.3f}" if finite(d["Z"]) and finite(d["Z_mech"])
             and finite(n_model) and float(d["Z"]) > 0 and float(d["Z_mech"]) > 0
             else "no ratio (a value is missing)")
    text = (f"The model's contacts per particle N(ν0) {who} at its ν0 "
            f"beside the DEM's coordination numbers at its first biaxial snapshot, over "
            f"{c['where']}: {ratio}. A ratio of 1 is what the law claims for this assembly. "
            "Both laws read the true void fraction, which the calibration gives the model as "
            "ν0; the nominal one counts every overlap twice.")
    law_name = "(2.16)" if paper else "the jamming law"
    return (f'<h3 id="coordination">N(ν0) of {esc(law_name)} against the DEM\'s coordination</h3>'
            f'<table id="coordination-table"><tr><th></th><th>model</th><th>DEM</th></tr>'
            f'{body}</table><p class="small">{esc(text)}</p>')


def _moduli(moduli: dict, kn: float) -> str:
    c, p = moduli.get("comparison", {}), moduli.get("probe", {})

    def pm(x, e, fmt=".4g"):
        return f"{num(x, fmt)} ± {num(e, '.2g')}" if finite(e) else num(x, fmt)

    rows = [("K (N/m)", pm(c.get("K_dem"), c.get("K_dem_se")), num(c.get("K_model")),
             pm(c.get("K_ratio"), c.get("K_ratio_se"), ".3f"), num(p.get("K_affine"))),
            ("G (N/m)", pm(c.get("G_dem"), c.get("G_dem_se")), num(c.get("G_model")),
             pm(c.get("G_ratio"), c.get("G_ratio_se"), ".3f"), num(p.get("G_affine")))]
    body = "".join(f"<tr><th>{esc(a)}</th>" + "".join(f'<td class="num">{esc(x)}</td>'
                                                       for x in xs) + "</tr>"
                   for a, *xs in rows)
    pres = p.get("pressure")
    kn_over_p = kn / float(pres) if finite(pres) and float(pres) > 0 else np.nan
    state = (f"The probe's state (its measuring window): ν = {num(c.get('nu'), '.4f')}, "
             f"Z = {num(c.get('Z'), '.3f')}, Z_mech = {num(c.get('Z_mech'), '.3f')}, "
             f"N(ν) of (2.16) = {num(c.get('N_model'), '.3f')}, mean f_n = "
             f"{num(c.get('f_initial'), '.4g')} N, pressure p = {num(p.get('pressure'), '.4g')} "
             f"N/m (kn/p = {num(kn_over_p, '.3g')}), largest sliding fraction "
             f"{num(p.get('sliding_max'), '.2g')}.")
    text = ("DEM: dem.strain_probe on the run's packing (four increments ±1e-4, volumetric and "
            "deviatoric, stress and strain measured in an interior window), K, G with the "
            "time-fluctuation error; model: continuum.tangent at the isotropic state with the "
            "probe's ν and mean f_n (χ = χ* = 0), the uniform-strain (affine) prediction "
            "K = (1 − ν) N(ν) kn/(2π), G = (1 − ν) N(ν)(kn + kt)/(4π); affine: the uniform-"
            "strain moduli of the probe's own contact network (Z measured, not N(ν)). The "
            "literature (Kruyt & Rothenburg; Agnolin & Kruyt 2008) expects ratios below 1, "
            "G's lower than K's. " + state)
    return ('<h3 id="moduli">Small-strain moduli</h3><table id="moduli-table"><tr><th></th>'
            "<th>DEM</th><th>model</th><th>DEM / model</th><th>affine, DEM network</th></tr>"
            f'{body}</table><p class="small">{esc(text)}</p>')


def inputs_html(data: Data, inputs: pd.DataFrame | None, moduli: dict | None) -> str:
    """The section's HTML: the materials of the two sides, the inputs table
    (when ``inputs`` is given), the coordination check, the moduli (when
    ``moduli`` is given)."""
    parts = ['<h3 id="inputs">Model inputs and their sources</h3>']
    if inputs is None or not len(inputs):
        parts.append("<p>No record of the inputs' sources (the run has no "
                     "compare/model_inputs.csv); the model's parameters are listed above.</p>")
    else:
        shared, diff = material_differences(inputs, data.run.config)
        law = data.run.config.contact_law
        same = ("The two sides share, from [material]: " + (", ".join(shared) or "nothing")
                + f". DEM contact law: {law}.")
        if diff:
            parts.append(f'<p class="warn" id="sides-differ">{esc(same)} The sides differ in: '
                         f"{esc('; '.join(diff))}.</p>")
        else:
            parts.append(f'<p id="sides-differ">{esc(same)} They use the same values for '
                         "every material quantity.</p>")
        parts.append(_inputs_table(inputs))
        parts.append('<p class="small">source: paper = the value the paper states (section 4); '
                     "scenario = chosen by the scenario file; default = not written in it "
                     "(α_n = α_t = 1: the paper's affine contact kinematics); "
                     "calibrated = measured on the "
                     "DEM's first biaxial snapshot (interior, [compare] calibrate) before the "
                     "model ran, with its standard error; the scenario value is then the one "
                     "it replaced.</p>")
    parts.append(_coordination(data))
    if moduli is not None:
        parts.append(_moduli(moduli, float(data.run.config.kn)))
    return "".join(parts)
