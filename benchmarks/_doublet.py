"""Brake-doublet-like test system shared by the Floquet benchmark (see bench_floquet_integrators.py)."""

import math

import numpy as np

from discsqueal.reduced.periodic import PeriodicSystem


def doublet_system(
    f_n: float = 4629.0,
    split: float = 0.2e-2,
    n: int = 4,
    speed: float = 3.0,
    contact: float = 2e7,
    contact_variation: float = 1e7,
    skew: float = 1e7,
    damping: float = 1.0,
) -> PeriodicSystem:
    r"""2-dof doublet :math:`\ddot q + C(t)\dot q + K(t)q = 0` over one revolution.

    .. math::

        K = \mathrm{diag}(\omega_n^2, \omega_n'^2) - n^2\Omega^2 I + k_0 I
            + k_1 R(2n\Omega t) + s\,J,\qquad
        C = 2n\Omega\,J + d\,(I + \tfrac12 R(2n\Omega t)),

    with :math:`R(\phi)=[[\cos\phi,\sin\phi],[\sin\phi,-\cos\phi]]`,
    :math:`J=[[0,1],[-1,0]]`, :math:`\omega_n' = \omega_n(1+\text{split})`.
    """
    w1 = 2.0 * math.pi * f_n
    w2 = w1 * (1.0 + split)
    I = np.eye(2)
    J = np.array([[0.0, 1.0], [-1.0, 0.0]])
    Rc = np.array([[1.0, 0.0], [0.0, -1.0]])
    Rs = np.array([[0.0, 1.0], [1.0, 0.0]])
    K0 = np.diag([w1**2, w2**2]) - (n * speed) ** 2 * I + contact * I + skew * J
    C0 = 2 * n * speed * J + damping * I
    z = np.zeros((2, 2))
    return PeriodicSystem(
        period=2.0 * math.pi / speed,
        harmonics=np.array([0, 2 * n]),
        K_cos=np.stack([K0, contact_variation * Rc]),
        K_sin=np.stack([z, contact_variation * Rs]),
        C_cos=np.stack([C0, 0.5 * damping * Rc]),
        C_sin=np.stack([z, 0.5 * damping * Rs]),
        frequency_scale=w1,
        reference_frequency=w1,
    )
