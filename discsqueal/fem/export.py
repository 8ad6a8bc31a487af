"""Write FE modes for ParaView: the mesh with every mode as point data (meshio, imported lazily).

Point data ``mode_<iii>`` (or ``mode_<iii>_n<n>_m<m>`` with a
:class:`~discsqueal.fem.identify.ModeTable`) holds the deflection w at the
mesh vertices (unit modal mass, kg^-1/2); field data ``frequency_hz`` holds the
frequencies.  Files are written atomically (a temporary file renamed into
place), as ``.vtu`` or ``.xdmf`` (XDMF with inline XML data; it still needs
h5py, which meshio's XDMF writer imports even for XML).
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import FileFormatError, OptionalDependencyError
from ..output import atomic_path

#: Suffix -> meshio format.
FORMATS = {".vtu": "vtu", ".xdmf": "xdmf"}


def vertex_values(fe_modes: Any) -> np.ndarray:
    """Deflection of every mode at the mesh vertices, shape (n_vertices, n_modes).

    Both plate elements (Argyris, Morley) carry the value w as the first
    vertex DOF, so this is exact (no interpolation).
    """
    return np.asarray(fe_modes.vectors)[fe_modes.basis.nodal_dofs[0]]


def mode_names(fe_modes: Any, table: Any = None) -> list[str]:
    """Point-data names, one per mode."""
    if table is None:
        return [f"mode_{i:03d}" for i in range(fe_modes.n_modes)]
    return [f"mode_{md.index:03d}_n{md.n}_m{md.m}" for md in table.modes]


def _meshio() -> Any:
    try:
        import meshio
    except ImportError:  # pragma: no cover - meshio is a declared dependency
        raise OptionalDependencyError("meshio", "Writing mode files") from None
    return meshio


def write_modes(path: str | PathLike[str], fe_modes: Any, table: Any = None) -> Path:
    """Write the mesh and all modes as point data to ``path`` (``.vtu`` or ``.xdmf``), atomically.

    Parameters
    ----------
    path
        Output file; the suffix selects the format.
    fe_modes
        :class:`~discsqueal.fem.eigen.FEModes`.
    table
        Optional :class:`~discsqueal.fem.identify.ModeTable` for the names.

    Returns
    -------
    Path

    Raises
    ------
    FileFormatError
        Unknown suffix or a failed write (the target is left untouched).
    OptionalDependencyError
        ``.xdmf`` without h5py.
    """
    target = Path(path)
    fmt = FORMATS.get(target.suffix.lower())
    if fmt is None:
        raise FileFormatError(f"{target}: unknown mode file suffix {target.suffix!r} (use .vtu or .xdmf)")
    meshio = _meshio()
    if fmt == "xdmf":
        try:
            import h5py  # noqa: F401
        except ImportError:
            raise OptionalDependencyError("h5py", "Writing XDMF mode files") from None
    mesh = fe_modes.basis.mesh
    pts = np.zeros((mesh.p.shape[1], 3))
    pts[:, :2] = mesh.p.T
    W = vertex_values(fe_modes)
    point_data = {name: np.ascontiguousarray(W[:, i]) for i, name in enumerate(mode_names(fe_modes, table))}
    out = meshio.Mesh(pts, [("triangle", np.ascontiguousarray(mesh.t.T))], point_data=point_data,
                      field_data={"frequency_hz": np.asarray(fe_modes.frequency_hz, dtype=float)})
    try:
        with atomic_path(target, suffix=target.suffix) as tmp:
            # XDMF with inline XML data: no HDF5 side file that would carry the temporary name
            kw = {"data_format": "XML"} if fmt == "xdmf" else {}
            meshio.write(tmp, out, file_format=fmt, **kw)
    except OSError as e:
        raise FileFormatError(f"{target}: cannot write modes: {e.__class__.__name__}: {e}") from None
    return target
