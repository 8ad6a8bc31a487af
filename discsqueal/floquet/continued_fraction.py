r"""Compiled kernel (numba): Floquet exponents of a block-tridiagonal Hill matrix by a matrix continued fraction.

The doublet model (and any system whose transformed state matrix carries
only the harmonics 0 and :math:`\pm 1` of the fundamental) has the state
:math:`x = (y_1, y_2)` of m coordinates and m velocity-like states with a
*constant* first block row,

.. math::

    \dot y_1 = T_{11}\,y_1 + T_{12}\,y_2, \qquad
    \dot y_2 = \sum_{d=-1}^{1}\big(B^{21}_d y_1 + B^{22}_d y_2\big)e^{id\omega t}.

For a Floquet solution :math:`x = e^{\lambda t}\sum_j c_j e^{ij\omega t}`
with :math:`s_j = \lambda + ij\omega` the first row gives
:math:`y_{2,j} = G(s_j)\,y_{1,j}`, :math:`G(s) = P\,(sI - T_{11})`,
:math:`P = T_{12}^{-1}`, exactly, so that the truncated Hill eigenproblem
(harmonics :math:`|j| \le K`, the same as :mod:`.hill`'s) is the
block-tridiagonal *m x m* problem :math:`\sum_l Q_{jl}(\lambda)\,y_{1,l} = 0`:

.. math::

    Q_{jj} = B^{21}_0 + B^{22}_0 G(s_j) - s_j G(s_j),\qquad
    Q_{j,j\mp 1} = B^{21}_{\pm 1} + B^{22}_{\pm 1} G(s_{j\mp 1}).

Eliminating the harmonics from both ends inward (the continued fraction
:math:`X_j = -R_j^{-1}Q_{j,j-\sigma}`, :math:`R_j = Q_{jj} + Q_{j,j+\sigma}X_{j+\sigma}`,
:math:`\sigma = \pm 1` the side) leaves the m x m matrix
:math:`D(\lambda) = Q_{00} + Q_{01}X_1 + Q_{0,-1}X_{-1}`, singular exactly at
the eigenvalues of the truncated Hill matrix.  Each exponent is found by
Newton's method on :math:`\det D`, :math:`\delta = -1/\mathrm{tr}(D^{-1}D')`,
with :math:`D'` from the differentiated recursion: one pass costs
:math:`O(K m^3)` (2K + 1 small LU factorisations) against the
:math:`O(K (2m)^3)` banded LU of the shift-invert iteration
(:mod:`.hill_kernels`) on the first-order Hill matrix, about 8x fewer
operations for the doublet (m = 2).

The copy kept is the one :mod:`.hill_kernels` keeps: the window rule (the
imaginary part) or the eigenvector rule (harmonic centroid in (-1/2, 1/2]
of the Hill eigenvector, continued from the null vector of D over the
harmonics, :math:`y_{1,j} = X_j y_{1,j-\sigma}`); a converged root on
another copy is moved by :math:`im\omega` and iterated again.

**Continuation.**  Entry b may start from the converged exponents of an
earlier entry ``prev[b]`` (its neighbour on a map), each shifted by the
difference of the matched eigenvalues of the mean matrices, so that Newton
converges in two or three passes.  The result does not depend on the start:
every entry must still find distinct exponents on their wanted copies and
pass :func:`.hill._trace_ok`, or it goes to the shift-invert kernel.

Statuses per start as :func:`.hill_kernels.hill_rqi`: 0 converged on the wanted
copy, 1 no convergence within ``maxit`` passes, 2 still off the wanted copy
after ``maxshift`` moves, 3 a non-finite pass.
"""

from __future__ import annotations

import math

import numpy as np

from .hill import PIVOT_TINY as _TINY
from .hill_kernels import AVAILABLE, compiled  # the fast Hill path's numba adapter

__all__ = ["AVAILABLE", "STARTS", "STRUCTURE_RTOL", "coefficients", "hill_mcf", "mcf"]


