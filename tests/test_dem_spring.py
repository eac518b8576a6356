"""The spring contact law (contact_law="spring") against known answers:
two-disk laws, energy and restitution, an isotropic assembly, snapshot
consistency."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dem
from dem._biaxial import Biaxial
from dem._engine import Engine
from dem._spring import SpringLaw, Surface
from dem_helpers import assert_runs_bit_identical, run_in_subprocess, small_config

R = np.array([0.5, 0.5])
MASS = np.pi * R ** 2
MOMENT = 0.5 * MASS * R ** 2


def _pair(kn=100.0, kt=50.0, mu=0.5, zeta=0.0, dt=0.01, rolling=None) -> SpringLaw:
    return SpringLaw(R, MASS, MOMENT, 2, kn=kn, kt=kt, mu=mu, zeta=zeta, dt=dt, surfaces=[],
                     rolling=rolling)


def _at_rest(law, delta, omega=(0.0, 0.0)):
    x = np.array([[0.0, 1.0 - delta], [0.0, 0.0]])
    return law.compute(x, np.zeros((2, 2)), np.asarray(omega, float))


@pytest.mark.parametrize("delta", [1e-6, 0.01, 0.05, 0.2])
def test_normal_force_is_minus_kn_delta(delta):
    """Two disks pressed together at rest: f^n = -kn delta on disk 0 (the
    force disk 1 exerts on it, compression negative), the opposite force on
    disk 1, no tangential force and no torque; no force once apart."""
    kn = 100.0
    c, force, torque = _at_rest(_pair(kn=kn), delta)
    assert c.delta[0] == pytest.approx(delta, abs=1e-15)  # 1 - (1 - delta) rounds
    d = c.delta[0]
    assert c.fn[0] == pytest.approx(-kn * d, rel=1e-14)
    np.testing.assert_allclose(force[0], [-kn * d, kn * d], rtol=1e-14)
    np.testing.assert_array_equal(force[1], [0.0, 0.0])
    np.testing.assert_array_equal(torque, [0.0, 0.0])
    c, force, _ = _at_rest(_pair(kn=kn), -1e-9)
    assert c.i.shape[0] == 0 and not force.any()


def test_no_tension_from_the_dashpot():
    """A pair separating fast enough that spring + dashpot would pull carries
    no force: f^n = min(-kn delta + c_n v_n, 0)."""
    law = _pair(kn=100.0, zeta=0.5, dt=1e-4)
    x = np.array([[0.0, 0.99], [0.0, 0.0]])
    m_eff = MASS[0] / 2
    cn = 2 * 0.5 * math.sqrt(m_eff * 100.0)
    for v_sep, expect in ((0.05, min(-100 * 0.01 + cn * 0.1, 0.0)), (2.0, 0.0)):
        vel = np.array([[-v_sep, v_sep], [0.0, 0.0]])
        c, _, _ = law.compute(x - vel * 1e-4, vel, np.zeros(2))
        assert c.fn[0] == pytest.approx(expect, rel=1e-9, abs=1e-12)
        assert c.fn_dashpot[0] == pytest.approx(c.fn[0] + 100.0 * c.delta[0], rel=1e-12, abs=1e-12)


def test_tangential_spring_sticks_slides_and_unloads():
    """Disk 0 spins at omega with the centres fixed (delta, so f^n, constant):
    the contact point of 0 moves by -l omega dt per step along t, so u_s and
    f^t = kt u_s grow linearly until |f^t| = mu |f^n| (gross slip: f^t stays
    at the cap, u_s reset to it); reversing the spin unloads along kt from
    the cap, through zero, to the opposite cap."""
    kn, kt, mu, dt, delta, w = 100.0, 50.0, 0.5, 0.01, 0.02, 0.3
    law = _pair(kn=kn, kt=kt, mu=mu, dt=dt)
    lev = 0.5 - delta / 2
    cap = mu * kn * delta
    du = lev * w * dt
    ft_seen, slide_seen = [], []
    for k in range(60):
        c, _, torque = _at_rest(law, delta, omega=(w if k < 30 else -w, 0.0))
        ft_seen.append(c.ft[0])
        slide_seen.append(bool(c.slide[0]))
        assert c.fn[0] == pytest.approx(-kn * delta, rel=1e-12)
        assert c.us[0] * kt == pytest.approx(c.ft[0], rel=1e-12, abs=1e-15)
        np.testing.assert_allclose(torque, [lev * c.ft[0], lev * c.ft[0]], rtol=1e-12, atol=1e-15)
    ft = np.array(ft_seen)
    n_stick = int(math.floor(cap / (kt * du)))  # steps below the cap
    np.testing.assert_allclose(ft[:n_stick], -kt * du * np.arange(1, n_stick + 1), rtol=1e-9)
    assert not any(slide_seen[:n_stick]) and all(slide_seen[n_stick:30])
    np.testing.assert_allclose(ft[n_stick:30], -cap, rtol=1e-12)
    # unloading from -cap along kt (sticking), through zero, to +cap
    n_back = int(math.floor(2 * cap / (kt * du)))
    np.testing.assert_allclose(ft[30:30 + n_back], -cap + kt * du * np.arange(1, n_back + 1),
                               rtol=1e-9, atol=1e-12)
    assert not any(slide_seen[30:30 + n_back])
    np.testing.assert_allclose(ft[31 + n_back:], cap, rtol=1e-12)


def test_rolling_spring_ms_then_gs():
    """ms_gs: disk 1 spins at omega (centres fixed): the relative rotation
    phi = omega dt k after k steps and the moment on disk 0 is +k_MS phi
    (resisting: it drags disk 0 along) while the contact sticks, +k_GS phi
    once it slides; disk 1 gets -M.  The tangential force's moment l f^t is
    added on both disks."""
    kn, kt, mu, dt, delta, w = 100.0, 50.0, 0.5, 0.01, 0.02, 0.3
    k_ms, k_gs = 2.0, 0.5
    law = _pair(kn=kn, kt=kt, mu=mu, dt=dt,
                rolling={"k_ms": k_ms, "k_gs": k_gs, "damping": 0.0, "eta": None})
    lev = 0.5 - delta / 2
    modes = []
    for k in range(1, 41):
        c, _, torque = _at_rest(law, delta, omega=(0.0, w))
        phi = w * dt * k
        m = (k_gs if c.slide[0] else k_ms) * phi
        modes.append(bool(c.slide[0]))
        np.testing.assert_allclose(torque, [lev * c.ft[0] + m, lev * c.ft[0] - m], rtol=1e-9)
    assert not modes[0] and modes[-1]  # both stiffnesses were exercised


def test_rolling_cap_option():
    """ms_gs_capped: the moment stops at eta R_eff |f^n|."""
    kn, delta, eta = 100.0, 0.02, 0.1
    law = _pair(kn=kn, mu=0.0, rolling={"k_ms": 5.0, "k_gs": 5.0, "damping": 0.0, "eta": eta})
    for _ in range(200):
        c, _, torque = _at_rest(law, delta, omega=(0.0, 1.0))
    cap = eta * 0.25 * kn * delta  # R_eff = 0.25
    np.testing.assert_allclose(torque, [cap, -cap], rtol=1e-12)


def _collide(dt, zeta, steps_time=0.4, v0=0.5):
    """Head-on collision of two disks in pymunk (collisions off) with the
    spring law; returns (initial, final) kinetic energy and the relative
    velocities before and after."""
    e = Engine(R, np.array([[0.0, 0.0], [1.02, 0.0]]), dt=dt, iterations=10, friction=0.0,
               collide=False, velocities=np.array([[v0, 0.0], [-v0, 0.0]]))
    e.finalize()
    law = SpringLaw(R, e.mass, e.moment, e.n_bodies, kn=100.0, kt=100.0, mu=0.5, zeta=zeta,
                    dt=dt, surfaces=[])
    ke0 = 0.5 * float(np.sum(e.mass)) * v0 ** 2
    for _ in range(int(round(steps_time / dt))):
        pos, _, vel, om = e.state()
        _, f, t = law.compute(pos, vel, om)
        e.set_forces(f, t)
        e.step()
    pos, _, vel, om = e.state()
    assert pos[0, 1] - pos[0, 0] > 1.0  # apart again
    ke = 0.5 * float(np.sum(e.mass * np.sum(vel ** 2, axis=0)))
    return ke0, ke, 2 * v0, vel[0, 1] - vel[0, 0]


def test_undamped_collision_conserves_energy_to_second_order():
    """Without damping the kinetic energy after the collision equals the
    one before up to the integrator's error.  pymunk moves positions with
    the old velocity first and the law evaluates the force there, so the
    pair is leapfrog (symplectic Euler with staggered velocities): second
    order.  omega0 dt = 0.16 and 0.08 (omega0 = sqrt(kn / m_eff)): the
    error falls by 2**2 (measured 3.9)."""
    errs = []
    for dt in (0.01, 0.005):
        ke0, ke, _, _ = _collide(dt, 0.0)
        errs.append(abs(ke - ke0) / ke0)
    assert errs[0] < 1e-2
    order = math.log2(errs[0] / errs[1])
    assert 1.7 < order < 2.3, (errs, order)


def _restitution_no_tension(zeta: float) -> float:
    """Closed form for a linear spring-dashpot whose force may not pull: the
    contact ends when kn delta + c d(delta)/dt = 0, i.e. at omega t* = pi -
    atan(2 beta omega / (omega**2 - beta**2)) (beta = zeta omega0, omega =
    omega0 sqrt(1 - zeta**2)), before the overlap is back to zero
    (Schwager & Poeschel 2007, Phys. Rev. E 75:051304)."""
    beta, om = zeta, math.sqrt(1 - zeta ** 2)  # omega0 = 1
    wt = math.pi - math.atan2(2 * beta * om, om ** 2 - beta ** 2)
    t = wt / om
    return -math.exp(-beta * t) * (math.cos(wt) - beta / om * math.sin(wt))


@pytest.mark.parametrize("zeta", [0.05, 0.1, 0.3, 0.5])
def test_restitution_matches_the_linear_dashpot(zeta):
    """Coefficient of restitution of a head-on collision (omega0 dt = 0.016)
    within 1 % of the no-tension closed form.  The textbook
    exp(-pi zeta / sqrt(1 - zeta**2)) counts the tensile end of the contact
    that the paper's (2.2) forbids: it is 2 % low at zeta = 0.1, 18 % at 0.3,
    and the measured value is not that one."""
    _, _, v_in, v_out = _collide(0.001, zeta)
    e = v_out / v_in
    assert e == pytest.approx(_restitution_no_tension(zeta), rel=0.01)
    textbook = math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2))
    if zeta >= 0.1:
        assert abs(e - textbook) / textbook > 0.015


def test_wall_contact_laws():
    """A disk resting on a platen surface: f^n = -kn delta against the
    surface, and its tangential spring caps at the surface's friction."""
    r = np.array([0.5])
    m = np.pi * r ** 2
    law = SpringLaw(r, m, 0.5 * m * r ** 2, 2, kn=100.0, kt=50.0, mu=0.5, zeta=0.0, dt=0.01,
                    surfaces=[Surface(body=1, axis=1, side=1, offset=1.0, mu=0.2)])
    pos = np.array([[0.0, 0.0], [1.49, 0.0]])  # platen body at y = 0, surface at y = 1
    vel = np.array([[0.1, 0.0], [0.0, 0.0]])  # disk slides along +x
    for _ in range(100):
        c, force, _ = law.compute(pos - vel * 0.01, vel, np.zeros(2))
    assert c.j.tolist() == [1] and c.n[:, 0].tolist() == [0.0, -1.0]
    assert c.fn[0] == pytest.approx(-100.0 * 0.01, rel=1e-9)
    # the platen drags the disk back: f^t along t = (1, 0) is negative, at the cap 0.2 |f^n|
    assert c.ft[0] == pytest.approx(-0.2 * 1.0, rel=1e-9) and c.slide[0]
    np.testing.assert_allclose(force[:, 0] + force[:, 1], 0.0, atol=1e-15)


