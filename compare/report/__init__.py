"""The HTML report, the animation of a DEM run and the sweep figure (imports
every layer below it, never the workbench)."""

from ._animate import FIELDS as ANIMATE_FIELDS, animate
from ._attribution import attribution_text, fig_attribution
from ._diff_figure import diff_png, fig_diff
from ._sweep_figure import fig_sweep, sweep_figure
from ._figures import FIGURE_FORMATS
from ._ensemble_page import fig_ensemble_path, format_ensemble_scores, write_ensemble_report
from ._page import REPORT_FIGURES, format_path_scores, format_scores, write_report
from ._summary import cosserat_text, summary

__all__ = ["REPORT_FIGURES", "format_path_scores", "format_scores", "summary", "cosserat_text",
           "write_report",
           "attribution_text", "fig_attribution", "diff_png", "fig_diff", "animate",
           "ANIMATE_FIELDS", "fig_sweep", "sweep_figure", "fig_ensemble_path",
           "format_ensemble_scores", "write_ensemble_report", "FIGURE_FORMATS"]
