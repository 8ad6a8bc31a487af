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
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..reduced.periodic import PeriodicSystem, PiecewiseSystem
from .monodromy import Monodromy, minimal_period, monodromy, step_propagators
from .settings import ORDER_SLACK, PAPER_METHOD, RESOLUTION, ROUNDOFF, SPECTRUM_RTOL, FloquetSettings

__all__ = ["VERDICTS", "FloquetResult", "floquet_analysis", "hill_unresolved", "log_multipliers", "resolution",
           "roundoff_threshold", "verdict"]

#: Absolute floor of the error estimate, times the reference frequency (round-off of the exponent).
NOISE = 1e-14
#: Safety factor of the Richardson estimate and tolerance of the consistency check.
SAFETY, CONSISTENCY = 2.0, 0.35
#: The off-ladder level of the consistency check: steps times 2^(-3/8).
OFF_LADDER = 2.0 ** -0.375
#: Hill's method: an entry whose error estimate at K exceeds its tolerance (``max(1e-6 |exponent|,
#: absolute)``, :data:`HILL_ABSOLUTE`) by more than this factor is recomputed at 4K instead of 2K (within ``max_harmonics``).
#: The FE doublet of a perturbed disc (harmonics of the revolution up to 46) was off by 14 1/s and
#: 0.3 1/s at K = 12, 4e5 and 1e4 times its tolerance, and needed K = 48; K = 24 only cost time.
HILL_JUMP = 1e4
#: Hill's method: the absolute part of an entry's tolerance, ``max(1e-6 |exponent|, HILL_ABSOLUTE max(omega_ref,
#: 2 pi / T))``, 100 times the method's own noise floor (:data:`discsqueal.floquet.hill.NOISE`), not the time
#: steppers' round-off threshold (1e-9): at that level the 41 x 41 n = 4 map kept 33 points 2e-5 1/s off DOP853
#: (2.2e-4 relative at -0.105 1/s, the K = 12 truncation, its estimate exact); K = 24 resolves them.
HILL_ABSOLUTE = 1e-12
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
        A non-finite exponent, or an infinite error (the estimate found the
        steps unable to resolve the exponent), is ``"unresolved"``.
    """
    x = np.asarray(exponent, float)
    err = np.zeros_like(x) if error is None else np.nan_to_num(np.asarray(error, float), nan=0.0, posinf=np.inf)
    tol = np.maximum(np.asarray(threshold, float), err)
    out = np.where(x > tol, "unstable", np.where(x < -tol, "stable", "marginal"))
    out = np.where(np.isfinite(x) & np.isfinite(err), out, "unresolved")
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
    mat = np.where(np.isfinite(m.matrix), m.matrix, 0.0)
    mu = np.linalg.eigvals(mat)
    mu = np.where(np.all(np.isfinite(m.matrix), axis=(-2, -1))[..., None], mu, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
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
        Shape ``batch``, 1/s: estimate of the discretisation error of
        :attr:`floquet_exponent` (see :func:`floquet_analysis`), ``inf`` where
        the steps do not resolve it (verdict ``"unresolved"``), ``None`` when
        not requested.
    sample, form, power
        As in :class:`~discsqueal.floquet.monodromy.Monodromy`.
    order
        Convergence order p of the integrator.
    threshold
        Round-off level of the exponent in 1/s, shape ``batch``
        (:func:`roundoff_threshold`).
    exponent_errors
        Shape ``batch + (N,)``, 1/s: first-order round-off bound of each
        exponent from the conditioning of its multiplier (one product:
        :math:`\epsilon\|M\|\kappa_j/(|\rho_j|T)`; full spectrum: the
        bound of :class:`~discsqueal.floquet.shooting.ProductEigen`); the
        leading exponent's :attr:`error_estimate` is added to entry 0.
    resolved
        Bool, shape ``batch + (N,)``: exponent j is right to
        ``max(1e-6 |Re lambda_j|, threshold)`` by :attr:`exponent_errors`
        (and entry 0 by a finite :attr:`error_estimate`).  With one product
        the multipliers far below the largest are unresolved; use
        ``FloquetSettings(spectrum="full")`` for all of them.
    steps_used
        Shape ``batch``: steps per revolution behind each entry (above
        ``steps`` where ``max_steps`` let the estimate raise them; 0 for an
        entry of ``method="hill"`` that Hill's method resolved).
    harmonics_used
        ``hill`` only, shape ``batch``: Hill truncation K behind each entry
        (0: the transformed system is constant, exact; -1: the entry fell back
        to time stepping, see :data:`~discsqueal.floquet.settings.HILL_FALLBACK`).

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
    exponent_errors: np.ndarray | None = None
    resolved: np.ndarray | None = None
    steps_used: np.ndarray | None = None
    harmonics_used: np.ndarray | None = None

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
        r"""Equivalent damping ratio :math:`-\operatorname{Re}\lambda/|\lambda|` of the least stable exponent.

        The exponents of a conjugate pair of multipliers have one real part, and their imaginary parts,
        each resolved towards :attr:`reference_frequency` modulo :math:`2\pi/T`, differ by up to
        :math:`2\pi/T`; which of them sorted first was round-off's choice (one study sample's damping
        ratio moved by 1.9e-5 between two runs).  Among the exponents whose real part ties with the
        largest (to 1e-10 of :math:`|\lambda| T`, the round-off of an eigenvalue of that size: a complex
        eigensolver's conjugate pairs differ there), the one whose multiplier has the largest phase is taken.
        """
        lam = self.exponents
        lm = self.log_multipliers
        re = lm.real
        top = np.max(re, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", over="ignore"):
            scale = np.max(np.abs(lam), axis=-1, keepdims=True) * self.period
            tied = re >= top - 1e-10 * np.where(np.isfinite(scale), scale, 0.0)
        i = np.argmax(np.where(tied, lm.imag, -np.inf), axis=-1)
        lead = np.take_along_axis(lam, i[..., None], axis=-1)[..., 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            return -lead.real / np.abs(lead)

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

        def plain(a: Any) -> Any:
            return None if a is None else np.where(np.isfinite(np.asarray(a, float)), a, None).tolist() \
                if np.asarray(a).dtype.kind == "f" else np.asarray(a).tolist()

        err = plain(self.error_estimate)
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
            "exponent_errors": plain(self.exponent_errors),
            "resolved": plain(self.resolved),
            "steps_used": plain(self.steps_used),
            **({} if self.harmonics_used is None else {"harmonics_used": plain(self.harmonics_used)}),
            "verdict": np.asarray(self.verdict).tolist(),
        }

    def to_xarray(self, dims: tuple[str, ...] | None = None) -> Any:
        """``xarray.Dataset`` of the result (netCDF-ready: real arrays, int8 flags, no None).

        ``dims`` names the batch dimensions (default ``batch_0``, ...); the
        exponents carry one more dimension, ``floquet_mode``.
        """
        import xarray as xr

        b = np.shape(self.floquet_exponent)
        dims = tuple(dims) if dims is not None else tuple(f"batch_{i}" for i in range(len(b)))
        if len(dims) != len(b):
            raise ParameterError("dims", dims, "", f"{len(b)} names")
        dm = dims + ("floquet_mode",)
        lam = self.exponents
        data = {
            "floquet_exponent": (dims, np.asarray(self.floquet_exponent, float), {"units": "1/s"}),
            "exponent_real": (dm, lam.real, {"units": "1/s"}),
            "exponent_imag": (dm, lam.imag, {"units": "rad/s"}),
            "threshold": (dims, np.broadcast_to(np.asarray(self.threshold, float), b), {"units": "1/s"}),
            "verdict_code": (dims, np.vectorize(VERDICTS.index)(np.asarray(self.verdict)).astype("i1"),
                             {"flag_meanings": " ".join(VERDICTS), "flag_values": list(range(len(VERDICTS)))}),
        }
        if self.error_estimate is not None:
            data["exponent_error"] = (dims, np.asarray(self.error_estimate, float),
                                      {"units": "1/s", "long_name": "discretisation error estimate (inf: unresolved)"})
        if self.exponent_errors is not None:
            data["exponent_errors"] = (dm, np.asarray(self.exponent_errors, float), {"units": "1/s"})
        if self.resolved is not None:
            data["resolved"] = (dm, np.asarray(self.resolved).astype("i1"))
        if self.steps_used is not None:
            data["steps_used"] = (dims, np.asarray(self.steps_used, "i8"))
        if self.harmonics_used is not None:
            data["harmonics_used"] = (dims, np.asarray(self.harmonics_used, "i8"),
                                      {"long_name": "Hill harmonics K (0: exact, constant; -1: time-stepping fallback)"})
        attrs = {"period_s": self.period, "steps": self.steps, "method": self.method, "sample": self.sample,
                 "form": self.form, "power": self.power}
        return xr.Dataset(data, attrs=attrs)


def resolution(system: PeriodicSystem | PiecewiseSystem, settings: FloquetSettings) -> np.ndarray:
    r""":math:`\max_t\rho(A(t))\,h` per batch entry: the fast rotation per step (rad).

    :math:`\rho` is the spectral radius of the state matrix at 16 times over
    the minimal period, h the step.  ``magnus6`` is refused above
    :data:`~discsqueal.floquet.settings.RESOLUTION` (8).
    """
    sys_min, _, k = minimal_period(system, settings.steps)
    t = np.linspace(0.0, sys_min.period, 16, endpoint=False)
    A = sys_min.state_matrix(t)
    ok = np.all(np.isfinite(A), axis=(-2, -1))
    rho = np.max(np.where(ok, np.max(np.abs(np.linalg.eigvals(np.where(ok[..., None, None], A, 0.0))), axis=-1),
                          np.inf), axis=-1)
    return rho * sys_min.period / k


def floquet_analysis(
    system: PeriodicSystem | PiecewiseSystem,
    settings: FloquetSettings = PAPER_METHOD,
    *,
    error_estimate: bool = False,
) -> FloquetResult:
    r"""Floquet multipliers and exponents of ``system`` over one revolution.

    Parameters
    ----------
    system
        Batched :class:`~discsqueal.reduced.periodic.PeriodicSystem` (its state
        form travels with it), or a
        :class:`~discsqueal.reduced.periodic.PiecewiseSystem`, integrated
        exactly (one matrix exponential per segment) whatever ``settings.method``.
    settings
        :class:`~discsqueal.floquet.settings.FloquetSettings`, handed over whole
        (``spectrum="full"``: every exponent by multiple shooting).
    error_estimate
        Also estimate the discretisation error x(k) - x(inf) of the Floquet
        exponent x at k steps (see Notes).

    Returns
    -------
    FloquetResult

    Raises
    ------
    ParameterError
        ``magnus6`` with steps that leave :math:`\rho h` above 8 for some
        entry (:func:`resolution`), unless ``max_steps`` allows enough steps
        (then they are raised).

    Notes
    -----
    The estimate integrates four more times, at k/2, k/4 and
    :math:`k' = 2^{-3/8}k` steps (cost 2.5 x).  With
    :math:`d_1 = x(k/2)-x(k)`, :math:`d_2 = x(k/4)-x(k/2)` and the method's
    order p (2 for ``piecewise``: its multipliers are second-order accurate
    with left points too; 4, 6, 4):

    1. observed order: :math:`q = d_2/d_1` must lie in
       :math:`[2^{p-1/2}, 2^{p+s}]` (s = 1, 2 for ``magnus6``), which gives
       :math:`p_{obs} = \log_2 q`;
    2. consistency: x(k') must match the prediction
       :math:`x(k) + d_1 (r'^{p_{obs}}-1)/(2^{p_{obs}}-1)` within 35 % of the
       predicted difference (k' is off the halving ladder, so a step
       resonance :math:`(\omega_a+\omega_b)h \approx 2\pi m` that biases the
       whole ladder k, k/2, k/4 alike is exposed);
    3. estimate :math:`2|d_1|/(2^{\min(p_{obs},p+1)}-1) + 2|x(k') -
       \text{prediction}| + 10^{-14}\omega_{ref}`.

    An entry failing 1 or 2 is ``inf`` (verdict ``"unresolved"``), or is
    recomputed with doubled steps while ``settings.max_steps`` allows.
    Measured on the paper's doublet (n = 1..7, both readings presets, stable,
    unstable and near-boundary points, 720 to 46080 steps) against
    references converged to 1e-12 (docs/model.md, ``benchmarks/floquet_error_estimates.py``).
    """
    if not isinstance(settings, FloquetSettings):
        raise ParameterError("settings", type(settings).__name__, "", "a FloquetSettings (discsqueal.floquet.FloquetSettings)")
    if isinstance(system, PiecewiseSystem):
        return _piecewise_analysis(system, settings, error_estimate)
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem or PiecewiseSystem")
    if settings.method == "hill":
        return _hill_analysis(system, settings, error_estimate)
    settings = _resolved_settings(system, settings)
    res = _analyse(system, settings)
    if not error_estimate:
        return res
    est = _estimate(system, settings, res.floquet_exponent)
    lm = res.log_multipliers
    steps = np.full(np.shape(est), settings.steps)
    k = settings.steps
    while settings.max_steps and 2 * k <= settings.max_steps and np.any(~np.isfinite(est)):
        k *= 2
        bad = np.flatnonzero(~np.isfinite(est.reshape(-1)))
        sub = _flat(system)[bad]
        st = settings.with_(steps=k)
        r2 = _analyse(sub, st)
        e2 = _estimate(sub, st, r2.floquet_exponent)
        lm = lm.reshape((-1, lm.shape[-1])).copy()
        lm[bad] = r2.log_multipliers
        lm = lm.reshape(res.log_multipliers.shape)
        est = est.reshape(-1).copy()
        est[bad] = e2
        est = est.reshape(res.floquet_exponent.shape)
        steps = steps.reshape(-1).copy()
        steps[bad] = k
        steps = steps.reshape(np.shape(est))
        res = replace(res, log_multipliers=lm,
                      exponent_errors=_merge(res.exponent_errors, r2.exponent_errors, bad))
    return _with_estimate(res, est, steps)


def hill_unresolved(exponent: np.ndarray, error: np.ndarray, threshold: Any) -> np.ndarray:
    """Entries whose Hill error estimate exceeds ``max(1e-6 |exponent|, threshold)``."""
    return ~(np.asarray(error) <= np.maximum(SPECTRUM_RTOL * np.abs(exponent), np.asarray(threshold, float)))


def _hill_analysis(system: PeriodicSystem, settings: FloquetSettings, error_estimate: bool, *,
                   fast: bool = True) -> FloquetResult:
    """Hill's method (:mod:`.hill`): harmonics raised and time-stepping fallback where unresolved.

    The K versus K + 4 estimate and the refinement run whether or not the
    caller asked for the estimate: a truncation that does not resolve an
    exponent can be off by more than the exponent itself (a spurious copy
    at -67 1/s for +9 1/s on a ring-hole FE doublet at K = 12), and a
    critical-value scan must never see such a value.  ``error_estimate``
    only decides whether the estimate is reported.  ``fast=False``: the
    dense eigen-decomposition only (:func:`~discsqueal.floquet.hill.hill_exponents`;
    the baseline of ``benchmarks/bench_converged_exponent.py``).
    """
    from .hill import hill_exponents
    from .settings import HILL_FALLBACK

    b = system.batch_shape
    h = hill_exponents(system, settings.harmonics, estimate=True, fast=fast)
    lam, errs = h.exponents, h.errors
    kused = np.full(b, h.harmonics)
    steps = np.zeros(b, int)
    thr = roundoff_threshold(system)
    tol_abs = thr * (HILL_ABSOLUTE / ROUNDOFF)  # Hill's own absolute tolerance
    lm_fb = None
    flat = _flat(system) if len(b) != 1 else system
    n = int(np.prod(b, dtype=int))
    lam, errs, kused, steps = (x.reshape((n,) + x.shape[len(b):]).copy() for x in (lam, errs, kused, steps))
    thr_f = np.broadcast_to(np.asarray(tol_abs, float), b).reshape(n)
    bad = np.flatnonzero(hill_unresolved(lam[:, 0].real, errs[:, 0], thr_f))
    while bad.size and h.harmonics > 0:
        # per entry: K doubled, or quadrupled where the error exceeds its tolerance by more than HILL_JUMP
        # (a K that far off needs more than 2K: the FE doublet of a perturbed disc went 12 -> 24 -> 48)
        ratio = errs[bad, 0] / np.maximum(SPECTRUM_RTOL * np.abs(lam[bad, 0].real), thr_f[bad])
        now = kused[bad]
        nxt = np.where((ratio > HILL_JUMP) & (4 * now <= settings.max_harmonics), 4 * now, 2 * now)
        go = (now > 0) & (nxt <= settings.max_harmonics)
        if not np.any(go):
            break
        stay, todo, nxt = bad[~go], bad[go], nxt[go]
        for K in np.unique(nxt):
            idx = todo[nxt == K]
            h2 = hill_exponents(flat[idx], int(K), fast=fast)
            lam[idx], errs[idx], kused[idx] = h2.exponents, h2.errors, int(K)
        bad = np.sort(np.concatenate([stay, todo[hill_unresolved(lam[todo, 0].real, errs[todo, 0], thr_f[todo])]]))
    if bad.size:
        fb = floquet_analysis(flat[bad], settings.with_(method=HILL_FALLBACK), error_estimate=True)
        lm_fb = fb.log_multipliers
        errs[bad] = fb.exponent_errors
        kused[bad] = -1
        steps[bad] = fb.steps_used
    lam, errs, kused, steps = (x.reshape(b + x.shape[1:]) for x in (lam, errs, kused, steps))
    T = float(system.revolution_period)
    lm = lam * T
    lm = lm.real + 1j * np.angle(np.exp(1j * lm.imag))
    if lm_fb is not None:
        lm = lm.reshape((-1, lm.shape[-1]))
        lm[bad] = lm_fb
        lm = lm.reshape(b + lm.shape[-1:])
    res = FloquetResult(
        log_multipliers=lm, period=T, steps=0, method="hill", reference_frequency=system.reference_frequency,
        sample=settings.sample, form=system.form, power=1, order=0, threshold=thr, harmonics_used=kused,
        steps_used=steps)
    if not error_estimate:
        return res
    est = errs[..., 0]
    return replace(res, error_estimate=est, exponent_errors=errs,
                   resolved=_resolved_mask(res.exponents.real, errs, thr))


def _flat(system: PeriodicSystem) -> PeriodicSystem:
    b = system.batch_shape
    if len(b) == 1:
        return system
    n = int(np.prod(b, dtype=int))
    ref = np.broadcast_to(np.asarray(system.reference_frequency, float), b).reshape(n)
    return replace(system, K_cos=system.K_cos.reshape((n,) + system.K_cos.shape[-3:]),
                   K_sin=system.K_sin.reshape((n,) + system.K_sin.shape[-3:]),
                   C_cos=system.C_cos.reshape((n,) + system.C_cos.shape[-3:]),
                   C_sin=system.C_sin.reshape((n,) + system.C_sin.shape[-3:]), reference_frequency=ref)


def _merge(a: np.ndarray | None, b: np.ndarray | None, idx: np.ndarray) -> np.ndarray | None:
    if a is None or b is None:
        return a
    out = a.reshape((-1, a.shape[-1])).copy()
    out[idx] = b
    return out.reshape(a.shape)


def _resolved_settings(system: PeriodicSystem, settings: FloquetSettings) -> FloquetSettings:
    """Raise the steps of a method with a resolution limit (within ``max_steps``), or refuse."""
    limit = RESOLUTION.get(settings.method, math.inf)
    if not math.isfinite(limit):
        return settings
    rh = float(np.max(resolution(system, settings), initial=0.0))
    if rh <= limit:
        return settings
    need = int(math.ceil(settings.steps * rh / limit))
    if settings.max_steps and need <= settings.max_steps:
        return settings.with_(steps=need)
    raise ParameterError(
        "steps", settings.steps, "",
        f">= {need} steps per revolution for {settings.method} on this system (|A| h <= {limit:g} per step; "
        f"|A| h = {rh:.3g} now), or a max_steps that allows them, or magnus4",
    )


def _analyse(system: PeriodicSystem, settings: FloquetSettings) -> FloquetResult:
    if settings.spectrum == "full":
        return _full(system, settings)
    m = monodromy(system, settings)
    return _result(m, system)


def _x(system: PeriodicSystem, settings: FloquetSettings, steps: int) -> tuple[np.ndarray, int]:
    st = settings.with_(steps=max(1, steps), spectrum="leading")
    m = monodromy(system, st)
    return _result(m, system).floquet_exponent, m.steps


def _estimate(system: PeriodicSystem, settings: FloquetSettings, x0: np.ndarray) -> np.ndarray:
    """The checked Richardson estimate of the Notes of :func:`floquet_analysis`, shape ``batch``."""
    _, power, k0 = minimal_period(system, settings.steps) if settings.over == "minimal" else (None, 1, settings.steps)
    per = settings.steps / k0  # revolution steps per integrated step count
    levels = {"half": round(k0 / 2), "quarter": round(k0 / 4), "off": round(k0 * OFF_LADDER)}
    if min(levels.values()) < 1 or len({k0, *levels.values()}) < 4:
        return np.full(np.shape(x0), math.inf)
    xs, ks = {}, {}
    for name, k in levels.items():
        xs[name], ks[name] = _x(system, settings, int(round(k * per)))
    p = 2 if settings.method == "piecewise" else _order(settings)
    slack = ORDER_SLACK.get(settings.method, 1.0)
    r2, r4, r3 = k0 / ks["half"], k0 / ks["quarter"], k0 / ks["off"]
    scale = np.maximum(np.abs(np.asarray(system.reference_frequency, float)), 2.0 * math.pi / float(system.revolution_period))
    floor = NOISE * scale
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        d1 = xs["half"] - x0
        d2 = xs["quarter"] - xs["half"]
        q = d2 / d1
        qth = r2**p * ((r4 / r2) ** p - 1.0) / (r2**p - 1.0)
        order_ok = (q > 0) & (q / qth >= 2.0**-0.5) & (q / qth <= 2.0**slack)
        pobs = np.where(order_ok, np.log(np.where(q > 0, q, 1.0)) / math.log(r4 / r2), p)
        pobs = np.maximum(pobs, 0.5)
        eR = d1 / (r2**pobs - 1.0)
        res = np.abs(xs["off"] - (x0 + eR * (r3**pobs - 1.0)))
        consistent = res <= CONSISTENCY * np.abs(eR * (r3**pobs - 1.0)) + floor
        puse = np.minimum(pobs, p + 1.0)
        est = SAFETY * np.abs(d1) / (r2**puse - 1.0) + 2.0 * res + floor
        tiny = np.maximum(np.abs(d1), np.abs(d2)) <= floor
        est = np.where(tiny, SAFETY * floor + np.abs(d1), np.where(order_ok & consistent, est, math.inf))
    finite = np.isfinite(x0) & np.isfinite(xs["half"]) & np.isfinite(xs["quarter"]) & np.isfinite(xs["off"])
    return np.where(finite, est, math.inf)


def _order(settings: FloquetSettings) -> int:
    from .integrators import ORDERS

    return ORDERS[(settings.method, settings.sample)]


def _with_estimate(res: FloquetResult, est: np.ndarray, steps: np.ndarray) -> FloquetResult:
    errs = res.exponent_errors
    resolved = res.resolved
    if errs is not None:
        errs = errs.copy()
        errs[..., 0] = errs[..., 0] + est
        resolved = _resolved_mask(res.exponents.real, errs, res.threshold)
    return replace(res, error_estimate=est, exponent_errors=errs, resolved=resolved, steps_used=steps)


def _resolved_mask(real: np.ndarray, errs: np.ndarray, threshold: Any) -> np.ndarray:
    thr = np.asarray(threshold, float)[..., None]
    return np.isfinite(real) & (errs <= np.maximum(SPECTRUM_RTOL * np.abs(real), thr))


def _full(system: PeriodicSystem | PiecewiseSystem, settings: FloquetSettings) -> FloquetResult:
    """Every exponent by multiple shooting (:mod:`.shooting`)."""
    from .shooting import group_factors, product_eigen

    E, ls, sys_min, power = step_propagators(system, settings)
    F, lF, per = group_factors(E, ls)
    pe = product_eigen(F, lF, factor_eps=np.finfo(float).eps * per)
    lm = power * pe.log_values.real + 1j * np.angle(np.exp(1j * power * pe.log_values.imag))
    T = power * sys_min.period
    errs = power * pe.log_error / T
    thr = roundoff_threshold(system)
    res = FloquetResult(
        log_multipliers=lm, period=float(system.revolution_period), steps=E.shape[-3] * power,
        method="segments" if isinstance(system, PiecewiseSystem) else settings.method,
        reference_frequency=system.reference_frequency, sample=settings.sample, form=system.form, power=power,
        order=0 if isinstance(system, PiecewiseSystem) else _order(settings), threshold=thr,
        exponent_errors=errs, resolved=None)
    return replace(res, resolved=_resolved_mask(res.exponents.real, errs, thr))


def _piecewise_analysis(system: PiecewiseSystem, settings: FloquetSettings, error_estimate: bool) -> FloquetResult:
    """Exact per-segment product; the error estimate is the round-off seen by halving every segment."""
    res = _full(system, settings) if settings.spectrum == "full" else _result(monodromy(system, settings), system)
    if not error_estimate:
        return res
    halved = replace(system, durations=np.repeat(system.durations / 2.0, 2),
                     K_segments=np.repeat(system.K_segments, 2, axis=-3),
                     C_segments=np.repeat(system.C_segments, 2, axis=-3))
    x2 = _result(monodromy(halved, settings), halved).floquet_exponent
    scale = np.maximum(np.abs(np.asarray(system.reference_frequency, float)), 2.0 * math.pi / float(system.revolution_period))
    floor = NOISE * scale
    est = SAFETY * np.abs(res.floquet_exponent - x2) + floor
    return _with_estimate(res, est, np.full(np.shape(est), res.steps))


def _one_product_errors(m: Monodromy, lm: np.ndarray) -> np.ndarray:
    r"""Round-off bound of each exponent of one product: :math:`c\epsilon\|M\|_F\kappa_j/|\mu_j|` over T."""
    M = np.where(np.isfinite(m.matrix), m.matrix, 0.0)
    mu, V = np.linalg.eig(M)
    try:
        W = np.linalg.inv(V)
        kappa = np.linalg.norm(V, axis=-2) * np.linalg.norm(W, axis=-1)
    except np.linalg.LinAlgError:
        kappa = np.full(mu.shape, np.inf)
    nrm = np.linalg.norm(M, axis=(-2, -1))[..., None]
    n = M.shape[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = (10.0 * n * np.finfo(float).eps * (m.steps + n)) * nrm * kappa / np.abs(mu)
    rel = np.where(np.isfinite(rel), rel, np.inf)
    # match the order of log_multipliers (sorted by decreasing log modulus)
    with np.errstate(divide="ignore"):
        lmu = np.log(np.abs(mu))
    order = np.argsort(-lmu, axis=-1, kind="stable")
    rel = np.take_along_axis(rel, order, axis=-1)
    return m.power * rel / m.revolution_period


def _result(
    m: Monodromy,
    system: PeriodicSystem,
    est: np.ndarray | None = None,
    lm: np.ndarray | None = None,
) -> FloquetResult:
    lm = log_multipliers(m) if lm is None else lm
    errs = _one_product_errors(m, lm)
    thr = roundoff_threshold(system)
    real = lm.real / m.revolution_period
    return FloquetResult(
        log_multipliers=lm,
        period=m.revolution_period,
        steps=m.steps * m.power,
        method=m.method,
        reference_frequency=system.reference_frequency,
        error_estimate=est,
        sample=m.sample,
        form=m.form,
        power=m.power,
        order=m.order,
        threshold=thr,
        exponent_errors=errs,
        resolved=_resolved_mask(real, errs, thr),
    )
