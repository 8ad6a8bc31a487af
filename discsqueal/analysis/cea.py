r"""Frozen-time complex eigenvalue analysis (CEA) beside Floquet on a parameter grid.

The frozen analysis (:func:`~discsqueal.floquet.frozen.frozen_eigenvalues`)
freezes the rotating disc at 64 rotor angles over the minimal period and
takes the worst angle: a CEA alarm is :math:`\max_t\max_k\operatorname{Re}
\lambda_k(t) > \tau`.  :func:`cea_floquet_map` puts that verdict next to the
Floquet verdict of :func:`~discsqueal.analysis.maps.stability_map` on the same
grid, with the same round-off threshold.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import check_int
from ..floquet.frozen import frozen_eigenvalues
from ..floquet.settings import PAPER_METHOD, FloquetSettings
from ..parameters import BrakeSystem
from ..quantities import QUANTITIES
from ..reduced.doublet import doublet_reduced_model
from ..reduced.readings import DEFAULT, ModelReadings
from .grid import by_rebuild, doublet_grid
from .maps import stability_map

__all__ = ["AGREEMENT", "CeaFloquetMap", "cea_floquet_map"]

#: Categories of :attr:`CeaFloquetMap.agreement` (code = index).
AGREEMENT: tuple[str, ...] = (
    "both stable",
    "both unstable",
    "CEA alarm, Floquet stable",
    "Floquet unstable, CEA stable",
)


@dataclass(frozen=True, eq=False)
class CeaFloquetMap:
    """Frozen CEA and Floquet verdicts of one doublet on a 2-D parameter grid.

    Arrays are ``[iy, ix]`` at ``y_values[iy]``, ``x_values[ix]`` (axis units of
    the registry).  ``agreement`` holds codes into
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
    threshold: np.ndarray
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

    def to_xarray(self) -> Any:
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
                self.x_name: (self.x_name, self.x_values, {"units": QUANTITIES[self.x_name].unit}),
                self.y_name: (self.y_name, self.y_values, {"units": QUANTITIES[self.y_name].unit}),
            },
            attrs={
                "nodal_diameters": self.n,
                "threshold_1_s": float(np.max(self.threshold)),
                "n_angles": self.n_angles,
                **{f"readings_{k}": v for k, v in self.readings.describe().items()},
                **self.settings.describe(),
                **self.attrs,
            },
        )


def _grid_frozen(system: BrakeSystem, n: int, values: dict[str, np.ndarray], readings: ModelReadings,
                 n_angles: int) -> tuple[np.ndarray, np.ndarray]:
    """CEA max and mean real part on a grid (one model per value of the axes that rebuild it)."""
    def frozen(bs: BrakeSystem, vals: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        ps = doublet_grid(bs, n, vals, readings=readings, model=doublet_reduced_model(bs, n))
        fr = frozen_eigenvalues(ps, n_angles)
        return fr.max_real, fr.mean_real

    return by_rebuild(system, values, frozen)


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
        ``(axis name, values)`` as in :func:`~discsqueal.analysis.maps.stability_map`.
    readings, settings
        Model readings and Floquet settings (the Floquet part is
        :func:`~discsqueal.analysis.maps.stability_map`).
    n_angles
        Freezing angles over :math:`\\pi/n` of rotation.

    Returns
    -------
    CeaFloquetMap
        Both verdicts use the round-off threshold of the Floquet verdict.
    """
    n_angles = check_int("n_angles", n_angles, 1, 100_000)
    smap = stability_map(system, n, x, y, readings=readings, settings=settings, error_estimate=False)
    X, Y = np.meshgrid(smap.x_values, smap.y_values)
    mx, mn = _grid_frozen(system, n, {smap.x_name: X, smap.y_name: Y}, readings, n_angles)
    thr = smap.threshold
    fl = smap.unstable
    ce = mx > thr
    agreement = np.where(fl & ce, 1, np.where(~fl & ~ce, 0, np.where(ce, 2, 3))).astype(int)
    return CeaFloquetMap(
        n=smap.n, x_name=smap.x_name, x_values=smap.x_values, y_name=smap.y_name, y_values=smap.y_values,
        floquet_exponent=smap.exponent, cea_max_real=mx, cea_mean_real=mn, agreement=agreement,
        threshold=thr, n_angles=n_angles, readings=readings, settings=settings,
    )
