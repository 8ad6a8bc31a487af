"""FE modes of a disc as a report: the numbers behind ``discsqueal modes DISC.toml``.

:func:`modes_report` turns an :class:`~discsqueal.analysis.fe.FEStage` (and
optionally its mesh-error estimate) into one JSON-ready dict::

    {"source": "fe", "disc": ..., "plate_theory": "kirchhoff" | "mindlin", "element": ..., "dofs": ...,
     "band_hz": [lo, hi], "notes": [...],
     "modes": [{"index", "n", "m", "frequency_hz", "purity", "mac", "frequency_error_hz"}, ...],
     "doublets": [{"n", "m", "split_percent", "orientation_deg", "f_low_hz", "f_high_hz",
                   "low", "high", "split_error_percent"}, ...],
     "singlets": [index, ...]}

(``orientation_deg`` is NaN for a numerically unsplit doublet; ``element`` is
``"argyris"``/``"morley"`` for Kirchhoff, ``"argyris+P2"`` for Mindlin; ``notes``
holds the one-line warning of a Kirchhoff run whose band has a Mindlin
correction above 2 %, :func:`~discsqueal.analysis.fe.plate_theory_note`).
"""

from __future__ import annotations

from typing import Any

from .fe import FEStage, plate_theory_note
from .mesh_errors import MeshErrors

__all__ = ["modes_report"]


def modes_report(stage: FEStage, errors: MeshErrors | None = None, **extra: Any) -> dict[str, Any]:
    """The JSON-able result: ``extra`` keys first, then the FE facts, modes, doublets and singlets."""
    fm, table = stage.fe_modes, stage.table
    out = dict(extra)
    theory = getattr(stage, "plate_theory", "kirchhoff")
    element = getattr(fm, "element", stage.element) if theory == "mindlin" else stage.element
    note = plate_theory_note(stage.geometry.disc, stage.band_hz, theory)
    out.update({"disc": stage.geometry.name, "plate_theory": theory, "element": element, "dofs": fm.ndofs,
                "n_free": fm.n_free, "band_hz": list(stage.band_hz), "notes": [note] if note else []})
    if stage.mesh is not None:
        out.update({"nodes": stage.mesh.n_nodes, "elements": stage.mesh.n_elements, "mesh_sectors": stage.mesh.sectors})
    out["modes"] = [{"index": md.index, "n": md.n, "m": md.m, "frequency_hz": md.frequency_hz,
                     "purity": md.purity, "mac": md.mac} for md in table.modes]
    out["doublets"] = [{"n": d.n, "m": d.m, "split_percent": d.split_percent, "orientation_deg": d.orientation_deg,
                        "f_low_hz": d.f_low_hz, "f_high_hz": d.f_high_hz, "low": d.low, "high": d.high}
                       for d in table.doublets]
    out["singlets"] = [md.index for md in table.singlets]
    if errors is not None:
        for md in out["modes"]:
            md["frequency_error_hz"] = float(errors.frequency_hz[md["index"]])
        for d in out["doublets"]:
            d["split_error_percent"] = errors.split_percent.get((d["n"], d["m"]), float("nan"))
    return out
