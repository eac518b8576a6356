"""The comparison report: one self-contained HTML file, model beside DEM.

:func:`write_report` turns a :class:`compare.Comparison` (from
:func:`compare.compare_runs`), the DEM run and the model run it was made from
into one HTML file: inline CSS, the figures (:mod:`compare.report._figures`)
as PNG data URIs, no JavaScript, no external file or network reference.
A table of contents (links to the sections) opens the page.  Sections:

1. summary: a paragraph generated from the path scores, and the material
   and stiffness differences of the two sides;
2. what was compared: the DEM configuration, the model parameters, the
   paired snapshots and strains of stages 1–3, the stages not scored and
   the provenance (version, git commit, command, host, packages, scenario hash);
   the model's inputs with their sources, N(ν0) of (2.16) against the
   DEM's coordination, and the small-strain moduli
   (:mod:`compare.report._inputs`);
3. the path comparison: every path measure, both sides on the same axes,
   and the path score table;
4. the kinematic test at the DEM's peak and in the band;
5. q/p, the polar plots at the three stages (contact density by mode, mean
   normal force), void ratio, band thickness, rotations, force chains at
   the three stages;
6. the Cosserat fields across the band, DEM beside model, with the
   measured Cosserat modulus beside the model's (2.14) value;
7. the stage score table.

Angles are in radians in the data and in degrees on the page.
"""

from __future__ import annotations

import base64
import dataclasses
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd

import continuum
import dem

from ..pairing import STRAIN_FACTOR, Comparison
from ..sources import CachedRun
from . import _fig_band, _fig_path, _fig_stages
from ._figures import FIGURE_FORMATS, save_figure
from ._data import (ANGLE_MEASURES, DASH, MEASURE_LABELS, STAGE_RULES, Data, esc, finite,
                    gather, num, pct,
                    reason, stage_list, verdict, why_not)
from ._attribution import attribution_text, fig_attribution
from ._inputs import SYMBOLS, inputs_html
from ._summary import summary

__all__ = ["write_report", "format_scores", "format_path_scores", "REPORT_FIGURES"]

#: the figures of the page, in order (one embedded PNG each; each also written as
#: figures/<name>.png and .svg beside the page)
REPORT_FIGURES = ("path", "attribution", "kinematics", "q_over_p", "contact_density", "normal_force",
                  "void_ratio", "band_thickness", "rotation", "force_chains", "band_profiles")


def format_scores(scores: pd.DataFrame) -> pd.DataFrame:
    """The score table as shown in the report: strings, angles in degrees.

    Rows of ``scores`` (:data:`compare.SCORE_COLUMNS`) in order; rows whose
    ``unit`` is "rad" have dem, model, error, tolerance and sigma converted
    to degrees (unit "deg", one decimal); other values with 4 significant
    digits (|x| < 1e-12 as 0), z with 2 decimals, the score with 3 decimals
    (or 2 significant digits below 0.001); NaN and None as "—"; ``passed``
    as "pass", "fail" or "—" (not scored); ``status`` as it is ("scored",
    "not scored" or why not; "not scored" for a row without a verdict that
    says "scored" or nothing, as older files do).  The same table is printed by ``mpdem run``/``report``/``show``.

    >>> t = pd.DataFrame([{"stage": 2, "measure": "theta_c", "unit": "rad", "dem": np.pi / 2,
    ...                    "model": np.nan, "error": np.nan, "tolerance": np.radians(5),
    ...                    "error_se": 0.0, "z": np.nan, "score": np.nan, "passed": None}])
    >>> format_scores(t).iloc[0].tolist()
    ['2', 'theta_c', 'deg', '90.0', '—', '—', '5.0', '0.0', '—', '—', '—', 'not scored']
    """
    rows = []
    for _, r in scores.iterrows():
        ang = str(r.get("unit", "")) == "rad"
        out = {"stage": str(int(r["stage"])), "measure": str(r["measure"]),
               "unit": "deg" if ang else str(r.get("unit", ""))}
        for c in ("dem", "model", "error", "tolerance", "error_se"):
            v = r.get(c)
            if ang and finite(v):
                out[c] = num(math.degrees(float(v)), ".1f")
            else:
                out[c] = num(v, ".4g")
        out["z"] = num(r.get("z"), ".2f")
        s = r.get("score")
        out["score"] = DASH if not finite(s) else (num(s, ".3f") if float(s) >= 1e-3
                                                     else num(s, ".1e"))
        p = r.get("passed")
        if p is None or (isinstance(p, float) and math.isnan(p)):
            out["passed"] = DASH
        else:
            out["passed"] = verdict(p)
        st = r.get("status")
        st = st if isinstance(st, str) else "scored"
        out["status"] = "not scored" if st == "scored" and out["passed"] == DASH else st
        rows.append(out)
    cols = ["stage", "measure", "unit", "dem", "model", "error", "tolerance", "error_se", "z",
            "score", "passed", "status"]
    return pd.DataFrame(rows, columns=cols)


