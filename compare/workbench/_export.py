"""A DEM run's snapshots in the files of other tools: ``mpdem export``.

:func:`export_run` writes the chosen snapshots of a DEM run (the ``dem/``
of an ``mpdem run`` directory, or a :func:`dem.load_run` directory itself)
into ``OUT`` (default ``RUN/export/<format>/``) in one of :data:`FORMATS`:

``vtk`` (ParaView; needs pyevtk, ``pip install 'micropolar-dem[export]'``)
    VTK XML PolyData per snapshot k (5 digits).  ``particles_<k>.vtp``: one
    vertex per disk at its centre (x, y, 0) with point data ``id``,
    ``radius`` (m), ``displacement`` (m, 3 components, z = 0: the centre's
    move since snapshot 0), ``velocity`` (m/s, 3 components),
    ``theta_p`` (rad: the accumulated rotation since snapshot 0,
    counter-clockwise), ``spin`` (rad/s: the angular velocity, about z), ``stress``
    (N/m, 9 components, row-major 3×3 with σ_αβ in the xy block, α the
    force's component and β the lever's: the particle stress of (1.1),
    σ_p = Σ_c f ⊗ l / A_p, :func:`particle_fields`) and ``cell_interior``
    (1 where the disk's power cell is its share of the specimen; 0, with
    ``stress`` set to 0, where the cell is unbounded or runs outside the
    specimen: the disks of the outline, :func:`particle_fields`).
    ``contacts_<k>.vtp``: the disk centres as points and one line per
    disk–disk contact between its two centres, with cell data ``i``, ``j``
    (disk ids), ``f_n``, ``f_t`` (N: the force j exerts on i in the basis
    n, t; f_n < 0 in compression), ``f_abs`` (|f|, N) and ``mode``
    (:data:`MODE_CODES`: 0 MS, 1 GS+, 2 GS−).
    ``particles.pvd`` and ``contacts.pvd`` collect them; their time is the
    axial strain −ε22 (the history's ``eps22``, from the platens: 0 at
    snapshot 0), so ParaView's time slider reads the axial strain the
    model's figures are plotted against.  In ParaView the disks are the
    Glyph filter (Sphere, Scale Array ``radius``, Scale Factor 2) or the
    Point Gaussian representation (Scale Array ``radius``).
``lammps`` (OVITO, and the tools of LAMMPS and LIGGGHTS users)
    ``particles.dump``: every chosen snapshot in the LAMMPS dump text
    format, each ``ITEM: TIMESTEP`` (the history's ``step``), ``ITEM:
    NUMBER OF ATOMS``, ``ITEM: BOX BOUNDS ff ff pp`` (the disks' bounding
    box; x and y not periodic: a biaxial specimen is bounded by platens and
    a membrane, and ``pp`` would make OVITO join disks across the box;
    z periodic, ±the largest radius, as a 2D LAMMPS box) and ``ITEM: ATOMS``
    with :data:`LAMMPS_COLUMNS`.  OVITO maps id → Particle Identifier, type
    → Particle Type, x y z → Position.X/Y/Z, radius → Radius, vx vy vz →
    Velocity.X/Y/Z, omegaz → Angular Velocity.Z; the rest are user
    properties of the same names: ``theta_p`` (rad), ``ux uy`` (the
    displacement since snapshot 0, m), ``stress_xx stress_xy stress_yx
    stress_yy`` (σ_p, N/m) and ``cell_interior``.  Type 2 is a disk of the
    membrane (``boundary["membrane_ids"]``), type 1 every other disk.
``csv`` (anything)
    The snapshot frames as they are, SI units: ``particles_<k>.csv``
    (:data:`dem.PARTICLE_COLUMNS`: id, x, y, r in m, angle in rad,
    accumulated, vx, vy in m/s, omega the angular velocity in rad/s, the
    snapshot's stored name) and ``contacts_<k>.csv``
    (:data:`dem.CONTACT_COLUMNS`, every contact including the boundaries';
    :class:`dem.Snapshot` documents them), and ``snapshots.csv``: the
    snapshot index with its history row's step, time (s), eps11 and eps22.

Every file is computed from one snapshot and snapshot 0 (the reference of
the displacement and of θ_p), array by array (no loop over disks or
contacts).  An export into a directory that holds an earlier one replaces
its files of the same names and leaves the others (the ``.pvd`` files list
only the snapshots of the latest export).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import continuum
import dem

from ..measures._contact_sums import contact_sums
from ..measures._voids import interior_cells
from ..sources._region import ids_to_index
from ..sources._run_dir import open_run, parse_snapshots

__all__ = ["FORMATS", "MODE_CODES", "LAMMPS_COLUMNS", "ParticleFields", "particle_fields",
           "parse_snapshots", "open_run", "export_run"]

#: the formats of :func:`export_run`
FORMATS = ("vtk", "lammps", "csv")
#: the ``mode`` cell data of contacts_<k>.vtp: dem.MODES in order
MODE_CODES = {m: k for k, m in enumerate(dem.MODES)}
#: the ATOMS columns of the LAMMPS dump
LAMMPS_COLUMNS = ("id", "type", "x", "y", "z", "radius", "vx", "vy", "vz", "omegaz", "theta_p",
                  "ux", "uy", "stress_xx", "stress_xy", "stress_yx", "stress_yy", "cell_interior")
_EXTRA = "pip install 'micropolar-dem[export]'"


@dataclass(frozen=True, eq=False)
class ParticleFields:
    """Per-disk fields of one snapshot, rows of ``snapshot.particles``.

    displacement : (N, 2) ndarray, m
        The centre's move since the reference snapshot.
    theta_p : (N,) ndarray, rad
        The accumulated rotation since the reference, counter-clockwise.
    stress : (N, 2, 2) ndarray, N/m
        σ_p,αβ = Σ_c f_α l_β / A_p (α the force's component, β the
        lever's), the particle stress of (1.1); 0 where not ``cell_interior``.
    cell_interior : (N,) bool ndarray
        The disk's power cell is its share of the specimen (the cells of
        :func:`compare.void_fraction` and :func:`compare.love_weber`).
    """

    displacement: np.ndarray
    theta_p: np.ndarray
    stress: np.ndarray
    cell_interior: np.ndarray


def particle_fields(snapshot, reference) -> ParticleFields:
    """The per-disk fields of ``snapshot`` against ``reference`` (a
    :class:`dem.Snapshot` holding every disk id of ``snapshot``).

    The stress of disk p is σ_p = Σ_c f ⊗ l / A_p (N/m), the particle
    stress of the paper's (1.1) for one disk: f the force on p at contact c
    (disk–disk and boundary), l = x_c − x_p the lever, the numerator
    ``contact_sums(snapshot).stress_area`` (N·m) and A_p the disk's power
    cell (m², :func:`compare.power_tessellation` of all the snapshot's
    disks).  Where that cell is not the disk's share of the specimen
    (``cell_interior`` False: unbounded, or an outline disk's, of the
    membrane or touching a platen or wall, whose unclipped cell runs outside
    the specimen and would give it a stress too small by its excess area;
    :func:`compare.measures._voids.interior_cells`) the stress is 0.
    """
    P, R = snapshot.particles, reference.particles
    rows = ids_to_index(R["id"].to_numpy(), P["id"].to_numpy(), "snapshot particles")
    try:
        cells, inner = interior_cells(snapshot, np.ones(len(P), dtype=bool))
        area = np.where(inner, cells.area, 1.0)
    except ValueError:  # no interior cell at all (a handful of disks): no stress
        inner, area = np.zeros(len(P), dtype=bool), np.ones(len(P))
    stress = np.where(inner[:, None, None],
                      contact_sums(snapshot).stress_area / area[:, None, None], 0.0)
    return ParticleFields(
        displacement=(P[["x", "y"]].to_numpy(dtype=float)
                      - R[["x", "y"]].to_numpy(dtype=float)[rows]),
        theta_p=P["theta_p"].to_numpy(dtype=float) - R["theta_p"].to_numpy(dtype=float)[rows],
        stress=stress, cell_interior=inner)


def _pyevtk():
    try:
        from pyevtk import evtk, vtk
    except ImportError:
        raise ModuleNotFoundError(f"--format vtk needs pyevtk: {_EXTRA}") from None
    return evtk, vtk


def _write_polydata(path: Path, points, *, lines=None, point_data=(), cell_data=()) -> None:
    """``path`` (.vtp): PolyData of ``points`` (N, 3) with one vertex per
    point, or with ``lines`` (C, 2) of point indices; ``point_data`` and
    ``cell_data``: (name, array (N,) or (N, k)) pairs, written with k
    components (raw appended binary, pyevtk's layout)."""
    evtk, vtk = _pyevtk()
    n = len(points)
    conn = (np.arange(n) if lines is None else np.asarray(lines).reshape(-1)).astype(np.int64)
    per = 1 if lines is None else 2
    offsets = np.arange(per, conn.size + 1, per, dtype=np.int64)
    cells = "Verts" if lines is None else "Lines"
    arrays: list[tuple[np.ndarray, int]] = []   # in the order of their headers
    w = vtk.VtkFile(str(path.with_suffix("")), vtk.VtkPolyData)

    def header(name, a):
        a = np.ascontiguousarray(a)
        arrays.append((a, a.shape[1] if a.ndim > 1 else 1))
        w.addHeader(name, a.dtype.name, a.shape[0], arrays[-1][1])

    w.openGrid()
    w.openPiece(npoints=n, nverts=offsets.size if lines is None else 0,
                nlines=0 if lines is None else offsets.size)
    for kind, data in (("Point", point_data), ("Cell", cell_data)):
        if data:
            w.openData(kind, tensors="stress" if any(k == "stress" for k, _ in data) else None)
            for name, a in data:
                header(name, a)
            w.closeData(kind)
    w.openElement("Points")
    header("points", points)
    w.closeElement("Points")
    w.openElement(cells)
    header("connectivity", conn)
    header("offsets", offsets)
    w.closeElement(cells)
    w.closePiece()
    w.closeGrid()
    for a, ncomp in arrays:
        w.appendHeader(a.dtype.name, a.shape[0], ncomp)
        evtk.writeArrayToFile(w.xml.stream, a.reshape(-1))
    w.save()


def _xyz(xy) -> np.ndarray:
    return np.column_stack([xy, np.zeros(len(xy))])


def _stress3(stress) -> np.ndarray:
    out = np.zeros((len(stress), 3, 3))
    out[:, :2, :2] = stress
    return out.reshape(-1, 9)


def _write_vtk(run: dem.Run, ks: list[int], out: Path, ref) -> list[Path]:
    _evtk, vtk = _pyevtk()
    groups = {kind: vtk.VtkGroup(str(out / kind)) for kind in ("particles", "contacts")}
    eps22 = run.history["eps22"].to_numpy(dtype=float)
    written = []
    for k in ks:
        s = run.snapshot(k)
        P, C = s.particles, s.contacts
        f = particle_fields(s, ref)
        points = _xyz(P[["x", "y"]].to_numpy(dtype=float))
        pdata = [("id", P["id"].to_numpy(np.int64)), ("radius", P["r"].to_numpy(float)),
                 ("displacement", _xyz(f.displacement)),
                 ("velocity", _xyz(P[["vx", "vy"]].to_numpy(float))),
                 ("theta_p", f.theta_p), ("spin", P["spin"].to_numpy(float)),
                 ("stress", _stress3(f.stress)),
                 ("cell_interior", f.cell_interior.astype(np.uint8))]
        C = C[C["j"].to_numpy() >= 0]
        ij = C[["i", "j"]].to_numpy(np.int64)
        ids = P["id"].to_numpy()
        lines = np.column_stack([ids_to_index(ids, ij[:, 0], "contacts.i"),
                                 ids_to_index(ids, ij[:, 1], "contacts.j")])
        fn, ft = C["fn"].to_numpy(float), C["ft"].to_numpy(float)
        cdata = [("i", ij[:, 0].copy()), ("j", ij[:, 1].copy()), ("f_n", fn), ("f_t", ft),
                 ("f_abs", np.hypot(fn, ft)),
                 ("mode", C["mode"].map(MODE_CODES).to_numpy(np.int8))]
        for kind, kw in (("particles", dict(point_data=pdata)),
                         ("contacts", dict(lines=lines, cell_data=cdata))):
            path = out / f"{kind}_{k:05d}.vtp"
            _write_polydata(path, points, **kw)
            groups[kind].addFile(str(path), sim_time=0.0 - eps22[k])  # 0.0 -: never "-0.0"
            written.append(path)
    for kind, g in groups.items():
        g.save()
        written.append(out / f"{kind}.pvd")
    return written


def _lammps_table(s, ref) -> tuple[np.ndarray, tuple[float, ...]]:
    P = s.particles
    f = particle_fields(s, ref)
    n = len(P)
    x, y, r = (P[c].to_numpy(float) for c in ("x", "y", "r"))
    membrane = np.isin(P["id"].to_numpy(), np.asarray(s.boundary.get("membrane_ids", [])))
    zero = np.zeros(n)
    table = np.column_stack([P["id"].to_numpy(float), 1.0 + membrane, x, y, zero, r,
                             P["vx"].to_numpy(float), P["vy"].to_numpy(float), zero,
                             P["spin"].to_numpy(float), f.theta_p, f.displacement,
                             f.stress.reshape(n, 4), f.cell_interior])
    box = ((x - r).min(), (x + r).max(), (y - r).min(), (y + r).max(), -r.max(), r.max())
    return table, box


def _write_lammps(run: dem.Run, ks: list[int], out: Path, ref) -> list[Path]:
    path = out / "particles.dump"
    fmt = ["%d", "%d"] + ["%.17g"] * (len(LAMMPS_COLUMNS) - 3) + ["%d"]
    steps = run.history["step"].to_numpy()
    with open(path, "w") as fh:
        for k in ks:
            table, box = _lammps_table(run.snapshot(k), ref)
            fh.write(f"ITEM: TIMESTEP\n{int(steps[k])}\nITEM: NUMBER OF ATOMS\n{len(table)}\n"
                     "ITEM: BOX BOUNDS ff ff pp\n"
                     + "".join(f"{lo:.17g} {hi:.17g}\n" for lo, hi in zip(box[::2], box[1::2]))
                     + "ITEM: ATOMS " + " ".join(LAMMPS_COLUMNS) + "\n")
            np.savetxt(fh, table, fmt=fmt)
    return [path]


def _write_csv(run: dem.Run, ks: list[int], out: Path, _ref) -> list[Path]:
    written = []
    for k in ks:
        s = run.snapshot(k)
        for kind, frame in (("particles", s.particles), ("contacts", s.contacts)):
            path = out / f"{kind}_{k:05d}.csv"
            frame.to_csv(path, index=False, float_format="%.17g")
            written.append(path)
    index = run.history.loc[ks, ["step", "time", "eps11", "eps22"]]
    index.insert(0, "snapshot", ks)
    index.to_csv(out / "snapshots.csv", index=False, float_format="%.17g")
    return written + [out / "snapshots.csv"]


_WRITERS = {"vtk": _write_vtk, "lammps": _write_lammps, "csv": _write_csv}


def export_run(run_dir: str | os.PathLike, fmt: str, snapshots: str | None = None,
               out: str | os.PathLike | None = None) -> list[Path]:
    """Write snapshots of the DEM run of ``run_dir`` (:func:`open_run`) in
    format ``fmt`` (:data:`FORMATS`; module text) into ``out`` (default
    ``run_dir/export/<fmt>``); ``snapshots``: the ``--snapshots`` text
    (:func:`parse_snapshots`; None: all).  Returns the files written.

    Every input is checked before anything is written: a missing run
    (FileNotFoundError), a bad ``fmt``, ``snapshots`` or ``out``
    (ValueError), pyevtk missing for ``vtk`` (ModuleNotFoundError naming the
    extra to install).
    """
    if fmt not in FORMATS:
        raise ValueError(f"--format {fmt!r}; expected one of {list(FORMATS)}")
    run = open_run(run_dir)
    if run.n_snapshots == 0:
        raise ValueError(f"{run.path}: the run has no snapshots yet")
    ks = parse_snapshots(snapshots, run.n_snapshots)
    if fmt == "vtk":
        _pyevtk()
    out = continuum.check_output_dir(Path(run_dir) / "export" / fmt if out is None else out)
    out.mkdir(parents=True, exist_ok=True)
    return _WRITERS[fmt](run, ks, out, run.snapshot(0))
