"""``mpdem export``: every format read back by a reader of its own (a small
VTK XML reader for .vtp, ElementTree for .pvd, a LAMMPS dump parser, pandas
for CSV) and checked against the snapshots: counts, positions, radii, the
forces of a contact, the displacement and rotation of a disk since snapshot
0, and the particle stress of one disk against a sum over its contacts and
its power cell clipped by hand; bad input gives one line and exit 2 and
writes nothing."""

from __future__ import annotations

import re
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd
import pytest

import dem
from compare.measures import power_tessellation
from compare.workbench._cli import main as mpdem
from compare.workbench._export import LAMMPS_COLUMNS, parse_snapshots
from dem_helpers import one_line


@pytest.fixture(scope="module")
def run(small_run_dir):
    return dem.load_run(small_run_dir / "dem")


# -- readers of our own -----------------------------------------------------------
_VTK_TYPES = {"Float64": "f8", "Int64": "i8", "Int8": "i1", "UInt8": "u1"}


def read_vtp(path) -> dict[str, np.ndarray]:
    """Every DataArray of a VTK XML file with raw appended data, by name
    (``Piece`` attributes too), each (n, components)."""
    raw = path.read_bytes()
    head, _, rest = raw.partition(b"<AppendedData")
    root = ET.fromstring(head + b"</VTKFile>")
    assert root.get("header_type") == "UInt64"
    order = "<" if root.get("byte_order") == "LittleEndian" else ">"
    data = rest[rest.index(b"_") + 1:]
    out: dict[str, np.ndarray] = {k: int(v) for k, v in root.find("*/Piece").attrib.items()}
    for a in root.iter("DataArray"):
        off = int(a.get("offset"))
        size = int(np.frombuffer(data[off:off + 8], order + "u8")[0])
        values = np.frombuffer(data[off + 8:off + 8 + size], order + _VTK_TYPES[a.get("type")])
        out[a.get("Name")] = values.reshape(-1, int(a.get("NumberOfComponents")))
    return out


def read_dump(path) -> list[dict]:
    """The frames of a LAMMPS dump text file: timestep, box, columns."""
    lines = path.read_text().splitlines()
    frames, i = [], 0
    while i < len(lines):
        assert lines[i] == "ITEM: TIMESTEP"
        step = int(lines[i + 1])
        assert lines[i + 2] == "ITEM: NUMBER OF ATOMS"
        n = int(lines[i + 3])
        assert lines[i + 4].startswith("ITEM: BOX BOUNDS ")
        bounds = lines[i + 4].split()[3:]
        box = np.array([[float(v) for v in lines[i + 5 + d].split()] for d in range(3)])
        head = lines[i + 8].split()
        assert head[:2] == ["ITEM:", "ATOMS"]
        table = np.array([[float(v) for v in row.split()] for row in lines[i + 9:i + 9 + n]])
        frames.append({"step": step, "bounds": bounds, "box": box,
                       "atoms": pd.DataFrame(table, columns=head[2:])})
        i += 9 + n
    return frames


def power_cell_area(xy, r, k) -> float:
    """Area of the power cell of disk k by clipping a square around it with
    the half-planes |x − x_k|² − r_k² ≤ |x − x_m|² − r_m² of every other
    disk (Sutherland–Hodgman), for a bounded cell."""
    c = xy[k]
    h = 50.0 * r.max()
    poly = [c + np.array(v) for v in ((-h, -h), (h, -h), (h, h), (-h, h))]
    for m in range(len(xy)):
        if m == k:
            continue
        a = 2.0 * (xy[m] - c)    # a·x ≤ b
        b = xy[m] @ xy[m] - c @ c - r[m] ** 2 + r[k] ** 2
        out = []
        for p, q in zip(poly, poly[1:] + poly[:1]):
            sp, sq = a @ p - b, a @ q - b
            if sp <= 0:
                out.append(p)
            if sp * sq < 0:
                out.append(p + (q - p) * sp / (sp - sq))
        poly = out
    x, y = np.array(poly).T
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def stress_of_disk(snapshot, pid: int, area: float) -> np.ndarray:
    """Σ_c F_α l_β / A over the contacts of disk ``pid`` (one by one)."""
    P, C = snapshot.particles.set_index("id"), snapshot.contacts
    s = np.zeros((2, 2))
    for _, c in C[(C["i"] == pid) | (C["j"] == pid)].iterrows():
        n = np.array([c["nx"], c["ny"]])
        f = c["fn"] * n + c["ft"] * np.array([-n[1], n[0]])
        if c["j"] == pid:
            f = -f
        lever = np.array([c["cx"], c["cy"]]) - P.loc[pid, ["x", "y"]].to_numpy(float)
        s += np.outer(f, lever)
    return s / area


