"""The attribution ladder (compare.attribute) on planted DEM sequences.

(a) The model's own mean-field contacts as a DEM: a touching hexagonal
lattice of equal disks (ν = 1 − π/(2√3), the lower end of (2.16), where
N(ν) = 6 = Z, power cells 2√3 R² = πR²/(1 − ν)), six contacts per disk at
uniformly spaced directions, χ = 0, forces by the model's law, moved with a
planted homogeneous strain (no slip, no loss): every step after ``model``
changes nothing and the residual is the finite-strain lever term only.
(b) Dimers whose tangential relative displacements are 0.8 of the affine
ones (through the disks' rotations): the ``kinematics`` step reproduces
the DEM's q/p and the measured α_t is 0.8.  (c) The ``coordination`` step
is the scalar factor (1 − ν_true)Z / ((1 − ν)N(ν)).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

import compare
import continuum
import dem

R = 0.005
KN = KT = 4.0e7
TILT = np.radians(7.0)
F_INIT = -100.0     # N: kn 2R / |f_init| = 4000, so q/p ≈ 10³|E| ≫ the O(|E|) lever term


def _strain(e, shear=0.3, excess=1e-10):
    """Symmetric H = [[a, b], [b, −e]], b = shear·e, det(I + H) = 1 + excess
    (isochoric to 1e-10, so ν = void_ratio(ν0, H) stays at or above ν0)."""
    b = shear * e
    a = (1.0 + excess + b * b) / (1.0 - e) - 1.0
    return np.array([[a, b], [b, -e]])


class FakeRun:
    """A dem.Run stand-in: disks at c + (x0 − c)(I + H_k)ᵀ (c the centroid)
    with accumulated angles ``angles(k)``, the contacts ``pairs`` with normals
    along the current branch, contact points at its midpoint, forces
    ``forces(k)`` -> (fn, ft, mode); walls at ``walls`` (x_left, x_right,
    y_bottom, y_top) of snapshot 0, stretched by H11, H22 about c (the
    region excludes the 2 d̄ next to them)."""

    def __init__(self, x0, pairs, strains, angles, forces, walls):
        self.x0, self.pairs, self.strains = x0, pairs, strains
        self.angles, self.forces, self.walls = angles, forces, np.asarray(walls)
        self.n_snapshots = len(strains)
        self.history = pd.DataFrame({"eps11": [h[0, 0] for h in strains],
                                     "eps22": [h[1, 1] for h in strains],
                                     "q_over_p": 0.0})

    def snapshot(self, k):
        H = self.strains[k]
        c = self.x0.mean(axis=0)
        x = c + (self.x0 - c) @ (np.eye(2) + H).T
        i, j = self.pairs.T
        d = x[j] - x[i]
        n = d / np.linalg.norm(d, axis=1)[:, None]
        fn, ft, mode = self.forces(k)
        p = pd.DataFrame({"id": np.arange(len(x)), "x": x[:, 0], "y": x[:, 1], "r": R,
                          "theta_p": self.angles(k), "vx": 0.0, "vy": 0.0, "spin": 0.0})
        contacts = pd.DataFrame({"i": i, "j": j, "cx": x[i, 0] + d[:, 0] / 2,
                                 "cy": x[i, 1] + d[:, 1] / 2, "nx": n[:, 0], "ny": n[:, 1],
                                 "fn": fn, "ft": ft, "mode": mode, "kind": "particle"})
        w = np.repeat(c, 2) + (self.walls - np.repeat(c, 2)) * np.repeat(1 + np.diag(H), 2)
        return dem.Snapshot.from_frames(p, contacts, dict(zip(("x_left", "x_right", "y_bottom",
                                                               "y_top"), w.tolist())))


class FakeModel:
    """A continuum.BiaxialResult stand-in: the parameters and a history."""

    def __init__(self, params):
        self.params = params
        e22 = np.linspace(0.0, -0.001, 5)
        self.history = pd.DataFrame({"eps22": e22, "eps11": -e22, "nu": params.nu0})


def _frame(x0, pairs):
    """Normals, tangents and branch lengths of the contacts at x0."""
    d = x0[pairs[:, 1]] - x0[pairs[:, 0]]
    ell = np.linalg.norm(d, axis=1)
    n = d / ell[:, None]
    return n, np.column_stack([-n[:, 1], n[:, 0]]), ell


def _hex_lattice(m=24):
    """A patch of the touching hexagonal lattice tilted by TILT, its contacts,
    and walls well inside it (every region disk has its six neighbours)."""
    i, j = np.meshgrid(np.arange(m), np.arange(m))
    x = np.column_stack([(2 * R * (i + 0.5 * (j % 2))).ravel(), (np.sqrt(3) * R * j).ravel()])
    c, s = np.cos(TILT), np.sin(TILT)
    x = x @ np.array([[c, -s], [s, c]]).T
    mid, half = x.mean(axis=0), 0.3 * np.ptp(x, axis=0)
    walls = [mid[0] - half[0], mid[0] + half[0], mid[1] - half[1], mid[1] + half[1]]
    return x, cKDTree(x).query_pairs(2 * R * (1 + 1e-9), output_type="ndarray"), walls


def _hex_params(**kw):
    base = dict(R=R, nu0=continuum.NU_RANGE[0], chi=0.0, chi_star=0.2, phi=0.3,
                f_initial=F_INIT, kn=KN, kt=KT, mu=0.5, k_gs=250.0, k_ms=250.0,
                m_angle=math.pi / 2)
    base.update(kw)
    return continuum.ModelParams(**base)


STRAINS_A = [np.zeros((2, 2)), _strain(2e-5), _strain(5e-5)]


def _hex_run(params, strains, drop=None):
    """The lattice with the model's forces: f^n = f0(θ) + kn 2R n·E n,
    f^t = kt 2R t·E n (by hand: the test keeps to no slip and no loss);
    ``drop`` a mask of contacts carrying no force (fn = 0)."""
    x0, pairs, walls = _hex_lattice()
    n, t, ell = _frame(x0, pairs)
    th = np.arctan2(n[:, 1], n[:, 0]) - params.m_angle
    f0 = params.f_initial * (1 + params.chi_star * np.cos(2 * th + params.phi))

    def forces(k):
        E = strains[k]
        fn = f0 + params.kn * ell * np.einsum("ka,ab,kb->k", n, E, n)
        ft = params.kt * ell * np.einsum("ka,ab,kb->k", t, E, n)
        assert np.all(fn < 0) and np.all(np.abs(ft) < params.mu * np.abs(fn))
        if drop is not None:
            fn, ft = np.where(drop, 0.0, fn), np.where(drop, 0.0, ft)
        return fn, ft, "MS"

    return FakeRun(x0, pairs, strains, lambda k: 0.0, forces, walls)


@pytest.fixture(scope="module")
def lattice():
    params = _hex_params()
    run = _hex_run(params, STRAINS_A)
    model = FakeModel(params)
    return run, model, compare.attribute(run, model)


def _rows(att, k, table="table"):
    t = getattr(att, table)
    return t[t["snapshot"] == k].set_index("step")


def test_table_layout(lattice):
    _, _, att = lattice
    assert list(att.table.columns) == list(compare.ATTRIBUTION_COLUMNS)
    assert list(att.table["step"][:7]) == list(compare.ATTRIBUTION_STEPS)
    assert list(att.alone["step"][:6]) == list(compare.ALONE_STEPS)
    assert len(att.table) == 7 * len(STRAINS_A) and len(att.alone) == 6 * len(STRAINS_A)
    # snapshot 0: no strain, no gap: every share NaN
    shares = [c for c in att.table.columns if c.startswith("share_")]
    assert att.table.loc[att.table["snapshot"] == 0, shares].isna().all().all()


def test_network_at_snapshot_0_is_the_dems_love_weber_stress(lattice, dropped):
    """At E = 0 the network carries the DEM's own forces on the disks and
    cells of compare.love_weber: the same σ (q/p, p) and the same sample
    (a_n, a_t, Z) to rounding."""
    for att in (lattice[2], dropped[2]):
        r = _rows(att, 0)
        for step in ("network", "sliding", "kinematics"):
            for m in ("q_over_p", "a_n", "a_t", "Z"):
                assert r.loc[step, m] == pytest.approx(r.loc["dem", m], abs=1e-12), (step, m)
            assert r.loc[step, "p"] == pytest.approx(r.loc["dem", "p"], rel=1e-12), step


def test_model_step_is_the_paths_model_kinematic(lattice):
    run, model, att = lattice
    path = compare.path_table(run, model)
    for k in (1, 2):
        q = _rows(att, k).loc["model", "q_over_p"]
        assert q == pytest.approx(path["q_over_p_model_kinematic"].iloc[k], abs=1e-12)
        assert q > 0.01      # a real deviator: ≈ 10³ |E|


def test_the_models_own_contacts_give_no_step_and_no_residual(lattice):
    """The 6-direction sum over the lattice integrates f ⊗ n (trigonometric of
    order ≤ 4 for χ = 0, no slip, no loss) exactly, a_c = 0 on both sides, Z = 6
    = N(ν) and ν_true = ν: every step after ``model`` moves q/p, a_n, a_t by
    rounding only and p by ν_true − ν (disks overlapping in the compressed
    bonds, lens area ≤ (8√2/3)R²δ^{3/2} per bond at overlap δ·2R ≤ 2R|E|:
    < 1e-6 of p here).  The residual is the finite-strain lever term: the DEM's
    Love–Weber stress uses the current branches (I + H) b, the ladder the
    reference ones, σ_dem = σ (I + H)ᵀ, which moves q/p and p/|p| by < 3 max|H|."""
    run, _, att = lattice
    for k in (1, 2):
        r = _rows(att, k)
        h = float(np.abs(np.linalg.eigvalsh(STRAINS_A[k])).max())
        # overlap of a bond compressed by δ = |n·E n| ≤ h: lens (8√2/3)R²δ^{3/2};
        # three bonds per disk, cell 2√3 R², 1/(1 − ν) < 1.2: p moves by < 1.2 lens
        lens = 3 * (8 * math.sqrt(2) / 3) * h ** 1.5 / (2 * math.sqrt(3))
        steps = list(compare.ATTRIBUTION_STEPS[:5])
        for before, after in zip(steps, steps[1:]):
            a, b = r.loc[before], r.loc[after]
            # α (kinematics) is measured from centres differenced at ulp(0.1 m) over
            # |Δu| ≈ 2R|E| ≥ 2e-7 m: 1e-10 relative; the other steps are exact to rounding
            tol = 1e-9 if after == "kinematics" else 1e-12
            assert b["q_over_p"] == pytest.approx(a["q_over_p"], abs=tol), after
            assert b["a_n"] == pytest.approx(a["a_n"], abs=tol), after
            assert b["a_t"] == pytest.approx(a["a_t"], abs=tol), after
            assert b["p"] == pytest.approx(a["p"], rel=1.2 * lens + 1e-9), after
            assert b["Z"] == pytest.approx(a["Z"], abs=1e-7), after
            assert b["sliding_fraction"] == a["sliding_fraction"] == 0.0, after
        res = r.loc["residual"]
        assert abs(res["q_over_p"]) < 3 * h and abs(res["p"]) < 3 * h * r.loc["dem", "p"]
        assert abs(res["a_n"]) < 10 * h and abs(res["a_t"]) < 10 * h and res["Z"] == 0.0
        assert r.loc["kinematics", "alpha_t"] == pytest.approx(1.0, abs=1e-9)
        assert r.loc["kinematics", "alpha_n"] == pytest.approx(1.0, abs=1e-9)
        # the gap itself is below the floor: no share
        assert r[[c for c in r.columns if c.startswith("share_")]].isna().all().all()


def test_alone_rows(lattice):
    """coordination alone is the ladder's first step, network alone its
    ``sliding`` step; the grid evaluator's quadrature error (720 directions,
    a smooth integrand here) is at rounding level."""
    _, _, att = lattice
    for k in (1, 2):
        lad, alone = _rows(att, k), _rows(att, k, "alone")
        m = list(compare.ATTRIBUTION_MEASURES)
        pd.testing.assert_series_equal(alone.loc["coordination", m], lad.loc["coordination", m])
        pd.testing.assert_series_equal(alone.loc["network", m], lad.loc["sliding", m],
                                       check_names=False)
        g = alone.loc["grid"]
        assert g["q_over_p"] == pytest.approx(lad.loc["model", "q_over_p"], abs=1e-12)
        assert g["p"] == pytest.approx(lad.loc["model", "p"], rel=1e-12)
        assert alone.loc["kinematics", "q_over_p"] == pytest.approx(g["q_over_p"], abs=1e-9)


def test_network_and_sliding_steps_against_the_models_law_on_six_directions():
    """With μ = 0.05 some lattice contacts would slide: the ``network`` step is
    the uncapped law summed over the lattice's six directions,
    (1 − ν)/(πR) Σ_k (N/6) f(θ_k) ⊗ n_k (here by continuum.contact_forces with
    μ = 1e9 for "no cap"), ``sliding`` the same with the cap, and their
    sliding fraction the share of directions with kt|Δu^t| ≥ μ|f^n|."""
    params = _hex_params(mu=0.05)
    run = _hex_run(_hex_params(), STRAINS_A)      # the DEM forces do not enter these steps
    att = compare.attribute(run, FakeModel(params), snapshots=[0, 2])
    r = _rows(att, 2)
    x0, pairs, _ = _hex_lattice()
    n, _, _ = _frame(x0, pairs)
    th = np.mod(np.arctan2(n[:, 1], n[:, 0]), np.pi)
    _, first = np.unique(np.round(th, 9), return_index=True)
    th = np.concatenate([th[first], th[first] + np.pi]) - params.m_angle  # six directions, from m
    assert th.size == 6
    E = STRAINS_A[2]
    nu = 1 - math.pi / (2 * math.sqrt(3))
    for step, mu in (("network", 1e9), ("sliding", params.mu)):
        fn, ft, _, mode = continuum.contact_forces(params.replace(mu=mu), th, E, np.zeros(2))
        nn, tt = continuum.directions(params, th)
        f = fn[:, None] * nn + ft[:, None] * tt
        J = float(np.linalg.det(np.eye(2) + E))   # the region's area ratio A_k / A_0
        sig = (1 - nu) / (math.pi * R) * np.einsum("ka,kb->ab", f, nn) / J
        q = compare.q_over_p(sig[0, 0], sig[1, 1])
        p = -0.5 * (sig[0, 0] + sig[1, 1])
        # the ladder's area A_0 det(I + H) is the lattice's exactly; ν of 2√3 R² cells
        assert r.loc[step, "q_over_p"] == pytest.approx(float(q), abs=1e-10), step
        assert r.loc[step, "p"] == pytest.approx(float(p), rel=1e-10), step
    _, _, _, mode = continuum.contact_forces(params, th, E, np.zeros(2))
    gross = np.isin(mode, [continuum.GS_PLUS, continuum.GS_MINUS])
    assert 0 < gross.sum() < 6
    assert r.loc["network", "sliding_fraction"] == pytest.approx(gross.mean(), abs=1e-12)
    assert r.loc["sliding", "sliding_fraction"] == pytest.approx(gross.mean(), abs=1e-12)
    assert r.loc["sliding", "q_over_p"] < r.loc["network", "q_over_p"]  # the cap bites


ALPHA_T = 0.8
STRAINS_B = [np.zeros((2, 2)), _strain(5e-5, shear=0.1, excess=1e-5),
             _strain(1e-4, shear=0.1, excess=2e-5)]


@pytest.fixture(scope="module")
def dimers():
    """Isolated dimers (two disks, one contact) on a 20 × 20 grid of spacing
    6R, directions uniformly spaced over [0, π); centres affine, each disk
    rotated by 0.2 t·E n so that Δu^t = ℓ t·E n − R(Δφ_i + Δφ_j) = 0.8 ℓ t·E n;
    forces by the model's law (by hand) with those displacements, μ = 0.3
    (none slides at the first strain, some at the second)."""
    g = 20
    i, j = np.meshgrid(np.arange(g), np.arange(g))
    centre = 6 * R * np.column_stack([i.ravel(), j.ravel()])
    th = (np.arange(g * g) + 0.5) * np.pi / (g * g)
    th = np.random.default_rng(3).permutation(th)
    u = np.column_stack([np.cos(th), np.sin(th)])
    x0 = np.concatenate([centre - R * u, centre + R * u])
    pairs = np.column_stack([np.arange(g * g), g * g + np.arange(g * g)])
    n, t, ell = _frame(x0, pairs)
    params = continuum.paper_params(f_initial=F_INIT, mu=0.3)

    def tangential(k):
        return np.einsum("ka,ab,kb->k", t, STRAINS_B[k], n)

    def forces(k):
        E = STRAINS_B[k]
        fn = F_INIT + KN * ell * np.einsum("ka,ab,kb->k", n, E, n)
        du_t = ALPHA_T * ell * tangential(k)
        cap = params.mu * np.abs(fn)
        slide = KT * np.abs(du_t) >= cap
        ft = np.where(slide, np.sign(du_t) * cap, KT * du_t)
        mode = np.where(slide, np.where(du_t < 0, "GS-", "GS+"), "MS")
        assert np.all(fn < 0) and (k != 2 or 0.05 < slide.mean() < 0.5)
        return fn, ft, mode

    def angles(k):
        a = 0.5 * (1 - ALPHA_T) * ell * tangential(k) / R
        return np.concatenate([a, a])

    # walls R beyond the outer centres: the region's edge (4R inside) runs midway
    # between two rows of dimers, 2R from the nearest disk, whatever the strain
    lo, hi = centre.min(axis=0) - R, centre.max(axis=0) + R
    run = FakeRun(x0, pairs, STRAINS_B, angles, forces, [lo[0], hi[0], lo[1], hi[1]])
    return run, compare.attribute(run, FakeModel(params))


def test_kinematics_step_reproduces_a_dem_with_alpha_t_08(dimers):
    """α_t measured 0.8 (α_n 1); the ``kinematics`` step equals the DEM's
    q/p up to the lever term (< 3 max|H|, test above), its sliding fraction
    and a_t as well, while the ``sliding`` step (α = 1) misses the q/p by far
    more: the 20 % of the tangential displacement is what it attributes."""
    _, att = dimers
    for k in (1, 2):
        r = _rows(att, k)
        h = float(np.abs(STRAINS_B[k]).max())
        assert r.loc["dem", "alpha_t"] == pytest.approx(ALPHA_T, abs=1e-9)
        assert r.loc["dem", "alpha_n"] == pytest.approx(1.0, abs=1e-9)
        assert r.loc["kinematics", "q_over_p"] == pytest.approx(r.loc["dem", "q_over_p"],
                                                                abs=3 * h)
        assert r.loc["kinematics", "sliding_fraction"] == r.loc["dem", "sliding_fraction"]
        assert r.loc["kinematics", "a_t"] == pytest.approx(r.loc["dem", "a_t"], abs=10 * h)
        assert r.loc["kinematics", "Z"] == r.loc["dem", "Z"]
        miss = r.loc["sliding", "q_over_p"] - r.loc["dem", "q_over_p"]
        assert miss > 30 * h
        if k == 1:  # no contact slides: with kn = kt the tangential springs carry half of
            # q for directions spread uniformly (Σ of 2θ harmonics over ~650 random-order
            # sides: a few % off), so q(α_t = 1)/q(α_t = 0.8) = 2/1.8
            ratio = r.loc["sliding", "q_over_p"] / r.loc["dem", "q_over_p"]
            assert ratio == pytest.approx(2 / 1.8, abs=0.03)
        assert abs(r.loc["residual", "q_over_p"]) < 3 * h
        # the split of the kinematics step: α_n = 1, so all of it is tangential
        a = _rows(att, k, "alone")
        assert a.loc["kinematics_normal", "q_over_p"] == pytest.approx(
            r.loc["sliding", "q_over_p"], abs=1e-9)
        assert a.loc["kinematics_tangential", "q_over_p"] == pytest.approx(
            r.loc["kinematics", "q_over_p"], abs=1e-9)
        assert a.loc["kinematics_tangential", "share_q_over_p"] == pytest.approx(
            r.loc["kinematics", "share_q_over_p"], abs=1e-9)


@pytest.fixture(scope="module")
def dropped():
    """The lattice with a fifth of its contacts carrying no force (Z ≈ 4.8)
    against a model with ν0 = 0.2 (N = 3.40) and μ = 0.05 (the model slides)."""
    drop = np.random.default_rng(5).uniform(size=len(_hex_lattice()[1])) < 0.2
    run = _hex_run(_hex_params(), STRAINS_A, drop=drop)
    params = continuum.paper_params(f_initial=F_INIT, mu=0.05)
    return run, params, compare.attribute(run, FakeModel(params))


def test_coordination_step_is_the_scalar_factor(dropped):
    """The step keeps q/p, a_n, a_t and the sliding fraction to 1e-12 and
    scales p by (1 − ν_dem)Z / ((1 − ν)N(ν)), ν = void_ratio(ν0, E), Z and
    ν_dem the DEM's (compare.fabric, compare.void_fraction's nominal nu)."""
    run, params, att = dropped
    s0 = run.snapshot(0)
    mask0 = compare.region_mask(s0)
    for k in (1, 2):
        r = _rows(att, k)
        a, b = r.loc["model"], r.loc["coordination"]
        for m in ("q_over_p", "a_n", "a_t", "sliding_fraction"):
            assert b[m] == pytest.approx(a[m], abs=1e-12), m
        assert a["sliding_fraction"] > 0.01
        s = run.snapshot(k)
        sample = compare.dem_sample(s)
        z = compare.fabric(sample).Z
        vf = compare.void_fraction(sample)
        nu_true, nu_dem = vf.nu_true, vf.nu
        H = compare.region_strain(s0, s, mask0)
        nu = float(continuum.void_ratio(params.nu0, 0.5 * (H + H.T)))
        assert 4.3 < z < 5.3 and abs(nu_true - continuum.NU_RANGE[0]) < 1e-6
        n_nu = float(continuum.coordination_number(nu))
        ratio = (1 - nu_dem) * z / ((1 - nu) * n_nu)
        assert b["p"] / a["p"] == pytest.approx(ratio, rel=1e-12)
        assert b["Z"] / a["Z"] == pytest.approx(z / n_nu, rel=1e-12)


def test_shares_add_up_to_one_and_round_trip(dropped, tmp_path):
    """Where the gap is above the floor, the shares of coordination …
    residual add up to 1 (differences over the same gap; p and q/p have a
    gap here); save/load keeps both tables."""
    _, _, att = dropped
    rows = list(compare.ATTRIBUTION_STEPS[1:5]) + ["residual"]
    for k in (1, 2):
        r = _rows(att, k)
        for m in ("p", "q_over_p"):
            col = r.loc[rows, f"share_{m}"]
            assert col.notna().all(), m
            assert col.sum() == pytest.approx(1.0, abs=1e-12), m
    out = att.save(tmp_path / "att")
    assert sorted(f.name for f in out.iterdir()) == ["attribution.csv", "attribution_alone.csv"]
    back = compare.Attribution.load(out)
    pd.testing.assert_frame_equal(back.table, att.table, check_dtype=False)
    pd.testing.assert_frame_equal(back.alone, att.alone, check_dtype=False)
