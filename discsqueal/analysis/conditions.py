"""What an analysis is run under: contact, operation and analysis settings (data only).

Files are read into these dataclasses at the edge (:mod:`discsqueal.files`);
Python users build them directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ..errors import ParameterError, check_choice
from ..floquet.settings import FloquetSettings
from ..parameters import DEFAULT_DAMPING, Contact, ModalDamping, Operation, Pad
from ..quantities import QUANTITIES
from ..reduced.readings import READINGS_PRESETS, ModelReadings
from .fe import ELEMENTS

__all__ = ["AnalysisSettings", "Conditions"]


@dataclass(frozen=True)
class AnalysisSettings:
    """What ``discsqueal analyse`` computes, besides the geometry and the contact.

    Parameters
    ----------
    band_hz
        ``(low, high)``: the doublets analysed are those with both frequencies in the band.
    readings
        :class:`~discsqueal.reduced.readings.ModelReadings` (default: the ``derived`` preset).
    floquet
        :class:`~discsqueal.floquet.settings.FloquetSettings` (default: Hill's method, error-checked,
        refined and with a time-stepping fallback where a truncation does not resolve an exponent;
        ``method="piecewise"``, k = 720, is the paper's).  On the FE-backed ring-hole 2x2 its critical
        friction is 0.31919, magnus4 at 2880 steps 0.31919, piecewise 720 0.31909
        (``tests/test_hill.py``).
    critical_friction
        Also find the critical friction coefficient of each doublet.
    friction_max
        Upper end of the critical-friction search.
    n_mode
        Also run the N-mode model of all modes below the top of the band.
    element
        Kirchhoff plate element, ``"argyris"`` or ``"morley"``.
    mesh_error
        Estimate FE frequency and split errors from one coarser solve.
    tolerance
        Relative change of the critical friction over the last two rungs of the
        mode-count ladder that counts as converged (default 1 %).
    ladder
        Cutoffs of the ladder's N-mode rungs, in multiples of the top of the band.
    """

    band_hz: tuple[float, float] = (0.0, 15000.0)
    readings: ModelReadings = field(default_factory=lambda: READINGS_PRESETS["derived"])
    floquet: FloquetSettings = field(default_factory=lambda: FloquetSettings(method="hill"))
    critical_friction: bool = True
    friction_max: float = 1.0
    n_mode: bool = True
    element: str = "argyris"
    mesh_error: bool = True
    tolerance: float = 0.01
    ladder: tuple[float, ...] = (1.0, 1.5, 2.0, 2.5, 3.0)

    def __post_init__(self) -> None:
        try:
            lo, hi = (float(x) for x in self.band_hz)
        except (TypeError, ValueError):
            raise ParameterError("analysis.band_hz", self.band_hz, "Hz", "[low, high]") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
            raise ParameterError("analysis.band_hz", [lo, hi], "Hz", "[low, high] with 0 <= low < high")
        object.__setattr__(self, "band_hz", (lo, hi))
        if not isinstance(self.readings, ModelReadings):
            raise ParameterError("analysis.readings", self.readings, "", "a ModelReadings")
        if not isinstance(self.floquet, FloquetSettings):
            raise ParameterError("analysis.floquet", self.floquet, "", "a FloquetSettings")
        object.__setattr__(self, "friction_max", QUANTITIES["friction_max"].check(self.friction_max, "analysis.friction_max"))
        check_choice("analysis.element", self.element, ELEMENTS)
        object.__setattr__(self, "tolerance", QUANTITIES["tolerance"].check(self.tolerance, "analysis.tolerance"))
        lad = tuple(float(x) for x in self.ladder)
        if not lad or any(not (1.0 <= x <= 10.0) for x in lad) or list(lad) != sorted(set(lad)):
            raise ParameterError("analysis.ladder", list(lad), "x band top", "increasing factors in [1, 10]")
        object.__setattr__(self, "ladder", lad)

    @property
    def solve_top_hz(self) -> float:
        """Top of the FE solve: the largest ladder cutoff (+3 %)."""
        return self.band_hz[1] * max(self.ladder) * 1.03

    def with_(self, **changes: object) -> "AnalysisSettings":
        return replace(self, **changes)


@dataclass(frozen=True)
class Conditions:
    """Contact, operation, disc damping and analysis settings of one analysis; ``source`` names where they came from.

    ``damping`` defaults to :data:`~discsqueal.parameters.DEFAULT_DAMPING`
    (modal damping ratio 2e-4); the paper's undamped model is
    :data:`~discsqueal.parameters.NO_DAMPING`.  ``pad`` (default None: the
    grounded massless pad) makes the pad a rigid body on its mount
    (:class:`~discsqueal.parameters.Pad`, docs/pad_and_mechanisms.md).
    """

    contact: Contact
    operation: Operation
    analysis: AnalysisSettings = field(default_factory=AnalysisSettings)
    source: str = "<python>"
    damping: ModalDamping = DEFAULT_DAMPING
    pad: Pad | None = None

    def with_(self, **changes: object) -> "Conditions":
        return replace(self, **changes)
