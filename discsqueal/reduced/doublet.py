r"""The paper's 2x2 moving-mode doublet model (Seo & Kang 2025, Eq. 27).

For the (m, n) doublet :math:`\Phi_1=R_n\cos n(\theta-\Omega t)`,
:math:`\Phi_2=R_n\sin n(\theta-\Omega t)` of the axisymmetric disc (unit modal
mass, :math:`\rho h\pi\int_a^bR_n^2r\,dr=1`) under a sector contact centred at
:math:`\theta=0`,

.. math::

    \ddot q+\Big[\frac{\mu p_o}{\Omega}R_RS_1(t)+G\Big]\dot q
    +\Big[\mathrm{diag}(\omega_n^2-n^2\Omega^2,\ \omega_n'^2-n^2\Omega^2)
    +k_cR_AS_1(t)+\mu p_o\,nR_R\,S_2^{T}(t)+\mu k_cR_BS_2(t)\Big]q=0,

with :math:`R_R=\tfrac{h^2}{2}\int_{r_i}^{r_o}R_n'^2dr`,
:math:`R_A=2\int_{r_i}^{r_o}R_n^2r\,dr`, :math:`R_B=nh\int_{r_i}^{r_o}R_n^2dr`,
:math:`R_C=\tfrac{h^2}{2}\int_{r_i}^{r_o}R_nR_n'/r\,dr` and the angular
matrices :math:`S_1`, :math:`S_2` of :func:`angular_matrices`.

The model used for computation is built by the general area-integral path
(:func:`doublet_reduced_model` -> :mod:`discsqueal.reduced.model`), the same code
the FE-backed model uses; the closed forms here are its oracle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import check_choice, check_int
from ..fem.analytic import AnalyticMode
from ..parameters import BrakeSystem, Contact
from ..quantities import QUANTITIES
from .model import ReducedModel, build_reduced_model, periodic_system
from .modes import doublet
from .periodic import PeriodicSystem
from .readings import DEFAULT, ModelReadings


@dataclass(frozen=True)
class RadialIntegrals:
    """Radial contact integrals of one doublet (SI units: m/kg, m^2/kg, m/kg, m/kg)."""

    RR: float
    RA: float
    RB: float
    RC: float


def radial_integrals(mode: AnalyticMode, contact: Contact, n_r: int = 64) -> RadialIntegrals:
    """:math:`R_R, R_A, R_B, R_C` by Gauss-Legendre quadrature over [r_i, r_o]."""
    x, w = np.polynomial.legendre.leggauss(n_r)
    ri, ro = contact.inner_radius, contact.outer_radius
    r = 0.5 * (ro - ri) * x + 0.5 * (ro + ri)
    w = 0.5 * (ro - ri) * w
    R = mode.radial(r)
    dR = mode.radial(r, 1)
    h = mode.disc.thickness
    return RadialIntegrals(
        RR=0.5 * h * h * float(np.sum(w * dR**2)),
        RA=2.0 * float(np.sum(w * R**2 * r)),
        RB=mode.n * h * float(np.sum(w * R**2)),
        RC=0.5 * h * h * float(np.sum(w * R * dR / r)),
    )


def angular_matrices(n: int, angle: float, speed: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Closed-form :math:`S_1(t)`, :math:`S_2(t)`, shape ``(len(t), 2, 2)``.

    .. math::

        \int c^2 = \frac{\theta_c}{2}+\frac{\sin n\theta_c\cos 2n\Omega t}{2n},\quad
        \int s^2 = \frac{\theta_c}{2}-\frac{\sin n\theta_c\cos 2n\Omega t}{2n},\quad
        \int cs = -\frac{\sin n\theta_c\sin 2n\Omega t}{2n},

    :math:`S_1=[[\int c^2,\int cs],[\int cs,\int s^2]]`,
    :math:`S_2=[[\int cs,\int s^2],[-\int c^2,-\int cs]]`.
    """
    t = np.asarray(t, float).reshape(-1)
    sc = np.sin(n * angle)
    cc = 0.5 * angle + sc * np.cos(2 * n * speed * t) / (2 * n)
    ss = 0.5 * angle - sc * np.cos(2 * n * speed * t) / (2 * n)
    cs = -sc * np.sin(2 * n * speed * t) / (2 * n)
    S1 = np.stack([np.stack([cc, cs], -1), np.stack([cs, ss], -1)], -2)
    S2 = np.stack([np.stack([cs, ss], -1), np.stack([-cc, -cs], -1)], -2)
    return S1, S2


