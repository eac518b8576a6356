"""The biaxial test (continuum/_biaxial.py and its stage modules) with the paper's scenario.

Tolerances on the paper's statements are justified in docs/paper-reproduction.md.
"""

import json
import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import continuum
from continuum import _band
from continuum._biaxial import BiaxialResult, BiaxialSettings, biaxial
from continuum._biaxial_result import _RENAMED_IN_V3
from continuum._void_ratio import void_ratio, void_ratio_gradient

ROOT = Path(__file__).resolve().parents[1]
SIGMA_ISO = -8.6496e5


def paper_scenario():
    return continuum.load_model_scenario(ROOT / "scenarios" / "paper.toml")


@pytest.fixture(scope="module")
def paper_run():
    params, opts = paper_scenario()
    return params, biaxial(params, **opts)


def test_scenario_holds_the_papers_stated_parameters():
    p, _ = paper_scenario()
    np.testing.assert_allclose([p.chi, p.chi_star, p.phi, p.nu0, p.R, p.kn, p.kt],
                               [0, 0, 0, 0.2, 0.005, 4e7, 4e7], rtol=0, atol=0)
    np.testing.assert_allclose(p.f_initial, -p.R * p.kn / 20, rtol=1e-15)
    np.testing.assert_allclose(p.m_angle, math.pi / 2, rtol=1e-15)


def test_isotropic_start(paper_run):
    _, r = paper_run
    h0 = r.history.iloc[0]
    np.testing.assert_allclose([h0.sigma11, h0.sigma22], [SIGMA_ISO, SIGMA_ISO], rtol=1e-5)
    assert h0.width_MS_deg == pytest.approx(360.0, abs=1e-9)


def test_mixed_control_holds_sigma11(paper_run):
    _, r = paper_run
    h = r.history
    s0 = r.bifurcation["sigma11_0"]
    np.testing.assert_allclose(h["sigma11"], s0, rtol=1e-9, atol=0)
    assert (h["eps22"].diff().dropna() < 0).all()
    assert len(h) > 500


def test_void_ratio_follows_the_exact_appendix_formula(paper_run):
    p, r = paper_run
    h = r.history
    exact = 1 - (1 - p.nu0) / ((1 + h.eps11) * (1 + h.eps22))
    np.testing.assert_allclose(h.nu, exact, rtol=1e-14)


def test_void_ratio_forms_agree_to_first_order():
    H = np.diag([2e-5, -5e-5])
    a, b = void_ratio(0.2, H, "exact"), void_ratio(0.2, H, "approx")
    # difference is second order: (1−ν0)[(tr H)² − det H] ≈ 1e-9
    np.testing.assert_allclose(a, b, rtol=0, atol=5e-9)
    c = void_ratio(0.2, H, "log")
    np.testing.assert_allclose(c, b, rtol=0, atol=5e-9)
    with pytest.raises(ValueError, match="nu_form"):
        void_ratio(0.2, H, "linear")


@pytest.mark.parametrize("form", ["exact", "approx", "log"])
def test_void_ratio_gradient_matches_finite_differences(form):
    H = np.array([[0.05, 0.0], [0.0, -0.12]])    # diagonal: the symmetrised gradient is exact
    g = void_ratio_gradient(0.2, H, form)
    h = 1e-7
    fd = np.zeros((2, 2))
    for q in range(2):
        for r_ in range(2):
            dH = np.zeros((2, 2))
            dH[q, r_] = h
            fd[q, r_] = (void_ratio(0.2, H + dH, form) - void_ratio(0.2, H - dH, form)) / (2 * h)
    np.testing.assert_allclose(g, fd, rtol=1e-7, atol=1e-12)


def test_paper_void_ratio_decrease_at_bifurcation(paper_run):
    """Paper: 'decrease in void ratio of 0.05' before bifurcation (one significant figure)."""
    _, r = paper_run
    b = r.bifurcation
    assert b["found"]
    np.testing.assert_allclose(b["delta_nu"], -0.05, rtol=0, atol=0.005)
    # at the paper's band angle the band forms later; the void ratio is then again ≈ −0.05
    np.testing.assert_allclose(b["onset_delta_nu"], -0.05, rtol=0, atol=0.005)
    assert b["onset_eps22"] < b["eps22"]


