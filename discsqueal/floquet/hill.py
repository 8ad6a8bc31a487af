r"""Floquet exponents in the frequency domain: Hill's method, batched, with an error estimate.

For :math:`\dot x = A(t)\,x` with :math:`A(t)=\sum_k A_k e^{ik\omega t}`
(:math:`\omega = 2\pi/T` of the minimal period) a Floquet solution
:math:`x = e^{\lambda t}\sum_j c_j e^{ij\omega t}` satisfies

.. math::

    \lambda c_j = \sum_l A_{j-l}c_l - ij\omega\,c_j ,

so the Floquet exponents are eigenvalues of the Hill matrix
:math:`H_{jl} = A_{j-l} - ij\omega\,\delta_{jl}I`, truncated to the harmonics
:math:`j, l \in [-K, K]`.  Each exponent appears once per harmonic shift
(:math:`\lambda + ij\omega`); the copy whose eigenvector is centred on the
harmonic 0 (harmonic centroid in :math:`(-1/2, 1/2]`) is the best resolved and
is the one kept.  The eigenvector summed over the harmonics is the Floquet
mode at :math:`t = 0`.

**Rotating frame.**  In the disc's (body-fixed) modal coordinates the
coupling of the modes with n and n' nodal diameters carries the harmonics
:math:`|n\pm n'|\,\Omega`, up to 16 per revolution for n <= 8, so a Hill
matrix in those coordinates needs many harmonics.  Rotating each cos/sin pair
of order n by :math:`n\Omega t`, :math:`x = P(t)\,y` with
:math:`P = \mathrm{diag}(R, R)`, :math:`R` the block rotations, gives

.. math::

    \dot y = \big(P^TAP - P^T\dot P\big)\,y,

the same real parts of the exponents (P is periodic and P(0) = I), and for an
axisymmetric disc with equal doublet frequencies a *constant* matrix: then
K = 0 is exact.  A frequency split or a perturbed (FE) mode set leaves small
harmonics; each pair's frame (body, or rotating in either sense) is the one
that leaves the least time-varying content in its own block
(:func:`frame_pairs`, from the ``"n=4,m=0 ..."`` labels).

**Error estimate.**  The exponents are also computed with K + 4 harmonics;
the difference (per exponent, sorted by real part) plus a round-off floor of
1e-14 times the reference frequency is the error estimate of the K result.
Hill truncations converge geometrically, so the difference bounds the error
once the exponent is resolved.  Harmonics that neither truncation couples
(round-off harmonics of an FE projection, dropped below :data:`DROP_RTOL`, and
those beyond 2(K + 4)) add a resonance-aware bound (:func:`_dropped_shift`).

**Fast path.**  For a small system with few harmonics (the doublet: 4 states,
harmonics 0, +-1 of the fundamental, so the Hill matrix is block-tridiagonal)
only the N wanted exponents are computed, by shift-invert / Rayleigh-quotient
iteration on the banded Hill matrix (:func:`_fast_solve`, compiled kernel
:mod:`.hill_kernels`), started from the eigenpairs of the mean matrix B_0 (the
vector at harmonic 0), N / 2 of them for a real system (the rest by
conjugation); K + 4 starts from the K eigenpairs.  Where the system's first
block row is constant (the rotating-frame doublet: y2 of each harmonic follows
from y1 of the same harmonic), a matrix continued fraction on 2 x 2 blocks with
Newton's method comes first (:mod:`.continued_fraction`, each entry of a batch
started from its neighbour's exponents, :func:`_neighbours`): the same
truncated Hill eigenvalues, about 10x cheaper per map; what it does not resolve
goes to the shift-invert iteration.  The same iteration runs
on the dense Hill matrix where the band is too wide for the banded kernel
(FE-backed doublets: a Hessenberg reduction, then O(M^2) solves) and, with
a LAPACK LU per solve, on small matrices while numba is not loaded (a single
point): :func:`_fast_mode`.  The copy kept is the dense
path's: the window rule where it applies (:func:`_window_rule`), else the
eigenvector rule.  An entry takes the dense eigen-decomposition instead when
an iteration does not converge, does not settle on the wanted copy, two
starts find the same exponent (after retries with fixed first shifts,
:data:`FAST_TRIES`), a conjugate half leaves its half plane, or the real parts
miss Liouville's identity (their sum is Re tr B_0) by more than
:data:`FAST_TRACE` times the summed error estimates; :attr:`HillExponents.fast`
records which.  ``hill_exponents(..., fast=False)`` is the dense path alone.
"""

from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..errors import ParameterError, check_int
from ..reduced.periodic import PeriodicSystem

__all__ = ["DEFAULT_HARMONICS", "DROP_RTOL", "EXTRA_HARMONICS", "HillExponents", "active_fourier", "choose_frame",
           "frame_pairs", "hill_exponents", "rotated_fourier", "transformed_state"]

#: Default truncation K (harmonics of the minimal period on each side of 0).
DEFAULT_HARMONICS = 12
#: The error estimate compares K with K + EXTRA_HARMONICS harmonics.
EXTRA_HARMONICS = 4
#: Harmonics below this times the largest coefficient are dropped (exact zeros of an axisymmetric disc).
ACTIVE_RTOL = 1e-12
#: Round-off floor of the error estimate, times the reference frequency.
NOISE = 1e-14
#: Harmonics whose coefficient norms sum to at most this times the norm of the mean matrix are dropped
#: (the FE projection's round-off, 7e-12 per harmonic on the five-bolt disc); the bound of their
#: effect (:func:`_dropped_shift`) is added to the error estimate.
DROP_RTOL = 1e-10
#: Harmonics that would lower the fundamental (not multiples of the common divisor of the harmonics above
#: this times the norm of the mean matrix) are dropped too while their norms sum to at most this: an FE mode
#: set's near-degenerate doublets (splits at the solver's 1e-10 floor, their basis set by round-off) carry
#: harmonics of every order at 3e-12 to 2e-10 of the mean (the five-bolt test disc, two eigensolvers), which
#: would set the fundamental to Omega where the holes' harmonics are at 5 Omega and need five times the
#: harmonics; their effect enters the error estimate as the others' (:func:`_dropped_shift`).
FUNDAMENTAL_RTOL = 1e-8
#: Batch entries per eigen-decomposition call (memory of the complex Hill matrices).
CHUNK_BYTES = 64 * 2**20
#: Fast path (:func:`_fast_solve`) for systems whose Hill matrix has at most this many rows per band block
#: (state size times the highest active harmonic: 4 for the doublet); larger ones take the dense path.
FAST_MAX_BAND = 8
#: Smallest batch for which the fast path loads numba (its import and cache load cost 1.5-4 s) when it is
#: not loaded yet: a single-point ``discsqueal stability`` takes the LU path (:data:`LU_RQI_MAX_ROWS`), as
#: :data:`~discsqueal.floquet.expm.COMPILED_MIN_BATCH` keeps single points off the compiled expm.
FAST_MIN_BATCH = 8
#: Fast path: an eigenpair has converged when its residual is at most this times the matrix scale.
FAST_RTOL = 1e-12
#: Fast path, continued fraction (:mod:`.continued_fraction`): at most this many Newton passes per start.
MCF_MAXIT = 20
#: Fast path: at most this many shift-invert solves per exponent, and moves to the wanted copy.
FAST_MAXIT = 40
FAST_MAXSHIFT = 4
#: Fast path: the tries per entry, each the number of first solves at the fixed start shift before the
#: Rayleigh quotient takes over (an entry whose two starts found one exponent is retried with the next).
FAST_TRIES = (0, 2, 5)
#: Dense Rayleigh-quotient paths (:func:`_dense_rqi`): systems of at most this many states (N / 2 exponents
#: iterated, each against one dense eigen-decomposition of all).  The Hessenberg one serves blocks too wide for
#: the banded kernel (an FE-backed doublet: 4 states, harmonics up to 48 of the revolution, so K = 48 gives 388
#: rows): one reduction (14 ms) and O(M^2) solves, 31-39 ms an entry against about 100 ms dense.
DENSE_RQI_MAX_STATES = 8
#: LAPACK-LU Rayleigh-quotient path (:func:`_dense_rqi` ``solver="lu"``): Hill matrices (at K + 4) of at most
#: this many rows of systems the compiled kernels do not take (numba not loaded for a single point, or not
#: installed): a single doublet point has 100 and 116 rows at K = 12 and 16, 0.2 ms per LU against 11-22 ms
#: for the dense path's eigen-decomposition with vectors.
LU_RQI_MAX_ROWS = 200
#: Fast paths: a pivot of magnitude exactly 0 is replaced by this times the matrix scale (an exact eigenvalue as
#: shift).
PIVOT_TINY = 2.0 ** -52
#: Fast path: two exponents closer than this times the matrix scale are one exponent found twice.
FAST_DUPLICATE = 1e-9
#: Fast path: the real parts must sum to Re tr B_0 (Liouville) within this many times the summed error
#: estimates plus :data:`FAST_TRACE_FLOOR` times the matrix scale.
FAST_TRACE = 10.0
FAST_TRACE_FLOOR = 1e-11

