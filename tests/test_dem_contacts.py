"""Contact forces extracted from pymunk's bulk arbiter data (internal units)."""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pytest

from dem._engine import Engine, contact_modes


def _pair(theta: float, r0: float = 0.5, r1: float = 0.35) -> Engine:
    n = np.array([math.cos(theta), math.sin(theta)])
    pos = np.array([[0.0, 0.0], (r0 + r1 - 1e-4) * n])
    e = Engine(np.array([r0, r1]), pos, dt=0.01, iterations=20, friction=0.3)
    e.finalize()
    return e


@pytest.mark.parametrize("theta", [0.0, 0.7, 2.5, -2.0])
def test_pressed_pair_force_equals_applied_load(theta):
    """A load F pushes disk 0 into the free disk 1: both accelerate together,
    so the contact force on 1 is F m1 / (m0 + m1), normal, compressive."""
    e = _pair(theta)
    n = np.array([math.cos(theta), math.sin(theta)])
    F = 2.0
    m0, m1 = e.mass
    load = np.zeros((2, e.n_bodies))  # component-major
    load[:, 0] = F * n
    for _ in range(200):  # let the warm-started solver settle
        e.set_forces(load, None)
        e.step()
    c = e.contacts()
    assert c.i.tolist() == [0] and c.j.tolist() == [1]
    np.testing.assert_allclose(c.n[:, 0], n, rtol=0, atol=1e-12)
    np.testing.assert_allclose(c.fn[0], -F * m1 / (m0 + m1), rtol=1e-9)
    np.testing.assert_allclose(c.ft[0], 0.0, atol=1e-12)


def test_impulse_momentum_balance():
    """Per step, m dv = (F_ext + f_contact) dt for both disks, with the
    force on disk 1 equal and opposite to the force on disk 0 (to 1e-12)."""
    e = _pair(0.4)
    load = np.zeros((2, e.n_bodies))
    load[:, 0] = (1.3, 0.9)
    load[:, 1] = (-0.4, 0.2)
    for _ in range(20):
        e.set_forces(load, None)
        e.step()
    _, _, v0, w0 = e.state()
    e.set_forces(load, None)
    e.step()
    _, _, v1, w1 = e.state()
    c = e.contacts()
    f = c.f[:, 0]  # force of disk 1 on disk 0
    dp0 = e.mass[0] * (v1[:, 0] - v0[:, 0])
    dp1 = e.mass[1] * (v1[:, 1] - v0[:, 1])
    np.testing.assert_allclose(dp0, (load[:, 0] + f) * e.dt, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dp1, (load[:, 1] - f) * e.dt, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dp0 + dp1, (load[:, 0] + load[:, 1]) * e.dt, rtol=0, atol=1e-12)


def test_sliding_starts_at_coulomb_limit_and_is_labelled_gs():
    """A disk (no rotation) on a frictional plane, normal load N, sideways
    push T ramped up: it sticks (|f_t| = T, MS) while T < mu N and slides
    with |f_t| = mu |f_n| (GS-, friction opposes the +x motion) beyond."""
    mu, N = 0.4, 1.0
    e = Engine(np.array([0.5]), np.array([[0.0, 0.4999]]), dt=0.01, iterations=20, friction=mu)
    # no rotation: the push would otherwise roll the disk
    e.bodies[0].moment = float("inf")
    plate = e.add_segment_body((-50, 0), (50, 0), 0.5, (0.0, -0.5), "kinematic",
                               friction=math.sqrt(mu))
    e.finalize()
    load = np.zeros((2, e.n_bodies))
    rows = []
    for k in range(400):
        T = 2.0 * mu * N * k / 400
        load[:, 0] = (T, -N)
        e.set_forces(load, None)
        e.step()
        c = e.contacts()
        assert c.j.tolist() == [plate]
        mode, _ = contact_modes(c.fn, c.ft, mu)
        rows.append((T, c.fn[0], c.ft[0], mode[0], e.bodies[0].velocity.x))
    T, fn, ft, mode, vx = (np.array(x) for x in zip(*rows))
    stick = T < mu * N * (1 - 1e-6)
    slide = T > mu * N * (1 + 1e-6)
    np.testing.assert_allclose(fn, -N, rtol=1e-9)
    # contact normal disk -> plate is (0, -1), so t = (1, 0): friction on the disk is -T
    np.testing.assert_allclose(ft[stick], -T[stick], rtol=1e-9, atol=1e-12)
    assert set(mode[stick]) == {"MS"}
    np.testing.assert_allclose(np.abs(vx[stick]), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(ft[slide]), mu * np.abs(fn[slide]), rtol=1e-12)
    assert set(mode[slide]) == {"GS-"}
    assert np.all(np.diff(vx[slide]) > 0)  # accelerating under T - mu N > 0


def test_arbiter_order_does_not_change_sorted_contacts():
    """Contacts come out disk-disk first, then boundary ones, each group
    sorted by (i, j), i < j, whatever pymunk's order."""
    rng = np.random.default_rng(3)
    pos = rng.uniform(0, 6, size=(60, 2))
    e = Engine(np.full(60, 0.5), pos, dt=0.01, iterations=10, friction=0.5)
    e.add_segment_body((-10, 0), (10, 0), 0.5, (3.0, -0.2), "kinematic")
    e.finalize()
    e.space.gravity = (0.0, -1.0)  # a loaded pile: contacts that carry impulse
    for _ in range(50):
        e.step()
    c = e.contacts()
    k = c.n_pp
    assert 0 < k < c.i.shape[0]  # both groups present
    assert np.all(c.i < c.j)
    assert np.all(c.j[:k] < 60) and np.all(c.j[k:] == 60)
    assert np.all(np.diff(c.key[:k]) > 0) and np.all(np.diff(c.key[k:]) > 0)
    assert isinstance(e.space, pymunk.Space)
