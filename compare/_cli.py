"""``mpdem``: the workbench's command line.

    mpdem list                            the shipped scenarios
    mpdem run SCENARIO [--out DIR] [--only model|dem] [--resume | --overwrite] [--quiet]
    mpdem report DIR                      compare DIR/dem with DIR/model again
    mpdem show DIR                        the score table of DIR/compare

``run`` writes a run directory (default ``runs/<scenario>``): ``model/`` (the
model's result and Figs 5–9, as ``python -m continuum``), ``dem/`` (the DEM
run directory of :func:`dem.run_biaxial`), ``compare/`` (stages, scores,
pairing and band of :func:`compare.compare_runs`, and ``report.html`` of
:func:`compare.write_report`) and a copy of the scenario.  A DEM run
that was interrupted continues with ``--resume``.  SCENARIO is a path or
the name of a shipped scenario.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import pandas as pd

import continuum
import dem

from ._report import write_report
from ._runner import Comparison, compare_runs
from ._scenario import SCENARIO_DIR, load_scenario, shipped_scenarios


def _scenario_path(name: str) -> Path:
    p = Path(name)
    if p.is_file():
        return p
    shipped = SCENARIO_DIR / f"{name}.toml"
    if shipped.is_file():
        return shipped
    names = [s.stem for s in shipped_scenarios()]
    raise FileNotFoundError(f"scenario {name!r} is neither a file nor a shipped scenario "
                            f"(shipped: {names})")


def _list(_args) -> int:
    for path in shipped_scenarios():
        s = load_scenario(path)
        sides = "model + DEM" if s.dem is not None else "model only"
        dem_n = f", N = {s.dem.n_particles}" if s.dem is not None else ""
        print(f"{s.name:16s} {sides}{dem_n}: {s.description}")
    return 0


def _compare(out: Path, model, run, tolerances: dict) -> Comparison:
    c = compare_runs(run, model, tolerances)
    c.save(out / "compare")
    write_report(out / "compare" / "report.html", c, run, model)
    return c


def _run(args) -> int:
    sc = load_scenario(_scenario_path(args.scenario))
    out = args.out or Path("runs") / sc.name
    d = out / "dem"
    if (args.only in (None, "dem") and sc.dem is not None and d.is_dir() and any(d.iterdir())
            and not (args.resume or args.overwrite)):  # refuse before anything is written
        raise FileExistsError(f"{d}: run directory exists and is not empty "
                              "(use --resume or --overwrite)")
    out.mkdir(parents=True, exist_ok=True)
    if sc.path.resolve() != (out / "scenario.toml").resolve():
        shutil.copyfile(sc.path, out / "scenario.toml")
    model = run = None
    if args.only in (None, "model"):
        model = continuum.biaxial_from_scenario(sc.params, sc.biaxial)
        model.save(out / "model")
        continuum.paper_figures(model, out / "model" / "figures")
        print(f"model: wrote {out / 'model'}")
    if args.only in (None, "dem"):
        if sc.dem is None:
            print(f"scenario {sc.name} has no [dem] table: DEM skipped", file=sys.stderr)
        else:
            run = dem.run_biaxial(sc.dem, out / "dem", progress=not args.quiet,
                                  resume=args.resume, overwrite=args.overwrite)
            print(f"DEM: wrote {out / 'dem'} ({run.n_snapshots} snapshots)")
    if model is not None and run is not None:
        c = _compare(out, model, run, sc.tolerances)
        _print_scores(c.scores)
        print(f"comparison: wrote {out / 'compare'}")
    return 0


def _report(args) -> int:
    out = args.dir
    sc = load_scenario(out / "scenario.toml") if (out / "scenario.toml").is_file() else None
    model = continuum.BiaxialResult.load(out / "model")
    run = dem.load_run(out / "dem")
    c = _compare(out, model, run, sc.tolerances if sc else {})
    _print_scores(c.scores)
    print(f"comparison: wrote {out / 'compare'}")
    return 0


def _print_scores(scores: pd.DataFrame) -> None:
    cols = ["stage", "measure", "unit", "dem", "model", "error", "tolerance", "z", "passed"]
    with pd.option_context("display.width", 160, "display.max_rows", 200, "display.precision", 4):
        print(scores[cols].to_string(index=False))


def _show(args) -> int:
    _print_scores(Comparison.load(args.dir / "compare").scores)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``mpdem`` console script; returns the exit status
    (2 with a one-line message for a bad scenario, a missing directory or
    an unreadable file)."""
    ap = argparse.ArgumentParser(prog="mpdem", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="the shipped scenarios").set_defaults(func=_list)
    r = sub.add_parser("run", help="run a paired scenario: model, DEM, comparison")
    r.add_argument("scenario", help="a scenario file or the name of a shipped one")
    r.add_argument("--out", type=Path, default=None, help="run directory (default runs/<name>)")
    r.add_argument("--only", choices=("model", "dem"), default=None, help="run one side only")
    r.add_argument("--resume", action="store_true", help="continue an interrupted DEM run")
    r.add_argument("--overwrite", action="store_true", help="replace an existing DEM run")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=_run)
    for name, func, text in (("report", _report, "compare DIR/dem with DIR/model again"),
                             ("show", _show, "print the score table of DIR/compare")):
        p = sub.add_parser(name, help=text)
        p.add_argument("dir", type=Path, help="a run directory written by mpdem run")
        p.set_defaults(func=func)
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except (OSError, ValueError) as err:  # FileNotFoundError, FileExistsError among them
        print(f"mpdem {args.command}: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
