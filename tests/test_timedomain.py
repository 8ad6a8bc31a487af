"""Time-domain check: integrated free responses grow at the Floquet exponent.

Reference exponents: magnus4, 5760 steps per revolution over the minimal
period, exact state form (converged to ~1e-5 1/s on these points).
Tolerance: 2 % of the exponent or 0.05 1/s, whichever is larger; the sign must
agree at the near-boundary points mu_crit -/+ delta.
"""

import math

import numpy as np
import pytest
import scipy.linalg

from discsqueal.errors import ParameterError
from discsqueal.floquet import floquet_analysis
from discsqueal.analysis.maps import critical_boundary
from discsqueal.floquet import FloquetSettings
from discsqueal.floquet.timedomain import growth_rate, simulate
from discsqueal.parameters import seo_kang_2025
from discsqueal.reduced.doublet import doublet_system
from discsqueal.reduced.periodic import PeriodicSystem, constant_system
from discsqueal.reduced.readings import DERIVED, PAPER

SYSTEM = seo_kang_2025()
REF = FloquetSettings(steps=5760, method="magnus4")


def reference(ps):
    return floquet_analysis(ps, FloquetSettings(steps=REF.steps, method="magnus4", over="minimal")).floquet_exponent


def test_constant_coefficients_match_expm():
    K = np.array([[4.0, 0.3], [0.1, 9.0]])
    C = np.array([[0.2, -0.1], [0.3, -0.05]])
    sys = constant_system(K, C, 1.0, frequency_scale=2.0)
    q0, v0 = np.array([1.0, -0.5]), np.array([0.2, 0.7])
    r = simulate(sys, q0, v0, 3.0, samples_per_period=4)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-K, -C]])
    for tj, q, v in zip(r.t, r.q, r.qdot):
        ref = scipy.linalg.expm(A * tj) @ np.concatenate([q0, v0])
        assert np.allclose(np.concatenate([q, v]), ref, rtol=1e-8, atol=1e-9)
    assert r.t[-1] == pytest.approx(3.0)


def test_mathieu_growth_rate_and_solve_ivp_method():
    """x'' + (a - 2q cos 2t) x = 0 inside the first tongue: growth at the Floquet exponent."""
    sys = PeriodicSystem(period=math.pi, harmonics=np.array([0, 1]), K_cos=np.array([[[1.0]], [[-1.2]]]),
                         K_sin=np.zeros((2, 1, 1)), C_cos=np.zeros((2, 1, 1)), C_sin=np.zeros((2, 1, 1)))
    fl = floquet_analysis(sys, FloquetSettings(steps=400, method="magnus4", over="revolution")).floquet_exponent
    assert fl > 0.2
    for method in ("dop853", "DOP853"):
        g = growth_rate(sys, periods=12, discard=4, seed=1, rtol=1e-10, method=method)
        assert g.rate == pytest.approx(float(fl), rel=2e-3)


# (readings, n, split, offsets of mu from mu_crit, far points, periods, discard)
CASES = [
    (PAPER, 4, 0.7, 0.01, (0.8,), 5, 2),
    (PAPER, 7, 0.0, 0.003, (0.15, 0.8), 4, 1),
    (DERIVED, 5, 0.2, 0.003, (0.1, 0.8), 4, 1),
    (DERIVED, 6, 0.0, 0.002, (), 3, 1),
]


@pytest.mark.parametrize("readings,n,split,delta,far,periods,discard", CASES,
                         ids=[f"{c[0].name}-n{c[1]}-eps{c[2]}" for c in CASES])
def test_growth_rate_equals_floquet_exponent(readings, n, split, delta, far, periods, discard):
    mc = float(critical_boundary(SYSTEM, n, [split], readings=readings, settings=REF, scan=21, xtol=1e-7).critical[0])
    assert np.isfinite(mc)
    mu = np.array([mc - delta, mc + delta, *far])
    ps = doublet_system(SYSTEM, n, split, readings=readings, friction=mu)
    fl = reference(ps)
    g = growth_rate(ps, periods=periods, discard=discard, seed=n)
    tol = np.maximum(0.02 * np.abs(fl), 0.05)
    assert np.all(np.abs(g.rate - fl) <= tol), (mu, fl, g.rate)
    # near the boundary the verdicts agree, and so does every single initial condition
    assert fl[0] < 0 < fl[1]
    assert g.rate[0] < 0 < g.rate[1]
    assert np.all(g.rates[0] < 0) and np.all(g.rates[1] > 0)


def test_bad_arguments_raise_parameter_error():
    ps = doublet_system(SYSTEM, 4, 0.3)
    with pytest.raises(ParameterError, match="revolutions"):
        simulate(ps, np.zeros(2), np.zeros(2), 0.0)
    with pytest.raises(ParameterError, match="q0"):
        simulate(ps, np.zeros(3), np.zeros(2), 0.1)
    with pytest.raises(ParameterError, match="method"):
        simulate(ps, np.ones(2), np.zeros(2), 0.01, method="euler")
    with pytest.raises(ParameterError, match="periods"):
        growth_rate(ps, periods=2, discard=1)
    with pytest.raises(ParameterError, match="n_initial"):
        growth_rate(ps, n_initial=0)
    with pytest.raises(ParameterError, match="system"):
        growth_rate(None)
