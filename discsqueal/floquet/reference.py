r"""Independent reference monodromy: an adaptive Runge-Kutta integration (DOP853).

The fundamental matrix of :math:`\dot\eta = A(t)\,\eta`, :math:`\eta(0) = I`, is
integrated over the minimal period with :func:`scipy.integrate.solve_ivp`
(Dormand-Prince 8(5,3), ``rtol`` relative, ``atol = 1e-3 rtol`` absolute
tolerance), and the revolution monodromy is its p-th power.  This shares no
code with the step propagators of :mod:`.integrators` (no matrix
exponential, no fixed step), so it is the converged reference that the error
estimates of :func:`~discsqueal.floquet.result.floquet_analysis` are checked
against (``benchmarks/floquet_error_estimates.py``).  It is slow (about
:math:`10^5` steps per second of a doublet at 3e4 rad/s) and resolves only
the multipliers within about 1e-12 of the largest: it is an oracle, not a solver.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import ParameterError, check_positive
from ..reduced.periodic import PeriodicSystem, PiecewiseSystem, fourier_from_samples
from .monodromy import Monodromy, minimal_period
from .expm import normalise

__all__ = ["reference_monodromy"]


def _trig_state(system: PeriodicSystem) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``A(t) = A0 + sum_h Ac_h cos(h w t) + As_h sin(h w t)`` as real arrays (exact for every state form).

    The state matrix is sampled at enough points for its highest harmonic
    (``C^2`` in the second-order forms doubles the harmonics of the system).
    """
    hmax = int(np.max(system.harmonics))
    hA = hmax if system.form == "exact" else 2 * hmax
    ns = 2 * hA + 1
    t = np.arange(ns) * (system.period / ns)
    h, Pc, Ps = fourier_from_samples(system.state_matrix(t, system.form))
    pos = h > 0
    return Pc[..., 0, :, :], Pc[..., pos, :, :], Ps[..., pos, :, :], h[pos] * system.omega0


def reference_monodromy(system: PeriodicSystem | PiecewiseSystem, rtol: float = 1e-12) -> Monodromy:
    r"""Revolution monodromy of one (unbatched) system by DOP853 at relative tolerance ``rtol``.

    Parameters
    ----------
    system
        Unbatched :class:`~discsqueal.reduced.periodic.PeriodicSystem` or
        :class:`~discsqueal.reduced.periodic.PiecewiseSystem` (integrated
        segment by segment, restarting at every jump).
    rtol
        Relative tolerance of :func:`scipy.integrate.solve_ivp`, in [1e-14, 1e-3].

    Returns
    -------
    Monodromy
        Over the minimal period with ``power`` p, ``method="dop853"``.
    """
    if not isinstance(system, (PeriodicSystem, PiecewiseSystem)) or system.batch_shape != ():
        raise ParameterError("system", getattr(system, "batch_shape", None), "", "one unbatched periodic system")
    rtol = check_positive("rtol", rtol, "")
    if not 1e-14 <= rtol <= 1e-3:
        raise ParameterError("rtol", rtol, "", "[1e-14, 1e-3]")
    sys_min, power, _ = minimal_period(system, 1)
    N = sys_min.state_size
    Y = np.eye(N)
    if isinstance(sys_min, PiecewiseSystem):
        pieces = [(t0, t0 + d, sys_min.state_matrix(np.array([t0 + 0.5 * d]))[0])
                  for t0, d in zip(sys_min.starts, sys_min.durations)]
        for a, b, A in pieces:
            sol = solve_ivp(lambda t, y, A=A: (A @ y.reshape(N, N)).ravel(), (a, b), Y.ravel(),
                            method="DOP853", rtol=rtol, atol=rtol * 1e-3)
            Y = sol.y[:, -1].reshape(N, N)
    else:
        A0, Ac, As, w = _trig_state(sys_min)

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            c, s = np.cos(w * t), np.sin(w * t)
            A = A0 + np.tensordot(c, Ac, 1) + np.tensordot(s, As, 1)
            return (A @ y.reshape(N, N)).ravel()

        sol = solve_ivp(rhs, (0.0, sys_min.period), Y.ravel(), method="DOP853", rtol=rtol, atol=rtol * 1e-3)
        Y = sol.y[:, -1].reshape(N, N)
    M, ls = normalise(Y)
    return Monodromy(M, np.asarray(ls), float(sys_min.period), 0, "dop853", "left", system.form, power)
