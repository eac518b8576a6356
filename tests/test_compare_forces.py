"""compare force anisotropy, strong network and the stress–force–fabric
relation on synthetic contact sets with planted answers (docs/measures.md)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import compare
import dem
from compare_helpers import sample_directions

R = 0.005   # disk radius, m
F0 = -1000.0  # planted mean normal force, N (compression negative)


def pair_snapshot(theta, fn, ft):
    """One contact per pair of disks (2k, 2k+1); unchecked constructor (the
    replica loop makes hundreds)."""
    m = theta.size
    p = pd.DataFrame({"id": np.arange(2 * m), "x": np.zeros(2 * m), "y": np.zeros(2 * m),
                      "r": np.full(2 * m, R)})
    c = pd.DataFrame({"i": np.arange(0, 2 * m, 2), "j": np.arange(1, 2 * m, 2),
                      "nx": np.cos(theta), "ny": np.sin(theta), "fn": fn, "ft": ft,
                      "mode": np.full(m, "MS"), "kind": np.full(m, "particle")})
    return dem.Snapshot(p, c)


def planted(rng, m, a_c, theta_c, a_n, theta_n, a_t, theta_t, noise=True):
    """Directions from E(θ); f_n = f̄_n(θ)·g with g ~ Gamma(2, 1/2) (mean 1,
    CV 0.71, always compressive); f_t = f̄_t(θ) + N(0, 0.2|f0|)."""
    th = sample_directions(rng, m, a_c, theta_c)
    g = rng.gamma(2.0, 0.5, m) if noise else 1.0
    fn = F0 * (1 + a_n * np.cos(2 * (th - theta_n))) * g
    ft = -F0 * a_t * np.sin(2 * (th - theta_t)) + (rng.normal(0, 0.2 * abs(F0), m) if noise else 0)
    return th, fn, ft


def axial_diff(a, b):
    return float(compare._angles.wrap_axial(a - b))


def test_planted_force_anisotropy_recovered_within_4_se():
    rng = np.random.default_rng(2)
    a_n, theta_n, a_t, theta_t = 0.4, 0.5, 0.12, -0.3
    th, fn, ft = planted(rng, 20000, 0.3, 0.2, a_n, theta_n, a_t, theta_t)
    f = compare.force_anisotropy(compare.dem_sample(pair_snapshot(th, fn, ft)))
    # f0 = (1/N) Σ f_n / w estimates F0 with relative SE CV/√N = 0.005: 4 SE = 2 %
    assert f.f0 == pytest.approx(F0, rel=0.02)
    assert f.a_c == pytest.approx(0.3, abs=0.04)   # the weights' fabric: SE √(2/N) = 0.01
    # SEs reported by the estimator (delta method; checked against replica
    # scatter below); fixed seed, |z| < 4
    assert abs(f.a_n - a_n) < 4 * f.a_n_se, (f.a_n, f.a_n_se)
    assert abs(axial_diff(f.theta_n, theta_n)) < 4 * f.theta_n_se, (f.theta_n, f.theta_n_se)
    assert abs(f.a_t - a_t) < 4 * f.a_t_se, (f.a_t, f.a_t_se)
    assert abs(axial_diff(f.theta_t, theta_t)) < 4 * f.theta_t_se, (f.theta_t, f.theta_t_se)
    assert f.n_contacts == 40000 and f.n_independent == pytest.approx(20000)


def test_force_standard_errors_match_replica_scatter():
    """300 replicas of N = 1000: the SD of the estimates against the mean
    reported SE.  The SD of 300 replicas has a relative SE of 1/√600 = 4 %;
    20 % allows 4σ plus the first-order (delta-method) approximation, which
    was within 6 % of 400-replica scatter in every component at N = 2000."""
    rng = np.random.default_rng(9)
    case = (0.3, 0.2, 0.4, 0.5, 0.12, -0.3)
    rows = []
    for _ in range(300):
        f = compare.force_anisotropy(compare.dem_sample(pair_snapshot(*planted(rng, 1000, *case))))
        rows.append((f.a_n, axial_diff(f.theta_n, case[3]), f.a_t, axial_diff(f.theta_t, case[5]),
                     f.a_n_se, f.theta_n_se, f.a_t_se, f.theta_t_se))
    r = np.array(rows)
    np.testing.assert_allclose(r[:, :4].std(axis=0), r[:, 4:].mean(axis=0), rtol=0.2)


def test_inverse_density_weights_remove_the_fabric():
    """Uniform mean force on an anisotropic fabric (a_c = 0.45 along x2): the
    weighted estimator gives a_n ≈ 0; the unweighted sum (weights forced to
    1 by a_c = 0) mistakes the fabric for force anisotropy, a_n ≈ a_c."""
    rng = np.random.default_rng(4)
    th, fn, ft = planted(rng, 20000, 0.45, np.pi / 2, 0.0, 0.0, 0.0, 0.0)
    s = pair_snapshot(th, fn, ft)
    f = compare.force_anisotropy(compare.dem_sample(s))
    # a_n ≥ 0 is a modulus: its mean at zero is about the noise floor, SE ~ 0.007
    assert f.a_n < 4 * f.a_n_se, (f.a_n, f.a_n_se)
    raw = compare.force_anisotropy(compare.dem_sample(s), a_c=0.0, theta_c=0.0)
    assert raw.a_c == 0.0
    assert raw.a_n == pytest.approx(0.45, abs=4 * raw.a_n_se)
    assert abs(axial_diff(raw.theta_n, np.pi / 2)) < 0.05   # SE 0.007/0.45 ≈ 0.016 rad
    with pytest.raises(ValueError, match="a_c"):
        compare.force_anisotropy(compare.dem_sample(s), a_c=1.2, theta_c=0.0)


def test_strong_network_of_exponential_forces():
    """Exponential |f_n|: P(f > ⟨f⟩) = e⁻¹ = 0.368 carrying 2e⁻¹ = 73.6 % of
    Σ|f_n| (Radjai et al. 1998).  SD over 400 seeds at N = 50 000: 0.0015 and
    0.0013, so 0.006 is 4σ."""
    rng = np.random.default_rng(6)
    m = 50000
    th = rng.uniform(0, 2 * np.pi, m)
    s = pair_snapshot(th, -rng.exponential(1000.0, m), np.zeros(m))
    f = compare.force_anisotropy(compare.dem_sample(s))
    assert f.strong_fraction == pytest.approx(np.exp(-1), abs=0.006)
    assert f.strong_share == pytest.approx(2 * np.exp(-1), abs=0.006)
    assert f.mean_fn == pytest.approx(-1000.0, rel=0.02)   # SE 1000/√50000 = 0.45 %


def love_weber_q_over_p(th, fn, ft):
    """q/p = (σ₁ − σ₂)/(σ₁ + σ₂) (compressive principal values) of
    σ = (1/A) Σ_c f ⊗ l, f = f_n n + f_t t the force of j on i, l = 2R n
    (equal radii; A cancels); and the major compression axis."""
    n = np.column_stack([np.cos(th), np.sin(th)])
    t = np.column_stack([-n[:, 1], n[:, 0]])
    f = fn[:, None] * n + ft[:, None] * t
    sig = np.einsum("ki,kj->ij", f, 2 * R * n)
    lam, vec = np.linalg.eigh(-0.5 * (sig + sig.T))     # compression positive
    return (lam[1] - lam[0]) / (lam[1] + lam[0]), np.arctan2(vec[1, 1], vec[0, 1])


def test_stress_force_fabric_relation():
    """Coaxial planted set along x2 (a_c = 0.25, a_n = 0.4, a_t = 0.1).

    For second-order densities q/p = (a_c + a_n + a_t)/(2 + a_c a_n) is exact
    (= 0.357143 here).  On a sample, Love–Weber q/p and the relation applied
    to the estimated a's differ only by the sample's higher harmonics: over
    30 seeds at N = 40 000 the difference had SD 5.5e-4 and max 1.2e-3, so
    3e-3 is > 5σ.  The small-anisotropy form ½(a_c + a_n + a_t) = 0.375 is
    off by the factor (2 + a_c a_n)/2 = 1.05, which the test also pins.
    """
    rng = np.random.default_rng(12)
    a_c, a_n, a_t = 0.25, 0.4, 0.1
    th, fn, ft = planted(rng, 40000, a_c, np.pi / 2, a_n, np.pi / 2, a_t, np.pi / 2)
    qp, axis = love_weber_q_over_p(th, fn, ft)
    s = pair_snapshot(th, fn, ft)
    fab, fa = compare.fabric(compare.dem_sample(s)), compare.force_anisotropy(compare.dem_sample(s))
    pred = compare.q_over_p_from_anisotropy(fab.a_c, fa.a_n, fa.a_t)
    assert pred == pytest.approx(qp, abs=3e-3)
    assert abs(axial_diff(axis, np.pi / 2)) < 0.02        # compression along x2
    # sampling SD of q/p itself: 3.5e-3 over the 30 seeds; 4σ = 0.014
    assert qp == pytest.approx((a_c + a_n + a_t) / (2 + a_c * a_n), abs=0.014)
    half = 0.5 * (fab.a_c + fa.a_n + fa.a_t)
    assert half / pred == pytest.approx(1 + fab.a_c * fa.a_n / 2, rel=1e-12)
    assert half / qp == pytest.approx(1 + a_c * a_n / 2, abs=0.01)   # 1.05 ± 3e-3/0.357
