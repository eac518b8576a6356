"""A distribution of initial normal forces among the contacts of a direction
(ModelParams force_distribution, continuum._force_distribution).

Checked: validation and the scenario keys; the levels of the quadrature
against hand-derived cells; the contact forces of a direction, averaged over
the exponential distribution, against their closed forms with the error
bound of the cell rule (and the brief's purely tangential load: the sliding
share 1 − e^(−s), the mean force below the cap μ|f0|(1 − e^(−s))); the
stress and couple stress against an adaptive quadrature of (1.1)–(1.2) over
the levels' contact laws evaluated directly (no scaling); the tangent moduli
against finite differences; "uniform" as the paper's model (the mixture of
one level is it bit for bit; a distribution under which no contact changes
mode is it to rounding); the biaxial test, its stage tables and Fig. 6; the
model's sample in compare.
"""

import math

import numpy as np
import pytest

import compare
import continuum
from continuum._force_distribution import level_states, level_sum
from compare.workbench._scenario import model_inputs
from continuum._tangent import _level_tangent
from continuum_states import PARAM_SETS, agreement, random_states, state_levels
from test_tangent import assert_nu_derivative_matches_differences, assert_tangent_matches_differences

EXP = dict(force_distribution="exponential")


def _exp_params(k=0, levels=32, **changes):
    return PARAM_SETS[k].replace(**EXP, force_levels=levels, **changes)


# --- parameters --------------------------------------------------------------

@pytest.mark.parametrize("changes, start, allowed", [
    (dict(force_distribution="gauss"), "force_distribution = 'gauss'", "'exponential'"),
    (dict(force_levels=1), "force_levels = 1", "2 ≤ force_levels ≤ 256"),
    (dict(force_levels=257), "force_levels = 257", "2 ≤ force_levels ≤ 256"),
    (dict(force_levels=8.0), "force_levels = 8.0", "an integer"),
    (dict(force_levels=True), "force_levels = True", "an integer"),
    (dict(force_table=(0.5, 1.5)), "force_table = [0.5, 1.5]", "only with 'table'"),
    (dict(force_distribution="table"), "force_table = []", "at least 2"),
    (dict(force_distribution="table", force_table=(1.0, 1.0, 2.0)), "force_table = [1.0, 1.0",
     "strictly increasing"),
    (dict(force_distribution="table", force_table=(-0.1, 1.0)), "force_table = [-0.1", "0 ≤"),
    (dict(force_distribution="table", force_table=(0.0, math.inf)), "force_table = [0.0, inf",
     "finite"),
    (dict(force_distribution="table", force_table="12"), "force_table = '12'", "numbers"),
])
def test_bad_distribution_is_named(changes, start, allowed):
    with pytest.raises(ValueError) as err:
        continuum.paper_params(**changes)
    msg = str(err.value)
    assert msg.startswith(start) and allowed in msg and "\n" not in msg


def test_defaults_and_table_type():
    p = continuum.paper_params()
    assert (p.force_distribution, p.force_levels, p.force_table) == ("uniform", 32, ())
    q = p.replace(force_distribution="table", force_table=[0, 1, 3])   # a list, ints
    assert q.force_table == (0.0, 1.0, 3.0) and isinstance(q.force_table, tuple)
    assert hash(q) == hash(p.replace(force_distribution="table", force_table=(0.0, 1.0, 3.0)))


def test_levels_are_the_cells_derived_by_hand():
    # J = 2: the Gauss–Legendre weights on [0, 1] are ½, ½, so the cells are u < ½, u > ½.
    # Exponential (median ln 2): x1 = E[x | x < ln 2] = 2 ∫_0^ln2 x e^(−x) dx = 1 − ln 2,
    # x2 = 2 ∫_ln2^∞ x e^(−x) dx = 1 + ln 2.
    x, w = continuum.force_levels(_exp_params(levels=2))
    np.testing.assert_allclose(w, [0.5, 0.5], rtol=0, atol=1e-15)
    np.testing.assert_allclose(x, [1 - math.log(2), 1 + math.log(2)], rtol=1e-14)
    # a table Q = (0, 1, 4) at u = 0, ½, 1: mean ¼ + 5/4 = 3/2; cells: ¼/½ and (5/4)/½,
    # normalised by the mean: 1/3 and 5/3
    p = continuum.paper_params(force_distribution="table", force_table=(0, 1, 4), force_levels=2)
    np.testing.assert_allclose(continuum.force_levels(p)[0], [1 / 3, 5 / 3], rtol=1e-14)
    # J = 32: probabilities and mean exact, each level inside its cell, the weakest
    # cell 0.0035 of the contacts (Gauss–Legendre's end weight)
    x, w = continuum.force_levels(_exp_params(levels=32))
    edges = np.concatenate([[0.0], np.cumsum(w)])
    with np.errstate(divide="ignore"):     # Q(1) = ∞
        q = -np.log1p(-np.minimum(edges, 1.0))
    assert abs(w.sum() - 1) < 1e-15 and abs(w @ x - 1) < 1e-15
    assert np.all((x > q[:-1]) & (x < q[1:]))
    assert 0.0035 < w[0] < 0.0036 and 0.0017 < x[0] < 0.0018
    assert np.array_equal(continuum.force_levels(continuum.paper_params())[0], [1.0])


