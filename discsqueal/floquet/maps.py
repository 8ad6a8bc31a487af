r"""Stability maps and stability boundaries of the doublet model.

A map evaluates the largest Floquet exponent on a grid of two parameters, one
of them usually the split :math:`\varepsilon_n` (percent), the other the friction
coefficient, the contact angle (deg) or the contact stiffness (N/m^3).  The
whole grid is one batched :class:`~discsqueal.reduced.periodic.PeriodicSystem`
(the model is affine in k_c, p_o, mu and the frequencies), so the Floquet
integrator runs vectorised over grid points and time steps; only a change of
contact geometry (angle) rebuilds the quadrature, once per angle value.

The boundary :math:`\mu_{cr}(\varepsilon)` is found by root finding on the
exponent (vectorised bracketing scan plus bisection over all splits at once), not by contouring.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import ParameterError, check_choice, check_int, check_positive
from ..parameters import BrakeSystem
from ..reduced.doublet import doublet_reduced_model, split_omegas
from ..reduced.modes import analytic_doublet
from ..reduced.model import periodic_system
from ..reduced.periodic import PeriodicSystem
from ..reduced.readings import DEFAULT, ModelReadings
from .result import floquet_analysis

#: Map axes: name -> (unit shown, contact field, conversion to SI)
AXES: dict[str, tuple[str, str | None, float]] = {
    "split": ("%", None, 1.0),
    "friction": ("", "friction", 1.0),
    "angle": ("deg", "angle", math.pi / 180.0),
    "stiffness": ("N/m^3", "stiffness", 1.0),
    "pre_stress": ("Pa", "pre_stress", 1.0),
}

#: The paper's ranges (Figs. 4-6): split 0..1 %, mu 0..1, angle 10..90 deg, k_c 0..1e11 N/m^3.
PAPER_RANGES = {
    "split": (0.0, 1.0),
    "friction": (0.0, 1.0),
    "angle": (10.0, 90.0),
    "stiffness": (0.0, 1.0e11),
}

Progress = Callable[[int, int], None]

#: Exponents within this many times the doublet frequency of zero are round-off
#: (a conservative system gives |exponent| ~ 1e-13 1/s); they count as stable.
#: It corresponds to an equivalent damping ratio of 1e-9.
ROUNDOFF = 1e-9


@dataclass(frozen=True, eq=False)
class FloquetSettings:
    """How exponents are computed: ``steps`` per revolution, integrator, sampling."""

    steps: int = 720
    method: str = "piecewise"
    sample: str = "left"
    over: str = "minimal"

    def __post_init__(self) -> None:
        check_int("steps", self.steps, 1, 10**7)
        check_choice("method", self.method, ("piecewise", "magnus4", "magnus6", "interaction"))
        check_choice("sample", self.sample, ("left", "midpoint"))
        check_choice("over", self.over, ("revolution", "minimal"))


PAPER_METHOD = FloquetSettings()


@dataclass(frozen=True, eq=False)
class StabilityMap:
    """Largest Floquet exponent over a 2-D parameter grid of one doublet.

    ``exponent[iy, ix]`` (1/s) at ``y_values[iy]``, ``x_values[ix]`` in the
    axis units of :data:`AXES`; ``damping_ratio`` likewise.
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
    attrs: dict = field(default_factory=dict)
    error: np.ndarray | None = None

    @property
    def threshold(self) -> float:
        """Exponent (1/s) above which a point counts as unstable (round-off guard)."""
        return float(self.attrs.get("threshold", 0.0))

    @property
    def unstable(self) -> np.ndarray:
        return self.exponent > self.threshold

    @property
    def marginal(self) -> np.ndarray:
        """Points whose exponent is within its error estimate (or the round-off threshold) of zero."""
        err = np.zeros_like(self.exponent) if self.error is None else np.nan_to_num(self.error)
        return np.abs(self.exponent) <= np.maximum(err, self.threshold)

    def to_xarray(self):  # noqa: ANN201 - xarray optional at import
        import xarray as xr

        xu, yu = AXES[self.x_name][0], AXES[self.y_name][0]
        ds = xr.Dataset(
            {
                "floquet_exponent": ((self.y_name, self.x_name), self.exponent, {"units": "1/s", "long_name": "largest Floquet exponent"}),
                "damping_ratio": ((self.y_name, self.x_name), self.damping_ratio, {"units": "1", "long_name": "equivalent damping ratio"}),
                "unstable": ((self.y_name, self.x_name), self.unstable.astype("i1")),
                "marginal": ((self.y_name, self.x_name), self.marginal.astype("i1"),
                             {"long_name": "exponent within its error estimate of zero"}),
                **({} if self.error is None else {"exponent_error": ((self.y_name, self.x_name), self.error,
                                                                    {"units": "1/s", "long_name": "discretisation error estimate (step halving)"})}),
            },
            coords={
                self.x_name: (self.x_name, self.x_values, {"units": xu}),
                self.y_name: (self.y_name, self.y_values, {"units": yu}),
            },
            attrs={
                "nodal_diameters": self.n,
                **{f"readings_{k}": v for k, v in self.readings.describe().items()},
                "steps": self.settings.steps,
                "method": self.settings.method,
                "sample": self.settings.sample,
                "speed_rad_s": self.system.operation.speed,
                "friction": self.system.contact.friction,
                "contact_angle_deg": self.system.contact.angle_deg,
                "contact_stiffness_N_m3": self.system.contact.stiffness,
                "pre_stress_Pa": self.system.contact.pre_stress,
                **self.attrs,
            },
        )
        return ds


