r"""Non-uniform contact pressure over the pad sector: a weight function in the contact quadrature.

The steady contact pressure of a real pad is not uniform: the friction moment
about the pad's abutment loads its leading or trailing edge, and a worn pad
bears more at one radius.  The linear profile

.. math::

    g(r,\theta) = c\,\big(1 + s_t\,\xi_t + s_r\,\xi_r\big),\qquad
    \xi_t = \frac{\theta-\theta_0}{\theta_c/2},\quad
    \xi_r = \frac{2r - r_i - r_o}{r_o - r_i},

with :math:`\xi_t = -1` at the leading edge (where the material, turning in
:math:`+\theta`, enters the pad) and :math:`+1` at the trailing edge, and the
constant :math:`c` chosen so that the mean of :math:`g` over the contact (the
quadrature's own area, holes excluded) is exactly 1, scales the contact layer
point by point: stiffness :math:`k_c\,g` and pre-stress :math:`p_o\,g`.  A
layer whose local stiffness follows its local pressure is what a linearised
power-law contact gives at a fixed mean approach; the mean pressure (hence the
braking torque) is unchanged.

Every contact term is an area integral with the quadrature weights, so the
profile enters by multiplying them by :math:`g` (:func:`weighted_quadrature`);
:func:`~discsqueal.reduced.model.build_reduced_model` does this when the
contact's profile is not uniform.
"""

from __future__ import annotations

import numpy as np

from ..parameters import Contact
from .contact import ContactQuadrature

__all__ = ["pressure_profile", "weighted_quadrature"]


def pressure_profile(contact: Contact, quadrature: ContactQuadrature) -> np.ndarray:
    """The weight :math:`g` at the quadrature points, shape ``weights.shape``, mean 1 over ``quadrature``."""
    R = np.broadcast_to(quadrature.r[:, None], quadrature.weights.shape)
    T = np.broadcast_to(quadrature.theta[None, :], quadrature.weights.shape)
    half = 0.5 * contact.angle
    dth = np.angle(np.exp(1j * (T - contact.center)))  # in (-pi, pi]: the pad centre line at 0
    xi_t = dth / half
    xi_r = (2.0 * R - contact.inner_radius - contact.outer_radius) / (contact.outer_radius - contact.inner_radius)
    g = 1.0 + contact.pressure_tangential_slope * xi_t + contact.pressure_radial_slope * xi_r
    w = quadrature.weights
    mean = float((w * g).sum() / w.sum())
    return g / mean


def weighted_quadrature(quadrature: ContactQuadrature, contact: Contact) -> ContactQuadrature:
    """``quadrature`` with its weights multiplied by the pressure profile of ``contact`` (itself when uniform)."""
    if contact.uniform_pressure:
        return quadrature
    return ContactQuadrature(r=quadrature.r, theta=quadrature.theta,
                             weights=quadrature.weights * pressure_profile(contact, quadrature))
