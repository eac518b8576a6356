"""Running paired scenarios: one (:func:`run_scenario`), again from its
directory (:func:`compare_dir`), or a grid of variants (:func:`sweep`).

A run directory holds ``scenario.toml``, ``status.json`` (the state of the
run: :data:`RUN_STATES`, the phase, the hash of the model's tables and the
run's provenance, :func:`compare.workbench._provenance.provenance`),
``run.log`` (the terminal's lines, time-stamped), ``model/`` (continuum's result and
Figs 5–9), ``dem/`` (a dem run directory) and ``compare/`` (the
:class:`compare.Comparison` files and ``report.html``; ``calibration.csv``
of a scenario with ``[compare] calibrate``; ``moduli.json`` of one with
``[compare] moduli = true``; ``model_inputs.csv``, every model input with
its source).
"""

from __future__ import annotations

import copy
import html
import itertools
import json
import os
import shlex
import shutil
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

import continuum
import dem

from ..report import FIGURE_FORMATS, sweep_figure, write_report
from ..pairing import Comparison, calibrate_model, compare_moduli, compare_runs
from ..sources import cached_run, q_over_p
from ._provenance import provenance, run_log, tables_sha256, utc_now
from ._scenario import (SCENARIO_TABLES, Scenario, dump_scenario, load_scenario, model_inputs,
                        scenario_from_dict)
from ._tasks import executor, failure

__all__ = ["run_scenario", "compare_dir", "sweep", "run_state", "resume_command",
           "model_sha256", "check_sides", "model_summary", "SWEEP_COLUMNS", "MODEL_SUMMARY_KEYS",
           "RUN_STATES", "MODEL_TABLES"]

#: columns of sweep.csv before the score columns
SWEEP_COLUMNS = ("variant", "status")
#: the model's results of a variant in sweep.csv, as columns ``model_<key>``
#: (:func:`model_summary`)
MODEL_SUMMARY_KEYS = ("peak_q_over_p", "peak_axial_strain", "last_q_over_p", "last_axial_strain",
                      "bifurcation_found", "bifurcation_axial_strain", "bifurcation_angle_deg",
                      "band_angle_deg", "onset_axial_strain", "onset_delta_nu",
                      "band_shear_final", "thickness_final_d", "band_stop_reason")
#: the states of a run directory's status.json
RUN_STATES = ("running", "completed", "interrupted", "failed")
#: the scenario tables the model's result depends on (with [compare]
#: calibrate, the DEM's tables and [compare] too)
MODEL_TABLES = ("material", "model", "biaxial")


def _quiet(*_args, **_kw) -> None:
    pass


def _write_status(out: Path, state: str, **extra) -> None:
    """``out/status.json`` {"state", ...}, written atomically."""
    dem.atomic_write_text(out / "status.json", dem.strict_json({"state": state, **extra}, indent=2))


def _read_status(path: Path) -> dict:
    if not path.is_file():
        return {}
    try:
        return json.loads(path.read_text())
    except ValueError as err:
        raise ValueError(f"{path}: unreadable status file ({err})") from None


def run_state(out) -> dict:
    """The status of run directory ``out``: its ``status.json`` (written by
    :func:`run_scenario`: ``state`` one of :data:`RUN_STATES`, ``phase``,
    ``only``), else the DEM's ``dem/status.json``; plus ``dem_state``,
    ``n_snapshots`` and ``axial_strain`` (−ε22 of the DEM's last history
    row, or None).  A missing directory raises FileNotFoundError."""
    out = Path(out)
    if not out.is_dir():
        raise FileNotFoundError(f"{out}: run directory does not exist")
    dem_status = _read_status(out / "dem" / "status.json")
    st = {**dem_status, **_read_status(out / "status.json")}
    st["dem_state"] = dem_status.get("state")
    st["axial_strain"], st["n_snapshots"] = None, 0
    hist = out / "dem" / "history.csv"
    if hist.is_file():
        eps22 = pd.read_csv(hist, usecols=["eps22"])["eps22"]
        st["n_snapshots"] = len(eps22)
        st["axial_strain"] = float(-eps22.iloc[-1]) if len(eps22) else None
    st.setdefault("state", "unknown")
    return st