def test_paper_bifurcation_angle(paper_run):
    """Critical angle of the first bifurcation (the paper does not state it; its Fig. 5
    uses θb = 65°). Regression value 56.0° (or the conjugate 124.0°), ±0.3° (grid 0.1°
    plus bisection tolerance)."""
    _, r = paper_run
    th = r.bifurcation["theta_deg"]
    np.testing.assert_allclose(min(th, 180 - th), 56.0, rtol=0, atol=0.3)
    assert r.bifurcation["band_angle_deg"] == 65.0


def test_paper_band_thickness_at_65(paper_run):
    """Paper: the thickness at 65° approaches 4–5 particle diameters. With the scenario's
    rolling stiffness the model's thickness is in [4, 5] d at band shear 0.05; it narrows
    monotonically from the cap and the band mode is lost near shear 0.10 (see
    docs/paper-reproduction.md: the paper's shear 0.8 is not reached)."""
    _, r = paper_run
    b = r.band
    D = b.set_index(b["shear"].round(6))["thickness_d"]
    assert 4.0 <= D.loc[0.05] <= 5.0
    inner = b[(b.shear > 0) & (b.thickness_d < r.settings["max_thickness_d"])]
    assert (inner["thickness_d"].diff().dropna() <= 1e-9).all()
    assert r.bifurcation["band_stop_reason"].startswith("mode lost")
    np.testing.assert_allclose(r.bifurcation["band_shear_final"], 0.100, rtol=0, atol=0.006)


def test_dilation_in_the_band(paper_run):
    _, r = paper_run
    b = r.band
    assert b["nu_centre"].iloc[-1] > b["nu_centre"].iloc[0] + 0.02
    assert (b["nu_band_mean"].diff().dropna() > 0).all()
    assert (b["opening"].iloc[1:] > 0).all()          # the blocks separate


def test_stage2_contact_modes(paper_run):
    """Paper: contacts lost perpendicular to the compression, microslip shrinks to a
    narrow angle around the compression axis (x2) by the bifurcation point."""
    _, r = paper_run
    st = r.stages["states"].set_index("stage")
    assert st.loc[2, "width_NC_deg"] > 90
    assert st.loc[2, "width_MS_deg"] < 20
    f = r.stages["forces"]
    s2 = f[f.stage == 2]
    mode_at = lambda deg: s2.iloc[int(np.argmin(np.abs(s2.theta_deg - deg)))]["mode"]
    assert mode_at(0.0) == "NC" and mode_at(180.0) == "NC"
    assert mode_at(90.0) == "MS" and mode_at(270.0) == "MS"
    # normal force maximal along the compression axis
    th_max = s2.theta_deg.iloc[int(np.argmin(s2.fn))]
    assert min(abs(th_max - 90), abs(th_max - 270)) < 1.0


