r"""Mode shapes sampled once on a polar grid: rotation becomes an index shift.

The contact integrals of the moving-mode model need :math:`\Phi`,
:math:`\partial_r\Phi`, :math:`\partial_\varphi\Phi` and
:math:`\partial_r\partial_\varphi\Phi` at the contact quadrature points for every
time sample of the period, at the material angles :math:`\theta-\Omega t_s`.
Evaluating an FE basis there afresh for each time step would mean point
location per step.  Instead the modes are evaluated once on a polar grid

.. math::

    r_k\ (\text{Gauss points of } [r_i, r_o]),\qquad
    \varphi_j = \varphi_0 + j\,\Delta\varphi,\quad \Delta\varphi = 2\pi/N_\varphi,

whose angular spacing divides the time step's rotation
(:math:`N_\varphi = L\,N_t`), and the contact sector uses grid angles
(fractional weights at its two ends).  Every requested material angle is then a
grid angle, and :meth:`PolarModeValues.evaluate` is a gather.  Points of the
grid inside a hole carry zero mode values, so the contact integrals cover
material only.

From Cartesian derivatives (FE) the polar ones are

.. math::

    \partial_r w = c\,w_x + s\,w_y,\qquad
    \partial_\varphi w = r(-s\,w_x + c\,w_y),\qquad
    \partial_r\partial_\varphi w = -s\,w_x + c\,w_y
        + r\big(-s c\,w_{xx} + (c^2 - s^2) w_{xy} + s c\,w_{yy}\big),

with :math:`c=\cos\varphi`, :math:`s=\sin\varphi`.  Mindlin modes also carry the
rotation :math:`\theta` (:func:`polar_rotations`):

.. math::

    \theta_r = c\,\theta_x + s\,\theta_y,\qquad
    r\theta_\varphi = r(-s\,\theta_x + c\,\theta_y),\qquad
    \partial_\varphi\theta_r = \theta_\varphi
        + r\big(c(-s\,\partial_x\theta_x + c\,\partial_y\theta_x)
        + s(-s\,\partial_x\theta_y + c\,\partial_y\theta_y)\big),

which are the Kirchhoff lines above for :math:`\theta=\nabla w`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_int
from ..parameters import Contact
from .contact import ContactQuadrature
from .modes import ModeValues


@dataclass(frozen=True, eq=False)
class PolarGrid:
    """Radii ``r`` (nr,) and uniform angles ``phi0 + j 2 pi / n_phi`` (material frame)."""

    r: np.ndarray
    phi0: float
    n_phi: int

    @property
    def dphi(self) -> float:
        return 2 * math.pi / self.n_phi

    @property
    def phi(self) -> np.ndarray:
        return self.phi0 + self.dphi * np.arange(self.n_phi)

    def points(self) -> np.ndarray:
        """Cartesian coordinates (2, nr * n_phi), radius-major."""
        R, P = np.meshgrid(self.r, self.phi, indexing="ij")
        return np.stack([(R * np.cos(P)).ravel(), (R * np.sin(P)).ravel()])


def contact_polar_grid(contact: Contact, n_time: int, *, n_r: int = 16, min_points: int = 1440) -> PolarGrid:
    """Polar grid over the contact radii whose angular step divides ``2 pi / n_time``.

    The grid has ``n_phi = L n_time >= min_points`` angles starting at 0; it
    depends on the contact only through its radii, so one tabulation serves
    every contact angle and position (:func:`grid_sector_quadrature` weights
    the cells cut by the sector ends by their covered fraction).
    """
    n_time = check_int("n_time", n_time, 1)
    n_r = check_int("n_r", n_r, 2)
    L = max(1, math.ceil(min_points / n_time))
    n_phi = L * n_time
    x, _ = np.polynomial.legendre.leggauss(n_r)
    ri, ro = contact.inner_radius, contact.outer_radius
    r = 0.5 * (ro - ri) * x + 0.5 * (ro + ri)
    return PolarGrid(r=r, phi0=0.0, n_phi=n_phi)


def grid_sector_quadrature(contact: Contact, grid: PolarGrid) -> ContactQuadrature:
    """Sector quadrature on grid angles: Gauss in r, midpoint cells in theta.

    Cells cut by the sector ends get their covered fraction as weight, so the
    sector angle is integrated exactly for constant integrands.
    """
    ri, ro = contact.inner_radius, contact.outer_radius
    x, wx = np.polynomial.legendre.leggauss(grid.r.size)
    r = 0.5 * (ro - ri) * x + 0.5 * (ro + ri)
    if not np.allclose(r, grid.r, rtol=1e-13, atol=0):
        raise ParameterError("grid.r", grid.r.tolist()[:3], "m", "the Gauss points of [r_i, r_o]")
    wr = 0.5 * (ro - ri) * wx * r
    d = grid.dphi
    lo = contact.center - 0.5 * contact.angle
    hi = contact.center + 0.5 * contact.angle
    j0 = math.floor((lo - grid.phi0) / d + 0.5) - 1
    j1 = math.ceil((hi - grid.phi0) / d - 0.5) + 1
    js = np.arange(j0, j1 + 1)
    centres = grid.phi0 + js * d
    cover = np.clip(np.minimum(centres + d / 2, hi) - np.maximum(centres - d / 2, lo), 0.0, d)
    keep = cover > 1e-15 * d
    theta = centres[keep]
    return ContactQuadrature(r=r, theta=theta, weights=wr[:, None] * cover[keep][None, :])


@dataclass(frozen=True, eq=False)
class PolarModeValues:
    """Mode shapes and derivatives tabulated on a :class:`PolarGrid`.

    Implements the mode-shape-set interface of :mod:`discsqueal.reduced.modes`
    for points on the grid (any angle congruent to a grid angle); values are
    zero where the grid point is not material (inside a hole).
    """

    grid: PolarGrid
    w: np.ndarray
    dr: np.ndarray
    dphi: np.ndarray
    drdphi: np.ndarray
    omegas: np.ndarray
    labels: tuple[str, ...]
    W1: np.ndarray
    W2: np.ndarray
    nodal_diameters: np.ndarray | None = None
    rot_r: np.ndarray | None = None
    rot_phi: np.ndarray | None = None
    rot_r_dphi: np.ndarray | None = None

    @property
    def plate_theory(self) -> str:
        """``"mindlin"`` when the rotation fields are tabulated, else ``"kirchhoff"``."""
        return "kirchhoff" if self.rot_r is None else "mindlin"

    def evaluate(self, r: np.ndarray, phi: np.ndarray) -> ModeValues:
        r, phi = np.broadcast_arrays(np.asarray(r, float), np.asarray(phi, float))
        ir = np.searchsorted(self.grid.r, r)
        ir = np.clip(ir, 0, self.grid.r.size - 1)
        ok_r = np.isclose(self.grid.r[ir], r, rtol=1e-12, atol=0)
        x = (phi - self.grid.phi0) / self.grid.dphi
        ip = np.rint(x)
        if not ok_r.all() or np.max(np.abs(x - ip), initial=0.0) > 1e-6:
            raise ParameterError("evaluate points", "off the polar grid", "", "grid radii and angles",
                                 "use the contact quadrature of grid_sector_quadrature")
        flat = ir * self.grid.n_phi + ip.astype(np.int64) % self.grid.n_phi

        def gather(F: np.ndarray) -> np.ndarray:  # F[:, ir, ip], from a (point, mode) table: 7x faster than fancy indexing
            tab = np.ascontiguousarray(np.moveaxis(F, 0, -1)).reshape(-1, F.shape[0])
            return np.moveaxis(np.take(tab, flat, axis=0), -1, 0)

        rot = {} if self.rot_r is None else {k: gather(getattr(self, k)) for k in ("rot_r", "rot_phi", "rot_r_dphi")}
        return ModeValues(w=gather(self.w), dr=gather(self.dr), dphi=gather(self.dphi), drdphi=gather(self.drdphi), **rot)

    def inertia_integrals(self) -> tuple[np.ndarray, np.ndarray]:
        return self.W1, self.W2

    def subset(self, index: list[int] | np.ndarray, omegas: np.ndarray | None = None) -> "PolarModeValues":
        """Some of the modes (optionally with other frequencies)."""
        idx = np.asarray(index, int)
        nd = None if self.nodal_diameters is None else self.nodal_diameters[idx]
        rot = {} if self.rot_r is None else {k: getattr(self, k)[idx] for k in ("rot_r", "rot_phi", "rot_r_dphi")}
        return PolarModeValues(
            grid=self.grid,
            w=self.w[idx],
            dr=self.dr[idx],
            dphi=self.dphi[idx],
            drdphi=self.drdphi[idx],
            omegas=self.omegas[idx] if omegas is None else np.asarray(omegas, float),
            labels=tuple(self.labels[i] for i in idx),
            W1=self.W1[np.ix_(idx, idx)],
            W2=self.W2[np.ix_(idx, idx)],
            nodal_diameters=nd,
            **rot,
        )


def polar_derivatives(grid: PolarGrid, cart: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Polar derivatives from Cartesian ones, arrays ``(m, nr, n_phi)``."""
    R, P = np.meshgrid(grid.r, grid.phi, indexing="ij")
    c, s = np.cos(P), np.sin(P)
    wx, wy = cart["dx"], cart["dy"]
    wxx, wxy, wyy = cart["dxx"], cart["dxy"], cart["dyy"]
    tang = -s * wx + c * wy
    return {
        "w": cart["value"],
        "dr": c * wx + s * wy,
        "dphi": R * tang,
        "drdphi": tang + R * (-s * c * wxx + (c * c - s * s) * wxy + s * c * wyy),
    }


