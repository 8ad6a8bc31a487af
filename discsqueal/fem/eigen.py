r"""Plate modes by shift-invert block Krylov: :func:`solve_modes` -> :class:`FEModes`.

The generalized symmetric eigenproblem of the free DOFs :math:`q` (edge
conditions eliminated, :math:`u = P q`)

.. math::

    K_r q = \omega^2 M_r q, \qquad K_r = P^T K P,\ M_r = P^T M P,

is first scaled by :math:`S = \operatorname{diag}(K_r)^{-1/2}` (Argyris DOFs
mix m, 1 and 1/m^2 units; the scaling cuts round-off noise in the doublet
splits, fe-notes 7), then solved on
:math:`(\tilde K - \sigma \tilde M)^{-1}\tilde M` with one sparse LU and a
fixed start block, so identical inputs give identical bits (fe-notes 8).  For
a band, :math:`\sigma` sits at the band's centre in :math:`\omega^2`, where
the band's modes are the extreme eigenvalues of the shift-invert operator on
both sides (75-80 % of the Krylov columns of a shift at the band top); the
LU's inertia counts the eigenvalues below the centre, and the block Krylov
solver converges every Ritz pair in (and just beyond) the band
(:func:`shift_invert_modes`).  With a start block (a morphed mesh's nominal
modes) the shift is the band top and the inertia counts the band exactly.  The
earlier ARPACK path (k = 12, 24, 48, ... until the band was covered) is kept
as ``method="legacy"``.  Modes are returned at unit modal mass,
:math:`v^T M v = 1`.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import scipy.sparse as sp
import scipy.linalg as scipy_linalg
import scipy.sparse.linalg as sla

from ..errors import ParameterError, check_choice, check_int, check_nonnegative
from ..threads import one_blas_thread  # noqa: F401 - both plate theories' solvers run inside it (re-exported)
from .plate import PlateSystem, assemble_plate

#: Stages reported to a progress callback, in order.
STAGES: tuple[str, ...] = ("assembly", "factorisation", "eigensolve")

ProgressCallback = Callable[[str, float], None]


@dataclass(frozen=True, eq=False)
class FEModes:
    """Finite element plate modes.

    Attributes
    ----------
    omega
        Natural angular frequencies in rad/s, ascending, shape (n_modes,).
    vectors
        Mode shapes on all ``ndofs`` DOFs of :attr:`basis`, unit modal mass
        (``V^T M V = I``), shape (ndofs, n_modes).  Sign: the largest-magnitude
        entry of each column is positive.
    basis
        scikit-fem ``CellBasis`` for evaluation (see
        :func:`discsqueal.fem.evaluate.evaluation_matrix`).
    geometry
        Geometry the modes belong to.
    element
        ``"argyris"`` or ``"morley"``.
    ndofs
        Number of DOFs of the basis (before edge conditions).
    n_free
        Number of unknowns after eliminating the edge conditions.
    """

    omega: np.ndarray
    vectors: np.ndarray
    basis: Any
    geometry: Any
    element: str
    ndofs: int
    n_free: int

    def __post_init__(self) -> None:
        if self.vectors.shape != (self.ndofs, self.omega.size):
            raise ParameterError("FEModes.vectors", f"shape {self.vectors.shape}", "", f"shape ({self.ndofs}, {self.omega.size})")

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def frequency_hz(self) -> np.ndarray:
        """Natural frequencies in Hz, ``omega / (2 pi)``."""
        return self.omega / (2.0 * math.pi)


@dataclass(frozen=True, eq=False)
class EigenSolution:
    """Eigenpairs of ``K q = omega^2 M q``: ``omega`` ascending (rad/s), ``vectors`` M-orthonormal."""

    omega: np.ndarray
    vectors: np.ndarray
    sigma: float


def _reporter(progress: Any) -> tuple[Callable[[str], None], Callable[[], None]]:
    """(start(stage), close()) for a callback, ``True`` (tqdm on stderr) or None."""
    if progress is None or progress is False:
        return (lambda stage: None), (lambda: None)
    t0 = time.perf_counter()
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=len(STAGES), file=sys.stderr, desc="plate modes", leave=False)

        def start(stage: str) -> None:
            if bar.n or stage != STAGES[0]:
                bar.update(1)
            bar.set_postfix_str(stage)

        return start, bar.close
    if not callable(progress):
        raise ParameterError("progress", progress, "", "None, True or a callable(stage, elapsed_s)")
    return (lambda stage: progress(stage, time.perf_counter() - t0)), (lambda: progress("done", time.perf_counter() - t0))


def _start_vector(n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).standard_normal(n)


#: SuperLU options: symmetric mode (diagonal pivots, minimum degree on A^T + A).
#: On the scaled 56k-DOF disc: 1.2e7 nonzeros in L+U and 0.8 s, against 2.6e7
#: and 4.3 s for the default COLAMD with partial pivoting (fe-notes 7 measured
#: MMD_AT_PLUS_A *with* partial pivoting: more fill).
LU_OPTIONS: dict[str, Any] = {"permc_spec": "MMD_AT_PLUS_A", "diag_pivot_thresh": 0.0, "options": {"SymmetricMode": True}}


#: Largest relative residual ``|A x - b| / |b|`` of a solve with the symmetric-mode LU (a fixed random b).
#: The LDL^T without pivoting of an indefinite ``K - sigma M`` can meet a tiny pivot and grow: 7.6e-9 (smallest
#: pivot 5.7e-9 of the largest) for the coarse Mindlin five-bolt disc at the centre of its 186-mode band, where
#: the Krylov solver's backward error stalled at 4e-12 and ARPACK's frequencies were 1.4e-7 off; 4e-12 to
#: 3.5e-11 for the same matrices 1-5 % of the band away and the Kirchhoff disc's shifts.
LU_RTOL = 1e-10


def _factorise(A: sp.csc_matrix, seed: int, rtol: float = LU_RTOL) -> Any:
    """Sparse LU of the shifted matrix; falls back to SuperLU defaults (partial pivoting: no inertia) if the
    symmetric-mode factors fail a residual check on a fixed random vector."""
    lu = _symmetric_lu(A, seed, rtol)
    return lu if lu is not None else sla.splu(A)


def _symmetric_lu(A: sp.csc_matrix, seed: int, rtol: float = LU_RTOL) -> Any | None:
    """The symmetric-mode LU of ``A`` (:data:`LU_OPTIONS`) if a solve with it passes the residual check, else None."""
    b = _start_vector(A.shape[0], seed + 1)
    try:
        lu = sla.splu(A, **LU_OPTIONS)
    except RuntimeError:
        return None
    x = lu.solve(b)
    if np.all(np.isfinite(x)) and np.linalg.norm(A @ x - b) <= rtol * np.linalg.norm(b):
        return lu
    return None


#: Moves of a shift whose symmetric-mode LU failed its check (:func:`_shifted_lu`), in units of the band's
#: width in eigenvalue (upwards only from a band top).
SHIFT_MOVES = (0.02, -0.02, 0.05, -0.05)


def _shifted_lu(Ks: sp.csc_matrix, Ms: sp.csc_matrix, shift: float, width: float, seed: int, *,
                upwards: bool = False) -> tuple[Any, float]:
    """An LU of ``Ks - s Ms`` with inertia at ``s = shift`` or, where that one grew (:data:`LU_RTOL`), at a
    shift moved by :data:`SHIFT_MOVES` times ``width``; the partially pivoted LU at ``shift`` (no inertia) if
    none passes.  Returns (LU, s)."""
    A0 = (Ks - shift * Ms).tocsc()
    for m in (0.0,) + tuple(m for m in SHIFT_MOVES if m > 0 or not upwards):
        s = shift + m * width
        lu = _symmetric_lu(A0 if m == 0.0 else (Ks - s * Ms).tocsc(), seed)
        if lu is not None:
            return lu, s
    return sla.splu(A0), shift


#: Eigensolvers of :func:`shift_invert_modes`: ``"block"`` (default) and ``"legacy"`` (the
#: earlier path: ARPACK, grown k = 12, 24, 48, ...; kept as the benchmarks' baseline).
METHODS: tuple[str, ...] = ("block", "legacy")

#: Convergence of the block solver: backward error
#: ``|K x - lam M x| / ((|K|_1 + |lam| |M|_1) |x|)`` of every wanted pair.
BLOCK_TOL = 1e-12

#: Columns per block of the block solver (random start).  SuperLU's multi-column solve is cheaper
#: per column than single solves, smaller blocks converge in fewer columns; 4 was fastest on the
#: five-bolt disc (2-12 tried; >= 2 for the exactly degenerate doublets).
BLOCK_SIZE = 4


def negative_pivots(lu: Any) -> int | None:
    r"""Number of negative pivots of a symmetric-mode LU (the inertia of the factored matrix), or None.

    With diagonal pivoting (``perm_r == perm_c``) the factors of the
    symmetric :math:`A` are :math:`P A P^T = L U`, :math:`U = D L^T`, and by
    Sylvester's law of inertia the number of negative entries of
    :math:`D = \operatorname{diag}(U)` is the number of negative eigenvalues of
    :math:`A`; for :math:`A = K - \sigma M` that is the number of eigenvalues
    :math:`\lambda < \sigma` of the pencil.  None if the LU pivoted off the
    diagonal (no inertia then).
    """
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return None
    return int(np.count_nonzero(lu.U.diagonal() < 0.0))


#: :func:`_block_krylov` gives up when the largest backward error of this many exact checks in a row has not
#: come within half of its best before (a round-off floor above the tolerance), instead of growing the space
#: to its limit (285 s for the 186-mode coarse Mindlin disc whose LU had grown).
STALL_CHECKS = 6

#: Band solves (:func:`_block_krylov` with ``band``): Ritz pairs within this fraction of the band's width beyond
#: either end must have converged too before the band's are taken, so that a mode just inside an edge whose Ritz
#: value still approaches from outside is waited for.
BAND_GUARD = 0.02


def _block_krylov(Ks: sp.csc_matrix, Ms: sp.csc_matrix, lu: Any, sigma: float, *, count: int | None,
                  lowest: int | None, seed: int, tol: float = BLOCK_TOL,
                  start: np.ndarray | None = None, band: tuple[float, float] | None = None,
                  below: int | None = None) -> tuple[np.ndarray, np.ndarray] | None:
    r"""Block shift-invert Krylov (block Arnoldi) with full M-reorthogonalisation.

    The space :math:`\{X, T X, T^2 X, \dots\}`, :math:`T = (K - \sigma M)^{-1} M`,
    grows by blocks of ``p`` columns (one multi-column solve each) until the
    wanted Ritz pairs have backward error below ``tol``: the ``count``
    eigenvalues below ``sigma`` (``count`` from the inertia), the
    ``lowest`` smallest ones, or (``band = (lo, hi)`` in eigenvalues, sigma
    inside it) every one in the band and within :data:`BAND_GUARD` of its
    ends; ``below``, the inertia of :math:`K - \sigma M` if known, then checks
    that none below ``sigma`` is missing (exactly when ``lo = 0``; by Cauchy's
    interlacing no more than ``below`` Ritz values can lie below sigma).
    Returns (eigenvalues ascending, vectors), or None if the space ran out
    before they converged (the caller falls back).

    ``K`` and ``M`` are symmetric, so their CSC arrays read as CSR are the
    same matrices (no conversion).  From a random start the Ritz pairs are
    those of :math:`T` on the columns it has been applied to, from the
    Gram-Schmidt coefficients alone
    (:math:`T Q_j = \sum_i Q_i C_{ij} + Q_{j+1} R_j`, :math:`\theta` ->
    :math:`\lambda = \sigma + 1/\theta`): no product with K inside the
    loop and no projected pencil, one product with K and M of the wanted
    vectors for the backward error once their Ritz values have settled.
    ``start``: a starting block (e.g. the modes of a nearby problem on the
    same DOFs), used instead of the random one; its width sets the block
    size, and Rayleigh-Ritz on (K, M) over all columns serves (a good start
    converges in two blocks, before T has been applied to the second).
    """
    n = Ks.shape[0]
    want = count if count is not None else lowest
    if want == 0:
        return np.zeros(0), np.zeros((n, 0))
    Kc, Mc = _as_csr(Ks), _as_csr(Ms)
    knorm, mnorm = _norm1(Ks), _norm1(Ms)
    p = int(min(BLOCK_SIZE, max(1, n // 4))) if start is None else int(min(max(1, start.shape[1]), max(1, n // 4)))
    if band is not None:  # about 1.4x as many modes below the top as below the centre (plate: N ~ omega);
        want = 2 * below + 4 if below is not None else 200  # no inertia (a pivoted LU): room for 200
    max_dim = int(min(n - 1, max(10 * want + 4 * p, 12 * p)))
    Q = np.empty((n, max_dim), order="F")  # column blocks contiguous: the skinny products read Q[:, :k] in place
    MQ = np.empty((n, max_dim), order="F")
    H = np.zeros((max_dim, max_dim))  # column j, once T has been applied to q_j: T q_j = sum_i q_i H[i, j]
    rng = np.random.default_rng(seed)
    if start is None:
        Y = lu.solve(np.asfortranarray(Mc @ rng.standard_normal((n, p))))  # one smoothing step: no high modes
        check = 3 * p if band is not None else 3 * want + p
    else:
        Y = np.array(start[:, :p], dtype=float)
        check = 2 * p
    k = 0
    km = 0  # columns T has been applied to; Y = T Q[:, km - p:km] unless Y is fresh
    fresh = True
    previous = None
    etas: list[float] = []  # largest backward error at each exact check
    while k + p <= max_dim:
        C = np.zeros((k, p))
        for _ in range(2):  # classical Gram-Schmidt, twice, in the M inner product
            if k:
                c = MQ[:, :k].T @ Y
                Y = Y - Q[:, :k] @ c
                C += c
        MY = Mc @ Y
        G = Y.T @ MY
        try:
            L = np.linalg.cholesky(0.5 * (G + G.T))
        except np.linalg.LinAlgError:  # the space is (nearly) invariant: continue with fresh directions
            if not fresh:
                H[:k, km - p:km] = C
            Y = rng.standard_normal((n, p))
            fresh = True
            continue
        X = _solve_right(L, Y)
        MX = _solve_right(L, MY)
        if not fresh:
            H[:k, km - p:km] = C
            H[k:k + p, km - p:km] = L.T
        Q[:, k:k + p], MQ[:, k:k + p] = X, MX
        k += p
        if k >= check or k + p > max_dim:
            if band is not None:
                out = _ritz_band(Q, H, km, sigma, band)
            else:
                out = _ritz(Kc, Mc, Q, MQ, H, k, km, sigma, count, want, start is not None)
            if out is not None:
                lam, V, m = out
                settled = (previous is not None and previous.size == lam.size
                           and np.all(np.abs(lam - previous) <= 1e-10 * np.abs(lam)))
                previous = lam.copy()
                complete = m >= want if band is None else (
                    below is None or (m == below if band[0] <= 0.0 else m <= below))
                if (settled or start is not None or k + p > max_dim) and complete:
                    Vw = V()
                    R = Kc @ Vw - (Mc @ Vw) * lam
                    eta = np.linalg.norm(R, axis=0) / ((knorm + np.abs(lam) * mnorm) * np.linalg.norm(Vw, axis=0))
                    etas.append(float(eta.max(initial=0.0)))
                    if len(etas) > STALL_CHECKS and min(etas[-STALL_CHECKS:]) > 0.5 * min(etas[:-STALL_CHECKS]):
                        return None  # no progress: a round-off floor above tol (the caller falls back)
                    if np.all(eta < tol):
                        if band is not None:
                            if below is not None and m > below:  # interlacing violated: not to be trusted
                                return None
                            keep = (lam >= band[0]) & (lam <= band[1])
                            return lam[keep], Vw[:, keep]
                        if m != want:  # more converged eigenvalues below sigma than the inertia allows
                            return None
                        return lam, Vw
        Y = lu.solve(np.asfortranarray(MQ[:, k - p:k]))
        km = k
        fresh = False
    return None


def _as_csr(A: sp.csc_matrix) -> sp.csr_matrix:
    """The symmetric CSC matrix ``A`` as CSR, sharing its arrays (CSC of A is CSR of A^T = A)."""
    return sp.csr_matrix((A.data, A.indices, A.indptr), shape=A.shape)


def _norm1(A: sp.csc_matrix) -> float:
    """``|A|_1``, the largest absolute column sum (= row sum of a symmetric A)."""
    if A.nnz == 0:
        return 0.0
    sums = np.add.reduceat(np.abs(A.data), A.indptr[:-1][np.diff(A.indptr) > 0])
    return float(sums.max())


def _ritz_band(Q: np.ndarray, H: np.ndarray, km: int, sigma: float,
               band: tuple[float, float]) -> tuple[np.ndarray, Any, int] | None:
    """The Ritz values (ascending) of T on the ``km`` columns it has been applied to that lie in ``band`` widened
    by :data:`BAND_GUARD` of its width, a function giving their vectors, and how many lie below ``sigma``."""
    if km == 0:
        return None
    th, S = scipy_linalg.eigh(0.5 * (H[:km, :km] + H[:km, :km].T), check_finite=False)
    nz = th != 0.0
    lam = np.full(th.shape, np.inf)
    lam[nz] = sigma + 1.0 / th[nz]
    g = BAND_GUARD * (band[1] - band[0])
    sel = np.flatnonzero(nz & (lam >= band[0] - g) & (lam <= band[1] + g))
    if sel.size >= km:
        return None
    sel = sel[np.argsort(lam[sel], kind="stable")]
    Sw = S[:, sel]
    return lam[sel], (lambda: Q[:, :km] @ Sw), int(np.count_nonzero(th[sel] < 0.0))


def _ritz(Kc: sp.csr_matrix, Mc: sp.csr_matrix, Q: np.ndarray, MQ: np.ndarray, H: np.ndarray, k: int, km: int,
          sigma: float, count: int | None, want: int, pencil: bool) -> tuple[np.ndarray, Any, int] | None:
    """The wanted Ritz values (ascending) of :func:`_block_krylov`'s space, a function giving their vectors, and
    how many there are; None while the space is too small to tell.  ``pencil``: Rayleigh-Ritz on (K, M) over
    all ``k`` columns; else the Ritz pairs of T on the ``km`` columns it has been applied to."""
    if pencil:
        A = Q[:, :k].T @ (Kc @ Q[:, :k])
        B = Q[:, :k].T @ MQ[:, :k]
        th, Y = scipy_linalg.eigh(0.5 * (A + A.T), 0.5 * (B + B.T), check_finite=False)
        m = int(np.count_nonzero(th < sigma)) if count is not None else want
        if m >= k:
            return None
        Yw = Y[:, :m]
        return th[:m], (lambda: Q[:, :k] @ Yw), m
    if km == 0:
        return None
    th, S = scipy_linalg.eigh(0.5 * (H[:km, :km] + H[:km, :km].T), check_finite=False)
    sel = np.flatnonzero(th < 0.0) if count is not None else np.argsort(-th)[:want]
    if sel.size >= km or np.any(th[sel] == 0.0):
        return None
    lam = sigma + 1.0 / th[sel]
    order = np.argsort(lam, kind="stable")
    sel, lam = sel[order], lam[order]
    Sw = S[:, sel]
    return lam, (lambda: Q[:, :km] @ Sw), int(sel.size)


def _solve_right(L: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``X L^{-T}``: the columns of ``X`` made orthonormal for the Gram matrix ``L L^T``."""
    return scipy_linalg.solve_triangular(L, X.T, lower=True, check_finite=False).T


