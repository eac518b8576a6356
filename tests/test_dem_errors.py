"""Bad input and failures are loud and say what and where."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dem
from dem._biaxial import Biaxial
from dem_helpers import small_config


@pytest.mark.parametrize("field, value, words", [
    ("n_particles", 5, "[20, 200000]"),
    ("n_particles", 100.0, "integer"),
    ("radius", -0.01, "(0.0"),
    ("radius_ratio", 0.5, "[1.0, 5.0]"),
    ("mu", -0.1, "[0.0, 10.0]"),
    ("rolling", "viscous", "'none', 'elastic_plastic'"),
    ("rolling_eta", float("nan"), "finite"),
    ("confining_pressure", 0.0, "(0.0"),
    ("aspect_ratio", 20.0, "[0.25, 8.0]"),
    ("lateral_boundary", "rubber", "'flexible', 'walls'"),
    ("inertial_number", 0.05, "0.01]"),
    ("axial_strain_max", 0.9, "0.5]"),
    ("output_every", 0.2, "0.15]"),
    ("dt_scaled", 1.0, "0.1]"),
])
def test_bad_config_names_field_value_and_range(field, value, words):
    with pytest.raises(ValueError) as exc:
        dem.BiaxialConfig(**{field: value})
    msg = str(exc.value)
    assert msg.startswith(f"{field} = ")
    assert repr(value) in msg
    assert words in msg


def test_platen_friction_needs_friction():
    with pytest.raises(ValueError, match="platen_friction = 0.1 with mu = 0.0"):
        dem.BiaxialConfig(mu=0.0, platen_friction=0.1)


def test_unknown_config_key():
    with pytest.raises(ValueError, match="unknown BiaxialConfig fields \\['colour'\\]"):
        dem.BiaxialConfig.from_dict({"colour": 1})


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    cfg = small_config(n_particles=100, axial_strain_max=0.002, hold_steps=100)
    return dem.run_biaxial(cfg, tmp_path_factory.mktemp("tiny"), progress=False)


def test_missing_run_directory(tmp_path):
    missing = tmp_path / "nope"
    with pytest.raises(FileNotFoundError, match=str(missing)):
        dem.load_run(missing)
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="config.json"):
        dem.load_run(tmp_path / "empty")


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty"])
def test_corrupted_snapshot_names_the_file(tiny_run, tmp_path, damage):
    import shutil
    d = tmp_path / "copy"
    shutil.copytree(tiny_run.path, d)
    f = d / "snapshots" / "snapshot_00001.npz"
    data = f.read_bytes()
    f.write_bytes({"garbage": b"not a zip file at all" * 10,
                   "truncated": data[: len(data) // 2], "empty": b""}[damage])
    run = dem.load_run(d)
    run.snapshot(0)  # intact ones still load
    with pytest.raises(dem.DemFileError, match="snapshot_00001.npz"):
        run.snapshot(1)


def test_corrupted_config_and_history(tiny_run, tmp_path):
    import shutil
    d = tmp_path / "copy"
    shutil.copytree(tiny_run.path, d)
    (d / "history.csv").write_text("a,b\n1,2\n")
    with pytest.raises(dem.DemFileError, match="history.csv"):
        dem.load_run(d)
    (d / "config.json").write_text("{ not json")
    with pytest.raises(dem.DemFileError, match="config.json"):
        dem.load_run(d)


def test_corrupted_packing(tmp_path):
    f = tmp_path / "p.npz"
    f.write_bytes(b"\x00" * 100)
    with pytest.raises(dem.DemFileError, match="p.npz"):
        dem.load_packing(f)


def test_existing_directory_not_clobbered(tiny_run):
    with pytest.raises(FileExistsError, match=str(tiny_run.path)):
        dem.run_biaxial(tiny_run.config, tiny_run.path, progress=False)


@pytest.fixture()
def sim(tiny_run):
    return Biaxial(tiny_run.config, tiny_run.packing())


def test_non_finite_stops(sim):
    sim.step()
    sim.engine.bodies[7].velocity = (float("nan"), 0.0)
    with pytest.raises(dem.SimulationError, match="non-finite .* disk 7 at step 1"):
        sim.check()


def test_kinetic_energy_blowup_stops(sim):
    sim.step()
    sim.engine.bodies[3].velocity = (1e3, 0.0)
    with pytest.raises(dem.SimulationError, match="kinetic-energy blow-up at step 1"):
        sim.check()


def test_escaped_disk_stops(sim):
    sim.step()
    sim.engine.bodies[5].position = (0.0, 1e4)
    with pytest.raises(dem.SimulationError, match="disk 5 escaped the specimen at step 1"):
        sim.check()


def test_failure_keeps_files(tmp_path, monkeypatch):
    """A failure during loading leaves the rows and snapshots written so
    far and a status file saying what happened where."""
    cfg = small_config(n_particles=100, axial_strain_max=0.004, hold_steps=100)
    orig = Biaxial.check
    spo = round(cfg.output_every / (cfg.inertial_number * cfg.dt_scaled))

    def failing(self):
        if self.step_count >= cfg.hold_steps + 2 * spo + 100:
            raise dem.SimulationError(f"injected failure at step {self.step_count}")
        return orig(self)

    monkeypatch.setattr(Biaxial, "check", failing)
    with pytest.raises(dem.SimulationError, match="injected failure"):
        dem.run_biaxial(cfg, tmp_path / "r", progress=False)
    run = dem.load_run(tmp_path / "r")
    assert run.n_snapshots == 3
    assert run.status["state"] == "failed"
    assert "injected failure at step" in run.status["message"]
    for k in range(3):
        run.snapshot(k)
    assert json.loads((tmp_path / "r" / "status.json").read_text())["n_snapshots"] == 3


def test_snapshot_from_frames_validates():
    import pandas as pd
    p = pd.DataFrame({"id": [0], "x": [0.0], "y": [0.0], "r": [0.005], "theta_p": [0.0],
                      "vx": [0.0], "vy": [0.0], "spin": [0.0]})
    c = pd.DataFrame({"i": [0], "j": [-1], "cx": [0.0], "cy": [-0.005], "nx": [0.0], "ny": [-1.0],
                      "fn": [-1.0], "ft": [0.0]})
    s = dem.Snapshot.from_frames(p, c)
    assert s.contacts.loc[0, "kind"] == "platen_bottom"
    with pytest.raises(ValueError, match="missing columns \\['spin'\\]"):
        dem.Snapshot.from_frames(p.drop(columns="spin"), c)
    with pytest.raises(ValueError, match="contacts.mode has values \\['XX'\\]"):
        dem.Snapshot.from_frames(p, c.assign(mode="XX"))
    with pytest.raises(ValueError, match="\\|n\\|"):
        dem.Snapshot.from_frames(p, c.assign(nx=1.0))


def test_snapshot_save_load_roundtrip(tmp_path, tiny_run):
    s = tiny_run.snapshot(1)
    s.save(tmp_path / "s.npz")
    t = dem.Snapshot.load(tmp_path / "s.npz")
    import pandas as pd
    pd.testing.assert_frame_equal(s.particles, t.particles)
    pd.testing.assert_frame_equal(s.contacts, t.contacts)
    np.testing.assert_array_equal(s.boundary["membrane_ids"], t.boundary["membrane_ids"])


def test_inertial_number_limit_stops(tmp_path, monkeypatch):
    """The run stops when the measured inertial number exceeds the limit
    (lowered here below the actual I ~ 8e-5 to trigger it)."""
    import dem._run as run_mod
    monkeypatch.setattr(run_mod, "INERTIAL_MAX", 1e-5)
    cfg = small_config(n_particles=100, axial_strain_max=0.002, hold_steps=100)
    with pytest.raises(dem.SimulationError, match=r"inertial number .* > 1e-05 at step \d+"):
        dem.run_biaxial(cfg, tmp_path / "r", progress=False)
    run = dem.load_run(tmp_path / "r")
    assert run.status["state"] == "failed" and run.n_snapshots == 1
