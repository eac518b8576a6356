"""The scripts of examples/ run as a user would (a subprocess in an empty
directory) and print the numbers their docstrings promise, checked here
against expectations derived independently of the code they call."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = ("model_alone", "dem_alone", "compare_runs", "compare_saved")


def _run(name: str, cwd: Path, *args: str) -> str:
    env = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(REPO / "examples" / f"{name}.py"), *args], cwd=cwd,
                       env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout


def _num(pattern: str, text: str) -> list[float]:
    m = re.search(pattern, text)
    assert m, (pattern, text)
    return [float(g) for g in m.groups()]


def _q_over_p(s11, s22):
    return (s11 - s22) / (-s11 - s22)


def test_every_example_says_what_it_shows_and_how_to_run_it():
    for name in EXAMPLES:
        text = (REPO / "examples" / f"{name}.py").read_text()
        doc = text.split('"""')[1]
        assert "Shows" in doc and f"python examples/{name}.py" in doc, name


def test_model_alone(tmp_path):
    out = _run("model_alone", tmp_path)
    # (2.13) at ε = 0 with (2.15)–(2.16): σ = (1 − ν0) N(ν0) f_initial / (2πR),
    # N = [36 − 4π√3 − π²/(1 − ν0)]/(6 − π√3); ν0 = 0.2, R = 5 mm, f_initial = −R kn/20
    nu0, R = 0.2, 0.005
    f0 = -R * 4e7 / 20
    N = (36 - 4 * math.pi * math.sqrt(3) - math.pi ** 2 / (1 - nu0)) / (6 - math.pi * math.sqrt(3))
    iso = (1 - nu0) * N * f0 / (2 * math.pi * R)
    assert round(iso / 1e5, 4) == -8.6496  # continuum.stress's doctest
    s11, s22, s12, couple = _num(r"isotropic stress: sigma11 = (\S+) N/m, sigma22 = (\S+) N/m, "
                                 r"sigma12 = (\S+) N/m, couple = (\S+) N", out)
    # printed with 7 significant digits
    assert s11 == pytest.approx(iso, rel=1e-6) and s22 == pytest.approx(iso, rel=1e-6)
    assert s12 == 0.0 and couple == 0.0
    a11, a22, q = _num(r"at eps22 = -0.001: sigma11 = (\S+) N/m, sigma22 = (\S+) N/m, "
                       r"q/p = (\S+)", out)
    assert a22 < a11 < 0 and q > 0
    assert q == pytest.approx(_q_over_p(a11, a22), abs=2e-6)  # the ratio of the printed σ
    assert "bifurcation found: True" in out
    eps22, dnu, th, conj = _num(r"bifurcation: eps22 = (\S+), delta_nu = (\S+), theta_deg = (\S+) "
                                r"\(conjugate (\S+)\)", out)
    # the paper: 'a decrease in void ratio of 0.05' (one significant figure)
    assert dnu == pytest.approx(-0.05, abs=0.005) and eps22 < 0
    assert th + conj == pytest.approx(180.0, abs=2e-3)  # θ and 180° − θ, printed to 1e-3
    # regression of tests/test_biaxial.py: 56.0° ± 0.3° (grid 0.1° and bisection)
    assert min(th, conj) == pytest.approx(56.0, abs=0.3)


def test_dem_alone(tmp_path):
    out = _run("dem_alone", tmp_path, "run")
    assert (tmp_path / "run" / "history.csv").is_file()
    assert (tmp_path / "run" / "snapshots" / "snapshot_00005.npz").is_file()
    assert "(6 snapshots)" in out  # 0.5 % in outputs of 0.1 %, and the isotropic start
    (p_conf,) = _num(r"confining pressure: (\S+) N/m", out)
    s11, s22 = _num(r"isotropic start: sigma11 = (\S+) N/m, sigma22 = (\S+) N/m", out)
    # the hold servo-controls the platens to the confining pressure: 1 % (its
    # residual over the averaged second half of the hold on 300 disks is ~1e-4)
    assert s11 == pytest.approx(-p_conf, rel=1e-5) and s22 == pytest.approx(-p_conf, rel=1e-2)
    strain, q, e11 = _num(r"end: -eps22 = (\S+), q/p = (\S+), sigma11 = (\S+) N/m", out)
    assert strain == pytest.approx(0.005, abs=1e-9)
    assert e11 == pytest.approx(-p_conf, rel=1e-5)  # the membrane keeps the lateral stress
    assert q > 0  # axial compression
    # the history's last row (eps22 sigma11 sigma22 q_over_p Z): its q/p is the ratio of its σ
    row = [float(x) for x in out.splitlines()[7].split()]
    assert row[0] == pytest.approx(-0.005, abs=1e-9)
    assert row[3] == pytest.approx(_q_over_p(row[1], row[2]), abs=2e-6)
    n, contacts, compressive = _num(r"last snapshot: (\d+) disks, (\d+) disk-disk contacts, "
                                    r"compressive fraction (\S+)", out)
    assert n == 300 and contacts > 300 and compressive == 1.0  # rigid disks do not pull


def test_compare_runs_and_again_from_the_saved_runs(tmp_path):
    out = _run("compare_runs", tmp_path, "cmp")
    assert (tmp_path / "cmp" / "report.html").stat().st_size > 10_000
    assert "DEM snapshots compared: 5; stages not reached: [2, 3]" in out  # 0.4 % in 0.1 %
    rows = re.findall(r"-eps22 = (\S+): q/p DEM (\S+) ± (\S+), model \(same test\) (\S+), "
                      r"model \(DEM's kinematics\) (\S+)", out)
    strains = [float(r[0]) for r in rows]
    assert strains == pytest.approx([0.0, 0.001, 0.002, 0.003, 0.004], abs=1e-9)
    first = [float(x) for x in rows[0]]
    assert first[3] == 0.0 and abs(first[4]) < 5e-5  # the model starts isotropic
    test_curve = [float(r[3]) for r in rows]
    assert all(b > a for a, b in zip(test_curve, test_curve[1:]))  # hardening, before its peak
    z_dem, z_model = _num(r"isotropic start: Z DEM (\S+), model (\S+)", out)
    # the model's Z at the start is N(ν0) of (2.16)
    N = (36 - 4 * math.pi * math.sqrt(3) - math.pi ** 2 / 0.8) / (6 - math.pi * math.sqrt(3))
    assert z_model == pytest.approx(N, abs=5e-5) and 2.0 < z_dem < 6.0
    ok, bad, none = _num(r"path scores: (\d+) passed, (\d+) failed, (\d+) not scored", out)
    assert ok + bad + none == 11 * 2 * 2  # measures × model curves × pre/post-peak
    # compare_saved: the same comparison from the saved dem/ and model/ (read back from
    # CSV and JSON), so the same q/p at the same snapshots, to the printed digits
    again = re.findall(r"-eps22 = (\S+): q/p DEM (\S+), model \(same test\) (\S+)$",
                       _run("compare_saved", tmp_path, "cmp"), flags=re.M)
    assert again == [(r[0], r[1], r[3]) for r in rows]
    assert (tmp_path / "cmp" / "compare-again" / "comparison.json").is_file()
