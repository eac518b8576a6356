"""Spring law, quasi-static regime: the response does not depend on the
damping ratio (slow: two runs of 300 disks to 2 % axial strain).

The time step does matter at the 1 % level: dt_fraction 0.1 against 0.05 by
the same measure gave a spread s = 0.0006 and an rms difference of 0.0018
(max 0.0036, growing with strain; q/p 0.275 and 0.272 at 2 %), so the
test below would fail for dt; docs/dem.md reports it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dem
from dem_helpers import small_config


def _noise(eps: np.ndarray, q: np.ndarray) -> float:
    """Sampling spread of a curve: the rms residual about a cubic in strain
    (the curve's smooth part), with 4 fitted parameters."""
    res = q - np.polyval(np.polyfit(eps, q, 3), eps)
    return float(np.sqrt(np.sum(res ** 2) / (len(q) - 4)))


@pytest.mark.slow
def test_q_over_p_does_not_depend_on_damping(tmp_path):
    """zeta = 0.3 and 0.7 from the same packing (I = 1e-4, default time
    step): the two q/p curves differ by no more than their
    sampling spread allows.  With independent noise of spread s on each,
    the difference has spread sqrt(2) s: its rms must stay below
    2 sqrt(2) s and every point below 4 sqrt(2) s (s pooled over both
    curves).  Measured: zeta: s = 0.0029, rms difference 0.0006, max
    0.0025 (q/p 0.303 and 0.302 at 2 %)."""
    base = dict(contact_law="spring", confining_pressure=8.65e5, n_particles=300, seed=5,
                axial_strain_max=0.02, output_every=0.001, hold_steps=600)
    cfgs = [small_config(**base, normal_damping=z) for z in (0.3, 0.7)]
    pk = dem.make_packing(cfgs[0])
    runs = [dem.run_biaxial(c, tmp_path / f"zeta{c.normal_damping}", progress=False,
                            packing=dataclasses.replace(pk, key=c.packing_key())) for c in cfgs]
    eps = -runs[0].history["eps22"].to_numpy()[1:]
    q = [r.history["q_over_p"].to_numpy()[1:] for r in runs]
    s = float(np.sqrt(0.5 * (_noise(eps, q[0]) ** 2 + _noise(eps, q[1]) ** 2)))
    d = q[0] - q[1]
    print(f"spread s = {s:.4f}; rms difference {np.sqrt(np.mean(d ** 2)):.4f}, "
          f"max {np.max(np.abs(d)):.4f}, mean {np.mean(d):+.4f}; q/p at 2 %: {q[0][-1]:.3f}, {q[1][-1]:.3f}")
    assert q[0][-1] > 0.2  # loaded well past the elastic start
    assert np.sqrt(np.mean(d ** 2)) < 2 * np.sqrt(2) * s
    assert np.max(np.abs(d)) < 4 * np.sqrt(2) * s
