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

from ..errors import ParameterError
from ..reduced.periodic import PeriodicSystem, PiecewiseSystem
from . import integrators
from .expm import expm_scaled
from .product import chain, tree_product
from .settings import PAPER_METHOD, FloquetSettings

__all__ = ["Monodromy", "minimal_period", "monodromy", "segment_propagators", "state_trajectory", "step_propagators",
           "stepper"]

#: Largest 2-norm of one exponent ``A_i d_i / s`` of a subdivided constant segment (cond <= e^(2*6)).
_SEGMENT_NORM = 6.0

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
        Integrator name (``"piecewise"``, ``"magnus4"`` or ``"magnus6"``).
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
        """Classical convergence order of the integrator (0: exact up to round-off, as ``"segments"``)."""
        return integrators.ORDERS.get((self.method, self.sample), 0)

    @property
    def revolution_period(self) -> float:
        """``power * period`` in s."""
        return self.power * self.period

    def full(self) -> np.ndarray:
        """The unscaled monodromy (overflows to inf for strongly unstable points)."""
        with np.errstate(over="ignore", invalid="ignore"):
            return self.matrix * np.exp(self.log_scale)[..., None, None]


def stepper(system: PeriodicSystem, h: float, settings: FloquetSettings) -> integrators.Stepper:
    """The step propagator of ``settings.method`` for steps of ``h`` seconds (state form of the system)."""
    return getattr(integrators, settings.method)(system, h, system.form, settings.sample)


