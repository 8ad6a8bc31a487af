"""The plate assembly as it was when issue 13 was filed: the baseline of ``bench_modes.py``.

Kept here, not in the package, so that the benchmark's baseline is the earlier code path itself (the
package's ``method="legacy"`` keeps the earlier eigensolver the same way):

* scikit-fem's ``CellBasis`` evaluates all basis tables of the mesh when it is built (the element's
  ``tables`` of that time: one product per derivative, transposing copies into the tables' layout);
* element matrices from those tables for the whole mesh at once;
* K and M each from SciPy's COO -> CSR conversion.

The edge conditions and point masses are those of the package (unchanged since).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import Basis

from discsqueal.fem.elements import ElementTriArgyrisLocal, _monomials
from discsqueal.fem.plate import INTORDER, PlateSystem, disc_of, edge_prolongation, thickness_at, with_point_masses


class LegacyArgyris(ElementTriArgyrisLocal):
    """The local-coordinate Argyris element with the basis tables of that time."""

    def tables(self, mapping, X, tind=None) -> dict[str, np.ndarray]:
        """All basis functions and global derivatives at reference points ``X``.

        Returns a dict with ``value`` (Nbfun, n_el, n_pt), ``grad`` (Nbfun, 2,
        n_el, n_pt) and ``hess`` (Nbfun, 2, 2, n_el, n_pt).  The last result
        is cached (by identity of ``X`` and ``tind``): scikit-fem's per-function
        ``gbasis`` calls share one evaluation and get views, not copies.
        """
        mesh = mapping.mesh
        if self._mesh is not mesh:
            self._setup(mesh)
        if tind is None:
            tind = self._all
        cache = self._mcache
        if cache is not None and cache[0] is X and cache[1] is tind:
            return cache[2]
        x = mapping.F(X, tind=tind)  # (2, nel_t, nq)
        xi = (x - self._centre[:, tind, None]) / self._scale[None, tind, None]
        M = np.moveaxis(_monomials(self._exps, xi), 0, -1)  # (nel_t, nq, N)
        C = self._coef[tind]  # (nel_t, N, Nbfun)
        s = self._scale[tind, None, None]

        def ev(d: tuple[int, int]) -> np.ndarray:  # (Nbfun, nel_t, nq)
            Md = M @ self._D[d] if d != (0, 0) else M  # derivative of each monomial
            return np.moveaxis(np.matmul(Md, C) / s ** sum(d), -1, 0)

        nb = C.shape[-1]
        value = np.ascontiguousarray(ev((0, 0)))
        grad = np.empty((nb, 2) + value.shape[1:])
        grad[:, 0], grad[:, 1] = ev((1, 0)), ev((0, 1))
        hess = np.empty((nb, 2, 2) + value.shape[1:])
        hess[:, 0, 0], hess[:, 1, 1] = ev((2, 0)), ev((0, 2))
        hess[:, 0, 1] = ev((1, 1))
        hess[:, 1, 0] = hess[:, 0, 1]
        out = {"value": value, "grad": grad, "hess": hess}
        self._mcache = (X, tind, out)
        return out


def _element_matrices(basis, D, nu, rhoh):
    T = basis.elem.tables(basis.mapping, basis.X, basis.tind)
    H = T["hess"]  # (Nb, 2, 2, n_el, nq)
    wD = basis.dx * D  # (n_el, nq)

    def gram(a, b, w):
        return np.matmul(np.moveaxis(a, 0, -2), np.moveaxis(b * w, 0, -1))

    hxx, hyy, hxy = H[:, 0, 0], H[:, 1, 1], H[:, 0, 1]
    cross = gram(hxx, hyy, wD)
    Ke = gram(hxx, hxx, wD) + gram(hyy, hyy, wD) + nu * (cross + np.swapaxes(cross, 1, 2))
    Ke += 2.0 * (1.0 - nu) * gram(hxy, hxy, wD)
    Me = gram(T["value"], T["value"], basis.dx * rhoh)
    return Ke, Me


def _scatter(basis, Ke):
    dofs = basis.element_dofs
    rows = np.broadcast_to(dofs.T[:, :, None], Ke.shape).ravel()
    cols = np.broadcast_to(dofs.T[:, None, :], Ke.shape).ravel()
    return sp.coo_matrix((Ke.ravel(), (rows, cols)), shape=(basis.N, basis.N)).tocsr()


def legacy_assemble_plate(disc_mesh) -> PlateSystem:
    """:func:`discsqueal.fem.plate.assemble_plate` (Argyris) as it was: for ``solve_modes(system=...)``."""
    mesh, geometry = disc_mesh.mesh, disc_mesh.geometry
    disc = disc_of(geometry)
    mat = disc.material
    basis = Basis(mesh, LegacyArgyris(), intorder=INTORDER["argyris"])
    x = np.asarray(basis.global_coordinates())
    h = thickness_at(geometry, x)
    D = mat.youngs_modulus * h**3 / (12.0 * (1.0 - mat.poisson_ratio**2))
    Ke, Me = _element_matrices(basis, D, mat.poisson_ratio, mat.density * h)
    K, M = _scatter(basis, Ke), _scatter(basis, Me)
    del Ke, Me
    M = with_point_masses(M, basis, geometry)
    P = edge_prolongation(basis, "argyris", {"inner": disc.inner_edge, "outer": disc.outer_edge})
    return PlateSystem(K=K, M=M, P=P, basis=basis, geometry=geometry, element="argyris")
