r"""Plate modes by shift-invert Lanczos: :func:`solve_modes` -> :class:`FEModes`.

The generalized symmetric eigenproblem of the free DOFs :math:`q` (edge
conditions eliminated, :math:`u = P q`)

.. math::

    K_r q = \omega^2 M_r q, \qquad K_r = P^T K P,\ M_r = P^T M P,

is first scaled by :math:`S = \operatorname{diag}(K_r)^{-1/2}` (Argyris DOFs
mix m, 1 and 1/m^2 units; the scaling cuts round-off noise in the doublet
splits, fe-notes 7), then solved by ARPACK (``scipy.sparse.linalg.eigsh``,
``mode="normal"``) on :math:`(\tilde K - \sigma \tilde M)^{-1}\tilde M` with a
sparse LU of default ordering and a fixed start vector, so identical inputs
give identical bits (fe-notes 8).  Modes are returned at unit modal mass,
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
import scipy.sparse.linalg as sla

from ..errors import ParameterError, check_int, check_nonnegative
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


def _factorise(A: sp.csc_matrix, seed: int, rtol: float = 1e-8) -> Any:
    """Sparse LU of the shifted matrix; falls back to SuperLU defaults if the
    symmetric-mode factors fail a residual check on a fixed random vector."""
    b = _start_vector(A.shape[0], seed + 1)
    try:
        lu = sla.splu(A, **LU_OPTIONS)
        x = lu.solve(b)
        if np.all(np.isfinite(x)) and np.linalg.norm(A @ x - b) <= rtol * np.linalg.norm(b):
            return lu
    except RuntimeError:
        pass
    return sla.splu(A)


def shift_invert_modes(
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

    Returns
    -------
    FEModes
    """
    if n_modes is not None and band_hz is not None:
        raise ParameterError("n_modes/band_hz", (n_modes, band_hz), "", "at most one of n_modes and band_hz")
    if n_modes is None and band_hz is None:
        n_modes = 20
    start, close = _reporter(progress)
    try:
        start("assembly")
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
        sol = shift_invert_modes(Kr, Mr, n_modes=n_modes, band=band, sigma=sigma, on_stage=start)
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
