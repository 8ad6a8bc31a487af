r"""Reissner-Mindlin plate modes on a meshed disc, free of shear locking.

Fields: deflection :math:`w` and rotations :math:`\theta` (in-plane
displacement :math:`u = -z\,\theta`; :math:`\theta \to \nabla w` for a thin
plate).  Weak form of free vibration with thickness :math:`h(x)`:

.. math::

    \int_\Omega D\big[(1-\nu)\,\varepsilon(\theta):\varepsilon(\eta)
        + \nu\,\nabla\!\cdot\theta\,\nabla\!\cdot\eta\big]
      + \kappa G h\,(\nabla w - \theta)\cdot(\nabla v - \eta)\,dA
    = \omega^2\Big[\int_\Omega \rho h\, w v + \frac{\rho h^3}{12}\,\theta\cdot\eta\,dA
      + \sum_k m_k w(x_k) v(x_k)\Big],

:math:`D = E h^3 / (12 (1 - \nu^2))`, :math:`G = E / (2 (1 + \nu))`, shear
correction factor :math:`\kappa` (default :data:`SHEAR_FACTOR` = pi^2/12,
Mindlin's; 5/6 allowed).

**Discretisation (shear-locking free by construction).**  The unknowns are
:math:`w` and the *shear strain* :math:`\gamma = \nabla w - \theta`:

.. math:: \theta_h = \nabla w_h - \gamma_h, \qquad
    w_h \in \text{Argyris (C}^1\text{ quintic)}, \quad
    \gamma_h \in [P_k]^2 \text{ (continuous Lagrange, default } k = 2).

Both :math:`w_h` and :math:`\theta_h` are :math:`H^1`-conforming, so this is a
Galerkin method (frequencies converge from above).  The Kirchhoff constraint
:math:`\gamma = 0` is met exactly by the discrete space, so as
:math:`h \to 0` the solution tends to the Argyris Kirchhoff one instead of
locking: the "hierarchic" shear-deformable formulation (Long, Bornemann &
Cirak, IJNME 90, 2012; Echter, Oesterle & Bischoff, CMAME 254, 2013;
analysed for C1 splines by Beirao da Veiga et al., CMAME 209, 2012).

Edges: ``"clamped"`` uses the Argyris clamp of :mod:`discsqueal.fem.plate`
(:math:`w = \nabla w = 0`, edge :math:`w_n = 0`) and :math:`\gamma = 0` at the
edge nodes, hence :math:`\theta = 0`; ``"free"`` (and every hole edge) is
natural.  ``"simply_supported"`` is not offered for the Mindlin plate.
Straight-edged meshes (``MeshSettings.order = 1``) are the tested case
(plate.py: do not clamp curved Argyris edges).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from skfem import Basis, ElementTriP1, ElementTriP2, ElementTriP3, ElementTriP4

from ..errors import ParameterError, check_int
from ..meshes.gmsh_mesh import MeshSettings
from .eigen import one_blas_thread, shift_invert_modes
from .evaluate import evaluation_matrices, locate_points
from .mindlin_analytic import SHEAR_FACTOR
from .plate import circle_centre, disc_of, thickness_at, plate_basis

__all__ = ["MindlinModes", "MindlinSystem", "MindlinEvaluation", "assemble_mindlin", "mindlin_evaluation",
           "solve_mindlin_modes", "SHEAR_FACTOR", "DEFAULT_SHEAR_ORDER", "DEFAULT_MESH", "clamp_prolongation",
           "shear_basis", "shear_order"]

_LAGRANGE = {1: ElementTriP1, 2: ElementTriP2, 3: ElementTriP3, 4: ElementTriP4}
_DEGREE = {v: k for k, v in _LAGRANGE.items()}


def shear_basis(mesh: Any, order: int, intorder: int | None = None) -> Any:
    """The scalar Lagrange basis of degree ``order`` (1..4) of each shear-strain component, as the solver builds it."""
    k = check_int("shear_order", order, 1, 4)
    return Basis(mesh, _LAGRANGE[k](), intorder=INTORDER if intorder is None else intorder)


def shear_order(basis: Any) -> int:
    """Degree of the Lagrange element of a shear basis (:func:`shear_basis`, :attr:`MindlinModes.shear_basis`)."""
    return _DEGREE[type(basis.elem)]
#: Polynomial degree of the shear-strain field gamma (see the module notes).
DEFAULT_SHEAR_ORDER = 2
#: Default mesh of the Mindlin plate (m): the clamp needs finer hub edges than
#: Kirchhoff, the P2 shear field tolerates a coarse interior.  Paper disc,
#: hole-free: 29.3k DOFs, every n = 0..8 (m = 0) frequency within 8e-5 of
#: :func:`~discsqueal.fem.mindlin_analytic.mindlin_mode` (benchmarks/bench_thick.py).
DEFAULT_MESH = MeshSettings(size=0.06, boundary_size=0.0025, inner_boundary_size=0.00075, grading=1.5)
#: Quadrature order (Argyris hessians are cubic, rotary inertia of P4 gamma is degree 8).
INTORDER = 8


@dataclass(frozen=True)
class MindlinSystem:
    """Assembled Mindlin matrices, unknowns ``[w (Argyris) | gamma_x | gamma_y]``.

    Attributes
    ----------
    K, M
        Stiffness and mass on all ``ndofs`` DOFs, CSR.
    P
        Prolongation (ndofs, n_free) imposing the edge conditions.
    basis, shear_basis
        Argyris ``CellBasis`` of w and scalar Lagrange basis of each gamma component.
    geometry, shear_factor
        Geometry and kappa used.
    """

    K: sp.csr_matrix
    M: sp.csr_matrix
    P: sp.csr_matrix
    basis: Any
    shear_basis: Any
    geometry: Any
    shear_factor: float

    @property
    def ndofs(self) -> int:
        return int(self.basis.N + 2 * self.shear_basis.N)

    def reduced(self) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """``(P^T K P, P^T M P)``."""
        PT = self.P.T.tocsr()
        return (PT @ self.K @ self.P).tocsr(), (PT @ self.M @ self.P).tocsr()


def _gram(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """sum_q a[e, i, q] w[e, q] b[e, j, q] -> (e, i, j)."""
    return np.matmul(a, np.swapaxes(b * w[:, None, :], 1, 2))


def _element_matrices(bw, bg, D, nu, kGh, rhoh, rhoI) -> tuple[np.ndarray, np.ndarray]:
    r"""Element matrices (n_el, 21 + 2 Ng, 21 + 2 Ng) of the local DOFs ``[w | gx | gy]``.

    With :math:`\varepsilon = \nabla\nabla w - \operatorname{sym}\nabla\gamma`, the bending
    density is :math:`D[\varepsilon_{xx}^2 + \varepsilon_{yy}^2 + 2\nu\varepsilon_{xx}\varepsilon_{yy}
    + 2(1-\nu)\varepsilon_{xy}^2]`; shear :math:`\kappa G h|\gamma|^2`; mass
    :math:`\rho h w^2 + \rho I |\nabla w - \gamma|^2`.  Block by block of triangles, the
    deflection's tables from its element's own evaluation (``elem.blocks``), never the whole mesh's at once.
    """
    nel, nw, ng = int(bw.nelems), int(bw.Nbfun), int(bg.Nbfun)
    dx = np.asarray(bw.dx)
    gv_all = np.stack([np.broadcast_to(np.asarray(bg.basis[i][0]), dx.shape) for i in range(ng)], axis=1)
    gg_all = np.stack([np.broadcast_to(bg.basis[i][0].grad, (2,) + dx.shape) for i in range(ng)], axis=2)
    weights = [np.broadcast_to(dx * c, dx.shape) for c in (D, kGh, rhoh, rhoI)]
    nb = nw + 2 * ng
    Ke = np.empty((nel, nb, nb))
    Me = np.empty((nel, nb, nb))
    for sl, R in bw.elem.blocks(bw, bw.elem.POINT_COMPONENTS):  # R: (n, 6, nw, nq), value .. w_yy
        gv, gx, gy = gv_all[sl], gg_all[0, sl], gg_all[1, sl]  # (n, ng, nq)
        zw, zg = np.zeros_like(R[:, 0]), np.zeros_like(gv)
        exx = np.concatenate([R[:, 3], -gx, zg], axis=1)
        eyy = np.concatenate([R[:, 5], zg, -gy], axis=1)
        exy = np.concatenate([R[:, 4], -0.5 * gy, -0.5 * gx], axis=1)
        tx = np.concatenate([R[:, 1], -gv, zg], axis=1)  # theta_x = w_x - gamma_x
        ty = np.concatenate([R[:, 2], zg, -gv], axis=1)
        sx = np.concatenate([zw, gv, zg], axis=1)  # gamma_x
        sy = np.concatenate([zw, zg, gv], axis=1)
        wv = np.concatenate([R[:, 0], zg, zg], axis=1)
        wD, wS, wM, wI = (w[sl] for w in weights)
        cross = _gram(exx, eyy, wD)
        K = _gram(exx, exx, wD) + _gram(eyy, eyy, wD) + nu * (cross + np.swapaxes(cross, 1, 2))
        K += 2.0 * (1.0 - nu) * _gram(exy, exy, wD)
        K += _gram(sx, sx, wS) + _gram(sy, sy, wS)
        Ke[sl] = K
        Me[sl] = _gram(wv, wv, wM) + _gram(tx, tx, wI) + _gram(ty, ty, wI)
    return Ke, Me


def _dofs(bw, bg) -> np.ndarray:
    """Global DOF numbers of the local DOFs, (21 + 2 Ng, n_el)."""
    return np.vstack([bw.element_dofs, bw.N + bg.element_dofs, bw.N + bg.N + bg.element_dofs])


def _scatter(dofs: np.ndarray, Ke: np.ndarray, N: int) -> sp.csr_matrix:
    rows = np.broadcast_to(dofs.T[:, :, None], Ke.shape).ravel()
    cols = np.broadcast_to(dofs.T[:, None, :], Ke.shape).ravel()
    return sp.coo_matrix((Ke.ravel(), (rows, cols)), shape=(N, N)).tocsr()


def assemble_mindlin(disc_mesh: Any, *, shear_factor: float = SHEAR_FACTOR,
                     shear_order: int = DEFAULT_SHEAR_ORDER) -> MindlinSystem:
    """Assemble K, M and the edge-condition prolongation of the Mindlin plate.

    Parameters
    ----------
    disc_mesh
        :class:`~discsqueal.meshes.gmsh_mesh.DiscMesh` (holes, ``geometry.thickness``,
        ``geometry.point_masses`` as in :func:`discsqueal.fem.plate.assemble_plate`).
    shear_factor
        :math:`\\kappa` in (0, 1].
    shear_order
        Degree k of the Lagrange shear-strain field, 1..4.
    """
    if not 0.0 < float(shear_factor) <= 1.0:
        raise ParameterError("shear_factor", shear_factor, "", "(0, 1]")
    k = check_int("shear_order", shear_order, 1, 4)
    mesh, geometry = disc_mesh.mesh, disc_mesh.geometry
    disc = disc_of(geometry)
    edges = {"inner": disc.inner_edge, "outer": disc.outer_edge}
    for name, cond in edges.items():
        if cond == "simply_supported":
            raise ParameterError(f"disc.{name}_edge", cond, "", "'clamped' or 'free'", "for the Mindlin plate")
    mat = disc.material
    bw = plate_basis(mesh, "argyris", INTORDER)
    bg = Basis(mesh, _LAGRANGE[k](), intorder=INTORDER)
    h = thickness_at(geometry, np.asarray(bw.global_coordinates()))
    E, nu, rho = mat.youngs_modulus, mat.poisson_ratio, mat.density
    D = E * h**3 / (12.0 * (1.0 - nu**2))
    kGh = float(shear_factor) * E / (2.0 * (1.0 + nu)) * h
    Ke, Me = _element_matrices(bw, bg, D, nu, kGh, rho * h, rho * h**3 / 12.0)
    dofs = _dofs(bw, bg)
    N = bw.N + 2 * bg.N
    K, M = _scatter(dofs, Ke, N), _scatter(dofs, Me, N)
    del Ke, Me
    masses = tuple(getattr(geometry, "point_masses", ()) or ())
    if masses:
        pts = np.array([[pm.x for pm in masses], [pm.y for pm in masses]], dtype=float)
        Ew = evaluation_matrices(bw, pts, ("value",))["value"]
        Ew = sp.hstack([Ew, sp.csr_matrix((pts.shape[1], 2 * bg.N))]).tocsr()
        M = (M + Ew.T @ sp.diags([float(pm.mass) for pm in masses]) @ Ew).tocsr()
    P = clamp_prolongation(bw, bg, [name for name, cond in edges.items() if cond == "clamped"])
    return MindlinSystem(K=K, M=M, P=P, basis=bw, shear_basis=bg, geometry=geometry, shear_factor=float(shear_factor))


def clamp_prolongation(bw: Any, bg: Any, clamped: list[str]) -> sp.csr_matrix:
    r"""Prolongation ``u = P q`` of ``[w | gamma_x | gamma_y]`` for the Mindlin clamp.

    A Mindlin clamp is :math:`w = 0`, :math:`\theta = \nabla w - \gamma = 0`; the
    shear strain :math:`\gamma = \nabla w` is *not* zero there.  On each clamped
    boundary (a circle, centre fitted as in :mod:`discsqueal.fem.plate`):

    - Argyris vertex DOFs: :math:`w = 0`; :math:`(w_x, w_y) = g\,\hat r` with one
      free DOF :math:`g` per vertex (zero tangential slope along the exact circle);
      second derivatives and the edge :math:`w_n` stay free;
    - gamma at the vertices: :math:`\gamma = g\,\hat r` (the same g, so
      :math:`\theta = 0` there);
    - gamma at the edge-interior Lagrange nodes: :math:`\gamma = \hat r\,
      (\hat r\cdot\nabla w_h)`, a multi-point constraint on the Argyris DOFs.
    """
    Nw, Ng = bw.N, bg.N
    mesh = bw.mesh
    fixed_w: list[np.ndarray] = []
    g_rows: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []  # (w_x, w_y, gx, gy) rows per vertex
    g_vals: list[np.ndarray] = []
    node_dofs: list[np.ndarray] = []
    node_pts: list[np.ndarray] = []
    node_rhat: list[np.ndarray] = []
    h_rows: list[np.ndarray] = []
    radius: list[np.ndarray] = []
    for name in clamped:
        if name not in mesh.boundaries:
            raise ParameterError("mesh.boundaries", name, "", "a named boundary of the mesh", "needed for the clamped edge")
        facets = mesh.boundaries[name]
        verts = np.unique(mesh.facets[:, facets])
        centre = circle_centre(mesh.p[:, verts])
        r = mesh.p[:, verts] - centre[:, None]
        fixed_w.append(bw.nodal_dofs[0, verts])
        g_rows.append((bw.nodal_dofs[1, verts], bw.nodal_dofs[2, verts], bg.nodal_dofs[0, verts], bg.nodal_dofs[0, verts]))
        g_vals.append(r / np.linalg.norm(r, axis=0))
        h_rows.append(bw.nodal_dofs[3:6, verts])
        radius.append(np.full(verts.size, np.linalg.norm(r, axis=0).mean()))
        dv = bg.get_dofs(facets=facets)
        inner_nodes = np.setdiff1d(dv.flatten(), bg.nodal_dofs[0, verts])
        if inner_nodes.size:
            x = bg.doflocs[:, inner_nodes]
            rn = x - centre[:, None]
            node_dofs.append(inner_nodes)
            node_pts.append(x)
            node_rhat.append(rn / np.linalg.norm(rn, axis=0))
    if not clamped:
        return sp.identity(Nw + 2 * Ng, format="csr")
    gx = np.concatenate([c for _, _, c, _ in g_rows])
    rh = np.concatenate(g_vals, axis=1)
    n_g = rh.shape[1]
    cons_g = np.concatenate(node_dofs) if node_dofs else np.zeros(0, dtype=np.int64)
    hr = np.concatenate(h_rows, axis=1)  # (3, n_g): w_xx, w_xy, w_yy rows
    rad = np.concatenate(radius)
    wx = np.concatenate([a for a, _, _, _ in g_rows])
    wy = np.concatenate([b for _, b, _, _ in g_rows])
    keep_w = np.setdiff1d(np.arange(Nw), np.concatenate(fixed_w + [wx, wy, hr.ravel()]))
    keep_g = np.setdiff1d(np.arange(Ng), np.concatenate([gx, cons_g]))
    nk = keep_w.size
    nq = nk + 3 * n_g
    gcol, acol, bcol = nk + np.arange(n_g), nk + n_g + np.arange(n_g), nk + 2 * n_g + np.arange(n_g)
    nx, ny = rh
    tx, ty = -ny, nx
    # H = a n n^T + b (n t^T + t n^T) + (g / radius) t t^T: w = 0 on the circle to second order
    hess = [(nx * nx, 2 * nx * tx, tx * tx / rad), (nx * ny, nx * ty + tx * ny, tx * ty / rad), (ny * ny, 2 * ny * ty, ty * ty / rad)]
    rows = [keep_w, wx, wy]
    cols = [np.arange(nk), gcol, gcol]
    vals = [np.ones(nk), nx, ny]
    for k, (ca, cb, cg) in enumerate(hess):
        rows += [hr[k]] * 3
        cols += [acol, bcol, gcol]
        vals += [ca, cb, cg]
    Pw = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(Nw, nq))
    blocks = []
    for comp in range(2):
        rows = [keep_g, gx]
        cols = [nq + comp * keep_g.size + np.arange(keep_g.size), gcol]
        vals = [np.ones(keep_g.size), rh[comp]]
        Pg = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(Ng, nq + 2 * keep_g.size))
        if cons_g.size:
            pts = np.concatenate(node_pts, axis=1)
            rn = np.concatenate(node_rhat, axis=1)
            E = evaluation_matrices(bw, pts, ("dx", "dy"))
            Ewr = sp.diags(rn[0]) @ E["dx"] + sp.diags(rn[1]) @ E["dy"]  # r_hat . grad w at the nodes
            C = sp.diags(rn[comp]) @ Ewr @ Pw
            S = sp.csr_matrix((np.ones(cons_g.size), (cons_g, np.arange(cons_g.size))), shape=(Ng, cons_g.size))
            Pg = Pg + S @ sp.hstack([C, sp.csr_matrix((cons_g.size, 2 * keep_g.size))])
        blocks.append(Pg)
    Pw_full = sp.hstack([Pw, sp.csr_matrix((Nw, 2 * keep_g.size))])
    return sp.vstack([Pw_full] + blocks, format="csr")


@dataclass(frozen=True, eq=False)
class MindlinModes:
    """Mindlin plate modes, compatible in spirit with :class:`~discsqueal.fem.eigen.FEModes`.

    Attributes
    ----------
    omega
        Angular frequencies in rad/s, ascending.
    vectors
        Full mode vectors ``[w | gamma_x | gamma_y]`` (ndofs, n_modes), unit modal
        mass in the Mindlin sense (``V^T M V = I``, rotary inertia included).
        Sign: the largest |w| DOF of each mode is positive.
    basis
        Argyris ``CellBasis`` of w (what :func:`~discsqueal.fem.identify.identify_modes`
        evaluates with :attr:`deflection_vectors`).
    shear_basis
        Scalar Lagrange basis of each shear-strain component.
    geometry, ndofs, n_free, shear_factor
        As for FEModes; ``ndofs`` counts all three fields.
    """

    omega: np.ndarray
    vectors: np.ndarray
    basis: Any
    shear_basis: Any
    geometry: Any
    ndofs: int
    n_free: int
    shear_factor: float
    element: str = "argyris+P2"
    plate_theory: str = "mindlin"

    def __post_init__(self) -> None:
        if self.vectors.shape != (self.ndofs, self.omega.size):
            raise ParameterError("MindlinModes.vectors", f"shape {self.vectors.shape}", "", f"({self.ndofs}, {self.omega.size})")

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.omega / (2.0 * math.pi)

    @property
    def deflection_vectors(self) -> np.ndarray:
        """The w part of :attr:`vectors`, (basis.N, n_modes): Argyris DOFs of the deflection."""
        return self.vectors[: self.basis.N]


def solve_mindlin_modes(disc_mesh: Any, *, n_modes: int | None = None, band_hz: tuple[float, float] | None = None,
                        shear_factor: float = SHEAR_FACTOR, shear_order: int = DEFAULT_SHEAR_ORDER,
                        system: MindlinSystem | None = None) -> MindlinModes:
    r"""Mindlin modes ``K v = omega^2 M v``, ``v^T M v = 1``, of a meshed disc.

    Parameters
    ----------
    disc_mesh
        :class:`~discsqueal.meshes.gmsh_mesh.DiscMesh`.
    n_modes, band_hz
        The lowest ``n_modes`` (default 20) or all modes in ``(f_min, f_max)`` Hz.
    shear_factor
        :math:`\kappa`, default pi^2/12.
    shear_order
        Lagrange degree of the shear strain (default 2).
    system
        Reuse an assembled :class:`MindlinSystem`.
    """
    if n_modes is not None and band_hz is not None:
        raise ParameterError("n_modes/band_hz", (n_modes, band_hz), "", "at most one of n_modes and band_hz")
    if n_modes is None and band_hz is None:
        n_modes = 20
    with one_blas_thread():  # as solve_modes: threaded BLAS on a busy machine costs CPU, no time
        ms = system if system is not None else assemble_mindlin(disc_mesh, shear_factor=shear_factor,
                                                                shear_order=shear_order)
        Kr, Mr = ms.reduced()
        band = None if band_hz is None else (2 * math.pi * band_hz[0], 2 * math.pi * band_hz[1])
        disc = disc_of(ms.geometry)
        sigma = None
        if (disc.inner_edge, disc.outer_edge) == ("free", "free") and band is None:
            sigma = -disc.flexural_rigidity / (disc.mass_per_area * disc.outer_radius**4)
        sol = shift_invert_modes(Kr, Mr, n_modes=n_modes, band=band, sigma=sigma)
    V = ms.P @ sol.vectors
    nw = ms.basis.N
    idx = np.argmax(np.abs(V[:nw]), axis=0)
    V = V * np.sign(V[idx, np.arange(V.shape[1])])
    order = _DEGREE[type(ms.shear_basis.elem)]  # (the argument shear_order shadows the function)
    return MindlinModes(omega=sol.omega, vectors=np.ascontiguousarray(V), basis=ms.basis, shear_basis=ms.shear_basis,
                        geometry=ms.geometry, ndofs=ms.ndofs, n_free=int(ms.P.shape[1]),
                        shear_factor=ms.shear_factor, element=f"argyris+P{order}")


@dataclass(frozen=True)
class MindlinEvaluation:
    r"""Sparse point-evaluation matrices (n_points, ndofs) acting on full Mindlin vectors.

    ``W @ v`` is w, ``THETA_X @ v`` and ``THETA_Y @ v`` the rotations
    :math:`\theta = \nabla w - \gamma` (in-plane displacement at height z:
    :math:`-z\,\theta`; on the faces :math:`\mp (h/2)\theta` replaces the
    Kirchhoff :math:`\mp (h/2)\nabla w`).  ``W_DX, W_DY`` are the slope of w;
    ``THETA_X_DX, THETA_X_DY, THETA_Y_DX, THETA_Y_DY`` the Cartesian derivatives of
    the rotations (for :math:`\partial_\varphi = x\partial_y - y\partial_x`
    transport terms).  ``extrapolated`` flags points outside every triangle.
    """

    W: sp.csr_matrix
    THETA_X: sp.csr_matrix
    THETA_Y: sp.csr_matrix
    W_DX: sp.csr_matrix
    W_DY: sp.csr_matrix
    THETA_X_DX: sp.csr_matrix
    THETA_X_DY: sp.csr_matrix
    THETA_Y_DX: sp.csr_matrix
    THETA_Y_DY: sp.csr_matrix
    extrapolated: np.ndarray


def _lagrange_values(basis: Any, points: np.ndarray) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix]:
    """Value, d/dx and d/dy matrices (n, basis.N) of a scalar Lagrange basis at points."""
    loc = locate_points(basis.mesh, points)
    X = basis.mapping.invF(points[:, :, None], tind=loc.cells)
    n = points.shape[1]
    data = np.empty((3, basis.Nbfun, n))
    for i in range(basis.Nbfun):
        f = basis.elem.gbasis(basis.mapping, X, i, tind=loc.cells)[0]
        data[0, i] = np.asarray(f)[:, 0]
        data[1, i], data[2, i] = f.grad[0][:, 0], f.grad[1][:, 0]
    rows = np.tile(np.arange(n), basis.Nbfun)
    cols = basis.element_dofs[:, loc.cells].ravel()
    return tuple(sp.coo_matrix((d.ravel(), (rows, cols)), shape=(n, basis.N)).tocsr() for d in data)  # type: ignore[return-value]


def mindlin_evaluation(modes: MindlinModes | MindlinSystem, points: np.ndarray) -> MindlinEvaluation:
    """Matrices giving w, theta_x, theta_y (and derivatives) at ``points`` (m, shape (2, n)).

    Projection of all modes at once: ``E.THETA_X @ modes.vectors`` has shape (n, n_modes).
    """
    x = np.asarray(points, dtype=float)
    if x.ndim != 2 or x.shape[0] != 2:
        raise ParameterError("points", f"array of shape {x.shape}", "m", "shape (2, n)")
    bw, bg = modes.basis, modes.shear_basis
    Ew = evaluation_matrices(bw, x, ("value", "dx", "dy", "dxx", "dxy", "dyy"))
    G, Gx, Gy = _lagrange_values(bg, x)
    Z = sp.csr_matrix((x.shape[1], bg.N))

    def row(w_part, gx_part, gy_part) -> sp.csr_matrix:
        return sp.hstack([w_part, gx_part if gx_part is not None else Z, gy_part if gy_part is not None else Z], format="csr")

    return MindlinEvaluation(
        W=row(Ew["value"], None, None), THETA_X=row(Ew["dx"], -G, None), THETA_Y=row(Ew["dy"], None, -G),
        W_DX=row(Ew["dx"], None, None), W_DY=row(Ew["dy"], None, None),
        THETA_X_DX=row(Ew["dxx"], -Gx, None), THETA_X_DY=row(Ew["dxy"], -Gy, None),
        THETA_Y_DX=row(Ew["dxy"], None, -Gx), THETA_Y_DY=row(Ew["dyy"], None, -Gy),
        extrapolated=locate_points(bw.mesh, x).extrapolated)
