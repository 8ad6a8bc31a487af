"""HTML reports: self-contained, verdict first, inputs as written, and rendered by a real browser (headless Chromium)."""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pytest

from discsqueal.cli import main
from discsqueal.report.browser import chromium_path, render

ROOT = Path(__file__).resolve().parents[1]
needs_browser = pytest.mark.skipif(chromium_path() is None, reason="chromium not installed (.ci/run installs it)")

COND = """
[contact]
inner_radius_mm = 90
outer_radius_mm = 150
angle_deg = 40
stiffness_N_per_m3 = 0.35e11
pre_stress_Pa = 8e5
friction = 0.5

[operation]
speed_rpm = 28.6

[analysis]
band_hz = [4000, 7130]
steps = 180
critical_friction = false
n_mode = false
mesh_error = false
"""


def coarse_disc(tmp_path: Path, name: str = "five_bolt.toml") -> Path:
    text = re.sub(r"\n\[mesh\][^\[]*", "\n", (ROOT / "examples" / "discs" / name).read_text())
    p = tmp_path / name
    p.write_text(text + "\n[mesh]\nsize_mm = 40\nboundary_size_mm = 8\n")
    return p


def blank_fraction(png: bytes) -> float:
    """Fraction of pixels equal to the most common colour (1.0: a blank page)."""
    import matplotlib.image as mpimg

    img = mpimg.imread(io.BytesIO(png), format="png")[..., :3]
    flat = np.round(img.reshape(-1, 3) * 255).astype(np.int32)
    codes = flat[:, 0] * 65536 + flat[:, 1] * 256 + flat[:, 2]
    return float(np.bincount(codes).max() / codes.size)


@pytest.fixture(scope="module")
def analyse_report(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    disc = coarse_disc(tmp)
    cond = tmp / "cond.toml"
    cond.write_text(COND)
    html = tmp / "five_bolt.html"
    assert main(["analyse", str(disc), str(cond), "--out", str(tmp / "out"), "--report", str(html), "--quiet"]) == 0
    return html


def test_analyse_report_is_self_contained_and_verdict_first(analyse_report):
    text = analyse_report.read_text()
    # no resource from anywhere but the file itself: every src/href is inline data or a fragment
    for attr, url in re.findall(r'\b(src|href)="([^"]*)"', text):
        assert url.startswith(("data:", "#")), (attr, url[:60])
    assert "<script" not in text and "@import" not in text and "url(" not in text
    assert len(re.findall(r'src="data:image/png;base64,', text)) >= 3  # drawing, mode shapes, verdict figure
    # the verdict comes before the inputs and the evidence
    v = text.index('class="verdict')
    assert v < text.index("Doublets in the band") < text.index("Inputs as written")
    # n_mode = false here (the ladder costs minutes): the box says so, in words, instead of a verdict
    assert "five bolt holes:</strong> no N-mode verdict (n_mode = false)" in text[v:v + 300]
    # inputs as written, with the units their keys carry
    assert re.search(r"<td class=\"l\">speed_rpm</td><td>28.6</td><td class=\"l\">rpm</td>", text)
    assert re.search(r"<td class=\"l\">hole_radius_mm</td><td>6</td><td class=\"l\">mm</td>", text)
    # doublets named n first, the ladder, versions and the command line
    assert "n = 4, m = 0" in text and "n = 5, m = 0" in text
    assert "Mode shapes of the doublets" in text and "numpy" in text and "--report" in text
    assert "nan" not in re.sub(r"<[^>]+>|data:[^\"]+", " ", text).split()


@needs_browser
def test_analyse_report_renders_in_chromium(analyse_report):
    r = render(analyse_report, width=1200, height=1400)
    assert r.console_errors == ()
    assert r.external_requests == ()
    assert r.title.startswith("discsqueal analyse")
    assert blank_fraction(r.png) < 0.9  # text, tables and figures: far from a blank page
    assert r.height_px > 3000  # the whole report laid out (figures have their size)


@needs_browser
def test_browser_check_catches_errors_and_requests(tmp_path):
    """The checks above can fail: a page with a console error, a foreign request and nothing drawn."""
    page = tmp_path / "bad.html"
    page.write_text('<!DOCTYPE html><html><head><title>bad</title></head><body>'
                    '<img src="http://192.0.2.1/x.png"><script>console.error("boom")</script></body></html>')
    r = render(page, width=400, height=300)
    assert any("boom" in e for e in r.console_errors)
    assert r.external_requests == ("http://192.0.2.1/x.png",)
    assert blank_fraction(r.png) > 0.95


def test_report_option_refuses_other_names(tmp_path, capsys):
    assert main(["analyse", "examples/discs/five_bolt.toml", "examples/conditions/paper_pad.toml",
                 "--report", str(tmp_path / "r.pdf")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--report" in err and ".html" in err
    assert not (tmp_path / "r.pdf").exists()


@pytest.mark.slow
@needs_browser
def test_screenshot_script_quick(tmp_path):
    """examples/report_screenshots.py (which makes docs/figures/report_*.png), coarse and small."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("report_screenshots", ROOT / "examples" / "report_screenshots.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--quick", "--samples", "2", "--out", str(tmp_path)]) == 0
    for name in ("report_analyse.png", "report_study.png"):
        assert blank_fraction((tmp_path / name).read_bytes()) < 0.9, name
