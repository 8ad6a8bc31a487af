r"""Monodromy matrix of a :class:`~discsqueal.reduced.periodic.PeriodicSystem`.

The state :math:`\eta` of :math:`\dot\eta = A(t)\,\eta` (see
:meth:`PeriodicSystem.state_matrix`) is propagated over one period T,

.. math::

    \Phi(T) = \prod_{j=k-1}^{0} E_j,\qquad E_j\approx\Phi(t_j+h,\,t_j),
    \qquad t_j = j h,\ h = T/k ,

with the step propagators of :mod:`.integrators` (all steps at once, batched)
and the overflow-safe pairwise product of :mod:`.product`.  The result is kept
as :math:`\Phi(T)=e^{\ell}\,M` with a normalised matrix M and a log scale
:math:`\ell`, so that a point growing like :math:`e^{500\cdot 2.1}` over a
revolution remains representable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_choice, check_int
from ..reduced.periodic import STATE_FORMS, PeriodicSystem
from . import integrators
from .product import chain, tree_product

__all__ = ["Monodromy", "monodromy", "METHODS", "SAMPLES", "OVER"]

METHODS: tuple[str, ...] = ("piecewise", "magnus4", "magnus6", "interaction")
SAMPLES: tuple[str, ...] = ("left", "midpoint")
OVER: tuple[str, ...] = ("revolution", "minimal")

_CHUNK_ELEMENTS = 2_000_000  # step matrices held at once: batch * chunk * N * N


@dataclass(frozen=True, eq=False)
class Monodromy:
    r"""Scaled monodromy :math:`\Phi(T) = e^{\text{log\_scale}}\,\text{matrix}`.

    Attributes
    ----------
    matrix
        Normalised monodromy, shape ``batch + (N, N)``, largest entry in [1/2, 1).
    log_scale
        Natural log of the scale, shape ``batch`` (dimensionless).
    period
        T in s: the interval ``matrix`` propagates over.
    steps
        Number of steps k per ``period``.
    method
        Integrator name (``"piecewise"``, ``"magnus4"`` or ``"interaction"``).
    sample
        ``"left"`` or ``"midpoint"`` (piecewise only).
    form
        State-matrix form (see :meth:`PeriodicSystem.state_matrix`).
    power
        p such that the revolution monodromy is :math:`\Phi(T)^p`
        (1 for ``over="revolution"``).
    """

    matrix: np.ndarray
    log_scale: np.ndarray
    period: float
    steps: int
    method: str
    sample: str = "left"
    form: str = "exact"
    power: int = 1

    @property
    def order(self) -> int:
        """Classical convergence order of the integrator."""
        return integrators.ORDERS[(self.method, self.sample)]

    @property
    def revolution_period(self) -> float:
        """``power * period`` in s."""
        return self.power * self.period

    def full(self) -> np.ndarray:
        """The unscaled monodromy (overflows to inf for strongly unstable points)."""
        with np.errstate(over="ignore", invalid="ignore"):
            return self.matrix * np.exp(self.log_scale)[..., None, None]


def _stepper(system: PeriodicSystem, h: float, method: str, form: str, sample: str) -> integrators.Stepper:
    if method == "interaction":
        from .interaction import interaction

        return interaction(system, h, form, sample)
    return getattr(integrators, method)(system, h, form, sample)


def _minimal(system: PeriodicSystem, steps: int) -> tuple[PeriodicSystem, int, int]:
    sys_min = system.with_minimal_period()
    ratio = float(system.revolution_period) / sys_min.period
    p = int(round(ratio))
    if p < 1 or abs(ratio - p) > 1e-9 * ratio:
        raise ParameterError(
            "system.revolution_period", float(system.revolution_period), "s",
            f"an integer multiple of the minimal period {sys_min.period:.6g} s",
        )
    return sys_min, p, -(-steps // p)


def monodromy(
    system: PeriodicSystem,
    steps: int = 720,
    *,
    method: str = "piecewise",
    sample: str = "left",
    form: str = "exact",
    over: str = "revolution",
) -> Monodromy:
    r"""Monodromy matrix over one revolution (or over the minimal period).

    Parameters
    ----------
    system
        Batched periodic system :math:`\ddot q + C(t)\dot q + K(t)q = 0`.
    steps
        Integer k >= 1: steps per revolution (``over="revolution"``) or the
        number from which the steps per minimal period, ``ceil(k / p)``, are
        derived (``over="minimal"``).
    method
        ``"piecewise"`` (:math:`\prod e^{A(t_j)h}`, the paper's Eqs. 36-38),
        ``"magnus4"`` (4th-order Magnus, two Gauss points), ``"magnus6"``
        (6th order, three Gauss points) or
        ``"interaction"`` (4th-order exponential integrator in the interaction
        picture of the mean state matrix).  On the brake doublet ``magnus4``
        is the cheapest to 1e-6 (benchmarks/bench_floquet_integrators.py);
        ``magnus6`` and ``interaction`` need ``|A| h`` resolved (see their
        docstrings).
    sample
        ``"left"`` (:math:`t_j = jh`, order 1) or ``"midpoint"``
        (:math:`t_j=(j+\tfrac12)h`, order 2); only used by ``"piecewise"``.
    form
        State-matrix form, see :meth:`PeriodicSystem.state_matrix`.
    over
        ``"revolution"``: integrate over ``system.revolution_period``.
        ``"minimal"``: integrate over the minimal period
        :math:`T_{min} = T_{rev}/p` of :meth:`PeriodicSystem.with_minimal_period`;
        the revolution monodromy is then :math:`\Phi(T_{min})^p`
        (``power = p``).

    Returns
    -------
    Monodromy
        Normalised matrix, log scale, period, steps, method, power.

    Raises
    ------
    ParameterError
        For a non-integer or < 1 ``steps`` or an unknown choice.
    """
    steps = check_int("steps", steps, 1)
    check_choice("method", method, METHODS)
    check_choice("sample", sample, SAMPLES)
    check_choice("form", form, STATE_FORMS)
    check_choice("over", over, OVER)
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem")
    if over == "minimal":
        system, power, k = _minimal(system, steps)
        period = system.period
    else:
        power, k = 1, steps
        period = float(system.revolution_period)
    h = period / k
    step = _stepper(system, h, method, form, sample)
    n = system.state_size
    batch = int(np.prod(system.batch_shape, dtype=int))
    chunk = max(1, _CHUNK_ELEMENTS // max(1, batch * n * n))
    acc: tuple[np.ndarray, np.ndarray] | None = None
    for start in range(0, k, chunk):
        t0 = np.arange(start, min(k, start + chunk)) * h
        part = tree_product(*step(t0))
        acc = part if acc is None else chain(part, acc)
    assert acc is not None
    return Monodromy(acc[0], acc[1], float(period), k, method, sample, form, power)
