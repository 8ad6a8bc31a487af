"""How Floquet exponents are computed: :class:`FloquetSettings`, the one list of methods, the round-off level.

A solver is configured once and handed over whole (as scikit-fem's
``solver_eigen_scipy_sym(k=..., sigma=...)``): every function of the floquet
stage and every driver above it takes a :class:`FloquetSettings`, never its
fields one by one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..errors import check_choice, check_int

__all__ = ["FloquetSettings", "METHODS", "METHOD_HELP", "ORDER_SLACK", "OVER", "PAPER_METHOD", "RESOLUTION", "ROUNDOFF", "SAMPLES", "SPECTRA", "SPECTRUM_RTOL", "HILL_FALLBACK"]

#: Integrators, in the order they are documented (the one list: CLI, docs and code use it).
METHODS: tuple[str, ...] = ("piecewise", "magnus4", "magnus6", "hill")

#: One line per method, for ``--help`` and the docs.
METHOD_HELP: dict[str, str] = {
    "piecewise": "product of exponentials of A at left points or midpoints (the paper's method; order 2 in the multipliers)",
    "magnus4": "4th-order Magnus, two Gauss points per step (cheapest to 1e-6 on a doublet)",
    "magnus6": "6th-order Magnus, three Gauss points; needs |A| h <= 8 per step (refused below that, many steps)",
    "hill": "frequency domain: eigenvalues of the Hill matrix in the doublets' rotating frame, K harmonics, "
            "checked against K + 4 (exact for an axisymmetric disc; the fast N-mode method)",
}

#: Largest |A| h (spectral radius of A(t) times the step) at which each method
#: is used: beyond it the nested commutators of ``magnus6`` grow like
#: (|A| h)^3 and its exponents are garbage (n = 4 doublet, 720 steps: |A| h = 87,
#: exponent 2.7e4 1/s instead of 0.88).  The other methods treat the frozen
#: matrix exactly and have no such limit; their step resonances at large
#: |A| h are caught by the error estimate's consistency checks.
RESOLUTION: dict[str, float] = {"piecewise": math.inf, "magnus4": math.inf, "magnus6": 8.0, "hill": math.inf}

#: Observed-order band of the error estimate: the ratio of successive
#: step-halving differences must lie in [2^(p - 1/2), 2^(p + ORDER_SLACK[m])]
#: (``magnus6`` converges pre-asymptotically at about order 8 while |A| h > 1).
ORDER_SLACK: dict[str, float] = {"piecewise": 1.0, "magnus4": 1.0, "magnus6": 2.0, "hill": 1.0}

#: Time-stepping method that ``hill`` falls back to where its harmonics do not resolve an exponent.
HILL_FALLBACK = "magnus4"

#: Sampling points of ``piecewise``.
SAMPLES: tuple[str, ...] = ("left", "midpoint")

#: What :func:`~discsqueal.floquet.result.floquet_analysis` resolves: the least stable exponents, or all.
SPECTRA: tuple[str, ...] = ("leading", "full")

#: What one integration spans: a revolution, or the minimal period (then raised to its power).
OVER: tuple[str, ...] = ("revolution", "minimal")

#: Exponents within this many times the system's reference (vibration)
#: frequency of zero are round-off (a conservative system gives
#: |exponent| ~ 1e-13 1/s): an equivalent damping ratio of 1e-9.  The one
#: threshold of every verdict (:func:`~discsqueal.floquet.result.verdict`).
ROUNDOFF = 1e-9

#: Relative accuracy an exponent of the full spectrum must have to count as
#: resolved (:class:`~discsqueal.floquet.spectrum.FloquetSpectrum`).
SPECTRUM_RTOL = 1e-6


@dataclass(frozen=True)
class FloquetSettings:
    """Integrator settings of a Floquet analysis.

    Parameters
    ----------
    steps
        Steps k per revolution (``over="minimal"``: ``ceil(k / p)`` per minimal
        period, p periods per revolution), 1 .. 1e7.
    method
        One of :data:`METHODS`.
    sample
        ``"left"`` (the paper's Eqs. 36-38) or ``"midpoint"``; piecewise only.
    over
        ``"minimal"`` (default: integrate the shortest period and raise the
        monodromy to its power) or ``"revolution"``.
    max_steps
        With an error estimate, entries whose estimate is unresolved are
        recomputed with doubled steps up to this many per revolution
        (default 0: never raise the steps; the entry is "unresolved").
    spectrum
        ``"leading"`` (default): eigenvalues of one monodromy product, which
        resolve the least stable multipliers (the rest are flagged);
        ``"full"``: multiple shooting (:mod:`~discsqueal.floquet.shooting`),
        every exponent.
    harmonics
        ``hill`` only: truncation K of the Hill matrix (harmonics -K..K of the
        minimal period), 0 .. 400; the error estimate compares K + 4.
    max_harmonics
        ``hill`` only, with an error estimate: entries whose estimate exceeds
        ``max(1e-6 |exponent|, round-off)`` are recomputed with doubled
        harmonics (quadrupled where the estimate exceeds that by more than
        :data:`~discsqueal.floquet.result.HILL_JUMP`) up to this many; entries still unresolved then are computed
        by :data:`HILL_FALLBACK` at ``steps`` (with ``max_steps``).  Default 48.
    """

    steps: int = 720
    method: str = "piecewise"
    sample: str = "left"
    over: str = "minimal"
    max_steps: int = 0
    spectrum: str = "leading"
    harmonics: int = 12
    max_harmonics: int = 48

    def __post_init__(self) -> None:
        object.__setattr__(self, "harmonics", check_int("harmonics", self.harmonics, 0, 400))
        object.__setattr__(self, "max_harmonics", check_int("max_harmonics", self.max_harmonics, 0, 400))
        object.__setattr__(self, "steps", check_int("steps", self.steps, 1, 10**7))
        object.__setattr__(self, "max_steps", check_int("max_steps", self.max_steps, 0, 10**7))
        check_choice("spectrum", self.spectrum, SPECTRA)
        check_choice("method", self.method, METHODS)
        check_choice("sample", self.sample, SAMPLES)
        check_choice("over", self.over, OVER)

    def with_(self, **changes: object) -> "FloquetSettings":
        return replace(self, **changes)

    def describe(self) -> dict[str, object]:
        """Plain dict for JSON and netCDF attributes."""
        return {"steps": self.steps, "method": self.method, "sample": self.sample, "over": self.over,
                "max_steps": self.max_steps, "spectrum": self.spectrum,
                **({"harmonics": self.harmonics, "max_harmonics": self.max_harmonics} if self.method == "hill" else {})}


#: The paper's method: piecewise-constant exponentials at left points, k = 720 per revolution.
PAPER_METHOD = FloquetSettings()
