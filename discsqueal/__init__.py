"""discsqueal: brake squeal of slightly asymmetric rotating discs.

Pipeline (one subpackage per stage, imports point downstream only):

``meshes``  disc geometry as data, gmsh meshing, meshio import
``fem``     analytic Bessel modes and scikit-fem Kirchhoff plate modes, doublet splits
``reduced`` moving-mode reduced models (2x2 doublet, N-mode) as periodic systems
``floquet`` monodromy, multipliers, exponents, stability maps and boundaries
"""

from .errors import DiscsquealError, ParameterError
from .parameters import AnnularDisc, BrakeSystem, Contact, Material, Operation, seo_kang_2025

__version__ = "0.1.0"

__all__ = [
    "AnnularDisc",
    "BrakeSystem",
    "Contact",
    "DiscsquealError",
    "Material",
    "Operation",
    "ParameterError",
    "seo_kang_2025",
]
