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

RATE = 2.0


@dataclass(frozen=True)
class MeshErrors:
    """``frequency_hz[i]`` for FE mode i, ``split_percent[(n, m)]`` per doublet (NaN if unmatched)."""

    frequency_hz: np.ndarray
    split_percent: dict


def coarser(settings: Any, factor: float = 2.0) -> Any:
    """The same :class:`MeshSettings` with every boundary edge length multiplied by ``factor`` (capped at ``size``)."""
    def c(x):
        return None if x is None else min(factor * x, settings.size)

    return settings.with_(boundary_size=c(settings.boundary_size), inner_boundary_size=c(settings.inner_boundary_size),
                          outer_boundary_size=c(settings.outer_boundary_size), hole_boundary_size=c(settings.hole_boundary_size))


def mesh_errors(geometry: Any, settings: Any, table: Any, *, band_hz: tuple[float, float], element: str = "argyris") -> MeshErrors:
    """Estimate the mesh error of every mode and split in ``table`` (one solve on :func:`coarser` settings)."""
    from ..meshes.gmsh_mesh import mesh_disc
    from .eigen import solve_modes
    from .identify import identify_modes

    fm = solve_modes(mesh_disc(geometry, coarser(settings)), element=element, band_hz=band_hz)
    coarse = identify_modes(fm)
    fac = 2.0**RATE - 1.0

    def ranked(tab: Any) -> dict:
        out: dict = {}
        for md in sorted(tab.modes, key=lambda x: x.frequency_hz):
            k = (md.n, md.m)
            out.setdefault(k, []).append(md.frequency_hz)
        return out

    cr = ranked(coarse)
    seen: dict = {}
    ferr = np.full(len(table.modes), np.nan)
    for md in sorted(table.modes, key=lambda x: x.frequency_hz):
        k = (md.n, md.m)
        r = seen.get(k, 0)
        seen[k] = r + 1
        if k in cr and r < len(cr[k]):
            ferr[md.index] = abs(md.frequency_hz - cr[k][r]) / fac
    serr = {}
    for d in table.doublets:
        dc = coarse.doublet(d.n, d.m)
        serr[(d.n, d.m)] = float("nan") if dc is None else abs(d.split_percent - dc.split_percent) / fac
    return MeshErrors(frequency_hz=ferr, split_percent=serr)