def central_disk(snapshot) -> int:
    P = snapshot.particles
    xy = P[["x", "y"]].to_numpy()
    return int(P["id"].iloc[np.argmin(np.hypot(*(xy - xy.mean(axis=0)).T))])


# -- vtk ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def vtk_dir(small_run_dir):
    pytest.importorskip("pyevtk")
    assert mpdem(["export", str(small_run_dir), "--format", "vtk"]) == 0
    return small_run_dir / "export" / "vtk"


def test_vtk_collections_hold_every_snapshot_at_the_axial_strain(vtk_dir, run):
    for kind in ("particles", "contacts"):
        sets = ET.parse(vtk_dir / f"{kind}.pvd").getroot().find("Collection")
        times = [float(d.get("timestep")) for d in sets]
        np.testing.assert_allclose(times, -run.history["eps22"], rtol=0, atol=1e-15)
        assert [d.get("file") for d in sets] == [f"{kind}_{k:05d}.vtp" for k in range(5)]
        assert all((vtk_dir / d.get("file")).is_file() for d in sets)


@pytest.mark.parametrize("k", [0, 4])
def test_vtk_particles_are_the_snapshot(vtk_dir, run, k):
    s, s0 = run.snapshot(k), run.snapshot(0)
    P = s.particles
    v = read_vtp(vtk_dir / f"particles_{k:05d}.vtp")
    n = len(P)
    assert v["NumberOfPoints"] == v["NumberOfVerts"] == n and v["NumberOfLines"] == 0
    np.testing.assert_array_equal(v["points"], np.column_stack([P["x"], P["y"], np.zeros(n)]))
    np.testing.assert_array_equal(v["connectivity"][:, 0], np.arange(n))
    np.testing.assert_array_equal(v["id"][:, 0], P["id"])
    np.testing.assert_array_equal(v["radius"][:, 0], P["r"])
    np.testing.assert_array_equal(v["velocity"][:, :2], P[["vx", "vy"]])
    np.testing.assert_array_equal(v["spin"][:, 0], P["spin"])
    # one disk's move and rotation since snapshot 0, found by id
    pid = int(P["id"].iloc[17])
    row = int(np.flatnonzero(v["id"][:, 0] == pid)[0])
    p, p0 = P.set_index("id").loc[pid], s0.particles.set_index("id").loc[pid]
    np.testing.assert_allclose(v["displacement"][row], [p.x - p0.x, p.y - p0.y, 0.0],
                               rtol=0, atol=1e-18)
    np.testing.assert_allclose(v["theta_p"][row, 0], p.theta_p - p0.theta_p, rtol=0, atol=1e-18)
    if k == 0:
        assert not np.any(v["displacement"]) and not np.any(v["theta_p"])
    else:
        assert np.abs(v["displacement"][:, 1]).max() > 1e-5   # the specimen is compressed


@pytest.mark.parametrize("k", [0, 4])
def test_vtk_stress_of_a_disk_is_its_contact_sum_over_its_power_cell(vtk_dir, run, k):
    s = run.snapshot(k)
    v = read_vtp(vtk_dir / f"particles_{k:05d}.vtp")
    pid = central_disk(s)
    row = int(np.flatnonzero(v["id"][:, 0] == pid)[0])
    P = s.particles
    area = power_cell_area(P[["x", "y"]].to_numpy(), P["r"].to_numpy(), row)
    expected = stress_of_disk(s, pid, area)
    assert v["cell_interior"][row, 0] == 1 and np.abs(expected).max() > 1e3  # loaded disk, N/m
    sigma = v["stress"][row].reshape(3, 3)
    # two summation orders and two cell algorithms: rounding only
    np.testing.assert_allclose(sigma[:2, :2], expected, rtol=1e-9, atol=0)
    assert not np.any(sigma[2]) and not np.any(sigma[:, 2])
    # the outline (membrane disks, disks on a platen, the hull): flagged, stress 0
    free = v["cell_interior"][:, 0] == 0
    outline = np.isin(P["id"], np.concatenate([s.boundary["membrane_ids"],
                                              s.contacts["i"][s.contacts["j"] < 0]]))
    assert np.all(free[outline]) and free.sum() < 0.5 * len(P)
    assert not np.any(v["stress"][free])