# A 2 x 2 complex matrix is a tuple (a, b, c, d) = [[a, b], [c, d]].

@compiled
def _mm(x, y):
    return (x[0] * y[0] + x[1] * y[2], x[0] * y[1] + x[1] * y[3],
            x[2] * y[0] + x[3] * y[2], x[2] * y[1] + x[3] * y[3])


@compiled
def _add(x, y):
    return (x[0] + y[0], x[1] + y[1], x[2] + y[2], x[3] + y[3])


@compiled
def _axpy(a, x, y):
    """``a x + y`` (a scalar)."""
    return (a * x[0] + y[0], a * x[1] + y[1], a * x[2] + y[2], a * x[3] + y[3])


@compiled
def _neg_solve(r, y, tiny):
    """``-r^{-1} y`` (closed form; a determinant of exactly 0 becomes ``tiny``)."""
    det = r[0] * r[3] - r[1] * r[2]
    if det.real == 0.0 and det.imag == 0.0:
        det = tiny + 0.0j
    f = -1.0 / det
    return (f * (r[3] * y[0] - r[1] * y[2]), f * (r[3] * y[1] - r[1] * y[3]),
            f * (r[0] * y[2] - r[2] * y[0]), f * (r[0] * y[3] - r[2] * y[1]))


@compiled
def _load(Cb, i):
    return (Cb[i, 0], Cb[i, 1], Cb[i, 2], Cb[i, 3])


@compiled
def _fraction(Cb, lam, K, omega, tiny, Xs):
    r"""``(D, D')`` of the continued fraction at ``lam`` for one entry's coefficients ``Cb`` (8, 4):
    P, P T11, E_{-1,0,1}, F_{-1,0,1} (:func:`coefficients`).  ``Xs[j + K]`` receives :math:`X_j` (j != 0)."""
    P = _load(Cb, 0)
    PT = _load(Cb, 1)
    E0 = _load(Cb, 3)
    F0 = _load(Cb, 6)
    F0T = _add(F0, PT)
    z = 0.0 + 0.0j
    D = (z, z, z, z)
    dD = (z, z, z, z)
    for sg in (1, -1):
        ho = 2 - (1 + sg)  # outer coupling Q_{j, j+sg}: harmonic -sg (index 1 - sg)
        hi = 1 + sg        # inner coupling Q_{j, j-sg}: harmonic +sg
        Eo, Fo = _load(Cb, 2 + ho), _load(Cb, 5 + ho)
        Ei, Fi = _load(Cb, 2 + hi), _load(Cb, 5 + hi)
        X = (z, z, z, z)
        dX = (z, z, z, z)
        for a in range(K, 0, -1):
            j = sg * a
            s = lam + 1j * (j * omega)
            R = _axpy(-s * s, P, _axpy(s, F0T, E0))  # Q_jj = E0 + s (F0 + P T11) - s^2 P
            dR = _axpy(-2.0 * s, P, F0T)
            if a < K:
                Qo = _axpy(s + 1j * (sg * omega), Fo, Eo)  # s_{j+sg}
                R = _add(R, _mm(Qo, X))
                dR = _add(dR, _add(_mm(Fo, X), _mm(Qo, dX)))
            Qi = _axpy(s - 1j * (sg * omega), Fi, Ei)  # s_{j-sg}
            X = _neg_solve(R, Qi, tiny)
            dX = _neg_solve(R, _add(_mm(dR, X), Fi), tiny)
            Xs[j + K, 0] = X[0]
            Xs[j + K, 1] = X[1]
            Xs[j + K, 2] = X[2]
            Xs[j + K, 3] = X[3]
        if sg == 1:
            D = X
            dD = dX
    # D = Q_00 + Q_01 X_1 + Q_0,-1 X_-1 (X_1 held in D, dD; X_-1 in X, dX)
    s = lam + 0.0j
    Q00 = _axpy(-s * s, P, _axpy(s, F0T, E0))
    dQ00 = _axpy(-2.0 * s, P, F0T)
    if K == 0:
        return Q00, dQ00
    E_up, F_up = _load(Cb, 2), _load(Cb, 5)   # Q_{0,1}: harmonic -1 at s_1
    E_dn, F_dn = _load(Cb, 4), _load(Cb, 7)   # Q_{0,-1}: harmonic +1 at s_-1
    Qu = _axpy(s + 1j * omega, F_up, E_up)
    Qd = _axpy(s - 1j * omega, F_dn, E_dn)
    Dm = _add(Q00, _add(_mm(Qu, D), _mm(Qd, X)))
    dDm = _add(dQ00, _add(_add(_mm(F_up, D), _mm(Qu, dD)), _add(_mm(F_dn, X), _mm(Qd, dX))))
    return Dm, dDm


