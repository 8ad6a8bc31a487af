r"""Ordered products of many matrices, pairwise and overflow-safe.

The monodromy is the time-ordered product of step propagators

.. math::

    \Phi(T) = E_{k-1}\,E_{k-2}\cdots E_1\,E_0 ,

(later steps on the left).  :func:`tree_product` multiplies neighbours
pairwise, :math:`E_{2j+1}E_{2j}`, level by level (log2 k levels of stacked
matmuls instead of k sequential ones), and rescales every partial product by
an exact power of two whose logarithm is accumulated, so that growth of
:math:`e^{800\cdot 2.1}` over a revolution never overflows.
"""

from __future__ import annotations

import numpy as np

from .expm import normalise

__all__ = ["tree_product", "chain"]


def tree_product(E: np.ndarray, log_scale: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    r"""Ordered product of ``E[..., j, :, :]`` over the step axis ``-3``.

    Parameters
    ----------
    E
        Shape ``batch + (k, N, N)``; factor ``j`` acts after factor ``j - 1``.
    log_scale
        Optional shape ``batch + (k,)``: factor ``j`` is
        ``exp(log_scale[..., j]) * E[..., j, :, :]``.

    Returns
    -------
    P, log_P
        ``P`` of shape ``batch + (N, N)`` (max-abs entry in [1/2, 1)) and
        ``log_P`` of shape ``batch``, product = ``exp(log_P) * P``.
    """
    E, ls = normalise(E)
    if log_scale is not None:
        ls = ls + log_scale
    while E.shape[-3] > 1:
        k = E.shape[-3]
        even = k - k % 2
        P, lp = normalise(E[..., 1:even:2, :, :] @ E[..., 0:even:2, :, :])
        lp = lp + ls[..., 1:even:2] + ls[..., 0:even:2]
        if k % 2:
            P = np.concatenate([P, E[..., -1:, :, :]], axis=-3)
            lp = np.concatenate([lp, ls[..., -1:]], axis=-1)
        E, ls = P, lp
    return E[..., 0, :, :], ls[..., 0]


def chain(later: tuple[np.ndarray, np.ndarray], earlier: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Scaled product ``later @ earlier`` of two ``(matrix, log_scale)`` pairs."""
    P, lp = normalise(later[0] @ earlier[0])
    return P, lp + later[1] + earlier[1]
