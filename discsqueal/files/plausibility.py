"""Physical plausibility of a disc file: inputs far outside what the model can represent, refused or warned with the reason.

Valid numbers can still describe a disc the model cannot answer for.  These
checks run when a disc file is read (after the value checks of
:mod:`discsqueal.files.disc`):

- **disc size**: an outer radius above :data:`MAX_RADIUS_M` is refused (the
  plate model, the meshing and the contact model are those of brake discs; at
  1e305 m the analytic frequencies overflow);
- **thickness harmonics the mesh cannot resolve**: a harmonic of order ``k``
  has ``2 pi r / k`` as its circumferential wavelength; the finest circle of
  the mesh, the outer one, has ``N = 2 pi b / h_outer`` edges (``h_outer`` its
  boundary size), and an order above ``N / MIN_EDGES_PER_WAVELENGTH`` is
  refused: the FE thickness field would alias and the frequencies would depend
  on the mesh, not the disc;
- **point masses comparable to the disc**: the FE model carries them exactly,
  but a doublet of the plain disc is no longer a pair of nearby modes; a total
  above :data:`MASS_WARN_FRACTION` of the disc's mass is warned
  (:class:`PlausibilityWarning`), above :data:`MASS_MAX_FRACTION` refused.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

from ..errors import FileFormatError, PlausibilityWarning

__all__ = ["MASS_MAX_FRACTION", "MASS_WARN_FRACTION", "MAX_RADIUS_M", "MIN_EDGES_PER_WAVELENGTH", "PlausibilityWarning",
           "check_disc", "check_harmonic_order", "max_resolved_order"]

MAX_RADIUS_M = 10.0
MIN_EDGES_PER_WAVELENGTH = 4
MASS_WARN_FRACTION = 0.05
MASS_MAX_FRACTION = 1.0


def max_resolved_order(geometry: Any, mesh: Any) -> int:
    """Highest thickness-harmonic order the mesh resolves with :data:`MIN_EDGES_PER_WAVELENGTH` outer edges per wavelength."""
    from ..meshes.gmsh_mesh import MeshSettings

    ms = mesh if mesh is not None else MeshSettings()
    h = (ms.outer_boundary_size or ms.boundary_size) / 2.0 ** ms.boundary_refinement
    edges = max(2.0 * math.pi * geometry.disc.outer_radius / h, 2.0 * math.pi / ms.boundary_angle)
    return int(edges // MIN_EDGES_PER_WAVELENGTH)


def check_harmonic_order(geometry: Any, mesh: Any, order: int, where: str, source: str) -> None:
    kmax = max_resolved_order(geometry, mesh)
    if order > kmax:
        from ..meshes.gmsh_mesh import MeshSettings

        ms = mesh if mesh is not None else MeshSettings()
        h = (ms.outer_boundary_size or ms.boundary_size) * 1e3
        raise FileFormatError(
            f"{source}: {where}.order = {order} is not resolved by the mesh: valid range is [1, {kmax}] "
            f"(the outer circle has about {MIN_EDGES_PER_WAVELENGTH * kmax} edges of {h:g} mm and a wavelength needs "
            f"{MIN_EDGES_PER_WAVELENGTH}; refine [mesh] outer_boundary_size_mm or boundary_size_mm)")


def check_disc(geometry: Any, mesh: Any, source: str) -> None:
    """The plausibility checks of the module notes (raises :class:`FileFormatError`, warns :class:`PlausibilityWarning`)."""
    d = geometry.disc
    if d.outer_radius > MAX_RADIUS_M:
        raise FileFormatError(f"{source}: [disc].outer_radius_mm = {d.outer_radius * 1e3:g} mm is invalid: valid range is "
                              f"<= {MAX_RADIUS_M * 1e3:g} mm (the plate, mesh and contact models are those of brake discs)")
    for i, th in enumerate(geometry.thickness_harmonics):
        check_harmonic_order(geometry, mesh, th.order, f"[[thickness_harmonic]][{i}]", source)
    if geometry.point_masses:
        disc_mass = d.material.density * d.thickness * math.pi * (d.outer_radius ** 2 - d.inner_radius ** 2)
        total = sum(pm.mass for pm in geometry.point_masses)
        ratio = total / disc_mass
        what = (f"{source}: [[point_mass]]: {total * 1e3:g} g in total is {ratio:.3g} times the disc's "
                f"{disc_mass:.3g} kg")
        if ratio > MASS_MAX_FRACTION:
            raise FileFormatError(f"{what}: valid range is <= {MASS_MAX_FRACTION:g} times (point masses are "
                                  "perturbations of the disc: its doublets are no longer pairs of nearby modes)")
        if ratio > MASS_WARN_FRACTION:
            warnings.warn(f"{what} (more than {MASS_WARN_FRACTION:g}): the doublets are strongly perturbed, "
                          "read the split and the verdicts with care", PlausibilityWarning, stacklevel=2)
