"""Headlines of the N-mode and split-comparison examples (module level, coarse versions)."""

import runpy
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name: str) -> dict:
    return runpy.run_path(str(EXAMPLES / name), run_name="example")


@pytest.mark.slow
def test_truncation_study():
    ns = run("truncation_study.py")
    assert ns["TWO_MODE"] == pytest.approx(0.300, abs=3e-3)  # the 2x2 n = 4 doublet, derived readings
    assert ns["HEADLINE"] == pytest.approx(0.457, abs=5e-3)  # 11 modes: the truncation raises mu_cr by half


@pytest.mark.slow
def test_compare_splits():
    ns = run("compare_splits.py")
    assert ns["HEADLINE"] == pytest.approx(0.319, abs=5e-3)  # FE 2x2, 8 ring holes R 8 mm, coarse mesh, default disc damping ratio 2e-4 (CI measured 0.3191)
    ring, mass = ns["coarse_rows"]
    assert 0.12 < ring.fe_split_percent < 0.16
    assert mass.fe_split_percent == pytest.approx(mass.estimate_percent, rel=0.1)  # point mass: first order is exact
