"""A real report.html in headless Chromium: every figure decodes and is
displayed, and the page logs no error.  The checker itself is shown to
catch a figure that does not decode, a blank figure and a logged error
(planted in copies of the page)."""

from __future__ import annotations

import base64
import importlib.util
import io
import re
from pathlib import Path

import pytest
from matplotlib.figure import Figure

from compare import REPORT_FIGURES

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("report_screenshot",
                                               REPO / "scripts" / "report_screenshot.py")
shot = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(shot)

CHROMIUM = shot.find_chromium()
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium on PATH "
                                "(.ci/run installs Debian's chromium)")


@pytest.fixture(scope="module")
def report(tiny_run) -> Path:
    """report.html of a tiny real mpdem run (the paper's model, 200 disks to 0.3 %)."""
    return tiny_run / "compare" / "report.html"


def test_every_figure_decodes_and_displays_and_nothing_is_logged(report):
    page = shot.inspect_page(report, CHROMIUM, screenshot_height=600)
    assert page["errors"] == []
    assert page["title"].startswith("Micropolar model vs DEM")
    assert len(page["images"]) == len(REPORT_FIGURES)
    for img in page["images"]:
        assert img["decoded"] and img["complete"] and img["visible"], img
        assert min(img["natural"]) > 100, img        # a real figure, not a 1-px stand-in
        assert min(img["shown"]) > 100, img         # laid out on the page
        assert img["shown"][0] <= 1200              # fits the 1200-px window
        assert img["ink"] > 0.01, img               # something is drawn
    assert page["screenshot"][:8] == b"\x89PNG\r\n\x1a\n"


def test_the_checker_sees_a_broken_figure_and_a_logged_error(report, tmp_path):
    text = report.read_text(encoding="utf-8")
    broken = tmp_path / "broken.html"
    uris = re.findall(r'src="data:image/png;base64,([^"]+)"', text)
    blank = io.BytesIO()   # a white PNG of a figure's size
    Figure(figsize=(4, 3)).savefig(blank, format="png", facecolor="white")
    # the second figure not a PNG (its signature overwritten), the third blank
    text_broken = text.replace(uris[1], "AAAAAAAA" + uris[1][8:]).replace(
        uris[2], base64.b64encode(blank.getvalue()).decode("ascii"))
    broken.write_text(text_broken, encoding="utf-8")
    images = shot.inspect_page(broken, CHROMIUM)["images"]
    assert [img["decoded"] for img in images] == [True, False] + [True] * (len(REPORT_FIGURES) - 2)
    assert images[1]["natural"] == [0, 0]
    assert images[2]["ink"] == 0 and images[0]["ink"] > 0.01
    noisy = tmp_path / "noisy.html"
    noisy.write_text(text.replace("</body>", "<script>console.error('planted');"
                                  "undefined_function();</script></body>"), encoding="utf-8")
    errors = shot.inspect_page(noisy, CHROMIUM)["errors"]
    assert errors[0] == "console: planted"
    assert errors[1].startswith("exception: Uncaught")
