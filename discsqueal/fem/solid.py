r"""3-D linear elasticity modes with quadratic tetrahedra: the thick-disc reference.

Weak form of free vibration of an isotropic body :math:`V`:

.. math::

    \int_V \big[\lambda\, (\nabla\!\cdot u)(\nabla\!\cdot v) + 2\mu\,\varepsilon(u):\varepsilon(v)\big]\,dV
    = \omega^2 \int_V \rho\, u\cdot v\,dV,

    \lambda = \frac{E\nu}{(1+\nu)(1-2\nu)}, \qquad \mu = \frac{E}{2(1+\nu)},

discretised with vector ``ElementTetP2`` (10-node tetrahedra, straight
edges), :math:`u = 0` on the named clamped boundaries (all three components
at every node of those facets), free elsewhere.  Modes at unit modal mass,
:math:`v^T M v = 1`, by :func:`discsqueal.fem.eigen.shift_invert_modes`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError
from ..parameters import Material
from .eigen import shift_invert_modes

__all__ = ["SolidModes", "assemble_solid", "observed_rate", "richardson", "solid_evaluation", "solve_solid_modes"]


@dataclass(frozen=True, eq=False)
class SolidModes:
    """3-D elastic modes.

    Attributes
    ----------
    omega
        Angular frequencies (rad/s), ascending.
    vectors
        Unit-modal-mass DOF vectors (basis.N, n_modes) of the vector P2 basis.
    basis
        scikit-fem vector ``CellBasis`` (``ElementVector(ElementTetP2())``).
    n_free
        Unknowns after the clamp.
    """

    omega: np.ndarray
    vectors: np.ndarray
    basis: Any
    n_free: int

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.omega / (2.0 * math.pi)

    @property
    def ndofs(self) -> int:
        return int(self.basis.N)


def assemble_solid(mesh: Any, material: Material) -> tuple[sp.csr_matrix, sp.csr_matrix, Any]:
    """Stiffness K (N/m), mass M (kg) and the vector P2 basis on a ``skfem.MeshTet``."""
    from skfem import Basis, BilinearForm, ElementTetP2, ElementVector, asm
    from skfem.helpers import ddot, div, dot, sym_grad

    if not isinstance(material, Material):
        raise ParameterError("material", material, "", "a Material instance")
    E, nu, rho = material.youngs_modulus, material.poisson_ratio, material.density
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    basis = Basis(mesh, ElementVector(ElementTetP2()), intorder=2)

    @BilinearForm
    def stiffness(u, v, w):
        return lam * div(u) * div(v) + 2.0 * mu * ddot(sym_grad(u), sym_grad(v))

    @BilinearForm
    def mass(u, v, w):
        return rho * dot(u, v)

    K = asm(stiffness, basis).tocsr()
    M = asm(mass, Basis(mesh, ElementVector(ElementTetP2()), intorder=4)).tocsr()
    return K, M, basis


def solve_solid_modes(mesh: Any, material: Material, *, clamped: tuple[str, ...] = ("hub",),
                      n_modes: int | None = None, band_hz: tuple[float, float] | None = None,
                      sigma: float | None = None) -> SolidModes:
    """Modes of the body ``mesh`` clamped on the boundaries ``clamped``.

    Parameters
    ----------
    mesh
        ``skfem.MeshTet`` with named boundaries (e.g.
        :func:`discsqueal.meshes.gmsh_solid.mesh_disc_solid`).
    material
        Isotropic :class:`~discsqueal.parameters.Material`.
    clamped
        Names of the boundaries with ``u = 0``; ``()`` for a free body (pass a
        small negative ``sigma`` then: rigid modes make K singular).
    n_modes, band_hz
        Exactly one: the lowest ``n_modes``, or all modes in ``(f_min, f_max)`` Hz.
    sigma
        Shift in rad^2/s^2 (see :func:`~discsqueal.fem.eigen.shift_invert_modes`).
    """
    for name in clamped:
        if name not in (mesh.boundaries or {}):
            raise ParameterError("clamped", name, "", f"one of {sorted(mesh.boundaries or {})}")
    K, M, basis = assemble_solid(mesh, material)
    fixed = np.unique(np.concatenate([basis.get_dofs(name).flatten() for name in clamped])) if clamped else np.zeros(0, int)
    free = np.setdiff1d(np.arange(basis.N), fixed)
    Kr, Mr = K[free][:, free].tocsr(), M[free][:, free].tocsr()
    band = None if band_hz is None else (2 * math.pi * band_hz[0], 2 * math.pi * band_hz[1])
    sol = shift_invert_modes(Kr, Mr, n_modes=n_modes, band=band, sigma=sigma)
    V = np.zeros((basis.N, sol.omega.size))
    V[free] = sol.vectors
    return SolidModes(omega=sol.omega, vectors=V, basis=basis, n_free=int(free.size))


def solid_evaluation(modes: SolidModes, points: np.ndarray) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix]:
    """Sparse matrices ``(Ux, Uy, Uz)`` (n_points, basis.N): displacement components at ``points`` (3, n) in m."""
    from skfem import Basis, ElementTetP2

    x = np.asarray(points, dtype=float)
    if x.ndim != 2 or x.shape[0] != 3:
        raise ParameterError("points", f"array of shape {x.shape}", "m", "shape (3, n)")
    scalar = Basis(modes.basis.mesh, ElementTetP2(), intorder=2)
    P = scalar.probes(x).tocsr()
    out = []
    for idx in modes.basis.split_indices():
        S = sp.csr_matrix((np.ones(idx.size), (np.arange(idx.size), idx)), shape=(idx.size, modes.basis.N))
        out.append((P @ S).tocsr())
    return tuple(out)  # type: ignore[return-value]


def richardson(values: np.ndarray, sizes: np.ndarray, rate: float) -> float:
    r"""Richardson extrapolation of the last two ``values`` at mesh sizes ``sizes``.

    .. math:: f_\infty \approx f_2 + \frac{f_2 - f_1}{(h_1/h_2)^p - 1},

    so :math:`|f_2 - f_\infty|` is the error estimate of the finer value, valid
    when the error behaves as :math:`C h^p`.
    """
    f = np.asarray(values, dtype=float)
    h = np.asarray(sizes, dtype=float)
    if f.shape != h.shape or f.size < 2 or not np.all(h > 0):
        raise ParameterError("values/sizes", (f.shape, h.shape), "", "two or more values with positive sizes")
    q = (h[-2] / h[-1]) ** float(rate)
    if not q > 1.0:
        raise ParameterError("sizes", tuple(h[-2:]), "m", "decreasing (finer last)")
    return float(f[-1] + (f[-1] - f[-2]) / (q - 1.0))


def observed_rate(values: np.ndarray, sizes: np.ndarray) -> float:
    r"""Convergence rate p of three values :math:`f_i = f_\infty + C h_i^p` (sizes coarse to fine).

    Solves :math:`(f_1 - f_2)/(f_2 - f_3) = (h_1^p - h_2^p)/(h_2^p - h_3^p)` for p in
    [0.5, 8]; NaN if the values do not converge monotonically.
    """
    from scipy.optimize import brentq

    f = np.asarray(values, dtype=float)
    h = np.asarray(sizes, dtype=float)
    if f.shape != (3,) or h.shape != (3,) or not (h[0] > h[1] > h[2] > 0):
        raise ParameterError("values/sizes", (f.shape, h.shape), "", "three values, sizes strictly decreasing")
    d1, d2 = f[0] - f[1], f[1] - f[2]
    if d1 == 0 or d1 * d2 <= 0:
        return math.nan
    q = d1 / d2

    def g(p: float) -> float:
        return (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p) - q

    lo, hi = 0.5, 8.0
    if g(lo) * g(hi) > 0:
        return math.nan
    return float(brentq(g, lo, hi))
