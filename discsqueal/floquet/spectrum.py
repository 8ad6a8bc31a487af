r"""The whole Floquet spectrum of a many-mode system.

:func:`floquet_spectrum` (the default) uses multiple shooting with the
eigenvalues of the product of the shooting factors taken without forming it
(:mod:`.shooting`): every exponent, however far below the largest, with a
round-off bound per exponent and a ``resolved`` flag; multipliers of equal
modulus are separated by their phases.

:func:`floquet_spectrum_qr` is the earlier orthogonal (QR) iteration, kept as
the baseline of ``benchmarks/floquet_spectrum.py``.  The eigen-decomposition of one monodromy product resolves only the
multipliers within about 1e-10 of the largest: over a revolution of 2.1 s, an
N-mode model whose exponents spread over 100 1/s has most of its multipliers
below round-off.  Orthogonal (QR) iteration propagates an orthonormal basis
through the step propagators,

.. math::

    E_i Q_{i} = Q_{i+1} R_i,\qquad
    \sigma_j \approx \frac{1}{PT}\sum_{\text{last } P \text{ periods}}\sum_i \ln|(R_i)_{jj}|,

so that only logarithms are accumulated (as for Lyapunov spectra); repeated
over several periods the basis converges to the Schur vectors of the
monodromy and the sums to the real parts of all Floquet exponents, least
stable first.  A complex-conjugate pair shares one two-dimensional subspace:
its two entries oscillate from period to period but their mean is exact,
which :func:`group_exponents` uses by averaging the columns of a group in pairs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_int
from ..reduced.periodic import PeriodicSystem, PiecewiseSystem
from ..threads import one_blas_thread
from .monodromy import minimal_period, step_propagators, stepper
from .product import tree_product
from .result import roundoff_threshold
from .settings import PAPER_METHOD, SPECTRUM_RTOL, FloquetSettings
from .shooting import group_factors, product_eigen

__all__ = ["FloquetSpectrum", "floquet_spectrum", "floquet_spectrum_qr", "group_errors", "group_exponents",
           "hill_spectrum"]


@dataclass(frozen=True, eq=False)
class FloquetSpectrum:
    r"""Real parts of all Floquet exponents (1/s, descending) and the Floquet modes at t = 0.

    Attributes
    ----------
    exponents
        :math:`\operatorname{Re}\lambda_j` in 1/s, shape ``(N,)``, descending.
    vectors
        Shape ``(N, N)``, column j for exponent j: unit eigenvectors of the
        monodromy (complex) for ``method="shooting"``, Schur vectors for ``"qr"``.
    period
        Period in s the spectrum was computed over (the minimal period).
    periods
        QR-iteration periods (1 for shooting).
    error
        Per-exponent error bound in 1/s: for shooting the first-order
        round-off bound of :class:`~discsqueal.floquet.shooting.ProductEigen`
        (the discretisation error of the integrator is not included); for
        ``"qr"`` the standard error over the averaged periods.
    log_multipliers
        Complex :math:`\ln\rho_j` over ``period`` (shooting only), in the
        order of :attr:`exponents`.
    resolved
        Bool, shape ``(N,)``: ``error <= max(1e-6 |exponent|, threshold)``
        (:data:`~discsqueal.floquet.settings.SPECTRUM_RTOL`, round-off
        threshold of the verdicts); an unresolved exponent is not to be trusted.
    method
        ``"shooting"`` or ``"qr"``.
    segments
        Number of shooting factors M.
    """

    exponents: np.ndarray
    vectors: np.ndarray
    period: float
    periods: int
    error: np.ndarray | None = None
    log_multipliers: np.ndarray | None = None
    resolved: np.ndarray | None = None
    method: str = "qr"
    segments: int = 0

    @property
    def frequencies(self) -> np.ndarray | None:
        """Principal imaginary parts of the exponents, :math:`\arg\rho_j/T` in rad/s (shooting only)."""
        return None if self.log_multipliers is None else self.log_multipliers.imag / self.period

    def to_dict(self) -> dict:
        """JSON-ready dict (complex values as ``[re, im]`` pairs)."""
        lm = self.log_multipliers
        return {
            "method": self.method,
            "period": self.period,
            "segments": self.segments,
            "exponents": np.asarray(self.exponents).tolist(),
            "exponent_errors": None if self.error is None else np.asarray(self.error).tolist(),
            "resolved": None if self.resolved is None else np.asarray(self.resolved).tolist(),
            "log_multipliers": None if lm is None else np.stack([lm.real, lm.imag], -1).tolist(),
        }

    def to_xarray(self):
        """``xarray.Dataset`` over the dimension ``floquet_mode`` (netCDF-ready: no complex, no bool)."""
        import xarray as xr

        d = ("floquet_mode",)
        data = {"exponent": (d, self.exponents, {"units": "1/s", "long_name": "real part of the Floquet exponent"})}
        if self.error is not None:
            data["exponent_error"] = (d, np.asarray(self.error, float), {"units": "1/s", "long_name": "error bound"})
        if self.resolved is not None:
            data["resolved"] = (d, np.asarray(self.resolved).astype("i1"),
                                {"long_name": "1 if the exponent is within its relative accuracy of 1e-6"})
        if self.log_multipliers is not None:
            data["frequency"] = (d, self.log_multipliers.imag / self.period,
                                 {"units": "rad/s", "long_name": "principal imaginary part of the exponent"})
        return xr.Dataset(data, attrs={"method": self.method, "period_s": self.period, "segments": self.segments})

    def participation(self, groups: dict[str, list[int]]) -> tuple[tuple[str, ...], np.ndarray]:
        """Share of each coordinate group in each Floquet mode, rows summing to 1."""
        N = self.vectors.shape[0]
        m = N // 2
        energy = np.abs(self.vectors[:m]) ** 2 + np.abs(self.vectors[m:]) ** 2
        names = tuple(groups)
        P = np.array([energy[list(groups[g])].sum(axis=0) for g in names]).T
        return names, P / P.sum(axis=1, keepdims=True)


def floquet_spectrum(system: PeriodicSystem | PiecewiseSystem, settings: FloquetSettings = PAPER_METHOD, *,
                     periods: int = 1, block: int = 8, atol: float = 0.0) -> FloquetSpectrum:
    r"""All Floquet exponents of one (unbatched) system by multiple shooting (:mod:`.shooting`).

    The step propagators of ``settings`` over the minimal period are grouped
    into as few factors as keep each factor's condition number below
    :data:`~discsqueal.floquet.shooting.FACTOR_COND`; the eigenvalues of their
    product come from the lifted block-cyclic matrix.  Exact for any spread of
    the multipliers up to the discretisation error of the integrator and the
    per-exponent round-off bound :attr:`FloquetSpectrum.error`.

    Parameters
    ----------
    system
        One unbatched periodic or piecewise-constant system.
    settings
        Integrator (a :class:`~discsqueal.reduced.periodic.PiecewiseSystem` is
        integrated exactly per segment).
    periods, block
        Unused (accepted for the QR iteration's signature, see
        :func:`floquet_spectrum_qr`).
    atol
        ``method="hill"`` only: absolute error (1/s) that is good enough
        (:func:`hill_spectrum`).
    """
    if not isinstance(system, (PeriodicSystem, PiecewiseSystem)) or system.batch_shape != ():
        raise ParameterError("system", getattr(system, "batch_shape", None), "", "one unbatched PeriodicSystem")
    if not isinstance(settings, FloquetSettings):
        raise ParameterError("settings", type(settings).__name__, "", "a FloquetSettings")
    with one_blas_thread():  # the lifted eigen-decomposition of a 35-mode FE model: 1610 rows
        if settings.method == "hill" and isinstance(system, PeriodicSystem):
            return hill_spectrum(system, settings, atol=atol)
        return _shooting_spectrum(system, settings)


def _shooting_spectrum(system: PeriodicSystem | PiecewiseSystem, settings: FloquetSettings) -> FloquetSpectrum:
    E, ls, sys_min, _ = step_propagators(system, settings)
    F, lF, per = group_factors(E, ls)
    pe = product_eigen(F, lF, factor_eps=np.finfo(float).eps * per)
    T = sys_min.period
    expo = pe.log_values.real / T
    err = pe.log_error / T
    thr = float(np.asarray(roundoff_threshold(system)))
    resolved = err <= np.maximum(SPECTRUM_RTOL * np.abs(expo), thr)
    return FloquetSpectrum(exponents=expo, vectors=pe.vectors, period=T, periods=1, error=err,
                           log_multipliers=pe.log_values, resolved=resolved, method="shooting", segments=pe.segments)


#: Largest Hill matrix (rows, at K + 4) that :func:`hill_spectrum` raises the harmonics to before it falls
#: back to time stepping (an eigen-decomposition of 600 complex rows takes about a second).
HILL_MAX_SIZE = 600
#: What :func:`hill_spectrum` falls back to: the time-stepping N-mode path (piecewise at ``settings.steps``).
HILL_SPECTRUM_FALLBACK = "piecewise"


def hill_spectrum(system: PeriodicSystem, settings: FloquetSettings, *, atol: float = 0.0) -> FloquetSpectrum:
    r"""All Floquet exponents of one system by Hill's method (:mod:`.hill`), with the K versus K + 4 error.

    The truncation runs through K = 2, 3, 4, 6, 8 and ``settings.harmonics``
    doubled up to ``settings.max_harmonics`` while an exponent is not good enough (error
    above ``max(1e-6 |exponent|, round-off, atol)``; ``resolved`` keeps the
    strict rule without ``atol``) and the Hill matrix at K + 4 has at most
    :data:`HILL_MAX_SIZE` rows.  A far harmonic can couple near-resonant
    copies of two modes, which K versus K + 4 does not see (a 14-mode FE
    model of the five-bolt disc was off by 3e-3 1/s at K = 2..8 with
    estimates of 5e-5): the harmonics beyond the truncation enter the error
    as a resonance-aware bound (first order where resonant, second order
    otherwise, :func:`~discsqueal.floquet.hill.hill_exponents`).  A system whose transformed matrix is
    constant (axisymmetric disc, equal doublet frequencies) is exact at K = 0.
    Otherwise the spectrum is computed by multiple shooting with
    :data:`HILL_SPECTRUM_FALLBACK` at ``settings.steps`` (its ``method``
    then says ``"shooting"``).  ``vectors`` are the Floquet modes at
    t = 0 and ``log_multipliers`` are over the revolution.
    """
    from .hill import EXTRA_HARMONICS, active_fourier, choose_frame, frame_pairs, hill_exponents
    thr = float(np.asarray(roundoff_threshold(system)))
    ns = system.state_size
    pairs = choose_frame(system, frame_pairs(system.labels, system.n_modes))
    K = settings.harmonics
    # smallest first: a perturbed FE model's harmonics are weak, a small K resolves it and keeps many modes
    # within HILL_MAX_SIZE; harmonics beyond the truncation enter the error bound (resonance-aware, .hill)
    ladder = sorted({2, 3, 4, 6, 8} | {K * 2**i for i in range(0, 8) if i == 0 or K * 2**i <= settings.max_harmonics})
    ladder = [k for k in ladder if k <= max(K, settings.max_harmonics)
              and ns * (2 * (k + EXTRA_HARMONICS) + 1) <= HILL_MAX_SIZE]
    if not ladder and _varies(system, pairs):
        # no truncation fits and the transformed system is not constant (K = 0 would be exact): time stepping,
        # without the Fourier data (0.4 s of a 79-mode spectrum)
        return floquet_spectrum(system, settings.with_(method=HILL_SPECTRUM_FALLBACK))
    kh, _, _, _ = active_fourier(system, pairs)
    if int(np.max(np.abs(kh))) == 0:
        ladder = [0]

    def ok(h, tol=0.0):  # noqa: ANN001, ANN202
        return h.errors <= np.maximum(np.maximum(SPECTRUM_RTOL * np.abs(h.exponents.real), thr), tol)

    h = None
    for k in ladder:
        h = hill_exponents(system, k, vectors=True, frame=pairs)
        if h.harmonics == 0 or np.all(ok(h, atol)):
            break
    if h is None or not (h.harmonics == 0 or np.all(ok(h, atol))):
        # today's N-mode path: multiple shooting of the piecewise (k = steps) propagators
        return floquet_spectrum(system, settings.with_(method=HILL_SPECTRUM_FALLBACK))
    T = float(system.revolution_period)
    lm = h.exponents * T
    lm = lm.real + 1j * np.angle(np.exp(1j * lm.imag))
    return FloquetSpectrum(exponents=h.exponents.real, vectors=h.vectors, period=T, periods=1, error=h.errors,
                           log_multipliers=lm, resolved=ok(h), method="hill", segments=2 * h.harmonics + 1)


#: :func:`_varies`: the sample times, as fractions of the revolution (no common period).
VARY_TIMES = (0.0, 0.2763932022500210, 0.6180339887498949)


def _varies(system: PeriodicSystem, pairs: list[tuple[int, int, int]]) -> bool:
    r"""Whether the transformed state matrix certainly has time-varying harmonics above :data:`.hill.DROP_RTOL`
    (so that Hill's K = 0 cannot be exact), from three samples.

    If the harmonics :math:`k \ne 0` have norms summing to at most :math:`\delta\|B_0\|` (what
    :func:`~discsqueal.floquet.hill.active_fourier` drops), any two samples differ by at most
    :math:`2\delta\|B_0\| \le 2\delta\|B(t_1)\|/(1-\delta)`; a larger difference proves the opposite.
    """
    from .hill import DROP_RTOL, transformed_state

    B = transformed_state(system, np.asarray(VARY_TIMES) * float(system.revolution_period), pairs)
    bound = 2.0 * DROP_RTOL * np.linalg.norm(B[..., 0, :, :], axis=(-2, -1)) / (1.0 - DROP_RTOL)
    diff = np.max(np.linalg.norm(B[..., 1:, :, :] - B[..., :1, :, :], axis=(-2, -1)), axis=-1)
    return bool(np.all(diff > bound))  # every entry of a batch


def group_errors(spec: FloquetSpectrum, groups: dict[str, list[int]]) -> dict[str, float]:
    """Error bound (1/s) of each group's exponent of :func:`group_exponents` (NaN without one)."""
    names, P = spec.participation(groups)
    owner = np.argmax(P, axis=1)
    out: dict[str, float] = {}
    for gi, g in enumerate(names):
        cols = np.flatnonzero(owner == gi)
        if cols.size == 0 or spec.error is None or spec.method == "qr":
            out[g] = float("nan")
            continue
        out[g] = float(spec.error[cols[int(np.argmax(spec.exponents[cols]))]])
    return out


def floquet_spectrum_qr(system: PeriodicSystem, settings: FloquetSettings = PAPER_METHOD, *, periods: int = 8,
                        block: int = 8) -> FloquetSpectrum:
    """All Floquet exponents of one (unbatched) system by QR iteration over ``periods`` periods (baseline).

    The minimal period of the system is used (``settings.steps`` per
    revolution scaled accordingly); the second half of the periods is averaged.  ``block``
    consecutive step propagators are multiplied (vectorised) between
    re-orthonormalisations; their growth ratio over a block must stay far
    below 1e16.
    """
    if not isinstance(system, PeriodicSystem) or system.batch_shape != ():
        raise ParameterError("system", getattr(system, "batch_shape", None), "", "one unbatched PeriodicSystem")
    periods = check_int("periods", periods, 2, 1000)
    sys_min, _, k = minimal_period(system, settings.steps)
    h = sys_min.period / k
    E, ls = stepper(sys_min, h, settings)(h * np.arange(k))
    N = E.shape[-1]
    # group the steps into blocks of ``block`` (vectorised products), re-orthonormalise per block
    nb = -(-k // block)
    pad = nb * block - k
    if pad:
        E = np.concatenate([E, np.broadcast_to(np.eye(N), (pad, N, N))])
        ls = np.concatenate([ls, np.zeros(pad)])
    B, lb = tree_product(E.reshape(nb, block, N, N), ls.reshape(nb, block))
    Q = np.eye(N)
    acc = np.zeros(N)
    keep = periods // 2
    total = np.zeros(N)
    per_period = []
    for p in range(periods):
        acc[:] = 0.0
        for i in range(nb):
            Q, R = np.linalg.qr(B[i] @ Q)
            acc += np.log(np.abs(np.diag(R))) + lb[i]
        if p >= periods - keep:
            total += acc
            per_period.append(acc / sys_min.period)
    expo = total / (keep * sys_min.period)
    order = np.argsort(-expo, kind="stable")
    # convergence estimate: scatter of the per-period values about their mean (large where
    # multipliers of nearly equal modulus keep exchanging their share, e.g. conservative pairs)
    err = np.std(np.array(per_period), axis=0) / np.sqrt(max(keep - 1, 1))
    return FloquetSpectrum(exponents=expo[order], vectors=Q[:, order], period=sys_min.period, periods=periods,
                           error=err[order], method="qr", segments=nb)


def group_exponents(spec: FloquetSpectrum, groups: dict[str, list[int]]) -> dict[str, float]:
    """Largest exponent (1/s) of the Floquet modes dominated by each group.

    Each Floquet mode is attributed to its dominant group.  For the QR
    iteration (``spec.method == "qr"``) a group's columns, in descending
    order, are averaged in pairs (a conjugate pair shares a 2-D subspace whose
    two entries are exact only on average); shooting exponents are exact
    eigenvalues, so the largest is taken.
    """
    names, P = spec.participation(groups)
    owner = np.argmax(P, axis=1)
    out: dict[str, float] = {}
    for gi, g in enumerate(names):
        cols = np.flatnonzero(owner == gi)
        if cols.size == 0:
            out[g] = float("nan")
            continue
        e = spec.exponents[cols]
        if spec.method == "qr":
            e = np.array([e[j:j + 2].mean() for j in range(0, e.size, 2)])
        out[g] = float(np.max(e))
    return out