def model_sha256(sc: Scenario) -> str:
    """The hash of the tables of ``sc`` its model result depends on
    (:data:`MODEL_TABLES`; all of them when the model is calibrated on the DEM)."""
    names = MODEL_TABLES + (("dem", "compare") if sc.calibrate else ())
    return tables_sha256(sc.tables, names)


def check_sides(sc: Scenario, only: str | None) -> None:
    """Refuse a run that needs the DEM of a scenario without a ``[dem]`` table."""
    if sc.dem is None and only != "model":
        what = "--only dem has nothing to run" if only == "dem" else "no DEM to compare with"
        raise ValueError(f"{sc.path or sc.name}: no [dem] table: {what}; run the model alone "
                         "with --only model, or add a [dem] table")


def resume_command(out, only: str | None = None) -> str:
    """The command that continues the run in ``out`` (its copy of the scenario)."""
    out = Path(out)
    cmd = f"mpdem run {shlex.quote(str(out / 'scenario.toml'))} --out {shlex.quote(str(out))} --resume"
    return cmd + (f" --only {only}" if only else "")


@contextmanager
def _phase_bar(progress: bool, phases: list[str], desc: str):
    """A tqdm bar over named phases, showing the one under way; yields
    ``done()``, to call at the end of each phase."""
    with tqdm(total=len(phases), desc=desc, disable=not progress) as bar:
        left = list(phases)
        bar.set_postfix_str(left[0], refresh=False)

        def done():
            left.pop(0)
            if left:
                bar.set_postfix_str(left[0], refresh=False)
            bar.update(1)
        yield done


