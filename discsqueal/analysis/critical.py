r"""The one critical-value search: bracketing scan plus ITP bracket refinement.

.. math::

    p_{cr} = \min\{p \in [0, p_{max}] :\ \sigma(p) > \tau\}

for the largest Floquet exponent :math:`\sigma` (of a doublet, or of the
Floquet modes dominated by one group of an N-mode model) and the round-off
threshold :math:`\tau`.  Every critical friction or stiffness of the package
comes from :func:`critical_value`.

The scan brackets the crossing in one cell; the cell is then narrowed by the
ITP method (interpolate, truncate, project: Oliveira & Takahashi, ACM TOMS 47,
2021) instead of plain bisection.  Each step evaluates a point between the
regula-falsi point of the bracket's two exponents and its midpoint, projected
so close to the midpoint that the bracket is never wider than bisection's
would be one step later.  So the final bracket is the bisection's (the error
bound :func:`bisection_resolution` is unchanged) after at most one step more
than bisection, and after far fewer on an exponent that is smooth in the
parameter (4-5 instead of 9 at the verdict's tolerance: ``tests/test_critical.py``,
``benchmarks/bench_critical_search.py``).  Each step is one Floquet analysis, a full N-mode
spectrum in the verdict's searches.

A search that counts a point as unstable only above a noise floor (the
time-stepped N-mode spectra: 0.1 1/s) brackets the floor's crossing, which
lies floor / slope above the exponent's zero; :func:`zero_crossing` continues
the line through the final bracket's two exponents to its zero.
"""

from __future__ import annotations

import math
from typing import Callable, Mapping, NamedTuple

import numpy as np

from ..errors import check_choice, check_int, check_positive

__all__ = ["ITP_SLACK", "ZeroCrossing", "bisection_resolution", "critical_value", "zero_crossing"]

#: Refinements of :func:`critical_value`'s scan cell.
REFINEMENTS: tuple[str, ...] = ("itp", "bisection")
#: ITP: steps allowed beyond bisection's count (n_0 of the method); the final bracket is bisection's.
ITP_SLACK = 1
#: ITP truncation :math:`\delta = \kappa_1 w^{\kappa_2}` for a bracket of width w, with
#: :math:`\kappa_1` = ITP_KAPPA1 / (width of the scan cell) and :math:`\kappa_2` = ITP_KAPPA2 (the
#: method's suggested values).
ITP_KAPPA1 = 0.2
ITP_KAPPA2 = 2.0

Exponent = Callable[[np.ndarray], np.ndarray]


def _bisections(step: float, width: float) -> int:
    """Bisection steps that take a bracket of ``step`` to at most ``width``."""
    return int(math.ceil(math.log2(max(step / width, 1.0))))


def bisection_resolution(upper: float, scan: int, xtol: float) -> float:
    """Half the width of :func:`critical_value`'s final bracket: the error bound of a critical value it returns.

    The scan brackets the crossing in a cell of ``upper / (scan - 1)``, the
    bisection halves it until it is at most ``xtol * upper``, and the midpoint
    is returned.
    """
    step = float(upper) / (int(scan) - 1)
    return 0.5 * step / 2.0 ** _bisections(step, float(xtol) * float(upper))


def critical_value(
    exponent: Exponent,
    *,
    upper: float,
    threshold: float | np.ndarray = 0.0,
    scan: int = 41,
    xtol: float = 1e-6,
    batch: int = 1,
    sequential: bool | int = False,
    progress: Callable[[int, int], None] | None = None,
    refine: str = "itp",
) -> np.ndarray:
    """Smallest parameter value in ``[0, upper]`` whose exponent exceeds ``threshold``, per row.

    Parameters
    ----------
    exponent
        Maps parameter values of shape ``(batch, k)`` to exponents (1/s) of the
        same shape; row ``b`` is the ``b``-th independent problem (e.g. one split).
    upper
        Upper end of the search, > 0.
    threshold
        Exponent (1/s) above which a point counts as unstable; scalar or ``(batch,)``.
    scan
        Equally spaced values of the bracketing scan (>= 3), including 0 and ``upper``.
    xtol
        Bracket tolerance relative to ``upper``: the returned value is the midpoint of a final
        bracket no wider than bisection to ``xtol`` would leave (:func:`bisection_resolution`).
    batch
        Number of rows.
    sequential
        Evaluate the scan one value at a time (``True``), or ``k`` values per call (an integer, e.g. the
        workers that compute them at once), and stop at the first crossing of every row (for expensive,
        unbatched exponents); otherwise (``False``) the whole scan is one call.  The result does not depend
        on ``k``.
    progress
        Called with ``(done, at most)`` refinement steps.
    refine
        ``"itp"`` (default) or ``"bisection"`` (the earlier search, the cell halved at every step: the
        baseline of ``benchmarks/bench_critical_search.py``); both end with the same bracket width.

    Returns
    -------
    numpy.ndarray
        Shape ``(batch,)``: the critical value, 0 if unstable at 0, NaN where
        no crossing lies in ``[0, upper]``.
    """
    scan = check_int("scan", scan, 3, 10**5)
    upper = check_positive("upper", upper)
    xtol = check_positive("xtol", xtol)
    check_choice("refine", refine, REFINEMENTS)
    thr = np.broadcast_to(np.asarray(threshold, float), (batch,))
    grid = np.linspace(0.0, upper, scan)
    if isinstance(sequential, (bool, np.bool_)):
        chunk = 1 if sequential else 0
    else:
        chunk = check_int("sequential", sequential, 1, 10**5)
    if chunk:
        E = np.full((batch, scan), -np.inf)
        for k in range(0, scan, chunk):
            v = grid[k:k + chunk]
            E[:, k:k + v.size] = np.asarray(exponent(np.repeat(v[None, :], batch, axis=0)), float).reshape(batch, v.size)
            if np.all((E[:, : k + v.size] > thr[:, None]).any(axis=1)):
                break
    else:
        E = np.asarray(exponent(np.broadcast_to(grid, (batch, scan)).copy()), float).reshape(batch, scan)
    crit = np.full(batch, np.nan)
    pos = E > thr[:, None]
    has = pos.any(axis=1)
    first = np.argmax(pos, axis=1)
    crit[has & (first == 0)] = 0.0
    idx = np.flatnonzero(has & (first > 0))
    if idx.size:
        a = grid[first[idx] - 1].copy()
        b = grid[first[idx]].copy()
        fa = E[idx, first[idx] - 1] - thr[idx]
        fb = E[idx, first[idx]] - thr[idx]
        cell = grid[1] - grid[0]
        n_half = _bisections(cell, xtol * upper)
        half = 0.5 * cell / 2.0**n_half  # the half-width bisection would end with
        n_max = n_half + (ITP_SLACK if refine == "itp" else 0)
        full = np.zeros((batch, 1))
        full[idx, 0] = b  # rows already narrow enough repeat an evaluated point
        for it in range(n_max):
            live = (b - a) > 2.0 * half * (1.0 + 1e-9)
            if not np.any(live):
                break
            c = _itp_point(a, b, fa, fb, half, n_max - it, ITP_KAPPA1 / cell) if refine == "itp" else 0.5 * (a + b)
            c = np.where(live, c, b)
            full[idx, 0] = c
            fc = np.asarray(exponent(full), float).reshape(batch)[idx] - thr[idx]
            up = live & (fc > 0.0)
            down = live & ~(fc > 0.0)
            b, fb = np.where(up, c, b), np.where(up, fc, fb)
            a, fa = np.where(down, c, a), np.where(down, fc, fa)
            if progress is not None:
                progress(it + 1, n_max)
        crit[idx] = 0.5 * (a + b)
    return crit


