r"""Stability maps and stability boundaries of the doublet model.

A map evaluates the largest Floquet exponent on a grid of two quantities of
the registry (:data:`~discsqueal.quantities.VARIABLE`: split in %, friction,
contact angle and centre in deg, contact stiffness, pre-stress, speed), in
one batched periodic system per value of the axes that change the model
(:func:`~discsqueal.analysis.grid.exponents_on_grid`).

The boundary :math:`\mu_{cr}(\varepsilon)` is found by root finding on the
exponent (:func:`~discsqueal.analysis.critical.critical_value`), not by contouring.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..errors import ParameterError, check_choice, check_int
from ..floquet.result import roundoff_threshold
from ..floquet.settings import PAPER_METHOD, FloquetSettings
from ..parameters import BrakeSystem, ModalDamping
from ..quantities import QUANTITIES
from ..reduced.doublet import doublet_reduced_model
from ..reduced.readings import DEFAULT, ModelReadings
from .critical import critical_value
from .grid import check_axis, doublet_grid, exponents_on_grid

__all__ = ["PAPER_RANGES", "StabilityBoundary", "StabilityMap", "critical_boundary", "stability_map"]

#: The paper's ranges (Figs. 4-6): split 0..1 %, mu 0..1, angle 10..90 deg, k_c 0..1e11 N/m^3.
PAPER_RANGES = {
    "split": (0.0, 1.0),
    "friction": (0.0, 1.0),
    "angle": (10.0, 90.0),
    "stiffness": (0.0, 1.0e11),
}

Progress = Callable[[int, int], None]


@dataclass(frozen=True, eq=False)
class StabilityMap:
    """Largest Floquet exponent over a 2-D parameter grid of one doublet.

    ``exponent[iy, ix]`` (1/s) at ``y_values[iy]``, ``x_values[ix]`` in the
    display units of the registry; ``damping_ratio``, ``error`` (step-halving
    estimate), ``threshold`` (round-off level) and ``verdict`` likewise.
    """

    n: int
    x_name: str
    x_values: np.ndarray
    y_name: str
    y_values: np.ndarray
    exponent: np.ndarray
    damping_ratio: np.ndarray
    readings: ModelReadings
    settings: FloquetSettings
    system: BrakeSystem
    verdict: np.ndarray
    threshold: np.ndarray
    error: np.ndarray | None = None
    attrs: dict = field(default_factory=dict)

    @property
    def unstable(self) -> np.ndarray:
        return self.verdict == "unstable"

    @property
    def marginal(self) -> np.ndarray:
        """Points whose exponent is within its error estimate (or the round-off threshold) of zero."""
        return self.verdict == "marginal"

    @property
    def stable(self) -> np.ndarray:
        return self.verdict == "stable"

    def to_xarray(self) -> Any:
        import xarray as xr

        dims = (self.y_name, self.x_name)
        data = {
            "floquet_exponent": (dims, self.exponent, {"units": "1/s", "long_name": "largest Floquet exponent"}),
            "damping_ratio": (dims, self.damping_ratio, {"units": "1", "long_name": "equivalent damping ratio"}),
            "unstable": (dims, self.unstable.astype("i1")),
            "marginal": (dims, self.marginal.astype("i1"), {"long_name": "exponent within its error estimate of zero"}),
            "threshold": (dims, self.threshold, {"units": "1/s", "long_name": "round-off level of the exponent"}),
        }
        if self.error is not None:
            data["exponent_error"] = (dims, self.error, {"units": "1/s",
                                                         "long_name": "discretisation error estimate (step halving)"})
        c = self.system.contact
        return xr.Dataset(
            data,
            coords={
                self.x_name: (self.x_name, self.x_values, {"units": QUANTITIES[self.x_name].unit}),
                self.y_name: (self.y_name, self.y_values, {"units": QUANTITIES[self.y_name].unit}),
            },
            attrs={
                "nodal_diameters": self.n,
                **{f"readings_{k}": v for k, v in self.readings.describe().items()},
                **self.settings.describe(),
                "speed_rad_s": self.system.operation.speed,
                "friction": c.friction,
                "contact_angle_deg": c.angle_deg,
                "contact_stiffness_N_m3": c.stiffness,
                "pre_stress_Pa": c.pre_stress,
                **self.attrs,
            },
        )


def stability_map(
    system: BrakeSystem,
    n: int,
    x: tuple[str, np.ndarray],
    y: tuple[str, np.ndarray],
    *,
    readings: ModelReadings = DEFAULT,
    settings: FloquetSettings = PAPER_METHOD,
    progress: Progress | None = None,
    error_estimate: bool = True,
    damping: ModalDamping | None = None,
) -> StabilityMap:
    """Largest Floquet exponent over the grid ``x`` (columns) by ``y`` (rows).

    ``damping`` is the modal damping of the disc modes (None: the paper's undamped
    disc).  With ``error_estimate`` (default) every point also carries the
    estimate of its discretisation error (half as many steps once more, about
    1.5 times the cost); the verdict of a point within that error of zero is
    ``"marginal"``.

    Parameters
    ----------
    system
        Nominal parameters (those not on an axis).
    n
        Nodal diameters of the doublet.
    x, y
        ``(quantity name, values)`` with names from
        :data:`~discsqueal.quantities.VARIABLE`, values in display units.
    """
    n = check_int("n", n, 1, 60)
    (xn, xv), (yn, yv) = x, y
    xv = check_axis(xn, xv, "x axis")
    yv = check_axis(yn, yv, "y axis")
    if xn == yn:
        raise ParameterError("y axis", yn, "", f"an axis other than {xn!r}")
    X, Y = np.meshgrid(xv, yv)
    g = exponents_on_grid(system, n, {xn: X, yn: Y}, readings=readings, settings=settings,
                          error_estimate=error_estimate, progress=progress, damping=damping)
    return StabilityMap(n=n, x_name=xn, x_values=xv, y_name=yn, y_values=yv, exponent=g.exponent,
                        damping_ratio=g.damping_ratio, readings=readings, settings=settings, system=system,
                        verdict=g.verdict, threshold=g.threshold, error=g.error)


@dataclass(frozen=True, eq=False)
class StabilityBoundary:
    """Critical value of ``parameter`` versus split (NaN where no crossing in range)."""

    n: int
    split: np.ndarray
    parameter: str
    critical: np.ndarray
    upper: float
    readings: ModelReadings
    settings: FloquetSettings

    def minimum(self) -> tuple[float, float]:
        """(split, critical value) at the smallest critical value (NaN if none)."""
        if not np.any(np.isfinite(self.critical)):
            return float("nan"), float("nan")
        k = int(np.nanargmin(self.critical))
        return float(self.split[k]), float(self.critical[k])

    @property
    def stable_everywhere(self) -> bool:
        """No crossing up to :attr:`upper` at any split."""
        return not bool(np.any(np.isfinite(self.critical)))


def critical_boundary(
    system: BrakeSystem,
    n: int,
    splits: np.ndarray,
    *,
    parameter: str = "friction",
    upper: float | None = None,
    scan: int = 41,
    xtol: float = 1e-6,
    readings: ModelReadings = DEFAULT,
    settings: FloquetSettings = PAPER_METHOD,
    progress: Progress | None = None,
    damping: ModalDamping | None = None,
) -> StabilityBoundary:
    """Smallest value of ``parameter`` (friction or stiffness) at which the doublet goes unstable, per split.

    One vectorised :func:`~discsqueal.analysis.critical.critical_value` over
    all splits; ``upper`` defaults to the paper's range.
    """
    check_choice("parameter", parameter, ("friction", "stiffness"))
    q = QUANTITIES[parameter]
    upper = q.check(PAPER_RANGES[parameter][1] if upper is None else upper, "upper")
    if not upper > 0:
        raise ParameterError("upper", upper, q.unit, "> 0")
    splits = check_axis("split", splits)
    model = doublet_reduced_model(system, n)

    def systems(vals: np.ndarray) -> Any:
        return doublet_grid(system, n, {"split": splits[:, None], parameter: vals}, readings=readings, model=model,
                            damping=damping)

    def expo(vals: np.ndarray) -> np.ndarray:
        from ..floquet.result import floquet_analysis

        return floquet_analysis(systems(vals), settings).floquet_exponent

    thr = roundoff_threshold(systems(np.zeros((splits.size, 1))))[:, 0]
    crit = critical_value(expo, upper=upper, threshold=thr, scan=scan, xtol=xtol, batch=splits.size,
                          progress=progress)
    return StabilityBoundary(n=n, split=splits, parameter=parameter, critical=crit, upper=upper, readings=readings,
                             settings=settings)