# --- the contact forces of a direction against the exponential closed form ------

def _closed_form(p, theta, eps, kappa):
    """Means over x ~ e^(−x) of the contacts of direction θ (from m) at (ε, κ), from
    the law (2.2)–(2.7), (2.11)–(2.12) with initial force x f0(θ):
    NC for x ≤ a = kn Δu^n/|f0|, GS for a < x ≤ b = (kn Δu^n + kt|Δu^t|/μ)/|f0|,
    MS above.  With A = e^(−a⁺), B = e^(−b⁺) (a⁺ = max(a, 0)):
      E f^n = −|f0|(1 + a⁺)A + kn Δu^n A
      E f^t = kt Δu^t B + sign(Δu^t) μ [|f0|((1 + a⁺)A − (1 + b⁺)B) − kn Δu^n (A − B)]
      E M   = 2R κ·n [k_MS B + k_GS (A − B)],   share in gross slip A − B,
    and the breaks a⁺ (if a > 0), b⁺ (if b > 0) of these piecewise-linear integrands."""
    g = theta + p.m_angle
    n = np.stack([np.cos(g), np.sin(g)], -1)
    t = np.stack([-n[..., 1], n[..., 0]], -1)
    dun = p.alpha_n * 2 * p.R * np.einsum("...ka,...ab,...kb->...k", n, eps, n)
    dut = p.alpha_t * 2 * p.R * (np.einsum("...kq,...qr,...kr->...k", t, eps, n)
                                 - p.R * np.einsum("...kf,...f->...k", n, kappa))
    f0 = np.abs(p.f_initial * (1 + p.chi_star * np.cos(2 * theta + p.phi)))
    a = p.kn * dun / f0
    b = (p.kn * dun + p.kt * np.abs(dut) / p.mu) / f0
    ap, bp = np.maximum(a, 0.0), np.maximum(b, 0.0)
    A, B = np.exp(-ap), np.exp(-bp)
    fn = -f0 * (1 + ap) * A + p.kn * dun * A
    ft = p.kt * dut * B + np.sign(dut) * p.mu * (f0 * ((1 + ap) * A - (1 + bp) * B)
                                                 - p.kn * dun * (A - B))
    roll = 2 * p.R * np.einsum("...kf,...f->...k", n, kappa)
    M = roll * (p.k_ms * B + p.k_gs * (A - B))
    return dict(fn=fn, ft=ft, M=M, gs=A - B, f0=f0, roll=roll,
                breaks=np.stack([np.where(a > 0, ap, np.nan), np.where(b > 0, bp, np.nan)], -1))


def _cell_bounds(p, breaks):
    """w_j and w_j (Q(U_j) − Q(U_{j−1})) of the cell holding each break (0 where none):
    the cell rule is exact on cells where the integrand is linear in x; on a cell with a
    break, |g(x_j) − E[g | cell]| ≤ (jump of g) for a step, ≤ L (Q(U_j) − Q(U_{j−1}))
    for a continuous g of slope ≤ L."""
    _, w = continuum.force_levels(p)
    edges = np.concatenate([[0.0], np.cumsum(w)])
    edges[-1] = 1.0
    with np.errstate(divide="ignore"):     # Q(1) = ∞: the top cell's bound is void
        q = -np.log1p(-edges)
    u = 1.0 - np.exp(-np.nan_to_num(breaks, nan=0.0))
    j = np.clip(np.searchsorted(edges, u, side="right") - 1, 0, len(w) - 1)
    has = np.isfinite(breaks)
    return np.where(has, w[j], 0.0), np.where(has, w[j] * (q[j + 1] - q[j]), 0.0)


