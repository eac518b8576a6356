"""The compare measures on a real (small) DEM run: N = 300, 0.4 % axial strain,
five snapshots; about 5 s for the run."""

from __future__ import annotations

import numpy as np
import pytest

import compare
import dem


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    cfg = dem.BiaxialConfig(n_particles=300, axial_strain_max=0.004, output_every=0.001,
                            hold_steps=400)
    return dem.run_biaxial(cfg, tmp_path_factory.mktemp("compare_dem") / "run", progress=False)


def test_coordination_matches_history(run):
    """Whole specimen (exclude=0): the same contacts (disk–disk, f_n < 0) and
    formulas as dem's history.csv, so equal to rounding."""
    h = run.history
    for k in range(run.n_snapshots):
        s = run.snapshot(k)
        f = compare.fabric(compare.dem_sample(s, exclude=0))
        assert f.n_contacts == 2 * int(h["n_contacts"][k])
        assert f.Z == pytest.approx(h["Z"][k], rel=1e-12)
        assert f.Z_mech == pytest.approx(h["Z_mech"][k], rel=1e-12)
        d = compare.direction_density(compare.dem_sample(s, exclude=0), by_mode=True)
        assert np.sum(d.density) * d.bin_width == pytest.approx(h["Z"][k], rel=1e-12)
    # the default region (2 d̄ from platens and membrane) has fewer disks and
    # a higher Z than the whole specimen (measured 3.67 vs 3.37 at the start):
    # the boundary disks have fewer disk–disk contacts
    inner = compare.fabric(compare.dem_sample(run.snapshot(0)))
    assert 100 < inner.n_particles < 300
    assert inner.Z > h["Z"][0]


def test_isotropic_start_is_at_the_noise_floor(run):
    """After isotropic compaction and the servo hold the fabric is isotropic:
    a_c is within the sampling noise.  For an isotropic sample â_c is
    Rayleigh-like with mean √(π/N), and P(â_c > 3√(π/N)) = e^{−9π/4} = 8e-4.
    Measured: a_c = 0.076, floor 0.078 (whole specimen)."""
    s = run.snapshot(0)
    for exclude in (0, 2):
        f = compare.fabric(compare.dem_sample(s, exclude=exclude))
        assert f.a_c < 3 * f.noise_floor, (exclude, f.a_c, f.noise_floor)


def test_loaded_state_is_anisotropic_along_x2(run):
    """At −ε22 = 0.4 % (q/p ≈ 0.40) contacts and normal forces concentrate
    along the compression axis x2.  Measured at the last snapshot (whole
    specimen, 425 contacts): a_c = 0.26 (floor 0.086, SE 0.069), θ_c =
    −80.6° (SE 7.6°); a_n = 0.48 (SE 0.048), θ_n = −87.8° (SE 2.7°); a_t =
    0.13.  Bounds: a_c above twice the floor; angles within 30° of x2
    (3.9 SE(θ_c)); a_n > 0.2 (5.7 SE below the measured value)."""
    s = run.snapshot(-1)
    fab = compare.fabric(compare.dem_sample(s, exclude=0))
    fa = compare.force_anisotropy(compare.dem_sample(s, exclude=0))
    assert fab.a_c > 2 * fab.noise_floor
    assert abs(compare._angles.wrap_axial(fab.theta_c - np.pi / 2)) < np.radians(30)
    assert fa.a_n > 0.2 and fa.f0 < 0
    assert abs(compare._angles.wrap_axial(fa.theta_n - np.pi / 2)) < np.radians(30)
    # stress–force–fabric against the boundary stress ratio of the history
    # (measured 0.406 vs 0.396).  The history averages over the output
    # interval while the snapshot is one instant (rigid-contact forces
    # fluctuate ~15 % per step), and the relation neglects higher harmonics
    # and branch-length anisotropy.  Their spread, measured over seeds 0–7 of
    # this configuration at this snapshot: prediction − history = +0.002 on
    # average, SD 0.016, largest 0.027; the bound is 3 SD, 0.05
    pred = compare.q_over_p_from_anisotropy(fab.a_c, fa.a_n, fa.a_t)
    assert pred == pytest.approx(run.history["q_over_p"].iloc[-1], abs=0.05)
    # strong network in dense disk packings: ~40 % of contacts carrying ~70 %
    # (Radjai et al. 1998); measured 0.43 and 0.73
    assert 0.3 < fa.strong_fraction < 0.5 and 0.6 < fa.strong_share < 0.85


def test_tessellation_void_fraction_on_real_data(run):
    """Interior power-cell ν against the history's specimen value ν = 1 −
    Σπr²/A (A with an outer strip one radius wide along the membrane, and
    the looser boundary layer included): measured 0.168 vs 0.186 at the last
    snapshot; the two definitions differ by this wall effect, bounded
    here by 0.04."""
    h = run.history
    s = run.snapshot(-1)
    v = compare.void_fraction(compare.dem_sample(s))
    assert v.n_cells > 100
    assert v.nu == pytest.approx(h["void_fraction"].iloc[-1], abs=0.04)
    # whole specimen but still only interior cells: between the two (0.173)
    v0 = compare.void_fraction(compare.dem_sample(s, exclude=0))
    assert v0.n_cells > v.n_cells
    assert v0.nu == pytest.approx(h["void_fraction"].iloc[-1], abs=0.04)