# -- a small spring-law biaxial run ------------------------------------------------------

def spring_config(**kw):
    base = dict(contact_law="spring", confining_pressure=8.65e5, kn=4e7, kt=4e7, seed=3,
                n_particles=200, axial_strain_max=0.004, hold_steps=400)
    base.update(kw)
    return small_config(**base)


@pytest.fixture(scope="module")
def spring_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("spring")
    return dem.run_biaxial(spring_config(), out, progress=False)


def test_isotropic_state_overlap_and_stress(spring_run):
    """Isotropic state (history row 0, snapshot 0): the mean overlap equals
    the mean |f^n| / kn within 1 % (the dashpot part is small at rest), the
    time-averaged Love-Weber stress equals the boundary average and the
    membrane / platen stresses within 1 %, and the stiffness report is
    kn/p."""
    h, cfg = spring_run.history, spring_run.config
    snap = spring_run.snapshot(0)
    c = snap.contacts
    pp = c[c["kind"] == "particle"]
    d_mean = pp["delta"].mean()
    assert d_mean == pytest.approx((-pp["fn"]).mean() / cfg.kn, rel=0.01)
    assert h.loc[0, "delta_mean_over_R"] == pytest.approx(d_mean / cfg.radius, rel=1e-12)
    for a in ("11", "22"):
        assert h.loc[0, f"sigma{a}_lw"] == pytest.approx(h.loc[0, f"sigma{a}_b"], rel=0.01)
        assert h.loc[0, f"sigma{a}_lw"] == pytest.approx(h.loc[0, f"sigma{a}"], rel=0.01)
    st = spring_run.stiffness
    assert st["kn_over_p"] == pytest.approx(4e7 / 8.65e5, rel=1e-12)
    assert st["delta_mean_over_R"] == h.loc[0, "delta_mean_over_R"]
    assert st["model_R_kn_over_abs_f_initial"] == 20.0


