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


@pytest.mark.slow
def test_thick_disc_verdicts():
    """Kirchhoff and Mindlin side by side (coarse): frequencies, splits, the FE-vs-analytic check of each theory."""
    ns = run("thick_disc_verdicts.py")
    assert ns["HEADLINE"] == pytest.approx(4052.4 / 4628.7, abs=2e-3)  # n = 4: Bessel Mindlin / Kirchhoff
    res = ns["RESULTS"]
    for (name, theory), r in res.items():
        assert r.plate_theory == theory and r.summary()["plate_theory"] == theory
        # the one-line warning on Kirchhoff runs of the 28 mm disc only
        assert any("Mindlin frequencies" in n for n in r.notes) == (theory == "kirchhoff")
        v = {(d.n, d.m): d for d in r.verdicts}
        # plain disc: FE-backed 2x2 = analytic 2x2 of the same theory (no split)
        if name == "plain.toml":
            assert v[(4, 0)].critical_friction == pytest.approx(v[(4, 0)].analytic_critical_friction, abs=3e-3)
            assert all(d.split_percent < 1e-6 for d in r.verdicts)
        else:  # the 5-fold pattern splits n = 5 only
            assert v[(5, 0)].split_percent > 1e-3 and v[(4, 0)].split_percent < 1e-6
    k = {(d.n, d.m): d for d in res[("plain.toml", "kirchhoff")].verdicts}
    m = {(d.n, d.m): d for d in res[("plain.toml", "mindlin")].verdicts}
    # lower frequencies, and the thick plate needs more friction to squeal at n = 4 (coarse: 0.314 vs 0.367)
    assert m[(4, 0)].critical_friction > k[(4, 0)].critical_friction + 0.03
    assert ns["markdown"](res).count("\n") > 10