def test_dem_stage_row_matches_history(run):
    """compare.stage_row of a DEM sample over the whole specimen: the mode fractions split
    the disk–disk contacts (MS + GS = 1), and GS is dem's sliding fraction
    of the same contacts (history.csv) to rounding; q/p is the snapshot's
    own (compare.love_weber), not the history's interval average."""
    h = run.history
    for k in (0, run.n_snapshots - 1):
        s = run.snapshot(k)
        row = compare.stage_row(compare.dem_sample(s, exclude=0), 1)
        assert set(compare.STAGE_COLUMNS) <= set(row)
        assert row["microslip_fraction"] + row["sliding_fraction"] == pytest.approx(1.0, rel=1e-12)
        assert row["sliding_fraction"] == pytest.approx(h["sliding_fraction"][k], rel=1e-12, abs=1e-15)
        assert row["Z"] == pytest.approx(h["Z"][k], rel=1e-12)
        # q/p at the snapshot's instant: its contacts' Love–Weber stress
        assert row["q_over_p"] == compare.love_weber(s, compare.region_mask(s, exclude=0)).q_over_p


def test_dem_stage_without_sliding_contacts(run):
    """A snapshot whose contacts all stick: GS fraction 0, MS 1 (modes that
    do not occur count 0)."""
    s = run.snapshot(run.n_snapshots - 1)
    c = s.contacts.copy()
    c["mode"] = "MS"
    row = compare.stage_row(compare.dem_sample(dem.Snapshot(s.particles, c, s.boundary, s.meta)), 2)
    assert (row["microslip_fraction"], row["sliding_fraction"]) == (1.0, 0.0)


def test_dem_stage_of_a_tiny_region_gives_nan_forces(run):
    """One particle near the centre and only one of its contacts: a_c =
    2|e^{2iθ}| = 2, where the force estimator's weights change sign; the row
    has NaN forces (as the model side), not an error; the particle's own
    interior cell still gives ν."""
    s = run.snapshot(0)
    p = s.particles
    centre = p[["x", "y"]].mean().to_numpy()
    k = int(np.argmin(np.hypot(p["x"] - centre[0], p["y"] - centre[1])))
    pid = int(p["id"].iloc[k])
    cc = s.contacts
    c = cc[(cc["kind"] == "particle") & ((cc["i"] == pid) | (cc["j"] == pid))].iloc[:1]
    assert len(c) == 1
    s1 = dem.Snapshot(p, c, s.boundary, s.meta)
    row = compare.stage_row(compare.dem_sample(s1, particles=[pid], exclude=0), 1)
    assert row["a_c"] == pytest.approx(2.0, rel=1e-12)
    assert all(np.isnan(row[k]) for k in ("a_n", "theta_n", "a_t", "theta_t", "f0", "a_n_se"))
    assert 0.0 < row["nu"] < 0.5


def test_a_run_written_before_the_rename_reads_its_q_over_p(run, tmp_path):
    """history.csv with the old column name stress_ratio (runs of before the
    rename): dem.load_run gives the same values as q_over_p, and compare's
    history of it the same q/p."""
    import shutil

    old = tmp_path / "old"
    shutil.copytree(run.path, old)
    h = (old / "history.csv").read_text().replace("q_over_p", "stress_ratio", 1)
    (old / "history.csv").write_text(h)
    back = dem.load_run(old)
    assert "stress_ratio" not in back.history
    np.testing.assert_array_equal(back.history["q_over_p"], run.history["q_over_p"])
    np.testing.assert_array_equal(compare.dem_history(back)["q_over_p"], run.history["q_over_p"])


def test_a_run_written_with_the_older_field_names_loads(run, tmp_path):
    """config.json and the packing's key with the BiaxialConfig names of
    before the rename (radius_mean, friction, rolling_k_ms, rolling_k_gs):
    the run loads with one RenamedWarning naming the file and each old and
    new name, to the same configuration, and its packing still matches it
    (a resume would reuse it)."""
    import json
    import shutil

    old = tmp_path / "old"
    shutil.copytree(run.path, old)
    cfg = json.loads((old / "config.json").read_text())
    back_names = {new: o for o, new in dem.RENAMED_FIELDS.items()}
    (old / "config.json").write_text(json.dumps({back_names.get(k, k): v for k, v in cfg.items()}))
    with pytest.warns(dem.RenamedWarning) as w:
        back = dem.load_run(old)
    assert [str(x.message) for x in w] == [  # config.json's keys are sorted (new names)
        f"{old / 'config.json'}: old name(s) read as the new: rolling_k_gs -> k_gs, "
        "rolling_k_ms -> k_ms, friction -> mu, radius_mean -> radius"]
    assert back.config == run.config
    pk = run.packing()
    key = {back_names.get(k, k): v for k, v in pk.key.items()}
    assert "radius_mean" in key
    dem.Packing(radii=pk.radii, positions=pk.positions, box=pk.box, key=key,
                info=pk.info).save(old / "packing.npz")
    assert back.packing().key == run.config.packing_key()