def test_snapshot_contacts_obey_the_law(spring_run):
    """Every snapshot: overlaps recomputed from the particle table, f^n =
    -kn delta + fn_dashpot, f^t = kt us + ft_dashpot, |f^t| <= mu |f^n|
    (platens: platen_friction), GS contacts exactly on the cap with no
    dashpot part, MS ones below it."""
    cfg = spring_run.config
    for k in range(spring_run.n_snapshots):
        s = spring_run.snapshot(k)
        p, c = s.particles.set_index("id"), s.contacts
        c = c[c["kind"] != "membrane"]
        pp = c["kind"] == "particle"
        i = c["i"].to_numpy()
        xi, yi, ri = p.loc[i, "x"].to_numpy(), p.loc[i, "y"].to_numpy(), p.loc[i, "r"].to_numpy()
        jj = np.where(pp, c["j"], 0)
        xj, yj, rj = p.loc[jj, "x"].to_numpy(), p.loc[jj, "y"].to_numpy(), p.loc[jj, "r"].to_numpy()
        geo = np.where(pp, ri + rj - np.hypot(xj - xi, yj - yi),
                       np.where(c["kind"] == "platen_bottom", ri - (yi - s.boundary["y_bottom"]),
                                ri - (s.boundary["y_top"] - yi)))
        np.testing.assert_allclose(c["delta"], geo, rtol=0, atol=1e-12 * cfg.radius)
        assert (c["delta"] > 0).all()
        np.testing.assert_allclose(c["fn"], -cfg.kn * c["delta"] + c["fn_dashpot"], rtol=1e-9)
        np.testing.assert_allclose(c["ft"], cfg.kt * c["us"] + c["ft_dashpot"], rtol=1e-9,
                                   atol=1e-12 * c["fn"].abs().max())
        mu = np.where(pp, cfg.mu, cfg.platen_friction)
        cap = mu * c["fn"].abs().to_numpy()
        ft = c["ft"].abs().to_numpy()
        assert np.all(ft <= cap * (1 + 1e-12))
        gs = c["mode"].isin(["GS+", "GS-"]).to_numpy()
        np.testing.assert_allclose(ft[gs], cap[gs], rtol=1e-12)
        assert np.all(c["ft_dashpot"].to_numpy()[gs] == 0.0)
        assert np.all(ft[~gs] < cap[~gs])
        assert np.all(np.sign(c["ft"][gs]) == np.where(c["mode"][gs] == "GS+", 1, -1))


