"""Run directories: ``run_biaxial`` writes one, ``load_run`` reads it.

Layout of a run directory::

    config.json        BiaxialConfig fields (SI)
    packing.npz        the packing the run started from (dem.load_packing)
    history.csv        one row per output step (columns: HISTORY_COLUMNS; stresses
                       averaged over the interval ending at the row)
    snapshots/snapshot_00000.npz ...   one per history row (dem.Snapshot.load)
    checkpoint.npz     dynamic state at the last checkpoint (internal units)
    status.json        {"state": "running" | "completed" | "interrupted" | "failed", "message", ...}
    stiffness.json     spring law only: kn_over_p = kn / p and <delta>/R at the start of loading

Every file is written atomically (temporary file, then ``os.replace``) with the
mode of ``open(path, "w")`` (0o666 & ~umask); JSON is strict (NaN written null).
"""

from __future__ import annotations

import io
import json
import math
import os
import signal
import threading
import time
import warnings
from pathlib import Path
from typing import Any

import pandas as pd

from ._biaxial import INERTIAL_MAX, Biaxial, SimulationError
from ._config import BiaxialConfig
from ._io import DemFileError, atomic_save_npz, atomic_write_text, load_npz, strict_json
from ._packing import Packing, load_packing, make_packing
from ._snapshot import RENAMED_PARTICLE_COLUMNS, Snapshot, renamed_arrays

__all__ = ["run_biaxial", "load_run", "Run", "HISTORY_COLUMNS"]

#: columns of history.csv, one row per output step (docs/dem.md, "Measurements").
#: The stress columns (sigma11, sigma22, sigma12, sigma*_lw, sigma*_b, q_over_p)
#: are time averages over the output interval that ends at the row (sampled
#: every ``stress_sample_every`` steps; ``averaged_samples`` of them; row 0:
#: the second half of the hold), so half an interval behind the row's strain;
#: inertial_number uses that averaged stress.  Everything else (step, time,
#: strains, void_fraction, Z, Z_mech, n_contacts, sliding_fraction,
#: kinetic_energy*, width, height, area, delta_mean_over_R) is the state at
#: the output step, the instant of the row's snapshot, whose own contacts
#: give the stress at that instant.
HISTORY_COLUMNS = (
    "step", "time", "eps11", "eps22", "sigma11", "sigma22", "sigma12",
    "sigma11_lw", "sigma22_lw", "sigma12_lw", "sigma21_lw",
    "sigma11_b", "sigma22_b", "sigma12_b", "sigma21_b", "q_over_p",
    "void_fraction", "Z", "Z_mech", "n_contacts", "sliding_fraction",
    "inertial_number", "kinetic_energy", "kinetic_energy_ratio", "width", "height",
    "area", "averaged_samples", "delta_mean_over_R",
)
#: the model's R kn / |f_initial| (paper: f_initial = -R kn / 20, overlap R / 20)
MODEL_R_KN_OVER_F_INITIAL = 20.0
_CHECK_EVERY = 50  # steps between checks for non-finite values, blow-up, escape
_PROGRESS_EVERY = 200


def _snap_name(k: int) -> str:
    return f"snapshot_{k:05d}.npz"


