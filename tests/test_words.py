"""Engineer's units and words: --version, messages in the unit written, quantities named in words, progress lines."""

from __future__ import annotations

import io
import re
from pathlib import Path

from discsqueal import __version__
from discsqueal.cli import main
from discsqueal.cli.common import progress_bar
from discsqueal.quantities import GLOSSARY, glossary_line

ROOT = Path(__file__).resolve().parents[1]


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"discsqueal {__version__}"


def test_contact_radius_error_in_the_unit_of_the_file(tmp_path, capsys):
    cond = (ROOT / "examples/conditions/paper_pad.toml").read_text().replace("outer_radius_mm = 150", "outer_radius_mm = 200")
    p = tmp_path / "cond.toml"
    p.write_text(cond)
    assert main(["analyse", str(ROOT / "examples/discs/five_bolt.toml"), str(p)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "outer_radius_mm = 200 mm" in err and "150 mm" in err and "30 mm" in err
    assert not re.search(r"0\.2 m\b", err)


def test_stability_names_radius_and_its_log(capsys):
    assert main(["stability", "--n", "4", "--mu", "0.3", "--split", "0.2", "--steps", "180"]) == 0
    out = capsys.readouterr().out
    radius = re.search(r"  spectral radius\s+(\S+) \(largest \|Floquet multiplier\|", out)
    log = re.search(r"ln\(spectral radius\)\s+(\S+) \(its natural log", out)
    assert radius and log
    import math

    assert math.isclose(math.log(float(radius.group(1))), float(log.group(1)), rel_tol=1e-4, abs_tol=1e-6)


def test_glossary_names_every_word_once():
    line = glossary_line("purity", "MAC")
    assert line.startswith("where: purity = ") and line.count("MAC = ") == 1
    for term in ("Floquet exponent", "spectral radius", "verdict", "critical friction", "purity", "MAC", "CEA"):
        assert GLOSSARY[term]
    assert "marginal" in GLOSSARY["verdict"]


def test_progress_lines_when_not_a_terminal(monkeypatch):
    import time

    clock = iter([100.0, 102.0, 104.0, 108.0])
    monkeypatch.setattr(time, "perf_counter", lambda: next(clock))
    out = io.StringIO()  # not a terminal
    cb = progress_bar("samples", False, command="study", stream=out)
    cb(0, 4)  # start
    cb(1, 4)  # 2 s for one sample: 3 left -> about 6 s
    cb(2, 4)  # 4 s for two: 2 left -> about 4 s
    cb(4, 4)
    lines = out.getvalue().splitlines()
    assert lines == ["discsqueal study: samples 1/4 done, 2 s elapsed, about 6 s left",
                     "discsqueal study: samples 2/4 done, 4 s elapsed, about 4 s left",
                     "discsqueal study: samples 4/4 done, 8 s elapsed, finished"]


def test_progress_lines_count_only_this_runs_samples(monkeypatch):
    """A resumed study: samples from the journal do not make the estimate optimistic."""
    import time

    clock = iter([0.0, 10.0])
    monkeypatch.setattr(time, "perf_counter", lambda: next(clock))
    out = io.StringIO()
    cb = progress_bar("samples", False, stream=out)
    cb(30, 40)
    cb(31, 40)  # 10 s for one sample of this run: 9 left -> 90 s
    assert out.getvalue().splitlines() == ["discsqueal study: samples 30/40 already done (journal)",
                                           "discsqueal study: samples 31/40 done, 10 s elapsed, about 90 s left"]


def test_no_progress_when_quiet():
    assert progress_bar("samples", True) is None