def test_walls_boundary(tmp_path):
    """Force-controlled lateral walls under the spring law (soft,
    frictionless): lateral stress = p, and the Love-Weber stress equals the
    boundary average within 1 % in the isotropic row."""
    run = dem.run_biaxial(spring_config(lateral_boundary="walls", axial_strain_max=0.002),
                          tmp_path / "walls", progress=False)
    h = run.history
    assert h.loc[0, "sigma11"] == pytest.approx(-8.65e5, rel=0.01)
    for a in ("11", "22"):
        assert h.loc[0, f"sigma{a}_lw"] == pytest.approx(h.loc[0, f"sigma{a}_b"], rel=0.01)
    c = run.snapshot(-1).contacts
    walls = c[c["kind"].isin(["wall_left", "wall_right"])]
    assert len(walls) > 0 and (walls["ft"] == 0).all() and (walls["mode"] == "MS").all()


def test_rigid_snapshots_have_nan_spring_columns(tmp_path):
    run = dem.run_biaxial(small_config(n_particles=100, hold_steps=100, axial_strain_max=0.001),
                          tmp_path / "rigid", progress=False)
    c = run.snapshot(-1).contacts
    for k in dem.SPRING_COLUMNS:
        assert c[k].isna().all()
    assert run.history["delta_mean_over_R"].isna().all()
    assert run.stiffness == {}


