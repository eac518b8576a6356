"""``mpdem animate`` and the force-chain drawing it shares with the report:
the GIF read back with Pillow (one frame per chosen snapshot, the frame
size), the frames' fields against the snapshots (θ_p by a merge on the
disk ids, γ = 0 at snapshot 0), the fixed colour limits of planted frames,
the line widths of a planted three-contact snapshot, and bad input (one
line, exit 2, nothing written)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from PIL import Image

import compare
import dem
from compare.report._animate import (FRAME_INCHES, Frame, animation_frames, colour_limits)
from compare.report._figures import _figure
from compare.report._snapshot_plot import (MEAN_WIDTH, ForceChains, draw_force_chains,
                                           force_chains)
from compare.workbench._cli import main as mpdem
from dem_helpers import one_line


@pytest.fixture(scope="module")
def run(small_run_dir):
    return dem.load_run(small_run_dir / "dem")


def _gif(path):
    with Image.open(path) as im:
        return im.format, im.n_frames, im.size


@pytest.mark.parametrize("field, spec, frames", [("rotation", "0,2:5", [0, 2, 3, 4]),
                                                  ("force", None, [0, 1, 2, 3, 4]),
                                                  ("shear", "-1", [4])])
def test_gif_has_one_frame_per_chosen_snapshot(small_run_dir, tmp_path, capsys, field, spec, frames):
    out = tmp_path / "sub" / f"{field}.gif"
    argv = ["animate", str(small_run_dir), "--field", field, "--out", str(out)]
    assert mpdem(argv + (["--snapshots", spec] if spec else [])) == 0
    assert capsys.readouterr().out == f"animate: wrote {out} ({field})\n"
    dpi = 100  # animate's default
    assert _gif(out) == ("GIF", len(frames), (FRAME_INCHES[0] * dpi, FRAME_INCHES[1] * dpi))
    assert [p.name for p in out.parent.iterdir()] == [out.name]  # no partial file left


def test_animate_takes_a_list_of_indices_and_the_dem_directory(small_run_dir, tmp_path):
    out = compare.animate(small_run_dir / "dem", tmp_path / "a.gif", field="force", snapshots=[4, 0],
                          dpi=50)
    assert _gif(out) == ("GIF", 2, (FRAME_INCHES[0] * 50, FRAME_INCHES[1] * 50))


def test_rotation_frames_are_the_angle_since_snapshot_0(run):
    """θ_p of each disk at its position, by a merge on the ids (not the
    module's id matching), the platens' −ε22 and the frame's chains."""
    f0, f4 = animation_frames(run, "rotation", [0, 4])
    assert (f0.snapshot, f4.snapshot) == (0, 4)
    np.testing.assert_array_equal(f0.values, 0.0)
    p0 = run.snapshot(0).particles[["id", "theta_p"]]
    p4 = run.snapshot(4).particles[["id", "x", "y", "theta_p"]]
    m = p0.merge(p4, on="id", suffixes=("_0", "_4"), validate="one_to_one")
    np.testing.assert_allclose(f4.values, m["theta_p_4"] - m["theta_p_0"], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(f4.xy, m[["x", "y"]].to_numpy())
    assert np.abs(f4.values).max() > 0
    assert f4.eps_axial == pytest.approx(-float(run.history["eps22"].iloc[4]), abs=1e-15)
    assert f4.eps_axial > 0.003
    n = ((run.snapshot(4).contacts["kind"] == "particle") & (run.snapshot(4).contacts["fn"] < 0))
    assert f4.chains.fn.size == int(n.sum())
    assert 0.0 < f4.q_over_p < 1.0


def test_shear_frames_vanish_at_the_reference_and_grow(run):
    """At snapshot 0 the best-fit F is the identity, so γ = 0 for every disk
    with a neighbourhood; at snapshot 4 (0.4 % axial strain) the mean γ is
    of the order of the applied deviatoric strain."""
    f0, f4 = animation_frames(run, "shear", [0, 4])
    ok = np.isfinite(f0.values)
    assert ok.mean() > 0.95
    np.testing.assert_allclose(f0.values[ok], 0.0, rtol=0, atol=1e-12)
    eps = -float(run.history["eps22"].iloc[4])
    assert 0.2 * eps < np.nanmean(f4.values) < 5 * eps
    assert animation_frames(run, "force", [1])[0].values is None


def _frame(values, fn):
    return Frame(snapshot=0, xy=np.zeros((len(values), 2)), r=np.ones(len(values)),
                 values=None if values is None else np.asarray(values, float),
                 chains=ForceChains(segments=np.zeros((len(fn), 2, 2)), fn=np.asarray(fn, float)),
                 eps_axial=0.0, q_over_p=0.0, platens=())


def test_colour_limits_are_fixed_over_the_frames():
    """The largest 98th percentile over the frames: of |v| = 1, 2, 3 it is
    2 + 0.96 (linear interpolation at rank 0.98 · 2 = 1.96), above the
    other frame's 0.5; NaN disks are left out; a field that is 0 everywhere
    gets the limit 1."""
    frames = [_frame([-3.0, 1.0, 2.0, np.nan], [10.0]), _frame([0.5], [1.0, 2.0, 3.0])]
    assert colour_limits(frames, "rotation") == pytest.approx((-2.96, 2.96), abs=1e-12)
    assert colour_limits(frames, "shear") == pytest.approx((0.0, 2.96), abs=1e-12)
    assert colour_limits(frames, "force") == pytest.approx((0.0, 10.0), abs=1e-12)
    assert colour_limits([_frame([0.0, 0.0], [])], "rotation") == (-1.0, 1.0)


def _planted_snapshot():
    """Four disks in a row 1 cm apart; three compressive disk–disk contacts
    of |f_n| = 1, 2, 6 N (mean 3 N), one in tension and one membrane load
    (neither drawn)."""
    p = pd.DataFrame({"id": [10, 11, 12, 13], "x": [0.0, 0.01, 0.02, 0.03], "y": 0.0,
                      "r": 0.005, "theta_p": 0.0, "vx": 0.0, "vy": 0.0, "spin": 0.0})
    c = pd.DataFrame({"i": [10, 12, 11, 10, 13], "j": [11, 13, 12, 12, -5],
                      "cx": 0.0, "cy": 0.0, "nx": 1.0, "ny": 0.0,
                      "fn": [-1.0, -6.0, -2.0, 0.5, -50.0], "ft": 0.0})
    return dem.Snapshot.from_frames(p, c)


def test_force_chain_widths_are_proportional_to_fn():
    s = _planted_snapshot()
    chains = force_chains(s)
    np.testing.assert_array_equal(chains.fn, [1.0, 6.0, 2.0])
    assert chains.mean == 3.0
    fig = _figure(3, 3)
    ax = fig.add_subplot(1, 1, 1)
    lc = draw_force_chains(ax, chains)
    widths = lc.get_linewidths()
    # width = MEAN_WIDTH · |f_n| / 3 N: the mean force is MEAN_WIDTH points wide
    np.testing.assert_allclose(widths, [MEAN_WIDTH / 3, 2 * MEAN_WIDTH, 2 * MEAN_WIDTH / 3],
                               rtol=1e-15)
    np.testing.assert_allclose(np.asarray(widths) / chains.fn, MEAN_WIDTH / 3, rtol=1e-15)
    segments = [np.asarray(v) for v in lc.get_segments()]
    np.testing.assert_array_equal(segments, [[[0.0, 0.0], [0.01, 0.0]], [[0.02, 0.0], [0.03, 0.0]],
                                             [[0.01, 0.0], [0.02, 0.0]]])
    assert list(ax.collections) == [lc]
    # coloured by |f_n| when a colour map is given
    lc2 = draw_force_chains(ax, chains, 2.0, cmap="viridis", norm=None)
    np.testing.assert_array_equal(lc2.get_array(), chains.fn)
    np.testing.assert_allclose(lc2.get_linewidths(), [2 / 3, 4.0, 4 / 3], rtol=1e-15)


@pytest.mark.parametrize("args, message", [
    (["--field", "spin", "--out", "{tmp}/a.gif"],
     "mpdem animate: --field 'spin'; expected one of ['rotation', 'shear', 'force']"),
    (["--out", "{tmp}/a.avi"], "mpdem animate: --out {tmp}/a.avi: expected a file ending in "
                               ".gif or .mp4"),
    (["--out", "{tmp}"], "mpdem animate: --out {tmp}: expected a file ending in .gif or .mp4"),
    (["--snapshots", "7", "--out", "{tmp}/a.gif"],
     "mpdem animate: --snapshots '7': snapshot 7 is out of range; the run has 5 snapshots "
     "(0 to 4)"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(small_run_dir, tmp_path, capsys, args,
                                                            message):
    argv = ["animate", str(small_run_dir)] + [a.replace("{tmp}", str(tmp_path)) for a in args]
    assert mpdem(argv) == 2
    assert one_line(capsys.readouterr().err) == message.replace("{tmp}", str(tmp_path))
    assert list(tmp_path.iterdir()) == []


def test_mp4_without_ffmpeg_says_to_write_a_gif(small_run_dir, tmp_path, capsys, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    assert mpdem(["animate", str(small_run_dir), "--out", str(tmp_path / "a.mp4")]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"mpdem animate: --out {tmp_path / 'a.mp4'}: an .mp4 needs ffmpeg, which is not "
        "installed; write a .gif instead (Pillow, no ffmpeg needed)")
    assert list(tmp_path.iterdir()) == []


def test_missing_run_exits_2(tmp_path, capsys):
    assert mpdem(["animate", str(tmp_path / "none"), "--out", str(tmp_path / "a.gif")]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"mpdem animate: {tmp_path / 'none'}: run directory not found")