class Run:
    """A run directory, read lazily.

    Attributes
    ----------
    path : Path
    config : BiaxialConfig
    history : pandas.DataFrame
        One row per output step (:data:`HISTORY_COLUMNS`); SI units (time s,
        stress N/m, energy J); the stresses are averages over the output
        interval that ends at the row, the rest the state at the row's
        snapshot.
    status : dict
    """

    def __init__(self, path: str | os.PathLike) -> None:
        path = Path(path)
        if not path.is_dir():
            raise FileNotFoundError(f"{path}: run directory not found")
        cfg_file = path / "config.json"
        if not cfg_file.is_file():
            raise FileNotFoundError(f"{cfg_file}: not a dem run directory (config.json missing)")
        try:
            self.config = BiaxialConfig.from_json(cfg_file.read_text(), where=str(cfg_file))
        except (json.JSONDecodeError, TypeError, ValueError) as exc:
            raise DemFileError(f"{cfg_file}: corrupted run configuration ({exc})") from exc
        self.path = path
        hist = path / "history.csv"
        if hist.is_file():
            try:
                self.history = pd.read_csv(hist)
            except Exception as exc:
                raise DemFileError(f"{hist}: corrupted history ({exc})") from exc
            if "q_over_p" not in self.history and "stress_ratio" in self.history:
                # runs written before the rename: the same q/p under its old name
                self.history = self.history.rename(columns={"stress_ratio": "q_over_p"})
            missing = [c for c in HISTORY_COLUMNS if c not in self.history.columns]
            if missing == ["delta_mean_over_R"]:  # written before the spring law existed
                self.history["delta_mean_over_R"] = float("nan")
            elif missing:
                raise DemFileError(f"{hist}: corrupted history, missing columns {missing}")
        else:
            self.history = pd.DataFrame(columns=list(HISTORY_COLUMNS))
        st = path / "status.json"
        self.status: dict[str, Any] = json.loads(st.read_text()) if st.is_file() else {}

    @property
    def stiffness(self) -> dict[str, float]:
        """Spring law: kn_over_p = kn / p, <delta>/R and R/<delta> at the
        start of the biaxial stage, beside the model's R kn / |f_initial| =
        20 (stiffness.json, where a NaN is written null: read back as NaN;
        a file of before the rename has kn / p as ``kappa``, read as
        kn_over_p); empty for the rigid law or before the hold ended."""
        f = self.path / "stiffness.json"
        info = json.loads(f.read_text()) if f.is_file() else {}
        return {"kn_over_p" if k == "kappa" else k: math.nan if v is None else v
                for k, v in info.items()}

    @property
    def n_snapshots(self) -> int:
        """Number of output steps (rows of :attr:`history`, one snapshot each)."""
        return int(len(self.history))

    def snapshot(self, k: int) -> Snapshot:
        """Snapshot of output step ``k`` (0 = isotropic state before loading;
        negative k counts from the end)."""
        n = self.n_snapshots
        if not -n <= k < n:
            raise IndexError(f"snapshot index {k} out of range for {n} snapshots")
        k %= n
        return Snapshot.load(self.path / "snapshots" / _snap_name(k))

    def packing(self) -> Packing:
        """The packing the run started from."""
        return load_packing(self.path / "packing.npz")

    def __repr__(self) -> str:
        return f"Run({str(self.path)!r}, n_snapshots={self.n_snapshots}, status={self.status.get('state')!r})"


def load_run(out_dir: str | os.PathLike) -> Run:
    """Open a run directory written by :func:`run_biaxial`.

    A missing directory raises ``FileNotFoundError``; a corrupted file raises
    :class:`dem.DemFileError` (a ``ValueError``); both name the path.
    """
    return Run(out_dir)


def _write_status(path: Path, state: str, **extra: Any) -> None:
    atomic_write_text(path / "status.json", strict_json({"state": state, **extra}, indent=2))


def _write_history(path: Path, rows: list[dict[str, float]]) -> None:
    df = pd.DataFrame(rows, columns=list(HISTORY_COLUMNS))
    buf = io.StringIO()
    df.to_csv(buf, index=False, float_format="%.17g")
    atomic_write_text(path / "history.csv", buf.getvalue())


def _write_stiffness(path: Path, cfg: BiaxialConfig, row: dict[str, float]) -> None:
    """stiffness.json: the dimensionless stiffness of a spring-law run at
    the start of the biaxial stage (history row 0)."""
    d = row["delta_mean_over_R"]
    info = {"kn_over_p": cfg.kn_over_p, "kn_N_per_m": cfg.kn,
            "confining_pressure_N_per_m": cfg.confining_pressure,
            "delta_mean_over_R": d, "R_over_delta_mean": 1.0 / d if d > 0 else float("nan"),
            "model_R_kn_over_abs_f_initial": MODEL_R_KN_OVER_F_INITIAL}
    atomic_write_text(path / "stiffness.json", strict_json(info, indent=2))