@pytest.mark.parametrize("k", [0, 1, 3])
def test_direction_means_against_the_exponential_closed_form(k):
    p = _exp_params(k, levels=32)
    rng = np.random.default_rng(40 + k)
    eps, kappa = random_states(p, 300, seed=30 + k)
    theta = rng.uniform(0, 2 * np.pi, size=(300, 40))
    fn, ft, M, _ = continuum.contact_forces(p, theta, eps, kappa)
    lv = continuum.contact_force_levels(p, theta, eps, kappa)
    _, w = continuum.force_levels(p)
    gs = level_sum(w, (lv[3] == continuum.GS_PLUS) | (lv[3] == continuum.GS_MINUS), 0)
    ref = _closed_form(p, theta, eps, kappa)
    step, width = _cell_bounds(p, ref["breaks"])
    f0 = ref["f0"]
    floor = 1e-12 * f0                       # rounding of the sum over 32 levels
    bound_fn = f0 * width[..., 0] + floor    # slope |f0| beyond a, none below
    bound_ft = p.mu * f0 * width.sum(-1) + floor            # slope μ|f0| in gross slip
    bound_M = np.abs(ref["roll"]) * (max(p.k_gs, p.k_ms) * step[..., 0]
                                     + abs(p.k_gs - p.k_ms) * step[..., 1]) + 1e-12 * p.k_ms
    assert np.all(np.abs(fn - ref["fn"]) <= bound_fn)
    assert np.all(np.abs(ft - ref["ft"]) <= bound_ft)
    assert np.all(np.abs(M - ref["M"]) <= bound_M + 1e-12 * np.abs(ref["M"]))
    assert np.all(np.abs(gs - ref["gs"]) <= step.sum(-1) + 1e-14)
    # the sample covers every regime, and the bounds are tight enough to mean something
    assert 0.2 < np.mean(ref["gs"] > 1e-3) < 0.95 and np.mean(np.isfinite(ref["breaks"])) > 0.3
    assert np.median(width[..., 0][np.isfinite(ref["breaks"][..., 0])]) < 2e-3


@pytest.mark.parametrize("levels", [8, 32, 128])
def test_purely_tangential_load(levels):
    # ε antisymmetric, κ = 0, χ* = 0: Δu^n = 0 and Δu^t = 2R γ in every direction
    # (t·ε·n = γ for ε = [[0, −γ], [γ, 0]]), so each direction's contacts slide for
    # x < s = kt 2R γ/(μ|f0|): the sliding share is 1 − e^(−s) and the mean tangential
    # force μ|f0| E[min(x, s)] = μ|f0| ∫_0^s e^(−x) dx = μ|f0| (1 − e^(−s)).
    p = _exp_params(0, levels=levels)
    s = np.array([0.003, 0.05, 0.3, 1.0, 2.5])
    gamma = s * p.mu * abs(p.f_initial) / (2 * p.R * p.kt)
    eps = np.zeros((len(s), 2, 2))
    eps[:, 0, 1], eps[:, 1, 0] = -gamma, gamma
    theta = np.linspace(0, 2 * np.pi, 9)[None, :-1]
    fn, ft, _, mode = continuum.contact_force_levels(p, theta, eps, np.zeros(2))
    _, w = continuum.force_levels(p)
    share = level_sum(w, mode == continuum.GS_PLUS, 0)
    mean_ft = level_sum(w, ft, 0)
    step, width = _cell_bounds(p, np.stack([s, s], -1)[:, None, :])
    exact = 1 - np.exp(-s)[:, None]
    assert np.all(np.abs(share - exact) <= step[..., 0] + 1e-15)
    cap = p.mu * abs(p.f_initial)
    assert np.all(np.abs(mean_ft / cap - exact) <= width[..., 0] + 1e-14)
    np.testing.assert_allclose(level_sum(w, fn, 0), p.f_initial, rtol=1e-14)  # Δu^n = 0
    # and the model's sample in compare reads the same share, whatever its grid
    sample = compare.model_sample(p, eps[2], grid=36)
    sliding = sample.weight[sample.mode == "GS+"].sum() / sample.weight.sum()
    assert abs(sliding - exact[2, 0]) <= step[2, 0, 0] + 1e-14


