r"""Contact integrals of the moving-mode model as area integrals (design note §8).

For unit-modal-mass modes :math:`\Phi_i(r,\varphi)` in the disc frame, a point of
the fixed contact sector :math:`A_c` at angle :math:`\theta` carries the material
angle :math:`\varphi=\theta-\Omega t`.  With :math:`\Phi^t_i(r,\theta)=\Phi_i(r,\theta-\Omega t)`
the unit-coefficient contact matrices are (both pad faces)

.. math::

    N_{ij}(t) &= 2\int_{A_c}\Phi^t_i\Phi^t_j\,dA                        &&(\times k_c)\\
    F_{ij}(t) &= -h\int_{A_c}\tfrac1r\,\partial_\theta\Phi^t_i\,\Phi^t_j\,dA  &&(\times \mu k_c)\\
    D_{ij}(t) &= \tfrac{h^2}{2}\int_{A_c}\tfrac1r\,\partial_r\Phi^t_i\,\partial_r\Phi^t_j\,dA &&(\times \mu p_o/\Omega)\\
    P_{ij}(t) &= -\tfrac{h^2}{2}\int_{A_c}\tfrac1r\,\partial_r\Phi^t_i\,\partial_r\partial_\theta\Phi^t_j\,dA &&(\times \mu p_o)\\
    V_{ij}(t) &= -\tfrac{h^2}{2}\int_{A_c}\tfrac1{r^2}\,\partial_r\Phi^t_i\,\partial_\theta\Phi^t_j\,dA &&(\times \mu p_o)

with :math:`dA = r\,dr\,d\theta`.  ``N``, ``F`` and ``P`` (+``V``) enter the
stiffness, ``D`` the damping; :math:`V` is the :math:`-\Omega v` part of the
radial sliding velocity (reading ``po_stiffness="nRR+nRC"``).  For the analytic
doublet they reduce to :math:`R_AS_1`, :math:`R_BS_2`, :math:`R_RS_1`,
:math:`nR_RS_2^T` and :math:`nR_CS_2^T` (tested in ``tests/test_reduced.py``).

**Mindlin modes.**  The factors :math:`\partial_r\Phi` (radial face
displacement :math:`\mp\tfrac h2\partial_r\Phi`), :math:`\tfrac1r\partial_\theta\Phi`
(tangential, :math:`\mp\tfrac h2\tfrac1r\partial_\theta\Phi`) and
:math:`\partial_r\partial_\theta\Phi` come from the Kirchhoff in-plane displacement
:math:`-z\nabla w`.  For a Reissner-Mindlin mode set the face displacement is
:math:`\mp\tfrac h2\theta` and they become :math:`\theta_r`, :math:`\theta_\varphi` and
:math:`\partial_\theta\theta_r` (:meth:`~discsqueal.reduced.modes.ModeValues.levers`);
``N`` is unchanged (normal displacement :math:`w`).

The matrices are sampled at ``n_time`` equally spaced instants of one revolution
and stored as Fourier series, exact when ``n_time`` exceeds twice the highest
angular harmonic of the products :math:`\Phi_i\Phi_j`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_choice, check_int
from ..parameters import Contact
from .modes import ModeShapes
from .periodic import fourier_from_samples

TERM_NAMES = ("N", "F", "D", "P", "V")


@dataclass(frozen=True, eq=False)
class ContactQuadrature:
    """Quadrature over the fixed contact sector.

    ``r`` (nr,), ``theta`` (ntheta,) in the fixed frame and ``weights``
    (nr, ntheta) including the Jacobian ``r dr dtheta``; points off the
    material (over a hole) carry zero weight.
    """

    r: np.ndarray
    theta: np.ndarray
    weights: np.ndarray

    @property
    def area(self) -> float:
        return float(self.weights.sum())


def sector_quadrature(contact: Contact, n_r: int = 16, n_theta: int = 48, rule: str = "gauss") -> ContactQuadrature:
    """Tensor quadrature over :math:`r_i\\le r\\le r_o`, :math:`|\\theta-\\theta_0|\\le\\theta_c/2`.

    Parameters
    ----------
    contact
        The contact sector.
    n_r, n_theta
        Points in r and theta.
    rule
        ``"gauss"`` (Gauss-Legendre in both directions, spectrally accurate for
        smooth modes) or ``"midpoint"`` (uniform midpoints in theta, for polar
        grids where rotation by one time step is an index shift).
    """
    n_r = check_int("n_r", n_r, 2)
    n_theta = check_int("n_theta", n_theta, 2)
    check_choice("rule", rule, ("gauss", "midpoint"))
    x, wx = np.polynomial.legendre.leggauss(n_r)
    ri, ro = contact.inner_radius, contact.outer_radius
    r = 0.5 * (ro - ri) * x + 0.5 * (ro + ri)
    wr = 0.5 * (ro - ri) * wx * r
    half = 0.5 * contact.angle
    if rule == "gauss":
        y, wy = np.polynomial.legendre.leggauss(n_theta)
        theta = contact.center + half * y
        wt = half * wy
    else:
        dth = contact.angle / n_theta
        theta = contact.center - half + dth * (np.arange(n_theta) + 0.5)
        wt = np.full(n_theta, dth)
    return ContactQuadrature(r=r, theta=theta, weights=wr[:, None] * wt[None, :])


@dataclass(frozen=True, eq=False)
class ContactTerms:
    """Unit-coefficient contact matrices over one revolution, as Fourier series.

    ``cos[name]``, ``sin[name]`` have shape ``(H, m, m)`` for each of
    :data:`TERM_NAMES`; the fundamental is the rotation speed (period
    ``2 pi / speed``).
    """

    harmonics: np.ndarray
    cos: dict
    sin: dict
    speed: float
    thickness: float
    n_time: int

    @property
    def revolution_period(self) -> float:
        return 2 * math.pi / self.speed


def default_n_time(max_order: int, sectors: int = 1) -> int:
    """Sample count resolving products of modes of angular order up to ``max_order``: odd, 4 max_order + 5 or more.

    ``sectors``: the rotational symmetry of the disc's mesh (:attr:`~discsqueal.meshes.gmsh_mesh.DiscMesh.sectors`).
    The count is then a multiple of it (the least odd one for an odd symmetry), so the samples are
    invariant under the symmetry and the contact matrices carry only its harmonics: with 109 samples on
    the five-bolt disc's 5-fold Mindlin mesh every order of Omega appeared at 1e-7 of the mean (the
    interpolation error of the mode fields, sampled at angles the symmetry does not map onto each
    other), and Hill's method could not resolve the 35-mode model.
    """
    n = 4 * int(max_order) + 5
    s = int(sectors)
    if s <= 1:
        return n
    n = -(-n // s) * s
    if s % 2 and n % 2 == 0:
        n += s
    return n


def _weighted_products(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``einsum("itxy,jtxy,xy->tij", a, b, w)`` as one batched matrix product per sample (BLAS).

    The FE mode fields come with the mode axis innermost (strides ``(8, ...)``), where the plain einsum
    ran 4x (2 modes) to 10x (30 modes) slower than this; the analytic ones mode-first, where both cost the same.
    """
    m, nt = a.shape[:2]
    A = np.moveaxis(a, 0, -1).reshape(nt, -1, m)  # (t, xy, i): free for the FE layout, a copy otherwise
    B = np.moveaxis(b, 0, -1).reshape(nt, -1, b.shape[0])
    return np.swapaxes(A * w.reshape(1, -1, 1), -1, -2) @ B