def test_curvature_blocks_vanish_at_homogeneous_states(paper_run):
    """OPEN 3: with κ = 0 and π-periodic regions, K = ∂σ/∂κ and G = ∂μ/∂ε are zero, so
    the paper's A_131 = A_231 = 0 (and A_3η1 = 0) hold at the band centre."""
    p, r = paper_run
    b = r.bifurcation
    t = continuum.tangent(p, np.diag([b["eps11"], b["eps22"]]), np.zeros(2), nu=b["nu"])
    scale = np.abs(t.L).max() * p.R
    np.testing.assert_allclose(t.K, 0.0, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(t.G, 0.0, rtol=0, atol=1e-12 * scale)


def test_save_load_roundtrip(paper_run, tmp_path):
    _, r = paper_run
    r.save(tmp_path / "run")
    back = BiaxialResult.load(tmp_path / "run")
    for name in ("history", "band", "profiles"):
        pd.testing.assert_frame_equal(getattr(r, name), getattr(back, name), check_dtype=False,
                                      rtol=1e-12)
    for k in ("states", "regions", "forces"):
        pd.testing.assert_frame_equal(r.stages[k].reset_index(drop=True), back.stages[k],
                                      check_dtype=False, rtol=1e-12)
    assert back.bifurcation["theta_deg"] == pytest.approx(r.bifurcation["theta_deg"], rel=1e-15)
    assert (tmp_path / "run" / "result.json").exists()
    assert isinstance(back.params, continuum.ModelParams) and back.params == r.params


def test_the_parameters_of_an_older_result_file_are_read_as_model_params(paper_run, tmp_path):
    """result.json stores the ModelParams fields as a dict; a file written
    before the optional fields (the closures' alpha_n, alpha_t, the
    coordination law) existed loads with their defaults, and an unknown
    field is a corrupted file."""
    import json

    p, r = paper_run
    d = r.save(tmp_path / "run")
    meta = json.loads((d / "result.json").read_text())
    assert meta["params"] == json.loads(json.dumps(dataclasses.asdict(p)))  # tuples as lists
    for old in ("alpha_n", "alpha_t", "coordination", "z_c", "z0", "phi_c", "beta"):
        del meta["params"][old]
    (d / "result.json").write_text(json.dumps(meta))
    assert BiaxialResult.load(d).params == p
    meta["params"]["radius"] = 0.005
    (d / "result.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=r"corrupted result file: .*'radius'"):
        BiaxialResult.load(d)


def test_load_checks_the_format_tag(paper_run, tmp_path):
    """load refuses a result.json whose format tag is not the one save writes."""
    import json

    _, r = paper_run
    d = r.save(tmp_path / "run")
    meta = json.loads((d / "result.json").read_text())
    assert meta["format"] == "micropolar-dem biaxial v3"
    for bad in ("micropolar-dem biaxial v1", None):
        meta["format"] = bad
        (d / "result.json").write_text(json.dumps(meta))
        with pytest.raises(ValueError, match=r"result\.json: format = .*; expected "
                                             r"'micropolar-dem biaxial v3'"):
            BiaxialResult.load(d)
    del meta["format"]
    (d / "result.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="format = None"):
        BiaxialResult.load(d)


def test_a_v2_result_is_read_under_the_v3_names(paper_run, tmp_path):
    """A result saved before the rename (format v2: profiles ``rotation``,
    ``curvature``, band ``rotation_centre``) loads with the same values
    under ``theta_p``, ``kappa``, ``theta_p_centre``."""
    import json

    _, r = paper_run
    d = r.save(tmp_path / "run")
    meta = json.loads((d / "result.json").read_text())
    meta["format"] = "micropolar-dem biaxial v2"
    (d / "result.json").write_text(json.dumps(meta))
    for name, old in (("profiles", {"theta_p": "rotation", "kappa": "curvature"}),
                      ("band", {"theta_p_centre": "rotation_centre"})):
        getattr(r, name).rename(columns=old).to_csv(d / f"{name}.csv", index=False)
    back = BiaxialResult.load(d)
    for name in ("profiles", "band"):
        assert list(getattr(back, name).columns) == list(getattr(r, name).columns)
        pd.testing.assert_frame_equal(getattr(back, name), getattr(r, name), check_dtype=False,
                                      rtol=1e-12)


def test_paper_figures_are_written(paper_run, tmp_path):
    from continuum._figures import paper_figures

    _, r = paper_run
    paths = paper_figures(r, tmp_path)
    assert [p.name for p in paths] == [f"paper_fig{k}.png" for k in range(5, 10)]
    for p in paths:
        assert p.stat().st_size > 10_000


def test_paper_figure_labels_and_ticks(paper_run):
    """Fig. 7's radial tick labels are clear of each other (they touched at
    100000 and 120000 N); Fig. 9 names its rotation θ_p, the particle
    rotation, never ω (compare's continuum rotation)."""
    from continuum._figures import fig7_normal_force, fig9_rotation

    _, r = paper_run
    ax = fig7_normal_force(r)
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in ax.get_yticklabels()
             if t.get_visible() and t.get_text()]
    assert 2 <= len(boxes) <= 5
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b), (a, b)
    assert "(kN)" in ax.get_title()
    ax9 = fig9_rotation(r)
    assert ax9.get_ylabel() == "particle rotation θ_p (rad)"
    assert "ω" not in ax9.get_ylabel() + ax9.get_title()
    import matplotlib.pyplot as plt
    plt.close(fig)
    plt.close(ax9.figure)


def test_mirror_symmetric_bands():
    """Bands at θ and 180° − θ are mirror images: V1*, V2* and ω flip, thickness equal."""
    p, _ = paper_scenario()
    kw = dict(max_band_shear=0.02, d_eps22=-1e-3, bisection_steps=12)
    a = biaxial(p, band_angle_deg=60.0, **kw).band
    b = biaxial(p, band_angle_deg=120.0, **kw).band
    np.testing.assert_allclose(a.thickness_d, b.thickness_d, rtol=1e-9)
    np.testing.assert_allclose(a.V1_star, b.V1_star, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(a.V2_star, -b.V2_star, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(a.theta_p_centre, -b.theta_p_centre, rtol=1e-9, atol=1e-15)
    # compression: the upper block moves down
    assert (a.V2_star.iloc[1:] < 0).all()


def test_settings_validation():
    with pytest.raises(ValueError, match="d_eps22"):
        BiaxialSettings(d_eps22=1e-3)
    with pytest.raises(ValueError, match="reading"):
        BiaxialSettings(reading="third")
    with pytest.raises(ValueError, match="band_angle_deg"):
        BiaxialSettings(band_angle_deg=190.0)


@pytest.mark.slow
def test_band_stage_converges_with_the_shear_increment():
    p, _ = paper_scenario()
    r1 = biaxial(p, band_angle_deg=65.0, max_band_shear=0.06, d_gamma=2e-3)
    r2 = biaxial(p, band_angle_deg=65.0, max_band_shear=0.06, d_gamma=1e-3)
    d1 = r1.band.set_index(r1.band.shear.round(6)).thickness_d.loc[0.05]
    d2 = r2.band.set_index(r2.band.shear.round(6)).thickness_d.loc[0.05]
    np.testing.assert_allclose(d1, d2, rtol=0.02)


class _ConstantMaterial:
    """Toy material: the same isotropic Cosserat tangent at every state."""

    def __init__(self, lam, G, Gc, B):
        self.blocks = _band.isotropic_cosserat_tangent(lam, G, Gc, B)

    def evaluate(self, eps, kappa, nu):
        from types import SimpleNamespace

        lead = np.asarray(eps).shape[:-2]
        L, K, G, H = (np.broadcast_to(b, lead + b.shape) for b in self.blocks)
        z = np.zeros(lead)
        return SimpleNamespace(L=L, K=K, G=G, H=H, sigma=np.zeros(lead + (2, 2)),
                               couple=np.zeros(lead + (2,)), dsigma_dnu=np.zeros(lead + (2, 2)),
                               dcouple_dnu=np.zeros(lead + (2,)), nu=z)


def test_shooting_reduces_to_pi_over_k_for_constant_coefficients():
    """The exact variant of docs/band-method.md (y-dependent coefficients, shooting to the first zero of
    ω̇) equals D = π/k when the coefficients do not vary with y."""
    from continuum._band_stage import _shooting_thickness

    lam_, G, Gc, Bm = 3.0e7, -2.0e6, 6.0e6, 1.5e3
    mat = _ConstantMaterial(lam_, G, Gc, Bm)
    k = np.sqrt(-4 * G * Gc / ((G + Gc) * Bm))
    p, _ = paper_scenario()
    s = BiaxialSettings()
    y = np.linspace(-0.2, 0.2, 4001)
    n = y.size
    D = _shooting_thickness(mat, p, s, 0.9, y, n // 2, np.zeros((n, 2, 2)), np.zeros((n, 2)),
                            np.full(n, 0.2), np.zeros((n, 2, 2)))
    np.testing.assert_allclose(D, np.pi / k, rtol=1e-5)


@pytest.mark.slow
def test_shooting_check_on_the_paper_band():
    """y-dependent coefficients widen the band against the centre formula: by < 10 %
    while D ≥ 2 d, by up to ~17 % just before the band mode is lost."""
    p, _ = paper_scenario()
    r = biaxial(p, band_angle_deg=65.0, shooting_check=True, d_eps22=-5e-4)
    b = r.band.dropna(subset=["thickness_shooting_d", "thickness_d"])
    b = b[b.thickness_d < r.settings["max_thickness_d"]]
    ratio = b.thickness_shooting_d / b.thickness_d
    assert len(b) > 20
    assert (ratio >= 1.0 - 1e-9).all()
    assert (ratio[b.thickness_d >= 2.0] < 1.10).all()
    assert ratio.max() < 1.25


def test_save_load_roundtrip_without_a_band(tmp_path):
    """A run that stops before any bifurcation (here at the axial-strain
    limit) has empty band and profile tables; they survive save and load."""
    r = continuum.biaxial(continuum.paper_params(nu0=0.12, mu=0.5), eps22_limit=-0.002)
    assert not r.bifurcation["found"] and r.band.empty and r.profiles.empty
    back = BiaxialResult.load(r.save(tmp_path / "run"))
    assert back.band.empty and back.profiles.empty
    pd.testing.assert_frame_equal(r.history, back.history, check_dtype=False, rtol=1e-12)
    assert back.bifurcation == r.bifurcation


# --- the batched driver against the increment-by-increment one -------------------------

REFERENCE = ROOT / "tests" / "validation" / "biaxial_ee8565f"
#: Agreement with the reference, relative to each column's largest |value|.  The
#: homogeneous chain is fixed only to the rounding of σ11 (ε11 to ~1e-17); today's
#: blocked solution differs from the sequential one by at most 7e-14 of any column's
#: scale in these three runs (the mode widths of paper_alpha), most columns by < 1e-14.
RTOL_SCALE = 1e-12


def _reference_models():
    """The models of tests/validation/biaxial_ee8565f/README.md: (params, biaxial options)."""
    p, opts = paper_scenario()
    q, opts_q = continuum.load_model_scenario(ROOT / "scenarios" / "like-for-like-corrected.toml")
    return {"paper_alpha": (p.replace(alpha_n=0.93, alpha_t=0.82), opts),
            "corrected": (q.replace(alpha_n=0.93, alpha_t=0.82), opts_q)}


def _run(params, opts):
    return biaxial(params, **opts)


def _assert_columns_agree(new: pd.DataFrame, ref: pd.DataFrame, name: str, skip=()) -> None:
    assert list(new.columns) == list(ref.columns), name
    assert len(new) == len(ref), name
    for col in ref.columns:
        if col in skip:
            continue
        a, b = new[col].to_numpy(), ref[col].to_numpy()
        if not np.issubdtype(b.dtype, np.number):
            np.testing.assert_array_equal(a, b, err_msg=f"{name}.{col}")
            continue
        a, b = a.astype(float), b.astype(float)
        np.testing.assert_array_equal(np.isfinite(a), np.isfinite(b), err_msg=f"{name}.{col}")
        fin = np.isfinite(b)
        np.testing.assert_array_equal(a[~fin], b[~fin], err_msg=f"{name}.{col}")
        scale = np.abs(b[fin]).max() if fin.any() else 0.0
        np.testing.assert_allclose(a[fin], b[fin], rtol=0, atol=RTOL_SCALE * scale,
                                   err_msg=f"{name}.{col}")


def _indicator_at(params, history, theta_deg, nu_form):
    """disc/a2² of (3.5) (with the ν feedback) at the states of ``history`` (ε11, ε22, ν)
    and the band angles ``theta_deg``."""
    from continuum._homogeneous import effective_blocks

    n = len(history)
    H = np.zeros((n, 2, 2))
    H[:, 0, 0], H[:, 1, 1] = history.eps11, history.eps22
    t = continuum.tangent(params, H, np.zeros((n, 2)), history.nu.to_numpy())
    L, K, G, Hh = effective_blocks(t, void_ratio_gradient(params.nu0, H, nu_form), True)
    ch = _band.characteristic(_band.a_coefficients(L, K, G, Hh, t.sigma,
                                                   np.radians(theta_deg)))
    return ch.disc / ch.a2**2


def _number_free(text: str):
    """A message split into its text and its numbers."""
    import re

    pattern = r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?"
    return re.sub(pattern, "#", text), [float(x) for x in re.findall(pattern, text)]


def assert_matches_reference(r, params, name: str) -> None:
    """Every table of ``r`` agrees with tests/validation/biaxial_ee8565f/``name`` to
    RTOL_SCALE of each column's largest magnitude.

    Except the history's ``theta_min_deg``, the band angle of the least indicator:
    these models are mirror-symmetric (m along x2, χ = χ* = 0, ε diagonal), so θ and
    180° − θ give the same indicator and which one the grid search returns is decided
    by rounding (the reference returns θ > 90° at 152 of its 1089 increments); and
    where the least is flat the refined angle moves by up to 1e-9 of 180° for an ε11
    one ulp away.  So it is required to be a least of the same indicator: the
    reference state's indicator at the new angle equals the reference's least to
    RTOL_SCALE of the indicator's scale.  The bifurcation's indicator (≈ 0 at the
    refined crossing by construction) is measured against the same scale, its
    other numbers against themselves; the stop message's text must be the same and
    its numbers agree to RTOL_SCALE.
    """
    d = REFERENCE / name
    ref_h = pd.read_csv(d / "history.csv.gz")
    _assert_columns_agree(r.history, ref_h, "history", skip=("theta_min_deg",))
    th = r.history["theta_min_deg"].to_numpy()
    fin = np.isfinite(ref_h["theta_min_deg"].to_numpy())
    np.testing.assert_array_equal(np.isfinite(th), fin)
    scale = np.abs(ref_h["indicator"][fin]).max()
    at_new = _indicator_at(params, ref_h[fin], th[fin], r.settings["nu_form"])
    np.testing.assert_allclose(at_new, ref_h["indicator"][fin], rtol=0, atol=RTOL_SCALE * scale)
    if (d / "band.csv.gz").exists():
        # the reference predates the one name per rotation (result format v3)
        ref_band = pd.read_csv(d / "band.csv.gz").rename(columns=_RENAMED_IN_V3["band"])
        _assert_columns_agree(r.band, ref_band, "band")
    else:
        assert r.band.empty
    _assert_columns_agree(r.stages["states"], pd.read_csv(d / "stage_states.csv"), "stages")
    ref_b = json.loads((d / "bifurcation.json").read_text())
    assert sorted(r.bifurcation) == sorted(ref_b)
    for key, want in ref_b.items():
        got = r.bifurcation[key]
        if isinstance(want, str):
            (text, nums), (want_text, want_nums) = _number_free(got), _number_free(want)
            assert text == want_text, key
            np.testing.assert_allclose(nums, want_nums, rtol=RTOL_SCALE, atol=0, err_msg=key)
        elif isinstance(want, float):
            tol = RTOL_SCALE * (scale if key == "indicator" else abs(want))
            np.testing.assert_allclose(got, want, rtol=0, atol=tol, err_msg=key)
        else:
            assert got == want, key


def test_paper_run_matches_the_sequential_reference(paper_run):
    params, r = paper_run
    assert_matches_reference(r, params, "paper")


@pytest.mark.parametrize("name", ["paper_alpha", "corrected"])
def test_closures_match_the_sequential_reference(name):
    """The affinity closure through the bifurcation and the band; the jamming law
    with it to the end of its range (the stop message names the same ν)."""
    params, opts = _reference_models()[name]
    assert_matches_reference(_run(params, opts), params, name)


def test_blocked_homogeneous_stage_is_the_sequential_chain():
    """The homogeneous stage in blocks (continuum._homogeneous._solve_block) gives
    the ε11 of the increment-by-increment chain, written out here: every Newton
    from 3e₋₁ − 3e₋₂ + e₋₃ of the ε11 before it (2e₋₁ − e₋₂, e₋₁ at the first
    two), one Homogeneous.solve at a time.  The chain is fixed only to the
    rounding of σ11 (Newton tolerance 1e-11 of σ11, a one-ulp change of a
    start moves the ε11 it reaches by ~1e-17): agreement to 1e-14 of the
    largest ε11, the same Newton steps and the same end (the jamming law's
    range left at the same increment, with the same message)."""
    from continuum._homogeneous import Homogeneous, homogeneous_path

    params, opts = _reference_models()["corrected"]
    s = BiaxialSettings(**{k: v for k, v in opts.items() if k != "band_angle_deg"})
    theta = np.radians(np.arange(0.25, 180.0, 0.5))
    hom = Homogeneous(continuum.CoreMaterial(params), params.nu0, s)
    path = homogeneous_path(hom.mat, hom, s, theta, None)
    seq = Homogeneous(continuum.CoreMaterial(params), params.nu0, s)
    e11, i = [0.0], 1
    while True:
        guess = (3 * e11[-1] - 3 * e11[-2] + e11[-3] if i >= 3
                 else 2 * e11[-1] - e11[-2] if i == 2 else e11[-1])
        try:
            e11.append(float(seq.solve(np.full(1, i * s.d_eps22), np.full(1, guess))[0][0]))
        except ValueError as exc:
            stop = f"void ratio out of range at eps22 = {i * s.d_eps22:.4g}: {exc}"
            break
        i += 1
    assert path.stop_reason == stop
    assert path.bifurcation_bracket is None
    h = path.history
    np.testing.assert_array_equal(h.eps22, np.arange(len(e11)) * s.d_eps22)
    np.testing.assert_allclose(h.eps11, e11, rtol=0, atol=1e-14 * max(np.abs(e11)))
    assert hom.newton_iterations == seq.newton_iterations
    assert hom.mat.n_tangent < seq.mat.n_tangent / 4


def _paper_blocks(paper_run, every: int):
    """(n, the effective tangent blocks and σ) of every ``every``-th homogeneous
    state of the paper run (from the second), as the band scan takes them."""
    from continuum._homogeneous import effective_blocks

    p, r = paper_run
    h = r.history.iloc[1::every]
    n = len(h)
    H = np.zeros((n, 2, 2))
    H[:, 0, 0], H[:, 1, 1] = h.eps11, h.eps22
    t = continuum.tangent(p, H, np.zeros((n, 2)), h.nu.to_numpy())
    return n, effective_blocks(t, void_ratio_gradient(p.nu0, H), True) + (t.sigma,)


def test_screen_is_exact_for_the_numerators_of_the_characteristic(paper_run):
    """W of continuum._homogeneous.synthesis carries the values at the 13 sample
    angles of a trigonometric polynomial of degree 6 to any angle; the numerators
    a_k det P of the characteristic are such polynomials in θb, so the screened
    indicator is disc/a2² on the grid to rounding: checked at every 10th state of
    the paper run against a_coefficients on the grid, where the scan uses it,
    within 1e-6 of the least (in units of the terms (a1² + 4|a2 a0|)/a2²), to
    1e-10 of the terms (the rounding there is < 1e-12).  (Away from the least it
    is of no use; there the direct evaluation, which divides by det P, loses
    up to 5e-8 of the terms where P is nearly singular.)"""
    from continuum._homogeneous import _DEGREE, _SAMPLES, _screen, synthesis

    rng = np.random.default_rng(4)
    theta = np.radians(np.arange(0.05, 180.0, 0.1))
    c = rng.normal(size=(3, 2 * _DEGREE + 1))
    k = np.arange(1, _DEGREE + 1)

    def f(t):
        kt = t[:, None] * k
        return c[:, :1] + (np.cos(kt) @ c[:, 1:_DEGREE + 1].T + np.sin(kt) @ c[:, _DEGREE + 1:].T).T

    np.testing.assert_allclose(f(_SAMPLES) @ synthesis(theta).T, f(theta), rtol=0,
                               atol=1e-13 * np.abs(c).sum())
    n, blocks = _paper_blocks(paper_run, 10)
    screened, terms = _screen(*blocks, synthesis(theta))
    ch = _band.characteristic(_band.a_coefficients(*(b[:, None] for b in blocks), theta))
    direct = ch.disc / ch.a2**2
    least = direct.min(-1, keepdims=True)
    near = direct <= least + 1e-6 * terms[np.arange(n), direct.argmin(-1)][:, None]
    assert near.sum() >= n
    assert (np.abs(screened - direct)[near] / terms[near]).max() < 1e-10


def test_scan_is_the_direct_grid_search(paper_run):
    """_scan (the grid screened, the least re-evaluated directly) returns what the
    search on the directly evaluated grid does: the least of disc/a2² over the
    1800 angles (the first of equal ones), the parabola through it and its
    neighbours, kept if it is lower — written out here — at every 20th state of
    the paper run."""
    from continuum._homogeneous import _scan, synthesis

    n, blocks = _paper_blocks(paper_run, 20)
    theta = np.radians(np.arange(0.05, 180.0, 0.1))
    ind_min, th_min = _scan(*blocks, theta, synthesis(theta))

    def indicator(bl, th):
        ch = _band.characteristic(_band.a_coefficients(*bl, th))
        with np.errstate(divide="ignore", invalid="ignore"):
            v = ch.disc / ch.a2**2
        return np.where(np.isfinite(v), v, np.inf)

    step = theta[1] - theta[0]
    for k in range(n):
        bl = tuple(b[k] for b in blocks)
        grid = indicator(bl, theta)
        j = int(np.argmin(grid))
        fm, f0, fp = grid[j - 1], grid[j], grid[(j + 1) % theta.size]
        den = fp - 2 * f0 + fm
        th = theta[j] + (float(np.clip(-0.5 * step * (fp - fm) / den, -step, step))
                         if den > 0 else 0.0)
        f1 = float(indicator(bl, th))
        want_ind, want_th = (f1, th) if f1 <= f0 else (f0, theta[j])
        scale = np.abs(grid[np.isfinite(grid)]).max()
        assert ind_min[k] == pytest.approx(want_ind, rel=1e-14, abs=1e-14 * scale)
        assert th_min[k] == pytest.approx(want_th, rel=0, abs=1e-13)