def run_scenario(sc: Scenario, out: str | os.PathLike, only: str | None = None, resume: bool = False,
                 overwrite: bool = False, progress: bool = True,
                 packing: dem.Packing | None = None, log: Callable[[str], Any] = print,
                 argv: list[str] | None = None, model_from: str | os.PathLike | None = None) -> dict:
    """Run the model and/or the DEM of ``sc`` into ``out`` and compare them.

    ``only`` "model" or "dem" runs one side (a scenario without ``[dem]``
    needs ``only="model"``, :func:`check_sides`); a DEM run directory that exists
    is refused (before anything is written) unless ``resume`` (continue it)
    or ``overwrite``; ``packing`` a :class:`dem.Packing` to reuse.  The model
    runs first, unless ``sc.calibrate``: then the DEM runs first, the
    calibrated inputs (:func:`compare.calibrate_model` on its first
    snapshot) are written to ``compare/calibration.csv`` and the model runs
    with them (``only="model"`` calibrates from the DEM run already in
    ``out/dem``).  With ``sc.moduli`` the DEM's small-strain moduli
    (:func:`dem.strain_probe` on the run's packing, against the model's
    tangent by :func:`compare.compare_moduli`) go to ``compare/moduli.json``
    after the DEM.  With ``resume``, a complete model (``model/result.json``)
    computed from the same model tables (:func:`model_sha256`, kept in
    status.json) is reused, not recomputed.  ``model_from`` a completed run
    directory (one of ``only="model"`` will do) whose model was computed from
    the same model tables as ``sc`` (:func:`model_sha256`; ValueError, before
    anything is written, otherwise): its ``model/`` is copied to
    ``out/model`` instead of computing the model.  ``log`` lines also go to
    ``out/run.log`` with their UTC time.  ``out/status.json`` records the
    provenance (:func:`compare.workbench._provenance.provenance` of
    ``argv``, ``ended_utc`` at the end), the state
    (:data:`RUN_STATES`) and the phase (model, dem, calibrate, moduli,
    compare): "interrupted" on KeyboardInterrupt (and SIGTERM raised as
    one), "failed" with the message on an error, "completed" at the end.
    A model with DEM-informed closures (``ModelParams.closures``) is run a
    second time with every closure off (the paper's model, same inputs) into
    ``out/reference``, and the comparison scores both on the DEM's path.
    Returns {"model": BiaxialResult or None, "dem": Run or None,
    "comparison": Comparison or None, "reference": BiaxialResult or None}.
    """
    if only not in (None, "model", "dem"):
        raise ValueError(f"only = {only!r}; expected None, 'model' or 'dem'")
    check_sides(sc, only)
    out = Path(out)
    d = out / "dem"
    if (only in (None, "dem") and sc.dem is not None and d.is_dir() and any(d.iterdir())
            and not (resume or overwrite)):
        raise FileExistsError(f"{d}: run directory exists and is not empty "
                              "(use --resume or --overwrite)")
    if only == "model" and sc.calibrate and not (d / "history.csv").is_file():
        raise ValueError(f"{sc.path or sc.name}: [compare] calibrate needs the DEM's first "
                         f"snapshot, and {d} holds no DEM run: run the DEM first (--only dem)")
    if model_from is not None:
        _check_model_from(Path(model_from), sc)
    previous = _read_status(out / "status.json")  # an unreadable one: refused here
    out.mkdir(parents=True, exist_ok=True)
    target = out / "scenario.toml"
    if sc.path is None:
        target.write_text(dump_scenario(sc.tables))
    elif sc.path.resolve() != target.resolve():
        shutil.copyfile(sc.path, target)
    res: dict[str, Any] = {"model": None, "dem": None, "comparison": None, "reference": None}
    phase = "model"
    base = {"only": only, "model_sha256": previous.get("model_sha256"),
            **provenance(target, argv)}
    run_log(out, _quiet)(f"started: {base['command']}")
    log = run_log(out, log)

    def start(name):
        nonlocal phase
        phase = name
        _write_status(out, "running", phase=phase, **base)

    def run_reference(params):
        """The paper's model with the same inputs, for a model with closures."""
        ref = out / "reference"
        if not params.closures:
            shutil.rmtree(ref, ignore_errors=True)  # not a stale one of an earlier scenario
            return
        if resume and (ref / "result.json").is_file() and base["model_sha256"] == model_sha256(sc):
            res["reference"] = continuum.BiaxialResult.load(ref)
            return
        start("reference")
        res["reference"] = continuum.biaxial_from_scenario(params.without_closures(), sc.biaxial,
                                                           progress=progress)
        res["reference"].save(ref)
        log(f"reference: wrote {ref} (the paper's model: {', '.join(params.closures)} off)")

    def run_model(params):
        if (resume and (out / "model" / "result.json").is_file()
                and base["model_sha256"] == model_sha256(sc)):
            start("model")
            res["model"] = continuum.BiaxialResult.load(out / "model")
            log(f"model: reused {out / 'model'} (complete, and the scenario's model tables "
                "are unchanged)")
            run_reference(params)
            return
        base["model_sha256"] = None  # until the new result is saved
        start("model")
        if model_from is not None:
            shutil.copytree(Path(model_from) / "model", out / "model", dirs_exist_ok=True)
            res["model"] = continuum.BiaxialResult.load(out / "model")
            base["model_sha256"] = model_sha256(sc)
            log(f"model: copied {Path(model_from) / 'model'} (the same model tables)")
            run_reference(params)
            return
        res["model"] = continuum.biaxial_from_scenario(params, sc.biaxial, progress=progress)
        res["model"].save(out / "model")
        continuum.paper_figures(res["model"], out / "model" / "figures")
        log(f"model: wrote {out / 'model'}")
        run_reference(params)
        base["model_sha256"] = model_sha256(sc)

    def run_dem():
        start("dem")
        assert sc.dem is not None               # check_sides refused a run without [dem]
        res["dem"] = cached_run(dem.run_biaxial(sc.dem, d, progress=progress, resume=resume,
                                                overwrite=overwrite, packing=packing))
        log(f"DEM: wrote {d} ({res['dem'].n_snapshots} snapshots)")
        if sc.moduli:
            start("moduli")
            _moduli(out, sc.dem, d)
            log(f"moduli: wrote {out / 'compare' / 'moduli.json'}")

    try:
        start(phase)
        if not sc.calibrate:
            if only in (None, "model"):
                run_model(sc.params)
            if only in (None, "dem"):
                run_dem()
        else:
            if only in (None, "dem"):
                run_dem()
            if only in (None, "model"):
                start("calibrate")
                run = res["dem"] if res["dem"] is not None else cached_run(dem.load_run(d))
                params = _calibrate(out, sc, run)
                log(f"calibration: wrote {out / 'compare' / 'calibration.csv'}")
                run_model(params)
        if res["model"] is not None and res["dem"] is not None:
            start("compare")
            res["comparison"] = _compare(out, res["model"], res["dem"], sc, progress, prov=base,
                                         reference=res["reference"])
            log(f"comparison: wrote {out / 'compare'}")
    except KeyboardInterrupt as exc:
        _write_status(out, "interrupted", phase=phase, message=repr(exc), **base,
                      ended_utc=utc_now())
        raise
    except BaseException as exc:
        _write_status(out, "failed", phase=phase, message=f"{type(exc).__name__}: {exc}",
                      **base, ended_utc=utc_now())
        raise
    _write_status(out, "completed", **base, ended_utc=utc_now())
    return res


