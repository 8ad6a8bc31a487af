"""Every example runs (module level, as the test suite's habit from scikit-fem) with one headline number asserted."""

import runpy
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name: str) -> dict:
    return runpy.run_path(str(EXAMPLES / name), run_name="example")


@pytest.mark.slow
def test_readings_study():
    ns = run("readings_study.py")
    assert 0.6 <= ns["HEADLINE"] <= 0.75  # paper readings: n = 4 minimum near 0.7 % (paper's Fig. 4)
    assert ns["RESULTS"]["derived"][4][0] == 0.0  # derived model: minimum at zero split


@pytest.mark.slow
def test_analyse_asymmetric_disc():
    ns = run("analyse_asymmetric_disc.py")
    assert 0.10 < ns["HEADLINE"] < 0.20  # 8 ring holes split n = 4 by ~0.15 % (coarse mesh)
    others = [v for v in ns["result"].verdicts if v.n in (5, 6, 7)]
    assert all(v.split_percent < 1e-3 for v in others)  # forbidden by the 8-fold selection rule


@pytest.mark.slow
def test_parameter_study():
    ns = run("parameter_study.py")
    assert ns["HEADLINE"] == pytest.approx(0.292, abs=0.005)
    crit = ns["critical"]
    assert crit[3] < crit[2] and crit[3] < crit[4]  # the 45 deg pad is the most squeal-prone of the span sweep


def test_reproduction_checks():
    ns = run("reproduction_checks.py")
    assert ns["HEADLINE"] == 1  # of the paper's four "unstable" Fig. 3 cases only n = 4 is unstable at 8 bar
    assert [round(x, 2) for x in ns["LOG_RHO"]] == [1.87, -0.11, -3.41, -2.23]
