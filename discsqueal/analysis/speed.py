r"""Speed sweep: the largest Floquet exponent and the critical friction against the rotation speed.

The radial friction damping of the moving-mode model is
:math:`(\mu p_o/\Omega)\,D(t)`: the radial sliding velocity is divided by the
steady sliding speed :math:`\Omega r`, so the damping falls as :math:`1/\Omega`
and squeal is a low-speed phenomenon.  The other speed dependences are the
period of the coefficients (:math:`2\pi/\Omega`) and, in the fixed-frame
reading, the gyroscopic and softening terms :math:`\propto\Omega,\Omega^2`.
The contact terms are Fourier series over one revolution in the material
angle, so the model is not rebuilt:
:meth:`~discsqueal.reduced.model.ReducedModel.with_speed` changes the speed alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..floquet.result import floquet_analysis, roundoff_threshold
from ..floquet.settings import FloquetSettings
from ..parameters import ModalDamping
from ..quantities import QUANTITIES
from ..reduced.model import ReducedModel, periodic_system
from ..reduced.readings import DEFAULT, ModelReadings
from .critical import critical_value

__all__ = ["SpeedSweep", "speed_sweep"]


@dataclass(frozen=True, eq=False)
class SpeedSweep:
    """Result of :func:`speed_sweep`.

    Attributes
    ----------
    speeds
        Omega in rad/s, shape ``(k,)``.
    floquet_exponent
        Largest Floquet exponent (1/s) at the operating friction, ``(k,)``.
    critical_friction
        Smallest unstable friction coefficient in ``[0, friction_max]`` (inf: none
        in range), ``(k,)``; NaN where not computed.
    friction
        The operating friction coefficient.
    """

    speeds: np.ndarray
    floquet_exponent: np.ndarray
    critical_friction: np.ndarray
    friction: float

    @property
    def speeds_rpm(self) -> np.ndarray:
        """The speeds in rpm."""
        return np.asarray(QUANTITIES["speed_rpm"].from_si(self.speeds), float)

    @property
    def unstable(self) -> np.ndarray:
        """Boolean ``(k,)``: the exponent is positive."""
        return self.floquet_exponent > 0.0


def speed_sweep(
    model: ReducedModel,
    speeds: np.ndarray | list[float],
    *,
    friction: float | None = None,
    readings: ModelReadings = DEFAULT,
    damping: ModalDamping | None = None,
    settings: FloquetSettings | None = None,
    omegas: np.ndarray | None = None,
    critical: bool = False,
    friction_max: float = 1.0,
    xtol: float = 1e-4,
) -> SpeedSweep:
    """Floquet exponent (and optionally critical friction) of ``model`` at each speed of ``speeds`` (rad/s).

    Parameters
    ----------
    model
        A reduced model (any speed: :meth:`~discsqueal.reduced.model.ReducedModel.with_speed` resets it).
    speeds
        Rotation speeds in rad/s, > 0.
    friction
        Operating friction coefficient (default ``model.contact.friction``).
    readings, damping, omegas
        As :func:`~discsqueal.reduced.model.periodic_system`.
    settings
        Floquet settings (default :class:`~discsqueal.floquet.settings.FloquetSettings`).
    critical
        Also find the critical friction at each speed (scan and bisection up to ``friction_max``).
    """
    sp = QUANTITIES["speed"].check_all_si(np.atleast_1d(np.asarray(speeds, float)), "speeds")
    if sp.ndim != 1 or sp.size == 0:
        raise ParameterError("speeds", np.asarray(speeds).tolist(), "rad/s", "a non-empty list of speeds > 0")
    fs = FloquetSettings() if settings is None else settings
    mu = float(model.contact.friction if friction is None else friction)
    expo = np.empty(sp.size)
    crit = np.full(sp.size, math.nan)
    for j, om_s in enumerate(sp):
        mod = model.with_speed(float(om_s))

        def make(v: float, mod: ReducedModel = mod) -> object:
            return periodic_system(mod, friction=v, readings=readings, damping=damping, omegas=omegas)

        expo[j] = float(floquet_analysis(make(mu), fs).floquet_exponent)
        if critical:
            thr = roundoff_threshold(make(0.0))
            crit[j] = float(critical_value(lambda v: floquet_analysis(make(v), fs).floquet_exponent,
                                           upper=friction_max, threshold=thr, scan=21, xtol=xtol)[0])
    return SpeedSweep(speeds=sp, floquet_exponent=expo, critical_friction=crit, friction=mu)
