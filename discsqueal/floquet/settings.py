"""How Floquet exponents are computed: :class:`FloquetSettings`, the one list of methods, the round-off level.

A solver is configured once and handed over whole (as scikit-fem's
``solver_eigen_scipy_sym(k=..., sigma=...)``): every function of the floquet
stage and every driver above it takes a :class:`FloquetSettings`, never its
fields one by one.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import check_choice, check_int

__all__ = ["FloquetSettings", "METHODS", "METHOD_HELP", "OVER", "PAPER_METHOD", "ROUNDOFF", "SAMPLES"]

#: Integrators, in the order they are documented (the one list: CLI, docs and code use it).
METHODS: tuple[str, ...] = ("piecewise", "magnus4", "magnus6", "interaction")

#: One line per method, for ``--help`` and the docs.
METHOD_HELP: dict[str, str] = {
    "piecewise": "product of exponentials of A at left points or midpoints (the paper's method; order 2 in the multipliers)",
    "magnus4": "4th-order Magnus, two Gauss points per step (cheapest to 1e-6 on a doublet)",
    "magnus6": "6th-order Magnus, three Gauss points; needs |A| h resolved (many steps)",
    "interaction": "4th-order exponential integrator in the interaction picture of the mean state matrix",
}

#: Sampling points of ``piecewise``.
SAMPLES: tuple[str, ...] = ("left", "midpoint")

#: What one integration spans: a revolution, or the minimal period (then raised to its power).
OVER: tuple[str, ...] = ("revolution", "minimal")

#: Exponents within this many times the system's reference (vibration)
#: frequency of zero are round-off (a conservative system gives
#: |exponent| ~ 1e-13 1/s): an equivalent damping ratio of 1e-9.  The one
#: threshold of every verdict (:func:`~discsqueal.floquet.result.verdict`).
ROUNDOFF = 1e-9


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
    """

    steps: int = 720
    method: str = "piecewise"
    sample: str = "left"
    over: str = "minimal"

    def __post_init__(self) -> None:
        object.__setattr__(self, "steps", check_int("steps", self.steps, 1, 10**7))
        check_choice("method", self.method, METHODS)
        check_choice("sample", self.sample, SAMPLES)
        check_choice("over", self.over, OVER)

    def with_(self, **changes: object) -> "FloquetSettings":
        return replace(self, **changes)

    def describe(self) -> dict[str, object]:
        """Plain dict for JSON and netCDF attributes."""
        return {"steps": self.steps, "method": self.method, "sample": self.sample, "over": self.over}


#: The paper's method: piecewise-constant exponentials at left points, k = 720 per revolution.
PAPER_METHOD = FloquetSettings()
