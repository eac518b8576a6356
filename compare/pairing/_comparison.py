"""A DEM run against a model run: stages, scores and the path comparison.

:func:`compare_runs` does the whole comparison and returns a
:class:`Comparison`, which writes (and reads back) ``comparison.json`` (the
format version), ``stages.csv`` (both sides, columns
:data:`compare.STAGE_COLUMNS` plus snapshot and axial_strain on the DEM
side), ``scores.csv`` (:data:`compare.SCORE_COLUMNS`), ``path.csv``
(:func:`compare.path_table`), ``path_scores.csv`` (:func:`compare.score_path`),
``pairing.json`` (snapshots of the stages, the band shear path, the DEM band
and onset), ``band.json`` (:meth:`compare.BandAnalysis.to_dict`),
``cosserat.json`` (:meth:`compare.CosseratComparison.to_dict`: the
Cosserat fields across the band, interval, summary, or why there are none), ``attribution.csv`` and ``attribution_alone.csv``
(:func:`compare.attribute`) and, when the DEM band analysis found a band,
``band_profiles.csv`` (:func:`compare.cosserat_comparison`).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

import continuum
import dem

from ..measures._band import BandAnalysis, analyse_band
from ..measures._rotation import RotationProfile, rotation_profile
from ..measures._strain import snapshot_strain
from ..sources import CachedRun, cached_run
from ..sources._samples import dem_sample, model_stage_sample
from ._attribution import Attribution, attribute
from ._coordination_check import coordination_check
from ._cosserat import cosserat_comparison, cosserat_summary_line
from ._cosserat_types import CosseratComparison
from ._kinematic_tests import KinematicTests, kinematic_tests
from ._reference import ReferenceModel, reference_comparison
from ._pairing import Pairing, band_particles, model_band_shear, stage_snapshots
from ._path import dem_path_table, model_path_curves, score_path
from ._scores import score_stages
from ._stages import DIRECTION_COLUMNS, stage_directions, stage_row

__all__ = ["Comparison", "compare_runs", "COMPARISON_FORMAT", "STRAIN_FACTOR",
           "COMPARISON_SUMMARY_KEYS"]

#: format of a saved comparison; :meth:`Comparison.load` refuses any other
COMPARISON_FORMAT = "compare.comparison/7"  # /4: the DEM's q/p at the snapshot instants;
# /5: the attribution ladder (attribution.csv, attribution_alone.csv); /6: path_scores' status
# (fn_mean scored only when the force scales are paired); /7: one name per quantity
# (stages.csv <m>_se, microslip_fraction, sliding_fraction; scores.csv error_se; moduli.json
# K_dem_se ...; calibration.csv value_se) and what the report draws (directions.csv,
# kinematics.json/.csv, coordination.json, rotation*, reference*)
#: a stage whose DEM and model axial strains differ by more than this factor
#: is reported as not comparable (not scored)
STRAIN_FACTOR = 10.0
#: the DEM's results of a comparison in one row (:meth:`Comparison.summary`;
#: sweep.csv's ``dem_<key>`` columns)
COMPARISON_SUMMARY_KEYS = ("peak_q_over_p", "peak_axial_strain", "onset_axial_strain",
                           "band_angle_deg", "band_thickness_d", "affinity_n_peak",
                           "affinity_t_peak", "affinity_n_band", "affinity_t_band")
_FILES = ("comparison.json", "stages.csv", "scores.csv", "path.csv", "path_scores.csv",
          "pairing.json", "band.json", "cosserat.json", "attribution.csv",
          "attribution_alone.csv", "directions.csv", "kinematics.json", "kinematics.csv",
          "coordination.json")


@dataclass(frozen=True)
class Comparison:
    """Result of :func:`compare_runs`.

    stages : DataFrame
        DEM rows (``source`` = "dem", with ``snapshot`` and ``axial_strain``)
        then model rows (``source`` = "model", with ``axial_strain``).
    scores : DataFrame
        :func:`compare.score_stages` of the two, with a ``status`` column:
        ``scored``, ``not scored`` (a row of a scored stage without a z: an
        amplitude below the noise floor, an undefined estimator), or why a
        stage is not scored (not reached by the DEM; DEM and model strains
        more than :data:`STRAIN_FACTOR` apart).
    path : DataFrame
        :func:`compare.path_table`, one row per DEM snapshot.
    path_scores : DataFrame
        :func:`compare.score_path` of ``path`` (pre- and post-peak).
    pairing : Pairing
        The DEM snapshots of the stages (:class:`compare.Pairing`).
    band : BandAnalysis or None
        The DEM band analysis (:func:`compare.analyse_band`; None only when
        read back from a comparison saved without one).
    band_profiles : DataFrame
        :func:`compare.cosserat_comparison`'s profiles, DEM and model rows
        (column ``source``; model rows only when the model has a band stage);
        empty when ``cosserat.found`` is false.
    cosserat : CosseratComparison
        ``found``, ``why`` (when not), ``k0``, ``k1`` and ``interval``
        (the DEM snapshots profiled and which rule chose them), ``summary``
        (:func:`compare.cosserat_comparison`'s :class:`compare.CosseratSummary`)
        and ``line`` (:func:`compare.cosserat_summary_line`).
    attribution : Attribution
        :func:`compare.attribute` along the path (empty without the path).
    directions : DataFrame
        :func:`compare.stage_directions` of the stage samples (both sides,
        stage 3 the DEM's band particles).
    kinematics : KinematicTests
        :func:`compare.kinematic_tests` (none without the path).
    rotation : RotationProfile or None
        :func:`compare.rotation_profile` from the DEM's stage 2 to stage 3
        (None unless both are reached).
    coordination : dict
        :func:`compare.coordination_check`: the model's N(ν) beside the DEM's
        Z at its first snapshot.
    reference : ReferenceModel or None
        The paper's model (every closure off) on the same DEM path, for a
        model with closures (:func:`compare.reference_comparison`); None otherwise.
    """

    stages: pd.DataFrame
    scores: pd.DataFrame
    path: pd.DataFrame
    path_scores: pd.DataFrame
    pairing: Pairing
    band: BandAnalysis | None
    band_profiles: pd.DataFrame = field(default_factory=pd.DataFrame)
    cosserat: CosseratComparison = field(default_factory=lambda: CosseratComparison(
        why="not computed"))
    attribution: Attribution = field(default_factory=Attribution.empty)
    directions: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(
        columns=list(DIRECTION_COLUMNS)))
    kinematics: KinematicTests = field(default_factory=lambda: KinematicTests(
        why="not computed"))
    rotation: RotationProfile | None = None
    coordination: dict = field(default_factory=dict)
    reference: ReferenceModel | None = None

    def summary(self) -> dict:
        """The DEM's results in one row, :data:`COMPARISON_SUMMARY_KEYS`: the
        peak of q/p at the snapshot instants and its −ε22, the −ε22 at the
        start of the onset window (NaN without one), the band's angle to x1
        (deg) and FWHM thickness (mean diameters), and the kinematic test's
        slopes measured/affine of Δu_n and Δu_t into the peak and in the band
        (NaN where not measured)."""
        nan = math.nan
        b = self.band
        peak, band = (self.kinematics.tests + (None, None))[:2]  # kinematic_tests' order
        out = {"peak_q_over_p": b.peak_q_over_p if b else nan,
               "peak_axial_strain": b.peak_axial_strain if b else nan,
               "onset_axial_strain": b.onset.eps_from if b and b.onset else nan,
               "band_angle_deg": b.band.angle_to_x1_deg if b else nan,
               "band_thickness_d": b.band.thickness_d if b else nan,
               "affinity_n_peak": peak.affinity_n if peak else nan,
               "affinity_t_peak": peak.affinity_t if peak else nan,
               "affinity_n_band": band.affinity_n if band else nan,
               "affinity_t_band": band.affinity_t if band else nan}
        return {k: float(out[k]) for k in COMPARISON_SUMMARY_KEYS}

    def save(self, out_dir: str | os.PathLike) -> Path:
        """Write the files of the module docstring to ``out_dir`` (created); return it."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        for name in ("stages", "scores", "path", "path_scores", "directions"):
            getattr(self, name).to_csv(out / f"{name}.csv", index=False)
        self.kinematics.save(out)
        if self.reference is None:
            ReferenceModel.remove(out)
        else:
            self.reference.save(out)
        if self.rotation is None:
            RotationProfile.remove(out)
        else:
            self.rotation.save(out)
        band = {} if self.band is None else self.band.to_dict()
        for name, d in (("pairing", self.pairing.to_dict()), ("band", band),
                        ("cosserat", self.cosserat.to_dict()), ("coordination", self.coordination)):  # strict JSON: a NaN is written null
            (out / f"{name}.json").write_text(dem.strict_json(d, indent=2))
        self.attribution.save(out)
        profiles = out / "band_profiles.csv"
        if len(self.band_profiles):
            self.band_profiles.to_csv(profiles, index=False)
        else:
            profiles.unlink(missing_ok=True)  # not a stale one of an earlier comparison
        (out / "comparison.json").write_text(dem.strict_json({"format": COMPARISON_FORMAT}))
        return out

    @classmethod
    def load(cls, out_dir: str | os.PathLike) -> "Comparison":
        """Read what :meth:`save` wrote.  A missing file raises
        ``FileNotFoundError``, an unreadable one or one of another format
        (an older compare) ``ValueError``, naming it and saying how to
        recompute it."""
        out = Path(out_dir)
        again = (f"recompute it with `mpdem report {out.parent}` (the DEM and model runs "
                 "are kept)")
        fmt = out / "comparison.json"
        if out.is_dir() and (out / "stages.csv").is_file() and not fmt.is_file():
            raise ValueError(f"{out}: a comparison written by an older compare (no "
                             f"comparison.json, expected format {COMPARISON_FORMAT}); {again}")
        for name in _FILES:
            if not (out / name).is_file():
                raise FileNotFoundError(f"{out / name} does not exist (not a comparison "
                                        f"directory? expected {list(_FILES)})")
        try:
            found = json.loads(fmt.read_text()).get("format")
            if found != COMPARISON_FORMAT:
                raise ValueError(f"{fmt}: format {found!r}, expected {COMPARISON_FORMAT!r}; "
                                 f"{again}")
            return cls(**{n: pd.read_csv(out / f"{n}.csv")
                          for n in ("stages", "scores", "path", "path_scores")},
                       pairing=Pairing.from_dict(json.loads((out / "pairing.json").read_text())),
                       band=_band(out / "band.json"),
                       band_profiles=(pd.read_csv(out / "band_profiles.csv")
                                      if (out / "band_profiles.csv").is_file() else pd.DataFrame()),
                       cosserat=CosseratComparison.from_dict(
                           json.loads((out / "cosserat.json").read_text())),
                       attribution=Attribution.load(out),
                       directions=pd.read_csv(out / "directions.csv"),
                       kinematics=KinematicTests.load(out), rotation=RotationProfile.load(out),
                       coordination=_nan_floats(json.loads((out / "coordination.json").read_text())),
                       reference=ReferenceModel.load(out))
        except (ValueError, KeyError, TypeError, pd.errors.ParserError) as err:
            if str(err).startswith(str(fmt)):
                raise
            raise ValueError(f"{out}: unreadable comparison file: {err}; {again}") from None


def _nan_floats(d):
    """A strict-JSON dict read back: null → NaN (nested dicts too)."""
    return {k: (math.nan if v is None else _nan_floats(v) if isinstance(v, dict) else v)
            for k, v in d.items()}


def _band(path: Path) -> BandAnalysis | None:
    """band.json read back (:meth:`compare.BandAnalysis.from_dict`); None if empty."""
    d = json.loads(path.read_text())
    return BandAnalysis.from_dict(d) if d else None


def _stage_status(stages: pd.DataFrame, unreached: list) -> dict:
    """{stage: status} of the stages: ``scored``, or why not."""
    d = stages[stages["source"] == "dem"].set_index("stage")["axial_strain"]
    m = stages[stages["source"] == "model"].set_index("stage")["axial_strain"]
    out = {k: "not reached by the DEM" + ("" if k in m.index else
                                          " nor by the model (no bifurcation)")
           for k in unreached}
    for k in d.index:
        if k not in m.index:
            out[k] = "not reached by the model (no bifurcation)"
            continue
        a, b = abs(float(d[k])), abs(float(m.get(k, math.nan)))
        big, small = max(a, b), min(a, b)
        if big > 1e-6 and not big <= STRAIN_FACTOR * small:  # stage 1: both at 0
            out[k] = (f"not comparable: axial strain {100 * b:.2f} % (model) vs "
                      f"{100 * a:.2f} % (DEM)")
        else:
            out.setdefault(k, "scored")
    return out


def _mark(scores: pd.DataFrame, status: dict) -> pd.DataFrame:
    """The score table with ``status``; rows of stages not scored lose z,
    score and passed, and a stage the DEM does not reach gets one row."""
    extra = [{"stage": k, "measure": "all", "unit": "-"}
             for k in sorted(status) if not (scores["stage"] == k).any()]
    out = pd.concat([scores, pd.DataFrame(extra, columns=scores.columns)], ignore_index=True)
    own = out["status"].where(out["status"].notna(), "not scored")
    out["status"] = [o if status.get(int(k), "scored") == "scored" else status[int(k)]
                     for k, o in zip(out["stage"], own)]  # a few rows
    off = (out["status"] != "scored").to_numpy()
    out.loc[off, ["z", "score"]] = math.nan
    out["passed"] = pd.Series([None if o else p for o, p in zip(off, out["passed"])],
                              dtype=object)
    return out


def stage_scores(stages: pd.DataFrame, tolerances: dict | None, unreached: list) -> pd.DataFrame:
    """:func:`compare.score_stages` of the DEM rows of ``stages`` against its
    model rows, with the ``status`` of each stage (:func:`_stage_status`):
    stages only one side reaches get one unscored row."""
    d = stages[stages["source"] == "dem"]
    m = stages[stages["source"] == "model"]
    both = d[d["stage"].isin(m["stage"])]
    return _mark(score_stages(both, m, tolerances), _stage_status(stages, unreached))


def _cosserat(dem_run, model, ba, pairs, strain=None) -> tuple[pd.DataFrame, CosseratComparison]:
    """The Cosserat profiles across the DEM band and their summary
    (:func:`compare.cosserat_comparison`) over DEM snapshots stage 2 → stage 3
    of the pairing (``strain``: the disks' local strain over them, when
    computed already), or, without those, the band's own k0 (peak) → k1 (end);
    none when the band analysis found no band (no strain after the peak).
    A model without band stage gives the DEM rows alone, with the model's
    (2.14) rolling modulus at the DEM's state in the summary."""
    b = ba.band
    if not (b.k1 > b.k0 and math.isfinite(b.beta_deg) and math.isfinite(b.xi0)):
        return pd.DataFrame(), CosseratComparison(why="the DEM band analysis found no band "
                                                  "(no strain after the peak of q/p)")
    if pairs[2] is not None and pairs[3] is not None and pairs[3] > pairs[2]:
        k0, k1, rule = int(pairs[2]), int(pairs[3]), "stages 2 → 3 of the pairing"
    else:
        k0, k1, rule = int(b.k0), int(b.k1), "the band's snapshots, peak → end (stages 2–3 not paired)"
        strain = None
    df, summ = cosserat_comparison(dem_run, model, b, k0, k1, strain=strain)
    return df, CosseratComparison(k0=k0, k1=k1, interval=rule, summary=summ,
                                  line=cosserat_summary_line(summ))


def compare_runs(dem_run: dem.Run | CachedRun, model: continuum.BiaxialResult,
                 tolerances: dict | None = None, seed: int = 0,
                 path: bool = True, forces_paired: bool = False,
                 reference: continuum.BiaxialResult | None = None) -> Comparison:
    """Pair, measure and score a DEM run (:class:`dem.Run`) against a model
    run (:class:`continuum.BiaxialResult`).

    Stages by :func:`compare.stage_snapshots`, measured by
    :func:`compare.stage_row` on :func:`compare.dem_sample` (stage 3 over
    the band particles only) and :func:`compare.model_stage_sample`;
    ``tolerances`` as in :func:`compare.score_stages`; ``seed`` of the
    shuffled fields of :func:`compare.analyse_band`.  Stages the DEM does
    not reach are listed in ``pairing["unreached"]`` and have no DEM row; they
    and stages whose DEM and model axial strains differ by more than
    :data:`STRAIN_FACTOR` are marked in the scores' ``status``, not scored.
    ``path`` False leaves the path comparison and the attribution ladder
    (:func:`compare.attribute`) empty (for quick tests).  ``forces_paired``:
    the model's f_initial was calibrated on this DEM run
    (:func:`compare.calibrate_model`), so the mean normal force ``fn_mean`` is
    scored along the path (:func:`compare.score_path`); otherwise it is shown,
    not scored.
    The Cosserat fields across the DEM band (``band_profiles``,
    ``cosserat``): see :class:`Comparison`.  ``reference``: the paper's
    model (a :class:`continuum.BiaxialResult` with every closure off) when
    ``model`` uses closures: scored on the same DEM path
    (:func:`compare.reference_comparison`).
    """
    dem_run = cached_run(dem_run)  # one read of each snapshot file
    # the path's DEM q/p is q/p at each snapshot's instant: the band analysis
    # takes its peak from it (computed there when the path is not wanted)
    pt = model_path_curves(dem_path_table(dem_run), model) if path else pd.DataFrame()
    ba = analyse_band(dem_run, seed=seed,
                      q_over_p=pt["q_over_p_dem"].to_numpy(dtype=float) if path else None)
    target = model_band_shear(model.band)
    pairs = stage_snapshots(dem_run, ba, target)
    h = dem_run.history
    rows, samples = [], {}
    for stage in (1, 2, 3):
        k = pairs[stage]
        if k is None:
            continue
        s = dem_run.snapshot(k)
        region = band_particles(s, ba.band, dem_run.snapshot(ba.band.k0)) if stage == 3 else None
        samples[stage, "dem"] = dem_sample(s, region)
        row = stage_row(samples[stage, "dem"], stage)
        rows.append({**row, "snapshot": k, "axial_strain": float(-h["eps22"][k])})
    d = pd.DataFrame(rows)
    states = model.stages["states"].set_index("stage")
    onset = float(states.loc[2, "eps22"]) if 2 in states.index else math.nan
    model_rows = []
    for k in sorted(states.index):
        samples[k, "model"] = model_stage_sample(model, k)
        model_rows.append({**stage_row(samples[k, "model"], k),
                           # the band centre (stage 3) sits at the onset strain outside the band
                           "axial_strain": -(float(states.loc[k, "eps22"]) if k < 3 else onset)})
    m = pd.DataFrame(model_rows)
    stages = pd.concat([d, m], ignore_index=True)
    unreached = [k for k in (1, 2, 3) if pairs[k] is None]
    scores = stage_scores(stages, tolerances, unreached)
    peak = int(ba.band.k0)  # the snapshot of the peak of q/p at the snapshot instants
    ps = score_path(pt, peak, tolerances, forces_paired) if path else pd.DataFrame()
    attribution = attribute(dem_run, model) if path else Attribution.empty()
    ref = (reference_comparison(pt, ps, reference, model.params.closures, peak, tolerances,
                                forces_paired) if path and reference is not None else None)
    pairing = Pairing(snapshots={k: pairs[k] for k in (1, 2, 3)}, model_band_shear=target,
                      band_shear=tuple(pairs["band_shear"]), unreached=tuple(unreached),
                      peak_snapshot=peak)
    # the disks' local strain from stage 2 to 3: fitted once, for the rotations and
    # the Cosserat profiles over the same snapshots
    rotation = fit = None
    if pairs[2] is not None and pairs[3] is not None:
        d = 2.0 * float(dem_run.config.radius)
        fit = snapshot_strain(dem_run.snapshot(pairs[2]), dem_run.snapshot(pairs[3]), d)
        rotation = rotation_profile(dem_run.snapshot(pairs[2]), dem_run.snapshot(pairs[3]), d,
                                    ba.band, dem_run.snapshot(ba.band.k0), pairs[2], pairs[3],
                                    fit=fit)
    profiles, cosserat = _cosserat(dem_run, model, ba, pairs, None if fit is None else fit[0])
    kinematics = (kinematic_tests(dem_run, model, pt, peak, ba.band, pairs[3]) if path
                  else KinematicTests(why="no path comparison"))
    return Comparison(stages=stages, scores=scores, path=pt, path_scores=ps, pairing=pairing,
                      band=ba, band_profiles=profiles, cosserat=cosserat,
                      attribution=attribution, directions=stage_directions(samples),
                      kinematics=kinematics, rotation=rotation,
                      coordination=coordination_check(model, pt, h), reference=ref)