# --- stress, couple stress, moduli: each level the paper's model with its force ---

@pytest.mark.parametrize("case", [(1, "exponential"), (2, "table"), (3, "exponential")])
def test_levels_are_the_paper_model_with_their_own_initial_force(case):
    # The implementation takes level x_j as x_j times the paper's model at (ε/x_j, κ/x_j)
    # (homogeneity of the law).  The direct route: the paper's model with f_initial →
    # x_j f_initial at (ε, κ) itself, weighted: σ = Σ w_j σ_j, μ, N_active and the
    # moduli L, K, G, H, ∂/∂ν likewise; each level's mode widths; and the contacts of
    # each level by continuum.contact_law at the unscaled displacements.
    k, kind = case
    p = PARAM_SETS[k].replace(force_distribution=kind, force_levels=6,
                              force_table=(0.1, 0.6, 1.0, 1.7, 3.0) if kind == "table" else ())
    x, w = continuum.force_levels(p)
    levels = [PARAM_SETS[k].replace(f_initial=xj * p.f_initial) for xj in x]
    eps, kappa = random_states(p, 200, seed=70 + k)
    nu = np.full(200, p.nu0)
    t = continuum.tangent(p, eps, kappa)
    direct = [continuum.tangent(q, eps, kappa) for q in levels]
    s_level, m_level = state_levels(p, continuum.stress(p, eps, kappa, method="quadrature"))
    size = {"sigma": s_level, "couple": m_level, "dsigma_dnu": s_level, "dcouple_dnu": m_level}
    L_size = continuum.a_factor(p.nu0, p.R) * 2 * p.R * max(p.kn, p.kt)
    for name in ("sigma", "couple", "dsigma_dnu", "dcouple_dnu", "L", "K", "G", "H"):
        ref = sum(wj * getattr(d, name) for wj, d in zip(w, direct))
        scale = size.get(name, L_size * p.R ** {"L": 0, "K": 1, "G": 1, "H": 2}.get(name, 0))
        # the two routes round differently (f_initial x_j + kn Δu against x_j(f_initial +
        # kn Δu/x_j)): 1e-11 of each state's level
        assert agreement(getattr(t, name), ref, scale).max() < 1e-11, name
    for method in ("closed", "quadrature"):
        st = continuum.stress(p, eps, kappa, method=method)
        ref = sum(wj * continuum.stress(q, eps, kappa, method=method).sigma
                  for wj, q in zip(w, levels))
        assert agreement(st.sigma, ref, s_level).max() < 1e-11
    n_ref = sum(wj * continuum.stress(q, eps, kappa).n_active for wj, q in zip(w, levels))
    np.testing.assert_allclose(continuum.stress(p, eps, kappa).n_active, n_ref, rtol=1e-12)
    widths = np.stack([continuum.regions(q, eps, kappa).mode_widths() for q in levels], 1)
    reg = continuum.regions(p, eps, kappa)
    assert reg.bounds.shape == (200, 6, 18)
    mine = np.stack([reg.upper - reg.lower] * 4, -1) * (
        reg.modes[..., None] == np.arange(4)).astype(float)
    np.testing.assert_allclose(mine.sum(-2), widths, rtol=0, atol=1e-10)
    assert (reg.modes == continuum.NC).any() and (reg.modes == continuum.GS_MINUS).any()
    # the contacts of each level, directly
    theta = np.linspace(0.0, 2 * np.pi, 50)
    fn, ft, M, mode = continuum.contact_force_levels(p, theta, eps[:20], kappa[:20])
    for j, q in enumerate(levels):
        f = continuum.contact_forces(q, theta, eps[:20], kappa[:20])
        np.testing.assert_allclose(fn[..., j], f[0], rtol=0, atol=1e-9 * abs(p.f_initial))
        np.testing.assert_allclose(ft[..., j], f[1], rtol=0, atol=1e-9 * abs(p.f_initial))
        np.testing.assert_allclose(M[..., j], f[2], rtol=0, atol=1e-9 * abs(f[2]).max())
        assert np.mean(mode[..., j] == f[3]) > 0.999   # modes differ only on a boundary


