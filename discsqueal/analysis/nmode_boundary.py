r"""Critical friction versus split for the N-mode model, beside the 2x2 doublet model.

The paper's Fig. 4 draws, per doublet, the critical friction against the
frequency split from the 2x2 model of that doublet alone.  The contact couples
the doublet to every other mode, most strongly to the lowest ones (their
:math:`\omega^2` is of the size of the contact stiffness, see docs/nmode.md),
so the curve the paper should have drawn is the one of the N-mode model:
the doublet's two modes carry the split, every other mode its axisymmetric
frequency, and the critical friction of the doublet is the smallest
:math:`\mu` at which a Floquet mode dominated by it goes unstable
(:func:`~discsqueal.analysis.truncation.critical_friction_n_mode`).

The split convention is the 2x2 model's (:func:`~discsqueal.reduced.doublet.split_omegas`
with the readings' ``split_on``), so at ``modes=2`` the N-mode curve equals the
2x2 one (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..errors import check_int, check_positive
from ..floquet.settings import PAPER_METHOD, FloquetSettings
from ..parameters import BrakeSystem, ModalDamping
from ..quantities import mode_label
from ..reduced.doublet import split_omegas
from ..reduced.model import build_reduced_model
from ..reduced.modes import analytic_mode_set
from ..reduced.readings import DEFAULT, ModelReadings
from .grid import check_axis
from .maps import critical_boundary
from .truncation import candidate_orders, critical_friction_n_mode, sets_of_size

__all__ = ["NModeBoundary", "nmode_critical_boundary"]


@dataclass(frozen=True, eq=False)
class NModeBoundary:
    """Critical friction of doublet ``n`` versus split, N-mode and 2x2 (NaN: stable up to ``upper``).

    Attributes
    ----------
    n
        Nodal diameters of the (n, 0) doublet that carries the split.
    split
        Splits in percent.
    critical
        N-mode critical friction per split.
    critical_2x2
        The doublet's 2x2 critical friction per split (same readings, settings, damping).
    modes
        Coordinates of the N-mode model (a doublet counts 2).
    orders
        Its analytic modes ``(n, m)``, the doublet first.
    """

    n: int
    split: np.ndarray
    critical: np.ndarray
    critical_2x2: np.ndarray
    modes: int
    orders: tuple[tuple[int, int], ...]
    upper: float
    readings: ModelReadings
    settings: FloquetSettings

    @staticmethod
    def _min(split: np.ndarray, crit: np.ndarray) -> tuple[float, float]:
        if not np.any(np.isfinite(crit)):
            return float("nan"), float("nan")
        k = int(np.nanargmin(crit))
        return float(split[k]), float(crit[k])

    def minimum(self) -> tuple[float, float]:
        """(split, critical friction) at the N-mode minimum (NaN if stable everywhere)."""
        return self._min(self.split, self.critical)

    def minimum_2x2(self) -> tuple[float, float]:
        """The same for the 2x2 curve."""
        return self._min(self.split, self.critical_2x2)

    @property
    def stable_everywhere(self) -> bool:
        """The N-mode model has no crossing up to :attr:`upper` at any split."""
        return not bool(np.any(np.isfinite(self.critical)))

    def to_dict(self) -> dict:
        """JSON-ready record (NaN as None)."""

        def clean(a: np.ndarray) -> list:
            return [None if not math.isfinite(float(x)) else float(x) for x in a]

        s, c = self.minimum()
        s2, c2 = self.minimum_2x2()
        return {"n": self.n, "modes": self.modes, "orders": [list(o) for o in self.orders],
                "split_percent": self.split.tolist(), "critical_friction_n_mode": clean(self.critical),
                "critical_friction_2x2": clean(self.critical_2x2), "upper": self.upper,
                "stable_everywhere": self.stable_everywhere,
                "minimum_n_mode": {"split_percent": None if math.isnan(s) else s, "critical_friction": None if math.isnan(c) else c},
                "minimum_2x2": {"split_percent": None if math.isnan(s2) else s2, "critical_friction": None if math.isnan(c2) else c2}}


def nmode_critical_boundary(
    system: BrakeSystem,
    n: int,
    splits: Sequence[float] | np.ndarray,
    *,
    modes: int = 26,
    candidates: Sequence[tuple[int, int]] | None = None,
    readings: ModelReadings = DEFAULT,
    settings: FloquetSettings = PAPER_METHOD,
    damping: ModalDamping | None = None,
    upper: float = 1.0,
    scan: int = 11,
    xtol: float = 1e-3,
    threshold: float | None = None,
    progress: Callable[[str], None] | None = None,
) -> NModeBoundary:
    """Critical friction of the (n, 0) doublet versus its split, from an analytic N-mode model.

    Parameters
    ----------
    system
        Disc, contact and operation (the contact's friction is not used).
    n
        Nodal diameters of the doublet.
    splits
        Splits in percent (each >= 0).
    modes
        Coordinates of the N-mode model: the doublet, then the other analytic
        modes lowest frequency first (:func:`~discsqueal.analysis.truncation.sets_of_size`),
        up to at least ``modes``.
    candidates
        Modes that may be added; default :func:`~discsqueal.analysis.truncation.candidate_orders`.
    readings, settings, damping
        Model readings, Floquet settings and disc modal damping (both models).
    upper, scan, xtol
        Friction search range, scan points and bisection tolerance (relative to ``upper``).
    threshold
        Exponent (1/s) above which the doublet counts as unstable in the N-mode
        model; default that of :func:`~discsqueal.analysis.truncation.critical_friction_n_mode`.
    progress
        Called with one message per split.
    """
    n = check_int("n", n, 1, 60)
    modes = check_int("modes", modes, 2, 200)
    upper = check_positive("upper", upper)
    split = check_axis("split", np.asarray(splits, float))
    cand = candidate_orders(system) if candidates is None else [tuple(c) for c in candidates]
    orders = tuple(tuple(o) for o in sets_of_size(system, n, cand, [modes])[0])
    shapes = analytic_mode_set(system.disc, orders)
    model = build_reduced_model(shapes, system.contact, system.operation.speed, system.disc.thickness)
    labels = list(model.shapes.labels)
    grp = mode_label(n, 0)
    i_cos, i_sin = labels.index(f"{grp} cos"), labels.index(f"{grp} sin")
    crit = np.full(split.size, np.nan)
    for k, s in enumerate(split):
        om = model.omegas.copy()
        om[[i_cos, i_sin]] = split_omegas(float(om[i_cos]), float(s), readings.split_on)
        crit[k] = critical_friction_n_mode(model, grp, readings=readings, settings=settings, upper=upper, scan=scan,
                                           xtol=xtol, omegas=om, damping=damping,
                                           threshold=threshold)
        if progress is not None:
            progress(f"n={n} {model.n_modes} modes split {s:g} %: mu_cr = {crit[k]:.4f}")
    two = critical_boundary(system, n, split, readings=readings, settings=settings, upper=upper, scan=max(scan, 11),
                            xtol=xtol, damping=damping)
    return NModeBoundary(n=n, split=split, critical=crit, critical_2x2=np.asarray(two.critical, float),
                         modes=model.n_modes, orders=orders, upper=float(upper), readings=readings, settings=settings)