def contact_terms(
    shapes: ModeShapes,
    quadrature: ContactQuadrature,
    speed: float,
    thickness: float,
    n_time: int,
) -> ContactTerms:
    """Sample the contact matrices over one revolution and Fourier-transform them.

    Parameters
    ----------
    shapes
        Mode-shape set (see :mod:`discsqueal.reduced.modes`).
    quadrature
        Contact quadrature (:func:`sector_quadrature`).
    speed
        Omega in rad/s (sets the period only: the samples are at material
        angles ``theta - 2 pi j / n_time``).
    thickness
        h in m (the lever arm of the in-plane surface displacements).
    n_time
        Number of samples over one revolution (odd, above twice the highest
        harmonic; :func:`default_n_time`).
    """
    n_time = check_int("n_time", n_time, 3)
    if speed <= 0:
        raise ParameterError("speed", speed, "rad/s", "> 0")
    shift = 2 * np.pi * np.arange(n_time) / n_time
    R = np.broadcast_to(quadrature.r[None, :, None], (n_time, quadrature.r.size, quadrature.theta.size))
    PHI = quadrature.theta[None, None, :] - shift[:, None, None]
    PHI = np.broadcast_to(PHI, R.shape)
    v = shapes.evaluate(R, PHI)
    tr, rtp, trp = v.levers()  # theta_r, r theta_phi, d theta_r / d phi (Kirchhoff: derivatives of w)
    w = quadrature.weights
    inv_r = 1.0 / quadrature.r[:, None]
    h = float(thickness)
    samples = {
        "N": 2.0 * _weighted_products(v.w, v.w, w),
        "F": -h * _weighted_products(rtp, v.w, w * inv_r),
        "D": 0.5 * h * h * _weighted_products(tr, tr, w * inv_r),
        "P": -0.5 * h * h * _weighted_products(tr, trp, w * inv_r),
        "V": -0.5 * h * h * _weighted_products(tr, rtp, w * inv_r**2),
    }
    cos, sin = {}, {}
    harm = None
    for name, s in samples.items():
        harm, c, sn = fourier_from_samples(s)
        cos[name], sin[name] = c, sn
    return ContactTerms(harmonics=harm, cos=cos, sin=sin, speed=float(speed), thickness=h, n_time=n_time)