@compiled
def _mode(Cb, lam, K, omega, tiny, Xs, x0):
    """Harmonic centroid of the Hill eigenvector at ``lam`` and the Floquet mode at t = 0 into ``x0`` (4,
    unit norm): the null vector of D continued over the harmonics, :math:`y_{1,j} = X_j y_{1,j-\\sigma}`,
    :math:`y_{2,j} = G(s_j) y_{1,j}`."""
    D, _ = _fraction(Cb, lam, K, omega, tiny, Xs)
    u0, u1 = -D[1], D[0]  # null vector from the first row, or the second's if larger
    w0, w1 = D[3], -D[2]
    if abs(w0) ** 2 + abs(w1) ** 2 > abs(u0) ** 2 + abs(u1) ** 2:
        u0, u1 = w0, w1
    nu = math.sqrt(abs(u0) ** 2 + abs(u1) ** 2)
    if not nu > 0.0:
        u0, u1, nu = 1.0 + 0.0j, 0.0j, 1.0
    P = _load(Cb, 0)
    PT = _load(Cb, 1)
    num = 0.0
    den = 0.0
    for i in range(4):
        x0[i] = 0.0
    for sg in (1, -1):
        y0, y1 = u0 / nu, u1 / nu
        for a in range(0, K + 1):
            j = sg * a
            if a > 0:
                y0, y1 = Xs[j + K, 0] * y0 + Xs[j + K, 1] * y1, Xs[j + K, 2] * y0 + Xs[j + K, 3] * y1
            elif sg == -1:
                continue  # harmonic 0 once
            s = lam + 1j * (j * omega)
            G = _axpy(s, P, (-PT[0], -PT[1], -PT[2], -PT[3]))  # G(s) = s P - P T11
            v0 = G[0] * y0 + G[1] * y1
            v1 = G[2] * y0 + G[3] * y1
            w = abs(y0) ** 2 + abs(y1) ** 2 + abs(v0) ** 2 + abs(v1) ** 2
            x0[0] += y0
            x0[1] += y1
            x0[2] += v0
            x0[3] += v1
            num += j * w
            den += w
    nx = math.sqrt(abs(x0[0]) ** 2 + abs(x0[1]) ** 2 + abs(x0[2]) ** 2 + abs(x0[3]) ** 2)
    if nx > 0.0:
        for i in range(4):
            x0[i] /= nx
    return num / den if den > 0.0 else math.nan