_LABEL = re.compile(r"^n=(\d+),m=(\d+)\b")


@dataclass(frozen=True, eq=False)
class HillExponents:
    r"""Hill's-method Floquet exponents of a batch of periodic systems.

    Attributes
    ----------
    exponents
        Complex, shape ``batch + (N,)``, 1/s, sorted by decreasing real part.
        The imaginary parts are known modulo :math:`2\pi/T` of the revolution.
    errors
        Shape ``batch + (N,)``, 1/s: the K versus K + 4 difference of each
        (sorted) real part plus the round-off floor; None without an estimate.
    vectors
        Shape ``batch + (N, N)`` (column j for exponent j): the Floquet modes
        at t = 0, unit norm, in the state coordinates of the system; None
        unless asked for.
    harmonics
        Truncation K used (0 where the transformed system is constant: exact).
    fundamental
        :math:`\omega` in rad/s of the Hill harmonics (minimal period of the
        transformed system).
    pairs
        The rotated coordinate pairs ``(i, j, s n)`` (s = +-1 the sense).
    centred
        Bool, shape ``batch``: every kept eigenvalue had its harmonic centroid
        in (-1/2, 1/2] (one copy per exponent, no fallback).
    fast
        Bool, shape ``batch``: the entry was solved by the fast path
        (:func:`_fast_solve`, every check passed at K and K + 4); False where
        the dense eigen-decomposition solved it (or the system is constant).
    """

    exponents: np.ndarray
    errors: np.ndarray | None
    vectors: np.ndarray | None
    harmonics: int
    fundamental: float
    pairs: tuple[tuple[int, int, int], ...]
    centred: np.ndarray
    fast: np.ndarray | None = None

    @property
    def floquet_exponent(self) -> np.ndarray:
        """Largest real part, shape ``batch``."""
        return self.exponents[..., 0].real

    @property
    def error(self) -> np.ndarray | None:
        """Error estimate of :attr:`floquet_exponent`, shape ``batch``."""
        return None if self.errors is None else self.errors[..., 0]


def frame_pairs(labels: Sequence[str], m: int) -> list[tuple[int, int, int]]:
    """Coordinate pairs ``(i, j, n)`` of the doublets named by the labels (``"n=4,m=0 cos"``, ``"... sin"``).

    Two coordinates whose labels share a prefix ``n=N,m=M`` with N >= 1 form
    a pair (the first is taken as the cosine-like one); other coordinates
    (singlets, unlabelled modes, groups of another size) are left alone.
    """
    groups: dict[str, list[int]] = {}
    for i, lab in enumerate(labels[:m] if len(labels) == m else ()):
        mt = _LABEL.match(str(lab))
        if mt and int(mt.group(1)) >= 1:
            groups.setdefault(mt.group(0), []).append(i)
    out = []
    for key, idx in groups.items():
        if len(idx) == 2:
            out.append((idx[0], idx[1], int(_LABEL.match(key).group(1))))
    return out


def _samples(system: PeriodicSystem, n_max: int) -> tuple[np.ndarray, np.ndarray]:
    """A(t) at N equally spaced times of the revolution, N enough for the rotated product's harmonics."""
    T = float(system.revolution_period)
    ratio = T / system.period
    hmax = int(round(ratio * int(np.max(system.harmonics))))
    if system.form != "exact":
        hmax *= 2  # C^2
    N = 2 * (hmax + 2 * n_max) + 1
    t = np.arange(N) * (T / N)
    return t, system.state_matrix(t)


def _transform(A: np.ndarray, t: np.ndarray, m: int, pairs: Sequence[tuple[int, int, int]], Omega: float) -> np.ndarray:
    r""":math:`P^TAP - P^T\dot P` at the sample times (P = diag(R, R), rotation s n Omega t per pair).

    The rotations act on disjoint coordinate pairs, so each is applied to its rows and columns in turn
    (elementwise, instead of batched 2m x 2m products)."""
    if not pairs:
        return A
    # samples on the last axis (contiguous), so that each row and column operation is a run of them
    B = np.ascontiguousarray(np.moveaxis(A, -3, -1), dtype=np.result_type(A, float))
    for i, j, sn in pairs:
        a = sn * Omega * t
        c, s = np.cos(a), np.sin(a)
        for off in (0, m):  # P^T B: rows
            ri, rj = B[..., i + off, :, :].copy(), B[..., j + off, :, :].copy()
            B[..., i + off, :, :] = c * ri + s * rj
            B[..., j + off, :, :] = c * rj - s * ri
        for off in (0, m):  # B P: columns
            ci, cj = B[..., :, i + off, :].copy(), B[..., :, j + off, :].copy()
            B[..., :, i + off, :] = c * ci + s * cj
            B[..., :, j + off, :] = c * cj - s * ci
        for off in (0, m):  # - P^T dP/dt (constant)
            B[..., i + off, j + off, :] += sn * Omega
            B[..., j + off, i + off, :] -= sn * Omega
    return np.moveaxis(B, -1, -3)


def transformed_state(system: PeriodicSystem, t: np.ndarray, pairs: Sequence[tuple[int, int, int]]) -> np.ndarray:
    r"""The state matrix of ``system`` at times ``t`` (s) in the frame of ``pairs`` (:func:`choose_frame`):
    :math:`P^TAP - P^T\dot P`, shape ``batch + (len(t), 2m, 2m)``."""
    t = np.asarray(t, dtype=float).reshape(-1)
    return _transform(system.state_matrix(t), t, system.n_modes, pairs, 2.0 * math.pi / float(system.revolution_period))


def _dft(B: np.ndarray) -> np.ndarray:
    """Fourier coefficients over the sample axis -3 (``np.fft.fft(B, axis=-3) / N``, in its order); a real ``B`` by
    the real transform and conjugate symmetry (odd N)."""
    N = B.shape[-3]
    if np.iscomplexobj(B) or N % 2 == 0:
        return np.fft.fft(B, axis=-3) / N
    Fr = np.fft.rfft(B, axis=-3) / N
    return np.concatenate([Fr, np.conj(Fr[..., :0:-1, :, :])], axis=-3)


