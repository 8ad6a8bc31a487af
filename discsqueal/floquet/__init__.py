"""Floquet stage: monodromy matrices, multipliers, exponents.

``monodromy(system, steps, method=...)``  scaled monodromy over a revolution
``floquet_analysis(system, ...)``         -> :class:`FloquetResult`
"""

from .monodromy import METHODS, OVER, SAMPLES, Monodromy, monodromy
from .result import FloquetResult, floquet_analysis, log_multipliers

__all__ = [
    "METHODS",
    "OVER",
    "SAMPLES",
    "FloquetResult",
    "Monodromy",
    "floquet_analysis",
    "log_multipliers",
    "monodromy",
]
