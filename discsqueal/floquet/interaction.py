r"""Exponential integrator in the interaction picture of the mean state matrix.

The state matrices of a squealing disc have a fast constant part (modal
frequencies :math:`\omega\sim 3\cdot10^4` rad/s, :math:`\omega h\sim 80` rad
per step at 720 steps per revolution) and a slow periodic part (harmonics of
:math:`2n\Omega\sim 30` rad/s).  Split :math:`A(t) = A_0 + A_1(t)` with
:math:`A_0` the time average and, per step :math:`[t_j, t_j+h]`,

.. math::

    \eta(t_j+\tau) = e^{A_0\tau}\,y(\tau),\qquad
    y' = B_j(\tau)\,y,\qquad B_j(\tau) = e^{-A_0\tau}A_1(t_j+\tau)\,e^{A_0\tau},

so the step propagator is :math:`E_j = e^{A_0h}\,e^{\Omega_j}`.  In the
eigenbasis :math:`A_0 = V\Lambda V^{-1}` and with the Fourier series
:math:`V^{-1}A_1(t)V = \sum_\nu \hat P_\nu e^{i\nu\omega_0 t}`, every entry of
:math:`B_j` is a sum of exponentials,

.. math::

    \hat B_{j,ab}(\tau) = \sum_\nu \hat P_{\nu,ab}\,e^{i\nu\omega_0t_j}\,
    e^{\mu_{\nu,ab}\tau},\qquad \mu_{\nu,ab} = i\nu\omega_0-(\lambda_a-\lambda_b),

so the first two Magnus terms are integrated *exactly* (Filon-type):

.. math::

    \Omega_1 = \int_0^h B = h\sum_\nu \hat P_\nu e^{i\nu\omega_0t_j}\,
    \varphi_1(\mu_\nu h),\qquad
    \Omega_2 = \tfrac12\int_0^h\!\!\int_0^{\tau}[B(\tau),B(s)]\,ds\,d\tau
    = \tfrac{h^2}{2}\sum_{\nu,\nu'} e^{i(\nu+\nu')\omega_0t_j}\,
      \hat P_\nu\hat P_{\nu'}\odot\bigl(\psi(a,b)-\psi(b,a)\bigr),

with :math:`\varphi_1(z)=(e^z-1)/z`, :math:`a=\mu_{\nu,ab}h`,
:math:`b=\mu_{\nu',bc}h` and :math:`\psi(a,b)=e^{[0,\,a,\,a+b]}` the second
divided difference of exp (evaluated as an entry of a 3x3 matrix exponential).
The coefficients do not depend on the step, so every step costs one
:math:`N\times N` exponential.  The truncation (:math:`\Omega_3` onwards) is
:math:`O(h^5)` per step with constants set by the slow part, and the fast
rotation is exact: for constant coefficients the method is exact.

Limitation (measured on the brake doublet): the constant coupling (skew
follower force, ~1e7 s^-2) becomes, in this picture, terms oscillating at
the sum frequency :math:`2\omega` whose third-order averaging effect,
:math:`\sim T|A_1|^3/\omega^2`, is dropped with :math:`\Omega_3`; the exponent
then plateaus near 1e-4..1e-5 relative until :math:`\omega h` is resolved,
and ``magnus4`` (which treats the frozen matrix exactly) is far cheaper there.
The method pays off when the time-varying part is small against the
constant one and converges at order 4 on smooth systems (tests).

Where the eigenvector matrix of :math:`A_0` is ill-conditioned (a defective
mean, e.g. at a coalescence), that batch entry uses :math:`A_0 = 0`, i.e.
Magnus with exact Fourier moments in the original picture.
Memory: :math:`O(n_\nu^2N^3)` per batch entry for the :math:`\Omega_2`
coefficients (:math:`n_\nu` = number of signed harmonics of A).
"""

from __future__ import annotations

import numpy as np

from ..reduced.periodic import PeriodicSystem, fourier_from_samples
from .expm import expm, expm_scaled, normalise
from .integrators import Stepper, batched_expm_scaled

__all__ = ["interaction", "state_fourier", "divided_difference_exp"]

COND_MAX = 1e8  # eigenvector condition above which A0 = 0 is used instead


def state_fourier(system: PeriodicSystem, form: str, rtol: float = 1e-14) -> tuple[np.ndarray, np.ndarray]:
    r"""Complex Fourier series :math:`A(t)=\sum_\nu P_\nu e^{i\nu\omega_0 t}` of the state matrix.

    Returns
    -------
    nu, P
        Signed harmonic numbers (shape ``(n_nu,)``, nonzero ones and 0) and
        coefficients, shape ``batch + (n_nu, N, N)``, in 1/s.
    """
    hmax = int(np.max(system.harmonics))
    hA = hmax if form == "exact" else 2 * hmax  # C^2 doubles the harmonics
    ns = 2 * hA + 1
    t = np.arange(ns) * (system.period / ns)
    h, Pc, Ps = fourier_from_samples(system.state_matrix(t, form))
    scale = max(float(np.max(np.abs(Pc), initial=0.0)), float(np.max(np.abs(Ps), initial=0.0)), 1e-300)
    keep = [j for j in range(h.size) if j == 0 or max(np.max(np.abs(Pc[..., j, :, :])),
                                                         np.max(np.abs(Ps[..., j, :, :]))) > rtol * scale]
    h, Pc, Ps = h[keep], Pc[..., keep, :, :], Ps[..., keep, :, :]
    Pp = 0.5 * (Pc[..., 1:, :, :] - 1j * Ps[..., 1:, :, :])
    nu = np.concatenate([-h[1:][::-1], [0], h[1:]])
    P = np.concatenate([np.conj(Pp[..., ::-1, :, :]), Pc[..., :1, :, :] + 0j, Pp], axis=-3)
    return nu, P


