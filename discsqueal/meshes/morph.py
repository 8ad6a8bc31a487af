r"""Mesh morphing: the nominal disc's mesh moved onto a slightly different geometry.

For tolerance studies (hole positions and radii off their nominal values by
fractions of a millimetre) the perturbed disc is meshed by moving the nodes
of the nominal mesh instead of meshing it anew: the topology, the DOF
numbering and the sparsity stay, so the nominal modes are a starting subspace
of the perturbed eigenproblem.

Hole :math:`i` moves from centre :math:`c_i`, radius :math:`R_i` to
:math:`c_i'`, :math:`R_i'`.  A node at distance :math:`d` from :math:`c_i`
moves by

.. math::

    u(x) = w(s)\,\big[(c_i' - c_i) + (R_i'/R_i - 1)(x - c_i)\big], \qquad
    s = \frac{d - \rho_i}{L_i}, \quad w(s) = (1 - s)^2 (1 + 2 s) \ (0 \le s \le 1),

with :math:`\rho_i` the radius the hole's boundary vertices lie on (the
snapped radius) and :math:`L_i` half the distance from the hole's edge to the
nearest other boundary (hub, rim, other hole), so that the boundary vertices
of the hole land exactly on the perturbed hole's snapped circle
(:math:`w = 1`) and nothing else moves (:math:`w = 0` beyond :math:`L_i`;
:math:`w` is C1).  The morph is refused (None) when the geometries differ in
anything but hole positions and radii, when a hole moves by more than a
quarter of its :math:`L_i`, or when a triangle would lose more than half its
area (the caller then meshes anew).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from .geometry import DiscGeometry
from .gmsh_mesh import DiscMesh

__all__ = ["MAX_SHIFT", "morph_mesh"]

#: Largest hole change (centre shift + radius change) as a fraction of its influence length.
MAX_SHIFT = 0.25


def _influence(geometry: DiscGeometry, holes: tuple, i: int) -> float:
    h = holes[i]
    disc = geometry.disc
    gaps = [h.r - h.radius - disc.inner_radius, disc.outer_radius - h.r - h.radius]
    for j, o in enumerate(holes):
        if j != i:
            gaps.append(math.hypot(h.x - o.x, h.y - o.y) - h.radius - o.radius)
    return 0.5 * min(gaps)


def morph_mesh(nominal: DiscMesh, geometry: DiscGeometry) -> DiscMesh | None:
    """The nominal mesh moved onto ``geometry`` (see module notes), or None if it does not apply.

    Parameters
    ----------
    nominal
        :class:`~discsqueal.meshes.gmsh_mesh.DiscMesh` of the nominal geometry (straight triangles).
    geometry
        The perturbed :class:`~discsqueal.meshes.geometry.DiscGeometry`: the same disc, the same
        number of holes; thickness harmonics and point masses may differ freely (they do not shape the mesh).
    """
    g0 = nominal.geometry
    if not isinstance(geometry, DiscGeometry) or not isinstance(g0, DiscGeometry):
        return None
    if geometry.disc != g0.disc or nominal.settings is None or nominal.settings.order != 1:
        return None
    old, new = g0.all_holes(), geometry.all_holes()
    if len(old) != len(new):
        return None
    mesh = nominal.mesh
    p = np.array(mesh.p, dtype=float)
    moved = p.copy()
    radii = dict(nominal.boundary_radii)
    for i, (h0, h1) in enumerate(zip(old, new)):
        if (h0.x, h0.y, h0.radius) == (h1.x, h1.y, h1.radius):
            continue
        name = f"hole_{i}"
        if name not in radii:
            return None
        L = _influence(g0, old, i)
        change = math.hypot(h1.x - h0.x, h1.y - h0.y) + abs(h1.radius - h0.radius)
        if not L > 0 or change > MAX_SHIFT * L:
            return None
        rho = float(radii[name])
        c0 = np.array([[h0.x], [h0.y]])
        rel = p - c0
        d = np.hypot(rel[0], rel[1])
        s = np.clip((d - rho) / L, 0.0, 1.0)
        w = (1.0 - s) ** 2 * (1.0 + 2.0 * s)
        w[d > rho + L] = 0.0
        disp = np.array([[h1.x - h0.x], [h1.y - h0.y]]) + (h1.radius / h0.radius - 1.0) * rel
        moved += w * disp
        radii[name] = rho * h1.radius / h0.radius
    t = mesh.t
    a0 = _areas(p, t)
    a1 = _areas(moved, t)
    if np.any(a1 / a0 <= 0.5):  # (either orientation)
        return None
    from skfem import MeshTri

    m = MeshTri(np.ascontiguousarray(moved), np.ascontiguousarray(t)).with_boundaries(dict(mesh.boundaries))
    return replace(nominal, mesh=m, geometry=geometry, sectors=1, boundary_radii=radii)


def _areas(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    d1 = p[:, t[1]] - p[:, t[0]]
    d2 = p[:, t[2]] - p[:, t[0]]
    return 0.5 * (d1[0] * d2[1] - d1[1] * d2[0])