def test_vtk_stress_averages_to_the_boundary_stress(vtk_dir, run):
    """At the isotropic start the cell-weighted mean of the interior disks'
    σ_p is the stress the platens and the membrane apply (history row 0);
    measured within 2.6 % for these 146 interior disks: 5 % allows for
    their sampling (the whole assembly agrees within 2 %,
    dem_helpers.assert_love_weber_matches_boundary)."""
    P = run.snapshot(0).particles
    v = read_vtp(vtk_dir / "particles_00000.vtp")
    area = np.where(v["cell_interior"][:, 0] == 1,
                    power_tessellation(P[["x", "y"]].to_numpy(), P["r"].to_numpy()).area, 0.0)
    mean = (v["stress"] * area[:, None]).sum(axis=0).reshape(3, 3) / area.sum()
    np.testing.assert_allclose([mean[0, 0], mean[1, 1]],
                               run.history.loc[0, ["sigma11_b", "sigma22_b"]], rtol=0.05)
    assert abs(mean[0, 1]) < 0.05 * abs(mean[0, 0])


def test_vtk_contacts_are_the_disk_disk_contacts(vtk_dir, run):
    s = run.snapshot(3)
    P = s.particles.set_index("id")
    C = s.contacts[s.contacts["j"] >= 0].reset_index(drop=True)
    v = read_vtp(vtk_dir / "contacts_00003.vtp")
    assert v["NumberOfLines"] == len(C) > 100 and v["NumberOfVerts"] == 0
    np.testing.assert_array_equal(v["offsets"][:, 0], 2 * np.arange(1, len(C) + 1))
    ends = v["points"][v["connectivity"][:, 0].reshape(-1, 2)]      # (C, 2 ends, 3)
    c = 7
    np.testing.assert_array_equal(ends[c, 0, :2], P.loc[C.i[c], ["x", "y"]])
    np.testing.assert_array_equal(ends[c, 1, :2], P.loc[C.j[c], ["x", "y"]])
    for name, col in (("i", "i"), ("j", "j"), ("f_n", "fn"), ("f_t", "ft")):
        np.testing.assert_array_equal(v[name][:, 0], C[col])
    assert v["f_n"][c, 0] == C.fn[c] < 0          # compressive
    np.testing.assert_allclose(v["f_abs"][c, 0], np.hypot(C.fn[c], C.ft[c]), rtol=1e-15)
    codes = {"MS": 0, "GS+": 1, "GS-": 2}
    np.testing.assert_array_equal(v["mode"][:, 0], [codes[m] for m in C["mode"]])
    assert set(C["mode"]) >= {"MS"}


# -- lammps ------------------------------------------------------------------------------
def test_lammps_dump_has_the_chosen_snapshots(small_run_dir, run, tmp_path):
    out = tmp_path / "dump"
    assert mpdem(["export", str(small_run_dir), "--format", "lammps", "--snapshots", "0:5:2",
                  "--out", str(out)]) == 0
    frames = read_dump(out / "particles.dump")
    assert [f["step"] for f in frames] == run.history["step"].iloc[[0, 2, 4]].tolist()
    s0 = run.snapshot(0).particles.set_index("id")
    for f, k in zip(frames, (0, 2, 4)):
        s = run.snapshot(k)
        P, a = s.particles, f["atoms"]
        assert list(a.columns) == list(LAMMPS_COLUMNS) and len(a) == len(P)
        assert f["bounds"] == ["ff", "ff", "pp"]
        np.testing.assert_array_equal(a["id"], P["id"])
        for col, src in (("x", "x"), ("y", "y"), ("radius", "r"), ("vx", "vx"),
                         ("omegaz", "spin")):
            np.testing.assert_array_equal(a[col], P[src])     # %.17g: exact
        assert not np.any(a[["z", "vz"]].to_numpy())
        np.testing.assert_array_equal(a["ux"], P["x"].to_numpy() - s0.loc[P["id"], "x"].to_numpy())
        np.testing.assert_array_equal(a["theta_p"],
                                      P["theta_p"].to_numpy() - s0.loc[P["id"], "theta_p"].to_numpy())
        membrane = np.isin(P["id"], s.boundary["membrane_ids"])
        np.testing.assert_array_equal(a["type"], np.where(membrane, 2, 1))
        assert 0 < membrane.sum() < len(P)
        box = f["box"]
        assert (box[0, 0] <= (P.x - P.r).min() and (P.x + P.r).max() <= box[0, 1]
                and box[1, 0] <= (P.y - P.r).min() and (P.y + P.r).max() <= box[1, 1])
    # the stress of the central disk of the last frame, independently
    s = run.snapshot(4)
    pid = central_disk(s)
    row = int(np.flatnonzero(s.particles["id"] == pid)[0])
    area = power_cell_area(s.particles[["x", "y"]].to_numpy(), s.particles["r"].to_numpy(), row)
    got = frames[-1]["atoms"].iloc[row][["stress_xx", "stress_xy", "stress_yx", "stress_yy"]]
    np.testing.assert_allclose(got.to_numpy(float).reshape(2, 2), stress_of_disk(s, pid, area),
                               rtol=1e-9, atol=0)


