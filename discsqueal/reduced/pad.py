r"""The pad as a rigid body on the contact layer, and the friction-velocity slope.

Today's model ends the contact layer (stiffness :math:`k_c` per unit area, both
faces) on rigid ground.  Here each face carries a rigid pad (with its
backplate) of mass :math:`m`, held by a mount to the caliper.  The two pads are
identical and move symmetrically, :math:`w_p^{U} = w_p^{L} = w_p`: the disc's
bending compresses the upper layer and unloads the lower one (or the reverse),
and pushes both pads the same way; the antisymmetric motion of the pads is not
driven by the disc and is left out.  The pad face moves by

.. math::

    w_p(x, y, t) = z(t) + \varphi_t(t)\,x + \varphi_r(t)\,y
    = \sum_a \psi_a(x,y)\,g_a(t),\qquad \psi = (1, x, y),

with :math:`x = r\sin(\theta-\theta_0)` (tangential, positive towards the
trailing edge) and :math:`y = r\cos(\theta-\theta_0) - y_c` (radial) about the
centroid :math:`(y_c, 0)` of the contact sector: translation :math:`z` normal
to the disc, pitch :math:`\varphi_t` (rotation about the radial axis) and roll
:math:`\varphi_r` (rotation about the tangential axis).  The layer compression
is :math:`w - w_p` on the upper face and :math:`w_p - w` on the lower one, so
the normal stress variation on the disc is :math:`-2k_c(w - w_p)` and the
friction (which follows the normal force on each face, :math:`\mu\,\delta p`,
with lever arm :math:`h/2`) gives the virtual work
:math:`\mu k_c h\int\frac1r\partial_\theta\delta w\,(w - w_p)\,dA`.  With the
unit-coefficient integrals (same two-face accounting and signs as
:mod:`discsqueal.reduced.contact`)

.. math::

    N^p_{ia}(t) = 2\int_{A_c}\Phi^t_i\,\psi_a\,dA,\qquad
    F^p_{ia}(t) = -h\int_{A_c}\tfrac1r\,\partial_\theta\Phi^t_i\,\psi_a\,dA,\qquad
    S_{ab} = \int_{A_c}\psi_a\psi_b\,dA,

the disc rows gain :math:`-k_c\,(N^p + \mu F^p)\,g` and each pad obeys
:math:`M\ddot g + C_m\dot g + K_m g + k_c S g - \tfrac{k_c}2 N^{pT} q = 0`
(:math:`M = \mathrm{diag}(m, I_t, I_r)`; mount stiffness and damping
:math:`K_m`, :math:`C_m = 2\zeta\sqrt{K_m M}`).  The two pads together carry the
effective mass :math:`2M`; the coordinates :math:`\tilde g = \sqrt{2M}\,g` give
the unit mass matrix of :class:`~discsqueal.reduced.periodic.PeriodicSystem`
and a symmetric conservative coupling:

.. math::

    \ddot{\tilde g} + \frac{C_m}{M}\dot{\tilde g}
    + (2M)^{-1/2}\,2(K_m + k_cS)\,(2M)^{-1/2}\,\tilde g
    - k_c\,(2M)^{-1/2} N^{pT} q = 0 .

The pad is held in-plane by the caliper and its reference point lies in the
contact plane, so the friction forces on the pad do no work on these three
DOFs (no friction moment about an offset abutment).  Stiff mounts
(:math:`K_m\to\infty`) give back the grounded pad, with a difference of order
:math:`k_cA/K_m`; pad modes sit at :math:`\sqrt{K_m/m}` when the contact is soft
(tested in ``tests/test_pad.py``).

Friction-velocity slope.  With :math:`\mu(v) = \mu + \mu'\,\delta v_s`, the
sliding-speed variation on the upper face is the tangential surface velocity
:math:`\delta v_s = \dot v = -\frac h2\frac1r\partial_\theta\dot w` (the lower
face has the opposite sign, and so has its friction lever), and the friction
:math:`-\mu'\,p_o\,\delta v_s` on each face adds the damping

.. math::

    C \mathrel{+}= \mu' p_o\,D^v(t),\qquad
    D^v_{ij}(t) = \frac{h^2}{2}\int_{A_c}\frac1{r^2}\,\partial_\theta\Phi^t_i\,\partial_\theta\Phi^t_j\,dA ,

positive semi-definite: a positive slope damps, a negative one feeds energy in.
The displacement-proportional parts of :math:`\delta v_s` (the convected
:math:`-\Omega\partial_\theta v` and :math:`\Omega u_r`) are of relative size
:math:`\Omega n/\omega\sim10^{-3}` and are left out.  Unlike the radial friction
damping :math:`(\mu p_o/\Omega) D`, this term does not scale with
:math:`1/\Omega`.

All three integrals are sampled over one revolution and stored as Fourier
series in the harmonics of :class:`~discsqueal.reduced.contact.ContactTerms`;
the pressure profile (:mod:`discsqueal.reduced.pressure`) enters through the
quadrature weights.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_int
from ..parameters import Contact, Pad
from .contact import ContactQuadrature
from .modes import ModeShapes
from .periodic import fourier_from_samples

__all__ = ["PAD_LABELS", "MechanismTerms", "PadGeometry", "PadMatrices", "extend_with_pad", "mechanism_terms",
           "pad_geometry", "pad_matrices"]

#: Labels of the three pad coordinates in a :class:`~discsqueal.reduced.periodic.PeriodicSystem`.
PAD_LABELS = ("pad z", "pad pitch", "pad roll")


@dataclass(frozen=True)
class PadGeometry:
    """The contact sector as the pad's face (uniform, one face).

    ``centroid_radius`` :math:`y_c` in m, ``area`` A in m^2, ``x2`` and ``y2``
    the mean squares :math:`\\int x^2dA/A`, :math:`\\int y^2dA/A` in m^2 about the centroid.
    """

    centroid_radius: float
    area: float
    x2: float
    y2: float


def pad_geometry(contact: Contact) -> PadGeometry:
    """Closed-form centroid and second moments of the annular sector."""
    ri, ro, a = contact.inner_radius, contact.outer_radius, 0.5 * contact.angle
    area = a * (ro**2 - ri**2)
    yc = (ro**3 - ri**3) / 3.0 * 2.0 * math.sin(a) / area
    r4 = (ro**4 - ri**4) / 4.0
    x2 = r4 * (a - 0.5 * math.sin(2 * a)) / area
    y2 = r4 * (a + 0.5 * math.sin(2 * a)) / area - yc**2
    return PadGeometry(centroid_radius=yc, area=area, x2=x2, y2=y2)


@dataclass(frozen=True)
class PadMatrices:
    """Diagonal mass, mount stiffness and mount damping of one pad, DOFs (z, pitch, roll), SI."""

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray

    @property
    def frequencies(self) -> np.ndarray:
        """Uncoupled pad frequencies :math:`\\sqrt{k/m}` in rad/s (on the mount alone)."""
        return np.sqrt(self.stiffness / self.mass)


def pad_matrices(pad: Pad, contact: Contact) -> PadMatrices:
    """The pad's (z, pitch, roll) matrices, defaults of the inertias and rotational stiffnesses filled in."""
    g = pad_geometry(contact)
    m = np.array([pad.mass,
                  pad.mass * g.x2 if pad.pitch_inertia is None else pad.pitch_inertia,
                  pad.mass * g.y2 if pad.roll_inertia is None else pad.roll_inertia])
    k = np.array([pad.stiffness,
                  pad.stiffness * g.x2 if pad.pitch_stiffness is None else pad.pitch_stiffness,
                  pad.stiffness * g.y2 if pad.roll_stiffness is None else pad.roll_stiffness])
    return PadMatrices(mass=m, stiffness=k, damping=2.0 * pad.damping_ratio * np.sqrt(k * m))


