"""Reading and writing disc meshes (the one module that imports :mod:`meshio`, lazily).

Boundary names survive a round trip:

- ``.msh`` files are written as gmsh 2.2 ASCII (17 significant digits, exact
  coordinates): one line element per boundary edge and name, with the name as a
  physical group;
- other meshio formats (``.vtu``, ...) get one line element per boundary edge
  and an integer cell-data array ``"boundary:<name>"`` (1 = on the boundary).

On reading, boundary names are taken from gmsh physical names, meshio cell sets
and ``"boundary:<name>"`` arrays (named line elements -> facets).  With a
``geometry``, the standard names (``"inner"``, ``"outer"``, ``"holes"``,
``"hole_<i>"``) missing from the file are added by the circle each boundary edge
lies on.
"""

from __future__ import annotations

import contextlib
import io as _io
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DiscsquealError, FileFormatError, OptionalDependencyError
from .geometry import DiscGeometry
from .gmsh_mesh import DiscMesh, classify_boundaries

_PREFIX = "boundary:"


def _meshio() -> Any:
    try:
        import meshio
    except ImportError:  # pragma: no cover - meshio is a declared dependency
        raise OptionalDependencyError("meshio", "Reading and writing mesh files") from None
    return meshio


def _boundary_items(mesh: Any) -> list[tuple[str, np.ndarray]]:
    """Named boundaries to write; ``holes`` is skipped when it is the union of the ``hole_<i>``."""
    b = dict(mesh.boundaries or {})
    parts = [np.asarray(v) for k, v in b.items() if k.startswith("hole_")]
    if "holes" in b:
        union = np.unique(np.concatenate(parts)) if parts else np.zeros(0, dtype=np.int64)
        if np.array_equal(np.unique(np.asarray(b["holes"])), union):
            del b["holes"]
    return [(k, np.asarray(v, dtype=np.int64)) for k, v in b.items()]


def _cells(mesh: Any) -> tuple[np.ndarray, str, np.ndarray]:
    """Points (n, 3), triangle cell type and connectivity (m, 3 or 6)."""
    from skfem import MeshTri2

    if isinstance(mesh, MeshTri2):
        nv = mesh.nvertices
        pts = mesh.doflocs.T
        mids = nv + mesh.t2f  # P2 facet dofs follow the vertices; edges (0,1), (1,2), (0,2)
        conn = np.vstack([mesh.t, mids[0], mids[1], mids[2]]).T
        kind = "triangle6"
    else:
        pts = mesh.p.T
        conn = mesh.t.T
        kind = "triangle"
    pts3 = np.zeros((pts.shape[0], 3))
    pts3[:, :2] = pts
    return pts3, kind, conn


def save_mesh(disc_mesh: DiscMesh | Any, path: str | PathLike[str], file_format: str | None = None) -> Path:
    """Write a mesh with its named boundaries.

    Parameters
    ----------
    disc_mesh
        A :class:`~discsqueal.meshes.gmsh_mesh.DiscMesh` or a ``skfem`` triangle mesh.
    path
        Output file; the format follows the suffix (``.msh``: gmsh 2.2 ASCII,
        ``.vtu``, ... via meshio).
    file_format
        meshio format name overriding the suffix.

    Returns
    -------
    Path
        The path written.
    """
    meshio = _meshio()
    mesh = disc_mesh.mesh if isinstance(disc_mesh, DiscMesh) else disc_mesh
    path = Path(path)
    pts, kind, conn = _cells(mesh)
    items = _boundary_items(mesh)
    facets = mesh.facets
    fmt = file_format or ("gmsh22" if path.suffix == ".msh" else None)
    try:
        if fmt is not None and fmt.startswith("gmsh"):
            cells = [(kind, conn)]
            phys = [np.ones(len(conn), dtype=np.int32)]
            field_data = {"disc": np.array([1, 2])}
            for tag, (name, f) in enumerate(items, start=2):
                cells.append(("line", facets[:, f].T))
                phys.append(np.full(f.size, tag, dtype=np.int32))
                field_data[name] = np.array([tag, 1])
            out = meshio.Mesh(pts, cells, cell_data={"gmsh:physical": phys, "gmsh:geometrical": phys},
                              field_data=field_data)
            meshio.write(path, out, file_format=fmt, binary=False)
        else:
            allf = np.unique(np.concatenate([f for _, f in items])) if items else np.zeros(0, dtype=np.int64)
            cells = [(kind, conn), ("line", facets[:, allf].T)]
            cell_data = {}
            for name, f in items:
                on = np.isin(allf, f).astype(np.int32)
                cell_data[_PREFIX + name] = [np.zeros(len(conn), dtype=np.int32), on]
            meshio.write(path, meshio.Mesh(pts, cells, cell_data=cell_data), file_format=fmt)
    except (OSError, ValueError, KeyError) as e:
        raise FileFormatError(f"{path}: cannot write mesh: {e.__class__.__name__}: {e}") from None
    except Exception as e:  # meshio.WriteError and friends
        raise FileFormatError(f"{path}: cannot write mesh: {e.__class__.__name__}: {e}") from None
    return path


