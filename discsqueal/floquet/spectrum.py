r"""The whole Floquet spectrum of a many-mode system, by orthogonal iteration over the period.

The eigen-decomposition of one monodromy product resolves only the
multipliers within about 1e-10 of the largest: over a revolution of 2.1 s, an
N-mode model whose exponents spread over 100 1/s has most of its multipliers
below round-off.  Orthogonal (QR) iteration propagates an orthonormal basis
through the step propagators,

.. math::

    E_i Q_{i} = Q_{i+1} R_i,\qquad
    \sigma_j \approx \frac{1}{PT}\sum_{\text{last } P \text{ periods}}\sum_i \ln|(R_i)_{jj}|,

so that only logarithms are accumulated (as for Lyapunov spectra); repeated
over several periods the basis converges to the Schur vectors of the
monodromy and the sums to the real parts of all Floquet exponents, least
stable first.  A complex-conjugate pair shares one two-dimensional subspace:
its two entries oscillate from period to period but their mean is exact,
which :func:`group_exponents` uses by averaging the columns of a group in pairs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_int
from ..reduced.periodic import PeriodicSystem
from .monodromy import minimal_period, stepper
from .product import tree_product
from .settings import PAPER_METHOD, FloquetSettings


@dataclass(frozen=True, eq=False)
class FloquetSpectrum:
    """Real parts of all Floquet exponents (1/s, descending) and Schur vectors at t = 0.

    ``error`` (1/s) is the standard error of each exponent over the averaged
    periods: small for well-separated exponents, large where multipliers of
    nearly equal modulus are not separated by the iteration (the mean of such
    a group is still exact).
    """

    exponents: np.ndarray
    vectors: np.ndarray
    period: float
    periods: int
    error: np.ndarray | None = None

    def participation(self, groups: dict[str, list[int]]) -> tuple[tuple[str, ...], np.ndarray]:
        """Share of each coordinate group in each Schur vector, rows summing to 1."""
        N = self.vectors.shape[0]
        m = N // 2
        energy = self.vectors[:m] ** 2 + self.vectors[m:] ** 2
        names = tuple(groups)
        P = np.array([energy[list(groups[g])].sum(axis=0) for g in names]).T
        return names, P / P.sum(axis=1, keepdims=True)


def floquet_spectrum(system: PeriodicSystem, settings: FloquetSettings = PAPER_METHOD, *, periods: int = 8,
                     block: int = 8) -> FloquetSpectrum:
    """All Floquet exponents of one (unbatched) system by QR iteration over ``periods`` periods.

    The minimal period of the system is used (``settings.steps`` per
    revolution scaled accordingly); the second half of the periods is averaged.  ``block``
    consecutive step propagators are multiplied (vectorised) between
    re-orthonormalisations; their growth ratio over a block must stay far
    below 1e16.
    """
    if not isinstance(system, PeriodicSystem) or system.batch_shape != ():
        raise ParameterError("system", getattr(system, "batch_shape", None), "", "one unbatched PeriodicSystem")
    periods = check_int("periods", periods, 2, 1000)
    sys_min, _, k = minimal_period(system, settings.steps)
    h = sys_min.period / k
    E, ls = stepper(sys_min, h, settings)(h * np.arange(k))
    N = E.shape[-1]
    # group the steps into blocks of ``block`` (vectorised products), re-orthonormalise per block
    nb = -(-k // block)
    pad = nb * block - k
    if pad:
        E = np.concatenate([E, np.broadcast_to(np.eye(N), (pad, N, N))])
        ls = np.concatenate([ls, np.zeros(pad)])
    B, lb = tree_product(E.reshape(nb, block, N, N), ls.reshape(nb, block))
    Q = np.eye(N)
    acc = np.zeros(N)
    keep = periods // 2
    total = np.zeros(N)
    per_period = []
    for p in range(periods):
        acc[:] = 0.0
        for i in range(nb):
            Q, R = np.linalg.qr(B[i] @ Q)
            acc += np.log(np.abs(np.diag(R))) + lb[i]
        if p >= periods - keep:
            total += acc
            per_period.append(acc / sys_min.period)
    expo = total / (keep * sys_min.period)
    order = np.argsort(-expo, kind="stable")
    # convergence estimate: scatter of the per-period values about their mean (large where
    # multipliers of nearly equal modulus keep exchanging their share, e.g. conservative pairs)
    err = np.std(np.array(per_period), axis=0) / np.sqrt(max(keep - 1, 1))
    return FloquetSpectrum(exponents=expo[order], vectors=Q[:, order], period=sys_min.period, periods=periods,
                           error=err[order])


def group_exponents(spec: FloquetSpectrum, groups: dict[str, list[int]]) -> dict[str, float]:
    """Largest exponent (1/s) of the Floquet modes dominated by each group.

    Each Schur vector is attributed to its dominant group; a group's columns,
    in descending order, are averaged in pairs (a conjugate pair shares a
    2-D subspace whose two entries are exact only on average).
    """
    names, P = spec.participation(groups)
    owner = np.argmax(P, axis=1)
    out: dict[str, float] = {}
    for gi, g in enumerate(names):
        cols = np.flatnonzero(owner == gi)
        if cols.size == 0:
            out[g] = float("nan")
            continue
        e = spec.exponents[cols]
        pairs = [e[j:j + 2].mean() for j in range(0, e.size, 2)]
        out[g] = float(max(pairs))
    return out
