"""Oracle tests of the critical-value search (:mod:`discsqueal.analysis.critical`): scan plus ITP refinement.

Every function has a known crossing; the search must return it within
:func:`bisection_resolution` (the bound the verdict reports), never take more
than one refinement step beyond bisection's count, and take far fewer on
smooth exponents (the point of ITP: each step is a Floquet analysis, an N-mode
spectrum of 15 s in the verdict's searches).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from discsqueal.analysis.critical import ITP_SLACK, _bisections, bisection_resolution, critical_value, zero_crossing
from discsqueal.errors import ParameterError


class Counted:
    """An exponent function of (batch, k) values that counts its calls after the scan."""

    def __init__(self, f):
        self.f, self.calls = f, 0

    def __call__(self, v: np.ndarray) -> np.ndarray:
        self.calls += 1
        return self.f(v)


EXACT = np.array([0.0137, 0.0839, 0.2501, 0.5, 0.66996, 0.9123])

SMOOTH = {
    "linear": lambda v, x: 45.0 * (v - x),
    "quadratic": lambda v, x: 30.0 * (v - x) * (1.0 + (v - x)),
    "saturating": lambda v, x: 20.0 * np.tanh(8.0 * (v - x)),
    "exponential": lambda v, x: np.expm1(6.0 * (v - x)),
}


@pytest.mark.parametrize("name", sorted(SMOOTH))
@pytest.mark.parametrize("xtol", [2.5e-4, 1e-6])
def test_smooth_crossings_within_resolution_in_few_steps(name, xtol):
    f = SMOOTH[name]
    g = Counted(lambda v: f(v, EXACT[:, None]))
    crit = critical_value(g, upper=1.0, threshold=0.0, scan=11, xtol=xtol, batch=EXACT.size)
    res = bisection_resolution(1.0, 11, xtol)
    assert np.all(np.abs(crit - EXACT) <= res * (1 + 1e-9)), (crit - EXACT, res)
    steps = g.calls - 1
    n_half = _bisections(0.1, xtol)
    assert steps <= n_half + ITP_SLACK
    # bisection takes n_half steps (9 and 17 here); ITP 4-5 and 5-7 on these (measured; kappa_1 = 0.2 / cell)
    assert steps <= (5 if xtol > 1e-5 else 7), steps


def test_threshold_rows_and_sequential_scan_agree():
    thr = np.array([0.0, 0.5, 2.0])
    x = np.array([0.31, 0.57, 0.08])
    f = lambda v: 10.0 * (v - x[:, None]) + thr[:, None]  # noqa: E731 - crosses thr at x
    res = bisection_resolution(1.0, 11, 2.5e-4)
    a = critical_value(f, upper=1.0, threshold=thr, scan=11, xtol=2.5e-4, batch=3)
    b = critical_value(f, upper=1.0, threshold=thr, scan=11, xtol=2.5e-4, batch=3, sequential=True)
    assert np.all(np.abs(a - x) <= res) and np.all(np.abs(b - x) <= res)
    # k scan values per call (a pool's workers): the same result, the scan stops after the chunk of the last
    # row's first crossing (0.57 -> grid value 0.6, the 7th of 11)
    for k in (1, 2, 3, 5):
        widths = []

        def g(v, widths=widths):
            widths.append(v.shape[1])
            return f(v)

        c = critical_value(g, upper=1.0, threshold=thr, scan=11, xtol=2.5e-4, batch=3, sequential=k)
        assert np.array_equal(c, b)
        n_scan = -(-7 // k)  # calls of the scan: ceil(7 / k)
        assert widths[:n_scan] == [min(k, 11 - i * k) for i in range(n_scan)]
        assert all(w == 1 for w in widths[n_scan:])  # then one value per row and step
    with pytest.raises(ParameterError, match="sequential"):
        critical_value(f, upper=1.0, threshold=thr, scan=11, batch=3, sequential=0)


def test_discontinuous_and_non_finite_exponents_fall_back_to_bisection_bounds():
    """A jump (a mode switching branch), NaN on the stable side and inf on the unstable side: no
    interpolation is possible or meaningful, the bound and the step budget still hold."""
    x = np.array([0.123456, 0.7071])
    xtol = 2.5e-4
    res = bisection_resolution(1.0, 11, xtol)
    budget = _bisections(0.1, xtol) + ITP_SLACK
    jump = Counted(lambda v: np.where(v > x[:, None], 3.0, -50.0))
    crit = critical_value(jump, upper=1.0, scan=11, xtol=xtol, batch=2)
    assert np.all(np.abs(crit - x) <= res) and jump.calls - 1 <= budget
    wild = Counted(lambda v: np.where(v > x[:, None], np.inf, np.nan))
    crit = critical_value(wild, upper=1.0, scan=11, xtol=xtol, batch=2)
    assert np.all(np.abs(crit - x) <= res) and wild.calls - 1 <= budget


def test_no_crossing_and_unstable_at_zero():
    f = lambda v: np.stack([-1.0 - v[0], 1.0 + v[1]])  # noqa: E731
    crit = critical_value(f, upper=1.0, scan=11, xtol=1e-4, batch=2)
    assert math.isnan(crit[0]) and crit[1] == 0.0


def test_steps_never_widen_past_bisection():
    """After every step the bracket is at most what bisection would have left one step later (the ITP
    projection), on an adversarial exponent that makes regula falsi creep from one side."""
    x = 0.43
    seen = []

    def f(v):
        seen.append(float(v[0, 0]))
        d = v - x
        return np.where(d > 0, 1e-9 * d, -1e3 * np.abs(d) ** 0.25)

    crit = critical_value(f, upper=1.0, scan=11, xtol=1e-6, batch=1)
    n_half = _bisections(0.1, 1e-6)
    half = 0.5 * 0.1 / 2**n_half
    lo, hi = 0.4, 0.5  # the scan cell holding the crossing
    pts = np.array(seen[1:])
    for j, c in enumerate(pts):
        lo, hi = (lo, c) if c > x else (c, hi)
        assert hi - lo <= 2 * half * 2 ** (n_half + ITP_SLACK - j - 1) * (1 + 1e-9)
    assert pts.size <= n_half + ITP_SLACK
    assert abs(crit[0] - x) <= half


def test_bisection_baseline_is_the_earlier_search():
    """``refine="bisection"``: exactly n_half halvings and the midpoint, as before ITP; a bad name is refused."""
    from discsqueal.errors import ParameterError

    g = Counted(lambda v: 45.0 * (v - EXACT[:, None]))
    crit = critical_value(g, upper=1.0, scan=11, xtol=2.5e-4, batch=EXACT.size, refine="bisection")
    assert g.calls - 1 == _bisections(0.1, 2.5e-4)
    assert np.all(np.abs(crit - EXACT) <= bisection_resolution(1.0, 11, 2.5e-4) * (1 + 1e-9))
    with pytest.raises(ParameterError, match="refine"):
        critical_value(g, upper=1.0, refine="newton")


def _floor_search(f, floor: float, xtol: float = 2.5e-4):
    """critical_value of ``f`` above ``floor``, with every evaluated point and its (raw) exponent."""
    seen: dict[float, float] = {}

    def expo(v: np.ndarray) -> np.ndarray:
        out = f(v)
        for x, y in zip(np.ravel(v), np.ravel(out)):
            seen[float(x)] = float(y)
        return out

    return float(critical_value(expo, upper=1.0, threshold=floor, scan=11, xtol=xtol)[0]), seen


@pytest.mark.parametrize("slope", [10.0, 75.0, 650.0])
def test_zero_crossing_continues_a_floor_crossing_to_the_zero(slope):
    """A search above a floor brackets floor / slope above the zero; the continued line finds the zero: exactly
    for a linear exponent, to the curvature's (z - b)^2 term for a curved one."""
    z0, floor = 0.1017, 0.1
    c, seen = _floor_search(lambda v: slope * (v - z0), floor)
    assert c - z0 == pytest.approx(floor / slope, abs=bisection_resolution(1.0, 11, 2.5e-4))
    zc = zero_crossing(seen, c, reach=0.02)
    assert zc.low < c < zc.high and zc.slope == pytest.approx(slope, rel=1e-9)
    assert zc.zero == pytest.approx(z0, abs=1e-12)
    curv = 40.0  # exponent'' (1/s): the line's error is curv (b - z)^2 / (2 slope) at most
    c, seen = _floor_search(lambda v: slope * (v - z0) + 0.5 * curv * (v - z0) ** 2, floor)
    zc = zero_crossing(seen, c, reach=0.02)
    assert abs(zc.zero - z0) <= curv * (zc.high - z0) ** 2 / slope
    assert abs(zc.zero - z0) < 0.05 * (c - z0)  # at least 20x closer than the floor's crossing