def run_biaxial(config: BiaxialConfig, out_dir: str | os.PathLike, progress: bool = True,
                resume: bool = False, packing: Packing | None = None,
                overwrite: bool = False) -> Run:
    """Run the biaxial test of ``config`` and write the run directory.

    Parameters
    ----------
    config : BiaxialConfig
    out_dir : path
        Run directory (created).
    progress : bool
        Show a tqdm bar (axial strain, stress ratio q/p, steps/s).
    resume : bool
        Continue an interrupted run from its last checkpoint; history rows
        and snapshots after the checkpoint are dropped and recomputed, so
        none is lost or duplicated.  The continued run is statistically,
        not bitwise, equal to an uninterrupted one: pymunk's contact cache
        (warm-start impulses) is not part of the checkpoint.
    packing : Packing or None
        A packing to start from (shared between variants); ``None`` makes
        one with :func:`make_packing`.  Must match ``config.packing_key()``.
    overwrite : bool
        Allow starting afresh in a non-empty directory.

    Returns
    -------
    Run

    Raises
    ------
    SimulationError
        Non-finite values, kinetic-energy blow-up, an escaped disk or
        I > 1e-2; the message names the step; files written so far stay.
    """
    out = Path(out_dir)
    if resume and (out / "checkpoint.npz").is_file():
        return _resume(config, out, progress)
    if out.exists() and any(out.iterdir()) and not overwrite and not resume:
        raise FileExistsError(f"{out}: run directory exists and is not empty "
                              "(use resume=True or overwrite=True)")
    out.mkdir(parents=True, exist_ok=True)
    (out / "snapshots").mkdir(exist_ok=True)
    for f in (out / "snapshots").glob("snapshot_*.npz"):
        f.unlink()
    for name in ("history.csv", "checkpoint.npz", "status.json", "stiffness.json"):
        if (out / name).exists():
            (out / name).unlink()
    if packing is None:
        packing = make_packing(config, progress=progress)
    elif packing.key != config.packing_key():
        diff = sorted(k for k in config.packing_key() if packing.key.get(k) != config.packing_key()[k])
        raise ValueError(f"packing was made for other values of {diff}: "
                         f"{ {k: packing.key.get(k) for k in diff} } vs "
                         f"{ {k: config.packing_key()[k] for k in diff} }")
    atomic_write_text(out / "config.json", config.to_json())
    packing.save(out / "packing.npz")
    sim = Biaxial(config, packing)
    loop = _Loop(config, out, sim, rows=[], k_next=0, ref=None)
    return loop.run(progress)


def _resume(config: BiaxialConfig, out: Path, progress: bool) -> Run:
    run = Run(out)
    if run.config != config:
        raise ValueError(f"{out}: cannot resume, the run was started with another configuration")
    if run.status.get("state") == "completed":
        return run
    arrays, meta = load_npz(out / "checkpoint.npz")
    arrays = renamed_arrays(arrays, RENAMED_PARTICLE_COLUMNS)   # a checkpoint of before the rename
    missing = [k for k in ("pos", "theta_p", "vel", "spin") if k not in arrays]
    if missing:
        raise DemFileError(f"{out / 'checkpoint.npz'}: corrupted NPZ file, missing arrays {missing}")
    k_next = int(meta["k_next"])
    rows = run.history.to_dict("records")[:k_next]
    if len(rows) != k_next:
        raise DemFileError(f"{out / 'history.csv'}: has {len(rows)} rows, the checkpoint needs {k_next}")
    for f in (out / "snapshots").glob("snapshot_*.npz"):
        if int(f.stem.split("_")[1]) >= k_next:
            f.unlink()
    absent = [k for k in range(k_next) if not (out / "snapshots" / _snap_name(k)).is_file()]
    if absent:
        raise DemFileError(f"{out / 'snapshots'}: snapshots {absent} missing before the checkpoint")
    _write_history(out, rows)
    packing = run.packing()
    sim = Biaxial(config, packing, state=arrays)
    sim.set_platen_speed(float(arrays["platen_speed"]))
    loop = _Loop(config, out, sim, rows=rows, k_next=k_next, ref=meta["ref"])
    loop.resumed = True
    return loop.run(progress)


