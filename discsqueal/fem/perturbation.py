r"""First-order (degenerate) perturbation estimate of doublet splits.

The (n, m) doublet of the nominal disc has the unit-mass analytic modes
:math:`\Phi_c = R(r)\cos n\theta`, :math:`\Phi_s = R(r)\sin n\theta` at
:math:`\omega^2`.  An imperfection adds the 2x2 matrices

.. math::

    \delta K_{ij} = \int \delta D\; B(\Phi_i, \Phi_j)\,dA, \qquad
    \delta M_{ij} = \int \delta(\rho h)\; \Phi_i \Phi_j\,dA
                    + \sum_k m_k \Phi_i(x_k)\Phi_j(x_k),

    B(u, v) = (1-\nu)\,\kappa(u):\kappa(v) + \nu\,\operatorname{tr}\kappa(u)\,\operatorname{tr}\kappa(v),
    \quad \kappa = \nabla^2 w

(curvatures in polar form :math:`\kappa_{rr} = w_{,rr}`,
:math:`\kappa_{\theta\theta} = w_{,r}/r + w_{,\theta\theta}/r^2`,
:math:`\kappa_{r\theta} = w_{,r\theta}/r - w_{,\theta}/r^2`).  The reduced
problem :math:`(\omega^2 I + \delta K)x = \lambda (I + \delta M)x` gives to
first order

.. math::

    \lambda_{1,2} = \omega^2 + \operatorname{eig}(\delta K - \omega^2 \delta M),
    \qquad \varepsilon = \frac{f_2 - f_1}{f_1}\cdot 100\ \%.

Contributions:

hole (radius R, free edge)
    :math:`\delta D = -D_0`, :math:`\delta(\rho h) = -\rho h_0` over the hole
    disc (polar Gauss quadrature on the hole).  This ignores the stress
    concentration of the free edge: the true :math:`\delta K` is
    :math:`O(R^2)` too, with a different constant (the hole's polarisation
    tensor), so the estimate is the right order but not exact even as
    :math:`R \to 0` (see docs/fe.md for the measured factor).
point mass
    :math:`\delta M_{ij} = m \Phi_i(x_0)\Phi_j(x_0)`, exact to first order.
thickness harmonic :math:`h = h_0(1 + A\cos k(\theta - \phi))`
    :math:`\delta(\rho h) = \rho h_0 A \cos k(\theta-\phi)`,
    :math:`\delta D = 3 A D_0 \cos k(\theta-\phi)`; it couples the pair only
    for :math:`k = 2n`.

The orientation :math:`\psi` (deg, in [0, 180/n)) is that of the lower
eigenvector :math:`x`: the lower mode is :math:`\sim\cos n(\theta-\psi)`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError, check_int
from .analytic import AnalyticMode, analytic_mode
from .identify import orientation_deg


#: Hole models of :func:`hole_matrices`.
HOLE_MODELS: tuple[str, ...] = ("removed", "polarized")


@dataclass(frozen=True)
class SplitEstimate:
    """First-order split of one doublet.

    Attributes
    ----------
    n, m
        Nodal diameters and circles.
    split_percent
        :math:`(f_{high} - f_{low}) / f_{low} \\cdot 100`.
    orientation_deg
        :math:`\\psi` in [0, 180/n) of the lower mode ``cos(n (theta - psi))``;
        NaN when the estimate is degenerate (split exactly zero to round-off).
    f_low_hz, f_high_hz
        Perturbed frequencies in Hz.
    """

    n: int
    m: int
    split_percent: float
    orientation_deg: float
    f_low_hz: float
    f_high_hz: float


@dataclass(frozen=True, eq=False)
class PairMatrices:
    """The 2x2 perturbation matrices of a doublet (cos, sin order).

    Attributes
    ----------
    dK
        Stiffness change in N m per (kg m^2) = rad^2/s^2 (unit-mass modes).
    dM
        Mass change, dimensionless (unit-mass modes).
    """

    dK: np.ndarray
    dM: np.ndarray

    def __add__(self, other: "PairMatrices") -> "PairMatrices":
        return PairMatrices(self.dK + other.dK, self.dM + other.dM)


def _zero() -> PairMatrices:
    return PairMatrices(np.zeros((2, 2)), np.zeros((2, 2)))


def _fields(mode: AnalyticMode, r: np.ndarray, th: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values (2, ...) and curvatures (2, 3, ...) [k_rr, k_tt, k_rt] of cos and sin parts."""
    vals, curv = [], []
    R = mode.radial_derivatives(r, 2)  # one Bessel evaluation for R, R', R'' (cos and sin share them)
    n = float(mode.n)
    th = np.asarray(th, dtype=float)

    def part(dr: int, dphi: int, kind: str) -> np.ndarray:  # as AnalyticMode.shape
        arg = mode.n * th + (dphi + (3 if kind == "sin" else 0)) * math.pi / 2
        return R[dr] * (n**dphi) * np.cos(arg)

    for kind in ("cos", "sin"):
        w = part(0, 0, kind)
        wr = part(1, 0, kind)
        wrr = part(2, 0, kind)
        wt = part(0, 1, kind)
        wtt = part(0, 2, kind)
        wrt = part(1, 1, kind)
        vals.append(w)
        curv.append(np.stack([wrr, wr / r + wtt / r**2, wrt / r - wt / r**2]))
    return np.stack(vals), np.stack(curv)