def rotated_fourier(system: PeriodicSystem, pairs: Sequence[tuple[int, int, int]]
                    ) -> tuple[np.ndarray, np.ndarray, float]:
    r"""Complex Fourier coefficients of the (rotated) state matrix over its minimal period.

    Returns
    -------
    k, B, omega
        Signed harmonic numbers ``(n_k,)`` of :math:`\omega` (0 included),
        coefficients ``batch + (n_k, 2m, 2m)`` with
        :math:`B(t) = \sum_k B_k e^{ik\omega t}`, and :math:`\omega` in rad/s.
    """
    k, B, omega, _ = _fourier(system, pairs, 0.0)
    return k, B, omega


def _fourier(system: PeriodicSystem, pairs: Sequence[tuple[int, int, int]], drop: float,
             samples: tuple[int, np.ndarray, np.ndarray] | None = None
             ) -> tuple[np.ndarray, np.ndarray, float, tuple[np.ndarray, np.ndarray]]:
    r""":func:`rotated_fourier` without the weakest harmonics: those whose coefficient norms sum to at most ``drop``
    times the norm of the mean :math:`B_0` (Frobenius norms; the smallest :math:`\|B_0\|` of the batch).

    An FE mode set carries
    harmonics of every order at the round-off level of the projection (3e-12
    of the mean for the five-bolt disc, at 1 Omega where the holes' own are
    at 5 Omega); kept, they would set the fundamental to Omega and need five
    times the harmonics.  Then those that would lower the fundamental below the common divisor of the
    harmonics above :data:`FUNDAMENTAL_RTOL` are dropped while their norms sum to at most that (times the
    norm of the mean).  Returns also the dropped harmonics: their
    frequencies :math:`k\Omega` (rad/s) and the Frobenius norms of their
    :math:`B_k`, shape ``batch + (n_dropped,)``, whose effect
    :func:`hill_exponents` adds to the error estimate (:func:`_dropped_shift`).
    ``samples``: ``(n_max, t, A)`` of :func:`_samples` if already taken (used when n_max matches).
    """
    n_max = max((abs(p[2]) for p in pairs), default=0)
    t, A = samples[1:] if samples is not None and samples[0] == n_max else _samples(system, n_max)
    Omega = 2.0 * math.pi / float(system.revolution_period)
    B = _transform(A, t, system.n_modes, pairs, Omega)
    N = t.size
    F = _dft(B)
    k = np.fft.fftfreq(N, d=1.0 / N).astype(int)
    mag = np.max(np.abs(F), axis=tuple(range(F.ndim - 3)) + (-2, -1)) if F.ndim > 3 else np.max(np.abs(F), axis=(-2, -1))
    scale = max(float(np.max(mag)), 1e-300)
    active = (mag > ACTIVE_RTOL * scale) | (k == 0)
    fro = np.sqrt(np.sum(np.abs(F) ** 2, axis=(-2, -1)))  # batch + (N,)
    if drop > 0.0:
        worst = np.max(fro, axis=tuple(range(fro.ndim - 1))) if fro.ndim > 1 else fro
        level = drop * float(np.min(fro[..., k == 0]))
        total = 0.0
        for a in sorted({abs(int(x)) for x in k[active] if x != 0}, key=lambda a: float(np.sum(worst[np.abs(k) == a]))):
            both = np.abs(k) == a
            w = float(np.sum(worst[both]))
            if total + w > level:
                break
            total += w
            active &= ~both
        strong = {abs(int(x)) for x in k[active] if x != 0
                  and float(np.sum(worst[np.abs(k) == abs(int(x))])) > FUNDAMENTAL_RTOL * level / drop}
        ps = math.gcd(*strong) if strong else 0
        weak = [a for a in {abs(int(x)) for x in k[active] if x != 0} if ps and a % ps]
        if weak and float(sum(np.sum(worst[np.abs(k) == a]) for a in weak)) <= FUNDAMENTAL_RTOL * level / drop:
            for a in weak:
                active &= ~(np.abs(k) == a)
    off = ~active
    dropped = (k[off] * Omega, fro[..., off])  # frequencies (rad/s) and norms, batch + (n_dropped,)
    # harmonics at the Nyquist edge cannot be told from aliasing: none are expected (N covers all)
    ka = k[active]
    p = math.gcd(*[abs(int(x)) for x in ka if x != 0]) if np.any(ka != 0) else 0
    order = np.argsort(ka)
    ka, Fa = ka[order], F[..., np.flatnonzero(active)[order], :, :]
    if p == 0:
        return np.array([0]), Fa, Omega, dropped
    return ka // p, Fa, p * Omega, dropped


def active_fourier(system: PeriodicSystem, pairs: Sequence[tuple[int, int, int]], *,
                   samples: tuple[int, np.ndarray, np.ndarray] | None = None
                   ) -> tuple[np.ndarray, np.ndarray, float, tuple[np.ndarray, np.ndarray]]:
    """The Fourier data :func:`hill_exponents` solves with: :func:`_fourier` at :data:`DROP_RTOL`."""
    return _fourier(system, pairs, DROP_RTOL, samples)


