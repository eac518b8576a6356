"""Rolling resistance: elastic below the cap eta R_eff |f_n|, plastic at it."""

from __future__ import annotations

import numpy as np
import pytest

from dem._engine import Engine
from dem._rolling import RollingSpring


def _roll(torque_fraction: float, steps: int = 3000):
    """Two equal disks pressed together by F, opposite torques +-T: the
    contact surfaces move together (no slip), only the rolling spring
    resists the relative rotation."""
    r, F, eta, k = 0.5, 1.0, 0.1, 5.0
    e = Engine(np.array([r, r]), np.array([[0.0, 0.0], [2 * r - 1e-4, 0.0]]), dt=0.01,
               iterations=20, friction=0.8)
    e.finalize()
    rs = RollingSpring(e.radii, e.moment, stiffness=k, eta=eta, damping=0.3, dt=e.dt)
    cap = eta * (r / 2) * F
    T = torque_fraction * cap
    force = np.array([[F, -F], [0.0, 0.0]])  # (2, B): +F on disk 0, -F on disk 1
    ext = np.array([T, -T])
    m_hist, w_hist = [], []
    for _ in range(steps):
        c = e.contacts()
        _, om = e.positions_omegas()
        m, tq = rs.update(c.key, c.i, c.j, c.fn, om)
        e.set_forces(force, ext + tq)
        e.step()
        m_hist.append(m[0] if m.size else 0.0)
        w_hist.append(om[1] - om[0])
    c = e.contacts()
    return np.array(m_hist), np.array(w_hist), cap, T, e, c


def test_elastic_below_cap():
    m, w, cap, T, e, c = _roll(0.5)
    np.testing.assert_allclose(c.fn, -1.0, rtol=1e-9)
    # the spring moment on disk 0 balances the applied torque: M = -T, no spin
    np.testing.assert_allclose(m[-1], -T, rtol=1e-6)
    np.testing.assert_allclose(w[-100:], 0.0, atol=1e-9)
    assert np.all(np.abs(m) <= cap * (1 + 1e-12))


def test_plastic_at_cap():
    m, w, cap, T, e, c = _roll(2.0, steps=600)
    # moment saturated at the cap, relative spin accelerating at 2 (T - cap) / I
    np.testing.assert_allclose(m[-50:], -cap, rtol=1e-12)
    alpha = np.diff(w[-50:]) / e.dt
    np.testing.assert_allclose(alpha, -2 * (T - cap) / e.moment[0], rtol=1e-6)


def test_objective_common_rotation_not_resisted():
    rs = RollingSpring(np.array([0.5, 0.4]), np.array([0.1, 0.05]), stiffness=3.0, eta=0.5,
                       damping=0.2, dt=0.01)
    key, i, j, fn = np.array([1]), np.array([0]), np.array([1]), np.array([-2.0])
    for _ in range(10):
        m, tq = rs.update(key, i, j, fn, np.array([1.7, 1.7]))
    np.testing.assert_array_equal(m, 0.0)
    np.testing.assert_array_equal(tq, 0.0)


def test_spring_dropped_when_contact_opens():
    rs = RollingSpring(np.array([0.5, 0.5, 0.5]), np.full(3, 0.1), stiffness=1.0, eta=1.0,
                       damping=0.0, dt=0.1)
    fn = np.array([-1.0])
    rs.update(np.array([1]), np.array([0]), np.array([1]), fn, np.array([0.0, 1.0, 0.0]))
    rs.update(np.array([5]), np.array([1]), np.array([2]), fn, np.array([0.0, 0.0, 0.0]))
    m, _ = rs.update(np.array([1]), np.array([0]), np.array([1]), fn, np.array([0.0, 0.0, 0.0]))
    assert m[0] == pytest.approx(0.0, abs=0)  # re-formed contact starts unloaded


def test_rolling_springs_survive_a_checkpoint(tmp_path):
    """The spring state is part of the checkpoint and is not dropped by the
    first step after a restart (no contacts are known before it)."""
    import dem
    from dem._biaxial import Biaxial
    from dem_helpers import small_config
    cfg = small_config(n_particles=150)
    pk = dem.make_packing(cfg)
    sim = Biaxial(cfg, pk)
    sim.set_platen_speed(0.5 * cfg.inertial_number * sim.height)
    for _ in range(300):
        sim.step()
    st = sim.state()
    assert np.count_nonzero(st["roll_m"]) > 10
    sim2 = Biaxial(cfg, pk, state=st)
    sim2.step()
    np.testing.assert_array_equal(sim2.rolling.keys, st["roll_keys"])
    np.testing.assert_array_equal(sim2.rolling.m, st["roll_m"])
