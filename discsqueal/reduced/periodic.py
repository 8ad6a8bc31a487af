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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import reduce
from typing import Literal

import numpy as np

from ..errors import ParameterError, check_choice, check_positive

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
        # batch + (H, m, m) x (nt, H) -> batch + (nt, m, m)
        return np.einsum("...hij,th->...tij", cos, np.cos(ph)) + np.einsum(
            "...hij,th->...tij", sin, np.sin(ph)
        )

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
        K = self.K(t)
        C = self.C(t)
        m = self.n_modes
        s = self.frequency_scale
        A = np.zeros(K.shape[:-2] + (2 * m, 2 * m))
        eye = np.eye(m)
        if form == "exact":
            A[..., :m, m:] = s * eye
            A[..., m:, :m] = -K / s
            A[..., m:, m:] = -C
        else:
            c2 = 0.25 if form == "symmetric" else 0.5
            CC = C @ C
            A[..., :m, :m] = -0.5 * C
            A[..., :m, m:] = s * eye
            A[..., m:, :m] = (c2 * CC - K) / s
            A[..., m:, m:] = -0.5 * C
        return A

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