@dataclass(frozen=True, eq=False)
class MechanismTerms:
    """Unit-coefficient pad and slope terms over one revolution (Fourier series).

    ``cos[name]``/``sin[name]``: ``"Dv"`` of shape ``(H, m, m)``, ``"Np"`` and
    ``"Fp"`` of shape ``(H, m, 3)``; ``S`` (3, 3) is constant (the pad does not
    move with the disc); ``geometry`` the pad face.
    """

    harmonics: np.ndarray
    cos: dict
    sin: dict
    S: np.ndarray
    geometry: PadGeometry
    n_time: int


def pad_basis(contact: Contact, quadrature: ContactQuadrature) -> np.ndarray:
    """:math:`\\psi_a = (1, x, y)` at the quadrature points, shape ``(3,) + weights.shape``."""
    g = pad_geometry(contact)
    R = np.broadcast_to(quadrature.r[:, None], quadrature.weights.shape)
    T = np.broadcast_to(quadrature.theta[None, :], quadrature.weights.shape) - contact.center
    return np.stack([np.ones_like(R), R * np.sin(T), R * np.cos(T) - g.centroid_radius])


def mechanism_terms(shapes: ModeShapes, quadrature: ContactQuadrature, contact: Contact, thickness: float,
                    n_time: int) -> MechanismTerms:
    """Sample :math:`D^v`, :math:`N^p`, :math:`F^p` over one revolution and Fourier-transform them.

    ``quadrature`` is the (possibly pressure-weighted) contact quadrature the
    model's other contact terms use; ``n_time`` their sample count.
    """
    n_time = check_int("n_time", n_time, 3)
    shift = 2 * np.pi * np.arange(n_time) / n_time
    R = np.broadcast_to(quadrature.r[None, :, None], (n_time, quadrature.r.size, quadrature.theta.size))
    PHI = np.broadcast_to(quadrature.theta[None, None, :] - shift[:, None, None], R.shape)
    v = shapes.evaluate(R, PHI)
    w = quadrature.weights
    inv_r = 1.0 / quadrature.r[:, None]
    h = float(thickness)
    psi = pad_basis(contact, quadrature)
    samples = {
        "Dv": 0.5 * h * h * np.einsum("itxy,jtxy,xy->tij", v.dphi, v.dphi, w * inv_r**2),
        "Np": 2.0 * np.einsum("itxy,axy,xy->tia", v.w, psi, w),
        "Fp": -h * np.einsum("itxy,axy,xy->tia", v.dphi, psi, w * inv_r),
    }
    cos, sin = {}, {}
    harm = None
    for name, s in samples.items():
        harm, cos[name], sin[name] = fourier_from_samples(s)
    S = np.einsum("axy,bxy,xy->ab", psi, psi, w)
    return MechanismTerms(harmonics=harm, cos=cos, sin=sin, S=S, geometry=pad_geometry(contact), n_time=n_time)


