r"""Batched matrix exponential with an overflow-safe power-of-two scale.

Scaling and squaring with diagonal Pade approximants (Higham 2005,
"The scaling and squaring method for the matrix exponential revisited"):

.. math::

    e^{X} = \bigl(r_m(2^{-s}X)\bigr)^{2^s},\qquad
    r_m(X) = q_m(X)^{-1}p_m(X),

with the degree ``m`` in {3, 5, 7, 9, 13} chosen from the largest 1-norm of
the batch and ``s`` chosen per matrix.  For large norms and small matrices
(N <= 8, the doublet's 4x4 state matrices) a degree-16 Taylor polynomial
(Paterson-Stockmeyer, 7 products, no linear solve) replaces the degree-13
Pade approximant: for many stacked small matrices the batched solve is as
costly as eight products, and the Taylor path is about 1.4 times faster at
equal accuracy (1e-13 relative after the squarings).  All matrices of the batch are handled
by stacked numpy operations (no Python loop over matrices), which for the
small state matrices of a Floquet analysis (N = 4..40) is several times faster
than :func:`scipy.linalg.expm`, whose batched path loops in Python.

Every squaring is followed by an exact power-of-two rescaling, so that

.. math::

    e^{X} = 2^{k}\,E,\qquad \max_{ij}|E_{ij}|\in[1/2, 1),

is returned as ``(E, log_scale = k ln 2)``: the exponential of a matrix with
a 1-norm of 10^4 is representable although ``e^X`` itself overflows.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["expm", "expm_scaled", "normalise"]

_THETA = {3: 1.495585217958292e-2, 5: 2.539398330063230e-1, 7: 9.504178996162932e-1,
          9: 2.097847961257068e0, 13: 5.371920351148152e0}
_B = {
    3: (120.0, 60.0, 12.0, 1.0),
    5: (30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0),
    7: (17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0),
    9: (17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0,
        2162160.0, 110880.0, 3960.0, 90.0, 1.0),
    13: (64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
         1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
         33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0),
}


def normalise(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Split ``X = 2^k Y`` exactly with :math:`\max|Y_{ij}|\in[1/2,1)`.

    Returns ``(Y, k ln 2)``; zero matrices get ``k = 0``.
    """
    amax = np.max(np.abs(X), axis=(-2, -1))
    _, k = np.frexp(np.where(amax > 0, amax, 1.0))
    Y = X * np.exp2(-k)[..., None, None]  # exact: a power of two
    return Y, k * math.log(2.0)


