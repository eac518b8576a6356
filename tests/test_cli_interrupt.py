"""Interrupts of ``mpdem run`` with real signals to a subprocess on a tiny DEM
run: SIGINT and SIGTERM give one line (what was kept, the resume command)
and exit 130/143 with status.json "interrupted"; after SIGKILL the status
stays "running", ``report``/``show`` refuse unless ``--partial`` (then
the run is "incomplete (interrupted)"); a resume loses at most one
snapshot interval and completes."""

from __future__ import annotations

import json
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

import continuum
from compare.workbench._cli import main as mpdem
from dem._io import load_npz

PAPER = (continuum.SCENARIO_DIR / "paper.toml").read_text()
N_OUTPUTS = 12  # snapshots after the isotropic one


def tiny_scenario(tmp_path: Path) -> Path:
    """The paper model, coarse (increments of 0.1 %, angles every 0.5°, band
    stage cut at shear 0.02), and 200 disks to 1.2 % in 12 snapshots (a few
    seconds each); the report's figures written as PNG files only."""
    text = PAPER.replace("max_band_shear = 0.8", "max_band_shear = 0.02")
    text = text.replace("d_eps22 = -2.5e-4", "d_eps22 = -1.0e-3\nangle_step_deg = 0.5")
    text = text.replace("n_particles = 4000", "n_particles = 200\nhold_steps = 200")
    text = text.replace("axial_strain_max = 0.15", f"axial_strain_max = {N_OUTPUTS / 1000}")
    text = text.replace("output_every = 0.0025", "output_every = 0.001")
    text += '\n[compare]\nfigure_files = ["png"]\n'  # no SVG: one drawing per figure
    f = tmp_path / "tiny.toml"
    f.write_text(text)
    return f


def _default_sigint() -> None:
    # a shell starts background jobs with SIGINT ignored, and Python then installs no
    # KeyboardInterrupt handler: give the child the disposition of a foreground program
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(scenario: Path, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "compare", "run", str(scenario),
                             "--out", str(out), "--quiet", *extra], preexec_fn=_default_sigint,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_snapshots(p: subprocess.Popen, out: Path, n: int, timeout: float = 120.0) -> None:
    hist = out / "dem" / "history.csv"
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        assert p.poll() is None, p.communicate()
        if hist.is_file() and len(hist.read_text().splitlines()) - 1 >= n:
            return
        time.sleep(0.05)
    raise AssertionError(f"no {n} snapshots within {timeout} s")


def _status(out: Path) -> tuple[str, str]:
    return tuple(json.loads((d / "status.json").read_text())["state"] for d in (out, out / "dem"))


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_gives_one_line_exit_code_and_a_resumable_run(tmp_path, sig, code):
    sc = tiny_scenario(tmp_path)
    out = tmp_path / "run"
    p = _start(sc, out, "--only", "dem")
    _wait_for_snapshots(p, out, 3)
    p.send_signal(sig)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == code, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    n = len(pd.read_csv(out / "dem" / "history.csv"))
    strain = -pd.read_csv(out / "dem" / "history.csv")["eps22"].iloc[-1]
    resume = (f"mpdem run {shlex.quote(str(out / 'scenario.toml'))} --out "
              f"{shlex.quote(str(out))} --resume --only dem")
    assert lines[0] == (f"mpdem run: interrupted by {sig.name}; kept in {out}: dem/ ({n} "
                        f"snapshots to axial strain {100 * strain:.2f} %); resume with: {resume}")
    assert _status(out) == ("interrupted", "interrupted")
    assert (out / "run.log").read_text().splitlines()[-1][21:] == lines[0]  # logged too
    # a checkpoint at every snapshot: the resume restarts from the last snapshot, or
    # from the one before if the signal came between a snapshot and its checkpoint
    _, meta = load_npz(out / "dem" / "checkpoint.npz", required=())
    assert n - 1 <= int(meta["k_next"]) <= n
    if sig == signal.SIGINT:  # resume once (the same code path for both)
        argv = shlex.split(resume)[1:] + ["--quiet"]
        assert mpdem(argv) == 0
        assert _status(out) == ("completed", "completed")
        assert len(pd.read_csv(out / "dem" / "history.csv")) == N_OUTPUTS + 1