def shift_invert_modes(
    K: sp.spmatrix,
    M: sp.spmatrix,
    *,
    n_modes: int | None = None,
    band: tuple[float, float] | None = None,
    sigma: float | None = None,
    seed: int = 0,
    on_stage: Callable[[str], None] | None = None,
    method: str = "block",
    start: np.ndarray | None = None,
) -> EigenSolution:
    r"""Lowest ``n_modes`` or all modes with ``band[0] <= omega <= band[1]`` (rad/s).

    ``method="block"`` (default): one sparse LU of :math:`K - \sigma M`,
    the shift-invert operator of a block Krylov solver (multi-column solves,
    full M-reorthogonalisation, the Ritz pairs of the shift-invert operator
    from the Gram-Schmidt coefficients, :func:`_block_krylov`), iterated
    until the wanted Ritz pairs have a backward error below
    :data:`BLOCK_TOL`.  For a band, :math:`\sigma` is the band's centre
    :math:`(\omega_{min}^2 + \omega_{max}^2)/2`: the band's modes are then
    the extreme eigenvalues of the operator on both sides, those beyond the
    band the middle ones, and the solve converges in about 0.6-0.8 of the
    columns that a shift at the band top needs (five-bolt disc, bands of 10
    to 62 modes, ``docs/fe.md``).  The LU's inertia (:func:`negative_pivots`)
    counts the eigenvalues below the centre: for a band from 0, exactly that
    many converged Ritz values must lie below it; every Ritz pair in the band
    or within :data:`BAND_GUARD` of its ends must have converged.  With a
    ``start`` block, :math:`\sigma` is the band top and its inertia the exact
    number of modes below it.  The modes below ``band[0]`` are then dropped.
    If the LU pivoted off its diagonal, the start path lacks its count or the
    space runs out, the legacy path runs.

    ``method="legacy"``: ARPACK (``eigsh``, ``mode="normal"``) on the band
    centre, asked for k = 12, 24, 48, ... until the band is covered.

    Parameters
    ----------
    K, M
        Symmetric stiffness and (positive definite) mass matrices.
    n_modes
        Number of lowest modes.
    band
        ``(omega_min, omega_max)`` in rad/s.
    sigma
        Shift in rad^2/s^2 for ``n_modes`` (default 0; pass a small negative
        value if K is singular, e.g. a free-free plate); for ``band`` the
        legacy method's shift (default: the band centre in :math:`\omega^2`).
    seed
        Seed of the fixed start vector / block.
    on_stage
        Called with ``"factorisation"`` and ``"eigensolve"``.
    method
        ``"block"`` or ``"legacy"``.
    start
        Block method: starting vectors on the DOFs of K (columns), e.g. the
        modes of the nominal disc on a morphed mesh; the random start otherwise.
    """
    check_choice("method", method, METHODS)
    if method == "legacy":
        return _legacy_modes(K, M, n_modes=n_modes, band=band, sigma=sigma, seed=seed, on_stage=on_stage)
    if (n_modes is None) == (band is None):
        raise ParameterError("n_modes/band", (n_modes, band), "", "exactly one of n_modes and band")
    stage = on_stage or (lambda s: None)
    n = K.shape[0]
    if band is not None:
        lo = check_nonnegative("band_min", band[0], "rad/s")
        hi = check_nonnegative("band_max", band[1], "rad/s")
        if not hi > lo:
            raise ParameterError("band_max", hi, "rad/s", f"> {lo:.6g}")
        shift = hi**2 * (1.0 + 1e-12) if start is not None else 0.5 * (lo**2 + hi**2)
    else:
        k = check_int("n_modes", n_modes, 1, n - 2)
        shift = 0.0 if sigma is None else float(sigma)
    Ks, Ms, S = _scaled(K, M)
    stage("factorisation")
    if band is not None:
        lu, shift = _shifted_lu(Ks, Ms, shift, hi**2 - lo**2, seed, upwards=start is not None)
    else:
        lu = _factorise((Ks - shift * Ms).tocsc(), seed)
    stage("eigensolve")
    if band is not None and start is not None:
        count = negative_pivots(lu)
        Y0 = np.asarray(start, dtype=float) / np.asarray(S.diagonal())[:, None]
        out = None if count is None else _block_krylov(Ks, Ms, lu, shift, count=count, lowest=None, seed=seed,
                                                       start=Y0)
    elif band is not None:
        out = _block_krylov(Ks, Ms, lu, shift, count=None, lowest=None, seed=seed, below=negative_pivots(lu),
                            band=(lo**2 * (1 - 1e-12), hi**2 * (1 + 1e-12)))
    else:
        out = _block_krylov(Ks, Ms, lu, shift, count=None, lowest=k, seed=seed)
    if out is None:
        return _legacy_modes(K, M, n_modes=n_modes, band=band, sigma=sigma, seed=seed)
    lam, Y = out
    if band is not None:
        keep = (lam >= lo**2 * (1 - 1e-12)) & (lam <= hi**2 * (1 + 1e-12))
        lam, Y = lam[keep], Y[:, keep]
    order = np.argsort(lam, kind="stable")
    lam, Y = lam[order], Y[:, order]
    V = S @ Y
    V /= np.sqrt(np.einsum("ij,ij->j", V, M @ V))
    return EigenSolution(omega=np.sqrt(np.clip(lam, 0.0, None)), vectors=V, sigma=shift)


