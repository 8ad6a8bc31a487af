r"""Floquet multipliers and exponents: :func:`floquet_analysis` and its result.

With the revolution monodromy :math:`\Phi(T)` the multipliers are its
eigenvalues :math:`\rho_i` and the Floquet exponents

.. math::

    \lambda_i = \frac{\ln|\rho_i|}{T} + i\,\frac{\arg\rho_i + 2\pi k_i}{T},

with the integer :math:`k_i` putting :math:`\operatorname{Im}\lambda_i`
nearest the system's ``reference_frequency`` (the vibration frequency, so that
:math:`\lambda` reads like an eigenvalue of the frozen system).  The point is
unstable when the Floquet exponent :math:`\max_i\operatorname{Re}\lambda_i`
is positive.  Logs are taken of the eigenvalues of the *normalised* monodromy
plus its log scale, so they never overflow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..reduced.periodic import PeriodicSystem
from .monodromy import Monodromy, monodromy
from .settings import PAPER_METHOD, ROUNDOFF, FloquetSettings

__all__ = ["VERDICTS", "FloquetResult", "floquet_analysis", "log_multipliers", "roundoff_threshold", "verdict"]

#: The verdicts: the three of a resolved exponent, in order of danger, and
#: ``"unresolved"`` for a non-finite exponent (never a confident verdict).
VERDICTS: tuple[str, ...] = ("stable", "marginal", "unstable", "unresolved")


def verdict(exponent: Any, error: Any = None, threshold: Any = 0.0) -> Any:
    r"""``"unstable"``, ``"stable"`` or ``"marginal"``: the one verdict of the package.

    .. math::

        \text{unstable if } \sigma > \tau,\quad \text{stable if } \sigma < -\tau,
        \quad \text{marginal otherwise},\qquad \tau = \max(\text{threshold}, \text{error})

    Parameters
    ----------
    exponent
        Largest Floquet exponent(s) sigma in 1/s (scalar or array).
    error
        Estimated error of the exponent in 1/s (NaN or None: not estimated).
    threshold
        Round-off level in 1/s (:func:`roundoff_threshold`).

    Returns
    -------
    str or numpy array of str
        A non-finite exponent is ``"unresolved"``.
    """
    x = np.asarray(exponent, float)
    err = np.zeros_like(x) if error is None else np.nan_to_num(np.asarray(error, float), nan=0.0, posinf=np.inf)
    tol = np.maximum(np.asarray(threshold, float), err)
    out = np.where(x > tol, "unstable", np.where(x < -tol, "stable", "marginal"))
    out = np.where(np.isfinite(x), out, "unresolved")
    return str(out) if out.ndim == 0 else out


def roundoff_threshold(system: PeriodicSystem) -> np.ndarray:
    r"""Round-off level of the exponent, :math:`10^{-9}\max(\omega_{ref}, 2\pi/T)` in 1/s, shape ``batch``."""
    ref = np.abs(np.asarray(system.reference_frequency, float))
    return ROUNDOFF * np.maximum(ref, 2.0 * math.pi / float(system.revolution_period))


def log_multipliers(m: Monodromy) -> np.ndarray:
    r"""Principal logs of the revolution multipliers of ``m``, shape ``batch + (N,)``.

    :math:`\ln\rho = \ln\mu + \ell` for the eigenvalues :math:`\mu` of the
    normalised matrix, times ``power`` for a minimal-period monodromy, with
    the imaginary part wrapped to :math:`(-\pi, \pi]`.  Sorted by decreasing
    real part (least stable first).
    """
    mu = np.linalg.eigvals(m.matrix)
    with np.errstate(divide="ignore"):
        lm = np.log(mu.astype(complex)) + np.asarray(m.log_scale)[..., None]
    if m.power != 1:
        arg = np.angle(np.exp(1j * (m.power * lm.imag)))
        lm = m.power * lm.real + 1j * arg
    order = np.argsort(-lm.real, axis=-1, kind="stable")
    return np.take_along_axis(lm, order, axis=-1)


@dataclass(frozen=True, eq=False)
class FloquetResult:
    r"""Floquet multipliers and exponents of a batch of periodic systems.

    Attributes
    ----------
    log_multipliers
        Complex, shape ``batch + (N,)``: principal :math:`\ln\rho_i` of the
        revolution-period multipliers, least stable first; finite even where
        :math:`\rho_i` overflows.  Multipliers far below the largest (ratio
        under about 1e-16, i.e. roughly 37/T 1/s apart for a non-normal
        monodromy) are not resolved by the eigenvalues of one product; the
        least stable ones, which decide stability, always are.
    period
        Revolution period T in s.
    steps
        Steps per revolution actually used (``power`` x steps per integrated
        period).
    method
        Integrator name.
    reference_frequency
        rad/s, shape ``batch`` or scalar: where the exponents' imaginary
        parts are resolved.
    error_estimate
        Shape ``batch``, 1/s: step-halving estimate of the discretisation
        error of :attr:`floquet_exponent`,
        :math:`|x(k)-x(k/2)|/(2^p-1)` with p the method's order; ``None``
        when not requested.  For ``piecewise``/``left`` p = 1 (the order of
        the matrix), while the multipliers converge at order 2 (the leading
        error is a commutator with the monodromy), so the estimate is then
        conservative by about 3.
    sample, form, power
        As in :class:`~discsqueal.floquet.monodromy.Monodromy`.
    order
        Convergence order p of the integrator.
    threshold
        Round-off level of the exponent in 1/s, shape ``batch``
        (:func:`roundoff_threshold`).

    Derived attributes are :attr:`multipliers`, :attr:`spectral_radius`,
    :attr:`log_spectral_radius`, :attr:`exponents`, :attr:`floquet_exponent`,
    :attr:`damping_ratio`, :attr:`verdict` and the masks :attr:`stable`,
    :attr:`marginal`, :attr:`unstable`.
    """

    log_multipliers: np.ndarray
    period: float
    steps: int
    method: str
    reference_frequency: np.ndarray | float = 0.0
    error_estimate: np.ndarray | None = None
    sample: str = "left"
    form: str = "exact"
    power: int = 1
    order: int = 1
    threshold: np.ndarray | float = 0.0

    @cached_property
    def multipliers(self) -> np.ndarray:
        r"""Complex :math:`\rho_i`, shape ``batch + (N,)``; complex inf on overflow."""
        lm = self.log_multipliers
        with np.errstate(over="ignore", invalid="ignore"):
            r = np.exp(lm.real)
            rho = r * np.cos(lm.imag) + 1j * r * np.sin(lm.imag)
        return np.where(np.isinf(r), complex(np.inf, 0.0), rho)

    @cached_property
    def log_spectral_radius(self) -> np.ndarray:
        r""":math:`\ln\max_i|\rho_i|`, shape ``batch`` (always finite)."""
        return np.max(self.log_multipliers.real, axis=-1)

    @cached_property
    def spectral_radius(self) -> np.ndarray:
        r""":math:`\max_i|\rho_i|`, shape ``batch``; inf on overflow."""
        with np.errstate(over="ignore"):
            return np.exp(self.log_spectral_radius)

    @cached_property
    def exponents(self) -> np.ndarray:
        r"""Floquet exponents :math:`\lambda_i` in 1/s, shape ``batch + (N,)``.

        Real part :math:`\ln|\rho_i|/T`; imaginary part
        :math:`(\arg\rho_i + 2\pi k_i)/T` nearest ``reference_frequency``.
        """
        T = self.period
        lm = self.log_multipliers
        ref = np.asarray(self.reference_frequency, dtype=float)[..., None]
        k = np.round((ref * T - lm.imag) / (2.0 * math.pi))
        # a multiplier that underflowed to 0 has log -inf: keep its real part, zero its phase
        im = np.where(np.isfinite(lm.real), lm.imag + 2.0 * math.pi * k, 0.0)
        return lm.real / T + 1j * (im / T)

    @cached_property
    def floquet_exponent(self) -> np.ndarray:
        r""":math:`\max_i\operatorname{Re}\lambda_i` in 1/s, shape ``batch``: > 0 is unstable."""
        return self.log_spectral_radius / self.period

    @cached_property
    def damping_ratio(self) -> np.ndarray:
        r"""Equivalent damping ratio :math:`-\operatorname{Re}\lambda/|\lambda|` of the least stable exponent."""
        lam = self.exponents[..., 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            return -lam.real / np.abs(lam)

    @cached_property
    def verdict(self) -> Any:
        """:func:`verdict` of :attr:`floquet_exponent` with its error estimate and round-off threshold."""
        return verdict(self.floquet_exponent, self.error_estimate, self.threshold)

    @cached_property
    def stable(self) -> np.ndarray:
        """``verdict == "stable"``, shape ``batch``."""
        return np.asarray(self.verdict) == "stable"

    @cached_property
    def unstable(self) -> np.ndarray:
        """``verdict == "unstable"``, shape ``batch``."""
        return np.asarray(self.verdict) == "unstable"

    @cached_property
    def marginal(self) -> np.ndarray:
        """``verdict == "marginal"``: the exponent is within its error (or round-off) of zero."""
        return np.asarray(self.verdict) == "marginal"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict; complex arrays as nested ``[re, im]`` pairs."""
        def pairs(z: np.ndarray) -> list:
            return np.stack([z.real, z.imag], axis=-1).tolist()

        err = None if self.error_estimate is None else np.asarray(self.error_estimate).tolist()
        return {
            "period": self.period,
            "steps": self.steps,
            "method": self.method,
            "sample": self.sample,
            "form": self.form,
            "power": self.power,
            "multipliers": pairs(self.multipliers),
            "log_multipliers": pairs(self.log_multipliers),
            "exponents": pairs(self.exponents),
            "floquet_exponent": np.asarray(self.floquet_exponent).tolist(),
            "damping_ratio": np.asarray(self.damping_ratio).tolist(),
            "error_estimate": err,
            "verdict": np.asarray(self.verdict).tolist(),
        }


