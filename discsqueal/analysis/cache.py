"""On-disk cache of FE stages: a second ``modes`` / ``analyse`` on the same disc skips the FE solve.

One entry per :func:`~discsqueal.analysis.fe.solve_fe` call, keyed by
everything the result depends on (:func:`cache_key`: geometry with its
material, thickness, holes and point masses; mesh settings; band; element and
plate theory; the identification's ``m_max``; the package version and the
entry format).  An entry is one ``.npz`` file (no pickles) holding the
frequencies, the mode vectors, the mesh (points, triangles, boundaries), the
identification table and a SHA-256 checksum of all of it.  A file whose
checksum does not match, that cannot be read, or whose key is not the one
asked for (a foreign or stale entry) is never used: it is removed and the
stage recomputed.

Where: ``$DISCSQUEAL_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/discsqueal``,
else ``~/.cache/discsqueal``.  Size: at most ``$DISCSQUEAL_CACHE_MB``
megabytes (default :data:`DEFAULT_MAX_MB`); the least recently used entries
are evicted first (a hit refreshes the entry's time).  Writes are atomic
(temporary file, then rename), so a crash leaves no half entry.

The scikit-fem bases are not stored: a stage read from the cache carries
:class:`DeferredBasis` objects that rebuild them from the stored mesh on first
use (a figure, a VTU file, the reduced models of ``analyse``), so commands that
only print the table never build them.  Both plate theories are cached: a
Kirchhoff entry holds the Argyris (or Morley) mode vectors, a Mindlin entry
the full ``[w | gamma_x | gamma_y]`` vectors with the shear factor and the
Lagrange order of the shear field, from which the Argyris and shear bases are
rebuilt with the solver's quadrature.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..fem.eigen import FEModes
from ..fem.identify import Doublet, ModeId, ModeTable
from ..meshes.gmsh_mesh import DiscMesh

__all__ = ["DEFAULT_MAX_MB", "FORMAT", "DeferredBasis", "FECache", "cache_key", "default_cache_dir", "resolve_cache"]

#: Default size limit of the cache directory in MB (``$DISCSQUEAL_CACHE_MB`` overrides).
DEFAULT_MAX_MB = 2000.0

#: Entry format; bump when the stored fields change.
FORMAT = 1

#: Plate theory of a key made without one (Kirchhoff keys are unchanged since the first format).
THEORY = "kirchhoff"


def default_cache_dir() -> Path:
    """``$DISCSQUEAL_CACHE_DIR``, else ``$XDG_CACHE_HOME/discsqueal``, else ``~/.cache/discsqueal``."""
    env = os.environ.get("DISCSQUEAL_CACHE_DIR")
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "discsqueal"


def cache_key(geometry_key: str, m_max: int, plate_theory: str = THEORY) -> str:
    """SHA-256 of the FE inputs' key, the identification's ``m_max``, plate theory, package version and format."""
    text = repr((geometry_key, int(m_max), str(plate_theory), __version__, FORMAT))
    return hashlib.sha256(text.encode()).hexdigest()


class DeferredBasis:
    """A scikit-fem basis built on first attribute access (from a cached mesh).

    Parameters
    ----------
    mesh
        The ``skfem`` mesh.
    element
        ``"argyris"`` or ``"morley"`` (the plate bases, :func:`~discsqueal.fem.plate.plate_basis`), or
        ``"P1"`` .. ``"P4"`` (the Lagrange basis of a Mindlin shear-strain component).
    intorder
        Quadrature order (default: the element's, as :func:`~discsqueal.fem.plate.plate_basis`).
    """

    def __init__(self, mesh: Any, element: str, intorder: int | None = None) -> None:
        self._mesh = mesh
        self._element = element
        self._intorder = intorder
        self._basis: Any = None

    @property
    def built(self) -> bool:
        """True once the basis has been built."""
        return self._basis is not None

    def resolve(self) -> Any:
        """The real ``CellBasis`` (built now if needed)."""
        if self._basis is None:
            if self._element.startswith("P"):
                from ..fem.mindlin import shear_basis

                self._basis = shear_basis(self._mesh, int(self._element[1:]), self._intorder)
            else:
                from ..fem.plate import plate_basis

                self._basis = plate_basis(self._mesh, self._element, self._intorder)
        return self._basis

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.resolve(), name)


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _table_json(table: ModeTable) -> dict[str, Any]:
    return {"modes": [vars(m) for m in table.modes], "doublets": [vars(d) for d in table.doublets],
            "singlets": [m.index for m in table.singlets]}


def _table_from(d: dict[str, Any]) -> ModeTable:
    modes = tuple(ModeId(**m) for m in d["modes"])
    return ModeTable(modes=modes, doublets=tuple(Doublet(**x) for x in d["doublets"]),
                     singlets=tuple(modes[i] for i in d["singlets"]))


class FECache:
    """A directory of cached FE stages with a size limit (least recently used evicted first).

    Parameters
    ----------
    directory
        Cache folder (default :func:`default_cache_dir`).
    max_mb
        Size limit in MB (default ``$DISCSQUEAL_CACHE_MB`` or :data:`DEFAULT_MAX_MB`).
    """

    def __init__(self, directory: str | os.PathLike | None = None, max_mb: float | None = None) -> None:
        self.directory = Path(directory) if directory is not None else default_cache_dir()
        if max_mb is None:
            max_mb = float(os.environ.get("DISCSQUEAL_CACHE_MB", DEFAULT_MAX_MB))
        self.max_bytes = int(float(max_mb) * 1e6)
        self.hits = 0
        self.misses = 0
        self.rejected = 0

    def path(self, key: str) -> Path:
        """File of the entry ``key``."""
        return self.directory / f"fe-{key}.npz"

    # -- reading -----------------------------------------------------------
    def load(self, key: str, geometry: Any, mesh_settings: Any, band_hz: tuple[float, float], element: str) -> Any:
        """The cached :class:`~discsqueal.analysis.fe.FEStage` of ``key``, or None (missing, corrupt or foreign)."""
        from .fe import FEStage

        path = self.path(key)
        if not path.is_file():
            self.misses += 1
            return None
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {name: z[name] for name in z.files}
            stored = str(arrays.pop("checksum"))
            if stored != _checksum(arrays):
                raise ValueError("checksum mismatch")
            meta = json.loads(str(arrays["meta"]))
            if meta.get("key") != key or meta.get("format") != FORMAT or meta.get("version") != __version__:
                raise ValueError("foreign entry")
            mesh = self._mesh(arrays, meta)
            dm = DiscMesh(mesh=mesh, geometry=geometry, settings=mesh_settings, sectors=int(meta["sectors"]),
                          boundary_radii={k: float(v) for k, v in meta["boundary_radii"].items()})
            theory = meta.get("theory", THEORY)
            if theory == "mindlin":
                from ..fem.mindlin import INTORDER, MindlinModes

                fm = MindlinModes(omega=arrays["omega"], vectors=arrays["vectors"],
                                  basis=DeferredBasis(mesh, "argyris", INTORDER),
                                  shear_basis=DeferredBasis(mesh, f"P{int(meta['shear_order'])}", INTORDER),
                                  geometry=geometry, ndofs=int(meta["ndofs"]), n_free=int(meta["n_free"]),
                                  shear_factor=float(meta["shear_factor"]), element=str(meta["fe_element"]))
            else:
                fm = FEModes(omega=arrays["omega"], vectors=arrays["vectors"], basis=DeferredBasis(mesh, element),
                             geometry=geometry, element=element, ndofs=int(meta["ndofs"]), n_free=int(meta["n_free"]))
            table = _table_from(meta["table"])
        except Exception:  # noqa: BLE001 - any unreadable entry is recomputed, never used
            self.rejected += 1
            self.misses += 1
            try:
                path.unlink()
            except OSError:
                pass
            return None
        try:
            os.utime(path)  # least recently *used*
        except OSError:
            pass
        self.hits += 1
        timings = dict(meta.get("timings", {}))
        timings["cache"] = "hit"
        return FEStage(fe_modes=fm, table=table, key=meta["geometry_key"], timings=timings, geometry=geometry,
                       mesh_settings=mesh_settings, band_hz=band_hz, element=element, mesh=dm, plate_theory=theory)

    @staticmethod
    def _mesh(arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> Any:
        from skfem import MeshTri

        mesh = MeshTri(np.ascontiguousarray(arrays["p"]), np.ascontiguousarray(arrays["t"]))
        bnd = {name: np.asarray(arrays[f"boundary_{i}"], dtype=np.int64) for i, name in enumerate(meta["boundaries"])}
        return mesh.with_boundaries(bnd)

    # -- writing -----------------------------------------------------------
    def store(self, key: str, stage: Any) -> Path | None:
        """Write ``stage`` under ``key`` (atomically), then evict down to the size limit.  None if not storable."""
        dm = stage.mesh
        from skfem import MeshTri

        if dm is None or type(dm.mesh) is not type(MeshTri()):
            return None  # order-2 meshes are not cached
        fm = stage.fe_modes
        names = list(dm.mesh.boundaries or {})
        theory = getattr(fm, "plate_theory", THEORY)
        extra: dict[str, Any] = {}
        if theory == "mindlin":
            from ..fem.mindlin import shear_order

            extra = {"shear_order": shear_order(fm.shear_basis), "shear_factor": float(fm.shear_factor), "fe_element": fm.element}
        meta = {"key": key, "geometry_key": stage.key, "format": FORMAT, "version": __version__, "theory": theory,
                **extra,
                "element": stage.element, "ndofs": fm.ndofs, "n_free": fm.n_free, "sectors": dm.sectors,
                "boundary_radii": {k: float(v) for k, v in dm.boundary_radii.items()}, "boundaries": names,
                "timings": {k: v for k, v in stage.timings.items() if isinstance(v, (int, float))},
                "table": _table_json(stage.table)}
        arrays = {"omega": np.asarray(fm.omega, dtype=float), "vectors": np.asarray(fm.vectors, dtype=float),
                  "p": np.asarray(dm.mesh.p, dtype=float), "t": np.asarray(dm.mesh.t, dtype=np.int64),
                  "meta": np.array(json.dumps(meta, allow_nan=True))}
        for i, name in enumerate(names):
            arrays[f"boundary_{i}"] = np.asarray(dm.mesh.boundaries[name], dtype=np.int64)
        arrays["checksum"] = np.array(_checksum(arrays))
        self.directory.mkdir(parents=True, exist_ok=True)
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        fd, tmp = tempfile.mkstemp(prefix=".fe-", suffix=".tmp", dir=self.directory)
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(buf.getbuffer())
            os.chmod(tmp, 0o644)
            os.replace(tmp, self.path(key))
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise
        self.evict(keep=self.path(key))
        return self.path(key)

    def entries(self) -> list[Path]:
        """Entry files, least recently used first."""
        if not self.directory.is_dir():
            return []
        files = []
        for p in self.directory.glob("fe-*.npz"):
            try:
                files.append((p.stat().st_mtime, p))
            except OSError:
                pass
        return [p for _, p in sorted(files)]

    def size_bytes(self) -> int:
        """Total size of the entries in bytes."""
        total = 0
        for p in self.entries():
            try:
                total += p.stat().st_size
            except OSError:
                pass
        return total

    def evict(self, keep: Path | None = None) -> int:
        """Remove least recently used entries until the total is within the limit; returns the count removed."""
        files = self.entries()
        sizes = {}
        for p in files:
            try:
                sizes[p] = p.stat().st_size
            except OSError:
                sizes[p] = 0
        total = sum(sizes.values())
        removed = 0
        for p in files:
            if total <= self.max_bytes:
                break
            if keep is not None and p == keep:
                continue
            try:
                p.unlink()
                total -= sizes[p]
                removed += 1
            except OSError:
                pass
        return removed


def resolve_cache(cache: Any) -> FECache | None:
    """``None`` / ``False``: no cache; ``True``: :class:`FECache` in the default directory; a path or an :class:`FECache`."""
    if cache is None or cache is False:
        return None
    if cache is True:
        return FECache()
    if isinstance(cache, FECache):
        return cache
    if isinstance(cache, (str, os.PathLike)):
        return FECache(cache)
    from ..errors import ParameterError

    raise ParameterError("cache", cache, "", "None, False, True, a directory or an FECache")
