"""Two runs compared from Python: a DEM run and a model run, paired and
scored by :func:`compare.compare_runs`, and the HTML report written.

Shows the same measures computed on both sides: the DEM (250 disks to
0.4 % axial strain, the DEM side of the shipped scenario ``paper``) and the
model of that scenario (its band stage cut at band-centre shear 0.02),
compared at the snapshots of the DEM (``path``: q/p, Z, fabric, forces,
void fractions at equal strain; ``path_scores``: the RMS z before and after
the DEM's peak), in stages (``scores``), and the whole written to
``report.html`` by :func:`compare.write_report`.  So little strain does not
localise: stages 2 and 3 are not reached by the DEM and are not scored.

Run it with the packages installed (``python -m pip install -e .``; from a
checkout without installing, ``PYTHONPATH=.`` in its root), about 25 s on
a 2-core machine:

    python examples/compare_runs.py [OUT_DIR]

OUT_DIR (default ``runs/example-compare``) gets ``dem/``, ``model/`` (the
model's result, :meth:`continuum.BiaxialResult.save`), ``report.html`` and
its figures (``figures/``, PNG and SVG); ``examples/compare_saved.py``
compares the saved ``dem/`` and ``model/`` again.
"""

import dataclasses
import sys
from pathlib import Path

import compare
import continuum
import dem


def main(out: Path) -> None:
    sc = compare.load_scenario("paper")
    cfg = dataclasses.replace(sc.dem, n_particles=250, axial_strain_max=0.004,
                              output_every=0.001, hold_steps=200)
    run = dem.run_biaxial(cfg, out / "dem", progress=False, overwrite=True)
    model = continuum.biaxial_from_scenario(sc.params, dict(sc.biaxial, max_band_shear=0.02))
    model.save(out / "model")
    c = compare.compare_runs(run, model, sc.tolerances)
    page = compare.write_report(out / "report.html", c, run, model)
    p = c.path
    print(f"DEM snapshots compared: {len(p)}; stages not reached: {list(c.pairing.unreached)}")
    for _, row in p.iterrows():
        print(f"-eps22 = {-row['eps22_boundary'] + 0.0:.4f}: q/p DEM {row['q_over_p_dem']:.4f} "
              f"± {row['q_over_p_dem_se']:.4f}, model (same test) "
              f"{row['q_over_p_model_test']:.4f}, model (DEM's kinematics) "
              f"{row['q_over_p_model_kinematic']:.4f}")
    print(f"isotropic start: Z DEM {p['Z_dem'].iloc[0]:.4f}, model {p['Z_model_test'].iloc[0]:.4f}")
    passed = c.path_scores["passed"]
    print(f"path scores: {int((passed == True).sum())} passed, "  # noqa: E712 (None: not scored)
          f"{int((passed == False).sum())} failed, {int(passed.isna().sum())} not scored")
    print(f"report: {page}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("runs") / "example-compare")
