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
#: the study samples of ``--morph``).  Building one through the entities costs 20 ms on the 30k-DOF five-bolt
#: disc (170 ms by sorting all DOF pairs), summing a matrix into it a few ms, against 25 ms per matrix for SciPy's
#: COO -> CSR.
PATTERN_CACHE_SIZE = 4
_PATTERNS = ArrayMemo(PATTERN_CACHE_SIZE)


def _pattern(dofs: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR ``indptr``, ``indices`` of the assembled matrix and the position in its data of every element entry
    (cached per DOF map, :data:`PATTERN_CACHE_SIZE`): by :func:`_entity_pattern` where the DOFs come in
    entities (the six vertex DOFs of an Argyris triangle), by a sort of all element entries otherwise."""
    key = ArrayMemo.key(dofs, np.array([N]))
    hit = _PATTERNS.get(key)
    if hit is not None:
        return hit
    dofs = np.asarray(dofs, dtype=np.int64)
    out = _entity_pattern(dofs, N)
    if out is None:
        out = _sorted_pattern(dofs, N)
    _PATTERNS.put(key, out)
    return out


def _sorted_pattern(dofs: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_pattern` by one sort of the keys ``row N + column`` of all element entries."""
    nb, ne = dofs.shape
    rows = np.broadcast_to(dofs.T[:, :, None], (ne, nb, nb)).ravel()
    cols = np.broadcast_to(dofs.T[:, None, :], (ne, nb, nb)).ravel()
    uniq, pos = np.unique(rows * N + cols, return_inverse=True)
    return (np.searchsorted(uniq // N, np.arange(N + 1)).astype(np.int64), (uniq % N).astype(np.int64),
            pos.astype(np.int64).ravel())


def _entity_pattern(dofs: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """:func:`_pattern` through the entities of the DOF map: the same three arrays as :func:`_sorted_pattern`, from
    a sort of the entity pairs only (36 per Argyris triangle instead of 441 DOF pairs; 0.02 s against 0.17 s on
    the 30k-DOF five-bolt disc).

    An entity is a run of element rows whose DOFs are consecutive in every element (a vertex's six DOFs); the
    runs must partition 0..N-1 into contiguous ranges, one size each, or None (the caller sorts the DOF pairs).
    Every row of an entity then has the same columns: its neighbour entities' ranges in order.
    """
    nb, ne = dofs.shape
    if nb < 2:
        return None
    start = np.flatnonzero(np.r_[True, ~np.all(dofs[1:] == dofs[:-1] + 1, axis=1)])
    size = np.diff(np.r_[start, nb])
    if np.all(size == 1):
        return None
    first, ent = np.unique(dofs[start].ravel(), return_inverse=True)  # entities by first DOF, in DOF order
    ent = ent.reshape(start.size, ne)
    esize = np.zeros(first.size, np.int64)
    esize[ent] = np.broadcast_to(size[:, None], ent.shape)
    if (np.any(esize[ent] != size[:, None]) or first[0] != 0 or np.any(first[1:] != first[:-1] + esize[:-1])
            or first[-1] + esize[-1] != N):
        return None
    nblk, E = start.size, first.size
    blk = np.repeat(np.arange(nblk), size)  # element row -> its entity slot
    kloc = np.arange(nb) - start[blk]  # element row -> its place in the entity
    ea = np.broadcast_to(ent.T[:, :, None], (ne, nblk, nblk)).ravel()
    eb = np.broadcast_to(ent.T[:, None, :], (ne, nblk, nblk)).ravel()
    ukey, epos = np.unique(ea * E + eb, return_inverse=True)
    urow, ucol = ukey // E, ukey % E
    eptr = np.searchsorted(urow, np.arange(E + 1))
    w = esize[ucol]  # columns per entity pair
    cw = np.concatenate([[0], np.cumsum(w)])
    off = cw[:-1] - cw[eptr[urow]]  # first column of the pair inside its entity's row
    L = cw[eptr[1:]] - cw[eptr[:-1]]  # row length per entity
    cols = np.repeat(first[ucol] - cw[:-1], w) + np.arange(cw[-1])  # entity rows, as DOF columns
    rent = np.repeat(np.arange(E), esize)  # DOF -> entity
    indptr = np.concatenate([[0], np.cumsum(L[rent])])
    indices = cols[np.repeat(cw[eptr[rent]] - indptr[:-1], L[rent]) + np.arange(indptr[-1])]
    epos = epos.reshape(ne, nblk, nblk)
    pos = indptr[dofs.T][:, :, None] + off[epos[:, blk[:, None], blk[None, :]]] + kloc[None, None, :]
    return (np.asarray(indptr, dtype=np.int64), np.asarray(indices, dtype=np.int64),
            np.asarray(pos, dtype=np.int64).reshape(-1))


def _scatter(basis, *element_matrices: np.ndarray) -> list[sp.csr_matrix]:
    """Global sparse matrices from element matrices (n_el, Nbfun, Nbfun) on the basis's DOF map: each entry summed
    into the map's CSR pattern (:func:`_pattern`) in element order, the same bits whether the pattern was cached."""
    indptr, indices, pos = _pattern(basis.element_dofs, basis.N)
    return [sp.csr_matrix((np.bincount(pos, weights=Ke.ravel(), minlength=indices.size), indices, indptr),
                          shape=(basis.N, basis.N)) for Ke in element_matrices]


#: Derivatives of the basis the plate's element matrices need: value, w_xx, w_xy, w_yy.
_PLATE_COMPONENTS = ((0, 0), (2, 0), (1, 1), (0, 2))


def element_matrices(basis, D: np.ndarray, nu: float, rhoh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Element stiffness and mass matrices, each (n_el, Nbfun, Nbfun).

    With :math:`H = \nabla^2\varphi` at the quadrature points,
    :math:`(1-\nu) H_i\!:\!H_j + \nu\,\operatorname{tr}H_i\operatorname{tr}H_j
    = H^i_{xx}H^j_{xx} + H^i_{yy}H^j_{yy} + \nu(H^i_{xx}H^j_{yy} + H^i_{yy}H^j_{xx})
    + 2(1-\nu)H^i_{xy}H^j_{xy}`, summed by batched matrix products (the
    same integrand as a scikit-fem ``BilinearForm``, without its 441 kernel
    calls per element type), block by block of triangles from the
    element's own evaluation (``elem.blocks``), never the whole mesh's
    tables at once.
    """
    nel, nb = int(basis.nelems), int(basis.Nbfun)
    dx = np.asarray(basis.dx)
    wD_all = np.broadcast_to(dx * D, dx.shape)
    wM_all = np.broadcast_to(dx * rhoh, dx.shape)
    Ke = np.empty((nel, nb, nb))
    Me = np.empty((nel, nb, nb))

    def gram(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
        # sum_q a[e, i, q] w[e, q] b[e, j, q] -> (e, i, j)
        return np.matmul(a, np.swapaxes(b * w[:, None, :], 1, 2))

    for sl, R in basis.elem.blocks(basis, _PLATE_COMPONENTS):  # R: (n, 4, Nbfun, nq)
        v, hxx, hxy, hyy = (R[:, c] for c in range(4))
        wD = wD_all[sl]
        cross = gram(hxx, hyy, wD)
        K = gram(hxx, hxx, wD) + gram(hyy, hyy, wD) + nu * (cross + np.swapaxes(cross, 1, 2))
        K += 2.0 * (1.0 - nu) * gram(hxy, hxy, wD)
        Ke[sl] = K
        Me[sl] = gram(v, v, wM_all[sl])
    return Ke, Me


class PlateBasis(Basis):
    """scikit-fem's ``CellBasis`` of a local-coordinate plate element whose per-function tables (``basis``, what
    scikit-fem's forms and ``interpolate`` read) are evaluated on their first use, not when it is built: the
    plate's own assembly (:func:`element_matrices`) and mode fields (``reduced.fe_projection``) evaluate the
    element block by block and never need them."""

    @property
    def basis(self) -> list:
        tables = self.__dict__.get("_tables")
        if tables is None:
            tables = [self.elem.gbasis(self.mapping, self.X, j, tind=self.tind) for j in range(self.Nbfun)]
            self.__dict__["_tables"] = tables
        return tables

    @basis.setter
    def basis(self, value: list) -> None:  # CellBasis.__init__'s list, placeholders while the tables wait
        self.__dict__["_tables"] = None if any(f[0] is None for f in value) else value


def plate_basis(mesh, element: str = "argyris", intorder: int | None = None):
    """A :class:`PlateBasis` of a fresh local-coordinate element on ``mesh``."""
    elem = make_element(element)
    elem.defer_tables = True
    try:
        return PlateBasis(mesh, elem, intorder=INTORDER[element] if intorder is None else intorder)
    finally:
        elem.defer_tables = False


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
    M = with_point_masses(M, basis, geometry)
    P = edge_prolongation(basis, element, {"inner": disc.inner_edge, "outer": disc.outer_edge})
    return PlateSystem(K=K, M=M, P=P, basis=basis, geometry=geometry, element=element)


def with_point_masses(M: sp.spmatrix, basis: Any, geometry: Any) -> sp.csr_matrix:
    """The mass matrix ``M`` of the plate basis with the geometry's point masses (``point_masses``: x, y in m,
    mass in kg) added on the deflection at their points; ``M`` itself where there are none."""
    masses = tuple(getattr(geometry, "point_masses", ()) or ())
    if not masses:
        return M
    pts = np.array([[pm.x for pm in masses], [pm.y for pm in masses]], dtype=float)
    E = evaluation_matrix(basis, pts, "value")
    return (M + E.T @ sp.diags([float(pm.mass) for pm in masses]) @ E).tocsr()
