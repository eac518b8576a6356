"""Seed ensembles (``mpdem ensemble``, :func:`ensemble`): K paired runs of a
scenario that differ only in the DEM's seed, and the statistics over them.

``ensemble(sc, K, out)`` runs seeds ``dem.seed`` = 0 … K−1 (each seed its
own packing, unlike a sweep's shared one) into ``out/seed_<k>/``, each a
full run directory of :func:`compare.run_scenario`, in worker processes or
on Dask (:mod:`compare.workbench._tasks`, the sweep's machinery).  The model
does not depend on the DEM's seed unless ``[compare] calibrate`` sets its
inputs from each seed's DEM: without calibration it is computed once, into
``out/model/`` (a model-only run directory of seed 0's scenario), and copied
into every seed's run; with calibration every seed computes its own.

Resumable: a seed whose run directory says "completed" (its status.json)
is kept as it is; any other (missing, interrupted, killed, failed) is run
again with ``resume`` (a DEM run continues from its last checkpoint, a
complete model is reused).  A seed that fails, or whose worker process
dies, is reported and left out; the others are kept.  A seed directory of
another scenario (other tables) is refused before anything runs.

With at least two completed seeds, ``out/ensemble/`` gets (the statistics:
:mod:`compare.pairing._ensemble_tables`)

* ``path.csv`` — :func:`compare.ensemble_path`: per snapshot index the
  DEM's mean, sd, 95 % half-width, n and standard error of every path
  measure, and the model's curves averaged over the seeds (always a mean:
  the "DEM's kinematics" curve follows each seed's own strain; one model
  per seed with calibration, ``ensemble.json`` ``model_per_seed``);
* ``scores.csv`` — :func:`compare.ensemble_scores`: the scores of the mean,
  the seeds that pass on their own, the verdict;
* ``band.csv`` — :func:`compare.ensemble_band`: the band of every seed,
  mean and 95 % half-width;
* ``path.png`` and ``report.html`` — :func:`compare.report.write_ensemble_report`;
* ``ensemble.json`` — scenario, seeds, completed, failed {seed: message},
  ``model_per_seed``, the provenance.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
from tqdm.auto import tqdm

import dem

from ..pairing._ensemble_tables import ensemble_band, ensemble_path, ensemble_scores
from ..report import write_ensemble_report
from ._provenance import provenance, run_log, tables_sha256
from ._runs import _quiet, _variants, check_sides, run_scenario, run_state
from ._scenario import Scenario, load_scenario, scenario_from_dict
from ._tasks import executor, failure

__all__ = ["Ensemble", "ensemble", "ensemble_variants", "seed_dir", "ENSEMBLE_FILES"]

#: the files of ``out/ensemble/``
ENSEMBLE_FILES = ("path.csv", "scores.csv", "band.csv", "path.png", "report.html",
                  "ensemble.json")
_SEED_KEY = "dem.seed"


@dataclass(frozen=True)
class Ensemble:
    """Result of :func:`ensemble`.

    out : Path
        The ensemble's directory.
    seeds : tuple of int
        The seeds asked for, 0 … K−1.
    completed : tuple of int
        The seeds whose run is complete (the ones in the tables).
    failed : dict
        {seed: "failed: <error>"} of the seeds that failed or whose worker died.
    model_per_seed : bool
        True when every seed has its own (calibrated) model.
    path, scores, band : DataFrame
        The tables of ``ensemble/path.csv``, ``scores.csv``, ``band.csv``
        (empty with fewer than two completed seeds).
    files : dict
        {file name: path} of what was written in ``out/ensemble/``
        (:data:`ENSEMBLE_FILES`; empty with fewer than two completed seeds).
    """

    out: Path
    seeds: tuple
    completed: tuple
    failed: dict
    model_per_seed: bool
    path: pd.DataFrame = field(default_factory=pd.DataFrame)
    scores: pd.DataFrame = field(default_factory=pd.DataFrame)
    band: pd.DataFrame = field(default_factory=pd.DataFrame)
    files: dict = field(default_factory=dict)


def seed_dir(out, seed: int) -> Path:
    """The run directory of ``seed`` in ensemble directory ``out``."""
    return Path(out) / f"seed_{seed}"


def ensemble_variants(sc: Scenario, seeds: int, settings: dict | None = None) -> list:
    """[(seed, Scenario)] of seeds 0 … ``seeds`` − 1 of ``sc`` with
    ``settings`` {"TABLE.KEY": value} applied (one value per key: a list is
    the value of a list-valued key, ``compare.figure_files``), every one
    validated.  ValueError for fewer than two seeds or ``dem.seed`` in
    ``settings``."""
    if isinstance(seeds, bool) or int(seeds) != seeds or seeds < 2:
        raise ValueError(f"--seeds {seeds!r}: expected an integer >= 2 (a spread needs two "
                         "seeds)")
    settings = dict(settings or {})
    if _SEED_KEY in settings:
        raise ValueError(f"--set {_SEED_KEY}: the ensemble sets the seed itself "
                         f"(0 … {int(seeds) - 1}); give --seeds instead")
    grid = {**{k: [v] for k, v in settings.items()}, _SEED_KEY: list(range(int(seeds)))}
    return [(combo[_SEED_KEY], v) for _, combo, v in _variants(sc, grid)]


def _tables_hash(tables: dict) -> str:
    return tables_sha256(tables, sorted(tables))


def _check_seed_dir(d: Path, sc: Scenario) -> None:
    """Refuse a seed directory written for another scenario."""
    f = d / "scenario.toml"
    if f.is_file() and _tables_hash(load_scenario(f).tables) != _tables_hash(sc.tables):
        raise ValueError(f"{d}: a run of another scenario than {sc.name} (its scenario.toml "
                         "differs); use another --out, or remove it")


def _seed_one(tables: dict, name: str, out: str, model_from: str | None) -> None:
    """Worker: one seed's run (resumed where it stopped)."""
    sc = scenario_from_dict(tables, name=name)
    run_scenario(sc, out, resume=True, progress=False, log=_quiet, model_from=model_from)


