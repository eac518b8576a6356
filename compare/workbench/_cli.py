"""``mpdem``: the workbench's command line.

    mpdem list                            the shipped scenarios
    mpdem init [NAME] [--out FILE] [--from SCENARIO] [--overwrite]
                                          a commented scenario template (every key)
    mpdem run SCENARIO [--out DIR] [--only model|dem] [--resume | --overwrite] [--quiet]
    mpdem report DIR [--partial]          compare DIR/dem with DIR/model again
    mpdem show DIR [--partial]            the score table of DIR/compare
    mpdem sweep SCENARIO --set TABLE.KEY=V1,V2 [--set ...] [--jobs N] [--dask ADDRESS]
                [--out DIR] [--only ...]
    mpdem ensemble SCENARIO --seeds K [--set TABLE.KEY=V ...] [--jobs N] [--dask ADDRESS]
                [--out DIR]               K seeds of the DEM, mean and 95 % intervals
    mpdem diff RUN_A RUN_B [--out DIR]    two runs' path measures side by side, B − A
    mpdem export RUN --format vtk|lammps|csv [--snapshots LIST] [--out DIR]
                                          the DEM snapshots for ParaView, OVITO or as CSV
    mpdem animate RUN [--field rotation|shear|force] [--snapshots LIST] --out FILE.gif|.mp4
                                          the DEM snapshots as an animation

``run`` writes a run directory (default ``runs/<scenario>``): ``model/`` (the
model's result and Figs 5–9, as ``python -m continuum``), ``dem/`` (the DEM
run directory of :func:`dem.run_biaxial`), ``compare/`` (stages, scores,
path, path scores, pairing and band of :func:`compare.compare_runs`, and
``report.html`` of :func:`compare.write_report`, whose path it prints),
``status.json`` (state and provenance), ``run.log`` (the terminal's lines,
time-stamped) and a copy of the scenario.  SCENARIO is a path or the name
of a shipped scenario.  ``init`` writes ``NAME.toml`` (or FILE): every key
of the five tables with its unit and meaning
(:func:`compare.workbench._scenario_keys.scenario_template`), at its
default or at the values of ``--from SCENARIO``; it refuses to replace an
existing file unless ``--overwrite``.  ``sweep`` runs the grid of the ``--set`` values
(``TABLE.KEY=V1,V2,...``: a TOML value is one value, so an array such as
``["png", "svg"]`` is the value of a list-valued key; otherwise a
comma-separated list, each item a TOML value or a bare word, a string) into ``DIR/<index>/`` and
writes ``DIR/sweep.csv`` and its figure ``DIR/sweep.png`` (and ``.svg``; default DIR:
``runs/<scenario>-sweep``).
``ensemble`` runs seeds 0 … K−1 of the DEM (``--set TABLE.KEY=V``: one value
each, read as ``sweep``'s) into ``DIR/seed_<k>/`` (resuming
the seeds not completed) and writes ``DIR/ensemble/`` (path, scores, band,
report; :func:`compare.ensemble`; default DIR: ``runs/<scenario>-ensemble``);
exit status 1 when a seed failed, each failed seed named in one line.
``diff`` prints and writes (``diff.csv``, ``diff_scores.csv``,
``diff_attribution.csv``, ``diff.png``; default DIR:
``RUN_B/compare/diff_vs_<name of A>``) :func:`compare.workbench._diff.diff_runs`.
``animate`` writes :func:`compare.animate`: one frame per snapshot, the
disks coloured by the field, the force chains over them.

Every input is checked before any work: a bad scenario, ``--set`` or
``--out``, or a missing run directory, gives one line on stderr and exit
status 2.  Ctrl-C (SIGINT) or SIGTERM during a command gives one line
saying what was kept and how to resume, and exit status 130 or 143; the
run's ``status.json`` says "interrupted".  ``report`` and ``show`` refuse a
run that is not completed (exit 2) unless ``--partial``.  ``run``, ``report``
and ``show`` end with one verdict line: how many path and stage scores
passed, failed and were not scored.  Output into a closed pipe (``| head``)
ends the command quietly.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import warnings
from pathlib import Path

import pandas as pd

import continuum
import dem

from ..pairing import Comparison
from ..report import (ANIMATE_FIELDS, animate, attribution_text, diff_png, format_ensemble_scores,
                      format_path_scores, format_scores)
from ._ensemble import ensemble
from ._export import FORMATS, export_run
from ._provenance import package_version, run_log, stdout_to_devnull
from ._scenario import load_scenario, shipped_scenarios
from ._scenario_keys import scenario_template
from ._set_option import set_grid, set_values
from ._diff import STRAIN_TOL, diff_runs
from ._runs import (compare_dir, not_completed, partial_text, resume_command, run_scenario,
                         run_state, sweep)

_EXAMPLES = """\
examples (times on a 2-core machine):
  mpdem list                      the shipped scenarios (instant)
  mpdem init mine --from quick    mine.toml: quick's values, every other key commented
  mpdem run quick                 like for like: model + 1000 spring-law disks, about 3 min
  mpdem run paper                 model + 4000 disks + comparison, about 15 min
  mpdem run paper --only model    the model alone, about 10 s
  mpdem run paper --resume        continue an interrupted run (from its last snapshot)
  mpdem show runs/paper           the score table again (instant)
  mpdem report runs/paper         recompute the comparison and report.html, about 10 s
  mpdem sweep quick --set material.mu=0.3,0.5 --jobs 2
                                  two variants (friction on both sides), two at a time
  mpdem sweep quick --set dem.seed=0,1,2,3 --dask tcp://scheduler:8786
                                  on a Dask cluster (pip install 'micropolar-dem[dask]')
  mpdem ensemble quick --seeds 5 --jobs 2
                                  five seeds, mean and 95 % intervals, two at a time
  mpdem diff runs/quick runs/quick-mu03
                                  two runs side by side, B − A (instant)
  mpdem export runs/quick --format vtk
                                  ParaView files (pip install 'micropolar-dem[export]'), about 2 s
  mpdem animate runs/quick --field rotation --out runs/quick/rotation.gif
                                  disk rotations and force chains, one frame per snapshot
