"""Analytic perturbation estimates of the split beside FE splits, over a family of geometries.

:func:`compare_splits` solves the FE modes of each geometry of a family (e.g.
one hole radius after another, :func:`~discsqueal.analysis.fe.solve_fe`) and
puts the FE split of a doublet beside the first-order estimates of
:func:`~discsqueal.fem.perturbation.estimate_split` (``"removed"`` and
``"polarized"`` hole models).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import ParameterError, check_int
from ..fem.analytic import analytic_mode
from ..fem.perturbation import estimate_split
from ..meshes.gmsh_mesh import MeshSettings
from .fe import solve_fe

__all__ = ["SplitComparison", "SplitComparisonRow", "compare_doublets", "compare_splits"]


@dataclass(frozen=True)
class SplitComparisonRow:
    """FE split and first-order estimates at one imperfection size.

    Attributes
    ----------
    size
        Imperfection size in the comparison's unit (e.g. hole radius in m).
    fe_split_percent
        FE split (``numpy.nan`` if the doublet was not found).
    removed_percent, polarized_percent
        :func:`estimate_split` with ``hole_model="removed"`` and
        ``"polarized"`` (identical without holes).
    fe_orientation_deg, estimate_orientation_deg
        Orientation of the lower FE mode and of the (polarised) estimate.
    """

    size: float
    fe_split_percent: float
    removed_percent: float
    polarized_percent: float
    fe_orientation_deg: float
    estimate_orientation_deg: float

    @property
    def relative_difference(self) -> float:
        """``|removed - FE| / FE``."""
        return abs(self.removed_percent - self.fe_split_percent) / self.fe_split_percent

    @property
    def polarized_difference(self) -> float:
        """``|polarized - FE| / FE``."""
        return abs(self.polarized_percent - self.fe_split_percent) / self.fe_split_percent


@dataclass(frozen=True)
class SplitComparison:
    """Perturbation estimate versus FE split of one doublet over imperfection sizes.

    Attributes
    ----------
    n, m
        The doublet.
    label
        What ``size`` measures, with its unit, e.g. ``"hole radius [mm]"``.
    rows
        One :class:`SplitComparisonRow` per size, in the order given.
    """

    n: int
    m: int
    label: str
    rows: tuple[SplitComparisonRow, ...]

    def as_text(self) -> str:
        """A plain-text (Markdown) table."""
        lines = [f"| {self.label} | FE split [%] | removed [%] | removed/FE | polarized [%] | polarized/FE "
                 f"| psi FE [deg] | psi est. [deg] |", "|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in self.rows:
            fe = r.fe_split_percent
            lines.append(f"| {r.size:.6g} | {fe:.5g} | {r.removed_percent:.5g} | {r.removed_percent / fe:.4f} "
                         f"| {r.polarized_percent:.5g} | {r.polarized_percent / fe:.4f} "
                         f"| {r.fe_orientation_deg:.2f} | {r.estimate_orientation_deg:.2f} |")
        return "\n".join(lines)


def compare_splits(geometries: Any, sizes: Any, n: int, m: int = 0, *, label: str = "size",
                   settings: Any = None, band_hz: tuple[float, float] | None = None,
                   element: str = "argyris") -> SplitComparison:
    """Mesh, solve and identify each geometry; compare its (n, m) split with the estimates.

    Parameters
    ----------
    geometries
        :class:`~discsqueal.meshes.geometry.DiscGeometry` s, one per size.
    sizes
        The imperfection size of each geometry (any unit, see ``label``).
    n, m
        The doublet.
    label
        Name and unit of ``sizes``.
    settings
        :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings`, or a callable
        ``settings(geometry) -> MeshSettings`` (e.g. to scale the hole edges).
    band_hz
        FE band; default 0.8 .. 1.1 times the analytic (n, m) frequency.
    element
        FE element.

    Returns
    -------
    SplitComparison
    """
    return compare_doublets(geometries, sizes, ((n, m),), label=label, settings=settings, band_hz=band_hz,
                            element=element)[0]


def compare_doublets(geometries: Any, sizes: Any, doublets: Any, *, label: str = "size", settings: Any = None,
                     band_hz: tuple[float, float] | None = None,
                     element: str = "argyris") -> tuple[SplitComparison, ...]:
    """Like :func:`compare_splits` for several ``(n, m)`` doublets from one FE solve per geometry.

    The default band spans 0.8 times the lowest to 1.1 times the highest
    analytic frequency of the doublets.
    """
    geometries, sizes = tuple(geometries), tuple(float(s) for s in sizes)
    pairs = tuple((check_int("n", n, 1), check_int("m", m, 0)) for n, m in doublets)
    if len(geometries) != len(sizes):
        raise ParameterError("sizes", f"{len(sizes)} values", "", f"{len(geometries)} (one per geometry)")
    rows: dict[tuple[int, int], list[SplitComparisonRow]] = {p: [] for p in pairs}
    for g, size in zip(geometries, sizes):
        s = settings(g) if callable(settings) else (settings or MeshSettings())
        f0 = [analytic_mode(g.disc, n, m).frequency_hz for n, m in pairs]
        band = band_hz or (0.8 * min(f0), 1.1 * max(f0))
        m_max = max(3, max(m for _, m in pairs) + 1)
        table = solve_fe(g, mesh_settings=s, band_hz=band, element=element, m_max=m_max).table
        for n, m in pairs:
            d = table.doublet(n, m)
            rem = estimate_split(g, n, m, hole_model="removed")
            pol = estimate_split(g, n, m, hole_model="polarized")
            rows[(n, m)].append(SplitComparisonRow(
                size=size,
                fe_split_percent=d.split_percent if d else math.nan,
                removed_percent=rem.split_percent,
                polarized_percent=pol.split_percent,
                fe_orientation_deg=d.orientation_deg if d else math.nan,
                estimate_orientation_deg=pol.orientation_deg,
            ))
    return tuple(SplitComparison(n=n, m=m, label=label, rows=tuple(rows[(n, m)])) for n, m in pairs)