def _scaled(K: sp.spmatrix, M: sp.spmatrix) -> tuple[sp.csc_matrix, sp.csc_matrix, sp.dia_matrix]:
    """``S K S``, ``S M S`` with ``S = diag(K)^{-1/2}`` (zero or negative diagonal entries: the mass's scale), CSC."""
    d = np.asarray(K.diagonal()).copy()
    dm = np.asarray(M.diagonal())
    bad = d <= 0
    d[bad] = dm[bad] * max(1.0, float(np.median(d[~bad] / dm[~bad])) if np.any(~bad) else 1.0)
    s = 1.0 / np.sqrt(d)
    return _scale(K, s), _scale(M, s), sp.diags(s)


def _scale(A: sp.spmatrix, s: np.ndarray) -> sp.csc_matrix:
    """``diag(s) A diag(s)`` of a symmetric ``A`` as CSC, entry by entry (a CSR A's arrays are its CSC arrays)."""
    B = sp.csc_matrix((A.data, A.indices, A.indptr), shape=A.shape) if A.format == "csr" else A.tocsc()
    major = np.repeat(np.arange(B.shape[1]), np.diff(B.indptr))
    return sp.csc_matrix((B.data * s[B.indices] * s[major], B.indices.copy(), B.indptr.copy()), shape=B.shape)