# -- csv ---------------------------------------------------------------------------------
def test_csv_frames_are_the_snapshots_as_they_are(small_run_dir, run):
    dem_dir = small_run_dir / "dem"          # a dem run directory itself; default --out under it
    assert mpdem(["export", str(dem_dir), "--format", "csv", "--snapshots", "0,-1,4"]) == 0
    out = dem_dir / "export" / "csv"
    assert sorted(p.name for p in out.iterdir()) == [
        "contacts_00000.csv", "contacts_00004.csv", "particles_00000.csv", "particles_00004.csv",
        "snapshots.csv"]
    for k in (0, 4):
        s = run.snapshot(k)
        pd.testing.assert_frame_equal(pd.read_csv(out / f"particles_{k:05d}.csv"), s.particles)
        pd.testing.assert_frame_equal(pd.read_csv(out / f"contacts_{k:05d}.csv"), s.contacts,
                                      check_dtype=False)   # an all-NaN column reads as float
    index = pd.read_csv(out / "snapshots.csv")
    assert index["snapshot"].tolist() == [0, 4]
    np.testing.assert_array_equal(index["eps22"], run.history["eps22"].iloc[[0, 4]])
    np.testing.assert_array_equal(index["step"], run.history["step"].iloc[[0, 4]])


# -- the selection and bad input -----------------------------------------------------------
def test_parse_snapshots_is_pythons_slices_sorted_once():
    assert parse_snapshots("0,5,10", 11) == [0, 5, 10]
    assert parse_snapshots("0:40:5", 41) == list(range(0, 40, 5))
    assert parse_snapshots("0:400:100", 41) == [0]          # STOP beyond the end: clipped
    assert parse_snapshots("-2:, 3, 1", 6) == [1, 3, 4, 5]
    assert parse_snapshots("::-2", 5) == [0, 2, 4]
    assert parse_snapshots("2,2,0:3", 5) == [0, 1, 2]


@pytest.mark.parametrize("spec, message", [
    ("x", r"'x' is neither an index nor a range START:STOP\[:STEP\]$"),
    ("1,,2", r"'' is neither an index nor a range"),
    ("0:5:0", r"'0:5:0' has step 0$"),
    ("5", r"snapshot 5 is out of range; the run has 5 snapshots \(0 to 4\)$"),
    ("-6", r"snapshot -6 is out of range"),
    ("7:9", r"'7:9' selects none of the run's 5 snapshots$"),
    ("1.5", r"'1.5' is neither an index"),
])
def test_bad_snapshots_exit_2_with_one_line_and_write_nothing(small_run_dir, tmp_path, capsys, spec,
                                                             message):
    out = tmp_path / "out"
    assert mpdem(["export", str(small_run_dir), "--format", "csv", f"--snapshots={spec}",
                  "--out", str(out)]) == 2
    line = one_line(capsys.readouterr().err)
    assert re.search(rf"^mpdem export: --snapshots {re.escape(repr(spec))}: {message}", line), line
    assert not out.exists()


def test_help_shows_examples_and_run_times(capsys):
    with pytest.raises(SystemExit):
        mpdem(["export", "--help"])
    text = capsys.readouterr().out
    assert "examples (times on a 2-core machine):" in text and "about 2 s" in text
    assert "--format {vtk,lammps,csv}" in text


def test_missing_foreign_or_empty_run_exits_2_with_one_line(small_run_dir, tmp_path, capsys):
    missing = tmp_path / "nope"
    assert mpdem(["export", str(missing), "--format", "lammps"]) == 2
    assert one_line(capsys.readouterr().err) == f"mpdem export: {missing}: run directory not found"
    assert not missing.exists()
    other = tmp_path / "other"
    other.mkdir()
    assert mpdem(["export", str(other), "--format", "lammps"]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"mpdem export: {other}: neither an mpdem run directory"), line
    assert list(other.iterdir()) == []
    (other / "config.json").write_text((small_run_dir / "dem" / "config.json").read_text())
    assert mpdem(["export", str(other), "--format", "csv"]) == 2      # a run before snapshot 0
    assert one_line(capsys.readouterr().err) == (
        f"mpdem export: {other}: the run has no snapshots yet")
    assert [p.name for p in other.iterdir()] == ["config.json"]


def test_vtk_without_pyevtk_names_the_extra(small_run_dir, tmp_path, capsys, monkeypatch):
    for name in [m for m in sys.modules if m == "pyevtk" or m.startswith("pyevtk.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "pyevtk", None)     # import pyevtk raises ImportError
    out = tmp_path / "out"
    assert mpdem(["export", str(small_run_dir), "--format", "vtk", "--out", str(out)]) == 2
    assert one_line(capsys.readouterr().err) == (
        "mpdem export: --format vtk needs pyevtk: pip install 'micropolar-dem[export]'")
    assert not out.exists()
