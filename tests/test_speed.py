"""Speed sweep (analysis.speed): the model at another speed, and the 1/Omega friction damping."""

import math

import numpy as np
import pytest

from discsqueal.analysis.speed import speed_sweep
from discsqueal.errors import ParameterError
from discsqueal.floquet.result import floquet_analysis
from discsqueal.floquet.settings import FloquetSettings
from discsqueal.parameters import Operation, seo_kang_2025
from discsqueal.reduced.doublet import doublet_reduced_model, radial_integrals
from discsqueal.reduced.model import periodic_system
from discsqueal.reduced.readings import DERIVED, PAPER

FS = FloquetSettings(steps=720)


@pytest.mark.parametrize("readings", [DERIVED, PAPER], ids=["derived", "paper"])
def test_with_speed_equals_a_model_built_at_that_speed(readings):
    sysm = seo_kang_2025()
    model = doublet_reduced_model(sysm, 5)
    for speed in (1.0, 12.0):
        a = periodic_system(model.with_speed(speed), readings=readings)
        b = periodic_system(doublet_reduced_model(sysm.with_(operation=Operation(speed=speed)), 5), readings=readings)
        t = np.linspace(0, a.period, 5)
        assert a.period == pytest.approx(b.period, rel=1e-15)
        assert np.allclose(a.K(t), b.K(t), rtol=1e-13, atol=0) and np.allclose(a.C(t), b.C(t), rtol=1e-13, atol=1e-12)


def test_friction_damping_falls_as_one_over_speed():
    """k_c = 0, no p_o stiffness (no follower force): exponents -(mu p_o / Omega) R_R theta_c / 4.

    First-order averaging of the damping R_R S_1(t), whose anisotropy turns at 2 n Omega: the error
    falls as (c / 2 n Omega)^2 (6e-5 at 3 rad/s, 2e-9 at 90 rad/s).
    """
    sysm = seo_kang_2025(stiffness=0.0)
    model = doublet_reduced_model(sysm, 5)
    speeds = np.array([3.0, 9.0, 30.0, 90.0])
    sw = speed_sweep(model, speeds, settings=FS, readings=DERIVED.with_(po_stiffness="none"))
    c = sysm.contact
    RR = radial_integrals(model.shapes.modes[0], c).RR
    ref = -c.friction * c.pre_stress * RR * c.angle / 4 / speeds
    assert np.allclose(sw.floquet_exponent, ref, rtol=1e-4)
    assert np.allclose(sw.speeds_rpm, speeds * 30 / math.pi)
    assert not sw.unstable.any()


def test_sweep_matches_pointwise_and_finds_the_critical_friction():
    sysm = seo_kang_2025()
    model = doublet_reduced_model(sysm, 5)
    sw = speed_sweep(model, [3.0, 30.0], settings=FS, critical=True, friction_max=1.0, xtol=1e-3)
    e = floquet_analysis(periodic_system(model.with_speed(30.0)), FS).floquet_exponent
    assert sw.floquet_exponent[1] == pytest.approx(e, rel=1e-12)
    # less friction damping at the higher speed: squeal sets in at a lower friction
    assert sw.critical_friction[1] < sw.critical_friction[0]
    assert sw.floquet_exponent[1] > sw.floquet_exponent[0]
    with pytest.raises(ParameterError, match="speeds"):
        speed_sweep(model, [3.0, -1.0])
