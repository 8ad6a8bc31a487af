"""Disc geometry as data, gmsh meshing, mesh and disc-file I/O.

``geometry``   frozen dataclasses: :class:`DiscGeometry`, holes, bolt patterns, point masses, thickness
``gmsh_mesh``  :func:`mesh_disc` -> :class:`DiscMesh` (the one module that imports gmsh, lazily)
``io``         :func:`load_mesh` / :func:`save_mesh` (the one meshio adapter)
``discfile``   TOML disc files: :func:`load_disc`, :func:`loads_disc`, :func:`dumps_disc`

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
from .discfile import DiscFile, dump_disc, dumps_disc, load_disc, loads_disc, read_disc, reads_disc
from .io import load_mesh, save_mesh

__all__ = [
    "MIN_LIGAMENT",
    "BoltHolePattern",
    "DiscFile",
    "DiscGeometry",
    "DiscMesh",
    "GeometryError",
    "Hole",
    "MeshSettings",
    "PointMass",
    "ThicknessHarmonic",
    "classify_boundaries",
    "dump_disc",
    "dumps_disc",
    "load_disc",
    "load_mesh",
    "loads_disc",
    "mesh_disc",
    "mesh_symmetry",
    "read_disc",
    "reads_disc",
    "save_mesh",
]