def _named_lines(m: Any) -> dict[str, np.ndarray]:
    """Name -> (k, 2) vertex pairs of named line elements in a meshio mesh."""
    out: dict[str, list[np.ndarray]] = {}
    blocks = [(i, c.type, np.asarray(c.data)) for i, c in enumerate(m.cells)]
    lines = [(i, d[:, :2]) for i, t, d in blocks if t in ("line", "line3")]
    # gmsh physical names
    phys = m.cell_data.get("gmsh:physical")
    if phys is not None and m.field_data:
        names = {int(v[0]): k for k, v in m.field_data.items() if len(v) > 1 and int(v[1]) == 1}
        for i, d in lines:
            tags = np.asarray(phys[i])
            for tag, name in names.items():
                sel = tags == tag
                if sel.any():
                    out.setdefault(name, []).append(d[sel])
    # meshio cell sets
    for name, per_block in (m.cell_sets or {}).items():
        if name.startswith("gmsh:"):
            continue
        for i, d in lines:
            idx = np.asarray(per_block[i]) if i < len(per_block) and per_block[i] is not None else np.zeros(0, int)
            idx = idx[idx >= 0]
            if idx.size:
                out.setdefault(name, []).append(d[idx])
    # our own indicator arrays
    for key, per_block in m.cell_data.items():
        if not key.startswith(_PREFIX):
            continue
        for i, d in lines:
            sel = np.asarray(per_block[i]) > 0
            if sel.any():
                out.setdefault(key[len(_PREFIX):], []).append(d[sel])
    return {k: np.vstack(v) for k, v in out.items()}


def _facet_indices(mesh: Any, pairs: np.ndarray, path: Path, name: str) -> np.ndarray:
    f = np.sort(mesh.facets, axis=0)
    n = mesh.p.shape[1]
    keys = f[0].astype(np.int64) * n + f[1]
    order = np.argsort(keys)
    q = np.sort(pairs, axis=1)
    qk = q[:, 0].astype(np.int64) * n + q[:, 1]
    pos = np.searchsorted(keys[order], qk)
    pos = np.minimum(pos, keys.size - 1)
    ok = keys[order][pos] == qk
    if not ok.all():
        raise FileFormatError(f"{path}: boundary {name!r} has line elements that are not triangle edges")
    return np.unique(order[pos]).astype(np.int64)


