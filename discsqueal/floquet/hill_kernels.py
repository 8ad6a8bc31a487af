r"""Compiled kernel (numba) of the fast Hill path: Rayleigh-quotient iteration on the block-banded Hill matrix.

For a system whose transformed state matrix carries only the harmonics
:math:`|k| \le p` of the fundamental, the truncated Hill matrix
:math:`H_{ab} = B_{a-b} - i(a-K)\omega\,\delta_{ab} I` is block-banded with
:math:`p` blocks on each side of the diagonal (block-tridiagonal for the
doublet, :math:`p = 1`): as a scalar band matrix its lower and upper
bandwidths are :math:`n_s(p+1) - 1`.  :func:`hill_rqi` finds one eigenpair
per start by shift-invert / Rayleigh-quotient iteration,

.. math::

    y = (H - \sigma I)^{-1}x,\qquad \sigma \leftarrow \sigma + \frac{y^Hx}{y^Hy},
    \qquad x \leftarrow y/\|y\|,

with a banded LU factorisation with partial pivoting (LINPACK ``gbfa`` /
``gbsl`` order: the row interchanges are applied to the right-hand side step
by step) at every step.  :math:`1/\|y\|` is the residual of the pair
:math:`(\sigma, y/\|y\|)` before the update; the iteration has converged when
it is at most ``tol`` times the matrix scale.  A converged pair is then moved
to the wanted copy of its exponent (the shifts :math:`\lambda + im\omega`,
eigenvector :math:`c_j \to c_{j+m}`), and the iteration repeated from there:

* rule 0 (eigenvector): the copy whose harmonic centroid lies in (-1/2, 1/2];
* rule 1 (window): the copy whose imaginary part lies in
  :math:`(c - \omega/2, c + \omega/2]` (upper half plane) or
  :math:`[-c - \omega/2, -c + \omega/2)` (lower).

Status per start: 0 converged on the wanted copy, 1 no convergence within
``maxit`` solves, 2 still off the wanted copy after ``maxshift`` moves,
3 a non-finite solve.  Anything but 0 sends the entry to the dense path
(:mod:`.hill`).

Module-level functions with ``cache=True`` (as :mod:`.kernels`): compiled
once per machine into numba's on-disk cache, not on every start.
"""

from __future__ import annotations

import math

import numpy as np

from .hill import PIVOT_TINY as _TINY  # the same pivot floor as the dense path (hill._dense_rqi)

try:  # pragma: no cover - exercised when numba is installed
    from numba import njit
except ImportError:  # pragma: no cover
    njit = None

AVAILABLE = njit is not None


def compiled(fn):
    """``numba.njit(cache=True)`` of ``fn`` (compiled once per machine into numba's on-disk cache), or ``fn``
    itself where numba is not installed: the one numba adapter of the fast Hill path's kernels."""
    return njit(cache=True)(fn) if AVAILABLE else fn


@compiled
def _base_band(C, b, p, ns, K, omega, kl, ku, AB):
    """Band storage of H (no shift): ``AB[r, j - r + kl]`` = H[r, j] for j in [r - kl, r + kl + ku]."""
    nh = 2 * K + 1
    M = nh * ns
    W = 2 * kl + ku + 1
    for r in range(M):
        a = r // ns
        i = r - a * ns
        for d in range(W):
            AB[r, d] = 0.0
        for bb in range(max(0, a - p), min(nh - 1, a + p) + 1):
            off = a - bb + p
            for jj in range(ns):
                j = bb * ns + jj
                AB[r, j - r + kl] = C[b, off, i, jj]
        AB[r, kl] -= 1j * (a - K) * omega


@compiled
def _factor(AB, M, kl, ns, p, piv, tiny):
    """Banded LU with partial pivoting, in place; column c reaches rows up to the last of block c // ns + p
    (the block band), the pivot rows columns up to the last of block c // ns + 2p (with the fill)."""
    for c in range(M):
        blk = c // ns
        rmax = min(M - 1, (blk + p + 1) * ns - 1)
        cmax = min(M - 1, (blk + 2 * p + 1) * ns - 1)
        q = c
        z = AB[c, kl]
        best = abs(z.real) + abs(z.imag)
        for r in range(c + 1, rmax + 1):
            z = AB[r, c - r + kl]
            a = abs(z.real) + abs(z.imag)
            if a > best:
                best = a
                q = r
        piv[c] = q
        if q != c:
            for j in range(c, cmax + 1):
                t = AB[c, j - c + kl]
                AB[c, j - c + kl] = AB[q, j - q + kl]
                AB[q, j - q + kl] = t
        d = AB[c, kl]
        if d.real == 0.0 and d.imag == 0.0:
            d = tiny + 0.0j
            AB[c, kl] = d
        inv = 1.0 / d
        for r in range(c + 1, rmax + 1):
            l = AB[r, c - r + kl] * inv
            AB[r, c - r + kl] = l
            if l.real != 0.0 or l.imag != 0.0:
                for j in range(c + 1, cmax + 1):
                    AB[r, j - r + kl] -= l * AB[c, j - c + kl]


