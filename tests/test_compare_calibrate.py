"""compare.calibrate_model: the model's inputs from a DEM snapshot, on
planted answers (synthetic contacts on a lattice of known void fraction)
and on a round trip through the model's own contacts."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq

import compare
import continuum
import dem
from compare_helpers import sample_directions

R = 0.005          # m
#: the keys one snapshot gives (the affinities need an increment: test_affinity_*)
ALL = [k for k in compare.CALIBRATION_KEYS if k not in ("alpha_n", "alpha_t")]


def true_void_fraction(s):
    """True void fraction of a square lattice of disks of radius R at spacing
    s (the s × s cell cuts four half-lenses off its disk when s < 2R)."""
    h = min(s / 2, R)
    return 1.0 - (math.pi * R**2 - 4 * (R**2 * math.acos(h / R) - h * math.sqrt(R**2 - h**2))) / s**2


def lattice_snapshot(theta, fn, nu, side=30):
    """Equal disks of radius R on a square lattice whose spacing s gives the
    true void fraction nu (every power cell is the s × s square; s from the
    closed form of :func:`true_void_fraction`, solved to 1e-15),
    with one contact per direction in ``theta`` between random interior
    pairs (positions do not enter the fabric or the forces; no boundary, so
    the region is every disk)."""
    s = brentq(lambda s: true_void_fraction(s) - nu, 1.5 * R, 4 * R, xtol=1e-18, rtol=1e-15)
    g = np.arange(side) * s
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    n = x.size
    rng = np.random.default_rng(5)
    i = rng.integers(0, n, theta.size)
    j = (i + 1 + rng.integers(0, n - 1, theta.size)) % n
    p = pd.DataFrame({"id": np.arange(n), "x": x, "y": y, "r": np.full(n, R)})
    c = pd.DataFrame({"i": i, "j": j, "nx": np.cos(theta), "ny": np.sin(theta), "fn": fn,
                      "ft": np.zeros(theta.size), "mode": np.full(theta.size, "MS"),
                      "kind": np.full(theta.size, "particle")})
    return dem.Snapshot(p, c)


def axial(a, b):
    """a − b for axial angles (period π), in (−π/2, π/2]."""
    return float(compare.wrap_axial(a - b))


def test_planted_values_recovered_within_4_se():
    a_c, th_c, a_n, th_n, fbar, nu = 0.3, 1.3, 0.4, 1.1, -5000.0, 0.18
    rng = np.random.default_rng(3)
    m = 20000
    th = sample_directions(rng, m, a_c, th_c)
    # directional mean f̄(1 + a_n cos 2(θ − θ_n)), scattered by a unit-mean gamma factor
    fn = fbar * (1 + a_n * np.cos(2 * (th - th_n))) * rng.gamma(4.0, 0.25, m)
    cal = compare.calibrate_model(continuum.paper_params(), lattice_snapshot(th, fn, nu), ALL,
                                  exclude=0.0)
    t = cal.table.set_index("parameter")
    assert list(cal.table.columns) == list(compare.CALIBRATION_COLUMNS)
    assert list(t.index) == ALL
    # the lattice's cells are identical: ν exact (the true void fraction), its SE 0
    assert t.loc["nu0", "value"] == pytest.approx(nu, abs=1e-12)
    assert t.loc["nu0", "value_se"] == pytest.approx(0.0, abs=1e-12)
    phi = 2 * (th_c - th_n)                       # planted: 0.4 rad
    want = {"chi": a_c, "chi_star": a_n, "f_initial": fbar}
    for key, v in want.items():
        assert abs(t.loc[key, "value"] - v) < 4 * t.loc[key, "value_se"], (key, t.loc[key].tolist())
    assert abs(axial(t.loc["m", "value"], th_c)) < 4 * t.loc["m", "value_se"]
    assert abs(t.loc["phi", "value"] - phi) < 4 * t.loc["phi", "value_se"]
    # the SEs are the measures' own: √(2/N) for a_c over N independent contacts
    assert t.loc["chi", "value_se"] == pytest.approx(math.sqrt(2 / m), rel=1e-9)
    # the params carry the table's values, in the ModelParams fields (m → m_angle)
    p = cal.params
    assert (p.nu0, p.chi, p.m_angle, p.chi_star, p.phi, p.f_initial) == tuple(t["value"])
    assert 0 <= p.m_angle < math.pi
    assert p.kn == continuum.paper_params().kn and p.mu == continuum.paper_params().mu


def test_f_initial_inverts_the_phi_weighted_mean_with_the_params_anisotropy():
    """Only f_initial calibrated: ⟨f_n⟩ = f_initial(1 + χχ* cos φ / 2) with
    the given params' χ, χ*, φ.  Isotropic directions, equal forces: ⟨f_n⟩ =
    −6000 exactly, so f_initial = −6000 / (1 + 0.5·0.4·0.6·cos 0.5 / 2)."""
    th = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    snap = lattice_snapshot(th, np.full(th.size, -6000.0), 0.2)
    base = continuum.paper_params(chi=0.4, chi_star=0.6, phi=0.5)
    cal = compare.calibrate_model(base, snap, ["f_initial"], exclude=0.0)
    want = -6000.0 / (1 + 0.4 * 0.6 * math.cos(0.5) / 2)
    assert cal.params.f_initial == pytest.approx(want, rel=1e-12)
    assert cal.table["value_se"].iloc[0] == pytest.approx(0.0, abs=1e-9)   # no scatter, nothing else measured
    assert cal.params.replace(f_initial=base.f_initial) == base
    assert list(cal.table["parameter"]) == ["f_initial"]


def test_phi_weighted_mean_force_of_the_model_density():
    """The relation inverted above, checked on the model's own quadrature:
    ∫Φ f^n dθ / ∫Φ dθ of continuum's (1.3) and (2.3) at ε = 0."""
    p = continuum.paper_params(chi=0.35, chi_star=0.25, phi=-1.1, m_angle=0.7)
    s = compare.model_sample(p, np.zeros((2, 2)))
    mean = float(np.sum(s.weight * s.fn) / s.total)
    assert mean == pytest.approx(p.f_initial * (1 + p.chi * p.chi_star * math.cos(p.phi) / 2),
                                 rel=1e-10)


