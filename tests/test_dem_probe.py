"""The strain probe (dem._probe) on the regular hexagonal packing, whose
moduli are known in closed form (derivation in dem/_probe.py and
docs/dem.md): K = sqrt(3) kn / 2 + p / 2, G = sqrt(3) (kn + kt) / 4 - 3 p / 4."""

import math

import numpy as np
import pytest

import dem

KN = 4.0e7
#: p / (sqrt(3) kn) = 1 / 99: the overlap is 1 % of the diameter and the
#: prestress terms are about 1 % of the moduli, 100x the tolerance below
P_HEX = KN * math.sqrt(3.0) / 99.0
HEX_SETTINGS = dem.ProbeSettings(boundary="frame", window_inset=0.5, ramp_steps=200,
                                 relax_min_steps=200, relax_max_steps=5000, measure_steps=50,
                                 ke_ratio=1e-14)


def hex_config(kt, **kw):
    return dem.BiaxialConfig(contact_law="spring", radius_ratio=1.0, confining_pressure=P_HEX,
                             kn=KN, kt=kt, rolling="none", mu=0.5, **kw)


@pytest.fixture(scope="module", params=[KN, KN / 4.0], ids=["kt=kn", "kt=kn/4"])
def hex_probe(request):
    kt = request.param
    cfg = hex_config(kt)
    return kt, dem.strain_probe(dem.hexagonal_packing(cfg, 12, 12), cfg, HEX_SETTINGS)


def test_hexagonal_moduli_match_the_closed_form(hex_probe):
    kt, r = hex_probe
    K = math.sqrt(3.0) * KN / 2.0 + P_HEX / 2.0
    G = math.sqrt(3.0) * (KN + kt) / 4.0 - 0.75 * P_HEX
    # residual: third-order terms (e^2 = 1e-8) and the relaxation (KE < 1e-14 p A)
    assert r.K == pytest.approx(K, rel=1e-4)
    assert r.G == pytest.approx(G, rel=1e-4)
    # the one-sided increments differ by the second-order term, of order e kn / p ~ 1e-2 e
    assert abs(r.K_plus - r.K_minus) < 1e-3 * K


def test_hexagonal_affine_moduli_and_state(hex_probe):
    kt, r = hex_probe
    assert r.K_affine == pytest.approx(math.sqrt(3.0) * KN / 2.0, rel=1e-9)
    assert r.G_affine == pytest.approx(math.sqrt(3.0) * (KN + kt) / 4.0, rel=1e-9)
    assert r.pressure == pytest.approx(P_HEX, rel=1e-9)
    assert r.Z == 6.0 and r.Z_mech == 6.0
    # solid fraction pi / (2 sqrt 3) of touching disks, at centre distance 0.99 d
    assert r.nu == pytest.approx(1.0 - math.pi / (2.0 * math.sqrt(3.0)) / 0.99 ** 2, rel=1e-9)
    # f_n = -kn delta0 = -kn 2R / 100
    assert r.fn_mean == pytest.approx(-KN * 0.01 / 100.0, rel=1e-9)
    # the frame imposes the strain exactly on the lattice's interior (up to
    # the unfinished relaxation, ~1e-5 e here, as in the moduli)
    e = HEX_SETTINGS.strain
    np.testing.assert_allclose(r.strain_measured["dev-"], np.diag([-e, e]), atol=1e-4 * e)
    assert r.sliding_max == 0.0


def test_probe_input_errors():
    cfg = hex_config(KN)
    pk = dem.hexagonal_packing(cfg, 6, 6)
    with pytest.raises(ValueError, match="contact_law = 'rigid'"):
        dem.strain_probe(pk, cfg.replace(contact_law="rigid", rolling="none"), HEX_SETTINGS)
    with pytest.raises(ValueError, match="rolling = 'elastic_plastic'"):
        dem.strain_probe(pk, cfg.replace(rolling="elastic_plastic"), HEX_SETTINGS)
    with pytest.raises(ValueError, match="window_inset = 5.0; leaves no window"):
        dem.strain_probe(pk, cfg, dem.ProbeSettings(boundary="frame", window_inset=5.0))
    with pytest.raises(ValueError, match=r"strain = 0.1; expected a float in \(0, 0.01\]"):
        dem.ProbeSettings(strain=0.1)
    with pytest.raises(ValueError, match="boundary = 'periodic'"):
        dem.ProbeSettings(boundary="periodic")


@pytest.mark.parametrize("boundary", ["walls", "frame"])
def test_boundary_follows_the_affine_map(boundary):
    """After a ramp the wall surfaces / frame disks sit at x_c + (I + eps)(x - x_c)."""
    from dem._probe import _Specimen

    cfg = hex_config(KN)
    pk = dem.hexagonal_packing(cfg, 6, 6)
    L = 2.0 * cfg.radius
    radii, x0, box = pk.radii / L, pk.positions.T / L, pk.box / L
    n = radii.shape[0]
    driven = np.zeros(n, bool) if boundary == "walls" else (x0[0] < box[0] + 1.5)
    settings = dem.ProbeSettings(boundary=boundary)
    state = {"pos": x0, "theta_p": np.zeros(n), "vel": np.zeros((2, n)), "spin": np.zeros(n),
             "walls": box, "law": None}
    sp = _Specimen(cfg, settings, radii, state, driven)
    centre = np.array([box[:2].mean(), box[2:].mean()])
    eps = np.diag([1e-3, -2e-3])
    steps = 50
    sp.set_rate(eps / (steps * sp.engine.dt), centre)
    for _ in range(steps):
        pos = sp.step()
    if boundary == "walls":
        expect = np.concatenate([centre[0] + (1 + eps[0, 0]) * (box[:2] - centre[0]),
                                 centre[1] + (1 + eps[1, 1]) * (box[2:] - centre[1])])
        np.testing.assert_allclose(sp.walls_now(pos), expect, rtol=0, atol=1e-12)
    else:
        expect = x0[:, driven] + eps @ (x0[:, driven] - centre[:, None])
        np.testing.assert_allclose(pos[:, :n][:, driven], expect, rtol=0, atol=1e-12)