def _legacy_modes(
    K: sp.spmatrix,
    M: sp.spmatrix,
    *,
    n_modes: int | None = None,
    band: tuple[float, float] | None = None,
    sigma: float | None = None,
    seed: int = 0,
    on_stage: Callable[[str], None] | None = None,
) -> EigenSolution:
    r"""Lowest ``n_modes`` or all modes with ``band[0] <= omega <= band[1]`` (rad/s).

    Parameters
    ----------
    K, M
        Symmetric stiffness and (positive definite) mass matrices.
    n_modes
        Number of lowest modes.
    band
        ``(omega_min, omega_max)`` in rad/s; the shift sits at the band centre
        in :math:`\omega^2` and the request grows until the band is covered.
    sigma
        Shift in rad^2/s^2.  Default: 0 for ``n_modes`` (pass a small negative
        value if K is singular, e.g. a free-free plate), the band centre in
        :math:`\omega^2` for ``band``.
    seed
        Seed of the fixed ARPACK start vector.
    on_stage
        Called with ``"factorisation"`` and ``"eigensolve"``.
    """
    if (n_modes is None) == (band is None):
        raise ParameterError("n_modes/band", (n_modes, band), "", "exactly one of n_modes and band")
    stage = on_stage or (lambda s: None)
    n = K.shape[0]
    d = np.asarray(K.diagonal()).copy()
    dm = np.asarray(M.diagonal())
    bad = d <= 0
    d[bad] = dm[bad] * max(1.0, float(np.median(d[~bad] / dm[~bad])) if np.any(~bad) else 1.0)
    S = sp.diags(1.0 / np.sqrt(d))
    Ks = (S @ K @ S).tocsc()
    Ms = (S @ M @ S).tocsc()
    if band is not None:
        lo = check_nonnegative("band_min", band[0], "rad/s")
        hi = check_nonnegative("band_max", band[1], "rad/s")
        if not hi > lo:
            raise ParameterError("band_max", hi, "rad/s", f"> {lo:.6g}")
        sigma = 0.5 * (lo**2 + hi**2) if sigma is None else float(sigma)
        half = 0.5 * (hi**2 - lo**2)
    else:
        k = check_int("n_modes", n_modes, 1, n - 2)
        sigma = 0.0 if sigma is None else float(sigma)
    stage("factorisation")
    lu = _factorise((Ks - sigma * Ms).tocsc(), seed)
    op = sla.LinearOperator((n, n), matvec=lu.solve, dtype=float)
    stage("eigensolve")
    v0 = _start_vector(n, seed)
    k = n_modes if band is None else min(n - 2, 12)
    while True:
        lam, Y = sla.eigsh(Ks, k=k, M=Ms, sigma=sigma, which="LM", OPinv=op, v0=v0)
        if band is None or np.max(np.abs(lam - sigma)) > half + abs(sigma - 0.5 * (lo**2 + hi**2)) or k >= n - 2:
            break
        k = min(n - 2, 2 * k)
    if band is not None:
        keep = (lam >= lo**2 * (1 - 1e-12)) & (lam <= hi**2 * (1 + 1e-12))
        lam, Y = lam[keep], Y[:, keep]
    order = np.argsort(lam, kind="stable")
    lam, Y = lam[order], Y[:, order]
    V = S @ Y
    V /= np.sqrt(np.einsum("ij,ij->j", V, M @ V))
    return EigenSolution(omega=np.sqrt(np.clip(lam, 0.0, None)), vectors=V, sigma=sigma)


