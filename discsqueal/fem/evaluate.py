r"""Sparse point-evaluation matrices for plate finite element functions.

For points :math:`x_j` and a DOF vector :math:`u`, the matrix :math:`E` with

.. math::

    (E u)_j = \sum_i u_i\, \partial^\alpha \varphi_i(x_j)

evaluates the field (or a derivative) at the points; applied to a matrix of
modes it projects all of them at once.

Each point is located with a KD-tree on the triangle centroids plus a
barycentric test on the nearest candidates.  Points that lie in no triangle,
typically between a boundary chord and the true circle (at most the sagitta
:math:`h_b^2/(8R)` away), are assigned to the candidate triangle they are
closest to in barycentric terms and the element polynomial is *extrapolated*
there; :attr:`PointEvaluation.extrapolated` flags them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ..errors import ParameterError, check_choice
from .memo import ArrayMemo

COMPONENTS: tuple[str, ...] = ("value", "dx", "dy", "dxx", "dxy", "dyy")
_GROUPS = {"value": ("value",), "grad": ("dx", "dy"), "hess": ("dxx", "dxy", "dyy")}


@dataclass(frozen=True)
class PointLocation:
    """Triangles holding the points.

    Attributes
    ----------
    cells
        Triangle index per point, shape (n,).
    extrapolated
        True where the point lies outside every triangle (nearest one used).
    """

    cells: np.ndarray
    extrapolated: np.ndarray


def _barycentric(mesh, x: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Barycentric coordinates of points x (2, n) in triangles cells (n,) -> (3, n)."""
    p = mesh.p[:, mesh.t[:, cells]]  # (2, 3, n)
    c = p.mean(axis=1)
    a, b, q = p[:, 0] - c, p[:, 1] - c, x - c
    e1, e2, r = b - a, p[:, 2] - c - a, q - a
    det = e1[0] * e2[1] - e1[1] * e2[0]
    l1 = (r[0] * e2[1] - r[1] * e2[0]) / det
    l2 = (e1[0] * r[1] - e1[1] * r[0]) / det
    return np.array([1.0 - l1 - l2, l1, l2])


#: Located points kept per (triangulation, point set): a morphed mesh (same triangles, moved nodes; the study
#: samples of ``--morph``) starts from the cells found on the previous one.
LOCATION_CACHE_SIZE = 8
#: A point whose smallest barycentric coordinate in its remembered triangle is above this lies strictly inside
#: it: no other triangle of a valid mesh holds it, so the search would return that triangle.
INSIDE_MARGIN = 1e-9
_LOCATIONS = ArrayMemo(LOCATION_CACHE_SIZE)


def locate_points(mesh, points: np.ndarray, *, candidates: int = 12, tol: float = 1e-12) -> PointLocation:
    """Find the triangle of each point; see the module docstring for outside points.

    The search is per point.  The cells found are remembered per triangulation and point set
    (:data:`LOCATION_CACHE_SIZE`); on a mesh with the same triangles (a morphed one) every point strictly
    inside its remembered triangle (:data:`INSIDE_MARGIN`) keeps it, which is the triangle the search
    returns, and only the others are searched.

    Parameters
    ----------
    mesh
        A :class:`skfem.MeshTri`.
    points
        Coordinates in m, shape (2, n).
    candidates
        Nearest centroids tested per point (retried with 8x for points not found).
    tol
        Barycentric tolerance for "inside".
    """
    x = np.asarray(points, dtype=float)
    if x.ndim != 2 or x.shape[0] != 2:
        raise ParameterError("points", f"array of shape {x.shape}", "m", "shape (2, n)")
    key = ArrayMemo.key(mesh.t, x)
    hint = _LOCATIONS.get(key)
    n = x.shape[1]
    if hint is None:
        loc = _search(mesh, x, np.arange(n), np.zeros(n, dtype=np.int64), np.full(n, -np.inf), candidates, tol)
    else:
        score = _barycentric(mesh, x, hint).min(axis=0)
        inside = score > INSIDE_MARGIN
        loc = _search(mesh, x, np.flatnonzero(~inside), hint.copy(), np.where(inside, score, -np.inf), candidates,
                      tol)
    _LOCATIONS.put(key, loc.cells.copy())
    return loc


def _search(mesh, x: np.ndarray, todo: np.ndarray, cells: np.ndarray, score: np.ndarray, candidates: int,
            tol: float) -> PointLocation:
    """The candidate search for the points ``todo`` (``cells``, ``score`` hold the others' results)."""
    if todo.size == 0:
        return PointLocation(cells=cells, extrapolated=score < -tol)
    centroids = mesh.p[:, mesh.t].mean(axis=1).T
    tree = cKDTree(centroids)
    for k in (candidates, 8 * candidates):
        k = min(k, mesh.t.shape[1])
        _, cand = tree.query(x[:, todo].T, k=k)
        cand = cand.reshape(len(todo), k)
        for j in range(k):
            lam = _barycentric(mesh, x[:, todo], cand[:, j]).min(axis=0)
            better = lam > score[todo]
            cells[todo[better]] = cand[better, j]
            score[todo[better]] = lam[better]
        todo = todo[score[todo] < -tol]
        if todo.size == 0 or k == mesh.t.shape[1]:
            break
    return PointLocation(cells=cells, extrapolated=score < -tol)


