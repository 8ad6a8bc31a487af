"""FE and analytic modes of the disc.

``analytic``      Bessel modes of the axisymmetric annular plate (oracle and mode source)
``elements``      Argyris / Morley triangles built in local, scaled coordinates
``plate``         assembly of the Kirchhoff plate, edge conditions
``eigen``         shift-invert eigensolver -> :class:`FEModes` (unit modal mass)
``evaluate``      sparse evaluation of modes and derivatives at points
``identify``      nodal diameters/circles, doublets, splits, orientation, MAC
``perturbation``  first-order split estimates from the analytic modes
``export``        VTU/XDMF export through meshio
``mindlin_analytic``  Bessel modes of the annular Reissner-Mindlin plate
``mindlin``       Reissner-Mindlin FE (Argyris w + P2 shear strain) -> :class:`MindlinModes`
``solid``         3-D elasticity modes (P2 tetrahedra), the thick-disc reference
"""

from .analytic import AnalyticMode, analytic_mode, analytic_modes, frequency_roots
from .eigen import FEModes, solve_modes
from .evaluate import evaluation_matrix, evaluation_matrices
from .identify import Doublet, ModeTable, identify_modes
from .mindlin import MindlinEvaluation, MindlinModes, mindlin_evaluation, solve_mindlin_modes
from .mindlin_analytic import MindlinMode, mindlin_mode, mindlin_modes
from .perturbation import SplitEstimate, estimate_split

__all__ = [
    "AnalyticMode",
    "Doublet",
    "FEModes",
    "MindlinEvaluation",
    "MindlinMode",
    "MindlinModes",
    "ModeTable",
    "SplitEstimate",
    "analytic_mode",
    "analytic_modes",
    "estimate_split",
    "evaluation_matrices",
    "evaluation_matrix",
    "frequency_roots",
    "identify_modes",
    "mindlin_evaluation",
    "mindlin_mode",
    "mindlin_modes",
    "solve_modes",
    "solve_mindlin_modes",
]