def test_a_snapshot_written_before_the_rotation_rename_loads(run, tmp_path):
    """A snapshot file whose particle arrays are the older ``angle`` and
    ``omega`` (the disk's rotation and angular velocity): read as theta_p
    and spin, the same values."""
    with np.load(run.path / "snapshots" / "snapshot_00002.npz") as z:
        arrays = {{"p_theta_p": "p_angle", "p_spin": "p_omega"}.get(k, k): z[k] for k in z.files}
    np.savez_compressed(tmp_path / "old.npz", **arrays)
    old, new = dem.Snapshot.load(tmp_path / "old.npz").particles, run.snapshot(2).particles
    assert list(old.columns) == list(dem.PARTICLE_COLUMNS) == list(new.columns)
    np.testing.assert_array_equal(old.to_numpy(), new.to_numpy())


class _WithoutMr:
    """The run as a run written before dem recorded the rolling moments (mr NaN)."""

    def __init__(self, run):
        self.run, self.config, self.n_snapshots = run, run.config, run.n_snapshots

    def snapshot(self, k):
        s = self.run.snapshot(k)
        return dem.Snapshot(s.particles, s.contacts.assign(mr=np.nan), s.boundary, s.meta)


def test_recorded_rolling_moments_balance_and_the_replay_approximates_them(run):
    """Per disk, quasi-statically Σ_c (M^c + l×f) = I ω̇ ≈ 0: with the
    recorded moments (contacts column mr) the RMS imbalance over the interior
    disks is below 3 % of the RMS contact-force torque (the disks' angular
    acceleration; measured 0.5–1.4 %), with zero moments it is 100 %.  The
    replay (:func:`compare.measures._cosserat.replay_rolling_moments`) is
    exact only if the springs start at 0 at snapshot 0, every pair stays in
    contact within a snapshot interval, its relative rotation is monotonic
    and the viscous part is nil; the rigid law's springs break the first
    three (they start loaded after the hold, and a contact without impulse
    in a step is capped at 0), so the replayed moments approximate the
    recorded ones: correlation > 0.9 and a slope within 10 % of 1 (measured
    0.95–0.98 and 0.93–0.97), imbalance < 30 % (measured 15–27 %)."""
    from compare.measures._contact_sums import contact_sums
    from compare import replay_rolling_moments
    from compare.sources._region import region_mask

    def imbalance(s, m):
        sums, inner = contact_sums(s, m), region_mask(s)
        tq = sums.torque[inner]
        return float(np.sqrt(np.mean((sums.rolling[inner] + tq) ** 2)) / np.sqrt(np.mean(tq ** 2)))

    for k in range(1, run.n_snapshots):
        s = run.snapshot(k)
        c = s.contacts
        rec, rep = c["mr"].to_numpy(), replay_rolling_moments(run, k)
        assert np.isfinite(rec).all() and (rec[c["j"] < 0] == 0).all()
        assert imbalance(s, rec) < 0.03
        assert imbalance(s, np.zeros(len(c))) == pytest.approx(1.0, abs=1e-12)
        assert imbalance(s, rep) < 0.3
        pp = (c["j"] >= 0).to_numpy()
        assert np.corrcoef(rec[pp], rep[pp])[0, 1] > 0.9
        assert np.sum(rec[pp] * rep[pp]) / np.sum(rep[pp] ** 2) == pytest.approx(1.0, abs=0.1)


def test_band_profiles_use_the_recorded_moments_else_the_replay(run):
    """band_profiles takes the recorded mr; on the same run without it (NaN,
    as in runs written before the column) it falls back to the replay, and
    the rolling couple stress of the strips agrees within 2 standard errors
    (measured at most 0.9)."""
    from compare import band_profiles

    band = compare.analyse_band(run).band
    rec = band_profiles(run, band, 1, run.n_snapshots - 1)
    rep = band_profiles(_WithoutMr(run), band, 1, run.n_snapshots - 1)
    assert rec.attrs["rolling"].startswith("recorded") and rep.attrs["rolling"].startswith("replayed")
    for col in ("m1_roll", "m2_roll"):
        se = np.hypot(rec[f"{col}_se"], rep[f"{col}_se"])
        ok = np.isfinite(se)
        assert ok.sum() >= 5
        assert np.all(np.abs(rec[col] - rep[col])[ok] <= 2 * se[ok])
    # what does not depend on the moments is the same
    for col in ("gamma", "theta_p", "kappa", "sigma11", "sigma_anti"):
        np.testing.assert_array_equal(rec[col].to_numpy(), rep[col].to_numpy())
