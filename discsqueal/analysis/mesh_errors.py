r"""Mesh-error estimates of FE frequencies and splits from one coarser solve.

The FE error on these discs is set by the boundary edge length and converges
at an observed rate of about 2 (docs/fe.md), so with boundary edges twice as
long the error of the fine solution is estimated as

.. math::

    e_h \approx \frac{|x_h - x_{2h}|}{2^2 - 1}.

Modes are matched by their identity (n, m and rank within the pair), not by
index, since the order of close modes may change between meshes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..meshes.gmsh_mesh import MeshSettings

__all__ = ["RATE", "MeshErrors", "coarser", "compare_tables", "mesh_errors"]

RATE = 2.0


@dataclass(frozen=True)
class MeshErrors:
    """``frequency_hz[i]`` for FE mode i, ``split_percent[(n, m)]`` per doublet (NaN if unmatched)."""

    frequency_hz: np.ndarray
    split_percent: dict

    def of_doublet(self, table: Any, n: int, m: int) -> tuple[float, float]:
        """(frequency error of the lower mode in Hz, split error in %) of the (n, m) doublet of ``table``."""
        d = table.doublet(n, m)
        if d is None:
            return float("nan"), float("nan")
        return float(self.frequency_hz[d.low]), float(self.split_percent.get((n, m), float("nan")))


def coarser(settings: MeshSettings, factor: float = 2.0) -> MeshSettings:
    """The same :class:`MeshSettings` with every boundary edge length multiplied by ``factor`` (capped at ``size``)."""
    def c(x: float | None) -> float | None:
        return None if x is None else min(factor * x, settings.size)

    return settings.with_(boundary_size=c(settings.boundary_size), inner_boundary_size=c(settings.inner_boundary_size),
                          outer_boundary_size=c(settings.outer_boundary_size), hole_boundary_size=c(settings.hole_boundary_size))


def compare_tables(fine: Any, coarse: Any, rate: float = RATE, factor: float = 2.0) -> MeshErrors:
    """Richardson estimate :math:`|x_h - x_{2h}|/(2^p - 1)` of every mode and split of ``fine``."""
    fac = factor**rate - 1.0

    def ranked(tab: Any) -> dict:
        out: dict = {}
        for md in sorted(tab.modes, key=lambda x: x.frequency_hz):
            out.setdefault((md.n, md.m), []).append(md.frequency_hz)
        return out

    cr = ranked(coarse)
    seen: dict = {}
    ferr = np.full(len(fine.modes), np.nan)
    for md in sorted(fine.modes, key=lambda x: x.frequency_hz):
        k = (md.n, md.m)
        r = seen.get(k, 0)
        seen[k] = r + 1
        if k in cr and r < len(cr[k]):
            ferr[md.index] = abs(md.frequency_hz - cr[k][r]) / fac
    serr = {}
    for d in fine.doublets:
        dc = coarse.doublet(d.n, d.m)
        serr[(d.n, d.m)] = float("nan") if dc is None else abs(d.split_percent - dc.split_percent) / fac
    return MeshErrors(frequency_hz=ferr, split_percent=serr)


def mesh_errors(stage: Any) -> MeshErrors:
    """Estimate the mesh error of every mode and split of an :class:`~discsqueal.analysis.fe.FEStage`.

    One more solve of the same geometry, band and element on :func:`coarser`
    settings (:func:`~discsqueal.analysis.fe.solve_fe`).
    """
    from .fe import solve_fe

    coarse = solve_fe(stage.geometry, mesh_settings=coarser(stage.mesh_settings), band_hz=stage.band_hz,
                      element=stage.element)
    return compare_tables(stage.table, coarse.table)