def extend_with_pad(
    K_cos: np.ndarray, K_sin: np.ndarray, C_cos: np.ndarray, C_sin: np.ndarray,
    terms: MechanismTerms, pad: PadMatrices, stiffness: np.ndarray, friction: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The disc's ``batch + (H, m, m)`` coefficients extended by the three scaled pad coordinates.

    ``stiffness`` (k_c) and ``friction`` (mu) have shape ``batch + (1, 1, 1)``
    (broadcastable); returns arrays of shape ``batch + (H, m + 3, m + 3)``.
    """
    batch, (H, m, _) = K_cos.shape[:-3], K_cos.shape[-3:]
    if terms.harmonics.size != H:
        raise ParameterError("terms.harmonics", terms.harmonics.size, "", f"{H} harmonics (the model's contact terms)")
    s = np.sqrt(2.0 * pad.mass)  # effective mass of the two pads
    out = [np.zeros(batch + (H, m + 3, m + 3)) for _ in range(4)]
    for o, a in zip(out, (K_cos, K_sin, C_cos, C_sin)):
        o[..., :m, :m] = a
    for o, part in ((out[0], terms.cos), (out[1], terms.sin)):
        o[..., :m, m:] = -(stiffness * part["Np"] + friction * stiffness * part["Fp"]) / s
        o[..., m:, :m] = -stiffness * np.swapaxes(part["Np"], -1, -2) / s[:, None]
    h0 = int(np.flatnonzero(terms.harmonics == 0)[0])
    kc0 = stiffness[..., 0, :, :] if np.ndim(stiffness) >= 3 else stiffness
    out[0][..., h0, m:, m:] = (2.0 * np.diag(pad.stiffness) + 2.0 * kc0 * terms.S) / np.outer(s, s)
    out[2][..., h0, m:, m:] = np.diag(pad.damping / pad.mass)
    return tuple(out)  # type: ignore[return-value]
