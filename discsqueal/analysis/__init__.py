"""Analyses: every loop over parameters, above the stage kernels.

=====================  =====================================================
``fe``                 the FE chain once: mesh -> modes -> identification (:func:`solve_fe`)
``mesh_errors``        FE error estimates from a coarser solve
``modes``              the ``modes`` report of a disc
``splits``             perturbation estimates beside FE splits over a geometry family
``grid``               parameter values -> one batched periodic system
``critical``           the one critical-value search (scan + bisection)
``maps``               stability maps and boundaries of the doublet model
``cea``                frozen CEA beside Floquet on a grid
``truncation``         N-mode critical friction and the mode-count study
``conditions``         contact, operation and analysis settings (data)
``pipeline``           geometry to squeal verdict (:func:`analyse`)
``reproduction``       the paper's Table 2 and Figs. 3-6
=====================  =====================================================
"""

from .conditions import AnalysisSettings, Conditions
from .fe import FEStage, geometry_key, solve_fe
from .maps import StabilityBoundary, StabilityMap, critical_boundary, stability_map
from .pipeline import AnalysisResult, DoubletVerdict, analyse, fe_stage

__all__ = [
    "AnalysisResult",
    "AnalysisSettings",
    "Conditions",
    "DoubletVerdict",
    "FEStage",
    "StabilityBoundary",
    "StabilityMap",
    "analyse",
    "critical_boundary",
    "fe_stage",
    "geometry_key",
    "solve_fe",
    "stability_map",
]
