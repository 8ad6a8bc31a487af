r"""Time-domain check of the Floquet verdict: integrate, fit the growth rate.

The scaled state :math:`\eta = [q;\ \dot q/\omega_s]` of
:math:`\ddot q + C(t)\dot q + K(t)q = 0` obeys :math:`\dot\eta = A(t)\eta`
with the exact state matrix of :meth:`PeriodicSystem.state_matrix`.  It is
integrated with adaptive step-size control by the explicit DOP853 method
(scipy's compiled :class:`~scipy.integrate.ode` driver by default, or any
:func:`scipy.integrate.solve_ivp` method): the frozen eigenvalues are nearly
imaginary and of one size, :math:`|\lambda|\approx\omega_n`, so the problem
is oscillatory, not stiff, and an implicit method (Radau) buys nothing.  This
is independent of the monodromy integrators of this package.

Sampled at multiples of the (minimal) period :math:`T`, the norm of a
solution removes the periodic modulation of the Floquet modes,
:math:`\|\eta(kT)\|\approx c\,e^{\sigma kT}` once the least stable mode
dominates, so the least-squares slope of :math:`\ln\|\eta(kT)\|` versus
:math:`kT` (after a short transient) is the Floquet exponent :math:`\sigma`.

The doublet oscillates :math:`\omega_n T_n/2\pi\approx` 1200-2000 times per
:math:`T_n = 2\pi/(2n\Omega)`: a few :math:`T_n` take seconds.  States are
renormalised at every output time (the system is linear), so strongly unstable
points never overflow; :class:`TimeResponse` keeps the log scale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import ParameterError, check_choice, check_int, check_positive
from ..reduced.periodic import PeriodicSystem

__all__ = ["GrowthRate", "TimeResponse", "growth_rate", "simulate"]

_METHODS = ("dop853", "DOP853", "RK45", "Radau", "LSODA")


@dataclass(frozen=True, eq=False)
class TimeResponse:
    r"""Free response :math:`\eta(t_j) = e^{\ell_j}\,\hat\eta_j` at output times.

    Attributes
    ----------
    t
        Output times in s, shape ``(nt,)``.
    states
        Scaled states :math:`\hat\eta_j` (``[q, qdot/omega_s]``), shape
        ``batch + (nt, 2m)``; unit norm except at ``t[0]``.
    log_scale
        :math:`\ell_j`, shape ``batch + (nt,)``.
    frequency_scale
        :math:`\omega_s` in rad/s.
    """

    t: np.ndarray
    states: np.ndarray
    log_scale: np.ndarray
    frequency_scale: float

    @property
    def log_norm(self) -> np.ndarray:
        r""":math:`\ln\|\eta(t_j)\|` (finite even when the norm overflows), shape ``batch + (nt,)``."""
        with np.errstate(divide="ignore"):
            return self.log_scale + np.log(np.linalg.norm(self.states, axis=-1))

    def _unscaled(self) -> np.ndarray:
        with np.errstate(over="ignore", invalid="ignore"):
            return self.states * np.exp(self.log_scale)[..., None]

    @property
    def q(self) -> np.ndarray:
        """Modal coordinates, shape ``batch + (nt, m)`` (inf on overflow)."""
        m = self.states.shape[-1] // 2
        return self._unscaled()[..., :m]

    @property
    def qdot(self) -> np.ndarray:
        """Modal velocities in 1/s times the coordinate unit, shape ``batch + (nt, m)``."""
        m = self.states.shape[-1] // 2
        return self.frequency_scale * self._unscaled()[..., m:]


def _fourier_state(system: PeriodicSystem) -> tuple[np.ndarray, np.ndarray]:
    """Stacked state-matrix Fourier blocks ``(P, (1+2H') N, N)`` and frequencies ``(H',)``."""
    s = system.with_minimal_period()
    m, N = s.n_modes, s.state_size
    h = s.harmonics
    P = int(np.prod(s.batch_shape, dtype=int))
    shp = (P, h.size, m, m)
    Ac = np.zeros((P, h.size, N, N))
    As = np.zeros_like(Ac)
    sc = s.frequency_scale
    Ac[..., m:, :m] = -s.K_cos.reshape(shp) / sc
    Ac[..., m:, m:] = -s.C_cos.reshape(shp)
    As[..., m:, :m] = -s.K_sin.reshape(shp) / sc
    As[..., m:, m:] = -s.C_sin.reshape(shp)
    pos = np.flatnonzero(h > 0)
    zero = np.flatnonzero(h == 0)
    A0 = Ac[:, zero[0]] if zero.size else np.zeros((P, N, N))
    A0 = A0.copy()
    A0[:, :m, m:] += sc * np.eye(m)
    blocks = [A0[:, None]] + [Ac[:, pos], As[:, pos]]
    stack = np.concatenate(blocks, axis=1).reshape(P, (1 + 2 * pos.size) * N, N)
    return stack, h[pos] * s.omega0


def _rhs(stack: np.ndarray, w: np.ndarray, shape: tuple[int, int, int]) -> Callable[[float, np.ndarray], np.ndarray]:
    r""":math:`\dot\eta = A(t)\eta` for a stack of columns, ``A`` from its Fourier blocks."""
    P, N, k = shape
    nh = w.size
    blocks = stack.reshape(P, 1 + 2 * nh, N, N)
    A0 = np.ascontiguousarray(blocks[:, 0])
    Ac = np.ascontiguousarray(np.moveaxis(blocks[:, 1 : 1 + nh], 1, -1))  # (P, N, N, nh)
    As = np.ascontiguousarray(np.moveaxis(blocks[:, 1 + nh :], 1, -1))
    if nh == 0:
        return lambda t, y: np.matmul(A0, y.reshape(shape)).reshape(-1)
    if nh == 1:  # the doublet: one harmonic of the minimal period; keep the call cheap
        a1, b1, w1 = Ac[..., 0], As[..., 0], float(w[0])

        def rhs1(t: float, y: np.ndarray) -> np.ndarray:
            A = A0 + math.cos(w1 * t) * a1 + math.sin(w1 * t) * b1
            return np.matmul(A, y.reshape(shape)).reshape(-1)

        return rhs1

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        A = A0 + Ac @ np.cos(w * t) + As @ np.sin(w * t)
        return np.matmul(A, y.reshape(shape)).reshape(-1)

    return rhs


def _integrate(system: PeriodicSystem, Y0: np.ndarray, times: np.ndarray, rtol: float, atol: float,
               method: str) -> tuple[np.ndarray, np.ndarray]:
    """Integrate ``Y0`` (P, N, k) through ``times``; unit-norm columns and log scales per output time."""
    stack, w = _fourier_state(system)
    P, N, k = Y0.shape
    f = _rhs(stack, w, (P, N, k))
    if method == "dop853":
        from scipy.integrate import ode

        solver = ode(f).set_integrator("dop853", rtol=rtol, atol=atol, nsteps=10**9)

        def advance(t0: float, t1: float, y: np.ndarray) -> np.ndarray:
            solver.set_initial_value(y, t0)
            out = solver.integrate(t1)
            if not solver.successful():  # pragma: no cover
                raise RuntimeError(f"dop853 failed between t = {t0:.6g} and {t1:.6g} s (code {solver.get_return_code()})")
            return out
    else:
        from scipy.integrate import solve_ivp

        def advance(t0: float, t1: float, y: np.ndarray) -> np.ndarray:
            sol = solve_ivp(f, (t0, t1), y, method=method, rtol=rtol, atol=atol, t_eval=[t1])
            if not sol.success:  # pragma: no cover
                raise RuntimeError(f"solve_ivp failed between t = {t0:.6g} and {t1:.6g} s: {sol.message}")
            return sol.y[:, -1]

    nt = times.size
    out = np.empty((nt, P, N, k))
    logs = np.zeros((nt, P, k))
    y = np.array(Y0, dtype=float)
    out[0] = y
    acc = np.zeros((P, k))
    for j in range(1, nt):
        y = advance(float(times[j - 1]), float(times[j]), y.reshape(-1)).reshape(P, N, k)
        nrm = np.linalg.norm(y, axis=1)
        acc = acc + np.log(nrm)
        y = y / nrm[:, None, :]
        out[j], logs[j] = y, acc
    return out, logs


def simulate(
    system: PeriodicSystem,
    q0: np.ndarray,
    qdot0: np.ndarray,
    revolutions: float,
    *,
    samples_per_period: int = 1,
    rtol: float = 1e-10,
    atol: float | None = None,
    method: str = "dop853",
) -> TimeResponse:
    r"""Free response of ``system`` from :math:`q(0)=q_0`, :math:`\dot q(0)=\dot q_0`.

    Parameters
    ----------
    system
        Periodic system (batched systems are integrated as one ODE).
    q0, qdot0
        Initial coordinates and velocities, shape ``(m,)`` or ``batch + (m,)``.
    revolutions
        Duration in revolutions (``system.revolution_period`` each), > 0.
    samples_per_period
        Output times per minimal period :math:`T_{min}` (the system's
        :meth:`~PeriodicSystem.with_minimal_period`); the duration is rounded
        up to whole output intervals.
    rtol, atol
        Relative and absolute tolerances on the scaled state;
        ``atol`` defaults to ``1e-6 * rtol`` (states start each interval at
        unit norm).
    method
        ``"dop853"`` (default: Hairer's DOP853 through the compiled driver of
        :class:`scipy.integrate.ode`, about twice as fast as the same method
        in :func:`scipy.integrate.solve_ivp`, whose per-step Python overhead
        dominates at ~1e4 steps per period), or a :func:`~scipy.integrate.solve_ivp`
        method: ``"DOP853"``, ``"RK45"``, ``"Radau"``, ``"LSODA"``.

    Returns
    -------
    TimeResponse
    """
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem")
    revolutions = check_positive("revolutions", revolutions, "revolutions")
    samples_per_period = check_int("samples_per_period", samples_per_period, 1, 10**5)
    rtol = check_positive("rtol", rtol)
    atol = 1e-6 * rtol if atol is None else check_positive("atol", atol)
    check_choice("method", method, _METHODS)
    m, N, batch = system.n_modes, system.state_size, system.batch_shape
    q0 = np.asarray(q0, float)
    qdot0 = np.asarray(qdot0, float)
    for name, v in (("q0", q0), ("qdot0", qdot0)):
        if v.shape[-1:] != (m,) or not np.all(np.isfinite(v)):
            raise ParameterError(name, v.shape, "", f"finite values of shape batch + ({m},)")
    eta = np.concatenate(np.broadcast_arrays(q0, qdot0 / system.frequency_scale), axis=-1)
    eta = np.broadcast_to(eta, batch + (N,))
    t_min = system.with_minimal_period().period
    dt = t_min / samples_per_period
    nt = int(math.ceil(revolutions * float(system.revolution_period) / dt - 1e-9)) + 1
    times = np.arange(nt) * dt
    Y0 = eta.reshape(-1, N, 1)
    states, logs = _integrate(system, Y0, times, rtol, atol, method)
    states = np.moveaxis(states[..., 0], 0, -2).reshape(batch + (nt, N))
    logs = np.moveaxis(logs[..., 0], 0, -1).reshape(batch + (nt,))
    return TimeResponse(t=times, states=states, log_scale=logs, frequency_scale=system.frequency_scale)


@dataclass(frozen=True, eq=False)
class GrowthRate:
    r"""Growth rate fitted to :math:`\ln\|\eta(kT)\|` of random free responses.

    Attributes
    ----------
    rates
        Fitted slope per initial condition in 1/s, shape ``batch + (n_initial,)``.
    times
        Sample times :math:`kT` in s, shape ``(n_samples,)``.
    log_norm
        :math:`\ln\|\eta(kT)\|`, shape ``batch + (n_initial, n_samples)``.
    discard
        Leading samples left out of the fit (transient).
    period
        Sampling period T in s (the minimal period of the system).
    """

    rates: np.ndarray
    times: np.ndarray
    log_norm: np.ndarray
    discard: int
    period: float

    @property
    def rate(self) -> np.ndarray:
        """Mean fitted growth rate over the initial conditions, 1/s, shape ``batch``."""
        return np.mean(self.rates, axis=-1)

    @property
    def spread(self) -> np.ndarray:
        """Largest minus smallest fitted rate over the initial conditions, 1/s."""
        return np.ptp(self.rates, axis=-1)

    @property
    def intercept(self) -> np.ndarray:
        """Fitted :math:`\\ln\\|\\eta\\|` at t = 0 per initial condition (for plotting the line)."""
        tt = self.times[self.discard:]
        ln = self.log_norm[..., self.discard:]
        return np.mean(ln, axis=-1) - self.rates * np.mean(tt)


def growth_rate(
    system: PeriodicSystem,
    revolutions: float | None = None,
    *,
    periods: int = 5,
    discard: int = 1,
    seed: int | None = 0,
    n_initial: int = 3,
    rtol: float = 1e-8,
    atol: float | None = None,
    method: str = "dop853",
) -> GrowthRate:
    r"""Exponential growth rate of free responses from random initial states.

    The scaled initial states are standard normal
    (``np.random.default_rng(seed)``); all ``n_initial`` of them (and every
    batch entry) are integrated as one ODE.  The norm is sampled at
    :math:`kT_{min}`, :math:`k = 0..` ``periods``, and the slope of
    :math:`\ln\|\eta\|` is fitted by least squares on :math:`k \ge` ``discard``.

    Parameters
    ----------
    system
        Periodic system (any batch shape).
    revolutions
        Duration in revolutions; if given it sets ``periods`` to the number of
        minimal periods it spans (rounded up).
    periods
        Number of minimal periods simulated (>= ``discard + 2``).
    discard
        Transient samples dropped before the fit (>= 0).
    seed, n_initial
        Random initial conditions.
    rtol, atol, method
        As in :func:`simulate` (``atol`` default ``1e-6 * rtol``).

    Returns
    -------
    GrowthRate
    """
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem")
    discard = check_int("discard", discard, 0, 10**5)
    n_initial = check_int("n_initial", n_initial, 1, 1000)
    t_min = system.with_minimal_period().period
    if revolutions is not None:
        revolutions = check_positive("revolutions", revolutions, "revolutions")
        periods = int(math.ceil(revolutions * float(system.revolution_period) / t_min - 1e-9))
    periods = check_int("periods", periods, discard + 2, 10**6)
    rtol = check_positive("rtol", rtol)
    atol = 1e-6 * rtol if atol is None else check_positive("atol", atol)
    check_choice("method", method, _METHODS)
    batch, N = system.batch_shape, system.state_size
    rng = np.random.default_rng(seed)
    Y0 = rng.standard_normal(batch + (N, n_initial)).reshape(-1, N, n_initial)
    # renormalise 4 times per period: growth or decay between renormalisations stays below
    # e^(sigma T / 4), so the absolute tolerance never swamps a decaying solution
    sub = 4
    fine = np.arange(periods * sub + 1) * (t_min / sub)
    states, logs = _integrate(system, Y0, fine, rtol, atol, method)
    with np.errstate(divide="ignore"):
        ln = (logs + np.log(np.linalg.norm(states, axis=2)))[::sub]  # (nt, P, k)
    times = fine[::sub]
    ln = np.moveaxis(ln, 0, -1)  # (P, k, nt)
    tt = times[discard:]
    y = ln[..., discard:]
    tc = tt - tt.mean()
    rates = np.sum((y - y.mean(axis=-1, keepdims=True)) * tc, axis=-1) / np.sum(tc * tc)
    return GrowthRate(
        rates=rates.reshape(batch + (n_initial,)),
        times=times,
        log_norm=ln.reshape(batch + (n_initial, times.size)),
        discard=discard,
        period=t_min,
    )