def test_zero_crossing_refuses_what_a_line_cannot_continue():
    """None: no point on a side, a flat or falling exponent, a zero beyond the reach or below a point already
    stable, a crossing at 0 or NaN."""
    pts = {0.0: -1.0, 0.1: 0.05, 0.2: 0.2}
    assert zero_crossing(pts, 0.15, reach=0.2).zero == pytest.approx(0.1 - 0.05 / 1.5)
    assert zero_crossing(pts, 0.15, reach=0.001) is None  # 0.033 below the bracket
    assert zero_crossing({0.0: -1.0, 0.1: 0.5, 0.2: 0.6}, 0.15, reach=1.0) is None  # the line's zero -4.9 < 0
    assert zero_crossing({0.1: 0.3, 0.2: 0.2}, 0.15, reach=1.0) is None  # falling
    assert zero_crossing({0.1: 0.2, 0.2: 0.2}, 0.15, reach=1.0) is None  # flat
    assert zero_crossing({0.1: -0.2, 0.2: -0.1}, 0.15, reach=1.0) is None  # not positive at the upper end
    assert zero_crossing({0.1: 0.05}, 0.15, reach=1.0) is None
    assert zero_crossing(pts, 0.0, reach=1.0) is None and zero_crossing(pts, math.nan, reach=1.0) is None
    assert zero_crossing({0.1: -0.1, 0.2: 0.1}, 0.15, reach=0.0).zero == pytest.approx(0.15)  # inside the bracket