"""

_HELP = {
    "list": ("the shipped scenarios", "  mpdem list                      instant\n"),
    "init": ("write a commented scenario template: every key with its unit and meaning",
             "  mpdem init mine                 mine.toml, every key at its default\n"
             "  mpdem init mine --from like-for-like\n"
             "                                  like-for-like's values, the other keys "
             "commented\n"
             "  mpdem init --from paper --out variants/paper-mu.toml\n"
             "                                  instant\n"),
    "run": ("run a paired scenario: model, DEM, comparison",
            "  mpdem run quick                 about 3 min (1000 disks, spring law, calibrated)\n"
            "  mpdem run different-materials   about 2 min (the paper's model vs a rigid DEM)\n"
            "  mpdem run paper                 about 15 min (4000 disks)\n"
            "  mpdem run paper --only model    about 10 s\n"
            "  mpdem run like-for-like         about 6 min (2000 disks, spring law, calibrated)\n"
            "  mpdem run my.toml --out runs/mine\n"
            "  mpdem run runs/mine/scenario.toml --out runs/mine --resume\n"
            "                                  continue after Ctrl-C, kill or a crash\n"),
    "report": ("compare DIR/dem with DIR/model again",
               "  mpdem report runs/quick         about 5 s (paper: about 10 s)\n"
               "  mpdem report runs/paper --partial\n"
               "                                  a run that is not completed, marked PARTIAL\n"),
    "show": ("print the score table of DIR/compare",
             "  mpdem show runs/quick           instant\n"),
    "sweep": ("run a grid of variants of a scenario",
              "  mpdem sweep quick --set material.mu=0.3,0.5 --jobs 2\n"
              "                                  2 variants, two at a time\n"
              "  mpdem sweep like-for-like --set material.mu=0.1,0.5 \\\n"
              "        --set dem.confining_pressure=8.65e5,8.65e4 --jobs 2\n"
              "                                  mu on both sides x kn/p = 46, 462: about 1 h\n"
              "  mpdem sweep paper --set model.mu=0.1,0.2 --only model\n"
              "                                  2 model runs, about 20 s\n"
              "  mpdem sweep quick --set 'compare.figure_files=[\"png\"],[\"png\", \"svg\"]'\n"
              "                                  a TOML array is one value: 2 variants, about 6 min\n"
              "  mpdem sweep quick --set dem.seed=0,1,2,3 --dask local --jobs 2\n"
              "  mpdem sweep quick --set dem.seed=0,1,2,3 --dask tcp://scheduler:8786\n"
              "                                  workers must see --out at the same path\n"),
    "ensemble": ("K paired runs differing in the DEM's seed: mean, spread, confidence intervals",
                 "  mpdem ensemble quick --seeds 3 --jobs 1\n"
                 "                                  3 seeds of 1000 disks, one at a time: about 8 min\n"
                 "  mpdem ensemble quick --seeds 3 --jobs 1\n"
                 "                                  again: the completed seeds are kept, the\n"
                 "                                  others resumed (about 6 s if all are completed)\n"
                 "  mpdem ensemble quick --seeds 5 --jobs 2\n"
                 "                                  5 seeds, two at a time\n"
                 "  mpdem ensemble like-for-like --seeds 3 --jobs 2\n"
                 "                                  2000 disks, calibrated: each seed its own model\n"
                 "  mpdem ensemble quick --seeds 8 --dask tcp://scheduler:8786\n"
                 "                                  workers must see --out at the same path\n"),
    "diff": ("two runs' path measures, scores and shares side by side, B − A",
             "  mpdem diff runs/quick runs/quick-mu03   instant\n"),
    "export": ("write a run's DEM snapshots for ParaView, OVITO or as CSV",
               "  mpdem export runs/quick --format vtk\n"
               "                                  ParaView: runs/quick/export/vtk/particles.pvd;\n"
               "                                  about 2 s for 1000 disks x 11 snapshots\n"
               "  mpdem export runs/quick --format lammps --snapshots 0:40:5\n"
               "                                  OVITO: runs/quick/export/lammps/particles.dump\n"
               "  mpdem export runs/quick/dem --format csv --snapshots 0,-1 --out flat\n"),
    "animate": ("a run's DEM snapshots as an animation: disks coloured by a field, force chains",
                "  mpdem animate runs/quick --out runs/quick/rotation.gif\n"
                "                                  θ_p since snapshot 0, every snapshot\n"
                "  mpdem animate runs/quick --field shear --snapshots 0:40:4 --out shear.gif\n"
                "                                  the local shear strain γ, every 4th snapshot\n"
                "  mpdem animate runs/quick --field force --out chains.mp4\n"
                "                                  force chains coloured by |f_n| (needs ffmpeg)\n"),
}


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C."""


