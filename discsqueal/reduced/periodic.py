r"""Time-periodic second-order systems: the hand-over from ``reduced`` to ``floquet``.

A :class:`PeriodicSystem` is

.. math::

    \ddot q + C(t)\,\dot q + K(t)\,q = 0,\qquad K(t+T)=K(t),\ C(t+T)=C(t),

with unit mass matrix (modal coordinates of unit-modal-mass modes).  ``K`` and
``C`` are stored as real Fourier series in :math:`\omega_0 = 2\pi/T`,

.. math::

    K(t) = \sum_h K^{c}_h\cos(h\,\omega_0 t) + K^{s}_h\sin(h\,\omega_0 t),

over the stored harmonic numbers ``h`` (``harmonics``).  The series is exact for
the analytic doublet (harmonics 0 and 2n of the revolution) and a trigonometric
interpolant of sampled matrices for FE modes.  Storing coefficients instead of
samples lets the Floquet integrators evaluate ``A(t)`` at any time (left points,
midpoints, Gauss points) and lets a system be reduced to its minimal period.

Any number of leading *batch* dimensions is allowed (one system per point of a
parameter grid): ``K_cos`` has shape ``batch + (H, m, m)``.

Coefficients known otherwise enter through the constructors
:func:`sampled_system` (K, C sampled over one period: their trigonometric
interpolant) and :func:`piecewise_system` (piecewise-constant K, C on
segments: a :class:`PiecewiseSystem`, which the Floquet stage integrates
exactly, one matrix exponential per segment).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import reduce
from typing import Literal

import numpy as np

from ..errors import ParameterError, check_choice, check_positive

__all__ = ["STATE_FORMS", "PeriodicSystem", "PiecewiseSystem", "constant_system", "fourier_from_samples",
           "piecewise_system", "sampled_system", "state_matrix_from"]

StateForm = Literal["exact", "symmetric", "literal"]
STATE_FORMS: tuple[str, ...] = ("exact", "symmetric", "literal")


@dataclass(frozen=True, eq=False)
class PeriodicSystem:
    r"""Batched periodic system :math:`\ddot q + C(t)\dot q + K(t) q = 0`.

    Parameters
    ----------
    period
        Period T in s of the stored Fourier series (fundamental
        :math:`\omega_0=2\pi/T`).
    harmonics
        Integer harmonic numbers h, shape ``(H,)``, distinct, >= 0.
    K_cos, K_sin, C_cos, C_sin
        Fourier coefficients, shape ``batch + (H, m, m)`` in s^-2 (K) and
        s^-1 (C).  ``K_sin``/``C_sin`` of harmonic 0 are ignored.
    frequency_scale
        omega_s in rad/s used to scale the state ``[q, qdot/omega_s]`` for
        conditioning (multipliers do not depend on it).
    reference_frequency
        rad/s, shape ``batch`` or scalar: the vibration frequency the Floquet
        exponent's imaginary part is resolved towards (branch choice).
    revolution_period
        2 pi / Omega in s, for reporting; ``period`` may be a fraction of it.
    labels
        One label per coordinate (e.g. ``"n=4,m=0 cos"``).
    form
        First-order state form the Floquet stage integrates (see
        :meth:`state_matrix`): ``"exact"`` (default), or the paper's
        ``"symmetric"`` / ``"literal"`` readings.  The system carries it, so
        no caller passes it separately.
    """

    period: float
    harmonics: np.ndarray
    K_cos: np.ndarray
    K_sin: np.ndarray
    C_cos: np.ndarray
    C_sin: np.ndarray
    frequency_scale: float = 1.0
    reference_frequency: np.ndarray | float = 0.0
    revolution_period: float | None = None
    labels: tuple[str, ...] = field(default=())
    form: StateForm = "exact"

    def __post_init__(self) -> None:
        check_positive("period", self.period, "s")
        check_choice("form", self.form, STATE_FORMS)
        check_positive("frequency_scale", self.frequency_scale, "rad/s")
        h = np.asarray(self.harmonics, dtype=int).reshape(-1)
        if h.size == 0 or np.any(h < 0) or len(set(h.tolist())) != h.size:
            raise ParameterError("harmonics", h.tolist(), "", "distinct integers >= 0")
        object.__setattr__(self, "harmonics", h)
        arrs = []
        for name in ("K_cos", "K_sin", "C_cos", "C_sin"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.ndim < 3 or a.shape[-3] != h.size or a.shape[-1] != a.shape[-2]:
                raise ParameterError(name, a.shape, "", f"shape batch + ({h.size}, m, m)")
            arrs.append(a)
        shape = np.broadcast_shapes(*(a.shape for a in arrs))
        for name, a in zip(("K_cos", "K_sin", "C_cos", "C_sin"), arrs):
            object.__setattr__(self, name, np.broadcast_to(a, shape))
        if self.revolution_period is None:
            object.__setattr__(self, "revolution_period", float(self.period))

    # -- shape ---------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        """m, the number of modal coordinates."""
        return self.K_cos.shape[-1]

    @property
    def state_size(self) -> int:
        return 2 * self.n_modes

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return self.K_cos.shape[:-3]

    @property
    def omega0(self) -> float:
        """Fundamental angular frequency 2 pi / period in rad/s."""
        return 2.0 * math.pi / self.period

    # -- evaluation ----------------------------------------------------------
    def _series(self, cos: np.ndarray, sin: np.ndarray, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float).reshape(-1)
        ph = np.outer(t, self.harmonics * self.omega0)  # (nt, H)
        # batch + (H, m, m) x (nt, H) -> batch + (nt, m, m): one matrix product over the harmonics (BLAS; einsum
        # took 1.2 s of a 79-mode spectrum's 12 s for its 720 step times)
        H, m = cos.shape[-3], cos.shape[-1]
        b = cos.shape[:-3]
        out = np.matmul(np.cos(ph), cos.reshape(b + (H, m * m))) + np.matmul(np.sin(ph), sin.reshape(b + (H, m * m)))
        return out.reshape(b + (t.size, m, m))

    def K(self, t: np.ndarray) -> np.ndarray:
        """K at times t (s): shape ``batch + (len(t), m, m)``."""
        return self._series(self.K_cos, self.K_sin, t)

    def C(self, t: np.ndarray) -> np.ndarray:
        """C at times t (s): shape ``batch + (len(t), m, m)``."""
        return self._series(self.C_cos, self.C_sin, t)

    def state_matrix(self, t: np.ndarray, form: StateForm | None = None) -> np.ndarray:
        r"""First-order matrices A(t), shape ``batch + (len(t), 2m, 2m)``, in ``form`` (default :attr:`form`).

        ``"exact"``: :math:`\eta=[q;\dot q/\omega_s]`,
        :math:`A=\begin{bmatrix}0&\omega_s I\\-K/\omega_s&-C\end{bmatrix}`,
        similar to ``[[0, I], [-K, -C]]``.

        ``"symmetric"``: the paper's form, :math:`\eta=[q;(\dot q+Cq/2)/\omega_s]`,
        :math:`A=\begin{bmatrix}-C/2&\omega_s I\\(C^2/4-K)/\omega_s&-C/2\end{bmatrix}`;
        exact for constant C, it omits the :math:`\dot C/2` term of the true
        transformation for periodic C.

        ``"literal"``: as ``"symmetric"`` with :math:`C^2/2` in place of
        :math:`C^2/4`, the literal reading of the text-extracted Eq. (35); not a
        similarity transform, kept only to show its effect.
        """
        form = self.form if form is None else check_choice("form", form, STATE_FORMS)
        return state_matrix_from(self.K(t), self.C(t), self.frequency_scale, form)

    def mean_trace(self) -> np.ndarray:
        """Time average of trace A(t) (for Liouville's identity), shape ``batch``."""
        h0 = np.flatnonzero(self.harmonics == 0)
        if h0.size == 0:
            return np.zeros(self.batch_shape)
        return -np.trace(self.C_cos[..., h0[0], :, :], axis1=-2, axis2=-1)

    # -- structure -----------------------------------------------------------
    def period_divisor(self) -> int:
        """Largest p such that the system is also ``period / p`` periodic."""
        active = [int(h) for h, nz in zip(self.harmonics, self._active()) if nz and h > 0]
        return reduce(math.gcd, active, 0) or 1

    def _active(self, rtol: float = 1e-12) -> list[bool]:
        """Which harmonics carry coefficients above ``rtol`` times the largest."""
        arrs = (self.K_cos, self.K_sin, self.C_cos, self.C_sin)
        sk = max(float(np.max(np.abs(self.K_cos), initial=0.0)), float(np.max(np.abs(self.K_sin), initial=0.0)))
        sc = max(float(np.max(np.abs(self.C_cos), initial=0.0)), float(np.max(np.abs(self.C_sin), initial=0.0)))
        scale = [sk, sk, sc, sc]
        out = []
        for j in range(self.harmonics.size):
            nz = any(np.any(np.abs(a[..., j, :, :]) > rtol * sa) for a, sa in zip(arrs, scale))
            out.append(bool(nz))
        return out

    def with_minimal_period(self) -> "PeriodicSystem":
        """The same system described over its shortest period ``period / p``."""
        p = self.period_divisor()
        if p == 1:
            return self
        keep = [j for j, (h, nz) in enumerate(zip(self.harmonics, self._active())) if nz or h == 0]
        sel = lambda a: a[..., keep, :, :]  # noqa: E731
        return replace(
            self,
            period=self.period / p,
            harmonics=self.harmonics[keep] // p,
            K_cos=sel(self.K_cos),
            K_sin=sel(self.K_sin),
            C_cos=sel(self.C_cos),
            C_sin=sel(self.C_sin),
        )

    def with_(self, **changes: object) -> "PeriodicSystem":
        return replace(self, **changes)

    def __getitem__(self, index: object) -> "PeriodicSystem":
        """Select batch entries (numpy indexing on the batch dimensions)."""
        if not isinstance(index, tuple):
            index = (index,)
        idx = index + (slice(None),) * 3
        ref = np.asarray(self.reference_frequency)
        return replace(
            self,
            K_cos=self.K_cos[idx],
            K_sin=self.K_sin[idx],
            C_cos=self.C_cos[idx],
            C_sin=self.C_sin[idx],
            reference_frequency=ref[index] if ref.ndim else ref,
        )


def constant_system(K: np.ndarray, C: np.ndarray, period: float, **kw: object) -> PeriodicSystem:
    """A system with constant K and C (batch allowed), described over ``period``."""
    K = np.asarray(K, float)[..., None, :, :]
    C = np.asarray(C, float)[..., None, :, :]
    return PeriodicSystem(
        period=period,
        harmonics=np.array([0]),
        K_cos=K,
        K_sin=np.zeros_like(K),
        C_cos=C,
        C_sin=np.zeros_like(C),
        **kw,
    )


def fourier_from_samples(samples: np.ndarray, max_harmonic: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Real Fourier coefficients of matrices sampled at ``t_j = j T / N``.

    Parameters
    ----------
    samples
        Shape ``batch + (N, m, m)`` over one period (endpoint excluded).
    max_harmonic
        Keep harmonics ``0..max_harmonic`` (default: all below the Nyquist
        harmonic ``N // 2``).

    Returns
    -------
    harmonics, cos, sin
        As used by :class:`PeriodicSystem`; the series interpolates the samples
        exactly when no harmonic is dropped and N is odd.
    """
    samples = np.asarray(samples, float)
    N = samples.shape[-3]
    F = np.fft.rfft(samples, axis=-3) / N
    H = N // 2 if N % 2 else N // 2 - 1
    if max_harmonic is not None:
        H = min(H, int(max_harmonic))
    h = np.arange(H + 1)
    F = F[..., : H + 1, :, :]
    cos = 2.0 * F.real
    sin = -2.0 * F.imag
    cos[..., 0, :, :] *= 0.5
    sin[..., 0, :, :] = 0.0
    return h, cos, sin


def state_matrix_from(K: np.ndarray, C: np.ndarray, frequency_scale: float, form: str) -> np.ndarray:
    r"""First-order matrices of :math:`\ddot q + C\dot q + Kq = 0`, shape ``K.shape[:-2] + (2m, 2m)``.

    The forms of :meth:`PeriodicSystem.state_matrix`; ``frequency_scale`` is
    :math:`\omega_s` in rad/s.
    """
    m = K.shape[-1]
    s = frequency_scale
    A = np.zeros(np.broadcast_shapes(K.shape, C.shape)[:-2] + (2 * m, 2 * m))
    eye = np.eye(m)
    if form == "exact":
        A[..., :m, m:] = s * eye
        A[..., m:, :m] = -K / s
        A[..., m:, m:] = -C
    else:
        c2 = 0.25 if form == "symmetric" else 0.5
        if m <= 4:  # a few elementwise products: batched matmul of tiny matrices costs about 0.3 us each
            CC = sum(C[..., :, j, None] * C[..., None, j, :] for j in range(m))
        else:
            CC = C @ C
        A[..., :m, :m] = -0.5 * C
        A[..., :m, m:] = s * eye
        A[..., m:, :m] = (c2 * CC - K) / s
        A[..., m:, m:] = -0.5 * C
    return A


def sampled_system(period: float, K: np.ndarray, C: np.ndarray, *, max_harmonic: int | None = None,
                   **kw: object) -> PeriodicSystem:
    r"""A :class:`PeriodicSystem` from K(t), C(t) sampled at :math:`t_j = jT/N`, j = 0..N-1.

    The coefficients are the trigonometric interpolant of the samples
    (:func:`fourier_from_samples`): exact at the samples for odd N, and
    spectrally accurate for smooth coefficients (the error of harmonic h
    decays like the coefficients beyond N/2).  For coefficients with jumps
    use :func:`piecewise_system` instead (the interpolant rings).

    Parameters
    ----------
    period
        T in s, > 0.
    K, C
        Samples, shape ``batch + (N, m, m)`` in s^-2 and s^-1, N >= 1 (C may
        broadcast against K).
    max_harmonic
        Keep harmonics 0..max_harmonic only (default: all below Nyquist).
    **kw
        Further :class:`PeriodicSystem` fields (``frequency_scale``,
        ``reference_frequency``, ``revolution_period``, ``labels``, ``form``).
    """
    check_positive("period", period, "s")
    K = _matrices("K", K)
    C = _matrices("C", C)
    if K.shape[-3] != C.shape[-3] or K.shape[-1] != C.shape[-1]:
        raise ParameterError("C", C.shape, "", f"samples of the shape of K, {K.shape}")
    if max_harmonic is not None and (isinstance(max_harmonic, bool) or not isinstance(max_harmonic, (int, np.integer))
                                     or max_harmonic < 0):
        raise ParameterError("max_harmonic", max_harmonic, "", "an integer >= 0")
    h, Kc, Ks = fourier_from_samples(K, max_harmonic)
    _, Cc, Cs = fourier_from_samples(C, max_harmonic)
    return PeriodicSystem(period=float(period), harmonics=h, K_cos=Kc, K_sin=Ks, C_cos=Cc, C_sin=Cs, **kw)


def _matrices(name: str, a: object) -> np.ndarray:
    try:
        x = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, type(a).__name__, "", "an array of real square matrices") from None
    if x.ndim < 3 or x.shape[-1] != x.shape[-2] or x.shape[-3] < 1:
        raise ParameterError(name, x.shape, "", "shape batch + (segments or samples, m, m)")
    if not np.all(np.isfinite(x)):
        raise ParameterError(name, "non-finite entries", "", "finite numbers")
    return x


@dataclass(frozen=True, eq=False)
class PiecewiseSystem:
    r"""Batched system :math:`\ddot q + C(t)\dot q + K(t)q = 0` with piecewise-constant, T-periodic K, C.

    On segment i, :math:`t_i \le t < t_i + d_i` (:math:`t_0 = 0`,
    :math:`T = \sum_i d_i`), :math:`K = K_i`, :math:`C = C_i`, so the exact
    monodromy is a product of one matrix exponential per segment,

    .. math::

        \Phi(T) = e^{A_{S-1}d_{S-1}}\cdots e^{A_1 d_1}\,e^{A_0 d_0},

    which is how the Floquet stage integrates it (whatever the method of its
    :class:`~discsqueal.floquet.settings.FloquetSettings`).  The interface
    mirrors :class:`PeriodicSystem` (``state_matrix``, ``period``, batch
    indexing, ``form``...), so the Floquet results, spectra and verdicts
    apply unchanged.  Build it with :func:`piecewise_system`.

    Parameters
    ----------
    durations
        Segment lengths :math:`d_i` in s, shape ``(S,)``, all > 0.
    K_segments, C_segments
        Segment values :math:`K_i, C_i`, shape ``batch + (S, m, m)`` in s^-2 and s^-1.
    frequency_scale, reference_frequency, revolution_period, labels, form
        As in :class:`PeriodicSystem` (``revolution_period`` an integer
        multiple of the period, default the period).
    """

    durations: np.ndarray
    K_segments: np.ndarray
    C_segments: np.ndarray
    frequency_scale: float = 1.0
    reference_frequency: np.ndarray | float = 0.0
    revolution_period: float | None = None
    labels: tuple[str, ...] = field(default=())
    form: StateForm = "exact"

    def __post_init__(self) -> None:
        check_choice("form", self.form, STATE_FORMS)
        check_positive("frequency_scale", self.frequency_scale, "rad/s")
        d = np.asarray(self.durations, dtype=float).reshape(-1)
        if d.size == 0 or not np.all(np.isfinite(d)) or np.any(d <= 0):
            raise ParameterError("durations", d.tolist(), "s", "one or more finite lengths > 0")
        object.__setattr__(self, "durations", d)
        K = _matrices("K", self.K_segments)
        C = _matrices("C", self.C_segments)
        for name, a in (("K", K), ("C", C)):
            if a.shape[-3] != d.size:
                raise ParameterError(name, a.shape, "", f"shape batch + ({d.size}, m, m): one matrix per segment")
        if K.shape[-1] != C.shape[-1]:
            raise ParameterError("C", C.shape, "", f"matrices of the size of K ({K.shape[-1]})")
        shape = np.broadcast_shapes(K.shape, C.shape)
        object.__setattr__(self, "K_segments", np.broadcast_to(K, shape))
        object.__setattr__(self, "C_segments", np.broadcast_to(C, shape))
        T = float(np.sum(d))
        if self.revolution_period is None:
            object.__setattr__(self, "revolution_period", T)
        else:
            check_positive("revolution_period", self.revolution_period, "s")

    @property
    def period(self) -> float:
        """T = sum of the segment lengths, in s."""
        return float(np.sum(self.durations))

    @property
    def starts(self) -> np.ndarray:
        """Segment start times :math:`t_i` in s, shape ``(S,)``."""
        return np.concatenate([[0.0], np.cumsum(self.durations)[:-1]])

    @property
    def n_modes(self) -> int:
        return self.K_segments.shape[-1]

    @property
    def state_size(self) -> int:
        return 2 * self.n_modes

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return self.K_segments.shape[:-3]

    @property
    def omega0(self) -> float:
        return 2.0 * math.pi / self.period

    def segment(self, t: np.ndarray) -> np.ndarray:
        """Index of the segment holding each time t (s), periodically continued."""
        tt = np.mod(np.asarray(t, dtype=float).reshape(-1), self.period)
        ends = np.cumsum(self.durations)
        return np.minimum(np.searchsorted(ends, tt, side="right"), self.durations.size - 1)

    def K(self, t: np.ndarray) -> np.ndarray:
        """K at times t (s): shape ``batch + (len(t), m, m)``."""
        return self.K_segments[..., self.segment(t), :, :]

    def C(self, t: np.ndarray) -> np.ndarray:
        """C at times t (s): shape ``batch + (len(t), m, m)``."""
        return self.C_segments[..., self.segment(t), :, :]

    def segment_state_matrices(self, form: StateForm | None = None) -> np.ndarray:
        """The constant first-order matrix of every segment, shape ``batch + (S, 2m, 2m)``."""
        form = self.form if form is None else check_choice("form", form, STATE_FORMS)
        return state_matrix_from(self.K_segments, self.C_segments, self.frequency_scale, form)

    def state_matrix(self, t: np.ndarray, form: StateForm | None = None) -> np.ndarray:
        """First-order matrices A(t) (forms of :meth:`PeriodicSystem.state_matrix`), ``batch + (len(t), 2m, 2m)``."""
        form = self.form if form is None else check_choice("form", form, STATE_FORMS)
        return state_matrix_from(self.K(t), self.C(t), self.frequency_scale, form)

    def mean_trace(self) -> np.ndarray:
        r"""Time average of trace A(t), :math:`-\sum_i d_i\,\mathrm{tr}\,C_i / T`, shape ``batch``."""
        tr = np.trace(self.C_segments, axis1=-2, axis2=-1)
        return -np.sum(tr * self.durations, axis=-1) / self.period

    def with_minimal_period(self) -> "PiecewiseSystem":
        """The system itself (segments are not searched for repetitions)."""
        return self

    def with_(self, **changes: object) -> "PiecewiseSystem":
        return replace(self, **changes)

    def __getitem__(self, index: object) -> "PiecewiseSystem":
        """Select batch entries (numpy indexing on the batch dimensions)."""
        if not isinstance(index, tuple):
            index = (index,)
        idx = index + (slice(None),) * 3
        ref = np.asarray(self.reference_frequency)
        return replace(self, K_segments=self.K_segments[idx], C_segments=self.C_segments[idx], reference_frequency=ref[index] if ref.ndim else ref)


def piecewise_system(durations: np.ndarray, K: np.ndarray, C: np.ndarray, **kw: object) -> PiecewiseSystem:
    r"""A :class:`PiecewiseSystem`: K, C constant on consecutive segments of the given lengths.

    Parameters
    ----------
    durations
        Segment lengths in s, shape ``(S,)``; the period is their sum.
    K, C
        One matrix per segment, shape ``batch + (S, m, m)`` (s^-2, s^-1).
    **kw
        ``frequency_scale``, ``reference_frequency``, ``revolution_period``,
        ``labels``, ``form`` as in :class:`PeriodicSystem`.

    Examples
    --------
    The Meissner equation :math:`\ddot x + (a + b\,\mathrm{sgn}\cos t)x = 0`
    over :math:`T = 2\pi`: ``piecewise_system([pi/2, pi, pi/2],
    [[[a+b]], [[a-b]], [[a+b]]], np.zeros((3, 1, 1)))``.
    """
    return PiecewiseSystem(durations=np.asarray(durations, float), K_segments=K, C_segments=C, **kw)
