r"""FE mode shapes projected into the moving-mode reduced model.

The FE modes (unit modal mass, in the disc frame) are evaluated once on a
polar grid over the contact radii (:mod:`discsqueal.reduced.polar`): value and
Cartesian first and second derivatives through sparse evaluation matrices of
the FE basis, converted to :math:`\Phi, \partial_r\Phi, \partial_\varphi\Phi,
\partial_r\partial_\varphi\Phi`, and zeroed inside holes.  The reduced model is
then built by exactly the same code as for the analytic modes
(:func:`discsqueal.reduced.model.build_reduced_model`).

The disc inertia integrals of the fixed-frame reading are assembled with
scikit-fem over the whole FE disc (holes and thickness variation included):

.. math::

    W^{(1)}_{ij} = \int\rho h\,\Phi_i\,\partial_\varphi\Phi_j\,dA,\qquad
    W^{(2)}_{ij} = \int\rho h\,\Phi_i\,\partial_\varphi^2\Phi_j\,dA,

with :math:`\partial_\varphi = x\partial_y - y\partial_x` and
:math:`\partial_\varphi^2 = x^2\partial_{yy} - 2xy\,\partial_{xy} + y^2\partial_{xx}
- x\partial_x - y\partial_y`.

Reissner-Mindlin FE modes (:class:`~discsqueal.fem.mindlin.MindlinModes`,
``plate_theory == "mindlin"``) are tabulated with their rotation fields
:math:`\theta = \nabla w - \gamma` as well (:func:`~discsqueal.reduced.polar.polar_rotations`),
which the contact integrals use for the in-plane face displacement
(:mod:`discsqueal.reduced.contact`); ``w`` and its derivatives, and
:math:`W^{(1)}, W^{(2)}`, come from the deflection part of the mode vectors.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..errors import ParameterError
from ..parameters import BrakeSystem
from .contact import ContactQuadrature, default_n_time
from .model import ReducedModel, build_reduced_model
from .polar import (PolarGrid, PolarModeValues, contact_polar_grid, grid_sector_quadrature, material_mask,
                    polar_derivatives, polar_rotations)

COMPONENTS = ("value", "dx", "dy", "dxx", "dxy", "dyy")


def plate_theory_of(fe_modes: Any) -> str:
    """``"mindlin"`` for :class:`~discsqueal.fem.mindlin.MindlinModes`, ``"kirchhoff"`` for :class:`~discsqueal.fem.eigen.FEModes`."""
    return str(getattr(fe_modes, "plate_theory", "kirchhoff"))


def _deflection(fe_modes: Any) -> np.ndarray:
    """Mode vectors of the deflection basis (the w part of Mindlin vectors)."""
    return getattr(fe_modes, "deflection_vectors", fe_modes.vectors)


def fe_inertia_integrals(fe_modes: Any, indices: Sequence[int], *, method: str = "fields") -> tuple[np.ndarray, np.ndarray]:
    r""":math:`W^{(1)}, W^{(2)}` of the selected FE modes (the deflection part of Mindlin modes).

    .. math::

        W^{(1)}_{ab} = \int \rho h\, \Phi_a (x \partial_y - y \partial_x)\Phi_b\, dA, \qquad
        W^{(2)}_{ab} = \int \rho h\, \Phi_a (x \partial_y - y \partial_x)^2 \Phi_b\, dA.

    ``method="fields"`` (default): the modes are interpolated at the
    quadrature points once and the integrals summed there, with
    :math:`\rho h` evaluated once; ``"assembly"``: the earlier path, two
    scikit-fem bilinear forms assembled on all DOFs and projected (the form
    re-evaluates the thickness for each of the 21 x 21 local pairs).  They
    agree to round-off.
    """
    geometry = fe_modes.geometry
    rho = geometry.disc.material.density if geometry is not None else None
    if rho is None:
        raise ParameterError("fe_modes.geometry", None, "", "a DiscGeometry", "needed for rho h")
    basis = fe_modes.basis
    V = _deflection(fe_modes)[:, list(indices)]
    if method == "assembly":
        return _inertia_by_assembly(basis, geometry, rho, V)
    if method != "fields":
        raise ParameterError("method", method, "", "'fields' or 'assembly'")
    X = np.asarray(basis.global_coordinates())
    x, y = X[0][:, None, :], X[1][:, None, :]  # (nel, 1, nq)
    wq = rho * geometry.thickness(X[0], X[1]) * np.asarray(basis.dx)
    m = V.shape[1]
    F = _fields(basis, V)  # (nel, m, 6, nq): value, d/dx, d/dy, d2/dx2, d2/dxdy, d2/dy2 of every mode
    val, gx, gy, hxx, hxy, hyy = (F[:, :, c] for c in range(6))
    d1 = x * gy - y * gx
    d2 = x * x * hyy - 2 * x * y * hxy + y * y * hxx - x * gx - y * gy
    vw = np.swapaxes(val * wq[:, None, :], 0, 1).reshape(m, -1)
    return vw @ np.swapaxes(d1, 0, 1).reshape(m, -1).T, vw @ np.swapaxes(d2, 0, 1).reshape(m, -1).T


def _fields(basis: Any, V: np.ndarray) -> np.ndarray:
    """Values and first and second derivatives of the DOF vectors ``V`` (columns) at the quadrature points,
    shape (nel, m, 6, nq): one batched product per element of its basis tables and the modes' element
    DOFs (what ``basis.interpolate`` gives one vector at a time), block by block of triangles where the
    element evaluates itself (``elem.blocks``, the plate elements)."""
    nb = basis.Nbfun
    Ve = np.transpose(V[basis.element_dofs], (1, 2, 0))  # (nel, m, nb)
    nel, m = Ve.shape[0], Ve.shape[1]
    if hasattr(basis.elem, "blocks"):
        F = np.empty((nel, m, 6, np.shape(basis.X)[-1]))
        for sl, R in basis.elem.blocks(basis, basis.elem.POINT_COMPONENTS):  # R: (n, 6, nb, nq)
            F[sl] = np.swapaxes(np.matmul(Ve[sl, None], R), 1, 2)  # (n, 6, m, nq) -> (n, m, 6, nq)
        return F
    f0 = basis.basis[0][0]
    nq = np.shape(f0.value)[-1]
    T = np.empty((nel, nb, 6, nq))
    for i in range(nb):
        f = basis.basis[i][0]
        T[:, i, 0], T[:, i, 1], T[:, i, 2] = f.value, f.grad[0], f.grad[1]
        T[:, i, 3], T[:, i, 4], T[:, i, 5] = f.hess[0, 0], f.hess[0, 1], f.hess[1, 1]
    return np.matmul(Ve, T.reshape(nel, nb, 6 * nq)).reshape(nel, m, 6, nq)


def _inertia_by_assembly(basis: Any, geometry: Any, rho: float, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from skfem import BilinearForm

    def rhoh(x: np.ndarray) -> np.ndarray:
        return rho * geometry.thickness(x[0], x[1])

    @BilinearForm
    def w1(u, v, w):  # v: Phi_i (test), u: Phi_j (trial)
        x, y = w.x
        return rhoh(w.x) * v * (x * u.grad[1] - y * u.grad[0])

    @BilinearForm
    def w2(u, v, w):
        x, y = w.x
        H = u.hess
        d2 = x * x * H[1, 1] - 2 * x * y * H[0, 1] + y * y * H[0, 0] - x * u.grad[0] - y * u.grad[1]
        return rhoh(w.x) * v * d2

    A1 = w1.assemble(basis)
    A2 = w2.assemble(basis)
    return V.T @ (A1 @ V), V.T @ (A2 @ V)


def tabulate_fe(fe_modes: Any, indices: Sequence[int], grid: PolarGrid, *, labels: Sequence[str] | None = None,
                nodal_diameters: Sequence[int] | None = None, omegas: np.ndarray | None = None) -> PolarModeValues:
    """Evaluate FE modes ``indices`` on ``grid`` (material frame), holes masked."""
    from ..fem.evaluate import evaluation_matrices

    idx = list(int(i) for i in indices)
    if not idx:
        raise ParameterError("indices", idx, "", "at least one mode index")
    if max(idx) >= fe_modes.n_modes or min(idx) < 0:
        raise ParameterError("indices", idx, "", f"mode indices in [0, {fe_modes.n_modes - 1}]")
    pts = grid.points()
    E = evaluation_matrices(fe_modes.basis, pts, COMPONENTS)
    V = _deflection(fe_modes)[:, idx]
    shape = (len(idx), grid.r.size, grid.n_phi)
    cart = {c: np.ascontiguousarray((E[c] @ V).T).reshape(shape) for c in COMPONENTS}
    pol = polar_derivatives(grid, cart)
    holes = fe_modes.geometry.all_holes() if fe_modes.geometry is not None else ()
    mask = material_mask(grid, holes)
    W1, W2 = fe_inertia_integrals(fe_modes, idx)
    rot: dict[str, np.ndarray] = {}
    if plate_theory_of(fe_modes) == "mindlin":
        from ..fem.mindlin import mindlin_evaluation

        Em = mindlin_evaluation(fe_modes, pts)
        Vm = fe_modes.vectors[:, idx]
        mats = {"tx": Em.THETA_X, "ty": Em.THETA_Y, "tx_dx": Em.THETA_X_DX, "tx_dy": Em.THETA_X_DY,
                "ty_dx": Em.THETA_Y_DX, "ty_dy": Em.THETA_Y_DY}
        rc = {k: np.ascontiguousarray((A @ Vm).T).reshape(shape) for k, A in mats.items()}
        rot = {k: v * mask for k, v in polar_rotations(grid, rc).items()}
    return PolarModeValues(
        grid=grid,
        w=pol["w"] * mask,
        dr=pol["dr"] * mask,
        dphi=pol["dphi"] * mask,
        drdphi=pol["drdphi"] * mask,
        omegas=np.asarray(fe_modes.omega[idx] if omegas is None else omegas, float),
        labels=tuple(labels) if labels is not None else tuple(f"FE mode {i}" for i in idx),
        W1=W1,
        W2=W2,
        nodal_diameters=None if nodal_diameters is None else np.asarray(nodal_diameters, int),
        **rot,
    )


@dataclass(frozen=True, eq=False)
class FEProjection:
    """FE modes tabulated on the contact's polar grid, with the contact quadrature: builds reduced models.

    :meth:`model` gives the reduced model of any subset of the tabulated modes
    (a doublet, or all of them for the N-mode model); this is the one way an
    FE-backed reduced model is built (``analyse``, studies and tests).
    """

    values: PolarModeValues
    quadrature: ContactQuadrature
    system: BrakeSystem
    n_time: int

    @property
    def n_modes(self) -> int:
        return int(self.values.w.shape[0])

    def model(self, indices: Sequence[int] | None = None, *, doublet_n: int | None = None) -> ReducedModel:
        """Reduced model of the tabulated modes ``indices`` (default: all)."""
        idx = list(range(self.n_modes)) if indices is None else [int(i) for i in indices]
        if not idx or min(idx) < 0 or max(idx) >= self.n_modes:
            raise ParameterError("indices", idx, "", f"mode indices in [0, {self.n_modes - 1}]")
        sys = self.system
        return build_reduced_model(self.values.subset(idx), sys.contact, sys.operation.speed, sys.disc.thickness,
                                   n_time=self.n_time, quadrature=self.quadrature, doublet_n=doublet_n, pad=sys.pad)


def fe_projection(
    fe_modes: Any,
    system: BrakeSystem,
    *,
    max_order: int,
    indices: Sequence[int] | None = None,
    values: PolarModeValues | None = None,
    n_r: int = 16,
    min_points: int = 1440,
    labels: Sequence[str] | None = None,
    nodal_diameters: Sequence[int] | None = None,
    sectors: int = 1,
) -> FEProjection:
    """Tabulate FE modes on the polar grid of ``system.contact`` and its sector quadrature.

    Parameters
    ----------
    fe_modes
        :class:`~discsqueal.fem.eigen.FEModes`.
    system
        Disc, contact and speed.
    max_order
        Highest angular harmonic to resolve in the products of mode shapes
        (sets the number of time samples per revolution,
        :func:`~discsqueal.reduced.contact.default_n_time`); FE modes of a
        perturbed disc carry harmonics beyond their nominal n.
    indices
        Modes to tabulate (default: all).
    values
        An existing tabulation on the same grid (e.g. cached per geometry and
        contact radii: the grid does not depend on the contact angle).
    n_r, min_points, labels, nodal_diameters
        Grid resolution and mode labels (:func:`tabulate_fe`).
    sectors
        Rotational symmetry of the FE mesh (``DiscMesh.sectors``): the time samples are a multiple of it
        (:func:`~discsqueal.reduced.contact.default_n_time`), so the model keeps the mesh's symmetry.
    """
    n_time = default_n_time(max_order, sectors)
    if values is None:
        grid = contact_polar_grid(system.contact, n_time, n_r=n_r, min_points=min_points)
        idx = list(range(fe_modes.n_modes)) if indices is None else list(indices)
        values = tabulate_fe(fe_modes, idx, grid, labels=labels, nodal_diameters=nodal_diameters)
    quad = grid_sector_quadrature(system.contact, values.grid)
    return FEProjection(values=values, quadrature=quad, system=system, n_time=n_time)


def fe_reduced_model(
    fe_modes: Any,
    indices: Sequence[int],
    system: BrakeSystem,
    *,
    max_order: int,
    n_r: int = 16,
    min_points: int = 1440,
    labels: Sequence[str] | None = None,
    nodal_diameters: Sequence[int] | None = None,
    doublet_n: int | None = None,
    sectors: int = 1,
) -> ReducedModel:
    """Reduced model of the FE modes ``indices`` under ``system.contact`` (:func:`fe_projection`, then :meth:`FEProjection.model`)."""
    proj = fe_projection(fe_modes, system, max_order=max_order, indices=indices, n_r=n_r, min_points=min_points,
                         labels=labels, nodal_diameters=nodal_diameters, sectors=sectors)
    return proj.model(doublet_n=doublet_n)


def align_pair(values: PolarModeValues, reference: PolarModeValues) -> np.ndarray:
    """Orthogonal 2x2 (or m x m) Q with ``Q @ values ~ reference`` on the grid (Procrustes).

    For a degenerate FE pair any rotation within the pair is an equally valid
    basis; aligning it with the analytic cos/sin pair makes coefficients
    comparable term by term.  Not meaningful for a genuinely split pair.
    """
    a = values.w.reshape(values.w.shape[0], -1)
    b = reference.w.reshape(reference.w.shape[0], -1)
    C = b @ a.T
    U, _, Vt = np.linalg.svd(C)
    return U @ Vt


def rotated(values: PolarModeValues, Q: np.ndarray) -> PolarModeValues:
    """Mode set ``Q @ values`` (a new basis of the same modal subspace)."""
    f = lambda A: np.einsum("ij,jkl->ikl", Q, A)  # noqa: E731
    rot = {} if values.rot_r is None else {k: f(getattr(values, k)) for k in ("rot_r", "rot_phi", "rot_r_dphi")}
    return PolarModeValues(
        grid=values.grid, w=f(values.w), dr=f(values.dr), dphi=f(values.dphi), drdphi=f(values.drdphi),
        omegas=values.omegas, labels=values.labels, W1=Q @ values.W1 @ Q.T, W2=Q @ values.W2 @ Q.T,
        nodal_diameters=values.nodal_diameters, **rot,
    )