def _on_term(signum, _frame):
    raise _Terminated(f"signal {signum}")


def _signal_name(exc: KeyboardInterrupt) -> signal.Signals:
    # dem.run_biaxial raises KeyboardInterrupt("signal 15") for SIGTERM itself
    term = isinstance(exc, _Terminated) or exc.args == (f"signal {int(signal.SIGTERM)}",)
    return signal.SIGTERM if term else signal.SIGINT


def _list(_args) -> int:
    paths = shipped_scenarios()
    width = max(len(p.stem) for p in paths)
    for path in paths:
        s = load_scenario(path)
        sides = "model + DEM" if s.dem is not None else "model only"
        dem_n = f", N = {s.dem.n_particles}" if s.dem is not None else ""
        print(f"{s.name:{width}s}  {sides}{dem_n}: {s.description}")
    return 0


def _init(args) -> int:
    source = load_scenario(args.source) if args.source is not None else None
    name = args.name or (source.name if source is not None else "scenario")
    out = args.out or Path(name if name.endswith(".toml") else f"{name}.toml")
    if out.is_dir():
        raise ValueError(f"--out {out}: is a directory; expected the name of a file to write")
    if out.exists() and not args.overwrite:
        raise FileExistsError(f"{out} exists; add --overwrite to replace it")
    if not out.parent.is_dir():
        raise ValueError(f"--out {out}: directory {out.parent} does not exist")
    out.write_text(scenario_template(source, Path(name).stem), encoding="utf-8")
    what = f"the values of {source.name}" if source is not None else "every key at its default"
    print(f"init: wrote {out} ({what}); run it with: mpdem run {out}")
    return 0