def test_round_trip_model_contacts_calibrate_back():
    """Contacts drawn from the model's own sample (compare.model_sample at
    ε = 0: directions ∝ Φ of (1.3), forces of (2.3)) calibrate back to the
    parameters that made them."""
    truth = continuum.paper_params(nu0=0.15, chi=0.25, m_angle=1.9, chi_star=0.35, phi=0.6,
                                   f_initial=-7000.0)
    s = compare.model_sample(truth, np.zeros((2, 2)))
    rng = np.random.default_rng(8)
    k = rng.choice(s.theta.size, size=20000, p=s.weight / s.total)
    snap = lattice_snapshot(s.theta[k], s.fn[k], truth.nu0)
    cal = compare.calibrate_model(continuum.paper_params(), snap, ALL, exclude=0.0)
    t = cal.table.set_index("parameter")
    assert cal.params.nu0 == pytest.approx(truth.nu0, abs=1e-12)
    for key in ("chi", "chi_star", "phi", "f_initial"):
        assert abs(getattr(cal.params, key) - getattr(truth, key)) < 4 * t.loc[key, "value_se"], key
    assert abs(axial(cal.params.m_angle, truth.m_angle)) < 4 * t.loc["m", "value_se"]
    # what was not calibrated is left alone
    for key in ("R", "kn", "kt", "mu", "k_ms", "k_gs"):
        assert getattr(cal.params, key) == getattr(truth, key)