def _dropped_shift(B0: np.ndarray, dropped: tuple[np.ndarray, np.ndarray],
                   eig: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    r"""Bound of the exponent shift by the dropped harmonics, shape ``batch``.

    A harmonic :math:`B_k e^{ik\Omega t}` moves the exponents at first order
    only where it is resonant, :math:`\mu_i - \mu_j \approx ik\Omega` for two
    eigenvalues of the mean matrix :math:`B_0`; otherwise at second order,
    :math:`\|B_k\|^2 / d_k` with :math:`d_k = \min_{ij}|\mu_i - \mu_j - ik\Omega|`.
    Per harmonic :math:`\kappa\|B_k\|\min(1, \kappa\|B_k\|/d_k)`
    (:math:`\kappa` the condition number of the eigenvectors of :math:`B_0`),
    summed.  ``eig``: the eigen-decomposition of B0 if already computed.
    """
    w, nrm = dropped
    if w.size == 0 or not np.any(nrm > 0.0):
        return np.zeros(B0.shape[:-2])
    mu, V = np.linalg.eig(B0) if eig is None else eig
    with np.errstate(all="ignore"):
        kappa = np.linalg.cond(V)
    kappa = np.where(np.isfinite(kappa), kappa, np.inf)
    diff = mu[..., :, None] - mu[..., None, :]  # batch + (ns, ns)
    d = np.min(np.abs(diff[..., None, :, :] - 1j * w[:, None, None]), axis=(-2, -1))  # batch + (n_dropped,)
    a = kappa[..., None] * nrm
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = a * np.minimum(1.0, np.where(d > 0.0, a / d, np.inf))
    return np.sum(np.where(nrm > 0.0, shift, 0.0), axis=-1)


def choose_frame(system: PeriodicSystem, pairs: Sequence[tuple[int, int, int]], *,
                 samples: tuple[int, np.ndarray, np.ndarray] | None = None) -> list[tuple[int, int, int]]:
    """Per pair, body frame or rotating frame of either sense, whichever leaves the least time variation.

    The measure is the norm of the non-constant Fourier coefficients of the
    pair's own 4x4 block of the transformed state matrix (summed over the batch).
    ``samples``: as for :func:`_fourier`.
    """
    if not pairs:
        return []
    n_max = max(abs(p[2]) for p in pairs)
    t, A = samples[1:] if samples is not None and samples[0] == n_max else _samples(system, n_max)
    m = system.n_modes
    Omega = 2.0 * math.pi / float(system.revolution_period)
    out = []
    for i, j, n in pairs:
        idx = [i, j, i + m, j + m]
        Ab = A[..., idx, :][..., idx]
        # rotating frames first: a pair whose own block is time-invariant either way (no split and
        # sin(n theta_c) = 0, e.g. n = 9 under a 40 deg pad) still needs the rotation for its couplings;
        # another choice must halve the time variation to be taken
        best, score = None, math.inf
        for sn in (-n, n, 0):
            B = _transform(Ab, t, 2, [(0, 1, sn)] if sn else [], Omega)
            # norm of the non-constant Fourier coefficients, by Parseval: the samples less their mean
            r = float(np.sqrt(np.sum(np.abs(B - np.mean(B, axis=-3, keepdims=True)) ** 2) / t.size))
            if best is None or r < 0.5 * score:
                best, score = sn, r
        if best:
            out.append((i, j, best))
    return out


def _far(k: np.ndarray, B: np.ndarray, omega: float, K: int) -> tuple[np.ndarray, np.ndarray]:
    """The harmonics neither the K nor the K + 4 truncation couples (|k| > 2(K + 4)): frequencies (rad/s) and norms."""
    far = np.abs(k) > 2 * (K + EXTRA_HARMONICS)
    return k[far] * omega, np.sqrt(np.sum(np.abs(B[..., far, :, :]) ** 2, axis=(-2, -1)))


def _hill_matrix(k: np.ndarray, B: np.ndarray, omega: float, K: int) -> np.ndarray:
    """Hill matrices ``batch + (M, M)``, M = N(2K+1)."""
    ns = B.shape[-1]
    nh = 2 * K + 1
    batch = B.shape[:-3]
    inside = np.abs(k) <= 2 * K
    ext = np.zeros(batch + (4 * K + 1, ns, ns), complex)  # B_d, d = -2K..2K (zeros where absent)
    ext[..., k[inside] + 2 * K, :, :] = B[..., inside, :, :]
    a = np.arange(nh)
    H = np.swapaxes(ext[..., a[:, None] - a[None, :] + 2 * K, :, :], -3, -2)  # batch + (nh, ns, nh, ns)
    H = np.ascontiguousarray(H)
    eye = np.eye(ns)
    for r in range(nh):
        H[..., r, :, r, :] -= 1j * (r - K) * omega * eye
    return H.reshape(batch + (nh * ns, nh * ns))


def _unitary_real_hill(k: np.ndarray, B: np.ndarray, omega: float, K: int) -> np.ndarray:
    r"""The Hill matrix of one real system ``B`` ``(nk, ns, ns)`` in the orthonormal real basis of
    :func:`_unitary_real`: :math:`U^H H U`, real (M, M)."""
    ns = B.shape[-1]
    nh = 2 * K + 1
    H = _hill_matrix(k, B, omega, K).reshape(nh, ns, nh, ns)
    j = np.arange(1, K + 1)
    p, q = K + j, K - j
    r2 = math.sqrt(2.0)
    C = np.empty_like(H)
    C[:, :, 0] = H[:, :, K]
    C[:, :, 1::2] = (H[:, :, p] + H[:, :, q]) / r2
    C[:, :, 2::2] = 1j * (H[:, :, q] - H[:, :, p]) / r2
    R = np.empty_like(C)
    R[0] = C[K]
    R[1::2] = (C[p] + C[q]) / r2
    R[2::2] = 1j * (C[p] - C[q]) / r2
    return R.real.reshape(nh * ns, nh * ns)


#: Two kept eigenvalues are copies of one exponent when they differ by i m omega (m != 0) within this times
#: (omega + |lambda|): :func:`_central`.
COPY_RTOL = 1e-7


def _central(H: np.ndarray, ns: int, K: int, vectors: bool, omega: float
             ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """The N centred eigenvalues of each Hill matrix (and the Floquet modes at t = 0).

    Eigenvalues are taken in the order of their harmonic centroid's distance from 0, those in (-1/2, 1/2]
    first, skipping a copy (a difference of i m omega, m != 0, :data:`COPY_RTOL`) of one already kept.  The
    skip matters where exponents sit at Im = omega / 2 (a parametric resonance tongue: the Mathieu
    equation's, multipliers real and negative): the copies at +-omega / 2 both have centroids near +-1/2, and
    round-off decided which of them came first, so that one exponent could be kept twice and the other lost.
    """
    nh = 2 * K + 1
    if K == 0:
        if vectors:
            lam, V = np.linalg.eig(H)
            return lam, V / np.linalg.norm(V, axis=-2, keepdims=True), np.ones(H.shape[:-2], bool)
        return np.linalg.eigvals(H), None, np.ones(H.shape[:-2], bool)
    lam, V = np.linalg.eig(H)
    Vh = V.reshape(V.shape[:-2] + (nh, ns, V.shape[-1]))
    w = np.sum(np.abs(Vh) ** 2, axis=-2)  # batch + (nh, M)
    j = np.arange(-K, K + 1, dtype=float)
    cen = np.einsum("...hm,h->...m", w, j) / np.sum(w, axis=-2)
    inside = (cen > -0.5) & (cen <= 0.5)
    key = np.where(inside, np.abs(cen), 1.0 + np.abs(cen))
    order = np.argsort(key, axis=-1, kind="stable")
    sel = order[..., :ns].copy()
    centred = np.sum(inside, axis=-1) == ns
    lam_s = np.take_along_axis(lam, sel, axis=-1)
    dup = np.any(_copy_of(lam_s[..., :, None], lam_s[..., None, :], omega), axis=(-2, -1))
    if np.any(dup):
        flat_sel = sel.reshape(-1, ns)
        flat_order = order.reshape(-1, order.shape[-1])
        flat_lam = lam.reshape(-1, lam.shape[-1])
        flat_in = inside.reshape(-1, inside.shape[-1])
        flat_c = centred.reshape(-1)
        for e in np.flatnonzero(dup.reshape(-1)):
            kept: list[int] = []
            for i in flat_order[e]:
                z = flat_lam[e, i]
                if not np.any(_copy_of(z, flat_lam[e, kept], omega)):
                    kept.append(int(i))
                    if len(kept) == ns:
                        break
            if len(kept) == ns:
                flat_sel[e] = kept
                flat_c[e] = bool(np.all(flat_in[e, kept]))
        sel = flat_sel.reshape(sel.shape)
        centred = flat_c.reshape(centred.shape)
        lam_s = np.take_along_axis(lam, sel, axis=-1)
    if not vectors:
        return lam_s, None, centred
    x0 = np.sum(Vh, axis=-3)  # batch + (ns, M): sum over harmonics = the mode at t = 0
    x0 = np.take_along_axis(x0, sel[..., None, :], axis=-1)
    x0 = x0 / np.linalg.norm(x0, axis=-2, keepdims=True)
    return lam_s, x0, centred


def _copy_of(a: np.ndarray | complex, b: np.ndarray | complex, omega: float) -> np.ndarray:
    """Whether ``a - b`` is ``i m omega`` with m != 0 within :data:`COPY_RTOL` (broadcast)."""
    d = np.asarray(a) - np.asarray(b)
    m = np.round(d.imag / omega)
    tol = COPY_RTOL * (omega + np.abs(a))
    return (m != 0) & (np.abs(d.real) <= tol) & (np.abs(d.imag - m * omega) <= tol)


def _real_form(H: np.ndarray, ns: int, K: int) -> np.ndarray:
    """The same operator in the real basis 1, cos jwt, sin jwt (a real matrix for a real system: half the cost)."""
    nh = 2 * K + 1
    V = H.reshape(H.shape[:-2] + (nh, ns, nh, ns))
    j = np.arange(1, K + 1)
    p, q = K + j, K - j

    def cols(X: np.ndarray) -> np.ndarray:  # X U (column harmonic axis -2)
        c0 = X[..., K:K + 1, :]
        ca = 0.5 * (X[..., p, :] + X[..., q, :])
        cb = 0.5j * (X[..., q, :] - X[..., p, :])
        return np.concatenate([c0, np.stack([ca, cb], -2).reshape(X.shape[:-2] + (2 * K, ns))], -2)

    W = cols(V)
    r0 = W[..., K:K + 1, :, :, :]
    ra = W[..., p, :, :, :] + W[..., q, :, :, :]
    rb = 1j * (W[..., p, :, :, :] - W[..., q, :, :, :])
    R = np.concatenate([r0, np.stack([ra, rb], -4).reshape(W.shape[:-4] + (2 * K,) + W.shape[-3:])], -4)
    return R.real.reshape(H.shape)


def _window_rule(mu: np.ndarray, K: int, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Per entry: whether the window rule of :func:`_windowed` applies at K, and the window centre c.

    It applies when the eigenvalues ``mu`` of the mean matrix B_0 lie in two
    conjugate clusters at +-c within K w / 4 and c > (K + 1) w (K >= 4).
    """
    im = np.abs(mu.imag)
    c = np.mean(im, axis=-1)
    app = (np.max(np.abs(im - c[..., None]), axis=-1) <= K * omega / 4) & (c > (K + 1) * omega) & (K >= 4)
    return app, c


def _windowed(H: np.ndarray, c: np.ndarray, ns: int, K: int, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues only, one copy per exponent from the windows (+-c - w/2, +-c + w/2].

    For entries where :func:`_window_rule` applies (a doublet, or modes of
    similar frequency): every exponent then has exactly one copy in each
    window of width w, and it lies in the well-resolved middle of its copies.
    Entries whose count comes out wrong are flagged (False) for the
    eigenvector rule.
    """
    c = c[..., None]
    lam = np.linalg.eigvals(_real_form(H, ns, K))
    up = (lam.imag > c - 0.5 * omega) & (lam.imag <= c + 0.5 * omega)
    lo = (lam.imag >= -c - 0.5 * omega) & (lam.imag < -c + 0.5 * omega)
    keep = up | lo
    good = np.sum(keep, axis=-1) == ns
    key = np.where(keep, 0, 1)
    sel = np.argsort(key, axis=-1, kind="stable")[..., :ns]
    return np.take_along_axis(lam, sel, axis=-1), good


def _solve(k: np.ndarray, B: np.ndarray, omega: float, K: int, vectors: bool
           ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """Centred exponents sorted by decreasing real part, over the batch in memory-sized chunks (dense path).

    Without vectors, the entries where the window rule applies (:func:`_window_rule`, decided per entry,
    so that an entry's result does not depend on the rest of its batch) take :func:`_windowed`; the others,
    and those it flags, the eigenvector rule (:func:`_central`).
    """
    ns = B.shape[-1]
    batch = B.shape[:-3]
    nb = int(np.prod(batch, dtype=int))
    Bf = B.reshape((nb,) + B.shape[-3:])
    i0 = int(np.flatnonzero(k == 0)[0])
    M = ns * (2 * K + 1)
    chunk = max(1, int(CHUNK_BYTES // (16 * 4 * M * M)))
    lam = np.empty((nb, ns), complex)
    vec = np.empty((nb, ns, ns), complex) if vectors else None
    cen = np.empty(nb, bool)
    for s in range(0, nb, chunk):
        H = _hill_matrix(k, Bf[s:s + chunk], omega, K)
        if vectors:
            l, v, c = _central(H, ns, K, True, omega)
        else:
            l = np.empty((H.shape[0], ns), complex)
            c = np.zeros(H.shape[0], bool)
            app, centre = _window_rule(np.linalg.eigvals(Bf[s:s + chunk, i0]), K, omega)
            if np.any(app):
                l[app], c[app] = _windowed(H[app], centre[app], ns, K, omega)
            if not np.all(c):
                bad = np.flatnonzero(~c)
                l[bad], _, c[bad] = _central(H[bad], ns, K, False, omega)
            v = None
        order = np.argsort(-l.real, axis=-1, kind="stable")
        lam[s:s + chunk] = np.take_along_axis(l, order, axis=-1)
        cen[s:s + chunk] = c
        if vectors:
            vec[s:s + chunk] = np.take_along_axis(v, order[..., None, :], axis=-1)
    return (lam.reshape(batch + (ns,)), None if vec is None else vec.reshape(batch + (ns, ns)),
            cen.reshape(batch))


def dense_rqi_applicable(k: np.ndarray, ns: int) -> bool:
    """Whether the Hessenberg Rayleigh-quotient path (:func:`_dense_rqi`) can be tried: a time-varying system of
    at most :data:`DENSE_RQI_MAX_STATES` states whose block band is too wide for the banded kernel (numba
    installed)."""
    if k.size <= 1 or ns > DENSE_RQI_MAX_STATES or ns * int(np.max(np.abs(k))) <= FAST_MAX_BAND:
        return False
    from .hill_kernels import AVAILABLE
    return AVAILABLE


def _unitary_real(x: np.ndarray, K: int, ns: int) -> np.ndarray:
    r"""Coordinates ``(..., M)`` in the orthonormal real basis 1, cos, sin of the harmonic-basis vectors ``x``
    (the basis of :func:`_real_form` with unit columns: :math:`(e_j + e_{-j})/\sqrt 2`,
    :math:`i(e_{-j} - e_j)/\sqrt 2`)."""
    xh = x.reshape(x.shape[:-1] + (2 * K + 1, ns))
    j = np.arange(1, K + 1)
    xp, xq = xh[..., K + j, :], xh[..., K - j, :]
    wa, wb = (xp + xq) / math.sqrt(2.0), 1j * (xp - xq) / math.sqrt(2.0)
    return np.concatenate([xh[..., K:K + 1, :], np.stack([wa, wb], -2).reshape(xh.shape[:-2] + (2 * K, ns))],
                          -2).reshape(x.shape)


def _unitary_harmonic(w: np.ndarray, K: int, ns: int) -> np.ndarray:
    """Inverse of :func:`_unitary_real`."""
    wh = w.reshape(w.shape[:-1] + (2 * K + 1, ns))
    wa, wb = wh[..., 1::2, :], wh[..., 2::2, :]
    xh = np.empty_like(wh, dtype=complex)
    j = np.arange(1, K + 1)
    xh[..., K, :] = wh[..., 0, :]
    xh[..., K + j, :] = (wa - 1j * wb) / math.sqrt(2.0)
    xh[..., K - j, :] = (wa + 1j * wb) / math.sqrt(2.0)
    return xh.reshape(w.shape)


def _real_times(Q: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``Q @ z`` for a real matrix and a complex vector, without a complex copy of ``Q``."""
    return np.ascontiguousarray(Q @ z.real + 1j * (Q @ z.imag))


def _lu_rqi(H: np.ndarray, s: complex, z: np.ndarray, tol: float, maxit: int, fixed: int, tiny: float
            ) -> tuple[complex, int, int]:
    """:func:`.hill_kernels.hess_rqi` on the dense complex Hill matrix, a LAPACK LU per solve (no compiled code):
    ``z`` overwritten, returns ``(s, status, solves)``."""
    import warnings

    from scipy.linalg import LinAlgWarning, lu_factor, lu_solve

    diag = np.arange(H.shape[0])
    count = 0
    while count < maxit:
        A = H.copy()
        A[diag, diag] -= s
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", LinAlgWarning)
            lu, piv = lu_factor(A, overwrite_a=True, check_finite=False)
        zero = diag[lu[diag, diag] == 0.0]
        lu[zero, zero] = tiny  # an exact eigenvalue as shift, as the kernels
        y = lu_solve((lu, piv), z, check_finite=False)
        count += 1
        ny = float(np.vdot(y, y).real)
        if not (math.isfinite(ny) and ny > 0.0):
            return s, 3, count
        if count > fixed:
            s = s + complex(np.vdot(y, z)) / ny
        z[:] = y / math.sqrt(ny)
        if not (math.isfinite(s.real) and math.isfinite(s.imag)):
            return s, 3, count
        if count > fixed and 1.0 / math.sqrt(ny) <= tol:
            return s, 0, count
    return s, 1, count


def _dense_rqi(k: np.ndarray, Bf: np.ndarray, omega: float, K: int, sig: np.ndarray, X: np.ndarray,
               rule: np.ndarray, centre: np.ndarray, scale: np.ndarray, tol: float, maxit: int, maxshift: int,
               fixed: int = 0, solver: str = "hessenberg"
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    r"""The iteration of :func:`.hill_kernels.hill_rqi` for a Hill matrix whose band is most of the matrix.

    Same arguments as :func:`.hill_kernels.rqi` except the coefficients (``k``, ``Bf`` ``(nb, nk, ns, ns)``
    of real systems, instead of the band blocks), same returns ``lam, X, status, iters, moves`` and the same statuses: 0 on
    the wanted copy, 1 no convergence in ``maxit`` solves, 2 off the wanted copy after ``maxshift`` moves,
    3 a non-finite solve.

    The Hill matrix is reduced once per entry, :math:`H = G T G^H` with :math:`G = U Q` unitary (U the
    orthonormal real basis of :func:`_unitary_real`, in which H is real, and Q its Hessenberg reduction,
    LAPACK ``dgehrd``/``dorghr``), so that every shift-invert solve of the iteration is an O(M^2)
    elimination on the real Hessenberg T (:func:`.hill_kernels.hess_rqi`) instead of an O(M^3) LU.  Norms and
    Rayleigh quotients are those of the harmonic basis (G is unitary); the copy rules and moves act on
    :math:`x = G z`.  ``solver="lu"``: the iteration on H itself with a LAPACK LU per solve
    (:func:`_lu_rqi`, no compiled code: small matrices while numba is not loaded).
    """
    nb, ne, M = X.shape
    ns = Bf.shape[-1]
    nh = 2 * K + 1
    X = np.array(X, dtype=complex)
    lam = np.empty((nb, ne), complex)
    status = np.ones((nb, ne), np.int64)
    iters = np.zeros((nb, ne), np.int64)
    moves = np.zeros((nb, ne), np.int64)
    harm = np.arange(-K, K + 1, dtype=float)
    if solver == "hessenberg":
        from scipy.linalg import hessenberg

        from .hill_kernels import hess_rqi

        Uw, ww, yw = np.empty((M, M), complex), np.empty(M, complex), np.empty(M, complex)
    for b in range(nb):
        sc = float(scale[b])
        if solver == "hessenberg":
            T, Q = hessenberg(_unitary_real_hill(k, Bf[b], omega, K), calc_q=True, overwrite_a=True,
                              check_finite=False)
            T = np.ascontiguousarray(T)

            def inward(x: np.ndarray) -> np.ndarray:  # harmonic basis -> Hessenberg coordinates
                return _real_times(Q.T, _unitary_real(x, K, ns))

            def outward(z: np.ndarray) -> np.ndarray:
                return _unitary_harmonic(_real_times(Q, z), K, ns)

            def run(s: complex, z: np.ndarray, n: int, f: int) -> tuple[complex, int, int]:
                return hess_rqi(T, s, z, tol * sc, n, f, PIVOT_TINY * sc, Uw, ww, yw)
        else:
            H = _hill_matrix(k, Bf[b:b + 1], omega, K)[0]

            def inward(x: np.ndarray) -> np.ndarray:
                return np.array(x, dtype=complex)

            outward = inward

            def run(s: complex, z: np.ndarray, n: int, f: int) -> tuple[complex, int, int]:
                return _lu_rqi(H, s, z, tol * sc, n, f, PIVOT_TINY * sc)
        for e in range(ne):
            x = X[b, e]
            nx = float(np.linalg.norm(x))
            if not (nx > 0.0 and math.isfinite(nx)):
                lam[b, e], status[b, e] = sig[b, e], 3
                continue
            z = inward(x / nx)
            s = complex(sig[b, e])
            it = shifts = 0
            while True:
                s, st, used = run(s, z, maxit - it, max(fixed - it, 0))
                it += used
                x = outward(z)
                if st != 0:
                    break
                if rule[b] == 1:
                    c = float(centre[b])
                    m = (int(math.floor((c + 0.5 * omega - s.imag) / omega)) if s.imag > 0.0
                         else int(math.ceil((-c - 0.5 * omega - s.imag) / omega)))
                else:
                    w = np.sum(np.abs(x.reshape(nh, ns)) ** 2, axis=-1)
                    m = int(math.ceil(float(harm @ w / np.sum(w)) - 0.5))
                if m == 0:
                    break
                if shifts >= maxshift:
                    st = 2
                    break
                xh = np.zeros((nh, ns), complex)  # the copy lambda + i m omega: c_j -> c_{j+m}
                src = np.arange(nh) + m
                inside = (src >= 0) & (src < nh)
                xh[inside] = x.reshape(nh, ns)[src[inside]]
                nx = float(np.linalg.norm(xh))
                if not nx > 0.0:
                    st = 2
                    break
                z = inward(xh.reshape(M) / nx)
                s = s + 1j * m * omega
                shifts += 1
            lam[b, e], X[b, e], status[b, e], iters[b, e], moves[b, e] = s, x, st, it, shifts
    return lam, X, status, iters, moves


def _fast_mode(k: np.ndarray, ns: int, batch: int, K: int) -> str | None:
    """The fast path's solver (:func:`_fast_solve`) for a time-varying system, or None (the dense path)."""
    if fast_applicable(k, ns, batch):
        return "banded"
    if dense_rqi_applicable(k, ns):
        return "hessenberg"
    if ns <= DENSE_RQI_MAX_STATES and ns * (2 * (K + EXTRA_HARMONICS) + 1) <= LU_RQI_MAX_ROWS:
        return "lu"
    return None


def fast_applicable(k: np.ndarray, ns: int, batch: int = FAST_MIN_BATCH) -> bool:
    """Whether the fast path can be tried: a time-varying system with a narrow block band (numba installed),
    and a batch of at least :data:`FAST_MIN_BATCH` entries unless numba is loaded already."""
    if k.size <= 1 or ns * int(np.max(np.abs(k))) > FAST_MAX_BAND:
        return False
    if batch < FAST_MIN_BATCH and "numba" not in sys.modules:
        return False
    from .hill_kernels import AVAILABLE
    return AVAILABLE


def _matrix_scale(Bf: np.ndarray, K: int, omega: float) -> np.ndarray:
    """Scale of the Hill matrices ``(nb,)``: summed Frobenius norms of the coefficients plus K w."""
    return np.sum(np.sqrt(np.sum(np.abs(Bf) ** 2, axis=(-2, -1))), axis=-1) + K * omega


def _halves(Bf: np.ndarray, k: np.ndarray, mu: np.ndarray, i0: int) -> np.ndarray | None:
    """Starts of the upper half plane, ``(nb, ns/2)`` indices into mu, where conjugation gives the rest.

    A real system (B_0 real, B_-k = conj(B_k)) has its exponents in conjugate pairs, the conjugate copy
    with the harmonic centroid negated and the window mirrored; None unless every entry is real and has
    exactly ns/2 eigenvalues of B_0 above the real axis.
    """
    ns = Bf.shape[-1]
    if ns % 2:
        return None
    nrm = np.max(np.abs(Bf))
    if np.max(np.abs(Bf[:, i0].imag), initial=0.0) > 1e-14 * nrm:
        return None
    pos = {int(x): c for c, x in enumerate(k)}
    if any(-x not in pos for x in pos) or any(
            np.max(np.abs(Bf[:, pos[-x]] - np.conj(Bf[:, pos[x]]))) > 1e-14 * nrm for x in pos if x > 0):
        return None
    up = mu.imag > 0.0
    if not np.all(np.sum(up, axis=-1) == ns // 2):
        return None
    return np.argsort(~up, axis=-1, kind="stable")[:, :ns // 2]


def _fast_solve(k: np.ndarray, Bf: np.ndarray, omega: float, K: int, mu: np.ndarray, V: np.ndarray,
                sel: np.ndarray, half: bool, start: tuple[np.ndarray, np.ndarray, int] | None, vectors: bool,
                mode: str = "banded", prev: np.ndarray | None = None, coeffs: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, tuple[np.ndarray, np.ndarray, int]]:
    r"""The N exponents of each truncated Hill matrix by Rayleigh-quotient iteration (:mod:`.hill_kernels`).

    The matrix is block-banded (harmonics :math:`|k| \le p`), so each shift-invert solve is a banded LU
    of :math:`O(N^3 p^2 K)` instead of the :math:`O(N^3 K^3)` of the dense eigen-decomposition, and only N
    exponents (N / 2 for a real system, the rest by conjugation) are computed.  Starts: the eigenpairs of
    B_0 (``mu``, ``V``; vector at harmonic 0), or ``start`` (eigenvalues, Hill eigenvectors and their K:
    the K result as start of K + 4, the vectors padded with zeros).  The copy kept is that of the dense
    path: the window rule where it applies (:func:`_window_rule`) and no modes are asked for, else the
    eigenvector rule (centroid in (-1/2, 1/2]).  With ``mode="banded"`` and ``coeffs`` (a constant first block
    row: :func:`mcf_coefficients`, computed once per :func:`hill_exponents` call) the continued fraction (:mod:`.continued_fraction`) runs first, each entry
    started from ``prev`` (its neighbour's exponents, :func:`_neighbours`; only without ``start``), and only
    the entries it leaves unresolved take the shift-invert tries (their Hill vectors are returned; those
    of the continued fraction's entries are zero, and a later truncation starts them from the mean
    matrix's eigenvectors).  ``mode``: ``"banded"`` (the banded kernel), or the same
    iteration on the dense matrix (:func:`_dense_rqi`), ``"hessenberg"`` for a band too wide for the banded
    kernel, ``"lu"`` for a small matrix while the compiled kernels are not loaded.

    Returns exponents ``(nb, N)`` (unsorted), the Floquet modes at t = 0 ``(nb, N, N)`` (columns) or None,
    ``ok`` ``(nb,)`` (every start converged on its wanted copy, the conjugate halves are in their half
    planes, no exponent was found twice) and the start for the next truncation.
    """
    nb, _, ns, _ = Bf.shape
    p = int(np.max(np.abs(k)))
    nh = 2 * K + 1
    if mode != "banded":
        def kernel(idx: np.ndarray, *args: Any) -> tuple[np.ndarray, ...]:
            return _dense_rqi(k, Bf[idx], omega, K, *args, solver=mode)
    else:
        from .hill_kernels import rqi

        C = np.zeros((nb, 2 * p + 1, ns, ns), complex)
        C[:, k + p] = Bf

        def kernel(idx: np.ndarray, *args: Any) -> tuple[np.ndarray, ...]:
            return rqi(C[idx], p, K, omega, *args)
    ne = sel.shape[-1]
    X = np.zeros((nb, ne, nh, ns), complex)
    mean_vectors = np.swapaxes(np.take_along_axis(V, sel[:, None, :], axis=-1), -1, -2)  # (nb, ne, ns)
    if start is None:
        sig = np.take_along_axis(mu, sel, axis=-1)
        X[:, :, K, :] = mean_vectors
    else:
        sig, Xp, Kp = start
        X[:, :, K - Kp:K + Kp + 1, :] = Xp.reshape(nb, ne, 2 * Kp + 1, ns)
        blank = ~np.any(Xp != 0.0, axis=-1)  # entries the continued fraction solved: no Hill vector
        X[blank, K, :] = mean_vectors[blank]
    rule, centre = _window_rule(mu, K, omega)
    if vectors:  # as the dense path (:func:`_solve`): with the modes, the eigenvector rule throughout
        rule = np.zeros_like(rule)
    scale = _matrix_scale(Bf, K, omega)
    X = X.reshape(nb, ne, nh * ns)
    lam = np.empty((nb, ne), complex)
    Xo = np.zeros_like(X)
    ok = np.zeros(nb, bool)
    todo = np.arange(nb)
    x0 = np.zeros((nb, ne, ns), complex) if vectors else None

    def checked(idx: np.ndarray, l: np.ndarray, status: np.ndarray) -> np.ndarray:
        good = np.all(status == 0, axis=-1)
        if half:
            good &= np.all(l.imag > 0.0, axis=-1)
        full = np.concatenate([l, np.conj(l)], axis=-1) if half else l
        d = np.abs(full[:, :, None] - full[:, None, :]) + np.where(np.eye(ns, dtype=bool), np.inf, 0.0)
        return good & np.all(d > FAST_DUPLICATE * scale[idx, None, None], axis=(-2, -1))

    if coeffs is not None and mode == "banded":  # the continued fraction first; the rest to shift-invert
        from .continued_fraction import mcf

        l, v, status, _, _ = mcf(coeffs, K, omega, sig, prev if start is None and prev is not None
                                 else np.full(nb, -1), rule, centre, scale, FAST_RTOL, MCF_MAXIT, FAST_MAXSHIFT,
                                 FAST_DUPLICATE, vectors)
        ok = checked(todo, l, status)
        lam[:] = l
        if vectors:
            x0[ok] = v[ok]
        todo = np.flatnonzero(~ok)
    for fixed in FAST_TRIES if todo.size else ():
        l, x, status, _, _ = kernel(todo, sig[todo], X[todo], rule[todo], centre[todo], scale[todo],
                                    FAST_RTOL, FAST_MAXIT, FAST_MAXSHIFT, fixed)
        good = checked(todo, l, status)
        lam[todo], Xo[todo], ok[todo] = l, x, good
        if vectors:
            x0[todo] = np.sum(x.reshape(todo.size, ne, nh, ns), axis=-2)  # the Floquet mode at t = 0
        todo = todo[~good]
        if not todo.size:
            break
    full = np.concatenate([lam, np.conj(lam)], axis=-1) if half else lam
    vec = None
    if vectors:
        if half:
            x0 = np.concatenate([x0, np.conj(x0)], axis=1)
        vec = np.swapaxes(x0 / np.linalg.norm(x0, axis=-1, keepdims=True), -1, -2)
    return full, vec, ok, (lam, Xo, K)


def mcf_coefficients(k: np.ndarray, Bf: np.ndarray) -> np.ndarray | None:
    """The continued-fraction kernel's coefficients (:func:`.continued_fraction.coefficients`) where it applies
    (a doublet-sized system, 4 states, harmonics 0 and +-1 only, a constant first block row; numba installed),
    else None."""
    if Bf.shape[-1] != 4 or k.size <= 1 or int(np.max(np.abs(k))) != 1:
        return None
    from . import continued_fraction

    return continued_fraction.coefficients(k, Bf) if continued_fraction.AVAILABLE else None


def _neighbours(batch: tuple[int, ...]) -> np.ndarray | None:
    """Per entry of a C-ordered batch, the entry one step back along its last axis with a nonzero index (the
    continued fraction's start, :mod:`.continued_fraction`); -1 for the first entry; None for a single one."""
    nb = int(np.prod(batch, dtype=int))
    if nb <= 1:
        return None
    idx = np.arange(nb)
    prev = np.full(nb, -1)
    strides = np.cumprod((1,) + tuple(batch[::-1]))[:-1][::-1]
    for a, i in enumerate(np.unravel_index(idx, batch)):
        prev = np.where(i > 0, idx - strides[a], prev)
    return prev


def _trace_ok(lam: np.ndarray, B0: np.ndarray, slack: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Liouville: the real parts of the N exponents sum to Re tr B_0, within ``slack`` (summed error estimates)."""
    tr = np.trace(B0, axis1=-2, axis2=-1).real
    return np.abs(np.sum(lam.real, axis=-1) - tr) <= FAST_TRACE * slack + FAST_TRACE_FLOOR * scale


def hill_exponents(
    system: PeriodicSystem,
    harmonics: int = DEFAULT_HARMONICS,
    *,
    frame: str | Sequence[tuple[int, int, int]] = "auto",
    estimate: bool = True,
    vectors: bool = False,
    fast: bool = True,
) -> HillExponents:
    r"""All Floquet exponents of a (batched) :class:`~discsqueal.reduced.periodic.PeriodicSystem` by Hill's method.

    Parameters
    ----------
    system
        The periodic system (its state ``form`` is used, so the exponents are
        those of the time-stepping methods of the same system).
    harmonics
        Truncation K >= 0: harmonics :math:`-K..K` of the minimal period of
        the transformed system (ignored where it is constant: K = 0 is exact).
    frame
        ``"auto"``: rotate the doublet pairs named by the labels where that
        leaves less time variation (:func:`frame_pairs`); ``"body"``: no
        rotation; or explicit pairs ``(i, j, s n)`` (rotation
        :math:`s n\Omega t` of coordinates i, j).
    estimate
        Also solve with K + :data:`EXTRA_HARMONICS` and report the difference
        as the error.
    vectors
        Also return the Floquet modes at t = 0.
    fast
        Try the fast path first (:func:`_fast_solve`: Rayleigh-quotient
        iteration on the banded Hill matrix, for small systems with few
        harmonics, :func:`fast_applicable`); every entry it does not resolve
        with all its checks passed takes the dense eigen-decomposition.
        ``False``: the dense path only.
    """
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem")
    K = check_int("harmonics", harmonics, 0, 400)
    if not isinstance(fast, (bool, np.bool_)):
        raise ParameterError("fast", fast, "", "True or False")
    if isinstance(frame, str):
        if frame not in ("auto", "body"):
            raise ParameterError("frame", frame, "", "'auto', 'body' or a list of (i, j, n) pairs")
        cand = [] if frame == "body" else frame_pairs(system.labels, system.n_modes)
        n_max = max((abs(p[2]) for p in cand), default=0)
        samples = (n_max, *_samples(system, n_max))  # one sampling for the frame choice and the coefficients
        pairs = choose_frame(system, cand, samples=samples)
    else:
        pairs = [(int(i), int(j), int(n)) for i, j, n in frame]
        m = system.n_modes
        if any(not (0 <= i < m and 0 <= j < m and i != j) for i, j, _ in pairs):
            raise ParameterError("frame", pairs, "", f"pairs of distinct coordinate indices in 0..{m - 1}")
        samples = None
    k, B, omega, dropped = active_fourier(system, pairs, samples=samples)
    constant = k.size == 1
    K_used = 0 if constant else K
    i0 = int(np.flatnonzero(k == 0)[0])
    batch = B.shape[:-3]
    ns = B.shape[-1]
    nb = int(np.prod(batch, dtype=int))
    Bf = B.reshape((nb,) + B.shape[-3:])
    eig0 = None
    done = np.zeros(nb, bool)
    mode = _fast_mode(k, ns, nb, K) if fast and not constant else None
    if mode is not None:
        B0 = Bf[:, i0]
        eig0 = np.linalg.eig(B0.real if not np.any(B0.imag) else B0)  # real: half the cost
        mu, V = eig0
        sel = _halves(Bf, k, mu, i0)
        half = sel is not None
        if not half:
            sel = np.tile(np.arange(ns), (nb, 1))
        if mode == "hessenberg" and not half:  # its real basis needs a real system
            mode = None
    if mode is not None:
        coeffs = mcf_coefficients(k, Bf) if mode == "banded" else None
        lam_f, vec_f, done, (l0, x0, _) = _fast_solve(k, Bf, omega, K, mu, V, sel, half, None, vectors, mode,
                                                      _neighbours(batch), coeffs)
        if estimate and np.any(done):  # K + 4 from the K eigenpairs
            idx = np.flatnonzero(done)
            lam2_f = np.zeros_like(lam_f)
            lam2_f[idx], _, done[idx], _ = _fast_solve(k, Bf[idx], omega, K + EXTRA_HARMONICS, mu[idx], V[idx],
                                                       sel[idx], half, (l0[idx], x0[idx], K), False, mode,
                                                       None, None if coeffs is None else coeffs[idx])
    lam = np.empty((nb, ns), complex)
    vec = np.empty((nb, ns, ns), complex) if vectors else None
    cen = np.ones(nb, bool)
    lam2 = np.empty((nb, ns), complex) if estimate and not constant else None
    floor = None
    if estimate:
        ref = np.abs(np.asarray(system.reference_frequency, float))
        floor = NOISE * np.maximum(ref, 2.0 * math.pi / float(system.revolution_period))
        floor = np.broadcast_to(floor, batch).reshape(nb)[:, None]
        # the dropped harmonics and those beyond both truncations (none where constant), one resonance-aware bound
        unseen = dropped if constant else tuple(np.concatenate([a, b], axis=-1)
                                                for a, b in zip(dropped, _far(k, B, omega, K)))
        unseen = (unseen[0], unseen[1].reshape((nb,) + unseen[1].shape[len(batch):]))
        floor = floor + _dropped_shift(Bf[:, i0], unseen, eig0)[:, None]
    if np.any(done):
        order = np.argsort(-lam_f.real, axis=-1, kind="stable")
        lam[done] = np.take_along_axis(lam_f, order, axis=-1)[done]
        if vectors:
            vec[done] = np.take_along_axis(vec_f, order[:, None, :], axis=-1)[done]
        slack = np.zeros(int(np.sum(done)))
        if lam2 is not None:
            lam2[done] = -np.sort(-lam2_f.real, axis=-1)[done]
            slack = np.sum(np.abs(lam[done].real - lam2[done].real) + floor[done], axis=-1)
        # Liouville: a wrong or missed exponent fails it; such entries go to the dense path
        done[np.flatnonzero(done)[~_trace_ok(lam[done], Bf[done, i0], slack, _matrix_scale(Bf[done], K, omega))]] = False
    bad = np.flatnonzero(~done)
    if bad.size:  # the dense path (a subset of the batch, or all of it)
        l, v, c = _solve(k, Bf[bad], omega, K_used, vectors)
        lam[bad], cen[bad] = l, c
        if vectors:
            vec[bad] = v
        if lam2 is not None:
            lam2[bad] = _solve(k, Bf[bad], omega, K + EXTRA_HARMONICS, False)[0]
    errs = None
    if estimate:
        errs = np.broadcast_to(floor, lam.shape).copy() if constant else np.abs(lam.real - lam2.real) + floor
        errs = np.where(np.isfinite(errs), errs, np.inf)
    shape = batch + (ns,)
    return HillExponents(exponents=lam.reshape(shape), errors=None if errs is None else errs.reshape(shape),
                         vectors=None if vec is None else vec.reshape(batch + (ns, ns)), harmonics=K_used,
                         fundamental=float(omega), pairs=tuple(pairs), centred=cen.reshape(batch),
                         fast=done.reshape(batch))