def _print_scores(c: Comparison, out=print) -> None:
    """The stage and path score tables as on the report page (angles in
    degrees, "—" for what is not available or not scored), to ``out``."""
    cols = ["stage", "measure", "unit", "dem", "model", "error", "tolerance", "z", "passed",
            "status"]
    with pd.option_context("display.width", 200, "display.max_rows", 200):
        out(format_scores(c.scores)[cols].to_string(index=False))
        if len(c.path_scores):
            out(format_path_scores(c.path_scores).to_string(index=False))
    if len(c.attribution.table):
        out("why (attribution ladder, compare/attribution.csv): "
            + " ".join(attribution_text(c.attribution.table, strains=(0.01,),
                                        alone=c.attribution.alone)))
    out(kinematics_line(c))
    out("Cosserat fields across the band (compare/cosserat.json): "
        + str(c.cosserat.line or c.cosserat.why or "not computed"))


def kinematics_line(c: Comparison) -> str:
    """The kinematic test of a comparison in one line (compare/kinematics.json)."""
    k = c.kinematics
    if not k.tests:
        return f"kinematic test (compare/kinematics.json): none ({k.why})"
    parts = [f"{t.label}: {t.why}" if t.why else
             f"{t.label}: slope measured/affine Δu_n {t.affinity_n:.2f} ± {t.affinity_n_se:.2f}, "
             f"Δu_t {t.affinity_t:.2f} ± {t.affinity_t_se:.2f}" for t in k.tests]
    return "kinematic test (compare/kinematics.json): " + "; ".join(parts)


def verdict_line(c: Comparison) -> str:
    """One line: how many path and stage scores passed, failed and were not
    scored (the ``passed`` column of the tables as printed)."""
    parts = []
    for what, table in (("path", format_path_scores(c.path_scores)),
                        ("stage", format_scores(c.scores))):
        n = table["passed"].value_counts()
        parts.append(f"{what} scores {n.get('pass', 0)} passed, {n.get('fail', 0)} failed, "
                     f"{len(table) - n.get('pass', 0) - n.get('fail', 0)} not scored")
    return "verdict: " + "; ".join(parts)


def _run_out(args, sc) -> Path:
    return args.out or Path("runs") / sc.name


def _run(args) -> int:
    sc = load_scenario(args.scenario)
    out = continuum.check_output_dir(_run_out(args, sc))
    res = run_scenario(sc, out, only=args.only, resume=args.resume, overwrite=args.overwrite,
                       progress=not args.quiet, argv=args.argv)
    c = res["comparison"]
    if c is not None:
        log = run_log(out, print)
        _print_scores(c, log)
        log(f"report: {Path(args.out or Path('runs') / sc.name) / 'compare' / 'report.html'}")
        log(verdict_line(c))
    return 0


def _report(args) -> int:
    c = compare_dir(args.dir, partial=args.partial, progress=True,
                    argv=args.argv)
    _print_scores(c)
    print(f"comparison: wrote {args.dir / 'compare'}; report: "
          f"{args.dir / 'compare' / 'report.html'}")
    print(verdict_line(c))
    return 0


def _show(args) -> int:
    state = run_state(args.dir)
    if state["state"] not in ("completed", "unknown"):  # unknown: Comparison.load names it
        if not args.partial:
            raise ValueError(not_completed(args.dir, state))
        print(f"PARTIAL: {partial_text(state)}")
    c = Comparison.load(args.dir / "compare")
    _print_scores(c)
    print(verdict_line(c))
    return 0


def _sweep_out(args, sc) -> Path:
    return args.out or Path("runs") / f"{sc.name}-sweep"


def _sweep(args) -> int:
    sc = load_scenario(args.scenario)
    out = continuum.check_output_dir(_sweep_out(args, sc))
    table = sweep(sc, set_grid(args.set), out, jobs=args.jobs, only=args.only,
                  progress=not args.quiet, dask=args.dask)
    status = table.drop_duplicates("variant")
    failed = status[status["status"] != "ok"]
    print(f"sweep: {len(status)} variants, {len(failed)} failed; wrote {out / 'sweep.csv'} "
          "and its figure sweep.png, sweep.svg")
    for _, r in failed.iterrows():
        print(f"  variant {r['variant']}: {r['status']}", file=sys.stderr)
    return 0 if failed.empty else 1


