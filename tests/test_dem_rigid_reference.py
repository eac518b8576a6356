"""The rigid contact law is what it was before the spring law
(tests/validation/rigid_31a1c5c/README.md): a 200-disk run of the same
configuration reproduces the reference history and last snapshot.

The reference files were written on another machine, so floating-point
values are compared with a tolerance, not bitwise: another CPU may round a
sum differently (the stress columns are sums over about 400 contact forces
by matrix products; numpy's and libm's kernels are chosen by CPU at run
time).  The tolerance is 1e-10 of each column's largest magnitude.  Why
that number: `python scripts/rigid_reference_ulp.py` perturbs every disk
position of the packing by one ulp and reruns the configuration; the
largest relative change of any column is then 2.0e-12 (disk angles;
kinetic energy 1.5e-12, stresses 1e-14 to 8e-13, positions 6e-14): one
rounding difference grows by at most about 2e4 over this run.  1e-10 leaves
a margin of 50 over that growth, and is far below what a change of the
contact law does: with the friction 1 % higher the same script moves every
column the law drives by 7e-5 (the specimen's width) to 0.8 (velocities),
q/p by 3e-3, the positions by 1e-4 to 1e-3 (the imposed ε22 and height move
by 6e-13 and 5e-7 only, as they should).  Integer
and text columns (contact counts, ids, modes) must be equal.  Only the
additions differ: columns appended since (NaN for the rigid law) and the q/p
column's name (``stress_ratio`` then, ``q_over_p`` now) and the particle
arrays' (``p_angle``, ``p_omega`` then, ``p_theta_p``, ``p_spin`` now).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

import dem
from dem_helpers import small_config

REF = Path(__file__).parent / "validation" / "rigid_31a1c5c"
#: relative to each column's largest |value| (module docstring)
RTOL_SCALE = 1e-10


def assert_same_values(new, ref, name: str) -> None:
    """Equal for integers and text; for floats within RTOL_SCALE of the
    reference column's largest magnitude."""
    new, ref = np.asarray(new), np.asarray(ref)
    assert new.shape == ref.shape, name
    if not np.issubdtype(ref.dtype, np.floating):
        np.testing.assert_array_equal(new, ref, err_msg=name)
        return
    np.testing.assert_array_equal(np.isnan(new), np.isnan(ref), err_msg=name)
    scale = np.nanmax(np.abs(ref)) if np.any(np.isfinite(ref)) else 0.0
    np.testing.assert_allclose(new, ref, rtol=0.0, atol=RTOL_SCALE * scale, err_msg=name)


def test_rigid_law_reproduces_the_reference(tmp_path):
    cfg = small_config(n_particles=200, axial_strain_max=0.002)
    run = dem.run_biaxial(cfg, tmp_path / "run", progress=False)
    ref = pd.read_csv(REF / "history.csv").rename(columns={"stress_ratio": "q_over_p"})
    new = pd.read_csv(tmp_path / "run" / "history.csv")
    assert len(new) == len(ref)
    for col in ref.columns:
        assert_same_values(new[col].to_numpy(), ref[col].to_numpy(), col)
    assert new.drop(columns=list(ref.columns)).isna().all().all()   # spring-law columns only
    old = np.load(REF / "snapshot_00002.npz")
    snap = np.load(tmp_path / "run" / "snapshots" / "snapshot_00002.npz")
    renamed = {"p_" + o: "p_" + n for o, n in dem.RENAMED_PARTICLE_COLUMNS.items()}
    for key in old.files:   # the reference names θ_p and the spin p_angle, p_omega
        if key != "_meta":
            assert_same_values(snap[renamed.get(key, key)], old[key], key)
    assert run.n_snapshots == 3