def format_path_scores(scores: pd.DataFrame) -> pd.DataFrame:
    """The path score table (:data:`compare.PATH_SCORE_COLUMNS`) as shown in
    the report and printed by ``mpdem``: strings, the angles' errors and
    tolerances in degrees (unit "deg"), strains in %, NaN/None as "—".

    >>> t = pd.DataFrame([{"measure": "theta_c", "model": "test", "part": "pre-peak",
    ...                    "strain_from": 0.0, "strain_to": 0.0125, "n": 0,
    ...                    "rms_error": np.nan, "tolerance": np.radians(5), "rms_z": np.nan,
    ...                    "passed": None, "status": "not scored: no snapshot where both "
    ...                    "sides are defined"}])
    >>> format_path_scores(t).iloc[0].tolist()[:10]
    ['theta_c', 'test', 'pre-peak', '0.00–1.25 %', '0', 'deg', '—', '5.0', '—', '—']
    >>> format_path_scores(t).iloc[0]["status"]
    'not scored: no snapshot where both sides are defined'
    """
    rows = []
    for _, r in scores.iterrows():
        ang = r["measure"] in ANGLE_MEASURES
        conv, fmt = (math.degrees, ".1f") if ang else (float, ".3g")
        rows.append({"measure": r["measure"], "model": r["model"], "part": r["part"],
                     "strain": f"{num(100 * r['strain_from'], '.2f')}–"
                               f"{num(100 * r['strain_to'], '.2f')} %"
                     if finite(r["strain_from"]) else DASH, "n": str(int(r["n"])),
                     "unit": "deg" if ang else ("relative" if r["measure"] == "fn_mean" else "-"),
                     "rms_error": num(conv(r["rms_error"]), fmt) if finite(r["rms_error"])
                     else DASH, "tolerance": num(conv(r["tolerance"]), fmt),
                     "rms_z": num(r["rms_z"], ".2f"), "passed": verdict(r["passed"]),
                     "status": str(r.get("status", "scored"))})
    return pd.DataFrame(rows, columns=["measure", "model", "part", "strain", "n", "unit",
                                       "rms_error", "tolerance", "rms_z", "passed", "status"])


# ----------------------------------------------------------------------------
# the page
# ----------------------------------------------------------------------------

_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 1.5em auto;
       max-width: 1250px; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.6em; text-align: left; }