def _bending(curv: np.ndarray, nu: float, polarized: bool = False) -> np.ndarray:
    """B(Phi_i, Phi_j) at the points, shape (2, 2, ...); or the free-hole polarised form.

    ``B = (1 - nu) dev:dev + (1 + nu) tr tr / 2``; polarised, the two parts are
    scaled by ``c_d = 4 / (3 + nu)`` and ``c_m = 2 / (1 - nu)`` (see :func:`hole_matrices`).
    """
    rr, tt, rt = curv[:, 0], curv[:, 1], curv[:, 2]
    tr = rr + tt
    full = (rr[:, None] * rr[None] + tt[:, None] * tt[None] + 2.0 * rt[:, None] * rt[None])
    trtr = tr[:, None] * tr[None]
    dev = full - 0.5 * trtr
    cd, cm = (4.0 / (3.0 + nu), 2.0 / (1.0 - nu)) if polarized else (1.0, 1.0)
    return cd * (1.0 - nu) * dev + cm * 0.5 * (1.0 + nu) * trtr


def _area_integrals(mode: AnalyticMode, x: np.ndarray, y: np.ndarray, wD: np.ndarray, wM: np.ndarray,
                    polarized: bool = False) -> PairMatrices:
    """sum_q wD_q B(Phi_i, Phi_j)(x_q) and sum_q wM_q Phi_i Phi_j (x_q)."""
    r = np.hypot(x, y)
    th = np.arctan2(y, x)
    vals, curv = _fields(mode, r, th)
    B = _bending(curv, mode.disc.material.poisson_ratio, polarized)
    dK = np.einsum("ijq,q->ij", B.reshape(2, 2, -1), wD.ravel())
    dM = np.einsum("iq,jq,q->ij", vals.reshape(2, -1), vals.reshape(2, -1), wM.ravel())
    return PairMatrices(dK, dM)


def hole_matrices(mode: AnalyticMode, hole: Any, *, model: str = "removed", n_radial: int = 12,
                  n_angular: int = 48) -> PairMatrices:
    r"""Stiffness and mass change of a circular free-edged hole (polar Gauss quadrature on the hole).

    Parameters
    ----------
    mode
        The analytic (n, m) mode (cos and sin parts are used).
    hole
        :class:`~discsqueal.meshes.geometry.Hole` (``x``, ``y``, ``radius`` in m).
    model
        ``"removed"``: remove the bending energy and mass over the hole (the
        plain first-order estimate).  ``"polarized"``: also the relaxation of
        the field around the free edge, to leading order in R: with
        :math:`\kappa = \kappa_m I + \kappa_{dev}`, the removed energy density
        :math:`D[(1-
u)\kappa_{dev}:\kappa_{dev} + 2(1+
u)\kappa_m^2]` becomes
        :math:`D[c_d(1-
u)\kappa_{dev}:\kappa_{dev} + c_m 2(1+
u)\kappa_m^2]`,
        :math:`c_m = 2/(1-
u)`, :math:`c_d = 4/(3+
u)`, from the exact
        solution for a free circular hole in a uniformly bent infinite plate
        (decaying corrections :math:`C\ln r` and
        :math:`(A + B r^{-2})\cos 2	heta`; their energy is
        :math:`(1+
u)/(1-
u)` and :math:`(1-
u)/(3+
u)` times the removed
        mean and deviatoric energy).
    n_radial, n_angular
        Gauss-Legendre points in the hole radius and equally spaced angles.
    """
    if model not in HOLE_MODELS:
        raise ParameterError("model", model, "", " or ".join(repr(m) for m in HOLE_MODELS))
    disc = mode.disc
    s, ws = np.polynomial.legendre.leggauss(n_radial)
    rho = 0.5 * hole.radius * (s + 1.0)
    wrho = 0.5 * hole.radius * ws * rho
    alpha = 2.0 * math.pi * np.arange(n_angular) / n_angular
    P, A = np.meshgrid(rho, alpha, indexing="ij")
    w = np.broadcast_to(wrho[:, None] * (2.0 * math.pi / n_angular), P.shape)
    x = hole.x + P * np.cos(A)
    y = hole.y + P * np.sin(A)
    return _area_integrals(mode, x, y, -disc.flexural_rigidity * w, -disc.mass_per_area * w,
                           polarized=(model == "polarized"))