def _check_axis(name: str, which: str) -> None:
    check_choice(which, name, tuple(AXES))


def _grid_systems(
    system: BrakeSystem, n: int, values: dict[str, np.ndarray], readings: ModelReadings, model=None
) -> PeriodicSystem:
    """One batched system for broadcastable parameter arrays (no angle axis)."""
    if model is None:
        model = doublet_reduced_model(system, n)
    split = values.get("split", 0.0)
    om = split_omegas(model.omegas[0], split, readings.split_on)
    kw = {k: values[k] for k in ("friction", "stiffness", "pre_stress") if k in values}
    return periodic_system(model, omegas=om, readings=readings, **kw)


def exponents_on_grid(
    system: BrakeSystem,
    n: int,
    values: dict[str, np.ndarray],
    *,
    readings: ModelReadings = DEFAULT,
    settings: FloquetSettings = PAPER_METHOD,
    chunk: int = 4096,
    progress: Progress | None = None,
    model=None,
    error_estimate: bool = False,
) -> tuple[np.ndarray, ...]:
    """Largest exponent and damping ratio (and its error estimate) for broadcastable parameter arrays (SI, split in %)."""
    arrays = {k: np.asarray(v, float) for k, v in values.items()}
    shape = np.broadcast_shapes(*(a.shape for a in arrays.values())) if arrays else ()
    flat = {k: np.broadcast_to(a, shape).reshape(-1) for k, a in arrays.items()}
    total = int(np.prod(shape)) if shape else 1
    expo = np.empty(total)
    zeta = np.empty(total)
    err = np.full(total, np.nan)
    if model is None:
        model = doublet_reduced_model(system, n)
    for start in range(0, total, chunk):
        sl = slice(start, min(total, start + chunk))
        ps = _grid_systems(system, n, {k: v[sl] for k, v in flat.items()}, readings, model)
        res = floquet_analysis(ps, settings.steps, method=settings.method, sample=settings.sample,
                               form=readings.state_form, over=settings.over, error_estimate=error_estimate)
        expo[sl] = res.floquet_exponent
        zeta[sl] = res.damping_ratio
        if error_estimate:
            err[sl] = res.error_estimate
        if progress is not None:
            progress(sl.stop, total)
    if error_estimate:
        return expo.reshape(shape), zeta.reshape(shape), err.reshape(shape)
    return expo.reshape(shape), zeta.reshape(shape)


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
) -> StabilityMap:
    """Largest Floquet exponent over the grid ``x`` (columns) by ``y`` (rows).

    With ``error_estimate`` (default) every point also carries the step-halving
    estimate of its discretisation error (half as many steps once more, about
    1.5 times the cost), and :attr:`StabilityMap.marginal` flags the points
    whose verdict is within that error of zero.

    Parameters
    ----------
    system
        Nominal parameters (those not on an axis).
    n
        Nodal diameters of the doublet.
    x, y
        ``(axis name, values)`` with names from :data:`AXES`, values in the
        axis units (split in %, angle in deg, SI otherwise).
    """
    n = check_int("n", n, 1, 60)
    (xn, xv), (yn, yv) = x, y
    _check_axis(xn, "x axis")
    _check_axis(yn, "y axis")
    if xn == yn:
        raise ParameterError("y axis", yn, "", f"an axis other than {xn!r}")
    xv = np.asarray(xv, float).reshape(-1)
    yv = np.asarray(yv, float).reshape(-1)
    for nm, v in ((xn, xv), (yn, yv)):
        if v.size == 0 or not np.all(np.isfinite(v)):
            raise ParameterError(f"{nm} values", v.tolist(), AXES[nm][0], "a non-empty list of finite numbers")
        if nm != "split" and np.any(v < 0):
            raise ParameterError(f"{nm} values", float(v.min()), AXES[nm][0], ">= 0")
        if nm == "split" and np.any(np.abs(v) >= 100):
            raise ParameterError("split values", float(np.abs(v).max()), "%", "(-100, 100)")
        if nm == "angle" and np.any((v <= 0) | (v >= 360)):
            raise ParameterError("angle values", float(v[(v <= 0) | (v >= 360)][0]), "deg", "(0, 360)")
    X, Y = np.meshgrid(xv, yv)
    if "angle" in (xn, yn):
        other, ov, angles = (yn, Y, X) if xn == "angle" else (xn, X, Y)
        ang_vals = xv if xn == "angle" else yv
        expo = np.empty(X.shape)
        zeta = np.empty(X.shape)
        errs = np.full(X.shape, np.nan)
        for k, a in enumerate(ang_vals):
            sys_a = system.with_contact(angle=math.radians(a))
            sel = np.isclose(angles, a, rtol=0, atol=0)
            out = exponents_on_grid(sys_a, n, {other: ov[sel] * AXES[other][2]}, readings=readings, settings=settings,
                                    error_estimate=error_estimate)
            expo[sel], zeta[sel] = out[0], out[1]
            if error_estimate:
                errs[sel] = out[2]
            if progress is not None:
                progress(k + 1, ang_vals.size)
    else:
        vals = {xn: X, yn: Y}
        vals = {k: v * AXES[k][2] for k, v in vals.items()}
        out = exponents_on_grid(system, n, vals, readings=readings, settings=settings, progress=progress,
                                error_estimate=error_estimate)
        expo, zeta = out[0], out[1]
        errs = out[2] if error_estimate else None
    thr = ROUNDOFF * analytic_doublet(system.disc, n).omegas[0]  # cached mode, no quadrature
    return StabilityMap(n=n, x_name=xn, x_values=xv, y_name=yn, y_values=yv, exponent=expo, damping_ratio=zeta,
                        readings=readings, settings=settings, system=system, attrs={"threshold": thr},
                        error=errs if error_estimate else None)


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


