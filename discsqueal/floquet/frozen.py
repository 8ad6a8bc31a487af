r"""Frozen-time complex eigenvalue analysis (CEA) and its comparison with Floquet.

A complex eigenvalue analysis (CEA) of one frozen configuration freezes
the geometry at one rotation angle and reports the eigenvalues of the
constant-coefficient system found there.  For a :class:`PeriodicSystem` that is

.. math::

    \lambda_k(t)\ :\ \det\big(A(t) - \lambda I\big) = 0,\qquad
    A(t)=\begin{bmatrix}0&\omega_s I\\-K(t)/\omega_s&-C(t)\end{bmatrix},

evaluated at rotation angles :math:`\Omega t` over one period (the exact state
form; the scaling by :math:`\omega_s` does not change the eigenvalues).  A CEA
alarm is :math:`\max_t\max_k\operatorname{Re}\lambda_k(t) > 0`; the
time-averaged verdict uses :math:`\langle\max_k\operatorname{Re}\lambda_k\rangle_t`.

For the doublet the matrices depend on time only through
:math:`\cos 2n\Omega t,\ \sin 2n\Omega t`: the frozen matrices repeat every
:math:`\pi/n` of rotation, so angles over the minimal period
:math:`T_n = 2\pi/(2n\Omega)` suffice (``over="minimal"``, the default).

:func:`discsqueal.analysis.cea.cea_floquet_map` puts the CEA verdict next to
the Floquet verdict of a stability map on the same grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_choice, check_int
from ..reduced.periodic import PeriodicSystem
from .result import roundoff_threshold

__all__ = ["FrozenResult", "frozen_eigenvalues"]


@dataclass(frozen=True, eq=False)
class FrozenResult:
    r"""Eigenvalues of the frozen state matrix at rotation angles over one period.

    Attributes
    ----------
    times
        Freezing times t in s, shape ``(n_angles,)`` (endpoint excluded).
    angle_deg
        Rotation angles :math:`\Omega t` in degrees, shape ``(n_angles,)``.
    eigenvalues
        Complex, 1/s, shape ``batch + (n_angles, N)``, sorted by decreasing
        real part at each angle.
    threshold
        Real part (1/s) above which an eigenvalue counts as unstable (the
        round-off level of the Floquet verdict,
        :func:`~discsqueal.floquet.result.roundoff_threshold`), shape ``batch``.
    """

    times: np.ndarray
    angle_deg: np.ndarray
    eigenvalues: np.ndarray
    threshold: np.ndarray | float

    @property
    def max_real_vs_angle(self) -> np.ndarray:
        r""":math:`\max_k\operatorname{Re}\lambda_k(t)` in 1/s, shape ``batch + (n_angles,)``."""
        return self.eigenvalues[..., 0].real

    @property
    def max_real(self) -> np.ndarray:
        """Largest real part over all angles, 1/s, shape ``batch``: the CEA worst case."""
        return np.max(self.max_real_vs_angle, axis=-1)

    @property
    def mean_real(self) -> np.ndarray:
        """Period average of the largest real part, 1/s, shape ``batch``."""
        return np.mean(self.max_real_vs_angle, axis=-1)

    @property
    def worst_eigenvalue(self) -> np.ndarray:
        """The frozen eigenvalue with the largest real part over all angles, shape ``batch``."""
        j = np.argmax(self.max_real_vs_angle, axis=-1)
        lead = self.eigenvalues[..., 0]
        return np.take_along_axis(lead, j[..., None], axis=-1)[..., 0]

    @property
    def damping_ratio(self) -> np.ndarray:
        r"""Equivalent damping ratio :math:`-\operatorname{Re}\lambda/|\lambda|` of :attr:`worst_eigenvalue`."""
        lam = self.worst_eigenvalue
        with np.errstate(divide="ignore", invalid="ignore"):
            return -lam.real / np.abs(lam)

    @property
    def unstable_any(self) -> np.ndarray:
        """CEA alarm: unstable at some frozen angle (bool, shape ``batch``)."""
        return self.max_real > self.threshold

    @property
    def unstable_mean(self) -> np.ndarray:
        """Unstable on the period average of the largest real part (bool, shape ``batch``)."""
        return self.mean_real > self.threshold


def frozen_eigenvalues(
    system: PeriodicSystem,
    n_angles: int = 64,
    *,
    over: str = "minimal",
    threshold: float | None = None,
) -> FrozenResult:
    r"""Frozen-time complex eigenvalues of a (batched) periodic system.

    Parameters
    ----------
    system
        :math:`\ddot q + C(t)\dot q + K(t)q = 0`, any batch shape.
    n_angles
        Number of equally spaced freezing times over the period (>= 1).
    over
        ``"minimal"``: over :meth:`PeriodicSystem.with_minimal_period`
        (for the doublet :math:`\pi/n` of rotation, which the frozen matrices
        repeat with); ``"revolution"``: over a full revolution.
    threshold
        Real part in 1/s above which a point is unstable; default the
        round-off level :func:`~discsqueal.floquet.result.roundoff_threshold`.

    Returns
    -------
    FrozenResult
    """
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem")
    n_angles = check_int("n_angles", n_angles, 1, 100_000)
    check_choice("over", over, ("minimal", "revolution"))
    span = system.with_minimal_period().period if over == "minimal" else float(system.revolution_period)
    t = np.arange(n_angles) * (span / n_angles)
    A = system.state_matrix(t, "exact")  # batch + (n_angles, N, N); eigenvalues do not depend on the form
    lam = np.linalg.eigvals(A)
    order = np.argsort(-lam.real, axis=-1, kind="stable")
    lam = np.take_along_axis(lam, order, axis=-1)
    angle = np.degrees(2.0 * math.pi * t / float(system.revolution_period))
    thr = roundoff_threshold(system) if threshold is None else float(threshold)
    return FrozenResult(times=t, angle_deg=angle, eigenvalues=lam, threshold=thr)