th { background: #eee; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.pass td { background: #dff3df; }
tr.fail td { background: #f8d7d7; }
tr.na td { color: #777; }
td.verdict { font-weight: bold; }
.cols { display: flex; gap: 2em; flex-wrap: wrap; }
.warn { background: #fff4d6; border: 1px solid #e0b84c; padding: 0.5em 0.8em; }
figure { margin: 1em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; max-width: 1100px; }
.small { font-size: 0.85em; color: #555; }
ol.toc { list-style: none; padding-left: 0; columns: 2; font-size: 0.9em; }
"""


def _contents(sections) -> str:
    """The table of contents: a link to each section, [(id, title)] in order."""
    items = "".join(f'<li><a href="#{esc(i)}">{esc(t)}</a></li>' for i, t in sections)
    return f'<nav id="contents"><h2>Contents</h2><ol class="toc">{items}</ol></nav>'


def _kv_table(rows) -> str:
    body = "".join(f"<tr><th>{esc(k)}</th><td>{esc(v)}</td></tr>" for k, v in rows)
    return f"<table>{body}</table>"


def _provenance_html(prov: dict | None) -> str:
    """The provenance table (the keys of
    :func:`compare.workbench._provenance.provenance`), or why there is none."""
    if not prov:
        return ('<h3>Provenance</h3><p id="provenance">None recorded (the report was written '
                "outside mpdem run and mpdem report).</p>")
    commit = prov.get("git_commit")
    if commit is None:
        commit = "— (not run from a git checkout)"
    elif prov.get("git_dirty"):
        commit += " (with uncommitted changes)"
    packages = ", ".join(f"{k} {v or '—'}" for k, v in (prov.get("packages") or {}).items())
    rows = [("micropolar-dem", prov.get("version")), ("git commit", commit),
            ("command", prov.get("command")), ("started (UTC)", prov.get("started_utc")),
            ("host", prov.get("host")), ("Python", prov.get("python")), ("packages", packages),
            ("scenario SHA-256", prov.get("scenario_sha256") or "—")]
    return f'<h3>Provenance</h3><div id="provenance">{_kv_table(rows)}</div>'


def _header(data: Data, prov: dict | None = None) -> str:
    run, cfg, model = data.run, data.run.config, data.model
    h = run.history
    rolling = (f"{cfg.rolling} (η = {cfg.rolling_eta:g})" if cfg.rolling != "none" else "none")
    dem_rows = [
        ("run directory", str(getattr(run, "path", ""))),
        ("status", str((getattr(run, "status", {}) or {}).get("state", "unknown"))),
        ("N (disks)", cfg.n_particles),
        ("friction μ", f"{cfg.mu:g}"),
        ("rolling resistance", rolling),
        ("platen friction μ", f"{cfg.platen_friction:g}"),
        ("lateral boundary", cfg.lateral_boundary),
        ("inertial number I", f"{cfg.inertial_number:g}"),
        ("mean radius R", f"{cfg.radius:g} m"),
        ("confining pressure p", f"{cfg.confining_pressure:g} N/m"),
        ("axial strain reached", pct(-h["eps22"].min() if len(h) else np.nan)),
        ("snapshots", f"{run.n_snapshots} (every {pct(cfg.output_every)} of axial strain)"),
        ("ν of the specimen at the start (history: 1 − Σπr²/specimen area)",
         num(h["void_fraction"].iloc[0] if len(h) else np.nan, ".3f")),
    ]
    labels = {"R": ("R", "m"), "nu0": ("ν0", ""), "chi": ("χ", ""), "chi_star": ("χ*", ""),
              "phi": ("φ", ""), "f_initial": ("f_initial", "N"), "kn": ("kn", "N/m"),
              "kt": ("kt", "N/m"), "mu": ("μ", ""), "k_gs": ("k_GS", "N·m"),
              "k_ms": ("k_MS", "N·m")}
    model_rows = []
    for key, v in dataclasses.asdict(model.params).items():
        if key == "m_angle" and finite(v):
            model_rows.append(("m (direction of max. contact probability)",
                               f"{math.degrees(float(v)):.1f}° from x1"))
            continue
        name, unit = labels.get(key, (SYMBOLS.get(key, key), ""))
        model_rows.append((name, f"{v:g} {unit}".strip() if finite(v) else str(v)))
    st = model.settings or {}
    b = model.bifurcation or {}
    for key, lab in (("band_angle_deg", "band angle followed (setting)"),
                     ("max_band_shear", "max band shear (setting)"),
                     ("nu_form", "void-ratio form"), ("reading", "band thickness reading")):
        if key in st:
            v = st[key]
            model_rows.append((lab, "critical" if v is None else
                               f"{float(v):.1f}° from x1" if key == "band_angle_deg" else str(v)))
    if b.get("found", True) and finite(b.get("eps22")):
        model_rows.append(("first bifurcation", f"−ε22 = {pct(-float(b['eps22']))}, band at "
                           f"{float(b.get('theta_deg', np.nan)):.1f}° (conjugate "
                           f"{float(b.get('conjugate_theta_deg', np.nan)):.1f}°) from x1"))
    if finite(b.get("onset_eps22")):
        model_rows.append(("band followed", f"{float(b.get('band_angle_deg', np.nan)):.1f}° from "
                           f"−ε22 = {pct(-float(b['onset_eps22']))}"))
    if "band_stop_reason" in b:
        model_rows.append(("band stage stopped", f"at band shear Γ = "
                           f"{num(b.get('band_shear_final'), '.3f')}: {b['band_stop_reason']}"))

    pairing = data.comparison.pairing
    path = {int(k): float(g) for k, g in pairing.band_shear}
    tgt = pairing.model_band_shear
    rows = []
    for s in (1, 2, 3):
        k = data.snaps[s]
        ms = data.model_state(s)
        if ms is None:
            mtxt = "—"
        elif s < 3:
            mtxt = f"−ε22 = {pct(-float(ms['eps22']))}"
        else:
            mtxt = (f"band centre, Γ = {num(b.get('band_shear_final'), '.3f')} "
                    f"(tensor shear γ = {num(tgt, '.3f')})")
        if k is None:
            dtxt, etxt = "not reached", "—"
        else:
            dtxt, etxt = str(k), pct(data.eps(k))
            if s == 3 and k in path:
                etxt += f"; band shear since the onset γ̄ = {path[k]:.3f}"
        cls = ' class="na"' if k is None else ""
        rows.append(f"<tr{cls}><td>{s}</td><td>{esc(STAGE_RULES[s])}</td><td>{esc(dtxt)}</td>"
                    f"<td>{esc(etxt)}</td><td>{esc(mtxt)}</td></tr>")
    pair_tab = ("<table><tr><th>stage</th><th>pairing</th><th>DEM snapshot</th>"
                "<th>DEM −ε22</th><th>model state</th></tr>" + "".join(rows) + "</table>")
    if data.unreached:
        why = "; ".join(f"stage {s}: " + reason(data, s).replace("\n", " ")
                        for s in data.unreached)
        unreached = (f'<p class="warn" id="unreached">The DEM did not reach '
                     f"{esc(stage_list(data.unreached))}: {esc(why)}. Those stages have no DEM "
                     "measures and no scores; their DEM panels say so.</p>")
    else:
        unreached = '<p id="unreached">The DEM reached all three stages.</p>'
    unreached += (f'<p class="small" id="strain-rule">A stage is scored only where the DEM\'s '
                  f"and the model's axial strains at it lie within a factor {STRAIN_FACTOR:g} of "
                  "each other (both zero at stage 1). The fabric, the forces and the sliding "
                  "evolve with strain, so between states a decade of strain apart a difference "
                  "of measures says more about the strain than about the model; such a stage is "
                  "shown, not scored.</p>")
    sc = data.comparison.scores
    if "status" in sc:
        far = sc[sc["status"].astype(str).str.startswith("not comparable")].drop_duplicates("stage")
        for _, r in far.iterrows():  # a stage each at most
            unreached += (f'<p class="warn">Stage {int(r["stage"])} is not scored, '
                          f'{esc(why_not(data, int(r["stage"]), r["status"]))}; its values are '
                          "shown.</p>")
    return (f'<h2 id="compared">2. What was compared</h2><div class="cols"><div><h3>DEM</h3>'
            f"{_kv_table(dem_rows)}</div><div><h3>model</h3>{_kv_table(model_rows)}</div></div>"
            f"<h3>Stages</h3>{pair_tab}{unreached}{_provenance_html(prov)}")


def _score_html(scores: pd.DataFrame) -> str:
    f = format_scores(scores)
    head = "".join(f"<th>{esc(c)}</th>" for c in f.columns)
    body = []
    for _, r in f.iterrows():
        cls = {"pass": "pass", "fail": "fail"}.get(r["passed"], "na")
        cells = []
        for c in f.columns:
            kind = ' class="verdict"' if c == "passed" else (
                ' class="num"' if c not in ("measure", "unit") else "")
            cells.append(f"<td{kind}>{esc(r[c])}</td>")
        body.append(f'<tr class="{cls}">' + "".join(cells) + "</tr>")
    legend = ("error: |A_DEM − A_model| of the phasors A = a e^{2iθ} for fabric and force "
              "amplitudes, ½|arg(A_DEM Ā_model)| for their angles, |DEM − model| for scalars; "
              "z = error/√(τ² + σ²) with the tolerance τ and the DEM's standard error σ; "
              "score = exp(−z²/2); pass when z ≤ 1. Angles (θ_c, θ_n, θ_t) are stored in rad "
              "and shown here in degrees; — = not available or not scored (an amplitude below "
              "three DEM noise floors, or a model estimator that is undefined); the angle of a zero "
              "amplitude (an isotropic state) is arbitrary.")
    return (f'<table id="scores"><tr>{head}</tr>{"".join(body)}</table>'
            f'<p class="small" id="score-legend">{esc(legend)}</p>')


def _path_score_html(scores: pd.DataFrame) -> str:
    if not len(scores):
        return "<p>No path scores.</p>"
    f = format_path_scores(scores)
    head = "".join(f"<th>{esc(c)}</th>" for c in f.columns)
    body = "".join(
        f'<tr class="{ {"pass": "pass", "fail": "fail"}.get(r["passed"], "na") }">'
        + "".join(f"<td>{esc(v)}</td>" for v in r) + "</tr>" for _, r in f.iterrows())
    legend = ("Per measure and model curve, over the DEM snapshots before and after the DEM's "
              "peak of q/p: z = |DEM − model|/√(τ² + σ²) at each snapshot (σ the DEM's standard "
              "error; angles axially wrapped and skipped where an amplitude is below three DEM "
              "noise floors; fn_mean relative to the DEM's), RMS over the snapshots where both "
              "are defined (n); pass when RMS z ≤ 1. Strains: the boundary −ε22 range of the "
              "scored snapshots (of the part when none is scored). "
              "fn_mean is scored only when the model's f_initial was calibrated on the DEM "
              "([compare] calibrate): otherwise the two force scales are set independently and "
              "their ratio is a choice of the scenario, not a result.")
    return (f'<table id="path-scores"><tr>{head}</tr>{body}</table>'
            f'<p class="small">{esc(legend)}</p>')


def _reference_html(ref) -> str:
    """The model with closures against the paper's model: the ratio of their
    RMS errors against the DEM per measure and part (the DEM's kinematics)."""
    if ref is None:
        return ""
    r = ref.ratios[ref.ratios["model"] == "kinematic"]
    rows = "".join(
        f"<tr><td>{esc(MEASURE_LABELS.get(x['measure'], x['measure']))}</td><td>{esc(x['part'])}</td>"
        f'<td class="num">{esc(num(x["rms_error"], ".3g"))}</td>'
        f'<td class="num">{esc(num(x["rms_error_reference"], ".3g"))}</td>'
        f'<td class="num">{esc(num(x["error_ratio"], ".2f"))}</td></tr>' for _, x in r.iterrows())
    text = (f"The model with its closures ({', '.join(ref.closures)}) beside the paper's model "
            "with the same inputs and every closure off, both driven by the DEM's kinematics: "
            "the RMS error of each against the DEM over the same snapshots, and their ratio "
            "(below 1: the closures bring the model nearer the DEM). Angles in rad; fn_mean "
            "relative. Every value: compare/reference_ratios.csv.")
    return ('<h3 id="reference">The paper\'s model beside the model with closures</h3>'
            '<table id="reference-ratios"><tr><th>measure</th><th>part</th>'
            "<th>RMS error, with closures</th><th>RMS error, paper's model</th>"
            f"<th>ratio</th></tr>{rows}</table><p class=\"small\">{esc(text)}</p>")


def write_report(path: str | os.PathLike, comparison: Comparison, dem_run: dem.Run | CachedRun,
                 model: continuum.BiaxialResult, *, dpi: int = 90,
                 inputs: pd.DataFrame | None = None, moduli: dict | None = None,
                 provenance: dict | None = None,
                 figure_files: tuple = FIGURE_FORMATS) -> Path:
    """Write the comparison report, one self-contained HTML file; return its path.

    ``comparison``: a :class:`compare.Comparison` of ``dem_run`` (a
    :class:`dem.Run`, or the :class:`compare.CachedRun` the comparison
    read, so that no snapshot is read twice) against ``model`` (a
    :class:`continuum.BiaxialResult`).  The page draws and states what the
    comparison holds and computes nothing new; the run is read only for
    pictures of particles (force chains, the rotation map).  ``dpi`` of the
    embedded PNGs;
    ``inputs`` the model's inputs with their sources (a run's
    ``compare/model_inputs.csv``) and ``moduli`` the content of its
    ``compare/moduli.json``, both optional (:mod:`compare.report._inputs`);
    ``provenance`` the run's (:func:`compare.workbench._provenance.provenance`),
    shown in the header.

    The page holds the summary (:func:`summary`), the header (what was
    compared, the stage pairing, the stages not scored), the figures
    :data:`REPORT_FIGURES` (PNG data URIs), the path score table
    (:func:`format_path_scores`) and the stage score table
    (:func:`format_scores`).  Inline CSS, no JavaScript, no external
    reference; all text is HTML-escaped.  Written to a temporary file in the
    same directory, then renamed.  Each figure is also written as its own
    ``figures/<name>.png`` (the embedded PNG) and ``figures/<name>.svg``
    beside the page, or only the formats of ``figure_files`` (a subset of
    ("png", "svg"); the scenario's ``[compare] figure_files``;
    :func:`compare.report._figures.save_figure`).  A figure not computed,
    or a format not asked for, removes its file of an earlier report.
    """
    data = gather(comparison, dem_run, model)
    has_path = len(comparison.path) > 0
    makers = {"path": ("3. The path comparison", lambda: _fig_path.fig_path(data)),
              "attribution": ("3b. Why the model differs: the attribution ladder",
                              lambda: fig_attribution(comparison.attribution.table)),
              "kinematics": ("4. The kinematic test",
                             lambda: _fig_path.fig_kinematics(data)),
              "q_over_p": ("5. Stress ratio", lambda: _fig_stages.fig_q_over_p(data)),
              "contact_density": ("6a. Contact density by mode at the three stages",
                                  lambda: _fig_stages.fig_contact_density(data)),
              "normal_force": ("6b. Mean normal contact force at the three stages",
                               lambda: _fig_stages.fig_normal_force(data)),
              "void_ratio": ("7. Void ratio", lambda: _fig_stages.fig_void_ratio(data)),
              "band_thickness": ("8. Band thickness", lambda: _fig_band.fig_band_thickness(data)),
              "rotation": ("9. Rotations", lambda: _fig_band.fig_rotation(data)),
              "force_chains": ("10. DEM force chains at the three stages",
                               lambda: _fig_stages.fig_force_chains(data)),
              "band_profiles": ("11. Cosserat fields across the band",
                                lambda: _fig_band.fig_band_profiles(data))}
    out = Path(path)
    fig_dir = out.parent / "figures"
    parts = []
    for name in REPORT_FIGURES:
        title, make = makers[name]
        why = None
        if name == "attribution" and has_path and not len(comparison.attribution.table):
            why = "the comparison was saved without the attribution ladder"
        if name in ("path", "attribution", "kinematics") and not has_path:
            why = "no path comparison"
        if why is not None:
            parts.append(f'<h2 id="{name}">{esc(title)}</h2><p>Not computed ({why}).</p>')
            for fmt in FIGURE_FORMATS:  # no stale picture of an earlier report
                (fig_dir / f"{name}.{fmt}").unlink(missing_ok=True)
            continue
        fig, cap = make()
        for fmt in set(FIGURE_FORMATS) - set(figure_files):
            (fig_dir / f"{name}.{fmt}").unlink(missing_ok=True)
        uri = base64.b64encode(save_figure(fig, fig_dir, name, dpi, figure_files)
                               ).decode("ascii")
        parts.append(f'<h2 id="{name}">{esc(title)}</h2><figure><img alt="{esc(title)}" '
                     f'src="data:image/png;base64,{uri}"><figcaption>{esc(cap)}</figcaption>'
                     "</figure>")
        if name == "path":
            parts.append(_path_score_html(comparison.path_scores))
            parts.append(_reference_html(comparison.reference))
        if name == "attribution":
            parts.append('<div id="attribution-text">' + "".join(
                f"<p>{esc(t)}</p>" for t in attribution_text(comparison.attribution.table,
                                                             alone=comparison.attribution.alone))
                + "</div>")
    cfg = dem_run.config
    title = (f"Micropolar model vs DEM: biaxial test (DEM N = {cfg.n_particles}, "
             f"model band at {num((model.bifurcation or {}).get('band_angle_deg'), '.1f')}°)")
    conventions = ("SI units; 2D forces in N per unit thickness. Sign of the paper: tension "
                   "positive, ε22 < 0 in compression (shown as −ε22 > 0), a compressive "
                   "contact has f_n < 0 (shown as |f_n|). x1 lateral, x2 axial; angles "
                   "counter-clockwise from x1. q/p = (σ11 − σ22)/(−σ11 − σ22) on both sides. "
                   "ν = void area / total area (the paper calls it the void ratio; it is a "
                   "porosity).")
    summ = "".join(f"<p>{esc(t)}</p>" for t in summary(comparison, dem_run, model))
    sections = ([("summary", "1. Summary"), ("compared", "2. What was compared")]
                + [(name, makers[name][0]) for name in REPORT_FIGURES]
                + [("score-table", "12. Stage scores")])
    page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{esc(title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{esc(title)}</h1><p class=\"small\">{esc(conventions)}</p>"
            f"{_contents(sections)}"
            f'<h2 id="summary">1. Summary</h2><div id="summary-text">{summ}</div>'
            f"{_header(data, provenance)}{inputs_html(data, inputs, moduli)}{''.join(parts)}"
            f'<h2 id="score-table">12. Stage scores</h2>{_score_html(comparison.scores)}'
            "</body></html>\n")
    dem.atomic_write_text(out, page)
    return out