def test_void_fraction_se_is_the_ratio_estimators():
    """Equal disks in columns with gaps a, a, b, b, ... and rows at spacing
    h: the interior power (Voronoi) cells are h × w with w the mean of a
    column's two gaps (a, (a+b)/2, b, (a+b)/2, ...).  ν = 1 − ΣA_d/ΣA_c and
    the ratio estimator's SE √(Σ(A_d − ρA_c)²/(n(n−1)))/mean(A_c), ρ =
    ΣA_d/ΣA_c, by hand from those widths."""
    h, ga, gb = 0.0105, 0.0102, 0.0118
    gaps = np.tile([ga, ga, gb, gb], 4)
    xs = np.concatenate([[0.0], np.cumsum(gaps)])
    ys = np.arange(12) * h
    x, y = (q.ravel() for q in np.meshgrid(xs, ys))
    p = pd.DataFrame({"id": np.arange(x.size), "x": x, "y": y, "r": np.full(x.size, R)})
    c = pd.DataFrame(columns=["i", "j", "nx", "ny", "fn", "ft", "mode", "kind"])
    v = compare.void_fraction(compare.dem_sample(dem.Snapshot(p, c), exclude=0.0))
    widths = 0.5 * (gaps[:-1] + gaps[1:])            # interior columns
    cell = np.repeat(widths, ys.size - 2) * h        # interior rows
    assert v.n_cells == cell.size
    disk = np.full(cell.size, np.pi * R**2)
    rho = disk.sum() / cell.sum()
    n = cell.size
    se = np.sqrt(np.sum((disk - rho * cell) ** 2) / (n * (n - 1))) / cell.mean()
    assert v.nu == pytest.approx(1 - rho, rel=1e-12)
    assert v.nu_se == pytest.approx(se, rel=1e-9)
    assert v.nu_se > 1e-4          # the widths differ by 16 %: a visible SE


def test_unknown_key_names_it_and_the_allowed_set():
    th = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    snap = lattice_snapshot(th, np.full(th.size, -1.0), 0.2, side=6)
    with pytest.raises(ValueError, match=r"'nu'.*allowed.*'nu0'.*'f_initial'"):
        compare.calibrate_model(continuum.paper_params(), snap, ["nu", "chi"])


def test_m_of_an_isotropic_fabric_is_not_calibrated():
    """An isotropic sample (planted a_c = 0) has no direction: m keeps the
    given value with SE nan, and the table says why; χ is still measured."""
    rng = np.random.default_rng(11)
    th = sample_directions(rng, 4000, 0.0, 0.0)
    p0 = continuum.paper_params()
    cal = compare.calibrate_model(p0, lattice_snapshot(th, np.full(th.size, -5000.0), 0.18),
                                  ["chi", "m"], exclude=0.0)
    t = cal.table.set_index("parameter")
    assert cal.params.m_angle == p0.m_angle and t.loc["m", "value"] == p0.m_angle
    assert math.isnan(t.loc["m", "value_se"]) and "not determined" in t.loc["m", "measure"]
    assert t.loc["chi", "value"] < 3 * math.sqrt(math.pi / th.size)


def test_affinity_closure_is_the_first_increments_slopes(tmp_path):
    """alpha_n, alpha_t are contact_kinematics' slopes over snapshot 0 → 1,
    with their SEs, and enter the params; without the second snapshot the
    error says what is missing."""
    from dem_helpers import small_config
    cfg = small_config(n_particles=150, axial_strain_max=0.001, contact_law="spring",
                       confining_pressure=8.65e5)
    run = dem.run_biaxial(cfg, tmp_path / "run", progress=False)
    s0, s1 = run.snapshot(0), run.snapshot(1)
    kin = compare.contact_kinematics(s0, s1, exclude=2.0)
    cal = compare.calibrate_model(continuum.paper_params(), s0, ["alpha_t", "alpha_n"],
                                  next_snapshot=s1)
    t = cal.table.set_index("parameter")
    assert list(t.index) == ["alpha_n", "alpha_t"]   # the order of CALIBRATION_KEYS
    assert (cal.params.alpha_n, cal.params.alpha_t) == (kin.affinity_n, kin.affinity_t)
    assert (t.loc["alpha_n", "value_se"], t.loc["alpha_t", "value_se"]) == (kin.affinity_n_se, kin.affinity_t_se)
    assert 0.0 < kin.affinity_t < 1.0 and kin.affinity_t_se > 0  # the DEM is not affine
    with pytest.raises(ValueError, match=r"\['alpha_n'\] needs the DEM's second snapshot"):
        compare.calibrate_model(continuum.paper_params(), s0, ["alpha_n"])
