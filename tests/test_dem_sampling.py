"""Stress sampling every ``stress_sample_every`` steps: it does not touch the
dynamics, it picks exactly the steps it says, and its interval mean is the
all-steps mean within the statistical error."""

from __future__ import annotations

import numpy as np
import pytest

import dem
from dem._biaxial import Biaxial
from dem_helpers import small_config


@pytest.fixture(scope="module")
def pair():
    """The same loading with stresses sampled every step and every 5th,
    recording each step's Love-Weber contribution of the former."""
    cfg1 = small_config(stress_sample_every=1)
    pk = dem.make_packing(cfg1)
    sims = [Biaxial(cfg1, pk), Biaxial(cfg1.replace(stress_sample_every=5), pk)]
    v = 0.5 * cfg1.inertial_number * sims[0].height
    for _ in range(400):  # isotropic hold, then loading
        for s in sims:
            s.servo_platens(v)
            s.step()
    for s in sims:
        s.set_platen_speed(v)
        s.take_interval()
    inc, counts = [], []
    for _ in range(1000):
        before = sims[0].acc.lw.copy()
        counts.append(sims[0].step_count)
        for s in sims:
            s.step()
        inc.append(sims[0].acc.lw - before)
    return sims, np.array(inc), np.array(counts)


def test_sampling_does_not_change_the_trajectory(pair):
    (s1, s5), _, _ = pair
    for a, b in zip(s1.engine.state(), s5.engine.state()):
        np.testing.assert_array_equal(a, b)


def test_samples_are_every_fifth_step(pair):
    """The 5-step mean is the mean of exactly the contributions of the
    steps with step_count % 5 == 0 (same values, same order: to rounding)."""
    (s1, s5), inc, counts = pair
    avg5 = s5.take_interval()
    pick = counts % 5 == 0
    assert avg5["steps"] == np.count_nonzero(pick) == 200
    np.testing.assert_allclose(avg5["lw"], inc[pick].mean(axis=0), rtol=1e-12, atol=0)
    np.testing.assert_allclose(s1.take_interval()["lw"], inc.mean(axis=0), rtol=1e-12)


def test_sampled_mean_within_statistical_error(pair):
    """|mean of every 5th - mean of all| <= 4 standard errors of the sampled
    mean.  The stress climbs during loading, so the error is estimated from
    the residual about a quadratic trend, by batch means (10 blocks of 100
    steps: the per-step stress stays correlated over ~50 steps, lag-50
    autocorrelation ~0.5 at this size), which is conservative for the
    difference of two means of one series."""
    _, inc, counts = pair
    pick = counts % 5 == 0
    t = np.arange(inc.shape[0])
    for a in (0, 1):
        x = inc[:, a, a]
        res = x - np.polyval(np.polyfit(t, x, 2), t)
        se = res[pick].reshape(10, -1).mean(axis=1).std(ddof=1) / np.sqrt(10)
        assert abs(x[pick].mean() - x.mean()) <= 4 * se
        # and that error is small against the stress itself
        assert se < 0.02 * abs(x.mean())
