"""Tetrahedral meshes of a disc extruded through its thickness.

The mid-surface triangles come from :func:`discsqueal.meshes.gmsh_mesh.mesh_disc`
(gmsh, holes, sector symmetry and boundary refinement as for the plate); each
triangle is extruded through ``-h/2 <= z <= h/2`` in ``layers`` equal layers,
and each prism is split into three tetrahedra by the rule of Dompierre et al.
(1999, "How to subdivide pyramids, prisms and hexahedra into tetrahedra"):
every quadrilateral side face is cut along the diagonal from its vertex with
the smallest global number, so neighbouring prisms share the same cut and the
mesh is conforming.  The nominal thickness ``geometry.disc.thickness`` is used
(thickness harmonics are not represented).

Named boundaries of the result: ``"hub"`` (the surface r = a, clamped by
:mod:`discsqueal.fem.solid`), ``"rim"`` (r = b), ``"top"``, ``"bottom"`` and
``"holes"``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError, check_int
from .geometry import DiscGeometry
from .gmsh_mesh import MeshSettings, mesh_disc

__all__ = ["SolidDiscMesh", "mesh_disc_solid"]


@dataclass(frozen=True)
class SolidDiscMesh:
    """A tetrahedral (``skfem.MeshTet``) mesh of an extruded disc.

    Attributes
    ----------
    mesh
        ``skfem.MeshTet`` in m, mid-plane z = 0, boundaries ``"hub"``, ``"rim"``,
        ``"top"``, ``"bottom"``, ``"holes"``.
    geometry
        The :class:`~discsqueal.meshes.geometry.DiscGeometry`.
    settings
        The :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings` of the mid-surface.
    layers
        Number of element layers through the thickness.
    """

    mesh: Any
    geometry: DiscGeometry
    settings: MeshSettings
    layers: int

    @property
    def n_elements(self) -> int:
        return int(self.mesh.t.shape[1])


def _prism_tets(tri: np.ndarray, offset: int) -> np.ndarray:
    """Tetrahedra (4, 3 n) of the prisms over triangles ``tri`` (3, n), top vertex = bottom + offset."""
    # rotate each triangle so that its smallest vertex number comes first
    k = np.argmin(tri, axis=0)
    idx = (k[None, :] + np.arange(3)[:, None]) % 3
    a, b, c = np.take_along_axis(tri, idx, axis=0)
    A, B, C = a + offset, b + offset, c + offset
    case1 = np.minimum(b, C) < np.minimum(c, B)  # face (b, c, C, B) cut along b-C
    t1 = np.where(case1, np.array([a, b, c, C]), np.array([a, b, c, B]))
    t2 = np.where(case1, np.array([a, b, C, B]), np.array([a, B, c, C]))
    t3 = np.array([a, B, C, A])
    return np.concatenate([t1, t2, t3], axis=1)


def _orient(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Swap two vertices of negatively oriented tetrahedra."""
    x = p[:, t]
    vol = np.einsum("ij,ij->j", np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0], axis=0), x[:, 3] - x[:, 0])
    t = t.copy()
    neg = vol < 0
    t[1, neg], t[2, neg] = t[2, neg].copy(), t[1, neg].copy()
    return t


def mesh_disc_solid(geometry: DiscGeometry, settings: MeshSettings = MeshSettings(size=0.02, boundary_size=0.004),
                    layers: int = 3) -> SolidDiscMesh:
    """Mesh the disc of ``geometry`` as a solid: mid-surface triangles extruded in ``layers`` layers.

    Parameters
    ----------
    geometry
        :class:`~discsqueal.meshes.geometry.DiscGeometry` (holes are cut through
        the thickness; thickness h = ``geometry.disc.thickness``).
    settings
        Mid-surface :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings`
        (``order`` must be 1).
    layers
        Element layers through the thickness, >= 1.

    Returns
    -------
    SolidDiscMesh
    """
    from skfem import MeshTet

    layers = check_int("layers", layers, 1, 64)
    if not isinstance(settings, MeshSettings) or settings.order != 1:
        raise ParameterError("settings.order", getattr(settings, "order", settings), "", "1", "straight mid-surface triangles")
    dm = mesh_disc(geometry, settings)
    p2, t2 = dm.mesh.p, dm.mesh.t
    nv = p2.shape[1]
    h = geometry.disc.thickness
    z = np.linspace(-0.5 * h, 0.5 * h, layers + 1)
    p = np.vstack([np.tile(p2, layers + 1), np.repeat(z, nv)[None, :]])
    tets = np.concatenate([_prism_tets(t2 + k * nv, nv) for k in range(layers)], axis=1)
    tets = _orient(p, tets)
    mesh = MeshTet(np.ascontiguousarray(p), np.ascontiguousarray(tets, dtype=np.int64))
    bnd = mesh.boundary_facets()
    base = mesh.facets[:, bnd] % nv  # mid-surface vertex of each facet vertex

    def on(name: str) -> np.ndarray:
        verts = np.zeros(nv, dtype=bool)
        verts[np.unique(dm.mesh.facets[:, dm.mesh.boundaries[name]])] = True
        return bnd[np.all(verts[base], axis=0)]

    zb = mesh.p[2, mesh.facets[:, bnd]]
    top = bnd[np.all(np.abs(zb - 0.5 * h) < 1e-9 * h, axis=0)]
    bottom = bnd[np.all(np.abs(zb + 0.5 * h) < 1e-9 * h, axis=0)]
    flat = np.concatenate([top, bottom])
    hub, rim, holes = (np.setdiff1d(on(k), flat) for k in ("inner", "outer", "holes"))
    mesh = mesh.with_boundaries({"hub": hub, "rim": rim, "top": top, "bottom": bottom, "holes": holes})
    return SolidDiscMesh(mesh=mesh, geometry=geometry, settings=settings, layers=layers)
