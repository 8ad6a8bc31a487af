r"""The whole Floquet spectrum by multiple shooting: eigenvalues of a product without forming it.

The monodromy is a product of M segment propagators (shooting factors),
:math:`\Phi(T) = F_{M-1}\cdots F_1F_0`, each the ordered product of the step
propagators over :math:`T/M`.  Forming the product loses every multiplier
below about :math:`10^{-16}` of the largest (a stiff system spreads them over
hundreds of orders of magnitude).  Instead the eigenvalues are taken from the
block-cyclic (lifted) matrix

.. math::

    Z = \begin{bmatrix} 0 & & & \hat F_{M-1}\\ \hat F_0 & 0 & & \\
        & \ddots & \ddots & \\ & & \hat F_{M-2} & 0\end{bmatrix},
    \qquad \hat F_i = e^{-\ell_i}F_i,\qquad
    z^M = e^{-\sum_i\ell_i}\rho ,

whose eigenvalues are the M-th roots of the (scaled) multipliers; the
eigenvector block :math:`v_0` of a root is the Floquet mode at t = 0.  The
standard QR algorithm on Z is, up to a permutation and the choice of shifts,
the periodic QR algorithm on the factors (Kressner, Numer. Math. 103 (2006)
461-483), so it shares its backward stability with respect to each factor:
with every factor's condition number bounded (:data:`FACTOR_COND`), the roots
spread over only :math:`(\rho_{max}/\rho_{min})^{1/M}` and every multiplier
comes with a relative accuracy of about :math:`M\epsilon\kappa_j`
(:math:`\kappa_j` the condition number of the root), whatever its size.
Multipliers of equal modulus are separated by their phases, as by any
eigenvalue solver.  One root per multiplier is kept: the one whose
:math:`M\arg z` lies in a window of width :math:`2\pi` placed in the largest
gap of the multipliers' phases.

The segments are chosen a posteriori: pairs of step propagators are
multiplied level by level (as in :mod:`.product`) while every block keeps a
2-norm condition number below :data:`FACTOR_COND`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import ParameterError
from .expm import normalise

__all__ = ["FACTOR_COND", "MAX_LIFTED", "ProductEigen", "group_factors", "product_eigen"]

#: Largest 2-norm condition number of one shooting factor.
FACTOR_COND = 1e6
#: Largest order M N of the lifted matrix (dense eigenvalue problem, O((MN)^3)).
MAX_LIFTED = 2400
_EPS = np.finfo(float).eps


@dataclass(frozen=True, eq=False)
class ProductEigen:
    r"""Eigenvalues of a product of matrices, as logarithms, with their round-off bounds.

    Attributes
    ----------
    log_values
        Complex :math:`\ln\rho_j` (principal imaginary part), shape ``batch + (N,)``,
        in decreasing order of the real part.
    vectors
        Unit eigenvectors of the product (its right factor's side), shape
        ``batch + (N, N)``, column j for value j.
    log_error
        First-order bound on the error of :math:`\ln\rho_j` from round-off,
        :math:`M\,\epsilon_{\rm eff}\,\|Z\|\,\kappa_j/|z_j|`, shape ``batch + (N,)``.
    segments
        M, the number of factors.
    """

    log_values: np.ndarray
    vectors: np.ndarray
    log_error: np.ndarray
    segments: int


def _cond(F: np.ndarray) -> np.ndarray:
    s = np.linalg.svd(F, compute_uv=False)
    with np.errstate(divide="ignore"):
        return np.where(s[..., -1] > 0, s[..., 0] / s[..., -1], np.inf)


def group_factors(E: np.ndarray, log_scale: np.ndarray, max_cond: float = FACTOR_COND,
                  max_lifted: int = MAX_LIFTED) -> tuple[np.ndarray, np.ndarray, int]:
    r"""Multiply consecutive step propagators into as few factors as their conditioning allows.

    Parameters
    ----------
    E, log_scale
        Step propagators ``batch + (k, N, N)`` (later steps at higher index)
        and their log scales ``batch + (k,)``.
    max_cond
        Largest condition number of a factor (the same block size is used for
        the whole batch).
    max_lifted
        Largest M N: the blocks keep merging past ``max_cond`` while M N exceeds it.

    Returns
    -------
    F, log_F, steps_per_factor
        Factors ``batch + (M, N, N)`` (normalised), log scales ``batch + (M,)``
        and the number of steps in each factor (the last factor may hold fewer).
    """
    F, lF = normalise(E)
    lF = lF + log_scale
    N = E.shape[-1]
    per = 1
    while F.shape[-3] > 1:
        k = F.shape[-3]
        even = k - k % 2
        P, lp = normalise(F[..., 1:even:2, :, :] @ F[..., 0:even:2, :, :])
        lp = lp + lF[..., 1:even:2] + lF[..., 0:even:2]
        if k % 2:
            P = np.concatenate([P, F[..., -1:, :, :]], axis=-3)
            lp = np.concatenate([lp, lF[..., -1:]], axis=-1)
        if np.max(_cond(P), initial=0.0) > max_cond and k * N <= max_lifted:
            break
        F, lF, per = P, lp, 2 * per
    return F, lF, per


def _window_centre(phases: np.ndarray) -> float:
    """A centre c such that c + pi lies in the middle of the largest gap of ``phases`` (mod 2 pi)."""
    ph = np.sort(np.mod(phases, 2.0 * math.pi))
    if ph.size == 0:
        return 0.0
    gaps = np.diff(np.concatenate([ph, [ph[0] + 2.0 * math.pi]]))
    j = int(np.argmax(gaps))
    edge = ph[j] + 0.5 * gaps[j]
    return float(np.angle(np.exp(1j * (edge - math.pi))))


def _one(F: np.ndarray, lF: np.ndarray, extra_eps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    M, N = F.shape[0], F.shape[-1]
    if M == 1:
        Z = F[0]
    else:
        Z = np.zeros((M * N, M * N))
        for i in range(M - 1):
            Z[(i + 1) * N:(i + 2) * N, i * N:(i + 1) * N] = F[i]
        Z[:N, (M - 1) * N:] = F[M - 1]
    # left and right eigenvectors from one LAPACK call (unit 2-norm each): kappa_j = 1 / |w_j^H v_j|, the
    # root condition numbers, without inverting V (1.4-2.5 s of a 35- or 79-mode FE spectrum)
    z, WL, V = scipy.linalg.eig(Z, left=True, right=True, check_finite=False)
    with np.errstate(divide="ignore"):
        kappa = 1.0 / np.abs(np.sum(WL.conj() * V, axis=0))
    with np.errstate(divide="ignore"):
        lz = np.log(z.astype(complex))
    a = M * lz.imag  # in (-M pi, M pi]; every root of one multiplier gives the same a mod 2 pi
    if M == 1:
        sel = np.arange(N)
    else:
        # representative root: M arg z in (c - pi, c + pi], a window inside (-M pi, M pi]
        c = _window_centre(a)
        sel = np.flatnonzero(((a - c) > -math.pi) & ((a - c) <= math.pi))
        if sel.size != N:  # round-off at a window edge: the N roots nearest the window centre
            sel = np.argsort(np.abs(a - c), kind="stable")[:N]
    ls = float(np.sum(lF))
    logs = M * lz.real[sel] + ls + 1j * np.angle(np.exp(1j * a[sel]))
    vec = V[:N, sel]
    nrm = np.linalg.norm(vec, axis=0)
    vec = vec / np.where(nrm > 0, nrm, 1.0)
    normZ = float(np.max(np.linalg.norm(F, 2, axis=(-2, -1))))  # Z permutes the blocks of diag(F_i): same norm
    with np.errstate(divide="ignore", invalid="ignore"):
        err = M * (_EPS * (M * N) + extra_eps) * normZ * kappa[sel] / np.abs(z[sel])
    err = np.where(np.isfinite(lz.real[sel]), err, np.inf)
    order = np.argsort(-logs.real, kind="stable")
    return logs[order], vec[:, order], err[order]


def product_eigen(F: np.ndarray, log_F: np.ndarray, factor_eps: float = 0.0) -> ProductEigen:
    r"""Eigenvalues (as logs) and eigenvectors of :math:`e^{\sum\ell_i}F_{M-1}\cdots F_0`, batched.

    Parameters
    ----------
    F
        Factors, shape ``batch + (M, N, N)``, factor 0 applied first, each
        normalised (largest entry of order one).
    log_F
        Their log scales, shape ``batch + (M,)``.
    factor_eps
        Relative (2-norm) error of each factor, added to the eigenvalue
        solver's backward error in :attr:`ProductEigen.log_error`.
    """
    F = np.asarray(F, float)
    if F.ndim < 3 or F.shape[-1] != F.shape[-2]:
        raise ParameterError("F", F.shape, "", "shape batch + (M, N, N)")
    if not np.all(np.isfinite(F)):
        N = F.shape[-1]
        nan = np.full(F.shape[:-3] + (N,), np.nan + 0j)
        return ProductEigen(nan, np.full(F.shape[:-3] + (N, N), np.nan + 0j), np.full(nan.shape, np.inf), F.shape[-3])
    batch = F.shape[:-3]
    N = F.shape[-1]
    flatF = F.reshape((-1,) + F.shape[-3:])
    flatl = np.asarray(log_F, float).reshape(-1, F.shape[-3])
    out = [_one(f, l_, factor_eps) for f, l_ in zip(flatF, flatl)]
    logs = np.stack([o[0] for o in out]).reshape(batch + (N,))
    vecs = np.stack([o[1] for o in out]).reshape(batch + (N, N))
    errs = np.stack([o[2] for o in out]).reshape(batch + (N,))
    return ProductEigen(logs, vecs, errs, F.shape[-3])
