"""Shared helpers for the compare tests (synthetic contact sets, strict JSON,
a tiny paired scenario and its run under a umask)."""

from __future__ import annotations

import json
import stat
import subprocess
import sys

import numpy as np

import continuum

PAPER = (continuum.SCENARIO_DIR / "paper.toml").read_text()


def tiny_paired_text() -> str:
    """The paper's scenario cut down: the model coarse (increments of 0.1 %,
    angles every 0.5°) and its band stage to shear 0.02, 200 disks to 0.3 % in 3 snapshots after the first, the report's figures
    as PNG files only (one drawing per figure); ends in its [compare] table."""
    text = PAPER.replace("max_band_shear = 0.8", "max_band_shear = 0.02")
    text = text.replace("d_eps22 = -2.5e-4", "d_eps22 = -1.0e-3\nangle_step_deg = 0.5")
    text = text.replace("n_particles = 4000", "n_particles = 200\nhold_steps = 200")
    text = text.replace("axial_strain_max = 0.15", "axial_strain_max = 0.003")
    text = text.replace("output_every = 0.0025", "output_every = 0.001")
    return text + '\n[compare]\nfigure_files = ["png"]\n'


def small_scenario(tmp_path, name: str, axial_strain_max: str, output_every: str | None = None):
    """The shipped scenario ``name`` (written with 2000 disks to 10 %) cut
    down: 200 disks to ``axial_strain_max`` (snapshots every
    ``output_every`` if given), the model coarse (increments of 0.1 %,
    angles every 0.5°, band stage to shear 0.02), the report's figures as
    PNG files only; written to ``tmp_path/<name>-small.toml``."""
    text = (continuum.SCENARIO_DIR / f"{name}.toml").read_text()
    changes = [("n_particles = 2000", "n_particles = 200\nhold_steps = 200"),
               ("axial_strain_max = 0.10", f"axial_strain_max = {axial_strain_max}"),
               ("max_band_shear = 0.8", "max_band_shear = 0.02"),
               ("d_eps22 = -2.5e-4", "d_eps22 = -1.0e-3\nangle_step_deg = 0.5"),
               ("[compare]\n", "[compare]\nfigure_files = [\"png\"]\n")]
    if output_every is not None:
        changes.append(("output_every = 0.0025", f"output_every = {output_every}"))
    for old, new in changes:
        assert old in text, (name, old)
        text = text.replace(old, new)
    f = tmp_path / f"{name}-small.toml"
    f.write_text(text)
    return f


def run_with_umask(sc, out, umask: int) -> dict:
    """`mpdem run sc --out out` in a child process with umask ``umask`` (the
    test process's is left alone); the mode of every file of ``out`` after it."""
    code = ("import os, sys; os.umask(int(sys.argv[1])); "
            "from compare.workbench._cli import main; sys.exit(main(sys.argv[2:]))")
    r = subprocess.run([sys.executable, "-c", code, str(umask), "run", str(sc), "--out", str(out),
                        "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return {str(f.relative_to(out)): stat.S_IMODE(f.stat().st_mode)
            for f in out.rglob("*") if f.is_file()}


def strict_loads(text: str):
    """``json.loads`` that refuses NaN, Infinity and -Infinity (not JSON)."""
    def refuse(c):
        raise ValueError(f"non-strict JSON constant {c}")
    return json.loads(text, parse_constant=refuse)


def sample_directions(rng, n, a, theta0):
    """n directions from E(θ) = (1/2π)[1 + a cos 2(θ − θ0)] on [0, 2π) (rejection)."""
    out = np.empty(0)
    while out.size < n:
        th = rng.uniform(0.0, 2 * np.pi, 2 * n)
        keep = rng.uniform(0.0, 1.0 + a, th.size) < 1.0 + a * np.cos(2 * (th - theta0))
        out = np.concatenate([out, th[keep]])
    return out[:n]