def evaluation_matrices(basis, points: np.ndarray, components: tuple[str, ...] = ("value",)) -> dict[str, sp.csr_matrix]:
    """Sparse matrices, one per component, mapping DOF vectors to point values.

    Parameters
    ----------
    basis
        A scikit-fem ``CellBasis`` of a plate element (global basis with
        ``value``, ``grad`` and ``hess``).
    points
        Coordinates in m, shape (2, n).
    components
        Any of ``"value", "dx", "dy", "dxx", "dxy", "dyy"``.

    Returns
    -------
    dict
        Component name -> ``csr_matrix`` of shape (n, basis.N).
    """
    for c in components:
        check_choice("component", c, COMPONENTS)
    x = np.asarray(points, dtype=float)
    loc = locate_points(basis.mesh, x)
    cells = loc.cells
    if hasattr(basis.elem, "point_values"):  # the package's plate elements: grouped by triangle, CSR built directly
        return _point_matrices(basis, x, cells, components)
    X = basis.mapping.invF(x[:, :, None], tind=cells)  # (2, n, 1)
    n = x.shape[1]
    data = {c: np.empty((basis.Nbfun, n)) for c in components}
    for i in range(basis.Nbfun):
        f = basis.elem.gbasis(basis.mapping, X, i, tind=cells)[0]
        for c in components:
            if c == "value":
                v = np.asarray(f)
            elif c in ("dx", "dy"):
                v = f.grad[0 if c == "dx" else 1]
            else:
                a, b = {"dxx": (0, 0), "dxy": (0, 1), "dyy": (1, 1)}[c]
                v = f.hess[a, b]
            data[c][i] = v[:, 0]
    rows = np.tile(np.arange(n), basis.Nbfun)
    cols = basis.element_dofs[:, cells].ravel()
    return {
        c: sp.coo_matrix((data[c].ravel(), (rows, cols)), shape=(n, basis.N)).tocsr()
        for c in components
    }


_POINT_INDEX = {"value": 0, "dx": 1, "dy": 2, "dxx": 3, "dxy": 4, "dyy": 5}


def _point_matrices(basis, x: np.ndarray, cells: np.ndarray, components: tuple[str, ...]) -> dict[str, sp.csr_matrix]:
    """:func:`evaluation_matrices` for an element with ``point_values``: each row holds its triangle's
    ``Nbfun`` DOFs (distinct), so the CSR arrays are written directly, column indices sorted per row."""
    vals = basis.elem.point_values(basis.mesh, x, cells)  # (6, Nbfun, n)
    n, nb = cells.size, vals.shape[1]
    cols = basis.element_dofs[:, cells].T  # (n, Nbfun)
    order = np.argsort(cols, axis=1, kind="stable")
    cols = np.take_along_axis(cols, order, axis=1)
    indptr = np.arange(0, n * nb + 1, nb, dtype=np.int64)
    out = {}
    for c in components:
        data = np.take_along_axis(vals[_POINT_INDEX[c]].T, order, axis=1)
        out[c] = sp.csr_matrix((data.ravel(), cols.ravel(), indptr), shape=(n, basis.N))
    return out


def evaluation_matrix(basis, points: np.ndarray, derivative: str = "value") -> sp.csr_matrix:
    """Sparse matrix mapping a DOF vector to point values or derivatives.

    Parameters
    ----------
    basis
        Plate ``CellBasis`` (e.g. :attr:`FEModes.basis`).
    points
        Coordinates in m, shape (2, n).
    derivative
        ``"value"`` -> shape (n, N); ``"grad"`` -> (2 n, N), rows ``[d/dx; d/dy]``;
        ``"hess"`` -> (3 n, N), rows ``[d2/dx2; d2/dxdy; d2/dy2]``; or a single
        component name (``"dx"``, ``"dyy"``, ...) -> (n, N).  Reshape products as
        ``(E @ V).reshape(-1, n, V.shape[1])``.

    Notes
    -----
    Points outside the mesh (between a boundary chord and the circle) are
    evaluated by extrapolating the nearest triangle's polynomial.
    """
    check_choice("derivative", derivative, tuple(_GROUPS) + COMPONENTS[1:])
    comps = _GROUPS.get(derivative, (derivative,))
    mats = evaluation_matrices(basis, points, comps)
    if len(comps) == 1:
        return mats[comps[0]]
    return sp.vstack([mats[c] for c in comps], format="csr")


def nodal_diameters(basis, vectors: np.ndarray, radius: float, n_points: int = 256) -> np.ndarray:
    r"""Dominant circumferential harmonic ``n`` of each mode on the circle ``r = radius``.

    The mode values :math:`w(r, \varphi_j)` at ``n_points`` equally spaced
    angles are Fourier transformed; the harmonic of largest amplitude is
    returned (0 for axisymmetric modes).

    Parameters
    ----------
    basis
        Plate basis of the modes.
    vectors
        DOF vectors, shape (basis.N, n_modes).
    radius
        Radius of the sampling circle in m (centred at the origin).
    n_points
        Number of sample angles.
    """
    phi = np.linspace(0.0, 2.0 * np.pi, n_points, endpoint=False)
    E = evaluation_matrix(basis, radius * np.array([np.cos(phi), np.sin(phi)]))
    W = E @ np.asarray(vectors).reshape(basis.N, -1)
    return np.argmax(np.abs(np.fft.rfft(W, axis=0)), axis=0)