@compiled
def _root(Cb, s, K, omega, tiny, Xs, x0, found, nfound, rule, c, tol, maxit, maxshift):
    """Newton's method on det D from ``s``, deflated by the ``nfound`` exponents in ``found``, moved to the
    wanted copy; returns ``(lam, status, passes, moves)``."""
    st = 1
    it = 0
    shifts = 0
    while it < maxit:
        D, dD = _fraction(Cb, s, K, omega, tiny, Xs)
        it += 1
        num = D[0] * D[3] - D[1] * D[2]
        den = D[3] * dD[0] - D[1] * dD[2] - D[2] * dD[1] + D[0] * dD[3]  # tr(adj(D) D')
        if num.real == 0.0 and num.imag == 0.0:
            step = 0.0j
        else:
            g = den / num  # (det D)' / det D, less the poles 1 / (s - lam_f) of the deflated roots
            for f in range(nfound):
                d = s - found[f]
                if d.real == 0.0 and d.imag == 0.0:
                    g = math.nan + 0.0j
                    break
                g -= 1.0 / d
            step = -1.0 / g
        if not (math.isfinite(step.real) and math.isfinite(step.imag)):
            return s, 3, it, shifts
        s = s + step
        if abs(step) > tol:
            continue
        if rule == 1:
            if s.imag > 0.0:
                mv = int(math.floor((c + 0.5 * omega - s.imag) / omega))
            else:
                mv = int(math.ceil((-c - 0.5 * omega - s.imag) / omega))
        else:
            cen = _mode(Cb, s, K, omega, tiny, Xs, x0)
            if not math.isfinite(cen):
                return s, 3, it, shifts
            mv = int(math.ceil(cen - 0.5))
        if mv == 0:
            return s, 0, it, shifts
        if shifts >= maxshift:
            return s, 2, it, shifts
        s = s + 1j * (mv * omega)
        shifts += 1
    return s, st, it, shifts


#: Starts per exponent: the continued (or given) start, then the mean eigenvalue and that shifted by
#: +-omega / 3 (an exponent found twice, or no convergence, takes the next).
STARTS = 4


@compiled
def hill_mcf(C, K, omega, sig, prev, rule, centre, scale, tol, maxit, maxshift, dup, want_vec,
             lam, vec, status, iters, moves):
    """Exponents of a batch by Newton's method on the continued fraction (see the module docstring).

    C ``(nb, 8, 4)`` the coefficients of :func:`coefficients`; sig ``(nb, ne)`` start shifts (eigenvalues
    of the mean matrix); prev ``(nb,)`` the earlier entry to continue from (-1: none); rule, centre, scale
    as :func:`.hill_kernels.hill_rqi`; ``dup``: two exponents closer than this times the scale are one.
    Writes lam ``(nb, ne)``, vec ``(nb, ne, 4)`` (Floquet modes at t = 0, with ``want_vec``), status,
    iters (passes, all starts), moves.
    """
    nb = C.shape[0]
    ne = sig.shape[1]
    Xs = np.empty((2 * K + 1, 4), np.complex128)
    x0 = np.empty(4, np.complex128)
    used = np.zeros(ne, np.bool_)
    found = np.empty(ne, np.complex128)
    for b in range(nb):
        Cb = C[b]
        sc = scale[b]
        tiny = _TINY * sc * sc
        p = prev[b]
        cont = p >= 0
        if cont:
            for e in range(ne):
                if status[p, e] != 0:
                    cont = False
            for e in range(ne):
                used[e] = False
        for e in range(ne):
            first = sig[b, e]
            if cont:  # the nearest unused mean eigenvalue of prev: its exponent, shifted by the difference
                best = 0
                dist = math.inf
                for f in range(ne):
                    d = abs(sig[p, f] - first)
                    if not used[f] and d < dist:
                        dist = d
                        best = f
                used[best] = True
                first = first + (lam[p, best] - sig[p, best])
            total = 0
            for t in range(STARTS):
                if t == 0:
                    s0 = first
                elif t == 1:
                    s0 = sig[b, e]
                else:
                    s0 = sig[b, e] + (1j if t == 2 else -1j) * (omega / 3.0)
                s, st, it, shifts = _root(Cb, s0, K, omega, tiny, Xs, x0, found, e, rule[b], centre[b], tol * sc,
                                          maxit, maxshift)
                total += it
                if st == 0:
                    for f in range(e):
                        if abs(s - found[f]) <= dup * sc:
                            st = 4  # found twice: the next start
                if st == 0:
                    break
            if st == 4:
                st = 1
            found[e] = s
            lam[b, e] = s
            status[b, e] = st
            iters[b, e] = total
            moves[b, e] = shifts
            if want_vec:
                _mode(Cb, s, K, omega, tiny, Xs, x0)
                for i in range(4):
                    vec[b, e, i] = x0[i]