def _ensemble_out(args, sc) -> Path:
    return args.out or Path("runs") / f"{sc.name}-ensemble"


def _ensemble(args) -> int:
    sc = load_scenario(args.scenario)
    out = continuum.check_output_dir(_ensemble_out(args, sc))
    ens = ensemble(sc, args.seeds, out, jobs=args.jobs, dask=args.dask,
                   settings=set_values(args.set or []), progress=not args.quiet,
                   argv=args.argv)
    log = run_log(out, print)
    if ens.files:
        with pd.option_context("display.width", 250, "display.max_rows", None,
                               "display.float_format", "{:.4g}".format):
            log("ensemble path scores (the mean over the seeds; verdict where the seeds agree)")
            log(format_ensemble_scores(ens.scores).to_string(index=False))
            log("the band of every seed (thickness in mean diameters d)")
            log(ens.band.to_string(index=False))
        log(f"report: {ens.files['report.html']}")
    log(f"ensemble: {len(ens.seeds)} seeds, {len(ens.completed)} completed, "
        f"{len(ens.failed)} failed; wrote {out / 'ensemble'}" if ens.files else
        f"ensemble: {len(ens.seeds)} seeds, {len(ens.completed)} completed, "
        f"{len(ens.failed)} failed; no ensemble tables (fewer than two seeds completed)")
    err = run_log(out, lambda text: print(text, file=sys.stderr))
    for k, msg in ens.failed.items():
        err(f"  seed {k}: {msg} (kept in {out / f'seed_{k}'}; run again to resume)")
    return 1 if ens.failed else 0


def _diff(args) -> int:
    d = diff_runs(args.run_a, args.run_b, strain_tol=args.strain_tol)
    out = d.save(args.out or args.run_b / "compare" / f"diff_vs_{d.name_a}")
    diff_png(d.path, d.name_a, d.name_b, out / "diff.png")
    with pd.option_context("display.width", 250, "display.max_rows", None,
                           "display.float_format", "{:.4g}".format):
        print(f"A = {args.run_a}, B = {args.run_b}: path measures at the common strains "
              f"(−ε22 within {d.strain_tol:g}), B − A")
        print(d.path.to_string(index=False))
        print("path scores (RMS z ≤ 1 passes)")
        print(d.scores.to_string(index=False))
        if len(d.attribution):
            print("attribution ladder: shares of the q/p gap at −ε22 ≈ 1 %")
            print(d.attribution.to_string(index=False))
    print(f"diff: wrote {out / 'diff.csv'} and {out / 'diff.png'}")
    return 0


def _export(args) -> int:
    try:
        files = export_run(args.run, args.format, snapshots=args.snapshots, out=args.out)
    except ModuleNotFoundError as err:  # pyevtk for --format vtk: the extra to install
        print(f"mpdem export: {err}", file=sys.stderr)
        return 2
    print(f"export: wrote {len(files)} files ({args.format}) to {files[0].parent}")
    return 0


def _animate(args) -> int:
    path = animate(args.run, args.out, field=args.field, snapshots=args.snapshots)
    print(f"animate: wrote {path} ({args.field})")
    return 0


def _kept(out: Path) -> str:
    """What an interrupted ``mpdem run`` left in ``out``."""
    parts = []
    if (out / "model" / "result.json").is_file():
        parts.append("model/ (complete)")
    try:
        st = run_state(out)
    except FileNotFoundError:
        return "nothing"
    if st["dem_state"] is not None:
        strain = st["axial_strain"]
        to = f" to axial strain {100 * strain:.2f} %" if strain is not None else ""
        parts.append(f"dem/ ({st['n_snapshots']} snapshots{to})")
    return ", ".join(parts) or "nothing computed yet"


def _say(args, line: str) -> None:
    """``line`` on stderr and, for ``mpdem run``, at the end of the run's
    run.log if it has one (a bad input creates none)."""
    print(line, file=sys.stderr)
    if args.command != "run":
        return
    try:
        out = _run_out(args, load_scenario(args.scenario))
    except (OSError, ValueError):
        return
    if (out / "run.log").is_file():
        run_log(out, lambda _text: None)(line)


