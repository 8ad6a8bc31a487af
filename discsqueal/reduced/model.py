r"""Assemble the moving-mode reduced model into a :class:`PeriodicSystem`.

.. math::

    \ddot q + \Big[\frac{\mu p_o}{\Omega}\,c_D\,D(t) + G\Big]\dot q
    + \Big[\mathrm{diag}(\omega_i^2) + K^{\Omega} + k_c N(t) + \mu k_c F(t)
    + \mu p_o\,P_o(t)\Big] q = 0,

with the contact matrices of :mod:`discsqueal.reduced.contact`,
:math:`G=-2\Omega W^{(1)}`, :math:`K^\Omega=\Omega^2W^{(2)}` in the fixed-frame
reading (zero in the material reading), :math:`c_D` = 1 (two faces) or 1/2
(one face), and :math:`P_o = P` (``"nRR"``), :math:`P+V` (``"nRR+nRC"``), :math:`V` (``"nRC"``) or the
doublet-only literal readings.  See :mod:`discsqueal.reduced.readings`.

Optionally (:mod:`discsqueal.reduced.pad`), the pad is a rigid body on its
mount: three scaled pad coordinates follow the m disc coordinates, coupled
through the contact layer and its friction; a friction-velocity slope
:math:`\mu'` adds :math:`\mu' p_o D^v(t)` to the damping; a non-uniform
pressure profile (:mod:`discsqueal.reduced.pressure`) weights every contact
integral.  With the defaults (no pad, zero slope, uniform pressure) none of
these terms is built and the model is the grounded massless pad.

The parameter-free part (:class:`ReducedModel`) is built once per mode set and
contact geometry; :func:`periodic_system` then assembles any batch of
(k_c, p_o, mu, frequencies) cheaply, which is how stability maps are vectorised.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import ParameterError
from ..parameters import Contact, ModalDamping, Pad
from ..quantities import QUANTITIES
from .contact import ContactQuadrature, ContactTerms, contact_terms, default_n_time, sector_quadrature
from .modes import ModeShapes
from .pad import PAD_LABELS, MechanismTerms, extend_with_pad, mechanism_terms, pad_matrices
from .periodic import PeriodicSystem
from .pressure import weighted_quadrature
from .readings import DEFAULT, ModelReadings


@dataclass(frozen=True, eq=False)
class ReducedModel:
    """Parameter-free ingredients of a moving-mode model.

    Attributes
    ----------
    shapes
        The mode-shape set.
    contact
        Contact geometry and default contact parameters.
    speed
        Omega in rad/s.
    terms
        Fourier series of the unit contact matrices over one revolution.
    W1, W2
        Disc inertia integrals (fixed-frame gyroscopic and softening terms).
    doublet_n
        Nodal diameters when the model is a single doublet (literal readings).
    doublet_RR
        :math:`R_R` of that doublet (literal reading ``po_stiffness="unit"``).
    pad
        The pad as a rigid body (:class:`~discsqueal.parameters.Pad`), or None
        for the grounded massless pad.
    mechanisms
        Pad-coupling and friction-velocity terms
        (:func:`~discsqueal.reduced.pad.mechanism_terms`), built when a pad or a
        friction-velocity slope is given (or asked for).
    """

    shapes: ModeShapes
    contact: Contact
    speed: float
    terms: ContactTerms
    W1: np.ndarray
    W2: np.ndarray
    doublet_n: int | None = None
    doublet_RR: float | None = None
    pad: Pad | None = None
    mechanisms: MechanismTerms | None = None

    @property
    def n_modes(self) -> int:
        """Number of disc modes m (the pad's three coordinates, if any, come after them)."""
        return int(np.asarray(self.shapes.omegas).size)

    @property
    def labels(self) -> tuple[str, ...]:
        """Labels of every coordinate of :func:`periodic_system`: the modes', then the pad's."""
        return tuple(self.shapes.labels) + (PAD_LABELS if self.pad is not None else ())

    def with_speed(self, speed: float) -> "ReducedModel":
        r"""The same model at rotation speed ``speed`` (rad/s).

        The contact terms are Fourier series over one revolution in the
        material angle, so they do not depend on the speed: only the period,
        the friction damping :math:`\propto 1/\Omega` and the fixed-frame
        inertia terms change.
        """
        speed = QUANTITIES["speed"].check_si(speed, "speed")
        return replace(self, speed=speed, terms=replace(self.terms, speed=speed))

    def with_pad(self, pad: Pad | None) -> "ReducedModel":
        """The same model with another pad (None: grounded); builds nothing new when the terms exist."""
        if pad is not None and self.mechanisms is None:
            raise ParameterError("pad", pad, "", "a model built with mechanisms=True (build_reduced_model)")
        return replace(self, pad=pad)

    @property
    def omegas(self) -> np.ndarray:
        return np.asarray(self.shapes.omegas, float)


def build_reduced_model(
    shapes: ModeShapes,
    contact: Contact,
    speed: float,
    thickness: float,
    *,
    n_r: int = 16,
    n_theta: int = 48,
    n_time: int | None = None,
    max_order: int | None = None,
    doublet_n: int | None = None,
    doublet_RR: float | None = None,
    quadrature: ContactQuadrature | None = None,
    pad: Pad | None = None,
    mechanisms: bool | None = None,
) -> ReducedModel:
    """Quadrature of the contact terms and inertia integrals for ``shapes``.

    ``n_time`` defaults to :func:`default_n_time` of ``max_order`` (the highest
    angular order in the set, taken from ``shapes.nodal_diameters`` when present).
    ``quadrature`` defaults to the Gauss rule of :func:`sector_quadrature`
    (``n_r`` by ``n_theta`` points); tabulated (FE) mode sets pass the grid rule
    of :func:`discsqueal.reduced.polar.grid_sector_quadrature`.  A non-uniform
    pressure profile of ``contact`` weights it (:func:`~discsqueal.reduced.pressure.weighted_quadrature`).
    ``pad`` makes the pad a rigid body; ``mechanisms`` builds the pad and
    friction-velocity terms (default: when ``pad`` is given or
    ``contact.friction_velocity_slope`` is not zero).
    """
    if n_time is None:
        if max_order is None:
            nd = getattr(shapes, "nodal_diameters", None)
            if nd is None:
                raise ParameterError("max_order", None, "", "an integer >= 0", "needed when shapes carry no nodal_diameters")
            max_order = int(np.max(nd))
        n_time = default_n_time(max_order)
    quad = sector_quadrature(contact, n_r=n_r, n_theta=n_theta) if quadrature is None else quadrature
    quad = weighted_quadrature(quad, contact)
    terms = contact_terms(shapes, quad, speed, thickness, n_time)
    if mechanisms is None:
        mechanisms = pad is not None or contact.friction_velocity_slope != 0.0
    if pad is not None and not mechanisms:
        raise ParameterError("mechanisms", mechanisms, "", "True", "a rigid pad needs the pad coupling terms")
    mech = mechanism_terms(shapes, quad, contact, thickness, n_time) if mechanisms else None
    W1, W2 = shapes.inertia_integrals()
    return ReducedModel(
        shapes=shapes,
        contact=contact,
        speed=float(speed),
        terms=terms,
        W1=np.asarray(W1),
        W2=np.asarray(W2),
        doublet_n=doublet_n,
        doublet_RR=doublet_RR,
        pad=pad,
        mechanisms=mech,
    )


def _po_term(model: ReducedModel, readings: ModelReadings, part: str) -> np.ndarray:
    t = model.terms
    arr = getattr(t, part)
    kind = readings.po_stiffness
    if kind == "none":
        return np.zeros_like(arr["P"])
    if kind == "nRR":
        return arr["P"]
    if kind == "nRR+nRC":
        return arr["P"] + arr["V"]
    if kind == "nRC":
        return arr["V"]
    if model.doublet_n is None:
        raise ParameterError("readings.po_stiffness", kind, "", "'nRR', 'nRR+nRC', 'nRC' or 'none' for a multi-mode model",
                             "literal readings are defined for a single doublet only")
    n = model.doublet_n
    if kind == "RR":
        return arr["P"] / n
    # "unit": mu p_o S2^T with the bare SI factor 1, i.e. P / (n R_R)
    return arr["P"] / (n * float(model.doublet_RR))


def periodic_system(
    model: ReducedModel,
    *,
    stiffness: float | np.ndarray | None = None,
    pre_stress: float | np.ndarray | None = None,
    friction: float | np.ndarray | None = None,
    omegas: np.ndarray | None = None,
    readings: ModelReadings = DEFAULT,
    damping: ModalDamping | None = None,
    friction_velocity_slope: float | np.ndarray | None = None,
) -> PeriodicSystem:
    r"""Batched :class:`PeriodicSystem` for parameter arrays (broadcast together).

    Parameters
    ----------
    model
        From :func:`build_reduced_model`.
    stiffness, pre_stress, friction
        k_c (N/m^3), p_o (Pa), mu; arrays broadcast to the batch shape.
        Default: the values in ``model.contact``.
    omegas
        Natural frequencies (rad/s), shape ``batch + (m,)``; default the mode
        set's (this is how a split is imposed on analytic modes).
    readings
        :class:`ModelReadings`.
    damping
        :class:`~discsqueal.parameters.ModalDamping` of the disc modes (added to
        the diagonal of C at their natural frequencies ``omegas``); None: none.
    friction_velocity_slope
        :math:`\mu'` in s/m (broadcast into the batch); default
        ``model.contact.friction_velocity_slope``.  Needs ``model.mechanisms``.

    With ``model.pad`` the system has ``m + 3`` coordinates, the pad's
    (:data:`~discsqueal.reduced.pad.PAD_LABELS`, scaled to unit mass) last.
    """
    c = model.contact
    kc = np.asarray(c.stiffness if stiffness is None else stiffness, float)
    po = np.asarray(c.pre_stress if pre_stress is None else pre_stress, float)
    mu = np.asarray(c.friction if friction is None else friction, float)
    for name, val, unit in (("stiffness", kc, "N/m^3"), ("pre_stress", po, "Pa"), ("friction", mu, "")):
        if np.any(~np.isfinite(val)) or np.any(val < 0):
            bad = val[~(np.isfinite(val) & (val >= 0))].ravel()[0] if val.ndim else float(val)
            raise ParameterError(f"contact.{name}", float(bad), unit, ">= 0")
    slope = np.asarray(c.friction_velocity_slope if friction_velocity_slope is None else friction_velocity_slope, float)
    QUANTITIES["friction_velocity_slope"].check_all_si(slope, "friction_velocity_slope")
    if np.any(slope != 0.0) and model.mechanisms is None:
        raise ParameterError("friction_velocity_slope", float(slope.ravel()[np.flatnonzero(slope.ravel())[0]]), "s/m", "0",
                             "the model was built without the friction-velocity terms: build_reduced_model(..., mechanisms=True)")
    m = model.n_modes
    om = model.omegas if omegas is None else np.asarray(omegas, float)
    if om.shape[-1:] != (m,):
        raise ParameterError("omegas", om.shape, "", f"shape batch + ({m},)")
    if np.any(~(om > 0)):
        raise ParameterError("omegas", float(om[~(om > 0)].ravel()[0]), "rad/s", "> 0")
    batch = np.broadcast_shapes(kc.shape, po.shape, mu.shape, slope.shape, om.shape[:-1])
    t = model.terms
    H = t.harmonics.size

    def b(x: np.ndarray) -> np.ndarray:  # parameter -> batch + (1, 1, 1)
        return np.broadcast_to(x, batch)[(...,) + (None,) * 3]

    F_c, F_s = t.cos["F"], t.sin["F"]
    if readings.s2_orientation == "transposed":
        F_c, F_s = np.swapaxes(F_c, -1, -2), np.swapaxes(F_s, -1, -2)
    Pc, Ps = _po_term(model, readings, "cos"), _po_term(model, readings, "sin")
    K_cos = b(kc) * t.cos["N"] + b(mu * kc) * F_c + b(mu * po) * Pc
    K_sin = b(kc) * t.sin["N"] + b(mu * kc) * F_s + b(mu * po) * Ps
    damp = readings.damping_factor / model.speed
    C_cos = b(mu * po * damp) * t.cos["D"]
    C_sin = b(mu * po * damp) * t.sin["D"]
    K_cos = np.array(np.broadcast_to(K_cos, batch + (H, m, m)))
    K_sin = np.array(np.broadcast_to(K_sin, batch + (H, m, m)))
    C_cos = np.array(np.broadcast_to(C_cos, batch + (H, m, m)))
    C_sin = np.array(np.broadcast_to(C_sin, batch + (H, m, m)))
    h0 = int(np.flatnonzero(t.harmonics == 0)[0])
    omb = np.broadcast_to(om, batch + (m,))
    idx = np.arange(m)
    K_cos[..., h0, idx, idx] += omb**2
    if damping is not None and not damping.is_zero:
        C_cos[..., h0, idx, idx] += damping.modal(omb)
    if readings.kinematics == "fixed_frame":
        K_cos[..., h0, :, :] += model.speed**2 * model.W2
        C_cos[..., h0, :, :] += -2.0 * model.speed * model.W1
    mech = model.mechanisms
    if np.any(slope != 0.0):
        C_cos = C_cos + b(slope * po) * mech.cos["Dv"]
        C_sin = C_sin + b(slope * po) * mech.sin["Dv"]
    if model.pad is not None:
        K_cos, K_sin, C_cos, C_sin = extend_with_pad(K_cos, K_sin, C_cos, C_sin, mech, pad_matrices(model.pad, c),
                                                     b(kc), b(mu))
    return PeriodicSystem(
        period=t.revolution_period,
        harmonics=t.harmonics,
        K_cos=K_cos,
        K_sin=K_sin,
        C_cos=C_cos,
        C_sin=C_sin,
        frequency_scale=float(np.mean(model.omegas)),
        reference_frequency=np.mean(omb, axis=-1),
        revolution_period=t.revolution_period,
        labels=model.labels,
        form=readings.state_form,
    )
