r"""The one critical-value search: bracketing scan plus bisection.

.. math::

    p_{cr} = \min\{p \in [0, p_{max}] :\ \sigma(p) > \tau\}

for the largest Floquet exponent :math:`\sigma` (of a doublet, or of the
Floquet modes dominated by one group of an N-mode model) and the round-off
threshold :math:`\tau`.  Every critical friction or stiffness of the package
comes from :func:`critical_value`.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..errors import check_int, check_positive

__all__ = ["bisection_resolution", "critical_value"]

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
    sequential: bool = False,
    progress: Callable[[int, int], None] | None = None,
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
        Bisection tolerance relative to ``upper``.
    batch
        Number of rows.
    sequential
        Evaluate the scan one value at a time and stop at the first crossing
        of every row (for expensive, unbatched exponents); otherwise the whole
        scan is one call.
    progress
        Called with ``(done, total)`` bisection steps.

    Returns
    -------
    numpy.ndarray
        Shape ``(batch,)``: the critical value, 0 if unstable at 0, NaN where
        no crossing lies in ``[0, upper]``.
    """
    scan = check_int("scan", scan, 3, 10**5)
    upper = check_positive("upper", upper)
    xtol = check_positive("xtol", xtol)
    thr = np.broadcast_to(np.asarray(threshold, float), (batch,))
    grid = np.linspace(0.0, upper, scan)
    if sequential:
        E = np.full((batch, scan), -np.inf)
        for k, v in enumerate(grid):
            E[:, k] = np.asarray(exponent(np.full((batch, 1), v)), float).reshape(batch)
            if np.all((E[:, : k + 1] > thr[:, None]).any(axis=1)):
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
        n_iter = _bisections(grid[1] - grid[0], xtol * upper)
        full = np.zeros((batch, 1))
        for it in range(n_iter):
            c = 0.5 * (a + b)
            full[idx, 0] = c
            fc = np.asarray(exponent(full), float).reshape(batch)[idx]
            up = fc > thr[idx]
            b = np.where(up, c, b)
            a = np.where(up, a, c)
            if progress is not None:
                progress(it + 1, n_iter)
        crit[idx] = 0.5 * (a + b)
    return crit
