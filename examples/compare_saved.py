"""Saved runs compared from Python: a DEM run directory read with
:func:`dem.load_run`, a saved model result with
:meth:`continuum.BiaxialResult.load`, both passed to
:func:`compare.compare_runs`.

Shows the comparison redone from files alone, as ``mpdem report`` does but
from Python: q/p of the DEM and of the model (the same biaxial test) at
every DEM snapshot (``Comparison.path``), and the comparison written with
:meth:`compare.Comparison.save` (the files of a run's ``compare/``).  The
block between the README markers is README.md's "Comparing saved runs"
(tests/test_examples.py checks that it is the same code).

RUN_DIR is any directory with ``dem/`` and ``model/``: one of ``mpdem run``
(``runs/quick``) or of ``examples/compare_runs.py`` (the default,
``runs/example-compare``; run that first).  Run it with the packages
installed (``python -m pip install -e .``; from a checkout without
installing, ``PYTHONPATH=.`` in its root), a few seconds for that example's
run on a 2-core machine:

    python examples/compare_saved.py [RUN_DIR]

RUN_DIR gets ``compare-again/``.
"""

import sys
from pathlib import Path

import compare
import continuum
import dem


def main(run_dir: Path) -> None:
    # README begin
    run = dem.load_run(run_dir / "dem")                      # dem.Run: config, history, snapshots
    model = continuum.BiaxialResult.load(run_dir / "model")  # the model's saved result
    c = compare.compare_runs(run, model)                     # default tolerances; a scenario's:
    # compare.compare_runs(run, model, compare.load_scenario(run_dir / "scenario.toml").tolerances)
    for _, row in c.path.iterrows():                         # both sides at every DEM snapshot
        print(f"-eps22 = {-row['eps22_boundary'] + 0.0:.4f}: q/p DEM {row['q_over_p_dem']:.4f}, "
              f"model (same test) {row['q_over_p_model_test']:.4f}")
    c.save(run_dir / "compare-again")                        # the files of a run's compare/
    # README end


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("runs") / "example-compare")
