"""Stability maps and boundaries: vectorised grid == pointwise, root finding == scan."""

import math

import numpy as np
import pytest

from discsqueal.errors import ParameterError
from discsqueal.floquet import floquet_analysis
from discsqueal.analysis.maps import critical_boundary, stability_map
from discsqueal.floquet import FloquetSettings
from discsqueal.parameters import seo_kang_2025
from discsqueal.reduced.doublet import doublet_system
from discsqueal.reduced.readings import DERIVED, PAPER

SYSTEM = seo_kang_2025()
FAST = FloquetSettings(steps=360)


def test_map_equals_pointwise_analysis():
    sp = np.array([0.0, 0.3, 0.8])
    mu = np.array([0.2, 0.6])
    m = stability_map(SYSTEM, 5, ("split", sp), ("friction", mu), readings=PAPER, settings=FAST)
    assert m.exponent.shape == (2, 3)
    for i, u in enumerate(mu):
        for j, e in enumerate(sp):
            ps = doublet_system(SYSTEM, 5, e, readings=PAPER, friction=u)
            ref = floquet_analysis(ps, FloquetSettings(steps=360, over="minimal")).floquet_exponent
            assert m.exponent[i, j] == pytest.approx(float(ref), rel=1e-10, abs=1e-10)


def test_angle_and_stiffness_maps_match_pointwise():
    m = stability_map(SYSTEM, 4, ("split", [0.1, 0.5]), ("angle", [30.0, 50.0]), readings=DERIVED, settings=FAST)
    ps = doublet_system(SYSTEM.with_contact(angle=math.radians(50.0)), 4, 0.1, readings=DERIVED)
    assert m.exponent[1, 0] == pytest.approx(float(floquet_analysis(ps, FloquetSettings(steps=360, over="minimal")).floquet_exponent), rel=1e-10)
    k = stability_map(SYSTEM, 4, ("stiffness", [1e10, 5e10]), ("split", [0.2]), readings=DERIVED, settings=FAST)
    ps = doublet_system(SYSTEM, 4, 0.2, readings=DERIVED, stiffness=5e10)
    assert k.exponent[0, 1] == pytest.approx(float(floquet_analysis(ps, FloquetSettings(steps=360, over="minimal")).floquet_exponent), rel=1e-10)


def test_boundary_is_a_root_of_the_exponent():
    sp = np.array([0.0, 0.4, 0.7])
    b = critical_boundary(SYSTEM, 4, sp, readings=PAPER, settings=FAST, scan=11, xtol=1e-7)
    assert np.all(np.isfinite(b.critical))
    for e, mc in zip(sp, b.critical):
        below = doublet_system(SYSTEM, 4, e, readings=PAPER, friction=mc - 1e-4)
        above = doublet_system(SYSTEM, 4, e, readings=PAPER, friction=mc + 1e-4)
        assert floquet_analysis(below.with_(form="symmetric"), FloquetSettings(steps=360, over="minimal")).floquet_exponent < 0
        assert floquet_analysis(above.with_(form="symmetric"), FloquetSettings(steps=360, over="minimal")).floquet_exponent > 0


def test_paper_readings_put_the_minimum_at_a_nonzero_split():
    """Fig. 4 (paper readings): the minimum critical mu of n = 4 is near 0.7 %, not at zero split."""
    b = critical_boundary(SYSTEM, 4, np.linspace(0, 1, 21), readings=PAPER, settings=FAST, scan=11, xtol=1e-4)
    s, mc = b.minimum()
    assert 0.5 <= s <= 0.8
    assert mc < b.critical[0]


def test_conservative_points_are_not_unstable():
    """mu = 0 is conservative: round-off exponents (~1e-13 1/s) must not read as instability."""
    m = stability_map(SYSTEM, 6, ("split", [0.0, 0.5]), ("friction", [0.0]), readings=PAPER, settings=FAST)
    assert not m.unstable.any()
    assert np.all(np.abs(m.exponent) < 1e-9)


def test_map_validation():
    with pytest.raises(ParameterError, match="x axis"):
        stability_map(SYSTEM, 4, ("thickness", [1.0]), ("friction", [0.1]))
    with pytest.raises(ParameterError, match="speed values"):
        stability_map(SYSTEM, 4, ("speed", [0.0, 1.0]), ("friction", [0.1]))
    with pytest.raises(ParameterError, match="y axis"):
        stability_map(SYSTEM, 4, ("split", [1.0]), ("split", [0.1]))
    with pytest.raises(ParameterError, match="angle values"):
        stability_map(SYSTEM, 4, ("split", [0.1]), ("angle", [0.0, 400.0]))
    with pytest.raises(ParameterError, match="steps"):
        FloquetSettings(steps=0)


def test_map_to_xarray_roundtrip(tmp_path):
    import xarray as xr

    from discsqueal.output import write_netcdf

    m = stability_map(SYSTEM, 5, ("split", [0.0, 0.5]), ("friction", [0.1, 0.4, 0.9]), settings=FAST)
    p = write_netcdf(tmp_path / "m.nc", m.to_xarray())
    ds = xr.load_dataset(p)
    assert ds["floquet_exponent"].shape == (3, 2)
    assert ds["floquet_exponent"].attrs["units"] == "1/s"
    assert np.allclose(ds["floquet_exponent"].values, m.exponent)
    assert ds.attrs["readings_name"] == "derived"


def test_speed_axis_rebuilds_the_model_per_value():
    """A speed axis (a quantity that changes the model, not only its coefficients) equals per-point runs."""
    from discsqueal import Operation

    speeds, mus = [1.5, 3.0], [0.2, 0.6]
    m = stability_map(SYSTEM, 5, ("speed", speeds), ("friction", mus), settings=FAST, error_estimate=False)
    for i, mu in enumerate(mus):
        for j, om in enumerate(speeds):
            ps = doublet_system(SYSTEM.with_(operation=Operation(speed=om)), 5, 0.0, friction=mu)
            assert m.exponent[i, j] == pytest.approx(float(floquet_analysis(ps, FAST).floquet_exponent), rel=1e-12)