def _check_model_from(src: Path, sc: Scenario) -> None:
    """Refuse ``model_from`` = ``src`` unless it is a completed run whose
    model was computed from the model tables of ``sc``."""
    st = _read_status(src / "status.json")
    if st.get("state") != "completed" or not (src / "model" / "result.json").is_file():
        raise ValueError(f"{src}: no completed model run to copy the model from "
                         f"(state {st.get('state')!r})")
    if st.get("model_sha256") != model_sha256(sc):
        raise ValueError(f"{src}: its model was computed from other model tables than "
                         f"{sc.path or sc.name}'s ({', '.join(MODEL_TABLES)}"
                         f"{', dem, compare: calibrated' if sc.calibrate else ''})")


def _calibrate(out: Path, sc: Scenario, run) -> continuum.ModelParams:
    """The model's inputs of ``sc`` with ``sc.calibrate`` measured on the
    DEM's first snapshot; the table to ``out/compare/calibration.csv``."""
    cal = calibrate_model(sc.params, run.snapshot(0), sc.calibrate,
                          next_snapshot=run.snapshot(1) if run.n_snapshots > 1 else None)
    (out / "compare").mkdir(parents=True, exist_ok=True)
    cal.table.to_csv(out / "compare" / "calibration.csv", index=False)
    return cal.params


def _moduli(out: Path, config, d: Path) -> None:
    """``out/compare/moduli.json``: the strain probe of the run's packing
    (``probe``, :class:`dem.ProbeResult`) against the model's tangent at the
    probe's state (``comparison``, :class:`compare.ModuliComparison`)."""
    r = dem.strain_probe(dem.load_packing(d / "packing.npz"), config)
    c = compare_moduli(r.K, r.G, K_se=r.K_se, G_se=r.G_se, kn=config.kn, kt=config.kt,
                       R=config.radius, nu=r.nu, f_initial=r.fn_mean, mu=config.mu,
                       Z=r.Z, Z_mech=r.Z_mech)
    both = {"comparison": c.to_dict(), "probe": r.to_dict()}
    dem.atomic_write_text(out / "compare" / "moduli.json", dem.strict_json(both, indent=2))