def test_mixture_of_one_level_is_the_paper_model_bit_for_bit():
    # uniform: x = w = [1]; ε/1, κ/1 and 1·σ are exact, so the mixture formula
    # reproduces the paper's model to the last bit
    for k in range(len(PARAM_SETS)):
        p = PARAM_SETS[k]
        eps, kappa = random_states(p, 50, seed=80 + k)
        mix, ref = _level_tangent(p, eps, kappa, np.full(50, p.nu0)), continuum.tangent(
            p, eps, kappa)
        for name in ("L", "K", "G", "H", "sigma", "couple", "dsigma_dnu", "dcouple_dnu"):
            assert np.array_equal(getattr(mix, name), getattr(ref, name)), name
        x, w = continuum.force_levels(p)
        e, c, v = level_states(x, eps, kappa, np.full(50, p.nu0))
        assert np.array_equal(e[:, 0], eps) and np.array_equal(c[:, 0], kappa)


def test_distribution_without_mode_changes_is_the_paper_model():
    # f^n, f^t are linear in x within one mode and Σ w x = 1: where no contact of any
    # level leaves microslip (small strain, a narrow table x ∈ [0.9, 1.1]) the mean
    # force, and so σ, μ, equal the paper's to rounding; the tangent too (Σ w = 1).
    p0 = PARAM_SETS[1]
    p = p0.replace(force_distribution="table", force_table=(0.9, 1.1), force_levels=6)
    rng = np.random.default_rng(5)
    eps = rng.normal(size=(30, 2, 2)) * 2e-4
    kappa = rng.normal(size=(30, 2)) * 2e-4 / p.R
    s, ref = continuum.stress(p, eps, kappa), continuum.stress(p0, eps, kappa)
    assert np.all(s.regions.modes == continuum.MS)
    s_level, m_level = state_levels(p0, ref)
    assert agreement(s.sigma, ref.sigma, s_level).max() < 1e-13
    assert agreement(s.couple, ref.couple, m_level).max() < 1e-13
    t, t0 = continuum.tangent(p, eps, kappa), continuum.tangent(p0, eps, kappa)
    np.testing.assert_allclose(t.L, t0.L, rtol=1e-13, atol=1e-13 * np.abs(t0.L).max())
    # the exponential's weakest contacts slide at these strains already
    assert np.any(continuum.stress(p0.replace(**EXP), eps, kappa).regions.modes
                  == continuum.GS_PLUS)


# --- tangent moduli -------------------------------------------------------------

@pytest.mark.parametrize("case", [(1, "exponential", 4), (3, "exponential", 3), (2, "table", 3)])
def test_tangent_equals_finite_differences_with_a_distribution(case):
    # as test_tangent.test_tangent_equals_finite_differences, each level's regions
    # wider than 0.02 rad (fewer such states with more levels: 3–4 here).  Level x_j
    # sees the step h/x_j: its O((h/x_j)⁴) truncation grows as x_j falls, the rounding
    # of the sum (~1/h) does not, so the step follows the weakest level, h = 3e-7 x_1
    # (at h = 1e-7 the truncation of x_1 = 0.09 exceeds 1e-7 of G; below 1e-8 x_1 the
    # rounding exceeds 1e-7 of the floor of K)
    k, kind, levels = case
    p = PARAM_SETS[k].replace(force_distribution=kind, force_levels=levels,
                              force_table=(0.2, 0.8, 2.0) if kind == "table" else ())
    e1, c1 = random_states(p, 80, seed=1200 + k)
    e2, c2 = random_states(p, 80, seed=1300 + k, curvature=False)
    assert_tangent_matches_differences(p, np.concatenate([e1, e2]), np.concatenate([c1, c2]),
                                       0.3, step=3e-7 * continuum.force_levels(p)[0][0])


def test_nu_derivative_with_a_distribution():
    p = _exp_params(2, levels=6)
    assert_nu_derivative_matches_differences(p, *random_states(p, 20, seed=19))


# --- the biaxial test, its tables, the scenario keys ------------------------------

MODEL = dict(R=0.005, nu0=0.2, chi=0.0, chi_star=0.0, phi=0.0, f_initial=-1e4, kn=4e7,
             kt=4e7, mu=0.5, k_gs=250.0, k_ms=250.0, m_angle=math.pi / 2)


