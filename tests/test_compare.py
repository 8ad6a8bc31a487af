"""``discsqueal compare``: two discs' verdicts, splits and margins side by side (text, JSON, HTML section)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from discsqueal.cli import main

ROOT = Path(__file__).resolve().parents[1]
COND = """
[contact]
inner_radius_mm = 90
outer_radius_mm = 150
angle_deg = 40
stiffness_N_per_m3 = 0.35e11
pre_stress_Pa = 8e5
friction = 0.5

[operation]
speed_rad_s = 3

[analysis]
band_hz = [4000, 7130]
steps = 180
critical_friction = true
n_mode = false
mesh_error = false
"""


def _coarse(name: str, tmp: Path) -> str:
    text = re.sub(r"\n\[mesh\][^\[]*", "\n", (ROOT / "examples/discs" / name).read_text())
    p = tmp / name
    p.write_text(text + "\n[mesh]\nsize_mm = 40\nboundary_size_mm = 8\n")
    return str(p)


def test_compare_text_json_and_report(tmp_path, capsys):
    cond = tmp_path / "cond.toml"
    cond.write_text(COND)
    files = [_coarse("five_bolt.toml", tmp_path), _coarse("plain.toml", tmp_path), str(cond)]
    html = tmp_path / "cmp.html"
    assert main(["compare", *files, "--quiet", "--out", str(tmp_path / "out"), "--report", str(html)]) == 0
    text_out = capsys.readouterr().out
    out = json.loads((tmp_path / "out" / "compare.json").read_text())
    assert out["names"] == ["five bolt holes", "seo-kang-2025 plain disc"]
    rows = {r["quantity"]: r for r in out["rows"]}
    for k, an in enumerate(out["analyses"]):
        for d in an["doublets"]:
            t = f"n = {d['n']}, m = {d['m']}"
            assert rows[f"{t}: split [%]"]["values"][k] == pytest.approx(d["split_percent"])
            assert rows[f"{t}: 2x2 Floquet exponent [1/s]"]["values"][k] == pytest.approx(d["floquet_exponent"])
            crit = d["critical_friction"]
            margin = rows[f"{t}: 2x2 friction margin"]
            if crit is None:  # stable up to friction_max: the margin is a lower bound, said in words
                assert margin["values"][k] == pytest.approx(1.0 - 0.5) and margin["text"][k].startswith("at least")
            else:
                assert margin["values"][k] == pytest.approx(crit - 0.5)
    # the five-fold bolt pattern splits n = 5; the plain disc does not (numerical floor)
    s5 = rows["n = 5, m = 0: split [%]"]
    assert s5["values"][0] > 1e-3 and s5["values"][1] < 1e-5 and s5["difference"].startswith("-")
    # text: both verdicts first, one line per quantity, the margin explained in words
    lines = text_out.splitlines()
    assert lines[0].startswith("A: five bolt holes: ") and lines[1].startswith("B: seo-kang-2025 plain disc: ")
    assert re.search(r"n = 5, m = 0: split \[%\]\s+0\.00\d\d\s+0\.0000\s+-", text_out)
    assert "where: friction margin = critical friction - operating friction" in text_out
    # the HTML: both verdicts, the side-by-side table, each disc's section, nothing from outside
    page = html.read_text()
    assert page.count('class="verdict') == 2 and "Side by side" in page and page.count("Doublets in the band") == 2
    assert all(u.startswith(("data:", "#")) for u in re.findall(r'\bsrc="([^"]*)"', page))


def test_compare_refuses_the_same_file_twice(capsys):
    f = str(ROOT / "examples/discs/five_bolt.toml")
    assert main(["compare", f, f, str(ROOT / "examples/conditions/paper_pad.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "same file" in err