def polar_rotations(grid: PolarGrid, rot: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``rot_r, rot_phi (= r theta_phi), rot_r_dphi`` from Cartesian rotations and their derivatives.

    ``rot`` holds ``tx, ty, tx_dx, tx_dy, ty_dx, ty_dy``, arrays ``(m, nr, n_phi)``.
    """
    R, P = np.meshgrid(grid.r, grid.phi, indexing="ij")
    c, s = np.cos(P), np.sin(P)
    tp = -s * rot["tx"] + c * rot["ty"]
    return {
        "rot_r": c * rot["tx"] + s * rot["ty"],
        "rot_phi": R * tp,
        "rot_r_dphi": tp + R * (c * (-s * rot["tx_dx"] + c * rot["tx_dy"]) + s * (-s * rot["ty_dx"] + c * rot["ty_dy"])),
    }


def tabulate_analytic(shapes, grid: PolarGrid, holes=()) -> PolarModeValues:
    """Analytic mode shapes on a polar grid (the oracle for FE projections); Mindlin sets keep their rotations."""
    R, P = np.meshgrid(grid.r, grid.phi, indexing="ij")
    v = shapes.evaluate(R, P)
    mask = material_mask(grid, holes)
    W1, W2 = shapes.inertia_integrals()
    rot = {} if v.rot_r is None else {k: getattr(v, k) * mask for k in ("rot_r", "rot_phi", "rot_r_dphi")}
    return PolarModeValues(
        grid=grid, w=v.w * mask, dr=v.dr * mask, dphi=v.dphi * mask, drdphi=v.drdphi * mask,
        omegas=np.asarray(shapes.omegas, float), labels=tuple(shapes.labels), W1=W1, W2=W2,
        nodal_diameters=np.asarray(getattr(shapes, "nodal_diameters", None)) if getattr(shapes, "nodal_diameters", None) is not None else None,
        **rot,
    )


def material_mask(grid: PolarGrid, holes=()) -> np.ndarray:
    """1 where the grid point is material, 0 inside a hole; shape (nr, n_phi)."""
    R, P = np.meshgrid(grid.r, grid.phi, indexing="ij")
    X, Y = R * np.cos(P), R * np.sin(P)
    mask = np.ones(R.shape)
    for h in holes:
        mask[(X - h.x) ** 2 + (Y - h.y) ** 2 < h.radius**2] = 0.0
    return mask
