r"""Frozen-time complex eigenvalue analysis (CEA) and its comparison with Floquet.

A commercial CEA (Abaqus ``*COMPLEX FREQUENCY``, ANSYS QRDAMP/UNSYM) freezes
the geometry at one rotation angle and reports the eigenvalues of the
constant-coefficient system found there.  For a :class:`PeriodicSystem` that is

.. math::

    \lambda_k(t)\ :\ \det\big(A(t) - \lambda I\big) = 0,\qquad
    A(t)=\begin{bmatrix}0&\omega_s I\\-K(t)/\omega_s&-C(t)\end{bmatrix},

evaluated at rotation angles :math:`\Omega t` over one period (the exact state
form; the scaling by :math:`\omega_s` does not change the eigenvalues).  A CEA
alarm is :math:`\max_t\max_k\operatorname{Re}\lambda_k(t) > 0`; the
time-averaged verdict uses :math:`\langle\max_k\operatorname{Re}\lambda_k\rangle_t`.

For the doublet the matrices depend on time only through
:math:`\cos 2n\Omega t,\ \sin 2n\Omega t`: the frozen matrices repeat every
:math:`\pi/n` of rotation, so angles over the minimal period
:math:`T_n = 2\pi/(2n\Omega)` suffice (``over="minimal"``, the default).

:func:`cea_floquet_map` puts the CEA verdict next to the Floquet verdict of
:func:`~discsqueal.floquet.maps.stability_map` on the same grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError, check_choice, check_int
from ..parameters import BrakeSystem
from ..reduced.doublet import doublet_system
from ..reduced.periodic import PeriodicSystem
from ..reduced.readings import DEFAULT, ModelReadings
from .maps import AXES, PAPER_METHOD, ROUNDOFF, FloquetSettings, stability_map

__all__ = ["AGREEMENT", "CeaFloquetMap", "FrozenResult", "cea_floquet_map", "frozen_eigenvalues"]

#: Categories of :attr:`CeaFloquetMap.agreement` (code = index).
AGREEMENT: tuple[str, ...] = (
    "both stable",
    "both unstable",
    "CEA alarm, Floquet stable",
    "Floquet unstable, CEA stable",
)


@dataclass(frozen=True, eq=False)
class FrozenResult:
    r"""Eigenvalues of the frozen state matrix at rotation angles over one period.

    Attributes
    ----------
    times
        Freezing times t in s, shape ``(n_angles,)`` (endpoint excluded).
    angle_deg
        Rotation angles :math:`\Omega t` in degrees, shape ``(n_angles,)``.
    eigenvalues
        Complex, 1/s, shape ``batch + (n_angles, N)``, sorted by decreasing
        real part at each angle.
    threshold
        Real part (1/s) above which an eigenvalue counts as unstable
        (``ROUNDOFF * frequency_scale``, the Floquet maps' round-off guard).
    """

    times: np.ndarray
    angle_deg: np.ndarray
    eigenvalues: np.ndarray
    threshold: float

    @property
    def max_real_vs_angle(self) -> np.ndarray:
        r""":math:`\max_k\operatorname{Re}\lambda_k(t)` in 1/s, shape ``batch + (n_angles,)``."""
        return self.eigenvalues[..., 0].real

    @property
    def max_real(self) -> np.ndarray:
        """Largest real part over all angles, 1/s, shape ``batch``: the CEA worst case."""
        return np.max(self.max_real_vs_angle, axis=-1)

    @property
    def mean_real(self) -> np.ndarray:
        """Period average of the largest real part, 1/s, shape ``batch``."""
        return np.mean(self.max_real_vs_angle, axis=-1)

    @property
    def worst_eigenvalue(self) -> np.ndarray:
        """The frozen eigenvalue with the largest real part over all angles, shape ``batch``."""
        j = np.argmax(self.max_real_vs_angle, axis=-1)
        lead = self.eigenvalues[..., 0]
        return np.take_along_axis(lead, j[..., None], axis=-1)[..., 0]

    @property
    def damping_ratio(self) -> np.ndarray:
        r"""Equivalent damping ratio :math:`-\operatorname{Re}\lambda/|\lambda|` of :attr:`worst_eigenvalue`."""
        lam = self.worst_eigenvalue
        with np.errstate(divide="ignore", invalid="ignore"):
            return -lam.real / np.abs(lam)

    @property
    def unstable_any(self) -> np.ndarray:
        """CEA alarm: unstable at some frozen angle (bool, shape ``batch``)."""
        return self.max_real > self.threshold

    @property
    def unstable_mean(self) -> np.ndarray:
        """Unstable on the period average of the largest real part (bool, shape ``batch``)."""
        return self.mean_real > self.threshold


def frozen_eigenvalues(
    system: PeriodicSystem,
    n_angles: int = 64,
    *,
    over: str = "minimal",
    threshold: float | None = None,
) -> FrozenResult:
    r"""Frozen-time complex eigenvalues of a (batched) periodic system.

    Parameters
    ----------
    system
        :math:`\ddot q + C(t)\dot q + K(t)q = 0`, any batch shape.
    n_angles
        Number of equally spaced freezing times over the period (>= 1).
    over
        ``"minimal"``: over :meth:`PeriodicSystem.with_minimal_period`
        (for the doublet :math:`\pi/n` of rotation, which the frozen matrices
        repeat with); ``"revolution"``: over a full revolution.
    threshold
        Real part in 1/s above which a point is unstable; default
        ``ROUNDOFF * system.frequency_scale``.

    Returns
    -------
    FrozenResult
    """
    if not isinstance(system, PeriodicSystem):
        raise ParameterError("system", type(system).__name__, "", "a PeriodicSystem")
    n_angles = check_int("n_angles", n_angles, 1, 100_000)
    check_choice("over", over, ("minimal", "revolution"))
    span = system.with_minimal_period().period if over == "minimal" else float(system.revolution_period)
    t = np.arange(n_angles) * (span / n_angles)
    A = system.state_matrix(t, "exact")  # batch + (n_angles, N, N)
    lam = np.linalg.eigvals(A)
    order = np.argsort(-lam.real, axis=-1, kind="stable")
    lam = np.take_along_axis(lam, order, axis=-1)
    angle = np.degrees(2.0 * math.pi * t / float(system.revolution_period))
    thr = ROUNDOFF * system.frequency_scale if threshold is None else float(threshold)
    return FrozenResult(times=t, angle_deg=angle, eigenvalues=lam, threshold=thr)


@dataclass(frozen=True, eq=False)
class CeaFloquetMap:
    """Frozen CEA and Floquet verdicts of one doublet on a 2-D parameter grid.

    Arrays are ``[iy, ix]`` at ``y_values[iy]``, ``x_values[ix]`` (axis units of
    :data:`~discsqueal.floquet.maps.AXES`).  ``agreement`` holds codes into
    :data:`AGREEMENT`.
    """

    n: int
    x_name: str
    x_values: np.ndarray
    y_name: str
    y_values: np.ndarray
    floquet_exponent: np.ndarray
    cea_max_real: np.ndarray
    cea_mean_real: np.ndarray
    agreement: np.ndarray
    threshold: float
    n_angles: int
    readings: ModelReadings
    settings: FloquetSettings
    attrs: dict = field(default_factory=dict)

    @property
    def floquet_unstable(self) -> np.ndarray:
        return self.floquet_exponent > self.threshold

    @property
    def cea_unstable(self) -> np.ndarray:
        """CEA alarm (unstable at some frozen angle)."""
        return self.cea_max_real > self.threshold

    @property
    def cea_mean_unstable(self) -> np.ndarray:
        """Unstable on the period-averaged largest frozen real part."""
        return self.cea_mean_real > self.threshold

    def fractions(self) -> dict[str, float]:
        """Fraction of grid points in each :data:`AGREEMENT` category."""
        a = np.asarray(self.agreement)
        return {name: float(np.mean(a == k)) for k, name in enumerate(AGREEMENT)}

    def to_xarray(self):  # noqa: ANN201 - xarray optional at import
        import xarray as xr

        dims = (self.y_name, self.x_name)
        return xr.Dataset(
            {
                "floquet_exponent": (dims, self.floquet_exponent, {"units": "1/s"}),
                "cea_max_real": (dims, self.cea_max_real, {"units": "1/s", "long_name": "largest frozen real part over angles"}),
                "cea_mean_real": (dims, self.cea_mean_real, {"units": "1/s", "long_name": "period average of the largest frozen real part"}),
                "agreement": (dims, self.agreement.astype("i1"), {"flag_values": list(range(len(AGREEMENT))), "flag_meanings": "; ".join(AGREEMENT)}),
            },
            coords={
                self.x_name: (self.x_name, self.x_values, {"units": AXES[self.x_name][0]}),
                self.y_name: (self.y_name, self.y_values, {"units": AXES[self.y_name][0]}),
            },
            attrs={
                "nodal_diameters": self.n,
                "threshold_1_s": self.threshold,
                "n_angles": self.n_angles,
                **{f"readings_{k}": v for k, v in self.readings.describe().items()},
                "steps": self.settings.steps,
                "method": self.settings.method,
                **self.attrs,
            },
        )


def _grid_frozen(system: BrakeSystem, n: int, names: tuple[str, str], grids: tuple[np.ndarray, np.ndarray],
                 readings: ModelReadings, n_angles: int) -> tuple[np.ndarray, np.ndarray]:
    """CEA max and mean real part on a meshgrid (one rebuild per contact angle)."""
    def frozen(bs: BrakeSystem, vals: dict[str, np.ndarray]) -> FrozenResult:
        kw = {k: v * AXES[k][2] for k, v in vals.items() if k in ("friction", "stiffness", "pre_stress")}
        ps = doublet_system(bs, n, vals.get("split", 0.0), readings=readings, **kw)
        return frozen_eigenvalues(ps, n_angles)

    vals = dict(zip(names, grids))
    if "angle" not in vals:
        fr = frozen(system, vals)
        return fr.max_real, fr.mean_real
    shape = grids[0].shape
    mx, mn = np.empty(shape), np.empty(shape)
    ang = vals.pop("angle")
    for a in np.unique(ang):
        sel = ang == a
        fr = frozen(system.with_contact(angle=math.radians(float(a))), {k: v[sel] for k, v in vals.items()})
        mx[sel], mn[sel] = fr.max_real, fr.mean_real
    return mx, mn


def cea_floquet_map(
    system: BrakeSystem,
    n: int,
    x: tuple[str, np.ndarray],
    y: tuple[str, np.ndarray],
    *,
    readings: ModelReadings = DEFAULT,
    settings: FloquetSettings = PAPER_METHOD,
    n_angles: int = 64,
) -> CeaFloquetMap:
    """Frozen CEA versus Floquet on the grid ``x`` (columns) by ``y`` (rows).

    Parameters
    ----------
    system
        Nominal parameters (those not on an axis).
    n
        Nodal diameters of the doublet.
    x, y
        ``(axis name, values)`` as in :func:`~discsqueal.floquet.maps.stability_map`.
    readings, settings
        Model readings and Floquet settings (the Floquet part is
        :func:`~discsqueal.floquet.maps.stability_map`).
    n_angles
        Freezing angles over :math:`\\pi/n` of rotation.

    Returns
    -------
    CeaFloquetMap
        Both verdicts use the round-off threshold ``ROUNDOFF * omega_n``.
    """
    n_angles = check_int("n_angles", n_angles, 1, 100_000)
    smap = stability_map(system, n, x, y, readings=readings, settings=settings)
    X, Y = np.meshgrid(smap.x_values, smap.y_values)
    mx, mn = _grid_frozen(system, n, (smap.x_name, smap.y_name), (X, Y), readings, n_angles)
    thr = smap.threshold
    fl = smap.exponent > thr
    ce = mx > thr
    agreement = np.where(fl & ce, 1, np.where(~fl & ~ce, 0, np.where(ce, 2, 3))).astype(int)
    return CeaFloquetMap(
        n=smap.n, x_name=smap.x_name, x_values=smap.x_values, y_name=smap.y_name, y_values=smap.y_values,
        floquet_exponent=smap.exponent, cea_max_real=mx, cea_mean_real=mn, agreement=agreement,
        threshold=thr, n_angles=n_angles, readings=readings, settings=settings,
    )
