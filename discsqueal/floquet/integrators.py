r"""Step propagators :math:`E_j\approx\Phi(t_j+h, t_j)` of :math:`\dot\eta=A(t)\eta`.

Each integrator is a factory ``make(system, h, form, sample)`` returning a
function of the step start times ``t0`` (shape ``(k,)``) that gives the scaled
step propagators ``(E, log_scale)`` of shape ``batch + (k, N, N)`` and
``batch + (k,)``.  The monodromy is their ordered product.

``piecewise`` (order 1 with ``sample="left"``, 2 with ``"midpoint"``)
    :math:`E_j = e^{A(t_j + c h)\,h}`, c = 0 or 1/2: the paper's Eqs. (36)-(38)
    for c = 0.  For a Hamiltonian A every factor is symplectic.

``magnus4`` (order 4)
    Two Gauss-Legendre points :math:`t_{1,2}=t_j+(\tfrac12\mp\tfrac{\sqrt3}{6})h`,

    .. math::

        \Omega_j = \frac h2(A_1+A_2) + \frac{\sqrt3}{12}h^2[A_2, A_1],
        \qquad E_j = e^{\Omega_j}.

``magnus6`` (order 6)
    Three Gauss-Legendre points, see :func:`magnus6`.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
import scipy.linalg

from ..reduced.periodic import PeriodicSystem
from .expm import expm_scaled, normalise

__all__ = ["Stepper", "ORDERS", "batched_expm_scaled", "piecewise", "magnus4", "magnus6"]

Stepper = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]

#: Classical order of each (method, sample) pair.
ORDERS: dict[tuple[str, str], int] = {
    ("piecewise", "left"): 1,
    ("piecewise", "midpoint"): 2,
    ("magnus4", "left"): 4,
    ("magnus4", "midpoint"): 4,
    ("magnus6", "left"): 6,
    ("magnus6", "midpoint"): 6,
}

_NUMPY_EXPM_MAX_N = 16  # numpy scaling-and-squaring beats scipy's loop up to here


def batched_expm_scaled(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scaled exponential of stacked matrices; numpy Pade for small N, else scipy."""
    if X.shape[-1] <= _NUMPY_EXPM_MAX_N:
        return expm_scaled(X)
    # scipy's expm can overflow for huge norms: split off 2^s first and square.
    norm = np.max(np.sum(np.abs(X), axis=-2), axis=-1)
    s = int(max(0.0, np.ceil(np.log2(max(float(np.max(norm, initial=0.0)), 1.0) / 64.0))))
    E, ls = expm_scaled_via_scipy(X * 2.0**-s)
    for _ in range(s):
        E, l2 = normalise(E @ E)
        ls = 2.0 * ls + l2
    return E, ls


def expm_scaled_via_scipy(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`scipy.linalg.expm` followed by an exact power-of-two split."""
    return normalise(scipy.linalg.expm(X))


def piecewise(system: PeriodicSystem, h: float, form: str, sample: str) -> Stepper:
    """Piecewise-constant exponential stepper (left point or midpoint)."""
    c = 0.0 if sample == "left" else 0.5

    def step(t0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return batched_expm_scaled(system.state_matrix(t0 + c * h, form) * h)

    return step


def magnus4(system: PeriodicSystem, h: float, form: str, sample: str) -> Stepper:
    """Fourth-order Magnus stepper with two Gauss-Legendre points per step."""
    c1, c2 = 0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0
    w = math.sqrt(3.0) / 12.0 * h * h

    def step(t0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        A1 = system.state_matrix(t0 + c1 * h, form)
        A2 = system.state_matrix(t0 + c2 * h, form)
        omega = 0.5 * h * (A1 + A2) + w * (A2 @ A1 - A1 @ A2)
        return batched_expm_scaled(omega)

    return step


def magnus6(system: PeriodicSystem, h: float, form: str, sample: str) -> Stepper:
    r"""Sixth-order Magnus stepper with three Gauss-Legendre points per step.

    With :math:`A_i = A(t_j + c_i h)`, :math:`c = \tfrac12 - \tfrac{\sqrt{15}}{10},
    \tfrac12, \tfrac12 + \tfrac{\sqrt{15}}{10}` (Blanes, Casas, Oteo & Ros,
    Phys. Rep. 470 (2009), Eq. 4.21):

    .. math::

        \alpha_1 = hA_2,\quad \alpha_2 = \tfrac{\sqrt{15}}{3}h(A_3-A_1),\quad
        \alpha_3 = \tfrac{10}{3}h(A_3-2A_2+A_1),\\
        C_1 = [\alpha_1,\alpha_2],\quad
        C_2 = -\tfrac1{60}[\alpha_1, 2\alpha_3 + C_1],\\
        \Omega_j = \alpha_1 + \tfrac1{12}\alpha_3
        + \tfrac1{240}[-20\alpha_1 - \alpha_3 + C_1,\ \alpha_2 + C_2].

    The nested commutators grow like :math:`(\|A\|h)^k`: with
    :math:`\omega h\sim 80` (doublet, 720 steps) the method diverges, and it
    only overtakes ``magnus4`` once :math:`\omega h \lesssim 10`.
    """
    d = math.sqrt(15.0) / 10.0

    def com(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        return X @ Y - Y @ X

    def step(t0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        A1 = system.state_matrix(t0 + (0.5 - d) * h, form)
        A2 = system.state_matrix(t0 + 0.5 * h, form)
        A3 = system.state_matrix(t0 + (0.5 + d) * h, form)
        a1 = h * A2
        a2 = math.sqrt(15.0) / 3.0 * h * (A3 - A1)
        a3 = 10.0 / 3.0 * h * (A3 - 2.0 * A2 + A1)
        C1 = com(a1, a2)
        C2 = -com(a1, 2.0 * a3 + C1) / 60.0
        omega = a1 + a3 / 12.0 + com(-20.0 * a1 - a3 + C1, a2 + C2) / 240.0
        return batched_expm_scaled(omega)

    return step