def solve_modes(
    disc_mesh: Any,
    *,
    element: str = "argyris",
    n_modes: int | None = None,
    band_hz: tuple[float, float] | None = None,
    progress: ProgressCallback | bool | None = None,
    system: PlateSystem | None = None,
    method: str = "block",
    start: np.ndarray | None = None,
) -> FEModes:
    r"""Assemble the plate on ``disc_mesh`` and compute its modes.

    .. math::

        K v = \omega^2 M v, \qquad v^T M v = 1.

    Parameters
    ----------
    disc_mesh
        :class:`~discsqueal.meshes.gmsh_mesh.DiscMesh` (``mesh``, ``geometry``).
    element
        ``"argyris"`` (default) or ``"morley"``.
    n_modes
        The lowest ``n_modes`` modes.  Default (neither given): 20.
    band_hz
        ``(f_min, f_max)`` in Hz: all modes in the band instead.
    progress
        ``None``; ``True`` for a tqdm bar on stderr; or ``callback(stage,
        elapsed_s)`` called at ``"assembly"``, ``"factorisation"``,
        ``"eigensolve"`` and ``"done"``.
    system
        Reuse an already assembled :class:`~discsqueal.fem.plate.PlateSystem`.
    method
        Eigensolver of :func:`shift_invert_modes`: ``"block"`` (default) or ``"legacy"``.
    start
        Starting vectors on all ``ndofs`` DOFs (columns), e.g. the nominal
        disc's modes on a morphed mesh of the same topology.

    Returns
    -------
    FEModes
    """
    if n_modes is not None and band_hz is not None:
        raise ParameterError("n_modes/band_hz", (n_modes, band_hz), "", "at most one of n_modes and band_hz")
    if n_modes is None and band_hz is None:
        n_modes = 20
    begin, close = _reporter(progress)
    try:
        with one_blas_thread():
            begin("assembly")
            ps = system if system is not None else assemble_plate(disc_mesh, element)
            Kr, Mr = ps.reduced()
            band = None if band_hz is None else (2 * math.pi * band_hz[0], 2 * math.pi * band_hz[1])
            disc = getattr(ps.geometry, "disc", ps.geometry)
            sigma = None
            if (disc.inner_edge, disc.outer_edge) == ("free", "free") and band is None:
                # rigid-body modes make K singular: shift below zero by the plate's
                # frequency scale D / (rho h b^4), a few per cent of the first elastic
                # eigenvalue, so that the rigid modes do not swamp the operator
                sigma = -disc.flexural_rigidity / (disc.mass_per_area * disc.outer_radius**4)
            q0 = None if start is None else ps.P.T @ np.asarray(start)
            sol = shift_invert_modes(Kr, Mr, n_modes=n_modes, band=band, sigma=sigma, on_stage=begin, method=method,
                                     start=q0)
    finally:
        close()
    V = ps.P @ sol.vectors
    idx = np.argmax(np.abs(V), axis=0)
    V = V * np.sign(V[idx, np.arange(V.shape[1])])
    return FEModes(
        omega=sol.omega,
        vectors=np.ascontiguousarray(V),
        basis=ps.basis,
        geometry=ps.geometry,
        element=ps.element,
        ndofs=ps.ndofs,
        n_free=int(ps.P.shape[1]),
    )