def _pade(X: np.ndarray, m: int) -> np.ndarray:
    b = _B[m]
    eye = np.broadcast_to(np.eye(X.shape[-1], dtype=X.dtype), X.shape)
    X2 = X @ X
    if m == 13:
        X4 = X2 @ X2
        X6 = X4 @ X2
        U = X @ (X6 @ (b[13] * X6 + b[11] * X4 + b[9] * X2)
                 + b[7] * X6 + b[5] * X4 + b[3] * X2 + b[1] * eye)
        V = (X6 @ (b[12] * X6 + b[10] * X4 + b[8] * X2)
             + b[6] * X6 + b[4] * X4 + b[2] * X2 + b[0] * eye)
    else:
        powers = [eye, X2]
        for _ in range(2, (m + 1) // 2):
            powers.append(powers[-1] @ X2)
        U = X @ sum(b[2 * j + 1] * P for j, P in enumerate(powers))
        V = sum(b[2 * j] * P for j, P in enumerate(powers))
    return np.linalg.solve(V - U, V + U)


#: Taylor degree 16 (Paterson-Stockmeyer: 7 products, no solve) is accurate to
#: unit round-off for ||X||_1 <= 0.82 (remainder theta^17 / 17! < 1.1e-16).
_THETA_T16 = 0.82
_C16 = tuple(1.0 / math.factorial(k) for k in range(17))
#: Use the Taylor path for matrices up to this size: with many stacked 4x4 or
#: 8x8 matrices the batched solve of the Pade path costs as much as 8 products.
_TAYLOR_MAX_N = 8


#: Batches of at least this many small matrices go to the numba kernel (:mod:`.kernels`, imported
#: then, on first use); smaller ones stay on numpy, so that a single-point analysis never pays
#: numba's import (about 0.5 s) and cache load.  A 41 x 41 map at k = 720 is 1.2e6 matrices; one
#: point is 720.
COMPILED_MIN_BATCH = 20000

_compiled: object = False  # False: not loaded yet; None: unavailable


def _load_compiled():
    """The numba kernel of the Taylor path (same algorithm), or None without numba (loaded once)."""
    global _compiled
    if _compiled is False:
        try:
            from .kernels import AVAILABLE, expm_scaled_small
        except Exception:  # pragma: no cover - a broken numba install falls back to numpy
            _compiled = None
        else:
            _compiled = expm_scaled_small if AVAILABLE else None
    return _compiled

_T16_COEF = np.array([[_C16[4 * j + k] for k in (1, 2, 3)] for j in range(4)])  # block j: c_{4j+1..4j+3}


def _taylor16(X: np.ndarray) -> np.ndarray:
    r"""Degree-16 Taylor polynomial by Paterson-Stockmeyer: :math:`T = \sum_j B_j X^{4j}`.

    The four blocks :math:`B_j = c_{4j}I + c_{4j+1}X + c_{4j+2}X^2 + c_{4j+3}X^3`
    are formed at once by one matrix product of the coefficient table with the
    stacked powers (a single pass over memory), then Horner in :math:`X^4`.
    """
    d = np.arange(X.shape[-1])
    X2 = X @ X
    X3 = X2 @ X
    X4 = X2 @ X2
    P = np.stack([X, X2, X3]).reshape(3, -1)
    B = (_T16_COEF @ P).reshape((4,) + X.shape)
    for j in range(4):
        B[j][..., d, d] += _C16[4 * j]
    T = _C16[16] * X4
    T += B[3]
    for j in (2, 1, 0):
        T = T @ X4
        T += B[j]
    return T


def _squarings(norm: np.ndarray, theta: float) -> np.ndarray:
    with np.errstate(divide="ignore"):
        s = np.ceil(np.log2(np.where(norm > 0, norm, 1.0) / theta))
    return np.maximum(s, 0).astype(int)


def expm_scaled(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Exponential of each matrix of ``X`` (shape ``(..., N, N)``), scaled.

    Parameters
    ----------
    X
        Real or complex array of square matrices.

    Returns
    -------
    E, log_scale
        ``E`` of the shape of ``X`` and ``log_scale`` of shape ``X.shape[:-2]``
        with :math:`e^{X} = e^{\text{log\_scale}}\,E` and
        :math:`\max|E_{ij}|\in[1/2,1)`.
    """
    X = np.asarray(X)
    if not np.issubdtype(X.dtype, np.inexact):
        X = X.astype(float)
    if (X.shape[-1] <= _TAYLOR_MAX_N and X.dtype == np.float64 and X.size
            and X.size >= COMPILED_MIN_BATCH * X.shape[-1] ** 2):
        kernel = _load_compiled()
        if kernel is not None:
            return kernel(X)
    batch = X.shape[:-2]
    norm = np.max(np.sum(np.abs(X), axis=-2), axis=-1) if X.size else np.zeros(batch)
    nmax = float(np.max(norm, initial=0.0))
    for m in (3, 5, 7, 9):
        if nmax <= _THETA[m]:
            E = _pade(X, m)
            return normalise(E)
    if X.shape[-1] <= _TAYLOR_MAX_N:
        s = _squarings(norm, _THETA_T16)
        E = _taylor16(X * np.exp2(-s)[..., None, None])
    else:
        s = _squarings(norm, _THETA[13])
        E = _pade(X * np.exp2(-s)[..., None, None], 13)
    smax = int(np.max(s, initial=0))
    uniform = bool(np.all(s == smax))
    if nmax < 600.0:
        # ||e^X|| <= e^||X|| < e^600: the squarings cannot overflow, so
        # normalise once at the end instead of after every squaring.
        for j in range(smax):
            E2 = E @ E
            E = E2 if uniform else np.where((s > j)[..., None, None], E2, E)
        return normalise(E)
    E, log_scale = normalise(E)
    for j in range(smax):
        E2, l2 = normalise(E @ E)
        if uniform:
            E, log_scale = E2, 2.0 * log_scale + l2
        else:
            sq = (s > j)[..., None, None]
            E = np.where(sq, E2, E)
            log_scale = np.where(sq[..., 0, 0], 2.0 * log_scale + l2, log_scale)
    return E, log_scale


def expm(X: np.ndarray) -> np.ndarray:
    """Batched :math:`e^X` (may overflow to inf; see :func:`expm_scaled`)."""
    E, log_scale = expm_scaled(X)
    with np.errstate(over="ignore"):
        return E * np.exp(log_scale)[..., None, None]
