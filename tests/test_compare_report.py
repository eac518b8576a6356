"""The HTML report (compare.report.write_report) on a real small comparison:
a DEM run of N = 300 to 0.4 % axial strain (about 5 s; it does not localise,
so stages 2 and 3 are unreached, and q/p peaks at its last snapshot, so there is
no band to profile) against the paper's model (about 4 s), and on a synthetic
comparison of the same runs in which all three stages exist (and a planted band
from snapshot 2 is profiled over stages 2 → 3)."""

from __future__ import annotations

import base64
import dataclasses
import html
import json
import math
import re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import compare
import continuum
import dem
from compare.pairing._comparison import _cosserat
from compare.report import REPORT_FIGURES, format_scores, write_report

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "paper.toml"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PLANTED = "<script>alert('x')</script> & \"quoted\""
_VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
         "track", "wbr"}


class _StrictParser(HTMLParser):
    """html.parser with the checks it does not make itself: every element
    closed in order, and the references (src, href) collected, plus the rows
    of the table with id "scores"."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.errors: list[str] = []
        self.refs: list[tuple[str, str, str]] = []
        self.tags: set[str] = set()
        self.score_rows: list[list[str]] = []
        self.score_classes: list[str] = []
        self._in_scores = False
        self._cell: list[str] | None = None
        self._row: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        self.tags.add(tag)
        a = dict(attrs)
        for name in ("src", "href", "action", "data", "poster"):
            if name in a:
                self.refs.append((tag, name, a[name] or ""))
        if tag not in _VOID:
            self.stack.append(tag)
        if tag == "table" and a.get("id") == "scores":
            self._in_scores = True
        elif self._in_scores and tag == "tr":
            self._row = []
            self.score_classes.append(a.get("class", ""))
        elif self._in_scores and tag == "td":
            self._cell = []

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in _VOID:
            self.stack.pop()

    def handle_endtag(self, tag):
        if tag in _VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1:] or 'nothing'}")
        else:
            self.stack.pop()
        if self._in_scores:
            if tag == "td" and self._cell is not None:
                self._row.append("".join(self._cell))
                self._cell = None
            elif tag == "tr" and self._row is not None:
                if self._row:  # the header row has <th> cells only
                    self.score_rows.append(self._row)
                else:
                    self.score_classes.pop()
                self._row = None
            elif tag == "table":
                self._in_scores = False

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def _parse(page: str) -> _StrictParser:
    p = _StrictParser()
    p.feed(page)
    p.close()
    return p


def _model():
    return continuum.biaxial_from_scenario(*continuum.load_model_scenario(SCENARIO))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    # the run directory's name is shown in the page: plant HTML in it
    out = tmp_path_factory.mktemp("report") / "run<&>dir"
    cfg = dem.BiaxialConfig(n_particles=300, axial_strain_max=0.004, output_every=0.001,
                            hold_steps=400)
    run = dem.run_biaxial(cfg, out, progress=False)
    return run, _model()


@pytest.fixture(scope="module")
def real(runs, tmp_path_factory):
    """The report of the real comparison (no localisation: stages 2, 3 unreached)."""
    import matplotlib
    import matplotlib.pyplot as plt

    run, model = runs
    c = compare.compare_runs(run, model)
    backend, figs = matplotlib.get_backend(), plt.get_fignums()
    path = write_report(tmp_path_factory.mktemp("out") / "sub" / "report.html", c, run, model,
                        dpi=40)
    state = (matplotlib.get_backend(), plt.get_fignums())
    return {"comparison": c, "path": path, "page": path.read_text(encoding="utf-8"),
            "state_before": (backend, figs), "state_after": state}


def _synthetic(run, model):
    """A Comparison of the small run in which stages 1, 2, 3 are snapshots 0,
    2, 4 (the DEM measures computed as compare_runs does), with windows of
    0.1 % so the band-thickness figure has points and an onset."""
    ba = compare.analyse_band(run, window=0.001)
    onset = next(w for w in ba.windows if w.k0 == 2)
    pairs = {1: 0, 2: 2, 3: 4}
    h = run.history
    rows, samples = [], {}
    for stage, k in pairs.items():
        s = run.snapshot(k)
        region = (compare.band_particles(s, ba.band, run.snapshot(ba.band.k0))
                  if stage == 3 else None)
        samples[stage, "dem"] = compare.dem_sample(s, region)
        row = compare.stage_row(samples[stage, "dem"], stage)
        rows.append({**row, "snapshot": k, "axial_strain": float(-h["eps22"][k])})
    d = pd.DataFrame(rows)
    for k in (1, 2, 3):
        samples[k, "model"] = compare.model_stage_sample(model, k)
    m = pd.DataFrame([compare.stage_row(samples[k, "model"], k) for k in (1, 2, 3)])
    band = dataclasses.replace(ba, onset=onset)
    pairing = compare.Pairing(snapshots=pairs, model_band_shear=compare.model_band_shear(model.band),
                              band_shear=((2, 0.0), (3, 0.03), (4, 0.06)), unreached=(),
                              peak_snapshot=3)
    path = compare.path_table(run, model)
    # the run's band scan has no strain (peak at the end): plant one from snapshot 2
    planted = dataclasses.replace(ba, band=dataclasses.replace(ba.band, k0=2))
    profiles, cosserat = _cosserat(run, model, planted, pairs)
    d_mean = 2.0 * float(run.config.radius)
    return compare.Comparison(stages=pd.concat([d, m], ignore_index=True),
                              scores=compare.score_stages(d, m), path=path,
                              path_scores=compare.score_path(path, 3), pairing=pairing,
                              band=band, band_profiles=profiles, cosserat=cosserat,
                              directions=compare.stage_directions(samples),
                              kinematics=compare.kinematic_tests(run, model, path, 3, ba.band, 4),
                              rotation=compare.rotation_profile(
                                  run.snapshot(2), run.snapshot(4), d_mean, ba.band,
                                  run.snapshot(ba.band.k0), 2, 4))


@pytest.fixture(scope="module")
def synthetic(runs, tmp_path_factory):
    run, model = runs
    planted = dataclasses.replace(model, bifurcation={**model.bifurcation,
                                                      "band_stop_reason": PLANTED})
    c = _synthetic(run, planted)
    out = tmp_path_factory.mktemp("out_all")
    # a figure of an earlier report that this one does not compute (no ladder),
    # and an SVG of one it computes but is not asked to write as SVG
    (out / "figures").mkdir()
    for name in ("attribution.png", "attribution.svg", "q_over_p.svg"):
        (out / "figures" / name).write_text("stale")
    path = write_report(out / "report.html", c, run, planted, dpi=40, figure_files=("png",))
    return {"comparison": c, "path": path, "page": path.read_text(encoding="utf-8")}


def _check_page(page: str) -> _StrictParser:
    p = _parse(page)
    assert p.errors == []
    assert p.stack == [], f"unclosed elements {p.stack}"
    assert page.startswith("<!DOCTYPE html>")
    # self-contained: no script, no external resource of any kind
    assert not {"script", "link", "iframe", "object", "embed"} & p.tags
    assert 'src="http' not in page and "url(" not in page
    assert "@import" not in page
    # the only links are the table of contents', to sections of the page itself
    links = [v for tag, name, v in p.refs if name == "href"]
    assert links and all(tag == "a" for tag, name, _ in p.refs if name == "href")
    ids = set(re.findall(r' id="([^"]+)"', page))
    assert all(v.startswith("#") and v[1:] in ids for v in links), links
    assert all(v.startswith("data:image/png;base64,") for _, name, v in p.refs
               if name != "href"), p.refs
    imgs = [v for tag, name, v in p.refs if tag == "img" and name == "src"]
    # one PNG per figure; a comparison saved without the attribution ladder
    # says so in place of its figure
    missing = "saved without the attribution ladder" in page
    assert len(REPORT_FIGURES) == 11 and len(imgs) == len(REPORT_FIGURES) - missing
    for uri in imgs:
        raw = base64.b64decode(uri.split(",", 1)[1], validate=True)
        assert raw[:8] == PNG_SIGNATURE
        assert len(raw) > 1000
    return p


def _check_scores(p: _StrictParser, scores: pd.DataFrame) -> None:
    expected = format_scores(scores)
    assert len(p.score_rows) == len(scores) == len(expected)
    assert p.score_rows == expected.values.tolist()
    for cls, (_, r) in zip(p.score_classes, scores.iterrows()):
        want = "na" if r["passed"] is None else ("pass" if r["passed"] else "fail")
        assert cls == want
    # independently of format_scores: angles in degrees, NaN as a dash
    for row, (_, r) in zip(p.score_rows, scores.iterrows()):
        assert row[0] == str(int(r["stage"])) and row[1] == r["measure"]
        if r["unit"] == "rad":
            assert row[2] == "deg"
            assert row[3] == f"{math.degrees(r['dem']):.1f}"
            assert row[6] == f"{math.degrees(r['tolerance']):.1f}"
        for col, name in ((4, "model"), (5, "error"), (8, "z"), (9, "score")):
            if not np.isfinite(r[name]):
                assert row[col] == "—"
        if r["passed"] is None:
            assert row[10] == "—"


def test_report_of_a_run_that_does_not_localise(real, runs):
    run, _ = runs
    page, c = real["page"], real["comparison"]
    assert real["path"].is_file() and real["path"].name == "report.html"
    assert c.pairing.unreached == (2, 3)
    p = _check_page(page)
    _check_scores(p, c.scores)
    assert set(c.scores.loc[c.scores["status"] == "scored", "stage"]) == {1}
    off = c.scores[c.scores["stage"] > 1]
    assert off["status"].tolist() == ["not reached by the DEM"] * 2 and off["passed"].isna().all()
    # the unreached stages are stated in the page
    assert "The DEM did not reach stages 2 and 3" in html.unescape(page)
    assert "no localisation onset detected" in page
    # the run directory's name (with <, & and >) is escaped
    assert "run<&>dir" not in page
    assert html.escape(str(run.path)) in page
    # the model's band stop reason "mode lost (disc >= 0)" is escaped too
    assert "disc &gt;= 0" in page and "disc >= 0" not in page
    # no band to profile: the Cosserat figure and the summary say why
    assert not c.cosserat.found and not len(c.band_profiles)
    assert c.cosserat.why.startswith("the DEM band analysis found no band")
    assert ("Cosserat fields across the band: none (the DEM band analysis found no band"
            in html.unescape(page))
    # the DEM configuration and model parameters are in the header
    text = html.unescape(re.sub(r"<[^>]+>", " ", page))
    for s in ("N (disks)", "300", "elastic_plastic (η = 0.1)", "platen friction μ", "flexible",
              "k_GS", "1700 N·m", "ν0"):
        assert s in text, s


def test_report_leaves_matplotlib_state_alone(real):
    assert real["state_after"] == real["state_before"]


def test_report_with_all_three_stages(synthetic):
    page, c = synthetic["page"], synthetic["comparison"]
    p = _check_page(page)
    _check_scores(p, c.scores)
    assert set(c.scores["stage"]) == {1, 2, 3}
    assert "The DEM reached all three stages." in page
    assert "not reached" not in page
    # the planted text is shown, escaped, nowhere raw
    assert PLANTED not in page and "<script" not in page
    assert html.escape(PLANTED, quote=True) in page
    # the stage table shows the snapshots and the band shear of stage 3
    assert "band shear since the onset γ̄ = 0.060" in page
    # the Cosserat profiles over stages 2 → 3, the couple stress named, both moduli
    text = html.unescape(page)
    assert c.cosserat.found and (c.cosserat.k0, c.cosserat.k1) == (2, 4)
    assert set(c.band_profiles["source"]) == {"dem", "model"}
    assert '<h2 id="band_profiles">11. Cosserat fields across the band</h2><figure>' in page
    assert "whole moment of the contacts about the disk centre" in text
    assert "the model's is μ of (2.14) with the paper's sign" in text
    m = c.cosserat.summary.model
    assert f"the model's (2.14) value {m.modulus_2_14_roll:.3g} N·m" in text
    assert ("Cosserat fields across the band (DEM snapshots 2 → 4, stages 2 → 3 of the pairing; "
            "rolling moments recorded (contacts column mr))") in text


_FIGURE = re.compile(r'<h2 id="(\w+)">[^<]*</h2><figure><img alt="[^"]*" '
                     r'src="data:image/png;base64,([^"]+)">')


@pytest.mark.parametrize("which", ["real", "synthetic"])
def test_every_report_figure_is_also_a_png_and_an_svg_file(which, request):
    """figures/<name>.png is the PNG the page embeds, figures/<name>.svg an
    SVG document, for every figure shown and for nothing else (the
    synthetic comparison has no attribution ladder: its stale files of an
    earlier report are gone; it asks for PNG files only, figure_files =
    ("png",): its stale SVG is gone too)."""
    r = request.getfixturevalue(which)
    shown = _FIGURE.findall(r["page"])
    names = [name for name, _ in shown]
    assert names == [n for n in REPORT_FIGURES if which == "real" or n != "attribution"]
    folder = r["path"].parent / "figures"
    formats = ("png", "svg") if which == "real" else ("png",)
    assert sorted(f.name for f in folder.iterdir()) == sorted(
        f"{n}.{ext}" for n in names for ext in formats)
    for name, uri in shown:
        assert (folder / f"{name}.png").read_bytes() == base64.b64decode(uri, validate=True)
        if which != "real":
            continue
        root = ET.parse(folder / f"{name}.svg").getroot()
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
        assert len(list(root.iter())) > 50  # drawn, not an empty document


def test_force_chains_at_every_paired_stage(synthetic, real, runs):
    """One panel per stage, the DEM snapshot of the stage (0, 2, 4 in the
    synthetic pairing): every compressive disk–disk contact of it, width
    MEAN_WIDTH · |f_n|/⟨|f_n|⟩; the real run reaches stage 1 only, and its
    panels of stages 2 and 3 say so."""
    from matplotlib.collections import LineCollection

    from compare.report import _fig_band, _fig_path, _fig_stages
    from compare.report._data import gather
    from compare.report._snapshot_plot import MEAN_WIDTH, force_chains

    run, model = runs
    fig, cap = _fig_stages.fig_force_chains(gather(synthetic["comparison"], run, model))
    axes = fig.axes
    assert len(axes) == 3 and "stages 1–3" in cap
    for ax, (stage, k) in zip(axes, ((1, 0), (2, 2), (3, 4))):
        ch = force_chains(run.snapshot(k))
        (lc,) = [c for c in ax.collections if isinstance(c, LineCollection)
                 and len(c.get_segments()) == ch.fn.size]
        fn = np.abs(run.snapshot(k).contacts.query("kind == 'particle' and fn < 0")["fn"])
        np.testing.assert_allclose(lc.get_linewidths(), MEAN_WIDTH * fn / fn.mean(), rtol=1e-12)
        assert ax.get_title().startswith(f"DEM stage {stage}: snapshot {k},")
    fig, _ = _fig_stages.fig_force_chains(gather(real["comparison"], run, model))
    assert [ax.axison for ax in fig.axes] == [True, False, False]
    assert "stage 2 not reached by the DEM" in fig.axes[1].texts[0].get_text()


def test_comparison_round_trip_with_band_profiles(synthetic, real, tmp_path):
    """save/load keeps band_profiles.csv and cosserat.json; a comparison
    without profiles removes a stale band_profiles.csv; the previous format
    is refused with the command that recomputes it."""
    c = synthetic["comparison"]
    out = c.save(tmp_path / "compare")
    assert (out / "band_profiles.csv").is_file()
    back = compare.Comparison.load(out)
    pd.testing.assert_frame_equal(back.band_profiles, c.band_profiles, check_dtype=False)
    # cosserat.json read back writes the same text (keys, order, values, null for NaN)
    text = (out / "cosserat.json").read_text()
    assert dem.strict_json(back.cosserat.to_dict(), indent=2) == text
    written = json.loads(text)
    assert list(written) == ["found", "k0", "k1", "interval", "summary", "line"]
    assert list(written["summary"]) == ["dem", "model", "couple_stress"]
    assert written["summary"]["couple_stress"]["k1"] == c.cosserat.k1 == 4
    assert written["line"] == back.cosserat.line == compare.cosserat_summary_line(c.cosserat.summary)
    # what the report draws: the direction tables, the kinematic test, the rotations
    pd.testing.assert_frame_equal(back.directions, c.directions, check_dtype=False)
    assert len(back.kinematics.tests) == len(c.kinematics.tests) == 2
    for a, b in zip(back.kinematics.tests, c.kinematics.tests):
        pd.testing.assert_frame_equal(a.table, b.table, check_dtype=False)
        da, db = a.to_dict(), b.to_dict()
        assert da.keys() == db.keys() and all(
            da[k] == db[k] or (isinstance(db[k], float) and math.isnan(db[k]) and math.isnan(da[k]))
            for k in db), (da, db)
    pd.testing.assert_frame_equal(back.rotation.strips, c.rotation.strips, check_dtype=False)
    pd.testing.assert_frame_equal(back.rotation.disks, c.rotation.disks, check_dtype=False)
    real["comparison"].save(out)
    assert not (out / "band_profiles.csv").exists()
    assert not (out / "rotation.json").exists()  # the real run reaches stage 1 only
    back = compare.Comparison.load(out)
    assert not back.cosserat.found and back.cosserat.why == real["comparison"].cosserat.why
    # the attribution ladder of the real run: one row per snapshot and step
    att = real["comparison"].attribution
    assert len(att.table) == len(compare.ATTRIBUTION_STEPS) * len(real["comparison"].path)
    pd.testing.assert_frame_equal(back.attribution.table, att.table, check_dtype=False)
    pd.testing.assert_frame_equal(back.attribution.alone, att.alone, check_dtype=False)
    # /4 had no attribution ladder; /6 the older column names (se_<m>, frac_GS, K_dem_err, se)
    for old in ("compare.comparison/4", "compare.comparison/6"):
        (out / "comparison.json").write_text(json.dumps({"format": old}))
        with pytest.raises(ValueError, match=rf"format '{old}', expected "
                           rf"'{compare.COMPARISON_FORMAT}'; recompute it with `mpdem report"):
            compare.Comparison.load(out)


def _planted(cls, **given):
    """A record of ``cls`` with the ``given`` fields, NaN in the other required ones (not read)."""
    return cls(**{f.name: math.nan for f in dataclasses.fields(cls)
                  if f.default is dataclasses.MISSING} | given)


def _cosserat_summary(theta, theta_se, omega, b_roll, b_se):
    side = {"theta_p_centre": theta, "theta_p_centre_se": theta_se, "omega_centre": omega,
            "theta_p_fwhm_d": 3.0, "gamma_fwhm_d": 8.0, "modulus_roll": b_roll * 10.0,
            "modulus_roll_se": b_se * 10.0, "p_d2": 10.0, "modulus_roll_over_p_d2": b_roll}
    dem_side = _planted(compare.DemCosseratSide, **side, rolling="recorded (contacts column mr)")
    model = _planted(compare.ModelCosseratSide, **{**side, "theta_p_centre_se": math.nan},
                     modulus_2_14_roll_over_p_d2=1.21)
    law = compare.RollingLaw(law="ms_gs", k_ms=250.0, k_gs=250.0, eta=None)
    couple = _planted(
        compare.CoupleStressComparison, k1=11, p=2.0e5, Z=3.1, N_nu=3.4, like_for_like=False,
        dem=_planted(compare.DemRollingModulus, modulus_roll_over_p_d2=b_roll,
                     modulus_roll_over_p_d2_se=b_se,
                     rolling_law=dataclasses.replace(law, law="elastic_plastic", eta=0.1)),
        model=_planted(compare.ModelRollingModulus, modulus_roll_at_z_over_p_d2=1.21,
                       modulus_roll_at_n_over_p_d2=1.33, rolling_law=law))
    return compare.CosseratComparison(
        k0=4, k1=11, interval="stages 2 → 3 of the pairing",
        summary=compare.CosseratSummary(dem=dem_side, model=model, couple_stress=couple))


def test_cosserat_sentence_says_what_is_resolved():
    text = compare.cosserat_text(_cosserat_summary(0.01, 0.02, -0.02, 0.05, 0.1))
    assert "by an amount not resolved from the noise (θ_p(0) = 0.01 ± 0.02 rad) in the DEM" in text
    assert "B_roll/(p d²) = 0.05 ± 0.1 is not distinguishable from zero" in text
    assert "the FWHM of the rotation profile is not resolved (DEM) and 3 d (model)" in text
    assert ("against the model's (2.14) rolling modulus (without R²k^t) at the DEM's strain and ν "
            "of 1.21 with N = Z = 3.1 (1.33 with N(ν) = 3.4)") in text
    assert ("NOT like for like (DEM rolling elastic_plastic (k = 250 N·m, capped at η R_eff|f_n|, "
            "η = 0.1), model ms_gs (k = 250 N·m, uncapped)): two materials, not a verdict on "
            "(2.14).") in text
    # a model without band stage: the DEM side alone, the expectation at the DEM's state kept
    cos = _cosserat_summary(-0.02, 0.005, -0.04, 0.8, 0.1)
    couple = cos.summary.couple_stress
    couple = dataclasses.replace(couple, like_for_like=True, dem=dataclasses.replace(
        couple.dem, rolling_law=couple.model.rolling_law))
    cos = dataclasses.replace(cos, summary=dataclasses.replace(cos.summary, model=None,
                                                               couple_stress=couple))
    text = compare.cosserat_text(cos)
    assert "in the DEM (the model has no band stage); the FWHM of the rotation profile is 3 d, " in text
    assert "of 1.21 with N = Z" in text
    assert text.endswith("; like for like (both rolling ms_gs (k = 250 N·m, uncapped)).")
    text = compare.cosserat_text(_cosserat_summary(-0.02, 0.005, -0.04, 0.8, 0.1))
    assert "rotate in the sense of the continuum rotation, θ_p/ω = 0.5 in the DEM" in text
    assert "the DEM's rolling modulus is B_roll/(p d²) = 0.8 ± 0.1" in text
    assert "rotate against the continuum rotation" in compare.cosserat_text(
        _cosserat_summary(0.02, 0.005, -0.04, 0.8, 0.1))


def test_format_scores():
    t = pd.DataFrame([
        {"stage": 1, "measure": "fabric", "unit": "-", "dem": 0.123456, "model": 6.5e-17,
         "error": 0.123456, "tolerance": 0.05, "error_se": 0.01, "z": 2.4, "score": 1.2e-5,
         "passed": False},
        {"stage": 2, "measure": "theta_n", "unit": "rad", "dem": -np.pi / 4, "model": np.nan,
         "error": np.nan, "tolerance": np.radians(5), "error_se": np.radians(1.5), "z": np.nan,
         "score": np.nan, "passed": None},
        {"stage": 3, "measure": "Z", "unit": "-", "dem": 2.5, "model": 2.4, "error": 0.1,
         "tolerance": 0.25, "error_se": 0.0, "z": 0.4, "score": 0.923116, "passed": True},
    ])
    f = format_scores(t)
    assert f.iloc[0].tolist() == ["1", "fabric", "-", "0.1235", "0", "0.1235", "0.05", "0.01",
                                  "2.40", "1.2e-05", "fail", "scored"]
    assert f.iloc[1].tolist() == ["2", "theta_n", "deg", "-45.0", "—", "—", "5.0", "1.5", "—",
                                  "—", "—", "not scored"]  # no verdict: not "scored"
    assert f.iloc[2].tolist() == ["3", "Z", "-", "2.5", "2.4", "0.1", "0.25", "0", "0.40",
                                  "0.923", "pass", "scored"]


def test_summary_is_generated_from_the_path_scores(runs):
    """Planted path scores: q/p within tolerance before the peak, Z off by
    0.5 after it; the summary says so in words, with the strain range and
    the error, and names the friction difference of the two sides."""
    run, model = runs
    ps = pd.DataFrame([
        {"measure": "q_over_p", "model": "kinematic", "part": "pre-peak", "strain_from": 0.0,
         "strain_to": 0.002, "n": 3, "rms_error": 0.01, "tolerance": 0.05, "rms_z": 0.2,
         "passed": True},
        {"measure": "Z", "model": "kinematic", "part": "post-peak", "strain_from": 0.003,
         "strain_to": 0.004, "n": 2, "rms_error": 0.5, "tolerance": 0.25, "rms_z": 2.0,
         "passed": False}])
    c = compare.Comparison(stages=pd.DataFrame(), scores=pd.DataFrame(columns=["status"]),
                           path=pd.DataFrame(), path_scores=ps,
                           pairing=compare.Pairing.from_dict({"peak_snapshot": 2}), band=None)
    text = " ".join(compare.report.summary(c, run, model))
    assert "agrees within tolerance (RMS z ≤ 1) for stress ratio q/p (pre-peak)" in text
    assert "disagrees (RMS error) for coordination Z (post-peak 0.5)" in text
    assert f"friction μ = {run.config.mu:g} (DEM) vs {model.params.mu:g} (model)" in text


def _texts(fig) -> list[str]:
    """Every text drawn on a figure (labels, titles, legends, annotations)."""
    from matplotlib.text import Text
    return [t.get_text() for t in fig.findobj(Text) if t.get_text()]


#: column names of the code that a legend or a sentence must not show
_CODE_NAMES = ("theta_p", "omega", "theta_rel", "sigma11", "sigma12", "sigma21", "sigma22",
               "sigma_anti", "q_over_p", "sliding_fraction", "nu_true")


def test_figures_name_each_rotation_once_and_show_no_code_names(synthetic, runs):
    """θ_p is the particle rotation and ω the continuum rotation in figures 9
    and 11 (the model's rotation of figure 9 was labelled ω); the legends
    show symbols and words, not column names."""
    from compare.report import _fig_band, _fig_path, _fig_stages
    from compare.report._data import gather
    run, model = runs
    data = gather(synthetic["comparison"], run, model)
    fig, cap = _fig_band.fig_rotation(data)
    texts = _texts(fig)
    assert "particle rotation θ_p (the paper's Cosserat ω)" in texts
    assert "particle rotation since the bifurcation θ_p (rad, ccw > 0)" in texts
    assert "mean particle rotation θ_p (signed)" in texts
    assert "mean continuum rotation ω = ½(F21 − F12)" in texts
    assert "mean |θ_p − ω|" in texts and "θ_p − ω (rad, ccw > 0)" in texts
    assert not any("rotation ω" in t and "continuum" not in t and "Cosserat" not in t
                   for t in texts), texts
    assert "the model's particle rotation θ_p" in cap
    fig, _ = _fig_band.fig_band_profiles(data)
    legends = [t.get_text() for ax in fig.axes if ax.get_legend()
               for t in ax.get_legend().get_texts()]
    for label in ("θ_p (particle rotation)", "ω (continuum rotation)", "θ_p − ω", "σ11",
                  "½(σ12 − σ21)"):
        assert legends.count(label) == 2, label  # the DEM's panel and the model's
    assert not set(_CODE_NAMES) & set(_texts(fig))


def _inside(fig, ax, texts) -> None:
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    frame = ax.get_window_extent(r)
    for t in texts:
        b = t.get_window_extent(r)
        assert (frame.x0 - 0.5 <= b.x0 and b.x1 <= frame.x1 + 0.5 and frame.y0 - 0.5 <= b.y0
                and b.y1 <= frame.y1 + 0.5), (t.get_text(), b, frame)


def test_strain_panels_share_the_x_range_and_keep_stage_labels_inside(synthetic, runs):
    """Figures 5 and 7: DEM and model on one strain range and one scale;
    every stage label inside its panel's frame (the model's stage 3 label
    was drawn over the top of the frame); the two ν named as the glossary
    names them."""
    from matplotlib.text import Annotation
    from compare.report import _fig_band, _fig_path, _fig_stages
    from compare.report._data import gather
    run, model = runs
    data = gather(synthetic["comparison"], run, model)
    for make in (_fig_stages.fig_q_over_p, _fig_stages.fig_void_ratio):
        fig, _ = make(data)
        ax_d, ax_m = fig.axes[:2]
        assert ax_d.get_xlim() == ax_m.get_xlim() and ax_d.get_ylim() == ax_m.get_ylim()
        # the model's curve reaches its bifurcation strain, far beyond the DEM's 0.4 %
        assert ax_m.get_xlim()[1] > 100 * -float(model.bifurcation["onset_eps22"])
        for ax in (ax_d, ax_m):
            marks = [t for t in ax.texts if isinstance(t, Annotation)]
            assert marks
            _inside(fig, ax, marks)
    texts = _texts(_fig_stages.fig_void_ratio(data)[0])
    assert "ν of the specimen (history: 1 − Σπr²/specimen area)" in texts
    assert any(t.startswith("ν (nominal, 1 − Σπr²/ΣA_cell;") for t in texts)
    path_texts = _texts(_fig_path.fig_path(data)[0])
    assert "ν_true (outside the union of the disks)" in path_texts
    assert "DEM Z_mech (no rattlers); DEM ν (nominal, 1 − Σπr²/ΣA_cell)" in path_texts


def test_page_contents_units_and_words(synthetic):
    """A table of contents links every section in order; the band angle
    has its unit; the model's α_n, α_t and the specimen's ν are named; the
    summary says the measures in words, not column names."""
    page = synthetic["page"]
    assert re.findall(r'<li><a href="#([^"]+)">', page) == (["summary", "compared",
                                                              *REPORT_FIGURES, "score-table"])
    assert page.index('<nav id="contents">') < page.index('<h2 id="summary">')
    assert "<tr><th>band angle followed (setting)</th><td>65.0° from x1</td></tr>" in page
    assert "<tr><th>α_n</th><td>1</td></tr>" in page
    assert ("<tr><th>ν of the specimen at the start (history: 1 − Σπr²/specimen area)</th>"
            in html.unescape(page))
    summ = html.unescape(page[page.index('id="summary-text"'):page.index('id="compared"')])
    assert "stress ratio q/p (" in summ
    assert not any(f"{name} (" in summ for name in _CODE_NAMES)


def test_a_stage_not_comparable_is_said_once_with_its_reason(synthetic, runs, tmp_path):
    """The synthetic pairing's stage 2 (the DEM at 0.2 %, the model at its
    bifurcation) marked not comparable as compare_runs marks it: the header
    says each once, with the strains and the rule; no sentence says "not
    comparable" twice."""
    from compare.pairing._comparison import _mark
    run, model = runs
    c = synthetic["comparison"]
    far = {1: "scored", 2: "not comparable: axial strain 27.22 % (model) vs 0.20 % (DEM)",
           3: "scored"}  # the status compare_runs gives such a stage
    c = dataclasses.replace(c, scores=_mark(c.scores, far))
    page = html.unescape(write_report(tmp_path / "r.html", c, run, model, dpi=20,
                                      figure_files=()).read_text())
    body = re.sub(r'<table id="scores">.*?</table>', "", page, flags=re.S)
    far = c.scores[c.scores["status"].str.startswith("not comparable: axial strain ")]
    assert len(far)
    for stage, status in far.drop_duplicates("stage")[["stage", "status"]].values:
        line = f"Stage {stage} is not scored, {status}, more than 10 times apart; its values are shown."
        assert body.count(line) == 1, line
    text = re.sub(r"<[^>]+>", " ", body)
    assert not re.search(r"not comparable[^.]*not comparable", text)
    assert "stage 2: not comparable" not in text


def test_rounded_zeros_have_no_sign():
    from compare.report._attribution import attribution_text
    from compare.report._data import num, pct
    assert (num(-0.001, ".2f"), num(-4e-4, "+.3f"), pct(-1e-7), num(-0.02, ".2f")) == (
        "0.00", "+0.000", "0.00 %", "-0.02")
    t = pd.DataFrame([{"snapshot": 0, "step": s, "eps22_boundary": -0.01,
                       "q_over_p": {"model": -2e-4, "dem": 0.2}.get(s, 0.1),
                       "share_q_over_p": np.nan, "p": 1.0}
                      for s in compare.ATTRIBUTION_STEPS])
    assert "q/p of the model 0.000, of the DEM 0.200 (DEM − model +0.200)" in attribution_text(t)[0]