# -- determinism and resume -------------------------------------------------------------

def test_same_seed_bit_identical_in_two_processes(tmp_path):
    """Two processes (different memory layouts), same seed: identical
    history and snapshots (contacts in key order, reductions in that order)."""
    cfg = spring_config(axial_strain_max=0.002)
    procs = [run_in_subprocess(cfg, tmp_path / name, wait=False) for name in "ab"]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err.decode()
    a, b = dem.load_run(tmp_path / "a"), dem.load_run(tmp_path / "b")
    assert a.n_snapshots == 3
    assert_runs_bit_identical(a, b)


def test_resume_after_interrupt(tmp_path, monkeypatch, spring_run):
    """Interrupt a spring-law run after its second checkpoint and resume it:
    complete, no lost or duplicated snapshot, rows up to the checkpoint
    bitwise those of the uninterrupted run (same configuration); the spring
    states travel in the checkpoint.  After the restart the run is close to,
    not equal to, the uninterrupted one (the membrane is re-detected at the
    restart step, as under the rigid law)."""
    cfg = spring_run.config.replace(checkpoint_every_s=0.0)
    out = tmp_path / "resumed"
    orig = Biaxial.step
    stop_at = spring_run.history["step"].iloc[2] + 100

    def step(self):
        if self.step_count == stop_at:
            raise KeyboardInterrupt("test")
        orig(self)

    monkeypatch.setattr(Biaxial, "step", step)
    with pytest.raises(KeyboardInterrupt):
        dem.run_biaxial(cfg, out, progress=False, packing=spring_run.packing())
    ck = np.load(out / "checkpoint.npz")
    assert {"spring_keys", "spring_us", "spring_phi", "spring_us_wall"} <= set(ck.files)
    assert np.count_nonzero(ck["spring_us"]) > 0
    monkeypatch.setattr(Biaxial, "step", orig)
    run = dem.run_biaxial(cfg, out, progress=False, resume=True)
    assert run.status["state"] == "completed"
    assert run.n_snapshots == spring_run.n_snapshots
    h, ref = run.history, spring_run.history
    np.testing.assert_array_equal(h.iloc[:3].to_numpy(), ref.iloc[:3].to_numpy())
    np.testing.assert_allclose(h["sigma22"], ref["sigma22"], rtol=0.01)
