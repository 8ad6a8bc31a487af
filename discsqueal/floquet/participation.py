r"""Which modes take part in a Floquet mode: participation of coordinate groups.

The Floquet modes are the eigenvectors :math:`v_j` of the monodromy
:math:`\Phi(T)` (the normalised matrix :math:`M = e^{-\ell}\Phi(T)` has the same
ones) in the scaled exact state :math:`\eta=[q;\ \dot q/\omega_s]`.  The share
of coordinate :math:`i` in mode :math:`j` is

.. math::

    p_{ij} = \frac{|v_{ij}|^2 + |v_{m+i,j}|^2}{\sum_k |v_{kj}|^2},

and a group's participation is the sum over its coordinates (a doublet is its
cos and sin coordinates, a singlet one coordinate), so the participations of a
partition of the coordinates sum to 1.  Since the eigenvector at :math:`t=0`
is the Floquet mode's value at the start of the period, the shares describe
that instant; for modes whose participation changes little over a period (the
usual case for weakly coupled doublets) it is the participation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_choice
from ..reduced.periodic import PeriodicSystem
from .monodromy import monodromy
from .settings import FloquetSettings

#: Default settings of :func:`participation`: 4th-order Magnus, 720 steps per revolution.
PARTICIPATION_SETTINGS = FloquetSettings(steps=720, method="magnus4", over="revolution")

__all__ = ["Participation", "default_groups", "participation"]


@dataclass(frozen=True, eq=False)
class Participation:
    r"""Floquet exponents and group participations of one periodic system.

    Attributes
    ----------
    exponents
        Complex Floquet exponents in 1/s, shape ``(N,)``, least stable first
        (imaginary parts resolved towards ``reference_frequency``).
    matrix
        Participation, shape ``(N, n_groups)``; each row sums to 1.
    groups
        Group names, in column order.
    members
        Coordinate indices of each group.
    vectors
        Floquet modes (unit-norm eigenvectors of the monodromy), shape ``(N, N)``,
        column j for exponent j.
    period
        Period in s of the monodromy that was decomposed.

    Notes
    -----
    The eigen-decomposition of one monodromy product resolves only the
    multipliers within about 1e-10 of the largest (see
    :class:`~discsqueal.floquet.result.FloquetResult`): :attr:`resolved`
    flags the modes with :math:`(\sigma_0-\sigma_j)\,T < \ln 10^{10}`; the
    exponents and participations of the others are round-off.
    """

    exponents: np.ndarray
    matrix: np.ndarray
    groups: tuple[str, ...]
    members: tuple[tuple[int, ...], ...]
    vectors: np.ndarray
    period: float

    @property
    def resolved(self) -> np.ndarray:
        """Modes whose multiplier is within 1e-10 of the largest (bool, shape ``(N,)``)."""
        gap = (self.exponents[0].real - self.exponents.real) * self.period
        return gap < 10.0 * math.log(10.0)

    @property
    def dominant_group(self) -> tuple[str, ...]:
        """Name of the group with the largest participation, per Floquet mode."""
        return tuple(self.groups[k] for k in np.argmax(self.matrix, axis=1))

    @property
    def floquet_exponent(self) -> float:
        """Largest real part of the exponents, 1/s."""
        return float(self.exponents[0].real)

    def of(self, group: str) -> np.ndarray:
        """Participation of ``group`` in every Floquet mode, shape ``(N,)``."""
        check_choice("group", group, self.groups)
        return self.matrix[:, self.groups.index(group)]


def default_groups(system: PeriodicSystem) -> dict[str, list[int]]:
    """Group coordinates by the label part before the first space (``"n=4,m=0 cos"`` -> ``"n=4,m=0"``).

    Without labels every coordinate is its own group ``"q0"``, ``"q1"``, ...
    """
    labels = system.labels
    if len(labels) != system.n_modes:
        return {f"q{i}": [i] for i in range(system.n_modes)}
    out: dict[str, list[int]] = {}
    for i, lab in enumerate(labels):
        out.setdefault(str(lab).split(" ", 1)[0], []).append(i)
    return out


def _check_groups(groups: dict[str, list[int]], m: int) -> tuple[tuple[str, ...], tuple[tuple[int, ...], ...]]:
    names = tuple(groups)
    members = tuple(tuple(int(i) for i in groups[k]) for k in names)
    flat = [i for g in members for i in g]
    if not names or any(len(g) == 0 for g in members):
        raise ParameterError("groups", groups, "", "non-empty lists of coordinate indices")
    if sorted(flat) != list(range(m)):
        raise ParameterError("groups", groups, "", f"a partition of the coordinates 0..{m - 1}",
                             "every coordinate in exactly one group")
    return names, members


def participation(
    system: PeriodicSystem,
    groups: dict[str, list[int]] | None = None,
    *,
    settings: FloquetSettings = PARTICIPATION_SETTINGS,
) -> Participation:
    r"""Floquet modes of ``system`` and the participation of coordinate groups.

    Parameters
    ----------
    system
        One (unbatched) periodic system with m coordinates.
    groups
        Name -> coordinate indices, a partition of ``0..m-1``; default
        :func:`default_groups` (doublets and singlets from the labels).
    settings
        Monodromy settings (:func:`~discsqueal.floquet.monodromy.monodromy`).
        ``over="minimal"`` gives the same eigenvectors
        (:math:`\Phi(T_{rev}) = \Phi(T_{min})^p`).

    Returns
    -------
    Participation
    """
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem")
    if system.batch_shape != ():
        raise ParameterError("system batch shape", system.batch_shape, "", "() (one system; index a batch first)")
    names, members = _check_groups(default_groups(system) if groups is None else groups, system.n_modes)
    mono = monodromy(system, settings)
    mu, V = np.linalg.eig(mono.matrix)
    T = mono.period
    with np.errstate(divide="ignore"):
        lm = np.log(mu.astype(complex)) + float(mono.log_scale)
    ref = float(np.asarray(system.reference_frequency))
    k = np.round((ref * T - lm.imag) / (2.0 * math.pi))
    lam = (lm.real + 1j * (lm.imag + 2.0 * math.pi * k)) / T
    order = np.argsort(-lam.real, kind="stable")
    lam, V = lam[order], V[:, order]
    V = V / np.linalg.norm(V, axis=0, keepdims=True)
    m = system.n_modes
    share = np.abs(V[:m]) ** 2 + np.abs(V[m:]) ** 2  # (m, N)
    share = share / np.sum(share, axis=0, keepdims=True)
    P = np.stack([share[list(g)].sum(axis=0) for g in members], axis=1)  # (N, n_groups)
    return Participation(exponents=lam, matrix=P, groups=names, members=members, vectors=V, period=float(T))
