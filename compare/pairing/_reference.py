"""The paper's model beside a model with DEM-informed closures, both against the DEM.

A model with closures (``continuum.ModelParams.closures``: the affinity
factors, the jamming coordination law, …) is compared with the DEM along the
path; :func:`reference_comparison` puts the paper's model with the same
inputs and every closure off (``ModelParams.without_closures``) on the same
DEM path (the same DEM rows, :func:`compare.model_path_curves`), scores it
the same way (:func:`compare.score_path`) and gives, per measure, model
curve and part of the path, the ratio of the two RMS errors against the
DEM over the snapshots where both models are defined: below 1 where the
closures bring the model nearer the DEM.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

import continuum
import dem

from ._path import TOLERANCE_NAME, model_path_curves, path_errors, score_path
from ._scores import DEFAULT_TOLERANCES

__all__ = ["REFERENCE_COLUMNS", "ReferenceModel", "reference_comparison"]

#: columns of :attr:`ReferenceModel.ratios`
REFERENCE_COLUMNS = ("measure", "model", "part", "n", "rms_error", "rms_error_reference",
                     "error_ratio")
_FILES = ("reference.json", "reference_path.csv", "reference_path_scores.csv",
          "reference_ratios.csv")


@dataclass(frozen=True, eq=False)
class ReferenceModel:
    """:func:`reference_comparison`'s result.

    closures : tuple of str
        The closures of the model compared (the fields of
        ``continuum.CLOSURES_OFF`` it changes).
    path : DataFrame
        The paper model's :func:`compare.path_table` on the same DEM rows.
    path_scores : DataFrame
        Its :func:`compare.score_path`.
    ratios : DataFrame
        :data:`REFERENCE_COLUMNS`: per measure, model curve and part, the
        snapshots where both models are scored (``n``), the model's RMS error
        over them, the paper model's, and their ratio (NaN without such a
        snapshot or where the reference's error is 0).
    """

    closures: tuple
    path: pd.DataFrame
    path_scores: pd.DataFrame
    ratios: pd.DataFrame

    def save(self, out: Path) -> None:
        """The four files of this module (reference.json: the closures)."""
        (out / "reference.json").write_text(dem.strict_json({"closures": list(self.closures)}))
        self.path.to_csv(out / "reference_path.csv", index=False)
        self.path_scores.to_csv(out / "reference_path_scores.csv", index=False)
        self.ratios.to_csv(out / "reference_ratios.csv", index=False)

    @classmethod
    def load(cls, out: Path) -> "ReferenceModel | None":
        """What :meth:`save` wrote, or None without ``reference.json``."""
        if not (out / "reference.json").is_file():
            return None
        d = json.loads((out / "reference.json").read_text())
        return cls(tuple(d["closures"]), pd.read_csv(out / "reference_path.csv"),
                   pd.read_csv(out / "reference_path_scores.csv"),
                   pd.read_csv(out / "reference_ratios.csv"))

    @staticmethod
    def remove(out: Path) -> None:
        """Remove the files of an earlier :meth:`save`."""
        for name in _FILES:
            (out / name).unlink(missing_ok=True)


def reference_comparison(path: pd.DataFrame, path_scores: pd.DataFrame,
                         reference: continuum.BiaxialResult, closures: tuple[str, ...],
                         peak_snapshot: int, tolerances: dict | None = None,
                         forces_paired: bool = False) -> ReferenceModel:
    """The paper's model ``reference`` (a :class:`continuum.BiaxialResult` with
    every closure off) on the DEM rows of ``path`` (the compared model's
    path table): its path table and :func:`compare.score_path`, and per
    measure, model curve and part the RMS errors against the DEM of both
    models over the snapshots where BOTH are defined (the paper's model
    often ends its homogeneous stage earlier: a ratio over different
    snapshots would compare different strains), ``n`` those snapshots.
    ``path_scores`` the compared model's :func:`compare.score_path` (the
    measures, curves and parts to tabulate); ``closures`` the compared
    model's; the other arguments as :func:`compare.score_path`'s."""
    ref_path = model_path_curves(path, reference)
    ref_scores = score_path(ref_path, peak_snapshot, tolerances, forces_paired)
    tol = {**DEFAULT_TOLERANCES, **(tolerances or {})}
    k = path["snapshot"].to_numpy()
    rows = []
    for r in path_scores[["measure", "model", "part"]].to_dict("records"):
        m, curve = r["measure"], r["model"]
        tau = float(tol[TOLERANCE_NAME.get(m, m)])
        err, z = path_errors(path, m, curve, tau)
        err_ref, z_ref = path_errors(ref_path, m, curve, tau)
        part = (k <= peak_snapshot) if r["part"] == "pre-peak" else (k > peak_snapshot)
        both = part & np.isfinite(z) & np.isfinite(z_ref) & (m != "fn_mean" or forces_paired)
        n = int(both.sum())
        a = float(np.sqrt(np.mean(err[both] ** 2))) if n else math.nan
        b = float(np.sqrt(np.mean(err_ref[both] ** 2))) if n else math.nan
        rows.append({**r, "n": n, "rms_error": a, "rms_error_reference": b,
                     "error_ratio": a / b if n and b > 0 else math.nan})
    return ReferenceModel(tuple(closures), ref_path, ref_scores,
                          pd.DataFrame(rows, columns=list(REFERENCE_COLUMNS)))
