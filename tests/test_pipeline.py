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
""", "test"), "test")


@pytest.fixture(scope="module")
def result():
    return analyse(GEOM, CONDITIONS, mesh_settings=COARSE)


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


def test_n_mode_exponents(result):
    assert np.isfinite(result.n_mode_exponent)
    assert result.n_mode_dominant.startswith("n=")
    share = result.n_mode_participation
    assert share[result.n_mode_dominant] == max(share.values()) and 0.99 < sum(share.values()) <= 1.0 + 1e-9
    assert all(np.isfinite(v.n_mode_floquet_exponent) for v in result.verdicts)


def test_summary_and_netcdf(result, tmp_path):
    import xarray as xr

    from discsqueal.output import write_netcdf

    s = json.loads(json.dumps(result.summary()))
    assert {"modes", "doublets", "n_mode", "timings_s"} <= set(s)
    ds = xr.load_dataset(write_netcdf(tmp_path / "r.nc", result.to_xarray()))
    assert ds.sizes["doublet"] == 3 and ds["floquet_exponent"].attrs["units"] == "1/s"
    assert list(ds["verdict"].values) == [v.verdict for v in result.verdicts]
    assert ds.attrs["friction"] == 0.5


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