def test_scenario_keys():
    p, _ = continuum.model_scenario_from_dict({"model": {**MODEL,
                                                         "force_distribution": "exponential"}})
    assert (p.force_distribution, p.force_levels) == ("exponential", 32)
    p, _ = continuum.model_scenario_from_dict({"model": {
        **MODEL, "force_distribution": "table", "force_table": [0.1, 1.0, 2.0],
        "force_levels": 8}})
    assert p.force_table == (0.1, 1.0, 2.0) and p.force_levels == 8
    with pytest.raises(ValueError, match=r"^x.toml: \[model\] force_distribution = 'expo'; "
                                         r"expected one of \['uniform', 'exponential', 'table'\]$"):
        continuum.model_scenario_from_dict({"model": {**MODEL, "force_distribution": "expo"}},
                                           where="x.toml")
    with pytest.raises(ValueError, match=r"\[model\] force_table = 1.5: expected a list"):
        continuum.model_scenario_from_dict({"model": {**MODEL, "force_distribution": "table",
                                                      "force_table": 1.5}})
    with pytest.raises(ValueError, match=r"\[model\] force_levels = 2.5: expected an integer"):
        continuum.model_scenario_from_dict({"model": {**MODEL, "force_levels": 2.5}})
    sc = compare.workbench.scenario_from_dict({"model": {**MODEL, "force_distribution":
                                                         "exponential"}}, name="t")
    inputs = model_inputs(sc, sc.params).set_index("parameter")
    assert inputs.loc["force_levels", "value"] == 32 and "force_table" not in inputs.index


@pytest.fixture(scope="module")
def biaxial_pair():
    p, opts = continuum.load_model_scenario("like-for-like")
    p = p.replace(nu0=0.1219, f_initial=-6838.0)
    opts = dict(opts, eps22_limit=-0.006)
    return (continuum.biaxial_from_scenario(p, opts),
            continuum.biaxial_from_scenario(p.replace(**EXP, force_levels=8), opts))


def test_biaxial_weak_contacts_slide_first(biaxial_pair, tmp_path):
    uniform, expo = biaxial_pair
    hu, he = uniform.history, expo.history
    gs_u = hu["width_GSp_deg"] + hu["width_GSm_deg"]
    gs_e = he["width_GSp_deg"] + he["width_GSm_deg"]
    # every contact of a direction reaches the cap together: none slides by 0.6 %;
    # with the distribution the weakest level (x1 = 0.026, 5 % of the contacts) from
    # the third increment (−ε22 = 0.075 %), and the sliding sectors widen
    assert gs_u.max() == 0 and gs_e.iloc[2] == 0 and gs_e.iloc[3] > 0
    assert np.all(np.diff(gs_e.iloc[3:]) > 0)
    # the mean initial force is f_initial: the isotropic start is the paper's
    np.testing.assert_allclose(he[["sigma11", "sigma22"]].iloc[0], hu[["sigma11", "sigma22"]]
                               .iloc[0], rtol=1e-14)
    # the stage tables: regions per level (weights summing to 1), forces the means
    reg = expo.stages["regions"]
    assert {"level", "x", "weight"} <= set(reg.columns)
    np.testing.assert_allclose(reg.drop_duplicates(["stage", "level"]).groupby("stage")
                               ["weight"].sum(), 1.0, rtol=1e-14)
    expo.save(tmp_path / "r")
    back = continuum.BiaxialResult.load(tmp_path / "r")
    assert back.params == expo.params
    import matplotlib
    matplotlib.use("Agg")
    from continuum._figures import fig6_contact_modes
    ax = fig6_contact_modes(expo)
    assert len(ax.patches) == len(reg)    # one bar per level's region


def test_rolling_modulus_of_a_distribution_is_the_levels_sum():
    # T of (2.14) depends on the regions only (no f_initial): level x_j contributes
    # T(regions of x_j f_initial at ε), weighted, to the band's rolling modulus
    from compare import model_rolling_modulus
    p = _exp_params(1, levels=6)
    x, w = continuum.force_levels(p)
    eps = np.array([[0.004, 0.001], [0.0005, -0.012]])
    normal = np.array([-math.sin(0.9), math.cos(0.9)])
    got = model_rolling_modulus(p, eps, p.nu0, normal)
    ref = sum(wj * model_rolling_modulus(PARAM_SETS[1].replace(f_initial=xj * p.f_initial), eps,
                                         p.nu0, normal) for xj, wj in zip(x, w))
    assert math.isclose(got, ref, rel_tol=1e-12)
    assert not math.isclose(got, model_rolling_modulus(PARAM_SETS[1], eps, p.nu0, normal),
                            rel_tol=1e-3)