def ensemble(scenario: Scenario | str | os.PathLike, seeds: int, out: str | os.PathLike, jobs: int = 1,
             dask: str | None = None, settings: dict | None = None, progress: bool = True,
             log: Callable[[str], Any] = print,
             argv: list[str] | None = None) -> Ensemble:
    """Run (or resume) the seed ensemble of ``scenario`` (a
    :class:`compare.Scenario`, a file or a shipped scenario's name) into
    ``out`` (module docstring): seeds 0 … ``seeds`` − 1 with ``settings``
    {"TABLE.KEY": value} applied, ``jobs`` at a time in processes or on Dask
    (``dask`` "local" or a scheduler address, as :func:`compare.sweep`).
    Inputs are checked before anything runs (ValueError).  ``log`` lines
    also go to ``out/run.log``.  Returns the :class:`Ensemble` (the failed
    seeds and their messages in ``failed``)."""
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    check_sides(sc, None)
    variants = ensemble_variants(sc, seeds, settings)
    out = Path(out)
    todo = []
    for k, v in variants:
        d = seed_dir(out, k)
        _check_seed_dir(d, v)
        if not (d.is_dir() and run_state(d)["state"] == "completed"):
            todo.append(k)
    per_seed = bool(sc.calibrate)
    failed: dict[int, str] = {}
    with executor(jobs, dask) as tasks:
        out.mkdir(parents=True, exist_ok=True)
        log = run_log(out, log)
        prov = provenance(sc.path if sc.path is not None and sc.path.is_file() else None, argv)
        log(f"ensemble: {len(variants)} seeds of {sc.name}, {len(variants) - len(todo)} "
            f"already completed, {len(todo)} to run")
        model_from = None
        if todo and not per_seed:  # one model for every seed
            model_from = out / "model"
            run_scenario(variants[0][1], model_from, only="model", resume=True,
                         progress=progress, log=_quiet, argv=argv)
            log(f"model: {model_from / 'model'} (one model for every seed)")
        futures = {k: tasks.submit(_seed_one, v.tables, v.name, str(seed_dir(out, k)),
                                   None if model_from is None else str(model_from))
                   for k, v in variants if k in todo}
        for k, fut in tqdm(futures.items(), desc="seeds", disable=not progress):
            try:
                tasks.result(fut)
            except Exception as err:  # one failed seed must not lose the others
                failed[k] = failure(err)
    completed = tuple(k for k, _ in variants if k not in failed)
    res = Ensemble(out=out, seeds=tuple(k for k, _ in variants), completed=completed,
                   failed=failed, model_per_seed=per_seed)
    return _tables(res, sc, prov, log)


def _tables(res: Ensemble, sc: Scenario, prov: dict, log) -> Ensemble:
    """The ensemble's files from the completed seeds' comparisons (fewer
    than two: none, and earlier ones removed)."""
    d = res.out / "ensemble"
    if len(res.completed) < 2:
        for name in ENSEMBLE_FILES:
            (d / name).unlink(missing_ok=True)  # derived from other seeds: not kept stale
        log(f"ensemble: {len(res.completed)} seed(s) completed, fewer than two: no "
            "ensemble tables written")
        return res
    comp = {k: seed_dir(res.out, k) / "compare" for k in res.completed}
    path = ensemble_path({k: pd.read_csv(c / "path.csv") for k, c in comp.items()})
    scores = ensemble_scores(path, {k: pd.read_csv(c / "path_scores.csv")
                                    for k, c in comp.items()}, sc.tolerances,
                             forces_paired="f_initial" in sc.calibrate)
    band = ensemble_band({k: json.loads((c / "band.json").read_text())
                          for k, c in comp.items()})
    d.mkdir(parents=True, exist_ok=True)
    files = {name: d / name for name in ENSEMBLE_FILES}
    path.to_csv(files["path.csv"], index=False)
    scores.to_csv(files["scores.csv"], index=False)
    band.to_csv(files["band.csv"], index=False)
    note = ("one per seed, calibrated on its DEM ([compare] calibrate)" if res.model_per_seed
            else "one model for every seed")
    write_ensemble_report(files["report.html"], name=sc.name, seeds=res.completed,
                          failed=res.failed, model_note=note, ens_path=path, scores=scores,
                          band=band, figure_png=files["path.png"], provenance=prov)
    info = {"scenario": sc.name, "seeds": list(res.seeds), "completed": list(res.completed),
            "failed": {str(k): v for k, v in res.failed.items()},
            "model_per_seed": res.model_per_seed, "provenance": prov}
    dem.atomic_write_text(files["ensemble.json"], dem.strict_json(info, indent=2))
    log(f"ensemble: wrote {d} ({len(res.completed)} seeds)")
    return Ensemble(out=res.out, seeds=res.seeds, completed=res.completed, failed=res.failed,
                    model_per_seed=res.model_per_seed, path=path, scores=scores, band=band,
                    files=files)
