"""Compiled kernels (numba, optional) for the batched exponential of small matrices.

The same algorithm as :func:`discsqueal.floquet.expm.expm_scaled` on its
Taylor path (scaling, degree-16 Taylor by Paterson-Stockmeyer, squaring,
exact power-of-two normalisation), written as plain loops over the batch so
that numba compiles it: for the 4x4 state matrices of a doublet this removes
numpy's per-operation overhead on stacked tiny matrices.  Used when numba is
installed; :mod:`discsqueal.floquet.expm` falls back to numpy otherwise.

The kernels are module-level functions with ``cache=True`` whose constants
are module globals, so numba's on-disk cache (``__pycache__`` beside this
file, or ``$NUMBA_CACHE_DIR``) is written once and then hit by every later
process: no compile per run and no cache files accumulating (the earlier
closures built inside a function missed the cache and wrote a new file on
every start).  :mod:`discsqueal.floquet.expm` imports this module only for
batches of at least :data:`~discsqueal.floquet.expm.COMPILED_MIN_BATCH`
matrices (stability maps), so a single-point ``stability`` run never imports
numba.
"""

from __future__ import annotations

import math

import numpy as np

try:  # pragma: no cover - exercised when numba is installed
    from numba import njit
except ImportError:  # pragma: no cover
    njit = None

AVAILABLE = njit is not None


#: Taylor coefficients 1/k!, k = 0..16, and the scaling threshold (module-level constants: numba
#: freezes them into the compiled code, and the on-disk cache stays valid between processes).
_C = tuple(1.0 / math.factorial(k) for k in range(17))
_THETA = 0.82


def _jit(fn):
    return njit(cache=True)(fn) if AVAILABLE else fn



@_jit
def _mm(A, B, out):
    n = A.shape[0]
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += A[i, k] * B[k, j]
            out[i, j] = acc

@_jit
def expm_scaled_batch(X):
    M, n, _ = X.shape
    E = np.empty_like(X)
    logs = np.zeros(M)
    Y = np.empty((n, n))
    X2 = np.empty((n, n))
    X3 = np.empty((n, n))
    X4 = np.empty((n, n))
    T = np.empty((n, n))
    W = np.empty((n, n))
    ln2 = math.log(2.0)
    for b in range(M):
        norm = 0.0
        for j in range(n):
            col = 0.0
            for i in range(n):
                col += abs(X[b, i, j])
            if col > norm:
                norm = col
        s = 0
        if norm > _THETA:
            s = int(math.ceil(math.log2(norm / _THETA)))
        scale = 2.0 ** (-s)
        for i in range(n):
            for j in range(n):
                Y[i, j] = X[b, i, j] * scale
        _mm(Y, Y, X2)
        _mm(X2, Y, X3)
        _mm(X2, X2, X4)
        # T = c16 X4 + B3;  T = T X4 + Bj, j = 2, 1, 0
        for i in range(n):
            for j in range(n):
                T[i, j] = _C[16] * X4[i, j] + _C[13] * Y[i, j] + _C[14] * X2[i, j] + _C[15] * X3[i, j]
            T[i, i] += _C[12]
        for jb in (2, 1, 0):
            _mm(T, X4, W)
            for i in range(n):
                for j in range(n):
                    T[i, j] = W[i, j] + _C[4 * jb + 1] * Y[i, j] + _C[4 * jb + 2] * X2[i, j] + _C[4 * jb + 3] * X3[i, j]
                T[i, i] += _C[4 * jb]
        lg = 0.0
        for _ in range(s):
            _mm(T, T, W)
            amax = 0.0
            for i in range(n):
                for j in range(n):
                    T[i, j] = W[i, j]
                    a = abs(W[i, j])
                    if a > amax:
                        amax = a
            lg *= 2.0
            if amax > 1e100:  # keep the squarings finite: split off a power of two
                e = math.frexp(amax)[1]
                f = 2.0 ** (-e)
                for i in range(n):
                    for j in range(n):
                        T[i, j] *= f
                lg += e * ln2
        amax = 0.0
        for i in range(n):
            for j in range(n):
                a = abs(T[i, j])
                if a > amax:
                    amax = a
        e = math.frexp(amax)[1] if amax > 0 else 0
        f = 2.0 ** (-e)
        for i in range(n):
            for j in range(n):
                E[b, i, j] = T[i, j] * f
        logs[b] = lg + e * ln2
    return E, logs


def expm_scaled_small(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Compiled ``expm_scaled`` for real stacked matrices ``(..., N, N)`` (numba required)."""
    shape = X.shape
    Xf = np.ascontiguousarray(X.reshape((-1,) + shape[-2:]), dtype=np.float64)
    E, logs = expm_scaled_batch(Xf)
    return E.reshape(shape), logs.reshape(shape[:-2])
