"""The report of a seed ensemble (``mpdem ensemble``): one self-contained
HTML page (:func:`write_ensemble_report`) with the path figure of the
ensemble (:func:`fig_ensemble_path`: the DEM's mean over the seeds and its
95 % confidence band against the model's mean curves), the ensemble's path
scores with the seeds' agreement, and the band of every seed with the mean
and its 95 % half-width.  A score gets the verdict word "robust" only where
every seed scored agrees (all pass or all fail, said which); "depends on
the sample" otherwise (:func:`compare.seed_verdict`)."""

from __future__ import annotations

import base64
import os
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import dem

from ..pairing._ensemble_tables import VERDICTS
from ._data import DASH, DEM_COLOUR, MODEL_COLOUR, esc, finite, num
from ._fig_path import _AMPLITUDE_OF, PATH_PANELS
from ._figures import _figure, png
from ._page import _CSS, _provenance_html, format_path_scores

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["fig_ensemble_path", "format_ensemble_scores", "write_ensemble_report"]

_VERDICT_CLASS = {VERDICTS[0]: "pass", VERDICTS[1]: "fail"}
_VERDICT_CELL = ' class="verdict"'


def fig_ensemble_path(path: pd.DataFrame, n_seeds: int, model_note: str) -> tuple[Figure, str]:
    """Every path measure of the ensemble path table ``path``
    (:func:`compare.ensemble_path`) against the mean boundary axial strain
    −ε22 (%): the DEM's mean over the seeds (solid) with its 95 % confidence
    band (mean ± ``m_dem_ci95``), the mean model curves (dashed: at the DEM's
    kinematics; dotted: the model's own test).  Angles in degrees in
    [0°, 180°), the model's not drawn where its amplitude is 0.  Returns
    (figure, caption)."""
    fig = _figure(13, 10.5)
    axes = fig.subplots(3, 4).ravel()
    x = 100 * path["axial_strain"].to_numpy(dtype=float)
    for ax, (m, label, scale) in zip(axes, PATH_PANELS):
        angle = m.startswith("theta")
        mean = path[f"{m}_dem_mean"].to_numpy(dtype=float) * scale
        ci = path[f"{m}_dem_ci95"].to_numpy(dtype=float) * scale
        if angle:  # the compression axis (90°) does not wrap; the band moves with the mean
            mean = np.mod(mean, 180.0)
        ax.fill_between(x, mean - ci, mean + ci, color=DEM_COLOUR, alpha=0.15, lw=0)
        ax.plot(x, mean, "-", color=DEM_COLOUR, lw=1.3)
        for curve, style, colour, lw in (("kinematic", "--", MODEL_COLOUR, 1.3),
                                         ("test", ":", "#2471a3", 1.6)):
            v = path[f"{m}_model_{curve}"].to_numpy(dtype=float) * scale
            if angle:  # no direction without an amplitude (isotropic model)
                amp = path[f"{_AMPLITUDE_OF[m]}_model_{curve}"].to_numpy(dtype=float)
                v = np.where(amp > 1e-6, np.mod(v, 180.0), np.nan)
            ax.plot(x, v, style, color=colour, lw=lw)
        ax.set_ylabel(label, fontsize=8)
        ax.set_xlabel("axial strain −ε22, boundary (%)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes[len(PATH_PANELS):-1]:
        ax.set_axis_off()
    leg = axes[-1]
    leg.set_axis_off()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    handles = [Line2D([], [], color=DEM_COLOUR, lw=1.3),
               Patch(color=DEM_COLOUR, alpha=0.15, lw=0),
               Line2D([], [], color=MODEL_COLOUR, ls="--", lw=1.3),
               Line2D([], [], color="#2471a3", ls=":", lw=1.6)]
    labels = [f"DEM, mean over {n_seeds} seeds", "95 % confidence interval of the mean",
              "model, DEM's kinematics (mean over seeds)", "model, same test (mean over seeds)"]
    leg.legend(handles, labels, loc="center", fontsize=8, frameon=False)
    fig.tight_layout()
    cap = (f"The path comparison of the ensemble: at every snapshot index, the DEM's mean over "
           f"the {n_seeds} seeds (interior region) with the 95 % confidence interval of the mean, "
           "t_{0.975, n−1} s/√n (grey band), against the model's curves averaged over the "
           f"seeds ({model_note}). Angles in degrees from x1, averaged as axes.")
    return fig, cap


def format_ensemble_scores(scores: pd.DataFrame) -> pd.DataFrame:
    """The ensemble score table (:data:`compare.ENSEMBLE_SCORE_COLUMNS`) as
    shown and printed: the columns of :func:`compare.report.format_path_scores`
    for the ensemble mean, then ``seeds passed`` ("2/3") and ``verdict``.

    >>> t = pd.DataFrame([{"measure": "Z", "model": "test", "part": "pre-peak",
    ...                    "strain_from": 0.0, "strain_to": 0.01, "n": 5, "rms_error": 0.1,
    ...                    "tolerance": 0.25, "rms_z": 0.4, "passed": True, "seeds_scored": 3,
    ...                    "seeds_passed": 2, "pass_fraction": 2 / 3,
    ...                    "verdict": "depends on the sample"}])
    >>> format_ensemble_scores(t).loc[0, ["passed", "seeds passed", "verdict"]].tolist()
    ['pass', '2/3', 'depends on the sample']
    """
    f = format_path_scores(scores)
    f["seeds passed"] = [f"{int(p)}/{int(s)}" if s else DASH
                         for p, s in zip(scores["seeds_passed"], scores["seeds_scored"])]
    f["verdict"] = scores["verdict"].to_list()
    return f


def _scores_html(scores: pd.DataFrame) -> str:
    f = format_ensemble_scores(scores)
    head = "".join(f"<th>{esc(c)}</th>" for c in f.columns)
    body = "".join(
        f'<tr class="{_VERDICT_CLASS.get(r["verdict"], "na")}">'
        + "".join(f"<td{_VERDICT_CELL if c == 'verdict' else ''}>{esc(v)}</td>"
                  for c, v in r.items()) + "</tr>" for _, r in f.iterrows())
    legend = ("The ensemble mean scored as one run's path (z = |mean − model|/√(τ² + σ²) per "
              "snapshot, RMS over the snapshots before and after the peak of the mean q/p), σ "
              "the standard error of the mean: the seeds' s/√n, never below the runs' own "
              "sampling error of the mean √(Σ se²)/n. Seeds passed: of the seeds whose own "
              "score has a verdict, those that pass. Verdict: robust where every seed scored "
              "agrees (said whether all pass or all fail), depends on the sample otherwise.")
    return (f'<table id="ensemble-scores"><tr>{head}</tr>{body}</table>'
            f'<p class="small">{esc(legend)}</p>')


_BAND_HEAD = (("seed", "seed"), ("onset_strain", "onset −ε22 (%)"), ("beta_deg", "β (deg)"),
              ("angle_to_x1_deg", "inclination (deg)"), ("thickness_d", "thickness (d)"),
              ("thickness_erf_d", "thickness, erf fit (d)"), ("peak_q_over_p", "peak q/p"),
              ("peak_axial_strain", "peak −ε22 (%)"))
_PERCENT = ("onset_strain", "peak_axial_strain")


def _band_html(band: pd.DataFrame) -> str:
    head = "".join(f"<th>{esc(t)}</th>" for _, t in _BAND_HEAD)
    rows = []
    for _, r in band.iterrows():
        count = r["seed"] == "n"
        cells = [f"<td>{esc(r['seed'])}</td>"]
        for col, _ in _BAND_HEAD[1:]:
            v = r[col]
            text = (str(int(v)) if count and finite(v) else
                    num(100 * v if col in _PERCENT else v, ".3g"))
            cells.append(f'<td class="num">{esc(text)}</td>')
        rows.append("<tr>" + "".join(cells) + "</tr>")
    legend = ("Per seed: the onset of localisation (start of the first window of a persistent "
              "band), the band of the strain accumulated after the peak of q/p (direction β "
              "from x1, inclination min(β, 180° − β), thickness by the Gaussian fit of the "
              "strain profile and by the erf fit of the displacement, in mean diameters d) and "
              "the peak of q/p. mean and ci95 (the 95 % half-width, t_{0.975, n−1} s/√n) over "
              "the n seeds with a value; β has no mean, seeds form either conjugate band.")
    return (f'<table id="ensemble-band"><tr>{head}</tr>{"".join(rows)}</table>'
            f'<p class="small">{esc(legend)}</p>')


def _verdict_summary(scores: pd.DataFrame) -> str:
    counts = scores["verdict"].value_counts()
    parts = [f"{counts.get(v, 0)} {v}" for v in VERDICTS]
    return "Of the " + str(len(scores)) + " path scores: " + "; ".join(parts) + "."


def write_ensemble_report(path: str | os.PathLike, *, name: str, seeds: Iterable[int], failed: dict,
                          model_note: str,
                          ens_path: pd.DataFrame, scores: pd.DataFrame, band: pd.DataFrame,
                          figure_png: str | os.PathLike | None = None, dpi: int = 90,
                          provenance: dict | None = None) -> Path:
    """Write the ensemble report (one self-contained HTML file) to ``path``
    and the path figure as a PNG to ``figure_png`` (if given); return the
    page's path.  ``seeds`` the seeds in the tables, ``failed`` {seed:
    message} of those that failed, ``model_note`` which model the curves are
    of; the tables of :func:`compare.ensemble_path`,
    :func:`compare.ensemble_scores`, :func:`compare.ensemble_band`."""
    seeds = list(seeds)
    fig, cap = fig_ensemble_path(ens_path, len(seeds), model_note)
    image = png(fig, dpi)
    if figure_png is not None:
        with open(figure_png, "wb") as fh:
            fh.write(image)
    uri = base64.b64encode(image).decode("ascii")
    title = f"Seed ensemble of {name}: {len(seeds)} seeds, model against the DEM"
    failed_text = ("; ".join(f"seed {k}: {v}" for k, v in sorted(failed.items()))
                   if failed else "none")
    intro = (f"Seeds in the ensemble: {', '.join(str(k) for k in seeds)} (the DEM's seed, "
             f"hence its packing, is all that differs). Failed seeds, left out: {failed_text}. "
             f"Model: {model_note}.")
    page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{esc(title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{esc(title)}</h1><p id=\"ensemble-seeds\">{esc(intro)}</p>"
            f'<h2 id="verdicts">1. Verdicts</h2><p id="verdict-summary">'
            f"{esc(_verdict_summary(scores))}</p>"
            f'<h2 id="path">2. The path comparison of the ensemble</h2><figure><img '
            f'alt="ensemble path" src="data:image/png;base64,{uri}"><figcaption>{esc(cap)}'
            f"</figcaption></figure>{_scores_html(scores)}"
            f'<h2 id="band">3. The band of every seed</h2>{_band_html(band)}'
            f"{_provenance_html(provenance)}</body></html>\n")
    out = Path(path)
    dem.atomic_write_text(out, page)
    return out

