"""The DEM's rolling moments in snapshots (contacts column ``mr``) against
known answers: the spring law's rolling spring M = k φ, the cap of the
elastic-plastic law, the matching of the moments to the snapshot's
contacts, and NaN for data written without the column."""

from __future__ import annotations

import types

import numpy as np
import pandas as pd
import pytest

import dem
from dem._biaxial import Biaxial
from dem._engine import Contacts
from dem._io import atomic_save_npz
from test_dem_spring import _at_rest, _pair, spring_config


def test_spring_law_records_k_phi_of_a_planted_relative_rotation():
    """ms_gs, k_MS = k_GS = k, no damping: disk 1 spins at w relative to
    disk 0 (centres fixed), so after n steps φ = n w dt and the moment on
    disk 0 is k φ; with damping ζ the viscous part 2ζ√(k I_red) w is added."""
    k, w, dt = 2.0, 0.3, 0.01
    law = _pair(mu=0.5, dt=dt, rolling={"k_ms": k, "k_gs": k, "damping": 0.0, "eta": None})
    for n in range(1, 21):
        _at_rest(law, 0.02, omega=(0.0, w))
        np.testing.assert_allclose(law.last_rolling, [k * n * w * dt], rtol=1e-12)
    zeta = 0.5
    law = _pair(mu=0.5, dt=dt, rolling={"k_ms": k, "k_gs": k, "damping": zeta, "eta": None})
    _at_rest(law, 0.02, omega=(0.0, w))
    i_red = 0.5 * law.moment[0]  # two equal disks
    np.testing.assert_allclose(law.last_rolling, [k * w * dt + 2 * zeta * np.sqrt(k * i_red) * w],
                               rtol=1e-12)


def test_moments_are_matched_to_the_contacts_by_pair_key():
    """Moments of the last step (keys in any order) land on the snapshot's
    disk-disk rows with the same key; a pair absent from the last step and
    the boundary rows get 0."""
    nb = 10
    i = np.array([0, 1, 2, 3, 0])
    j = np.array([4, 5, 6, 7, 8])  # the last one: a boundary body (n_pp = 4)
    key = i * nb + j
    c = Contacts(i=i, j=j, f=np.zeros((2, 5)), n=np.zeros((2, 5)), key=key, n_pp=4)
    last = types.SimpleNamespace(_rolled=(np.array([key[3], key[0], key[2], 99]),
                                          np.array([3.0, 1.0, 2.0, 7.0])))
    assert Biaxial._rolling_moments(last, c).tolist() == [1.0, 0.0, 2.0, 3.0, 0.0]
    empty = types.SimpleNamespace(_rolled=(np.zeros(0, np.int64), np.zeros(0)))
    assert Biaxial._rolling_moments(empty, c).tolist() == [0.0] * 5


@pytest.fixture(scope="module")
def ms_gs_run(tmp_path_factory):
    cfg = spring_config(n_particles=100, axial_strain_max=0.001, output_every=0.0005,
                        hold_steps=200, rolling="ms_gs", k_ms=50.0, k_gs=50.0,
                        rolling_damping=0.0)
    return dem.run_biaxial(cfg, tmp_path_factory.mktemp("ms_gs"), progress=False)