def split_omegas(omega: float, split_percent: np.ndarray | float, split_on: str = "sin") -> np.ndarray:
    """Doublet frequencies ``(..., 2)``: the ``split_on`` mode detuned by ``(1 + eps/100)``."""
    check_choice("split_on", split_on, ("sin", "cos"))
    eps = QUANTITIES["split"].check_all(split_percent, "split_percent")
    hi = omega * (1.0 + eps / 100.0)
    lo = np.full_like(hi, omega)
    return np.stack([lo, hi], -1) if split_on == "sin" else np.stack([hi, lo], -1)


def doublet_reduced_model(system: BrakeSystem, n: int, m: int = 0, *, n_r: int = 16, n_theta: int = 48,
                          plate_theory: str = "kirchhoff") -> ReducedModel:
    r"""Parameter-free doublet model of the analytic (m, n) mode of ``system.disc``.

    ``plate_theory="mindlin"`` uses the Bessel-Mindlin doublet
    (:class:`~discsqueal.reduced.modes.MindlinModeShapes`); its :math:`R_R` is
    :math:`\tfrac{h^2}{2}\int\Theta_r^2\,dr` (the rotation in place of the slope).
    """
    n = check_int("n", n, 1, 60)
    shapes = doublet(system.disc, n, m, plate_theory)
    if shapes.plate_theory == "kirchhoff":
        RR = radial_integrals(shapes.modes[0], system.contact).RR
    else:
        x, wq = np.polynomial.legendre.leggauss(64)
        ri, ro = system.contact.inner_radius, system.contact.outer_radius
        h = system.disc.thickness
        RR = 0.5 * h * h * 0.5 * (ro - ri) * float(np.sum(wq * shapes.modes[0].Theta_r(0.5 * (ro - ri) * x + 0.5 * (ro + ri)) ** 2))
    return build_reduced_model(
        shapes,
        system.contact,
        system.operation.speed,
        system.disc.thickness,
        n_r=n_r,
        n_theta=n_theta,
        doublet_n=n,
        doublet_RR=RR,
        pad=system.pad,
    )


def doublet_system(
    system: BrakeSystem,
    n: int,
    split_percent: float | np.ndarray = 0.0,
    *,
    readings: ModelReadings = DEFAULT,
    friction: float | np.ndarray | None = None,
    stiffness: float | np.ndarray | None = None,
    pre_stress: float | np.ndarray | None = None,
    m: int = 0,
    model: ReducedModel | None = None,
) -> PeriodicSystem:
    """The doublet model as a (batched) :class:`PeriodicSystem`.

    Array arguments broadcast into the batch; ``split_percent`` is
    :math:`\\varepsilon_n` in percent.  Pass a prebuilt ``model`` to reuse its
    quadrature across calls.
    """
    if model is None:
        model = doublet_reduced_model(system, n, m)
    om = split_omegas(model.omegas[0], split_percent, readings.split_on)
    return periodic_system(model, stiffness=stiffness, pre_stress=pre_stress, friction=friction, omegas=om, readings=readings)


def closed_form_matrices(
    system: BrakeSystem,
    mode: AnalyticMode,
    split_percent: float,
    t: np.ndarray,
    readings: ModelReadings = DEFAULT,
) -> tuple[np.ndarray, np.ndarray]:
    """K(t), C(t) of Eq. (27) from the closed forms (oracle for the general path)."""
    c = system.contact
    n = mode.n
    Om = system.operation.speed
    ri = radial_integrals(mode, c)
    S1, S2 = angular_matrices(n, c.angle, Om, t)
    if readings.s2_orientation == "transposed":
        S2F = np.swapaxes(S2, -1, -2)
    else:
        S2F = S2
    S2T = np.swapaxes(S2, -1, -2)
    po_factor = {
        "nRR": n * ri.RR,
        "nRR+nRC": n * (ri.RR + ri.RC),
        "nRC": n * ri.RC,
        "RR": ri.RR,
        "unit": 1.0,
        "none": 0.0,
    }[readings.po_stiffness]
    mu, kc, po = c.friction, c.stiffness, c.pre_stress
    om = split_omegas(mode.omega, split_percent, readings.split_on)
    K = kc * ri.RA * S1 + mu * po * po_factor * S2T + mu * kc * ri.RB * S2F
    K = K + np.diag(om**2)
    C = (mu * po / Om) * readings.damping_factor * ri.RR * S1
    if readings.kinematics == "fixed_frame":
        K = K - (n * Om) ** 2 * np.eye(2)
        C = C + np.array([[0.0, -2 * n * Om], [2 * n * Om, 0.0]])
    return K, C