@compiled
def _band_solve(AB, M, kl, ns, p, piv, y):
    for c in range(M):
        q = piv[c]
        if q != c:
            t = y[c]
            y[c] = y[q]
            y[q] = t
        yc = y[c]
        if yc.real != 0.0 or yc.imag != 0.0:
            for r in range(c + 1, min(M - 1, (c // ns + p + 1) * ns - 1) + 1):
                y[r] -= AB[r, c - r + kl] * yc
    for c in range(M - 1, -1, -1):
        s = y[c]
        for j in range(c + 1, min(M - 1, (c // ns + 2 * p + 1) * ns - 1) + 1):
            s -= AB[c, j - c + kl] * y[j]
        y[c] = s / AB[c, kl]


@compiled
def _norm_dot(y, x):
    """``(|y|^2, y^H x)`` of one shift-invert step (the Rayleigh-quotient update of both kernels)."""
    ny = 0.0
    yx = 0.0 + 0.0j
    for r in range(y.shape[0]):
        ny += y[r].real * y[r].real + y[r].imag * y[r].imag
        yx += y[r].conjugate() * x[r]
    return ny, yx


@compiled
def _centroid(x, K, ns):
    num = 0.0
    den = 0.0
    for a in range(2 * K + 1):
        w = 0.0
        for i in range(ns):
            z = x[a * ns + i]
            w += z.real * z.real + z.imag * z.imag
        num += (a - K) * w
        den += w
    return num / den


@compiled
def hill_rqi(C, p, K, omega, sig, X, rule, centre, scale, tol, maxit, maxshift, fixed, lam, status, iters, moves):
    """Eigenpairs of the truncated Hill matrices of a batch, one per start (see the module docstring).

    C ``(nb, 2p+1, ns, ns)`` complex: :math:`B_d`, d = -p..p (zeros where absent); sig ``(nb, ne)`` start
    shifts; X ``(nb, ne, M)`` start vectors, overwritten by the eigenvectors (unit norm); rule ``(nb,)``
    0 / 1; centre ``(nb,)`` window centre c (rule 1); scale ``(nb,)`` matrix scale.  Writes lam ``(nb, ne)``,
    status, iters (solves used) and moves (to another copy), each ``(nb, ne)``.
    """
    nb = C.shape[0]
    ns = C.shape[2]
    ne = sig.shape[1]
    nh = 2 * K + 1
    M = nh * ns
    kl = ns * (p + 1) - 1
    ku = kl
    W = 2 * kl + ku + 1
    base = np.empty((M, W), np.complex128)
    AB = np.empty((M, W), np.complex128)
    piv = np.empty(M, np.int64)
    x = np.empty(M, np.complex128)
    y = np.empty(M, np.complex128)
    for b in range(nb):
        _base_band(C, b, p, ns, K, omega, kl, ku, base)
        sc = scale[b]
        tiny = _TINY * sc
        for e in range(ne):
            nx = 0.0
            for r in range(M):
                x[r] = X[b, e, r]
                nx += x[r].real * x[r].real + x[r].imag * x[r].imag
            nx = math.sqrt(nx)
            st = 1
            if not (nx > 0.0 and math.isfinite(nx)):
                st = 3
            else:
                for r in range(M):
                    x[r] /= nx
            s = sig[b, e]
            shifts = 0
            it = 0
            while st == 1 and it < maxit:
                for r in range(M):
                    for d in range(W):
                        AB[r, d] = base[r, d]
                    AB[r, kl] -= s
                    y[r] = x[r]
                _factor(AB, M, kl, ns, p, piv, tiny)
                _band_solve(AB, M, kl, ns, p, piv, y)
                it += 1
                ny, yx = _norm_dot(y, x)
                if not (math.isfinite(ny) and ny > 0.0):
                    st = 3
                    break
                if it > fixed:
                    s = s + yx / ny
                ny = math.sqrt(ny)
                for r in range(M):
                    x[r] = y[r] / ny
                if not math.isfinite(s.real) or not math.isfinite(s.imag):
                    st = 3
                    break
                if it <= fixed or 1.0 / ny > tol * sc:
                    continue
                # converged: on the wanted copy?
                if rule[b] == 1:
                    c = centre[b]
                    if s.imag > 0.0:
                        m = int(math.floor((c + 0.5 * omega - s.imag) / omega))
                    else:
                        m = int(math.ceil((-c - 0.5 * omega - s.imag) / omega))
                else:
                    m = int(math.ceil(_centroid(x, K, ns) - 0.5))
                if m == 0:
                    st = 0
                    break
                if shifts >= maxshift:
                    st = 2
                    break
                # the copy lambda + i m omega, eigenvector c_j -> c_{j+m}
                nx = 0.0
                for a in range(nh):
                    src = a + m
                    for i in range(ns):
                        z = x[src * ns + i] if 0 <= src < nh else 0.0 + 0.0j
                        y[a * ns + i] = z
                        nx += z.real * z.real + z.imag * z.imag
                nx = math.sqrt(nx)
                if not nx > 0.0:
                    st = 2
                    break
                for r in range(M):
                    x[r] = y[r] / nx
                s = s + 1j * m * omega
                shifts += 1
            lam[b, e] = s
            for r in range(M):
                X[b, e, r] = x[r]
            status[b, e] = st
            iters[b, e] = it
            moves[b, e] = shifts


def rqi(C: np.ndarray, p: int, K: int, omega: float, sig: np.ndarray, X: np.ndarray, rule: np.ndarray,
        centre: np.ndarray, scale: np.ndarray, tol: float, maxit: int, maxshift: int, fixed: int = 0
        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`hill_rqi` with the arrays made contiguous and typed; returns ``lam, X, status, iters, moves``."""
    C = np.ascontiguousarray(C, np.complex128)
    sig = np.ascontiguousarray(sig, np.complex128)
    X = np.ascontiguousarray(X, np.complex128).copy()
    nb, ne = sig.shape
    lam = np.empty((nb, ne), np.complex128)
    status = np.empty((nb, ne), np.int64)
    iters = np.empty((nb, ne), np.int64)
    moves = np.empty((nb, ne), np.int64)
    hill_rqi(C, np.int64(p), np.int64(K), float(omega), sig, X, np.ascontiguousarray(rule, np.int64),
             np.ascontiguousarray(centre, np.float64), np.ascontiguousarray(scale, np.float64), float(tol),
             np.int64(maxit), np.int64(maxshift), np.int64(fixed), lam, status, iters, moves)
    return lam, X, status, iters, moves


@compiled
def _hess_solve(T, s, z, tiny, U, w, y):
    """``y = (T - s I)^{-1} z`` for a real upper Hessenberg ``T``: Gaussian elimination with partial pivoting
    between adjacent rows (one pass, O(M^2)); ``U`` (M, M) and ``w`` (M,) are workspaces."""
    M = T.shape[0]
    for j in range(M):
        w[j] = T[0, j]
    w[0] -= s
    rw = z[0]
    for c in range(M - 1):
        a = w[c]
        b = T[c + 1, c]
        if abs(b) > abs(a.real) + abs(a.imag):  # the next row pivots
            lf = a / b
            for j in range(c, M):
                t = T[c + 1, j] + 0.0j
                if j == c + 1:
                    t -= s
                U[c, j] = t
                w[j] = w[j] - lf * t
            y[c] = z[c + 1]
            rw = rw - lf * z[c + 1]
        else:
            if a.real == 0.0 and a.imag == 0.0:
                a = tiny + 0.0j
                w[c] = a
            lf = b / a
            for j in range(c, M):
                U[c, j] = w[j]
            for j in range(c + 1, M):
                t = T[c + 1, j] + 0.0j
                if j == c + 1:
                    t -= s
                w[j] = t - lf * U[c, j]
            y[c] = rw
            rw = z[c + 1] - lf * rw
    d = w[M - 1]
    if d.real == 0.0 and d.imag == 0.0:
        d = tiny + 0.0j
    U[M - 1, M - 1] = d
    y[M - 1] = rw
    for c in range(M - 1, -1, -1):
        acc = y[c]
        for j in range(c + 1, M):
            acc -= U[c, j] * y[j]
        y[c] = acc / U[c, c]


@compiled
def hess_rqi(T, s, z, tol, maxit, fixed, tiny, U, w, y):
    """Rayleigh-quotient iteration ``y = (T - s I)^{-1} z``, ``s += y^H z / y^H y``, ``z = y / |y|`` on a real
    upper Hessenberg ``T`` (the unitarily reduced Hill matrix, :func:`.hill._dense_rqi`), from the unit vector
    ``z`` (overwritten) and shift ``s``; the first ``fixed`` solves keep the shift.  Stops when the residual
    ``1 / |y|`` of the pair before the update is at most ``tol`` (absolute).  Returns ``(s, status, solves)``:
    status 0 converged, 1 not within ``maxit`` solves, 3 a non-finite solve."""
    M = T.shape[0]
    count = 0
    while count < maxit:
        _hess_solve(T, s, z, tiny, U, w, y)
        count += 1
        ny, yz = _norm_dot(y, z)
        if not (math.isfinite(ny) and ny > 0.0):
            return s, 3, count
        if count > fixed:
            s = s + yz / ny
        ny = math.sqrt(ny)
        for r in range(M):
            z[r] = y[r] / ny
        if not (math.isfinite(s.real) and math.isfinite(s.imag)):
            return s, 3, count
        if count > fixed and 1.0 / ny <= tol:
            return s, 0, count
    return s, 1, count