def test_after_sigkill_report_and_show_refuse_unless_partial(tmp_path, capsys):
    sc = tiny_scenario(tmp_path)
    out = tmp_path / "run"
    p = _start(sc, out)
    _wait_for_snapshots(p, out, 3)
    os.kill(p.pid, signal.SIGKILL)
    p.communicate(timeout=60)
    assert _status(out) == ("running", "running")
    resume = (f"mpdem run {shlex.quote(str(out / 'scenario.toml'))} --out "
              f"{shlex.quote(str(out))} --resume")
    for cmd in ("report", "show"):
        assert mpdem([cmd, str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert err == (f"mpdem {cmd}: {out}: the run is running (killed, or still running), "
                       f"DEM running; resume with: {resume}; or add --partial to use what is there")
    n = len(pd.read_csv(out / "dem" / "history.csv"))
    _, meta = load_npz(out / "dem" / "checkpoint.npz", required=())
    assert n - 1 <= int(meta["k_next"]) <= n  # at most one snapshot interval is lost
    assert mpdem(["report", str(out), "--partial"]) == 0
    strain = -pd.read_csv(out / "dem" / "history.csv")["eps22"].iloc[-1]
    page = (out / "compare" / "report.html").read_text()
    what = (f"the run is incomplete (interrupted); the DEM reached an axial strain of "
            f"{100 * strain:.2f} % ({n} snapshots)")
    assert f'<body><p class="warn" id="partial"><b>PARTIAL</b>: {what}</p>' in page
    capsys.readouterr()
    assert mpdem(["show", str(out), "--partial"]) == 0
    assert capsys.readouterr().out.startswith(f"PARTIAL: {what}\n")


def test_ctrl_c_of_python_m_continuum(tmp_path):
    """Ctrl-C while the model computes: one line, exit 130."""
    p = subprocess.Popen([sys.executable, "-u", "-m", "continuum", "paper", "--quiet",
                          "--out", str(tmp_path / "model")], preexec_fn=_default_sigint,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in p.stdout:  # the summary of the isotropic state comes just before the run
        if line.startswith("isotropic state"):
            break
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    _, stderr = p.communicate(timeout=60)
    assert p.returncode == 130
    assert stderr.strip().splitlines() == [
        "python -m continuum: interrupted; the result is written only at the end, "
        f"run again: python -m continuum paper --out {tmp_path / 'model'}"]
    assert not (tmp_path / "model").exists()


def test_interrupt_in_the_model_phase_and_of_a_sweep(tmp_path, capsys, monkeypatch):
    """In-process: Ctrl-C while the model computes, and during a sweep."""
    import compare.workbench._cli

    def interrupt(*_a, **_k):
        raise KeyboardInterrupt

    monkeypatch.setattr(continuum, "biaxial_from_scenario", interrupt)
    out = tmp_path / "run"
    # different-materials runs the model first (it is not calibrated on the DEM)
    assert mpdem(["run", "different-materials", "--out", str(out), "--quiet"]) == 130
    resume = f"mpdem run {out / 'scenario.toml'} --out {out} --resume"
    assert capsys.readouterr().err.strip() == (
        f"mpdem run: interrupted by SIGINT; kept in {out}: nothing computed yet; "
        f"resume with: {resume}")
    status = json.loads((out / "status.json").read_text())
    assert (status["state"], status["phase"]) == ("interrupted", "model")
    monkeypatch.setattr(compare.workbench._cli, "sweep", interrupt)
    assert mpdem(["sweep", "quick", "--set", "dem.seed=1,2", "--out", str(tmp_path / "sw")]) == 130
    assert capsys.readouterr().err.strip() == (
        f"mpdem sweep: interrupted by SIGINT; the finished variants are kept in "
        f"{tmp_path / 'sw'}/<index>/, sweep.csv is not written; run the sweep again to redo it")