def _interrupted(args, exc: KeyboardInterrupt) -> int:
    sig = _signal_name(exc)
    where = f"mpdem {args.command}: interrupted by {sig.name}"
    if args.command == "run":
        sc = load_scenario(args.scenario)
        out = _run_out(args, sc)
        _say(args, f"{where}; kept in {out}: {_kept(out)}; resume with: "
                   f"{resume_command(out, args.only)}")
    elif args.command == "ensemble":
        out = _ensemble_out(args, load_scenario(args.scenario))
        print(f"{where}; the completed seeds are kept in {out}/seed_<k>/, the others resume "
              "from their last snapshot: run the same command again", file=sys.stderr)
    elif args.command == "sweep":
        out = _sweep_out(args, load_scenario(args.scenario))
        print(f"{where}; the finished variants are kept in {out}/<index>/, sweep.csv is not "
              "written; run the sweep again to redo it", file=sys.stderr)
    else:
        print(f"{where}", file=sys.stderr)
    return 128 + int(sig)


def _parser() -> argparse.ArgumentParser:
    fmt = argparse.RawDescriptionHelpFormatter
    ap = argparse.ArgumentParser(prog="mpdem", description=__doc__.splitlines()[0],
                                 epilog=_EXAMPLES, formatter_class=fmt)
    ap.add_argument("--version", action="version", version=f"mpdem {package_version()}")
    sub = ap.add_subparsers(dest="command", required=True)

    def command(name):
        text, examples = _HELP[name]
        return sub.add_parser(name, help=text, description=text, formatter_class=fmt,
                              epilog="examples (times on a 2-core machine):\n" + examples)

    command("list").set_defaults(func=_list)
    i = command("init")
    i.add_argument("name", nargs="?", default=None,
                   help="the scenario's name: the file NAME.toml (default: the --from "
                        "scenario's name, else 'scenario')")
    i.add_argument("--out", type=Path, default=None, metavar="FILE",
                   help="the file to write (NAME.toml)")
    i.add_argument("--from", dest="source", default=None, metavar="SCENARIO",
                   help="start from the values of this scenario (a file or a shipped name)")
    i.add_argument("--overwrite", action="store_true", help="replace an existing file")
    i.set_defaults(func=_init)
    r = command("run")
    r.add_argument("--resume", action="store_true",
                   help="continue an interrupted DEM run from its last snapshot")
    r.add_argument("--overwrite", action="store_true", help="replace an existing DEM run")
    r.set_defaults(func=_run)
    w = command("sweep")
    w.add_argument("--set", action="append", required=True, metavar="TABLE.KEY=V1,V2",
                   help="values of one parameter (repeat for a grid): one TOML value (an "
                        "array, 'compare.figure_files=[\"png\", \"svg\"]', is one value) "
                        "or a comma-separated list of TOML values or bare words (strings)")
    w.set_defaults(func=_sweep)
    e = command("ensemble")
    e.add_argument("--seeds", type=int, required=True, metavar="K",
                   help="the number of seeds: dem.seed = 0 … K−1 (K >= 2)")
    e.add_argument("--set", action="append", default=None, metavar="TABLE.KEY=V",
                   help="a value of one parameter for every seed (repeat for more): a TOML "
                        "value (an array is one value) or a bare word (a string)")
    e.set_defaults(func=_ensemble)
    for p, what in ((w, "variants"), (e, "seeds")):
        p.add_argument("--jobs", type=int, default=1,
                       help=f"{what} run at a time (default 1; with --dask local, its workers)")
        p.add_argument("--dask", metavar="ADDRESS", default=None,
                       help=f"run the {what} on the Dask scheduler at ADDRESS "
                            "(tcp://host:8786), or 'local' for a LocalCluster here")
    for p, default in ((r, "runs/<name>"), (w, "runs/<name>-sweep"),
                       (e, "runs/<name>-ensemble")):
        p.add_argument("scenario", help="a scenario file or the name of a shipped one")
        p.add_argument("--out", type=Path, default=None, help=f"output directory ({default})")
        if p is not e:
            p.add_argument("--only", choices=("model", "dem"), default=None,
                           help="run one side only")
        p.add_argument("--quiet", action="store_true", help="no progress bars")
    for name, func in (("report", _report), ("show", _show)):
        p = command(name)
        p.add_argument("dir", type=Path, help="a run directory written by mpdem run")
        p.add_argument("--partial", action="store_true",
                       help="accept a run that is not completed (the report says PARTIAL)")
        p.set_defaults(func=func)
    d = command("diff")
    d.add_argument("run_a", type=Path, help="run directory A (written by mpdem run)")
    d.add_argument("run_b", type=Path, help="run directory B; differences are B − A")
    d.add_argument("--out", type=Path, default=None,
                   help="output directory (RUN_B/compare/diff_vs_<name of A>)")
    d.add_argument("--strain-tol", type=float, default=STRAIN_TOL,
                   help=f"largest |Δ(−ε22)| of a matched pair of snapshots ({STRAIN_TOL:g})")
    d.set_defaults(func=_diff)
    x = command("export")
    x.add_argument("run", type=Path, help="a run directory of mpdem run, or its dem/")
    x.add_argument("--format", required=True, choices=FORMATS,
                   help="vtk (ParaView .vtp/.pvd; pip install 'micropolar-dem[export]'), "
                        "lammps (a LAMMPS dump, OVITO) or csv")
    def snapshots_option(p):
        p.add_argument("--snapshots", default=None, metavar="LIST",
                       help="indices and ranges START:STOP[:STEP], e.g. 0,5,10 or 0:40:5 "
                            "(Python's slices: STOP excluded; default all; a leading minus as "
                            "--snapshots=-5:)")

    snapshots_option(x)
    x.add_argument("--out", type=Path, default=None, help="output directory (RUN/export/<format>)")
    x.set_defaults(func=_export)
    a = command("animate")
    a.add_argument("run", type=Path, help="a run directory of mpdem run, or its dem/")
    a.add_argument("--field", default="rotation", metavar="|".join(ANIMATE_FIELDS),
                   help="what colours the disks: rotation (θ_p since snapshot 0, rad), shear "
                        "(local shear strain γ since snapshot 0) or force (the force chains "
                        "coloured by |f_n|, N); default rotation")
    snapshots_option(a)
    a.add_argument("--out", type=Path, required=True, metavar="FILE.gif|FILE.mp4",
                   help="the animation (.gif through Pillow; .mp4 needs ffmpeg)")
    a.set_defaults(func=_animate)
    return ap