#: The first block row of B_d must vanish for d != 0 within this times the largest coefficient.
STRUCTURE_RTOL = 1e-13


def coefficients(k: np.ndarray, Bf: np.ndarray) -> np.ndarray | None:
    r"""The kernel's coefficients ``(nb, 8, 4)`` of first-order systems ``Bf`` ``(nb, n_k, 4, 4)`` with harmonics
    ``k`` in {-1, 0, 1}, or None where the structure does not hold (a time-varying or singular first block
    row :math:`[T_{11}, T_{12}]`).

    Rows: :math:`P = T_{12}^{-1}`, :math:`P T_{11}`, :math:`E_d = B^{21}_d - B^{22}_d P T_{11}` and
    :math:`F_d = B^{22}_d P` for d = -1, 0, 1, so that :math:`Q_{jl} = E_{j-l} + s_l F_{j-l}` off the diagonal
    and :math:`Q_{jj} = E_0 + s_j (F_0 + P T_{11}) - s_j^2 P`; each 2 x 2 block row-major.
    """
    if Bf.shape[-2:] != (4, 4) or not set(int(x) for x in k) <= {-1, 0, 1} or 0 not in set(int(x) for x in k):
        return None
    nb = Bf.shape[0]
    full = np.zeros((nb, 3, 4, 4), complex)
    full[:, np.asarray(k) + 1] = Bf
    scale = float(np.max(np.abs(full)))
    off = full[:, [0, 2], :2, :]
    if not np.all(np.isfinite(full)) or (off.size and float(np.max(np.abs(off))) > STRUCTURE_RTOL * scale):
        return None
    T11, T12 = full[:, 1, :2, :2], full[:, 1, :2, 2:]
    det = T12[:, 0, 0] * T12[:, 1, 1] - T12[:, 0, 1] * T12[:, 1, 0]
    if np.any(np.abs(det) <= 1e-12 * np.max(np.abs(T12), axis=(-2, -1)) ** 2):
        return None
    P = np.linalg.inv(T12)
    PT = P @ T11
    B21, B22 = full[:, :, 2:, :2], full[:, :, 2:, 2:]
    E = B21 - B22 @ PT[:, None]
    F = B22 @ P[:, None]
    C = np.concatenate([P[:, None], PT[:, None], E, F], axis=1)  # (nb, 8, 2, 2)
    return np.ascontiguousarray(C.reshape(nb, 8, 4))


def mcf(C: np.ndarray, K: int, omega: float, sig: np.ndarray, prev: np.ndarray, rule: np.ndarray,
        centre: np.ndarray, scale: np.ndarray, tol: float, maxit: int, maxshift: int, dup: float,
        vectors: bool = False
        ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`hill_mcf` with the arrays made contiguous and typed; returns ``lam, vec, status, iters, moves``."""
    sig = np.ascontiguousarray(sig, np.complex128)
    nb, ne = sig.shape
    lam = np.empty((nb, ne), np.complex128)
    vec = np.empty((nb, ne, 4) if vectors else (1, 1, 4), np.complex128)
    status = np.ones((nb, ne), np.int64)
    iters = np.zeros((nb, ne), np.int64)
    moves = np.zeros((nb, ne), np.int64)
    hill_mcf(np.ascontiguousarray(C, np.complex128), np.int64(K), float(omega), sig,
             np.ascontiguousarray(prev, np.int64), np.ascontiguousarray(rule, np.int64),
             np.ascontiguousarray(centre, np.float64), np.ascontiguousarray(scale, np.float64), float(tol),
             np.int64(maxit), np.int64(maxshift), float(dup), bool(vectors), lam, vec, status, iters, moves)
    return lam, (vec if vectors else None), status, iters, moves
