"""Floquet stage: monodromy matrices, multipliers, exponents, verdicts.

``FloquetSettings(steps, method, sample, over)``   how (one object, handed over whole)
``monodromy(system, settings)``                    scaled monodromy over a revolution
``floquet_analysis(system, settings)``             -> :class:`FloquetResult` (with its verdict)
``verdict(exponent, error, threshold)``            the one stable / marginal / unstable rule

The kernels here import only :mod:`discsqueal.reduced.periodic` and
:mod:`discsqueal.errors`; loops over physical parameters live in
:mod:`discsqueal.analysis`.
"""

from .monodromy import Monodromy, monodromy
from .result import VERDICTS, FloquetResult, floquet_analysis, log_multipliers, roundoff_threshold, verdict
from .settings import METHODS, OVER, PAPER_METHOD, ROUNDOFF, SAMPLES, FloquetSettings

__all__ = [
    "METHODS",
    "OVER",
    "PAPER_METHOD",
    "ROUNDOFF",
    "SAMPLES",
    "VERDICTS",
    "FloquetResult",
    "FloquetSettings",
    "Monodromy",
    "floquet_analysis",
    "log_multipliers",
    "monodromy",
    "roundoff_threshold",
    "verdict",
]