def _itp_point(a: np.ndarray, b: np.ndarray, fa: np.ndarray, fb: np.ndarray, half: float, left: int,
               kappa1: float) -> np.ndarray:
    r"""The next ITP point of brackets ``[a, b]`` with ``fa <= 0 < fb`` (exponent minus threshold), per row.

    ``left`` steps remain of the budget :math:`n_{1/2} + n_0`; the point lies within
    :math:`r = \epsilon\,2^{\text{left}} - (b-a)/2` of the midpoint, so the bracket after it is at most
    :math:`2\epsilon\,2^{\text{left}-1}` wide whichever side it falls on (``half`` = :math:`\epsilon`).
    Non-finite exponents at an end: the midpoint (bisection).
    """
    w = b - a
    mid = 0.5 * (a + b)
    ok = np.isfinite(fa) & np.isfinite(fb) & (fb > fa)
    xf = np.where(ok, (b * fa - a * fb) / np.where(ok, fa - fb, -1.0), mid)  # regula falsi
    sigma = np.sign(mid - xf)
    delta = kappa1 * w**ITP_KAPPA2
    xt = np.where(delta <= np.abs(mid - xf), xf + sigma * delta, mid)  # truncated towards the midpoint
    r = np.maximum(half * 2.0**left - 0.5 * w, 0.0)
    return np.where(np.abs(xt - mid) <= r, xt, mid - sigma * r)  # projected onto the minmax interval


class ZeroCrossing(NamedTuple):
    """The zero of an exponent continued from a search's final bracket ``[low, high]`` (:func:`zero_crossing`)."""

    zero: float
    slope: float  # (exponent(high) - exponent(low)) / (high - low), 1/s per unit of the parameter
    low: float
    high: float


def zero_crossing(points: Mapping[float, float], crossing: float, *, reach: float) -> ZeroCrossing | None:
    r"""The zero of an exponent near a threshold crossing found by :func:`critical_value`.

    ``points``: every evaluated parameter value and its exponent (1/s, as computed, not lowered by any
    threshold); ``crossing``: the value :func:`critical_value` returned, the midpoint of its final bracket
    :math:`[a, b]`, the evaluated points nearest it on either side.  The line through
    :math:`(a, \sigma_a)` and :math:`(b, \sigma_b)` is continued to its zero
    :math:`z = b - \sigma_b (b - a) / (\sigma_b - \sigma_a)`.

    None where that does not hold: no evaluated point on a side, non-finite exponents, a slope <= 0,
    :math:`\sigma_b \le 0`, or a zero more than ``reach`` below :math:`a` or below an evaluated point
    under the bracket whose exponent is already <= 0 (the exponent is not linear that far).
    """
    if not (math.isfinite(crossing) and crossing > 0.0):
        return None
    mus = np.array(sorted(float(m) for m in points))
    lo, hi = mus[mus < crossing], mus[mus > crossing]
    if lo.size == 0 or hi.size == 0:
        return None
    a, b = float(lo[-1]), float(hi[0])
    ea, eb = float(points[a]), float(points[b])
    if not (math.isfinite(ea) and math.isfinite(eb)) or not eb > 0.0 or not eb > ea:
        return None
    slope = (eb - ea) / (b - a)
    z = b - eb / slope
    below = [m for m in lo[:-1] if float(points[float(m)]) <= 0.0]
    if z < a - float(reach) or (below and z < below[-1]):
        return None
    return ZeroCrossing(zero=float(z), slope=float(slope), low=a, high=b)
