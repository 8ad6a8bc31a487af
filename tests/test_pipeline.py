"""End-to-end pipeline: geometry -> FE -> doublets -> reduced models -> Floquet verdicts."""

import json
import math

import numpy as np
import pytest

from discsqueal.files.conditions import parse_conditions
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings
from discsqueal.files.toml import decode as _decode
from discsqueal.parameters import seo_kang_disc
from discsqueal.analysis.fe import geometry_key
from discsqueal.analysis.pipeline import analyse, fe_stage
from discsqueal.floquet import verdict as classify

COARSE = MeshSettings(size=0.03, boundary_size=0.006)
GEOM = DiscGeometry(disc=seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=5, hole_radius=0.006, pitch_radius=0.045),),
                    name="five bolt (test)")
CONDITIONS = parse_conditions(_decode("""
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
band_hz = [4000, 8000]
ladder = [1.0, 1.15, 1.3]
tolerance = 0.05
""", "test"), "test")


@pytest.fixture(scope="module")
def result():
    return analyse(GEOM, CONDITIONS, mesh_settings=COARSE, plate_theory="kirchhoff")  # pinned Kirchhoff numbers


def test_verdicts_for_the_band(result):
    assert [(v.n, v.m) for v in result.verdicts] == [(1, 1), (4, 0), (5, 0)]
    v5 = next(v for v in result.verdicts if v.n == 5)
    # the 5-fold pattern splits n = 5 (a few 1e-3 %), its first-order estimate agrees within 25 %
    assert 2e-3 < v5.split_percent < 6e-3
    assert v5.split_estimate_percent == pytest.approx(v5.split_percent, rel=0.25)
    v4 = next(v for v in result.verdicts if v.n == 4)
    assert v4.split_percent < 1e-5  # forbidden by the selection rule
    # FE-backed and analytic (split imposed) models agree for these near-axisymmetric modes
    assert v4.floquet_exponent == pytest.approx(v4.analytic_floquet_exponent, rel=1e-2)  # coarse test mesh
    assert v4.critical_friction == pytest.approx(v4.analytic_critical_friction, abs=2e-3)
    assert v4.verdict == "unstable"


def test_diagnostics_present_and_small(result):
    for v in result.verdicts:
        assert np.isfinite(v.exponent_error) and v.exponent_error < 0.05 * max(1.0, abs(v.floquet_exponent))
        assert np.isfinite(v.frequency_error_hz) and v.frequency_error_hz < 1e-3 * v.f_low_hz
        assert np.isfinite(v.split_error_percent)
        assert v.verdict in ("stable", "unstable", "marginal")


def test_verdict_from_the_mode_count_ladder(result):
    v = result.verdict
    assert v is not None and v.model == "n-mode"
    assert [s.modes for s in v.ladder][0] == 2 and all(a < b for a, b in zip([s.modes for s in v.ladder][1:],
                                                                              [s.modes for s in v.ladder][2:]))
    # every rung judges every doublet in the band
    assert all({(d.n, d.m) for d in s.doublets} == {(1, 1), (4, 0), (5, 0)} for s in v.ladder)
    assert v.modes == v.ladder[-1].modes and v.converged == (v.change <= v.tolerance)
    # the 2x2 rung is the per-doublet 2x2 column
    for d in result.verdicts:
        assert v.ladder[0].of(d.n, d.m).critical_friction == pytest.approx(d.critical_friction, abs=2e-3, nan_ok=True)
        assert d.n_mode_floquet_exponent == v.final.of(d.n, d.m).floquet_exponent
    # n = 5 squeals at mu = 0.5 in the N-mode model, n = 4 does not (the low modes stabilise it)
    assert v.squeals and v.unstable[0].driver == "n=5,m=0"
    u = v.unstable[0]
    assert 6900 < u.frequency_hz < 7400 and u.growth_rate_per_s > 0 and u.damping_ratio < 0
    assert u.participation["n=5,m=0"] == max(u.participation.values())
    assert result.statement.startswith("squeals: n = 5, m = 0 doublet")
    v4 = v.final.of(4, 0)
    assert v4.floquet_exponent < 0 < next(d.floquet_exponent for d in result.verdicts if d.n == 4)
    assert any("n = 4, m = 0" in note and "2x2 model says unstable" in note for note in result.notes)
    # the final rung's critical frictions carry their error bound, at least the search's bracket; the JSON too
    for d in v.final.doublets:
        assert (math.isnan(d.critical_friction) and math.isnan(d.critical_friction_error)) or \
            d.critical_friction_error >= v.resolution
    assert v.to_dict()["critical_friction_error"] == v.governing.critical_friction_error


def test_summary_and_netcdf(result, tmp_path):
    import xarray as xr

    from discsqueal.output import write_netcdf

    s = json.loads(json.dumps(result.summary()))
    assert {"verdict", "modes", "doublets", "timings_s"} <= set(s)
    assert list(s)[0] == "verdict" and s["verdict"]["squeals"] is True
    ds = xr.load_dataset(write_netcdf(tmp_path / "r.nc", result.to_xarray()))
    assert ds.sizes["doublet"] == 3 and ds["floquet_exponent"].attrs["units"] == "1/s"
    assert list(ds["verdict"].values) == [v.verdict for v in result.verdicts]
    assert ds.attrs["friction"] == 0.5
    assert ds.attrs["statement"] == result.statement and ds["ladder_modes"].size == len(result.verdict.ladder)


def test_fe_stage_is_deterministic_and_keyed():
    a = fe_stage(GEOM, mesh_settings=COARSE, band_hz=(4000.0, 8000.0))
    b = fe_stage(GEOM, mesh_settings=COARSE, band_hz=(4000.0, 8000.0))
    assert np.array_equal(a.fe_modes.omega, b.fe_modes.omega)
    # keyed by what the FE solve depends on: the solve band runs from 0 Hz to 1.03 x the top of the analysis band
    assert a.key == b.key == geometry_key(GEOM, COARSE, (0.0, 8000.0 * 1.03), "argyris")
    other = GEOM.with_(bolt_patterns=(BoltHolePattern(count=5, hole_radius=0.006, pitch_radius=0.046),))
    assert geometry_key(other, COARSE, (0.0, 8000.0 * 1.03), "argyris") != a.key


@pytest.mark.parametrize("x, err, thr, want", [(5.0, 0.1, 1e-5, "unstable"), (-5.0, 0.1, 1e-5, "stable"),
                                               (0.05, 0.1, 1e-5, "marginal"), (-1e-7, math.nan, 1e-5, "marginal")])
def test_classify(x, err, thr, want):
    assert classify(x, err, thr) == want
