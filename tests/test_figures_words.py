"""Figures that answer the question: labels n first with Hz, a legend for every colour, floor lines, heatmaps,
significance bands, and the report's evidence sections, on hand-built results (the inputs are the oracle)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from discsqueal.analysis.conditions import AnalysisSettings  # noqa: E402
from discsqueal.analysis.pipeline import AnalysisResult, DoubletVerdict  # noqa: E402
from discsqueal.analysis.verdict import LadderStep, RungDoublet, SquealVerdict, UnstableMode  # noqa: E402
from discsqueal.meshes.geometry import BoltHolePattern, DiscGeometry, PointMass  # noqa: E402
from discsqueal.parameters import seo_kang_2025  # noqa: E402
from discsqueal.plotting import (plot_ladder, plot_study_heatmaps, plot_study_sensitivity, plot_verdicts,  # noqa: E402
                                 spearman_band, sweep_axes)
from discsqueal.study.report import DoubletStatistics, StudyReport  # noqa: E402

NAN = float("nan")


def _doublet(n, f, split, expo, verdict, crit, nm_crit):
    return DoubletVerdict(n=n, m=0, f_low_hz=f, f_high_hz=f * (1 + split / 100), split_percent=split, orientation_deg=0.0,
                          split_estimate_percent=split * 1.1, floquet_exponent=expo, damping_ratio=-expo / (2 * math.pi * f),
                          critical_friction=crit, analytic_floquet_exponent=expo * 0.9, analytic_critical_friction=crit,
                          n_mode_floquet_exponent=expo * 1.2, exponent_error=0.01, verdict=verdict, frequency_error_hz=0.5,
                          split_error_percent=1e-4, n_mode_critical_friction=nm_crit, cea_max_real=expo)


@pytest.fixture()
def result():
    system = seo_kang_2025()
    ladder = (LadderStep(2, NAN, 0.42, 3.0, (RungDoublet(4, 0, 0.42, 3.0), RungDoublet(5, 0, NAN, -1.0))),
              LadderStep(12, 7130.0, 0.31, 9.0, (RungDoublet(4, 0, 0.31, 9.0), RungDoublet(5, 0, NAN, -0.5))))
    um = UnstableMode(4, 0, 4626.1, 9.0, -3.1e-4, 0.31, {"n=4,m=0": 0.93, "n=1,m=0": 0.05})
    v = SquealVerdict(squeals=True, modes=12, converged=False, tolerance=0.01, change=0.26, ladder=ladder, unstable=(um,),
                      friction=0.5, friction_max=1.0, band_hz=(4000.0, 7130.0))
    vs = (_doublet(4, 4625.7, 1e-8, 9.0, "unstable", 0.31, 0.31), _doublet(5, 7087.9, 0.0037, -1.0, "stable", NAN, NAN))
    st = AnalysisSettings(band_hz=(4000.0, 7130.0))
    return AnalysisResult(name="hand-built", system=system, settings=st, frequencies_hz=np.array([4625.7, 4625.7]),
                          mode_n=np.array([4, 4]), mode_m=np.array([0, 0]), verdicts=vs, verdict=v, dofs=100)


def _legend_texts(ax):
    leg = ax.get_legend()
    return [t.get_text() for t in leg.get_texts()] if leg is not None else []


def test_verdict_figure_labels_legends_floor_nmode_and_critical_friction(result):
    ax0, ax1, ax2 = plot_verdicts(result)
    ticks = [t.get_text() for t in ax2.get_xticklabels()]
    assert ticks == ["n = 4, m = 0\n4626 Hz", "n = 5, m = 0\n7088 Hz"]
    split_leg = _legend_texts(ax0)
    assert any(t.startswith("numerical floor 1e-05 %") for t in split_leg)
    assert ax0.get_yscale() == "log"  # not symlog: 0, 1e-4 and 1e-3 no longer side by side
    assert set(_legend_texts(ax1)) == {"FE 2x2 model: stable", "FE 2x2 model: unstable", "paper model, FE split",
                                       "N-mode model (the verdict)"}
    crit_leg = _legend_texts(ax2)
    assert "N-mode model" in crit_leg and "operating friction 0.5" in crit_leg and "hatched: stable up to 1" in crit_leg
    # the N-mode bar of n = 4 stands at its critical friction, the stable n = 5 at the search limit (hatched)
    heights = sorted(round(p.get_height(), 6) for p in ax2.patches if np.isfinite(p.get_height()))
    assert 0.31 in heights and heights.count(1.0) == 3
    plt.close(ax0.figure)


def test_ladder_figure_names_stable_everywhere_curves(result):
    ax = plot_ladder(result.verdict)
    texts = _legend_texts(ax)
    assert "n = 4, m = 0" in texts and "n = 5, m = 0: stable up to 1 on every rung" in texts
    line = next(l for l in ax.get_lines() if l.get_label() == "n = 4, m = 0")
    assert list(line.get_xdata()) == [2, 12] and list(line.get_ydata()) == [0.42, 0.31]
    plt.close(ax.figure)


def test_report_of_a_verdict_shows_ladder_unstable_modes_and_words(result, tmp_path):
    from discsqueal.report import analysis_report

    geo = DiscGeometry(disc=result.system.disc, bolt_patterns=(BoltHolePattern(count=5, hole_radius=0.006, pitch_radius=0.045),),
                       point_masses=(PointMass.polar(0.14, 1.0, 0.012),), name="hand-built")
    html = analysis_report(result, geo)
    v = html.index('class="verdict squeals"')
    assert "squeals: n = 4, m = 0 doublet, 4.63 kHz, growth +9 1/s, critical friction 0.310" in html[v:v + 400]
    assert "NOT converged: last change 26.0 %" in html[v:v + 400]
    # the ladder: the 2x2 rung named in words, the stable doublet as "none up to 1 (stable)"
    assert "<td>0</td><td>2</td><td>each doublet&#39;s 2x2 model</td><td>0.420</td>" in html
    assert "n = 5, m = 0: none up to 1 (stable)" in html
    assert "<td class=\"l\">n = 4, m = 0</td><td>4626.1</td><td>+9</td>" in html
    assert "n=4,m=0 93.0 %" in html
    for term in ("purity", "MAC", "spectral radius", "marginal"):
        assert term in html


def _stat(g, n, p, rhos=()):
    return DoubletStatistics(grid_point=g, n=n, m=0, valid=32, unstable=int(32 * p), probability=p, ci_low=max(0, p - 0.1),
                             ci_high=min(1, p + 0.1), split_mean=0.0, split_sd=0.0, split_quantiles=(0, 0, 0),
                             exponent_mean=0.0, exponent_sd=0.0, exponent_quantiles=(-1, 0, 1), sensitivity=tuple(rhos))


def _report(grid, stats):
    return StudyReport(name="s", grid=tuple(grid), doublets=((4, 0), (5, 0)), statistics=tuple(stats), samples=32 * len(grid),
                       failed=0, errors=(), confidence=0.95, interval="wilson", variables=("friction", "pattern0.hole0.dr_mm"))


def test_heatmap_per_doublet_of_a_2d_sweep():
    grid = [{"friction": f, "angle": a} for f in (0.3, 0.5) for a in (30.0, 40.0, 50.0)]
    stats = [_stat(g, n, p) for g in range(6) for n, p in ((4, g / 10), (5, 1 - g / 10))]
    rep = _report(grid, stats)
    assert sweep_axes(rep) == ["friction", "angle"]
    axes = plot_study_heatmaps(rep)
    assert len(axes) == 2 and axes[0].get_title() == "n = 4, m = 0"
    Z = axes[0].collections[0].get_array().reshape(3, 2)  # rows: angle, columns: friction
    expect = np.array([[g / 10 for g in (0, 3)], [g / 10 for g in (1, 4)], [g / 10 for g in (2, 5)]])
    np.testing.assert_allclose(Z, expect)
    plt.close(axes[0].figure)


def test_sensitivity_band_is_the_no_correlation_interval():
    assert spearman_band(32) == pytest.approx(1.959964 / math.sqrt(31), rel=1e-6)
    rep = _report([{}], [_stat(0, 4, 0.5, [("friction", 0.8), ("pattern0.hole0.dr_mm", 0.1)]), _stat(0, 5, 0.1)])
    ax = plot_study_sensitivity(rep, 0)
    band = ax.patches[0]
    assert band.get_x() == pytest.approx(-spearman_band(32)) and band.get_width() == pytest.approx(2 * spearman_band(32))
    assert "not significant" in _legend_texts(ax)[2]
    names = [t.get_text() for t in ax.get_yticklabels()]
    assert names == ["bolt hole 0: radial position error [mm]", r"friction coefficient $\mu$"]  # in words, not by index
    plt.close(ax.figure)