def divided_difference_exp(z0: np.ndarray, z1: np.ndarray, z2: np.ndarray) -> np.ndarray:
    r"""Second divided difference :math:`e^{[z_0,z_1,z_2]}` (confluent points allowed).

    It is the (0, 2) entry of :math:`\exp` of the bidiagonal matrix with
    diagonal :math:`(z_0,z_1,z_2)` and unit superdiagonal, and equals
    :math:`\int_0^1\!\int_0^x e^{z_0(1-x)+z_1(x-y)+z_2y}\,dy\,dx`.
    """
    z0, z1, z2 = np.broadcast_arrays(*(np.asarray(z, complex) for z in (z0, z1, z2)))
    Z = np.zeros(z0.shape + (3, 3), complex)
    Z[..., 0, 0], Z[..., 1, 1], Z[..., 2, 2] = z0, z1, z2
    Z[..., 0, 1] = Z[..., 1, 2] = 1.0
    return expm(Z.reshape(-1, 3, 3))[:, 0, 2].reshape(z0.shape)


def _phi1(z: np.ndarray) -> np.ndarray:
    small = np.abs(z) < 0.5
    zs = np.where(small, 1.0, z)
    out = (np.exp(zs) - 1.0) / zs
    zt = np.where(small, z, 0.0)
    term, acc = np.ones_like(zt), np.ones_like(zt)
    for k in range(2, 20):
        term = term * zt / k
        acc = acc + term
    return np.where(small, acc, out)


def _mean_eig(A0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    lam, V = np.linalg.eig(A0)
    ok = np.linalg.cond(V) < COND_MAX
    n = A0.shape[-1]
    lam = np.where(ok[..., None], lam, 0.0)
    V = np.where(ok[..., None, None], V, np.eye(n))
    A0 = np.where(ok[..., None, None], A0, 0.0)
    return A0, lam, V, np.linalg.inv(V)


def interaction(system: PeriodicSystem, h: float, form: str, sample: str) -> Stepper:
    """Interaction-picture stepper with exact Magnus terms 1 and 2 (see module doc)."""
    w0 = system.omega0
    nu, P = state_fourier(system, form)
    A0, lam, V, Vi = _mean_eig(P[..., nu.size // 2, :, :].real)
    P = P.copy()
    P[..., nu.size // 2, :, :] -= A0  # A1 = A - A0 (zero mean unless A0 fell back to 0)
    Ph = Vi[..., None, :, :] @ P @ V[..., None, :, :]
    mu = (1j * w0 * nu)[:, None, None] - (lam[..., None, :, None] - lam[..., None, None, :])
    a = mu * h  # batch + (n_nu, N, N)
    W1 = h * Ph * _phi1(a)
    # Omega_2: pairs (nu, nu'), entries (i, k) of the first and (k, l) of the second factor
    A_ = a[..., :, None, :, :, None]  # (nu, ., i, k, .)
    B_ = a[..., None, :, None, :, :]  # (., nu', ., k, l)
    D = divided_difference_exp(0.0, A_, A_ + B_) - divided_difference_exp(0.0, B_, A_ + B_)
    F = Ph[..., :, None, :, :, None] * Ph[..., None, :, None, :, :]
    Q = 0.5 * h * h * np.sum(F * D, axis=-2)  # batch + (n_nu, n_nu, N, N)
    sig = nu[:, None] + nu[None, :]
    freqs = np.unique(np.concatenate([nu, sig.ravel()]))
    coef = np.zeros(Q.shape[:-4] + (freqs.size,) + Q.shape[-2:], complex)
    idx = np.searchsorted(freqs, nu)
    for j, f in enumerate(idx):
        coef[..., f, :, :] += W1[..., j, :, :]
    sidx = np.searchsorted(freqs, sig)
    for j in range(nu.size):
        for k in range(nu.size):
            coef[..., sidx[j, k], :, :] += Q[..., j, k, :, :]
    coef = V[..., None, :, :] @ coef @ Vi[..., None, :, :]
    E0, l0 = expm_scaled(A0 * h)

    def step(t0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ph = np.exp(1j * w0 * np.outer(t0, freqs))  # (k, n_f)
        omega = np.einsum("...fij,tf->...tij", coef, ph).real
        U, lu = batched_expm_scaled(omega)
        E, le = normalise(E0[..., None, :, :] @ U)
        return E, le + lu + l0[..., None]

    return step