def load_mesh(path: str | PathLike[str], geometry: DiscGeometry | None = None, *, scale: float = 1.0) -> DiscMesh:
    """Read a user's triangle mesh (gmsh ``.msh`` or any meshio format) with its boundary names.

    Parameters
    ----------
    path
        Mesh file.  Coordinates times ``scale`` must be in m, disc centred at
        the origin, in the x-y plane.
    geometry
        Optional :class:`~discsqueal.meshes.geometry.DiscGeometry` the mesh
        discretises: the mesh extent is checked against its outer radius, and
        standard boundary names missing from the file are added geometrically.
    scale
        Factor to m (e.g. ``1e-3`` for a mesh in mm).

    Returns
    -------
    DiscMesh
        With ``settings = None`` and ``geometry`` as given (possibly ``None``).
        A ``triangle6`` file gives a ``skfem.MeshTri2``.

    Raises
    ------
    FileFormatError
        Missing or unreadable file, no triangles, not planar, wrong size for
        ``geometry``, or boundaries that do not fit; the message names the path.
    """
    from skfem import MeshTri, MeshTri2

    meshio = _meshio()
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(f"{path}: no such mesh file")
    fmt = "gmsh" if path.suffix == ".msh" else None  # not ANSYS, which shares the suffix
    chatter = _io.StringIO()
    try:
        with contextlib.redirect_stdout(chatter), contextlib.redirect_stderr(chatter):
            m = meshio.read(path, file_format=fmt)
    except SystemExit:  # meshio exits when no reader accepts the file
        raise FileFormatError(f"{path}: cannot read mesh: not a readable mesh file") from None
    except Exception as e:  # meshio raises ReadError, KeyError, ValueError, ...
        msg = str(e).strip().splitlines()[0] if str(e).strip() else ""
        raise FileFormatError(f"{path}: cannot read mesh: {e.__class__.__name__}: {msg}") from None
    tri = [np.asarray(c.data) for c in m.cells if c.type == "triangle"]
    tri6 = [np.asarray(c.data) for c in m.cells if c.type == "triangle6"]
    if not tri and not tri6:
        raise FileFormatError(f"{path}: no triangle cells (found: {', '.join(c.type for c in m.cells) or 'none'})")
    if tri and tri6:
        raise FileFormatError(f"{path}: mixes linear and quadratic triangles")
    conn = np.vstack(tri6 or tri).astype(np.int64)
    pts = np.asarray(m.points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] < 2:
        raise FileFormatError(f"{path}: points must have 2 or 3 coordinates")
    if pts.shape[1] > 2 and np.any(np.abs(pts[:, 2]) > 1e-12 * max(1.0, np.abs(pts[:, :2]).max())):
        raise FileFormatError(f"{path}: the mesh is not in the x-y plane (non-zero z coordinates)")
    xy = pts[:, :2] * float(scale)
    corners = conn[:, :3]
    used = np.unique(corners)
    new = np.full(len(xy), -1, dtype=np.int64)
    new[used] = np.arange(used.size)
    p = np.ascontiguousarray(xy[used].T)
    mesh = MeshTri(p, np.ascontiguousarray(new[corners].T))
    if geometry is not None:
        r = float(np.hypot(*p).max())
        b = geometry.disc.outer_radius
        if abs(r - b) > 1e-3 * b:
            raise FileFormatError(
                f"{path}: mesh extends to r = {r:.6g} m but the geometry's outer radius is {b:.6g} m "
                f"(wrong units? pass scale=1e-3 for a mesh in mm)"
            )
    boundaries: dict[str, np.ndarray] = {}
    for name, pairs in _named_lines(m).items():
        pairs = new[pairs.astype(np.int64)]
        if np.any(pairs < 0):
            raise FileFormatError(f"{path}: boundary {name!r} uses nodes that belong to no triangle")
        boundaries[name] = _facet_indices(mesh, pairs, path, name)
    if geometry is not None:
        try:
            geo = classify_boundaries(mesh, geometry)
        except DiscsquealError as e:
            raise FileFormatError(f"{path}: {e}") from None
        for k, v in geo.items():
            boundaries.setdefault(k, v)
    holes = [v for k, v in boundaries.items() if k.startswith("hole_")]
    if "holes" not in boundaries and (holes or "inner" in boundaries):
        # discsqueal names: "holes" always exists (empty for a disc without holes)
        boundaries["holes"] = np.unique(np.concatenate(holes)).astype(np.int64) if holes else np.zeros(0, np.int64)
    std = ["inner", "outer", "holes"] + sorted((k for k in boundaries if k.startswith("hole_") and k[5:].isdigit()),
                                                 key=lambda k: int(k[5:]))
    names = [k for k in std if k in boundaries] + [k for k in boundaries if k not in std]
    boundaries = {k: boundaries[k] for k in names}
    mesh = mesh.with_boundaries(boundaries) if boundaries else mesh
    if tri6:
        mesh = _with_midpoints(mesh, MeshTri2, conn, xy, new)
    return DiscMesh(mesh=mesh, geometry=geometry, settings=None, sectors=1)  # type: ignore[arg-type]


def _with_midpoints(mesh: Any, cls: Any, conn: np.ndarray, xy: np.ndarray, new: np.ndarray) -> Any:
    """MeshTri2 whose edge-midpoint nodes are those of the file's triangle6 cells."""
    m2 = cls.from_mesh(mesh)
    n = mesh.p.shape[1]
    mid: dict[int, int] = {}
    for (i, j), k in (((0, 1), 3), ((1, 2), 4), ((2, 0), 5)):
        a, b = new[conn[:, i]], new[conn[:, j]]
        key = np.minimum(a, b) * n + np.maximum(a, b)
        mid.update(zip(key.tolist(), conn[:, k].tolist()))
    f = np.sort(mesh.facets, axis=0)
    fk = (f[0].astype(np.int64) * n + f[1]).tolist()
    doflocs = m2.doflocs.copy()
    doflocs[:, :n] = mesh.p  # exact vertices (from_mesh re-maps them with round-off)
    doflocs[:, n + np.arange(len(fk))] = xy[[mid[k] for k in fk]].T
    from dataclasses import replace

    return replace(m2, doflocs=doflocs, _boundaries=dict(mesh.boundaries or {}))