def test_ms_gs_run_records_k_times_the_relative_rotation(ms_gs_run):
    """A spring-law run with the model's rolling springs (k_MS = k_GS = k, no
    damping): for every pair in contact at two consecutive snapshots,
    mr(k+1) − mr(k) = k Δ(θ_j − θ_i), the relative rotation of the disks'
    recorded angles (pymunk advances the angle by ω dt with the ω the law's
    φ is advanced with, so this is exact up to rounding); boundary rows 0."""
    run, k = ms_gs_run, ms_gs_run.config.k_ms
    checked = 0
    for a in range(run.n_snapshots - 1):
        s0, s1 = run.snapshot(a), run.snapshot(a + 1)
        c0, c1 = (s.contacts for s in (s0, s1))
        assert (c1.loc[c1["j"] < 0, "mr"] == 0).all()
        c0, c1 = (c[c["j"] >= 0].set_index(["i", "j"]) for c in (c0, c1))
        both = c0.index.intersection(c1.index)
        i, j = both.get_level_values(0), both.get_level_values(1)
        a0, a1 = (s.particles.set_index("id")["theta_p"] for s in (s0, s1))
        dphi = (a1[j].to_numpy() - a0[j].to_numpy()) - (a1[i].to_numpy() - a0[i].to_numpy())
        dm = c1.loc[both, "mr"].to_numpy() - c0.loc[both, "mr"].to_numpy()
        scale = float(np.abs(c1["mr"]).max())
        assert scale > 0
        np.testing.assert_allclose(dm, k * dphi, rtol=0, atol=1e-9 * scale)
        checked += len(both)
    assert checked > 100


def test_spring_law_elastic_plastic_moments_respect_their_cap(tmp_path):
    """Spring law with the elastic-plastic rolling springs: the cap
    η R_eff |f_n| uses the f_n of the same step, which the snapshot lists,
    so |mr| ≤ cap exactly and the capped contacts sit on it."""
    run = dem.run_biaxial(spring_config(n_particles=100, axial_strain_max=0.001,
                                        hold_steps=200), tmp_path / "ep", progress=False)
    cfg = run.config
    s = run.snapshot(-1)
    c, p = s.contacts, s.particles.set_index("id")
    pp = c[c["j"] >= 0]
    ri, rj = p.loc[pp["i"], "r"].to_numpy(), p.loc[pp["j"], "r"].to_numpy()
    cap = cfg.rolling_eta * ri * rj / (ri + rj) * pp["fn"].abs().to_numpy()
    m = pp["mr"].abs().to_numpy()
    assert np.all(m <= cap * (1 + 1e-12))
    on_cap = np.isclose(m, cap, rtol=1e-12, atol=0)
    assert 0 < on_cap.sum() < len(m)  # both elastic and capped contacts
    assert (c.loc[c["j"] < 0, "mr"] == 0).all()


def test_rigid_run_without_rolling_records_zero(tmp_path):
    run = dem.run_biaxial(spring_config(contact_law="rigid", n_particles=100,
                                        axial_strain_max=0.001, hold_steps=100,
                                        rolling="none"), tmp_path / "none", progress=False)
    assert (run.snapshot(-1).contacts["mr"] == 0).all()


def test_frames_and_older_files_without_mr_read_as_nan(tmp_path):
    """Snapshot.from_frames without an mr column, and a snapshot file
    written before the column existed (no c_mr array), give mr = NaN (not
    recorded), not 0."""
    p = pd.DataFrame({"id": [0, 1], "x": [0.0, 0.01], "y": [0.0, 0.0], "r": [0.005, 0.005],
                      "theta_p": [0.0, 0.0], "vx": [0.0, 0.0], "vy": [0.0, 0.0],
                      "spin": [0.0, 0.0]})
    c = pd.DataFrame({"i": [0], "j": [1], "cx": [0.005], "cy": [0.0], "nx": [1.0], "ny": [0.0],
                      "fn": [-2.0], "ft": [0.5]})
    s = dem.Snapshot.from_frames(p, c)
    assert s.contacts["mr"].isna().all()
    path = tmp_path / "s.npz"
    dem.Snapshot.from_frames(p, c.assign(mr=[0.25])).save(path)
    assert dem.Snapshot.load(path).contacts["mr"].tolist() == [0.25]
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files if k not in ("c_mr", "_meta")}
    meta = {"format": "dem.snapshot/1", "boundary": {}, "meta": {}}
    atomic_save_npz(path, arrays, meta=meta)
    assert dem.Snapshot.load(path).contacts["mr"].isna().all()
