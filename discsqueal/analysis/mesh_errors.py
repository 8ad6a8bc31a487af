r"""Mesh-error estimates of FE frequencies and splits from one coarser solve.

With straight-edged Argyris triangles the FE error on these discs is set by
the polygonal boundaries (docs/fe.md): the clamped hub, the free outer edge
and the hole edges.  The coarser solve halves the edge count of *every*
circle exactly (:attr:`~discsqueal.meshes.gmsh_mesh.MeshSettings.boundary_refinement`
``r -> r - 1``; the base counts are even), so each boundary's edge angle
grows by the same factor 2 and the two solves are one step of one sequence.
For a quantity :math:`x` (a frequency in Hz, a split in %) converging as
:math:`x_h = x + C h^p`, Richardson's estimate of the error of the fine value is

.. math::

    e_h = \frac{|x_h - x_{2h}|}{2^p - 1}, \qquad p = 2,

and the reported error is :math:`S\, e_h` with the safety factor
:math:`S` = :data:`SAFETY`.  Measured (``benchmarks/bench_hole_convergence.py``,
docs/fe.md): per-level error ratios r = 3.8 (the inscribed clamped hub, order
2, n = 0..2) to about 9 (hole splits; the snapped free rim at high n, order 3);
:math:`S` makes the estimate an upper bound for an observed order >=
:data:`COVERED_ORDER` (1.58) and at most :math:`S (r - 1)/3` times
pessimistic (1.5 to 4 for those ratios).

Splits at the numerical floor: a doublet whose split is below
:data:`SPLIT_FLOOR_PERCENT` on both meshes is unsplit to solver precision
(a forbidden split of a symmetric pattern, or no imperfection); its exact split
is indistinguishable from zero, so its error is bounded by the split itself,
and the estimate reported is the larger of the two splits (at most the floor).
These doublets carry no convergence information and are left out of the
estimate-versus-actual statistics (tests/test_mesh_errors.py).

Modes are matched by their identity (n, m and rank within the pair), not by
index, since the order of close modes may change between meshes.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..fem.identify import ORIENTATION_FLOOR_PERCENT
from ..meshes.gmsh_mesh import MeshSettings

__all__ = ["COVERED_ORDER", "FACTOR", "RATE", "SAFETY", "SPLIT_FLOOR_PERCENT", "MeshErrors", "coarser",
           "compare_tables", "mesh_errors"]

#: Assumed order of convergence in the boundary edge angle.
RATE = 2.0

#: Refinement factor between the two solves (exact: every circle's edge count halved).
FACTOR = 2.0

#: Safety factor on the Richardson estimate.
SAFETY = 1.5

#: Lowest observed order whose error the estimate still bounds: ``S (2^p - 1) / (2^q - 1) = 1``.
COVERED_ORDER = float(np.log2(1.0 + (FACTOR**RATE - 1.0) / SAFETY))

#: Splits below this on both meshes (in %) are at the numerical floor (``fem.identify``'s orientation floor).
SPLIT_FLOOR_PERCENT = ORIENTATION_FLOOR_PERCENT


@dataclass(frozen=True)
class MeshErrors:
    """Estimated mesh errors of one FE solution.

    Attributes
    ----------
    frequency_hz
        ``frequency_hz[i]``: error estimate in Hz of FE mode i (NaN if no coarse mode matched).
    split_percent
        ``split_percent[(n, m)]``: error estimate of the doublet's split in % (NaN if unmatched).
    at_floor
        ``(n, m)`` of the doublets at the numerical floor on both meshes (see module notes).
    rate, factor, safety
        p, the refinement factor and S of :math:`S |x_h - x_{2h}| / (2^p - 1)`.
    coarse_settings
        The :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings` of the coarser solve.
    """

    frequency_hz: np.ndarray
    split_percent: dict
    at_floor: frozenset = frozenset()
    rate: float = RATE
    factor: float = FACTOR
    safety: float = SAFETY
    coarse_settings: MeshSettings | None = None

    def of_doublet(self, table: Any, n: int, m: int) -> tuple[float, float]:
        """(frequency error of the lower mode in Hz, split error in %) of the (n, m) doublet of ``table``."""
        d = table.doublet(n, m)
        if d is None:
            return float("nan"), float("nan")
        return float(self.frequency_hz[d.low]), float(self.split_percent.get((n, m), float("nan")))

    @property
    def method(self) -> str:
        """One line saying how the estimate was made."""
        r = "" if self.coarse_settings is None else f" (boundary_refinement {self.coarse_settings.boundary_refinement})"
        return (f"{self.safety:g} |x_h - x_2h| / ({self.factor:g}^{self.rate:g} - 1) from one solve with every boundary "
                f"edge count divided by {self.factor:g}{r}; splits below {SPLIT_FLOOR_PERCENT:g} % on both: the split itself")


def coarser(settings: MeshSettings) -> MeshSettings:
    """The same :class:`MeshSettings` with every circle's edge count halved exactly (``boundary_refinement - 1``).

    Raises
    ------
    ParameterError
        If ``settings.boundary_refinement`` is already the lowest level, -1.
    """
    r = settings.boundary_refinement
    if r <= -1:
        raise ParameterError("mesh.boundary_refinement", r, "", ">= 0", "the mesh-error estimate solves at one level below")
    return settings.with_(boundary_refinement=r - 1)


def compare_tables(fine: Any, coarse: Any, rate: float = RATE, factor: float = FACTOR,
                   safety: float = SAFETY) -> MeshErrors:
    r"""Estimate :math:`S |x_h - x_{2h}|/(2^p - 1)` of every mode and split of ``fine`` from ``coarse``.

    Parameters
    ----------
    fine, coarse
        :class:`~discsqueal.fem.identify.ModeTable` s of the two solves.
    rate, factor, safety
        p, the edge-count ratio of the two meshes and S.
    """
    fac = safety / (factor**rate - 1.0)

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
            ferr[md.index] = abs(md.frequency_hz - cr[k][r]) * fac
    serr = {}
    floor = set()
    for d in fine.doublets:
        dc = coarse.doublet(d.n, d.m)
        if dc is None:
            serr[(d.n, d.m)] = float("nan")
        elif max(d.split_percent, dc.split_percent) < SPLIT_FLOOR_PERCENT:
            serr[(d.n, d.m)] = float(max(d.split_percent, dc.split_percent))
            floor.add((d.n, d.m))
        else:
            serr[(d.n, d.m)] = abs(d.split_percent - dc.split_percent) * fac
    return MeshErrors(frequency_hz=ferr, split_percent=serr, at_floor=frozenset(floor), rate=rate, factor=factor,
                      safety=safety)


def mesh_errors(stage: Any) -> MeshErrors:
    """Estimate the mesh error of every mode and split of an :class:`~discsqueal.analysis.fe.FEStage`.

    One more solve of the same geometry, band and element on :func:`coarser`
    settings (:func:`~discsqueal.analysis.fe.solve_fe`), compared by
    :func:`compare_tables`.
    """
    from .fe import solve_fe

    settings = coarser(stage.mesh_settings)
    coarse = solve_fe(stage.geometry, mesh_settings=settings, band_hz=stage.band_hz, element=stage.element,
                      plate_theory=getattr(stage, "plate_theory", "kirchhoff"), cache=getattr(stage, "store", None))
    return replace(compare_tables(stage.table, coarse.table), coarse_settings=settings)