def _compare(out: Path, model, run, sc: Scenario | None, progress: bool = False,
             partial: str | None = None, prov: dict | None = None,
             reference=None) -> Comparison:
    """compare_runs into ``out/compare`` and the report; with the scenario,
    ``model_inputs.csv`` (the inputs and their sources); the calibration
    and moduli files of the run directory, if present, enter the report,
    and ``prov`` (:func:`compare.workbench._provenance.provenance`) its header;
    ``reference`` the paper's model beside a model with closures."""
    run = cached_run(run)  # each snapshot read once by the comparison and the report
    with _phase_bar(progress, ["measures and scores", "report"], "comparison") as done:
        c = compare_runs(run, model, sc.tolerances if sc else {},
                         forces_paired=sc is not None and "f_initial" in sc.calibrate,
                         reference=reference)
        c.save(out / "compare")
        inputs = None
        if sc is not None:
            cal = out / "compare" / "calibration.csv"
            inputs = model_inputs(sc, model.params,
                                  pd.read_csv(cal) if cal.is_file() else None)
            inputs.to_csv(out / "compare" / "model_inputs.csv", index=False)
        mod = out / "compare" / "moduli.json"
        moduli = json.loads(mod.read_text()) if mod.is_file() else None
        done()
        report = write_report(out / "compare" / "report.html", c, run, model, inputs=inputs,
                              moduli=moduli, provenance=prov,
                              figure_files=sc.figure_files if sc else FIGURE_FORMATS)
        if partial:
            _mark_partial(report, partial)
        done()
    return c


def _mark_partial(report: Path, text: str) -> None:
    """Put a PARTIAL banner at the top of a written report."""
    page = report.read_text(encoding="utf-8")
    banner = f'<p class="warn" id="partial"><b>PARTIAL</b>: {html.escape(text)}</p>'
    dem.atomic_write_text(report, page.replace("<body>", "<body>" + banner, 1))


def partial_text(state: dict) -> str:
    """What a PARTIAL report or score table says of a run that is not completed."""
    strain = state.get("axial_strain")
    reached = f"{100 * strain:.2f} %" if strain is not None else "none"
    # "running" here is a run killed (SIGKILL, a crash of the machine) or still going
    failed = "failed" in (state["state"], state.get("dem_state"))
    return (f"the run is incomplete ({'failed' if failed else 'interrupted'}); "
            f"the DEM reached an axial strain of {reached} ({state['n_snapshots']} snapshots)")


def compare_dir(out: str | os.PathLike, partial: bool = False, progress: bool = False,
                argv: list[str] | None = None) -> Comparison:
    """Compare ``out/dem`` with ``out/model`` again (tolerances from
    ``out/scenario.toml`` if present) and rewrite ``out/compare``.

    A DEM run that is not completed (interrupted, killed, failed) is refused
    with ValueError naming its state and the resume command, unless
    ``partial``: then the report's banner says PARTIAL with the strain reached.
    The report's header holds the provenance of this comparison (``argv``).
    """
    out = Path(out)
    state = run_state(out)
    dem_done = state["dem_state"] in ("completed", None)  # None: load_run names what is missing
    if not dem_done and not partial:
        raise ValueError(not_completed(out, state))
    sc = load_scenario(out / "scenario.toml") if (out / "scenario.toml").is_file() else None
    model = continuum.BiaxialResult.load(out / "model")
    ref = out / "reference"
    reference = continuum.BiaxialResult.load(ref) if (ref / "result.json").is_file() else None
    run = dem.load_run(out / "dem")
    scenario = out / "scenario.toml"
    prov = provenance(scenario if scenario.is_file() else None, argv)
    c = _compare(out, model, run, sc, progress, partial=None if dem_done else partial_text(state),
                 prov=prov, reference=reference)
    if dem_done and state["state"] != "completed":
        kept = {k: v for k, v in _read_status(out / "status.json").items()
                if k not in ("state", "phase", "message", "ended_utc")}
        _write_status(out, "completed", **kept, ended_utc=utc_now())
    return c


def not_completed(out, state: dict) -> str:
    """The refusal for a run that is not completed: its state, the resume
    command and ``--partial``."""
    kill = " (killed, or still running)" if state["state"] == "running" else ""
    return (f"{out}: the run is {state['state']}{kill}, DEM {state.get('dem_state')}; "
            f"resume with: {resume_command(out, state.get('only'))}; "
            "or add --partial to use what is there")


