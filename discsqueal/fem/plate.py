r"""Kirchhoff plate stiffness and mass matrices on a meshed disc.

Weak form of free bending vibration of a plate of variable thickness
:math:`h(x)`:

.. math::

    \int_\Omega D(x)\,\big[(1-\nu)\, \nabla^2 w : \nabla^2 v
        + \nu\, \Delta w\, \Delta v\big]\,dA
    = \omega^2 \Big[\int_\Omega \rho\, h(x)\, w\, v\,dA
        + \sum_k m_k\, w(x_k)\, v(x_k)\Big],
    \qquad D(x) = \frac{E\, h(x)^3}{12(1-\nu^2)},

with ``geometry.thickness(x, y)`` evaluated at the quadrature points and point
masses :math:`m_k` at :math:`x_k` (``geometry.point_masses``).

Edge conditions (``disc.inner_edge`` on boundary ``"inner"``,
``disc.outer_edge`` on ``"outer"``; hole edges ``"holes"`` are always free,
i.e. natural) are imposed by eliminating DOFs through a sparse prolongation
:math:`u = P q`:

Argyris, ``"clamped"``
    fix :math:`u, u_x, u_y` at the boundary vertices and the edge-midpoint
    normal derivative :math:`u_n` on the boundary edges.  The second-derivative
    vertex DOFs stay free: fixing all six vertex DOFs locks the polygonal plate
    (0.4 % too stiff, O(h) only; fe-notes pitfall 2).
Argyris, ``"simply_supported"``
    fix :math:`u` at the boundary vertices and the tangential derivative along
    the *exact* circle, :math:`\nabla u\cdot\hat\theta = 0` (so
    :math:`(u_x, u_y) = g\,\hat r`, one DOF :math:`g`); second derivatives and
    :math:`u_n` free.  Fixing the chord tangents instead would clamp the
    polygon (Babuska's paradox).
Morley, ``"clamped"``
    fix the vertex values and the edge normal derivatives (pitfall 3).
Morley, ``"simply_supported"``
    fix the vertex values.
``"free"``
    nothing is fixed.

Straight-edged meshes (``MeshSettings.order = 1``) are the tested case.  The
elements also run on ``order = 2`` meshes (isoparametric mapping): curved free
edges then lose their polygon error (n = 8: 3e-9 instead of 2e-4 at 6 mm
edges), but the clamp above, imposed at vertices and chord midpoints, leaks on
a curved edge (n = 1: -2.5e-3 instead of -5.2e-4).  Do not clamp curved edges.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from skfem import Basis

from ..errors import ParameterError
from .elements import make_element
from .evaluate import evaluation_matrix
from .memo import ArrayMemo

#: Quadrature orders.  Argyris: degree 6 is exact for the stiffness at constant
#: thickness; 8 leaves room for D(x) and changes the frequencies by 1e-11 against
#: the exact-mass order 10 (measured on the paper disc).
INTORDER = {"argyris": 8, "morley": 4}


@dataclass(frozen=True)
class PlateSystem:
    """Assembled plate matrices with the edge conditions as a prolongation.

    Attributes
    ----------
    K, M
        Stiffness (N m) and mass (kg) matrices on all ``basis.N`` DOFs, CSR.
    P
        Prolongation (basis.N, n_free): full DOF vector ``u = P q``.
    basis
        scikit-fem ``CellBasis`` used for assembly and evaluation.
    geometry
        The geometry the matrices were built from.
    element
        ``"argyris"`` or ``"morley"``.
    """

    K: sp.csr_matrix
    M: sp.csr_matrix
    P: sp.csr_matrix
    basis: Any
    geometry: Any
    element: str

    @property
    def ndofs(self) -> int:
        """Number of DOFs of the basis (before eliminating edge conditions)."""
        return int(self.basis.N)

    def reduced(self) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """``(P^T K P, P^T M P)``, the matrices of the free DOFs."""
        PT = self.P.T.tocsr()
        return (PT @ self.K @ self.P).tocsr(), (PT @ self.M @ self.P).tocsr()


#: Sparsity patterns of :func:`_scatter`, per element-DOF map (shared by K and M, and by every morph of a mesh:
#: the study samples of ``--morph``).  Building one costs 100 ms on the study mesh, summing a matrix into it 3 ms,
#: against 25 ms per matrix for SciPy's COO -> CSR.
PATTERN_CACHE_SIZE = 4
_PATTERNS = ArrayMemo(PATTERN_CACHE_SIZE)


def _pattern(dofs: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR ``indptr``, ``indices`` of the assembled matrix and the position in its data of every element entry
    (cached per DOF map, :data:`PATTERN_CACHE_SIZE`)."""
    key = ArrayMemo.key(dofs, np.array([N]))
    hit = _PATTERNS.get(key)
    if hit is not None:
        return hit
    nb, ne = dofs.shape
    rows = np.broadcast_to(dofs.T[:, :, None], (ne, nb, nb)).ravel()
    cols = np.broadcast_to(dofs.T[:, None, :], (ne, nb, nb)).ravel()
    uniq, pos = np.unique(rows.astype(np.int64) * N + cols, return_inverse=True)
    out = (np.searchsorted(uniq // N, np.arange(N + 1)).astype(np.int64), (uniq % N).astype(np.int64),
           pos.astype(np.int64).ravel())
    _PATTERNS.put(key, out)
    return out


def _scatter(basis, *element_matrices: np.ndarray) -> list[sp.csr_matrix]:
    """Global sparse matrices from element matrices (n_el, Nbfun, Nbfun) on the basis's DOF map: each entry summed
    into the map's CSR pattern (:func:`_pattern`) in element order, the same bits whether the pattern was cached."""
    indptr, indices, pos = _pattern(basis.element_dofs, basis.N)
    return [sp.csr_matrix((np.bincount(pos, weights=Ke.ravel(), minlength=indices.size), indices, indptr),
                          shape=(basis.N, basis.N)) for Ke in element_matrices]


def element_matrices(basis, D: np.ndarray, nu: float, rhoh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Element stiffness and mass matrices, each (n_el, Nbfun, Nbfun).

    With :math:`H = \nabla^2\varphi` at the quadrature points,
    :math:`(1-\nu) H_i\!:\!H_j + \nu\,\operatorname{tr}H_i\operatorname{tr}H_j
    = H^i_{xx}H^j_{xx} + H^i_{yy}H^j_{yy} + \nu(H^i_{xx}H^j_{yy} + H^i_{yy}H^j_{xx})
    + 2(1-\nu)H^i_{xy}H^j_{xy}`, summed by batched matrix products (the
    same integrand as a scikit-fem ``BilinearForm``, without its 441 kernel
    calls per element type).
    """
    T = basis.elem.tables(basis.mapping, basis.X, basis.tind)
    H = T["hess"]  # (Nb, 2, 2, n_el, nq)
    wD = basis.dx * D  # (n_el, nq)

    def gram(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
        # sum_q a[i, e, q] w[e, q] b[j, e, q] -> (e, i, j)
        return np.matmul(np.moveaxis(a, 0, -2), np.moveaxis(b * w, 0, -1))

    hxx, hyy, hxy = H[:, 0, 0], H[:, 1, 1], H[:, 0, 1]
    cross = gram(hxx, hyy, wD)
    Ke = gram(hxx, hxx, wD) + gram(hyy, hyy, wD) + nu * (cross + np.swapaxes(cross, 1, 2))
    Ke += 2.0 * (1.0 - nu) * gram(hxy, hxy, wD)
    Me = gram(T["value"], T["value"], basis.dx * rhoh)
    return Ke, Me


def plate_basis(mesh, element: str = "argyris", intorder: int | None = None):
    """A ``CellBasis`` of a fresh local-coordinate element on ``mesh``."""
    elem = make_element(element)
    return Basis(mesh, elem, intorder=INTORDER[element] if intorder is None else intorder)


def disc_of(geometry: Any) -> Any:
    """The :class:`~discsqueal.parameters.AnnularDisc` of a geometry (or the disc itself)."""
    return getattr(geometry, "disc", geometry)


def thickness_at(geometry: Any, x: np.ndarray) -> np.ndarray:
    """Plate thickness h(x) in m at points ``x`` (shape ``(2, ...)``), checked > 0."""
    if hasattr(geometry, "thickness") and callable(geometry.thickness):
        h = np.asarray(geometry.thickness(x[0], x[1]), dtype=float)
        h = np.broadcast_to(h, x.shape[1:])
    else:
        h = np.full(x.shape[1:], float(disc_of(geometry).thickness))
    if not np.all(h > 0):
        raise ParameterError("geometry.thickness", float(h.min()), "m", "> 0", "thickness at a quadrature point")
    return h


def circle_centre(pts: np.ndarray) -> np.ndarray:
    """Least-squares (Kasa) centre of points on a circle, shape (2, n) -> (2,)."""
    m = pts.mean(axis=1, keepdims=True)
    q = pts - m
    A = np.column_stack([2 * q[0], 2 * q[1], np.ones(q.shape[1])])
    sol = np.linalg.lstsq(A, (q**2).sum(axis=0), rcond=None)[0]
    return m[:, 0] + sol[:2]


def edge_prolongation(basis, element: str, conditions: dict[str, str]) -> sp.csr_matrix:
    """Sparse prolongation P (basis.N, n_free) imposing the edge conditions.

    Parameters
    ----------
    basis
        Plate basis.
    element
        ``"argyris"`` or ``"morley"``.
    conditions
        Boundary name -> ``"clamped" | "simply_supported" | "free"``.

    See the module docstring for the recipe per element.
    """
    mesh = basis.mesh
    N = basis.N
    fixed: list[np.ndarray] = []
    combined = []  # (rows (2, k), values (2, k)) columns replacing pairs of DOFs
    for name, cond in conditions.items():
        if cond == "free":
            continue
        if name not in mesh.boundaries:
            raise ParameterError("mesh.boundaries", name, "", "a named boundary of the mesh", f"needed for the {cond} edge")
        facets = mesh.boundaries[name]
        verts = np.unique(mesh.facets[:, facets])
        fixed.append(basis.nodal_dofs[0, verts])
        if cond == "clamped":
            fixed.append(basis.facet_dofs[0, facets])
            if element == "argyris":
                fixed.append(basis.nodal_dofs[1:3, verts].ravel())
        elif cond == "simply_supported" and element == "argyris":
            pts = mesh.p[:, verts]
            r = pts - circle_centre(pts)[:, None]
            rhat = r / np.linalg.norm(r, axis=0)
            rows = basis.nodal_dofs[1:3, verts]
            fixed.append(rows.ravel())
            combined.append((rows, rhat))
    fixed_set = np.unique(np.concatenate(fixed)) if fixed else np.zeros(0, dtype=np.int64)
    keep = np.setdiff1d(np.arange(N), fixed_set)
    r_list = [keep]
    c_list = [np.arange(keep.size)]
    v_list = [np.ones(keep.size)]
    col = keep.size
    for rows, vals in combined:
        k = rows.shape[1]
        r_list.append(rows.ravel())
        c_list.append(np.tile(col + np.arange(k), 2))
        v_list.append(vals.ravel())
        col += k
    return sp.csr_matrix(
        (np.concatenate(v_list), (np.concatenate(r_list), np.concatenate(c_list))), shape=(N, col)
    )


def assemble_plate(disc_mesh, element: str = "argyris", *, intorder: int | None = None) -> PlateSystem:
    """Assemble K, M and the edge-condition prolongation for a meshed disc.

    Parameters
    ----------
    disc_mesh
        Object with ``mesh`` (``skfem.MeshTri`` with boundaries ``"inner"``,
        ``"outer"``) and ``geometry`` (``DiscGeometry``: ``disc``,
        ``thickness(x, y)``, ``point_masses``), e.g. from
        :func:`discsqueal.meshes.gmsh_mesh.mesh_disc`.
    element
        ``"argyris"`` (C1 quintic, default) or ``"morley"`` (fast, lower bounds).
    intorder
        Quadrature order; default :data:`INTORDER`.

    Returns
    -------
    PlateSystem
    """
    mesh, geometry = disc_mesh.mesh, disc_mesh.geometry
    disc = disc_of(geometry)
    mat = disc.material
    basis = plate_basis(mesh, element, intorder)
    x = np.asarray(basis.global_coordinates())
    h = thickness_at(geometry, x)
    D = mat.youngs_modulus * h**3 / (12.0 * (1.0 - mat.poisson_ratio**2))
    Ke, Me = element_matrices(basis, D, mat.poisson_ratio, mat.density * h)
    K, M = _scatter(basis, Ke, Me)
    del Ke, Me
    masses = tuple(getattr(geometry, "point_masses", ()) or ())
    if masses:
        pts = np.array([[pm.x for pm in masses], [pm.y for pm in masses]], dtype=float)
        E = evaluation_matrix(basis, pts, "value")
        M = (M + E.T @ sp.diags([float(pm.mass) for pm in masses]) @ E).tocsr()
    P = edge_prolongation(basis, element, {"inner": disc.inner_edge, "outer": disc.outer_edge})
    return PlateSystem(K=K, M=M, P=P, basis=basis, geometry=geometry, element=element)