class _Loop:
    """The output loop: hold, then load with snapshots and checkpoints."""

    def __init__(self, config: BiaxialConfig, out: Path, sim: Biaxial, rows: list,
                 k_next: int, ref: dict | None) -> None:
        self.cfg = config
        self.out = out
        self.sim = sim
        self.rows = rows
        self.k_next = k_next
        self.ref = ref  # H0, W0, rate, steps_per_output, n_outputs, hold_end
        self.resumed = False
        self.last_ckpt = time.monotonic()

    def run(self, progress: bool) -> Run:
        _write_status(self.out, "running", step=self.sim.step_count)
        old_handler = None
        if threading.current_thread() is threading.main_thread():
            def _on_term(signum, frame):  # kill (SIGTERM) ends like Ctrl-C
                raise KeyboardInterrupt(f"signal {signum}")
            old_handler = signal.signal(signal.SIGTERM, _on_term)
        try:
            return self._run(progress)
        finally:
            if old_handler is not None:
                signal.signal(signal.SIGTERM, old_handler)

    def _run(self, progress: bool) -> Run:
        cfg, sim = self.cfg, self.sim
        try:
            if self.k_next == 0:
                # hold: platens servo-controlled to the confining pressure (the
                # switch from compaction walls to this boundary relaxes the
                # axial stress); the first row averages the second half
                rate = cfg.inertial_number  # internal units: I = strain rate
                v_max = 0.5 * rate * sim.height
                for s in range(cfg.hold_steps):
                    if s == cfg.hold_steps // 2:
                        sim.take_interval()
                    sim.servo_platens(v_max)
                    sim.step()
                    if sim.step_count % _CHECK_EVERY == 0:
                        sim.check()
                sim.set_platen_speed(0.0)
                spo = max(1, int(round(cfg.output_every / (rate * sim.dt))))
                self.ref = {"H0": sim.height, "W0": sim.width, "rate": rate,
                            "steps_per_output": spo,
                            "n_outputs": int(round(cfg.axial_strain_max / cfg.output_every)),
                            "hold_end": sim.step_count}
                self._output()
                sim.set_platen_speed(0.5 * rate * self.ref["H0"])
                self._checkpoint()
            self._load(progress)
        except SimulationError as exc:
            _write_status(self.out, "failed", step=sim.step_count, message=str(exc),
                          n_snapshots=len(self.rows))
            raise
        except BaseException as exc:  # KeyboardInterrupt, kill signals raised as exceptions
            _write_status(self.out, "interrupted", step=sim.step_count, message=repr(exc),
                          n_snapshots=len(self.rows))
            raise
        self._checkpoint()
        _write_status(self.out, "completed", step=sim.step_count, n_snapshots=len(self.rows))
        return Run(self.out)

    def _load(self, progress: bool) -> None:
        cfg, sim, ref = self.cfg, self.sim, self.ref
        assert ref is not None                  # set by _run's hold or by the resumed checkpoint
        spo, n_out = ref["steps_per_output"], ref["n_outputs"]
        total = spo * n_out
        done0 = sim.step_count - ref["hold_end"]
        bar = None
        if progress:
            from tqdm.auto import tqdm
            bar = tqdm(total=total, initial=done0, unit="step", desc="biaxial", smoothing=0.1)
        t_last, s_last = time.monotonic(), sim.step_count
        try:
            while self.k_next <= n_out:
                target = ref["hold_end"] + self.k_next * spo
                while sim.step_count < target:
                    sim.step()
                    if sim.step_count % _CHECK_EVERY == 0:
                        sim.check()
                    if bar is not None and sim.step_count % _PROGRESS_EVERY == 0:
                        now = time.monotonic()
                        sps = (sim.step_count - s_last) / max(now - t_last, 1e-9)
                        t_last, s_last = now, sim.step_count
                        last = self.rows[-1] if self.rows else {}
                        bar.set_postfix(eps22=f"{(sim.height - ref['H0']) / ref['H0']:.4f}",
                                        q_p=f"{last.get('q_over_p', float('nan')):.3f}",
                                        steps_s=f"{sps:.0f}", refresh=False)
                        bar.update(_PROGRESS_EVERY)
                self._output()
                if time.monotonic() - self.last_ckpt >= cfg.checkpoint_every_s:
                    self._checkpoint()
        finally:
            if bar is not None:
                bar.close()

    def _output(self) -> None:
        """Measure, write snapshot k and the history, advance k."""
        cfg, sim, ref = self.cfg, self.sim, self.ref
        assert ref is not None                  # set by _run's hold or by the resumed checkpoint
        u = sim.units
        k = self.k_next
        ke_ratio = sim.check()
        avg = sim.take_interval()
        snap, ct = sim.snapshot({"k": k, "step": sim.step_count})
        z, zm, sl, nc = sim.coordination(ct)
        h, w = sim.height, sim.width
        s11, s21 = avg["lat"]
        s12, s22 = avg["plat"]
        lw = avg["lw"]
        bnd = avg["bnd"]
        p = -0.5 * (s11 + s22)
        inertial = ref["rate"] / math.sqrt(p) if p > 0 else float("inf")
        if k > 0 and inertial > INERTIAL_MAX:
            raise SimulationError(f"inertial number {inertial:.3g} > {INERTIAL_MAX:g} at step "
                                  f"{sim.step_count} (mean stress {p * u.stress:.4g} N/m)")
        if k > 0 and inertial > 1e-3:
            warnings.warn(f"inertial number {inertial:.3g} > 1e-3 at step {sim.step_count}: "
                          "not quasi-static", RuntimeWarning, stacklevel=2)
        row = {
            "step": sim.step_count,
            "time": (sim.step_count - ref["hold_end"]) * sim.dt * u.time,
            "eps11": (w - ref["W0"]) / ref["W0"], "eps22": (h - ref["H0"]) / ref["H0"],
            "sigma11": s11 * u.stress, "sigma22": s22 * u.stress, "sigma12": s12 * u.stress,
            "sigma11_lw": lw[0, 0] * u.stress, "sigma22_lw": lw[1, 1] * u.stress,
            "sigma12_lw": lw[0, 1] * u.stress, "sigma21_lw": lw[1, 0] * u.stress,
            "sigma11_b": bnd[0, 0] * u.stress, "sigma22_b": bnd[1, 1] * u.stress,
            "sigma12_b": bnd[0, 1] * u.stress, "sigma21_b": bnd[1, 0] * u.stress,
            "q_over_p": (s11 - s22) / (-(s11 + s22)) if s11 + s22 != 0 else float("nan"),
            "void_fraction": 1.0 - sim.disk_area / sim.area,
            "Z": z, "Z_mech": zm, "n_contacts": nc, "sliding_fraction": sl,
            "inertial_number": inertial,
            "kinetic_energy": sim.kinetic_energy() * u.energy,
            "kinetic_energy_ratio": ke_ratio,
            "width": w * u.length, "height": h * u.length, "area": sim.area * u.length ** 2,
            "averaged_samples": avg["steps"],
            "delta_mean_over_R": sim.mean_overlap(ct),
        }
        if k == 0 and cfg.spring:
            _write_stiffness(self.out, cfg, row)
        snap.meta.update({"time": row["time"], "eps22": row["eps22"], "eps11": row["eps11"]})
        snap.save(self.out / "snapshots" / _snap_name(k))
        self.rows.append(row)
        _write_history(self.out, self.rows)
        self.k_next = k + 1

    def _checkpoint(self) -> None:
        st = self.sim.state()
        atomic_save_npz(self.out / "checkpoint.npz", st,
                        meta={"k_next": self.k_next, "ref": self.ref, "format": "dem.checkpoint/1"})
        self.last_ckpt = time.monotonic()