def floquet_analysis(
    system: PeriodicSystem,
    settings: FloquetSettings = PAPER_METHOD,
    *,
    error_estimate: bool = False,
) -> FloquetResult:
    r"""Floquet multipliers and exponents of ``system`` over one revolution.

    Parameters
    ----------
    system
        Batched :class:`~discsqueal.reduced.periodic.PeriodicSystem` (its state
        form travels with it).
    settings
        :class:`~discsqueal.floquet.settings.FloquetSettings`, handed over whole.
    error_estimate
        Also integrate with about half the steps and return the Richardson
        estimate :math:`|x(k)-x(k')|/((k/k')^p-1)` (k' = round(k/2)) of the
        error of the Floquet exponent x (NaN when k = 1).

    Returns
    -------
    FloquetResult
    """
    if not isinstance(settings, FloquetSettings):
        raise ParameterError("settings", type(settings).__name__, "", "a FloquetSettings (discsqueal.floquet.FloquetSettings)")
    m = monodromy(system, settings)
    res = _result(m, system)
    if not error_estimate:
        return res
    half = settings.with_(steps=max(1, round(settings.steps / 2)))
    m2 = monodromy(system, half)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = m.steps / m2.steps
        x2 = _result(m2, system).floquet_exponent
        # the multipliers of the piecewise product are second-order accurate even with
        # left points (left- and midpoint products are similar matrices), so p = 2 there
        p = 2 if m.method == "piecewise" else m.order
        est = np.abs(res.floquet_exponent - x2) / (r**p - 1.0)
    if m.steps == m2.steps:
        est = np.full(np.shape(res.floquet_exponent), np.nan)
    return _result(m, system, est, res.log_multipliers)


def _result(
    m: Monodromy,
    system: PeriodicSystem,
    est: np.ndarray | None = None,
    lm: np.ndarray | None = None,
) -> FloquetResult:
    return FloquetResult(
        log_multipliers=log_multipliers(m) if lm is None else lm,
        period=m.revolution_period,
        steps=m.steps * m.power,
        method=m.method,
        reference_frequency=system.reference_frequency,
        error_estimate=est,
        sample=m.sample,
        form=m.form,
        power=m.power,
        order=m.order,
        threshold=roundoff_threshold(system),
    )
