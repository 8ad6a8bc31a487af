r"""C1 Argyris and nonconforming Morley plate elements built in local coordinates.

scikit-fem's :class:`skfem.ElementTriArgyris` and :class:`skfem.ElementTriMorley`
invert, per triangle, a Vandermonde matrix of *global* monomials
:math:`x^a y^b`.  On a disc measured in metres these matrices have condition
numbers near :math:`10^{15}`; moving the mesh by half a metre already changes
the frequencies in the fifth digit and splits degenerate doublets
(``docs/fe-notes``, pitfall 1).

Here each triangle :math:`e` gets its own coordinates

.. math::

    \xi = (x - c_e) / s_e,

with :math:`c_e` the centroid and :math:`s_e` the longest edge, and the
degrees of freedom are scaled to the same unit,
:math:`\tilde g_i = s_e^{k_i} g_i` for a :math:`k_i`-th derivative.  The local
Vandermonde matrix :math:`\tilde A_e` then depends only on the triangle's
*shape*; the basis coefficients follow from
:math:`C_e = \tilde A_e^{-1} S_e`, :math:`S_e = \operatorname{diag}(s_e^{k_i})`,
and derivatives carry the factors :math:`s_e^{-1}`, :math:`s_e^{-2}`.

Edge normals of the ``u_n`` degrees of freedom are oriented from the edge's
tangent ``p[max] - p[min]`` of its two *global* vertex numbers, so both
neighbours agree whatever the vertex order inside the triangles; on boundary
edges they point out of the domain.  No dense boundary-edge matrix is formed
(pitfall 6).

The coefficients are cached per mesh; the cache is rebuilt if the element is
handed a different mesh, but create one element per mesh anyway
(:func:`make_element` does; pitfall 5).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from skfem.element.element_global import ElementGlobal
from skfem.element.discrete_field import DiscreteField
from skfem.refdom import RefTri

from ..errors import check_choice

_TRI_EDGES = np.array([[0, 1], [1, 2], [0, 2]])  # skfem's RefTri.facets order


def _exponents(deg: int) -> np.ndarray:
    """Monomial exponents ``(a, b)``, ``a + b <= deg``, shape (N, 2)."""
    return np.array([(a, b) for a in range(deg + 1) for b in range(deg + 1 - a)])


def _derivative_matrix(exps: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """Matrix D with ``coef(d^(dx,dy) P) = D @ coef(P)`` in the monomial basis."""
    n = len(exps)
    index = {tuple(e): k for k, e in enumerate(exps)}
    D = np.zeros((n, n))
    for k, (a, b) in enumerate(exps):
        if a >= dx and b >= dy:
            c = math.perm(int(a), dx) * math.perm(int(b), dy)
            D[index[(a - dx, b - dy)], k] = c
    return D


def _monomials(exps: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """All monomials at local points ``xi`` (2, ...) -> (N, ...)."""
    deg = int(exps.max())
    px = np.stack([xi[0] ** k for k in range(deg + 1)])
    py = np.stack([xi[1] ** k for k in range(deg + 1)])
    return px[exps[:, 0]] * py[exps[:, 1]]


#: Triangles per block of :meth:`_LocalPowerElement.blocks`: a block's tables stay in cache, where the whole
#: mesh's (100 MB on the 30k-DOF five-bolt disc) cost more to write and read back than to compute.
EVALUATE_BLOCK = 256


class _LocalPowerElement(ElementGlobal):
    """Triangle element with a power basis in element-local scaled coordinates.

    Subclasses set ``maxdeg``, ``nodal_dofs``, ``facet_dofs`` (0 or 1, the
    edge-midpoint normal derivative), ``dofnames``, ``doflocs`` and
    ``vertex_derivatives``: the multi-indices ``(dx, dy)`` of the vertex
    degrees of freedom.
    """

    refdom = RefTri
    vertex_derivatives: tuple[tuple[int, int], ...] = ((0, 0),)

    def __init__(self) -> None:
        self._exps = _exponents(self.maxdeg)
        self._D = {
            (dx, dy): _derivative_matrix(self._exps, dx, dy)
            for dx in range(3)
            for dy in range(3 - dx)
        }
        self._mesh = None
        self._coef: np.ndarray | None = None  # (nel, N, Nbfun), derivative-unit scaled
        self._centre: np.ndarray | None = None
        self._scale: np.ndarray | None = None
        self._mcache: tuple | None = None

    # -- per-mesh set-up ---------------------------------------------------
    def _setup(self, mesh) -> None:
        p, t = mesh.p, mesh.t
        if p.shape[0] != 2 or t.shape[0] != 3:
            raise ValueError(f"{type(self).__name__} needs a 2-D triangle mesh")
        c = p[:, t].mean(axis=1)  # (2, nel)
        verts = p[:, t] - c[:, None, :]  # (2, 3, nel) relative to the centroid
        edges = verts[:, _TRI_EDGES[:, 1]] - verts[:, _TRI_EDGES[:, 0]]  # (2, 3, nel)
        s = np.sqrt((edges**2).sum(axis=0)).max(axis=0)  # (nel,)
        xv = verts / s  # local vertex coordinates
        rows = []
        for v in range(3):
            M = _monomials(self._exps, xv[:, v])  # (N, nel)
            for d in self.vertex_derivatives:
                rows.append((self._D[d].T @ M).T)  # (nel, N)
        if self.facet_dofs:
            gi = t[_TRI_EDGES[:, 0]]
            gj = t[_TRI_EDGES[:, 1]]
            flip = np.where(gj > gi, 1.0, -1.0)  # tangent from lower to higher global number
            tang = edges * flip
            normal = np.stack([tang[1], -tang[0]]) / np.sqrt((tang**2).sum(axis=0))
            boundary = np.isin(mesh.t2f, mesh.boundary_facets())  # (3, nel)
            mids = 0.5 * (verts[:, _TRI_EDGES[:, 0]] + verts[:, _TRI_EDGES[:, 1]])
            outward = np.where((mids * normal).sum(axis=0) > 0.0, 1.0, -1.0)
            normal = normal * np.where(boundary, outward, 1.0)
            for f in range(3):
                M = _monomials(self._exps, mids[:, f] / s)
                gx = (self._D[(1, 0)].T @ M).T
                gy = (self._D[(0, 1)].T @ M).T
                rows.append(normal[0, f][:, None] * gx + normal[1, f][:, None] * gy)
        A = np.stack(rows, axis=1)  # (nel, Nbfun, N): scaled dof i of monomial k
        orders = [sum(d) for d in self.vertex_derivatives] * 3 + [1] * (3 * self.facet_dofs)
        C = np.linalg.inv(A) * s[:, None, None] ** np.array(orders, dtype=float)[None, None, :]
        self._mesh, self._coef, self._centre, self._scale = mesh, C, c, s
        self._all = np.arange(t.shape[1])
        self._mcache = None

    def condition_numbers(self, mesh) -> np.ndarray:
        """Condition numbers of the local (scaled) Vandermonde matrices, one per triangle."""
        if self._mesh is not mesh:
            self._setup(mesh)
        orders = [sum(d) for d in self.vertex_derivatives] * 3 + [1] * (3 * self.facet_dofs)
        Ainv = self._coef / self._scale[:, None, None] ** np.array(orders, dtype=float)
        return np.linalg.cond(Ainv)

    # -- evaluation --------------------------------------------------------
    #: Value, d/dx, d/dy, d2/dx2, d2/dxdy, d2/dy2 as derivative multi-indices: the components of
    #: :meth:`tables` and :meth:`point_values`, in this order.
    POINT_COMPONENTS: tuple[tuple[int, int], ...] = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))

    def evaluate(self, mapping, X, tind: np.ndarray | slice, components: Sequence[tuple[int, int]]) -> np.ndarray:
        """The global derivatives ``components`` of all basis functions of the triangles ``tind`` at reference
        points ``X``, shape (n_el, len(components), Nbfun, n_pt).

        One batched product per triangle: the rows :math:`s_e^{-|d|}(D_d C_e)^T` of all components against its
        monomials at the points, so every table comes out contiguous per triangle (no transposing copies).
        """
        mesh = mapping.mesh
        if self._mesh is not mesh:
            self._setup(mesh)
        cells = self._all[tind] if isinstance(tind, slice) else tind
        x = mapping.F(X, tind=cells)  # (2, nel_t, nq)
        xi = (x - self._centre[:, cells, None]) / self._scale[None, cells, None]
        M = np.ascontiguousarray(np.moveaxis(_monomials(self._exps, xi), 0, 1))  # (nel_t, N, nq)
        C = self._coef[tind]  # (nel_t, N, Nbfun); a view for a slice
        nel, N, nb = C.shape
        nc = len(components)
        Dcat = np.concatenate([self._D[d].T if d != (0, 0) else np.eye(N) for d in components], axis=1)
        Z = np.matmul(np.swapaxes(C, 1, 2), Dcat).reshape(nel, nb, nc, N)  # (D_d C_e)[k, b] at [e, b, d, k]
        orders = np.array([sum(d) for d in components], dtype=float)
        Z *= (self._scale[cells, None] ** -orders[None, :])[:, None, :, None]
        W = np.ascontiguousarray(np.swapaxes(Z, 1, 2)).reshape(nel, nc * nb, N)
        return np.matmul(W, M).reshape(nel, nc, nb, M.shape[-1])

    def blocks(self, basis, components: Sequence[tuple[int, int]], size: int = EVALUATE_BLOCK):
        """``(slice, table)`` for the triangles of ``basis`` block by block of ``size``: the slice into its
        triangles and :meth:`evaluate` of ``components`` at its quadrature points (n, len(components),
        Nbfun, n_pt), so that no table of the whole mesh is formed."""
        nel = int(basis.nelems)
        tind = None if basis.tind is None else np.asarray(basis.tind)
        for a in range(0, nel, size):
            sl = slice(a, min(a + size, nel))
            yield sl, self.evaluate(basis.mapping, basis.X, sl if tind is None else tind[sl], components)

    def tables(self, mapping, X, tind=None) -> dict[str, np.ndarray]:
        """All basis functions and global derivatives at reference points ``X``.

        Returns a dict with ``value`` (Nbfun, n_el, n_pt), ``grad`` (Nbfun, 2,
        n_el, n_pt) and ``hess`` (Nbfun, 2, 2, n_el, n_pt; read-only, its two
        mixed entries one array): views of one :meth:`evaluate`.  The last
        result is cached (by identity of ``X`` and ``tind``): scikit-fem's
        per-function ``gbasis`` calls share one evaluation and get views.
        """
        if self._mesh is not mapping.mesh:
            self._setup(mapping.mesh)
        if tind is None:
            tind = self._all
        cache = self._mcache
        if cache is not None and cache[0] is X and cache[1] is tind:
            return cache[2]
        R = self.evaluate(mapping, X, slice(None) if tind is self._all else tind, self.POINT_COMPONENTS)
        nel, _, nb, nq = R.shape
        st = R.strides
        hess = np.lib.stride_tricks.as_strided(R[:, 3:], shape=(nb, 2, 2, nel, nq),
                                               strides=(st[2], st[1], st[1], st[0], st[3]), writeable=False)
        out = {"value": R[:, 0].transpose(1, 0, 2), "grad": R[:, 1:3].transpose(2, 1, 0, 3), "hess": hess}
        self._mcache = (X, tind, out)
        return out

    def point_values(self, mesh, x: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """All basis functions and their global derivatives at global points, shape (6, Nbfun, n).

        The components are :data:`POINT_COMPONENTS` (value, d/dx, d/dy, d2/dx2, d2/dxdy, d2/dy2) of
        each basis function of the triangle ``cells[j]`` at ``x[:, j]`` (extrapolating its polynomial
        for a point outside it), the numbers :meth:`tables` gives through scikit-fem's mapping.
        Points are grouped by triangle, so each triangle's coefficient matrix is applied once to all
        its points (no per-point copy of it, no inverse mapping).
        """
        if self._mesh is not mesh:
            self._setup(mesh)
        x = np.asarray(x, dtype=float)
        cells = np.asarray(cells, dtype=np.int64)
        n, N = cells.size, len(self._exps)
        s = self._scale[cells]
        xi = (x - self._centre[:, cells]) / s
        M = _monomials(self._exps, xi).T  # (n, N)
        D = np.concatenate([self._D[d] if d != (0, 0) else np.eye(N) for d in self.POINT_COMPONENTS], axis=1)
        Md = (M @ D).reshape(n, len(self.POINT_COMPONENTS), N)
        C = self._coef
        out = np.empty((n, len(self.POINT_COMPONENTS), C.shape[-1]))
        order = np.argsort(cells, kind="stable")
        sc = cells[order]
        starts = np.flatnonzero(np.r_[True, sc[1:] != sc[:-1]])
        for a, b in zip(starts, np.r_[starts[1:], n]):
            idx = order[a:b]
            out[idx] = Md[idx] @ C[sc[a]]
        orders = np.array([sum(d) for d in self.POINT_COMPONENTS], dtype=float)
        out /= s[:, None, None] ** orders[None, :, None]
        return np.moveaxis(out, 0, -1)

    # -- skfem interface ---------------------------------------------------
    #: Set while a :class:`~discsqueal.fem.plate.PlateBasis` is built: its tables wait for their first use.
    defer_tables: bool = False

    def gbasis(self, mapping, X, i, tind=None):
        if self.defer_tables:
            return (None,)
        T = self.tables(mapping, X, tind)
        return (DiscreteField(value=T["value"][i], grad=T["grad"][i], hess=T["hess"][i]),)

    def _nbfun(self) -> int:
        return 3 * self.nodal_dofs + 3 * self.facet_dofs


class ElementTriArgyrisLocal(_LocalPowerElement):
    """Argyris quintic C1 triangle (21 DOFs) in local scaled coordinates.

    Vertex DOFs ``u, u_x, u_y, u_xx, u_xy, u_yy``; edge-midpoint DOF ``u_n``.
    Same DOF layout and names as :class:`skfem.ElementTriArgyris`.
    """

    nodal_dofs = 6
    facet_dofs = 1
    maxdeg = 5
    dofnames = ["u", "u_x", "u_y", "u_xx", "u_xy", "u_yy", "u_n"]
    vertex_derivatives = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))
    doflocs = np.array([[0.0, 0.0]] * 6 + [[1.0, 0.0]] * 6 + [[0.0, 1.0]] * 6 + [[0.5, 0.0], [0.5, 0.5], [0.0, 0.5]])


class ElementTriMorleyLocal(_LocalPowerElement):
    """Morley quadratic nonconforming triangle (6 DOFs) in local scaled coordinates.

    Vertex DOF ``u``; edge-midpoint DOF ``u_n``.  Gives lower bounds on the
    eigenvalues of the clamped/free plate in practice.
    """

    nodal_dofs = 1
    facet_dofs = 1
    maxdeg = 2
    dofnames = ["u", "u_n"]
    vertex_derivatives = ((0, 0),)
    doflocs = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5]])


ELEMENTS: dict[str, type[_LocalPowerElement]] = {
    "argyris": ElementTriArgyrisLocal,
    "morley": ElementTriMorleyLocal,
}


def make_element(name: str = "argyris") -> _LocalPowerElement:
    """A *fresh* element instance (``"argyris"`` or ``"morley"``); use one per mesh."""
    check_choice("element", name, tuple(ELEMENTS))
    return ELEMENTS[name]()
