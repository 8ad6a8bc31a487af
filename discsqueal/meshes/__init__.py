"""Disc geometry as data, gmsh meshing, mesh and disc-file I/O.

``geometry``   frozen dataclasses: :class:`DiscGeometry`, holes, bolt patterns, point masses, thickness
``gmsh_mesh``  :func:`mesh_disc` -> :class:`DiscMesh` (the one module that imports gmsh, lazily)
``io``         :func:`load_mesh` / :func:`save_mesh` (the one meshio adapter)

Disc files (TOML) are read and written at the file edge, :mod:`discsqueal.files.disc`.

Importing this package does not import gmsh or meshio.
"""

from .geometry import (
    MIN_LIGAMENT,
    BoltHolePattern,
    DiscGeometry,
    GeometryError,
    Hole,
    PointMass,
    ThicknessHarmonic,
)
from .gmsh_mesh import DiscMesh, MeshSettings, classify_boundaries, mesh_disc, mesh_symmetry
from .io import load_mesh, save_mesh

__all__ = [
    "MIN_LIGAMENT",
    "BoltHolePattern",
    "DiscGeometry",
    "DiscMesh",
    "GeometryError",
    "Hole",
    "MeshSettings",
    "PointMass",
    "ThicknessHarmonic",
    "classify_boundaries",
    "load_mesh",
    "mesh_disc",
    "mesh_symmetry",
    "save_mesh",
]