def critical_value(
    systems: Callable[[np.ndarray], PeriodicSystem],
    *,
    upper: float,
    threshold: float,
    scan: int = 41,
    xtol: float = 1e-6,
    settings: FloquetSettings = PAPER_METHOD,
    form: str = "exact",
    batch: int = 1,
    progress: Progress | None = None,
) -> np.ndarray:
    """Smallest parameter value in ``[0, upper]`` with exponent above ``threshold``.

    ``systems(values)`` maps an array of shape ``(batch, k)`` of parameter
    values to a batched :class:`PeriodicSystem` of that shape (row ``b`` is the
    ``b``-th independent problem, e.g. one split).  A vectorised scan over
    ``scan`` values brackets the first crossing of every row; vectorised
    bisection refines it to ``xtol * upper``.  NaN where no crossing exists.
    """
    scan = check_int("scan", scan, 3, 10**5)
    upper = check_positive("upper", upper)

    def expo(vals: np.ndarray) -> np.ndarray:
        ps = systems(vals)
        return floquet_analysis(ps, settings.steps, method=settings.method, sample=settings.sample,
                                form=form, over=settings.over).floquet_exponent

    grid = np.linspace(0.0, upper, scan)
    E = expo(np.broadcast_to(grid, (batch, scan)))
    crit = np.full(batch, np.nan)
    pos = E > threshold
    has = pos.any(axis=1)
    first = np.argmax(pos, axis=1)
    crit[has & (first == 0)] = 0.0
    idx = np.flatnonzero(has & (first > 0))
    if idx.size:
        a = grid[first[idx] - 1].copy()
        b = grid[first[idx]].copy()
        n_iter = int(np.ceil(np.log2(max((grid[1] - grid[0]) / (xtol * upper), 1.0))))
        full = np.zeros((batch, 1))
        for it in range(n_iter):
            c = 0.5 * (a + b)
            full[idx, 0] = c
            fc = expo(full)[idx, 0]
            up = fc > threshold
            b = np.where(up, c, b)
            a = np.where(up, a, c)
            if progress is not None:
                progress(it + 1, n_iter)
        crit[idx] = 0.5 * (a + b)
    return crit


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
) -> StabilityBoundary:
    """Smallest value of ``parameter`` (friction or stiffness) at which the doublet goes unstable.

    A vectorised scan over ``scan`` values in ``[0, upper]`` brackets the first
    sign change of the largest exponent for every split; bisection
    (vectorised over splits) then refines it to ``xtol * upper``
    (:func:`critical_value`).
    """
    check_choice("parameter", parameter, ("friction", "stiffness"))
    if upper is None:
        upper = PAPER_RANGES[parameter][1]
    upper = check_positive("upper", upper, AXES[parameter][0])
    splits = np.asarray(splits, float).reshape(-1)
    model = doublet_reduced_model(system, n)
    om = split_omegas(model.omegas[0], splits, readings.split_on)[:, None, :]

    def systems(vals: np.ndarray) -> PeriodicSystem:
        return periodic_system(model, omegas=om, readings=readings, **{parameter: vals})

    crit = critical_value(systems, upper=upper, threshold=ROUNDOFF * model.omegas[0], scan=scan, xtol=xtol,
                          settings=settings, form=readings.state_form, batch=splits.size, progress=progress)
    return StabilityBoundary(n=n, split=splits, parameter=parameter, critical=crit, upper=upper, readings=readings, settings=settings)