def _show_warning(command: str):
    """``warnings.showwarning`` of mpdem: a :class:`dem.RenamedWarning` (an
    older file's field names) as one line ``mpdem <command>: <message>`` on
    stderr, any other warning as Python shows it."""
    default = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, dem.RenamedWarning):
            print(f"mpdem {command}: {message}", file=sys.stderr)
        else:
            default(message, category, filename, lineno, file, line)
    return show


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``mpdem`` console script; returns the exit status
    (2 with a one-line message for a bad scenario, ``--set`` or ``--out``, a
    missing or unfinished run directory, an unreadable file; 1 when variants
    of a sweep or seeds of an ensemble failed; 130/143 after SIGINT/SIGTERM; 141, silently, when
    stdout is a pipe closed by its reader)."""
    args = _parser().parse_args(argv)
    args.argv = None if argv is None else ["mpdem", *argv]  # the command recorded in a run
    old = None
    if threading.current_thread() is threading.main_thread():
        old = signal.signal(signal.SIGTERM, _on_term)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning(args.command)
            status = args.func(args)
        sys.stdout.flush()  # a closed pipe raises here, not at the interpreter's exit
        return status
    except KeyboardInterrupt as exc:
        return _interrupted(args, exc)
    except BrokenPipeError:  # the reader of stdout has gone (| head): no more output
        stdout_to_devnull()  # nor at the exit's flush
        return 128 + int(signal.SIGPIPE)
    except (OSError, ValueError) as err:  # FileNotFoundError, FileExistsError among them
        _say(args, f"mpdem {args.command}: {err}")
        return 2
    finally:
        if old is not None:
            signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":
    sys.exit(main())