def _variant_name(base: str, combo: dict) -> str:
    tag = ",".join(f"{k}={v}" for k, v in combo.items())
    return f"{base}[{tag}]"


def _variants(sc: Scenario, grid: dict) -> list[tuple[str, dict, Scenario]]:
    """(directory name, {param: value}, Scenario) per grid point, validated."""
    for key in grid:
        table, _, field = key.partition(".")
        if not field or table not in SCENARIO_TABLES:
            raise ValueError(f"parameter {key!r}: expected TABLE.KEY with TABLE one of "
                             f"{', '.join(SCENARIO_TABLES)}")
        if not grid[key]:
            raise ValueError(f"parameter {key!r} has no values")
    out = []
    keys = list(grid)
    for k, values in enumerate(itertools.product(*(grid[key] for key in keys))):
        combo = dict(zip(keys, values))
        tables = copy.deepcopy(sc.tables)
        for key, v in combo.items():
            table, _, field = key.partition(".")
            tables.setdefault(table, {})[field] = v
        name = _variant_name(sc.name, combo)
        out.append((f"{k:03d}", combo, scenario_from_dict(tables, name=name,
                                                          description=sc.description)))
    return out


def model_summary(result) -> dict:
    """The model's results of one run (a :class:`continuum.BiaxialResult`)
    as the ``model_<key>`` columns of sweep.csv (:data:`MODEL_SUMMARY_KEYS`):
    over the homogeneous stage (the history, to the onset of the band
    followed) the peak q/p = (σ11 − σ22)/(−σ11 − σ22) and its axial strain
    −ε22, and the last increment's; the first bifurcation (found, −ε22,
    critical angle θ from x1 in degrees); the band followed (its angle, the
    onset's −ε22 and ν − ν0); the band stage's end (band shear Γ, thickness
    in particle diameters, why it stopped).  NaN (or "") for what the run
    does not have."""
    h, b = result.history, result.bifurcation or {}
    q = q_over_p(h["sigma11"], h["sigma22"])  # the history starts at the isotropic state
    e = 0.0 - h["eps22"].to_numpy(dtype=float)
    k = int(np.argmax(q))

    def get(key, scale=1.0):
        v = b.get(key)
        return float("nan") if v is None else scale * float(v) + 0.0
    out = {"peak_q_over_p": float(q[k]), "peak_axial_strain": float(e[k]),
           "last_q_over_p": float(q[-1]), "last_axial_strain": float(e[-1]),
           "bifurcation_found": bool(b.get("found", False)),
           "bifurcation_axial_strain": get("eps22", -1.0),
           "bifurcation_angle_deg": get("theta_deg"), "band_angle_deg": get("band_angle_deg"),
           "onset_axial_strain": get("onset_eps22", -1.0), "onset_delta_nu": get("onset_delta_nu"),
           "band_shear_final": get("band_shear_final"),
           "thickness_final_d": get("thickness_final_d"),
           "band_stop_reason": str(b.get("band_stop_reason", ""))}
    return {f"model_{key}": out[key] for key in MODEL_SUMMARY_KEYS}


def _sweep_one(tables: dict, name: str, out: str, only, packing_path) -> tuple[pd.DataFrame, dict]:
    """Worker: one variant; its score rows (empty without a comparison) and
    the model's results (:func:`model_summary`; empty without the model)."""
    sc = scenario_from_dict(tables, name=name)
    packing = dem.load_packing(packing_path) if packing_path else None
    res = run_scenario(sc, out, only=only, overwrite=True, progress=False, packing=packing,
                       log=_quiet)
    c, model = res["comparison"], res.get("model")
    dem_summary = {f"dem_{k}": v for k, v in c.summary().items()} if c is not None else {}
    return (c.scores if c is not None else pd.DataFrame(),
            {**(model_summary(model) if model is not None else {}), **dem_summary})