def minimal_period(system: PeriodicSystem | PiecewiseSystem, steps: int) -> tuple[PeriodicSystem, int, int]:
    """``(system over its minimal period, p periods per revolution, steps per minimal period)``."""
    sys_min = system.with_minimal_period()
    ratio = float(system.revolution_period) / sys_min.period
    p = int(round(ratio))
    if p < 1 or abs(ratio - p) > 1e-9 * ratio:
        raise ParameterError(
            "system.revolution_period", float(system.revolution_period), "s",
            f"an integer multiple of the minimal period {sys_min.period:.6g} s",
        )
    return sys_min, p, -(-steps // p)


def monodromy(system: PeriodicSystem, settings: FloquetSettings = PAPER_METHOD) -> Monodromy:
    r"""Monodromy matrix over one revolution (or over the minimal period).

    Parameters
    ----------
    system
        Batched periodic system :math:`\ddot q + C(t)\dot q + K(t)q = 0` (its
        :attr:`~discsqueal.reduced.periodic.PeriodicSystem.form` is integrated).
    settings
        :class:`~discsqueal.floquet.settings.FloquetSettings`: ``steps`` k per
        revolution; ``method`` ``"piecewise"`` (:math:`\prod e^{A(t_j)h}`, the
        paper's Eqs. 36-38), ``"magnus4"`` or ``"magnus6"``;
        ``sample`` left points (order 1) or midpoints (order 2) of the
        piecewise product; ``over="minimal"`` integrates the minimal period
        :math:`T_{min} = T_{rev}/p` (``ceil(k / p)`` steps) and the revolution
        monodromy is :math:`\Phi(T_{min})^p` (``power = p``).

    Returns
    -------
    Monodromy
        Normalised matrix, log scale, period, steps, method, power.

    """
    if not isinstance(settings, FloquetSettings):
        raise ParameterError("settings", type(settings).__name__, "", "a FloquetSettings")
    if isinstance(system, PiecewiseSystem):
        E, ls, per = segment_propagators(system, subdivide=False)
        sys_min, power, _ = minimal_period(system, 1)
        P = tree_product(E, ls)
        return Monodromy(P[0], P[1], sys_min.period, E.shape[-3], "segments", settings.sample, system.form, power)
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem or PiecewiseSystem")
    if settings.over == "minimal":
        system, power, k = minimal_period(system, settings.steps)
        period = system.period
    else:
        power, k = 1, settings.steps
        period = float(system.revolution_period)
    h = period / k
    step = stepper(system, h, settings)
    n = system.state_size
    batch = int(np.prod(system.batch_shape, dtype=int))
    chunk = max(1, _CHUNK_ELEMENTS // max(1, batch * n * n))
    acc: tuple[np.ndarray, np.ndarray] | None = None
    for start in range(0, k, chunk):
        t0 = np.arange(start, min(k, start + chunk)) * h
        part = tree_product(*step(t0))
        acc = part if acc is None else chain(part, acc)
    assert acc is not None
    return Monodromy(acc[0], acc[1], float(period), k, settings.method, settings.sample, system.form, power)


def state_trajectory(system: PeriodicSystem, settings: FloquetSettings, x0: np.ndarray,
                     growth: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    r"""States :math:`x(t_j)\,e^{-\sigma t_j}`, :math:`x(t_j) = \Phi(t_j, 0)\,x_0`, at the step boundaries of one revolution.

    Parameters
    ----------
    system
        One (unbatched) periodic system.
    settings
        Steps k per revolution and the integrator (``over`` is ignored: the
        whole revolution is integrated).
    x0
        Initial state, shape ``(2m,)`` (real or complex) in the system's state form.
    growth
        :math:`\sigma` in 1/s, removed step by step (no overflow for a
        strongly growing Floquet mode: pass its exponent's real part).

    Returns
    -------
    t, X
        Times :math:`t_j = jT/k`, ``j = 0..k-1`` (s), and the states, shape ``(k, 2m)``.
    """
    if not isinstance(system, PeriodicSystem) or system.batch_shape != ():
        raise ParameterError("system", getattr(system, "batch_shape", None), "", "one unbatched PeriodicSystem")
    x = np.asarray(x0).reshape(-1)
    if x.size != system.state_size:
        raise ParameterError("x0", x.shape, "", f"shape ({system.state_size},)")
    k = settings.steps
    T = float(system.revolution_period)
    h = T / k
    t = np.arange(k) * h
    E, ls = stepper(system, h, settings)(t)
    X = np.empty((k, x.size), dtype=np.result_type(x, E))
    cur = x.astype(X.dtype)
    for j in range(k):
        X[j] = cur
        cur = (E[j] @ cur) * np.exp(ls[j] - growth * h)
    return t, X
def segment_propagators(system: PiecewiseSystem, subdivide: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Exact propagators :math:`e^{A_i d_i}` of the constant segments of ``system``.

    With ``subdivide`` a segment whose exponent has a 2-norm above 6 is split
    into s equal pieces (:math:`e^{A_id_i} = (e^{A_id_i/s})^s`), so that every
    factor has a condition number below :math:`e^{12}` (for the full spectrum).

    Returns
    -------
    E, log_scale, pieces
        Shapes ``batch + (k, N, N)``, ``batch + (k,)``, and the number of pieces
        of each segment, shape ``(S,)`` (k = their sum).
    """
    A = system.segment_state_matrices() * system.durations[:, None, None]
    if subdivide:
        nrm = np.linalg.norm(A, 2, axis=(-2, -1))
        nrm = np.max(nrm.reshape((-1, nrm.shape[-1])), axis=0)
        pieces = np.maximum(1, np.ceil(nrm / _SEGMENT_NORM)).astype(int)
    else:
        pieces = np.ones(system.durations.size, int)
    idx = np.repeat(np.arange(pieces.size), pieces)
    X = A[..., idx, :, :] / pieces[idx][:, None, None]
    E, ls = expm_scaled(X)
    return E, ls, pieces


def step_propagators(system: PeriodicSystem | PiecewiseSystem,
                     settings: FloquetSettings = PAPER_METHOD) -> tuple[np.ndarray, np.ndarray, PeriodicSystem, int]:
    r"""All step propagators over the minimal period (the factors of multiple shooting).

    Returns
    -------
    E, log_scale, sys_min, power
        ``batch + (k, N, N)`` and ``batch + (k,)`` (step j from :math:`t_j`),
        the system over its minimal period, and p = revolution / minimal period.
        For a :class:`~discsqueal.reduced.periodic.PiecewiseSystem` the steps
        are its (subdivided) segments, integrated exactly.
    """
    if isinstance(system, PiecewiseSystem):
        E, ls, _ = segment_propagators(system)
        sys_min, power, _ = minimal_period(system, 1)
        return E, ls, sys_min, power
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem or PiecewiseSystem")
    sys_min, power, k = minimal_period(system, settings.steps)
    h = sys_min.period / k
    E, ls = stepper(sys_min, h, settings)(h * np.arange(k))
    return E, ls, sys_min, power