def point_mass_matrices(mode: AnalyticMode, mass: Any) -> PairMatrices:
    """dM_ij = m Phi_i(x_0) Phi_j(x_0) of a :class:`~discsqueal.meshes.geometry.PointMass`."""
    r, th = math.hypot(mass.x, mass.y), math.atan2(mass.y, mass.x)
    phi = np.array([float(mode.shape(r, th, "cos")), float(mode.shape(r, th, "sin"))])
    return PairMatrices(np.zeros((2, 2)), float(mass.mass) * np.outer(phi, phi))


def thickness_matrices(mode: AnalyticMode, harmonic: Any, *, n_radial: int = 48) -> PairMatrices:
    """First-order matrices of ``h = h0 (1 + A cos(k (theta - phase)))`` over the annulus."""
    disc = mode.disc
    a, b = disc.inner_radius, disc.outer_radius
    k, amp, ph = int(harmonic.order), float(harmonic.amplitude), float(harmonic.phase)
    s, ws = np.polynomial.legendre.leggauss(n_radial)
    r = 0.5 * (b - a) * s + 0.5 * (b + a)
    wr = 0.5 * (b - a) * ws * r
    n_ang = 4 * (mode.n + k) + 16
    th = 2.0 * math.pi * np.arange(n_ang) / n_ang
    Rg, T = np.meshgrid(r, th, indexing="ij")
    w = wr[:, None] * (2.0 * math.pi / n_ang) * np.cos(k * (T - ph))
    x, y = Rg * np.cos(T), Rg * np.sin(T)
    return _area_integrals(mode, x, y, 3.0 * amp * disc.flexural_rigidity * w, amp * disc.mass_per_area * w)


def pair_matrices(geometry: Any, mode: AnalyticMode, hole_model: str = "removed") -> PairMatrices:
    """Sum of the contributions of all holes, point masses and thickness harmonics of ``geometry``."""
    total = _zero()
    for h in geometry.all_holes():
        total = total + hole_matrices(mode, h, model=hole_model)
    for pm in geometry.point_masses:
        total = total + point_mass_matrices(mode, pm)
    for th in geometry.thickness_harmonics:
        total = total + thickness_matrices(mode, th)
    return total


def split_from_matrices(mode: AnalyticMode, pm: PairMatrices) -> SplitEstimate:
    """First-order frequencies, split and orientation from the 2x2 matrices."""
    w2 = mode.omega**2
    A = pm.dK - w2 * pm.dM
    A = 0.5 * (A + A.T)
    lam, X = np.linalg.eigh(A)
    f = np.sqrt(w2 + lam) / (2.0 * math.pi)
    split = (f[1] - f[0]) / f[0] * 100.0
    degenerate = abs(lam[1] - lam[0]) <= 1e-12 * (w2 + abs(lam).max())
    psi = math.nan if degenerate else orientation_deg(mode.n, X[:, 0])
    return SplitEstimate(n=mode.n, m=mode.m, split_percent=float(split), orientation_deg=psi,
                         f_low_hz=float(f[0]), f_high_hz=float(f[1]))


def estimate_split(geometry: Any, n: int, m: int = 0, *, hole_model: str = "polarized") -> SplitEstimate:
    """First-order split of the (n, m) doublet of a :class:`~discsqueal.meshes.geometry.DiscGeometry`.

    Parameters
    ----------
    geometry
        Disc geometry; its imperfections (``all_holes()``, ``point_masses``,
        ``thickness_harmonics``) perturb the nominal ``geometry.disc``.
    n
        Nodal diameters, >= 1.
    m
        Nodal circles, >= 0.
    hole_model
        ``"polarized"`` (default: with the free-edge relaxation, which converges
        to the FE split as the hole shrinks) or ``"removed"`` (energy and mass
        over the hole removed only; right only in order of magnitude for
        holes); see :func:`hole_matrices`.

    Returns
    -------
    SplitEstimate
    """
    n = check_int("n", n, 1)
    m = check_int("m", m, 0)
    if not hasattr(geometry, "disc"):
        raise ParameterError("geometry", geometry, "", "a DiscGeometry instance")
    mode = analytic_mode(geometry.disc, n, m)
    return split_from_matrices(mode, pair_matrices(geometry, mode, hole_model))


# --------------------------------------------------------------- FE comparison