def _make_packing(config, path: str) -> str:
    """Worker: the packing of ``config`` saved at ``path``."""
    dem.make_packing(config, path=path)
    return path


def sweep(sc: Scenario, grid: dict, out: str | os.PathLike, jobs: int = 1, only: str | None = None,
          progress: bool = True, dask: str | None = None) -> pd.DataFrame:
    """Run every combination of ``grid`` ({"TABLE.KEY": [values]}) of ``sc``.

    Variants go to ``out/<index>/`` (each a run directory with its own
    scenario.toml), ``jobs`` at a time in separate processes, or on a Dask
    cluster: ``dask`` "local" (a LocalCluster of ``jobs`` workers on this
    machine) or a scheduler address such as "tcp://10.0.0.5:8786" (the
    workers must see ``out`` at the same path and have this package
    installed).  DEM packings are made first, once per distinct
    :meth:`dem.BiaxialConfig.packing_key` (in ``out/packings/``), and shared.
    A variant that fails (or whose packing failed, or whose worker process
    dies: :mod:`compare.workbench._tasks`) is recorded with its message and
    the others go on.  Writes and returns ``out/sweep.csv``: one
    row per variant and score (variant, status, the swept parameters, then
    the :data:`compare.SCORE_COLUMNS` and the model's results,
    :func:`model_summary`, on every row of a variant that ran the model); a
    failed variant, or one without a comparison, has one row with its status
    (and the model's results if it ran the model); the same table whichever
    executor ran it.  Then ``out/sweep.png`` and ``out/sweep.svg``: the
    scores and measures of sweep.csv against each swept parameter
    (:func:`compare.report.fig_sweep`).
    """
    check_sides(sc, only)
    out = Path(out)
    variants = _variants(sc, grid)  # every variant is validated before any run
    keys = {tag: json.dumps(v.dem.packing_key(), sort_keys=True) if v.dem is not None else None
            for tag, _, v in variants}
    with executor(jobs, dask) as tasks:
        out.mkdir(parents=True, exist_ok=True)
        packings: dict[str | None, str] = {}        # packing key -> path
        packing_failed: dict[str | None, str] = {}  # packing key -> status of its variants
        if only in (None, "dem"):
            made: dict[str | None, Any] = {}          # packing key -> future
            for tag, _, v in variants:
                if keys[tag] is not None and keys[tag] not in made:
                    path = out / "packings" / f"packing_{len(made):03d}.npz"
                    path.parent.mkdir(exist_ok=True)
                    made[keys[tag]] = tasks.submit(_make_packing, v.dem, str(path))
            for key, fut in tqdm(made.items(), desc="packings", disable=not progress):
                try:
                    packings[key] = tasks.result(fut)
                except Exception as err:  # recorded for the variants that need it
                    packing_failed[key] = f"{failure(err)} (packing)"
        futures = []
        for tag, combo, v in variants:
            fut = (None if keys[tag] in packing_failed else
                   tasks.submit(_sweep_one, v.tables, v.name, str(out / tag), only,
                          packings.get(keys[tag])))
            futures.append((tag, combo, fut))
        rows = []
        for tag, combo, fut in tqdm(futures, desc="sweep", disable=not progress):
            model = {}
            if fut is None:
                scores, status = pd.DataFrame(), packing_failed[keys[tag]]
            else:
                try:
                    (scores, model), status = tasks.result(fut), "ok"
                except Exception as err:  # one failed variant must not lose the others
                    scores, status = pd.DataFrame(), failure(err)
            head = {"variant": tag, "status": status, **combo}
            if len(scores):
                rows.append(scores.assign(**head, **model))
            else:
                rows.append(pd.DataFrame([{**head, **model}]))
    table = pd.concat(rows, ignore_index=True)
    lead = list(SWEEP_COLUMNS) + list(grid)
    table = table[lead + [c for c in table.columns if c not in lead]]
    table.to_csv(out / "sweep.csv", index=False)
    sweep_figure(table, list(grid), out)
    return table
