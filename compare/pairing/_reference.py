"""The paper's model beside a model with DEM-informed closures, both against the DEM.

A model with closures (``continuum.ModelParams.closures``: the affinity
factors, the jamming coordination law, …) is compared with the DEM along the
path; :func:`reference_comparison` puts the paper's model with the same
inputs and every closure off (``ModelParams.without_closures``) on the same
DEM path (the same DEM rows, :func:`compare.model_path_curves`), scores it
the same way (:func:`compare.score_path`) and gives, per measure, model
curve and part of the path, the ratio of the two RMS errors against the
DEM: below 1 where the closures bring the model nearer the DEM.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

import dem

from ._path import model_path_curves, score_path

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
        model's RMS error, the paper model's, and their ratio (NaN where
        either is not scored or the reference's is 0).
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


def reference_comparison(path: pd.DataFrame, path_scores: pd.DataFrame, reference, closures,
                         peak_snapshot: int, tolerances: dict | None = None,
                         forces_paired: bool = False) -> ReferenceModel:
    """The paper's model ``reference`` (a :class:`continuum.BiaxialResult` with
    every closure off) on the DEM rows of ``path`` (the compared model's
    path table) and its RMS errors against those of ``path_scores`` (the
    compared model's :func:`compare.score_path`); ``closures`` the compared
    model's; the other arguments as :func:`compare.score_path`'s."""
    ref_path = model_path_curves(path, reference)
    ref_scores = score_path(ref_path, peak_snapshot, tolerances, forces_paired)
    keys = ["measure", "model", "part"]
    both = path_scores[keys + ["n", "rms_error"]].merge(
        ref_scores[keys + ["rms_error"]].rename(columns={"rms_error": "rms_error_reference"}),
        on=keys, how="left")
    a = both["rms_error"].to_numpy(dtype=float)
    b = both["rms_error_reference"].to_numpy(dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        both["error_ratio"] = np.where(np.isfinite(a) & np.isfinite(b) & (b > 0), a / b, math.nan)
    return ReferenceModel(tuple(closures), ref_path, ref_scores,
                          both[list(REFERENCE_COLUMNS)].reset_index(drop=True))
