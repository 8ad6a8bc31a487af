"""The FE chain, written once: geometry -> mesh -> plate modes -> identification.

Every driver that needs FE modes of a disc (``modes``, ``analyse``, studies,
mesh-error estimates, split comparisons) calls :func:`solve_fe`; the result
(:class:`FEStage`) also caches what is derived from the modes alone (mesh
errors, the tabulation on the contact's polar grid), so that a sweep over
contact or operating conditions does that once per geometry.
"""

from __future__ import annotations

import hashlib
import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Callable

from ..errors import ParameterError, check_choice
from ..fem.analytic import frequency_roots
from ..fem.eigen import FEModes, solve_modes
from ..fem.identify import ModeTable, identify_modes
from ..meshes.geometry import DiscGeometry
from ..meshes.gmsh_mesh import DiscMesh, MeshSettings, mesh_disc

__all__ = ["BAND_MARGIN", "ELEMENTS", "FEStage", "default_band_hz", "geometry_key", "solve_fe"]

Progress = Callable[[str], None]

#: Plate elements offered (Kirchhoff).
ELEMENTS: tuple[str, ...] = ("argyris", "morley")

#: Relative margin of the default ``modes`` band above the highest requested analytic frequency.
BAND_MARGIN = 0.10


def default_band_hz(disc: Any, n_max: int, m_max: int) -> tuple[float, float]:
    """``(0, 1.1 max f_{n,m})`` over ``n <= n_max, m <= m_max`` of the nominal (Bessel) disc, in Hz."""
    top = max(float(frequency_roots(disc, n, m_max + 1)[-1]) for n in range(n_max + 1))
    return 0.0, (1.0 + BAND_MARGIN) * top / (2.0 * math.pi)


def geometry_key(geometry: DiscGeometry, mesh_settings: MeshSettings | None, band_hz: tuple[float, float],
                 element: str) -> str:
    """SHA-256 of everything the FE stage depends on (geometry, mesh settings, band, element).

    Built from the ``repr`` of the frozen dataclasses (floats print with their
    exact round-trip digits), so equal inputs give equal keys on any machine.
    """
    text = repr((geometry, mesh_settings or MeshSettings(), tuple(float(x) for x in band_hz), element))
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True, eq=False)
class FEStage:
    """FE modes of one geometry, their identification, and what derives from them alone.

    Attributes
    ----------
    mesh
        The :class:`~discsqueal.meshes.gmsh_mesh.DiscMesh` (``None`` when the
        stage came from a cache).
    fe_modes
        :class:`~discsqueal.fem.eigen.FEModes`.
    table
        :class:`~discsqueal.fem.identify.ModeTable`.
    key
        :func:`geometry_key` of the inputs.
    timings
        Seconds per step (``mesh``, ``fe_modes``, ``identify``).
    geometry, mesh_settings, band_hz, element
        The inputs.
    cache
        Derived data (mesh-error estimate, polar tabulations), filled on demand.
    store
        The on-disk :class:`~discsqueal.analysis.cache.FECache` the stage was
        read from or written to (None: not cached); the mesh-error estimate's
        coarser solve uses it too.
    """

    fe_modes: FEModes
    table: ModeTable
    key: str
    timings: dict
    geometry: DiscGeometry
    mesh_settings: MeshSettings
    band_hz: tuple[float, float]
    element: str = "argyris"
    mesh: DiscMesh | None = None
    cache: dict = field(default_factory=dict)
    store: Any = None

    def mesh_errors(self) -> Any:
        """Mesh-error estimate of every frequency and split (:func:`~discsqueal.analysis.mesh_errors.mesh_errors`, cached)."""
        if "mesh_errors" not in self.cache:
            from .mesh_errors import mesh_errors

            self.cache["mesh_errors"] = mesh_errors(self)
        return self.cache["mesh_errors"]

    def tabulated(self, contact: Any, n_time: int) -> Any:
        """All modes on the polar grid of ``contact``'s radii (cached per radii and ``n_time``)."""
        from ..quantities import mode_label
        from ..reduced.fe_projection import tabulate_fe
        from ..reduced.polar import contact_polar_grid

        key = ("polar", contact.inner_radius, contact.outer_radius, int(n_time))
        if key not in self.cache:
            grid = contact_polar_grid(contact, n_time)
            labels = [f"{mode_label(md.n, md.m)} #{md.index}" for md in self.table.modes]
            self.cache[key] = tabulate_fe(self.fe_modes, list(range(self.fe_modes.n_modes)), grid, labels=labels,
                                          nodal_diameters=[md.n for md in self.table.modes])
        return self.cache[key]


def solve_fe(geometry: DiscGeometry, *, mesh_settings: MeshSettings | None = None,
             band_hz: tuple[float, float] = (0.0, 15000.0), element: str = "argyris", m_max: int = 3,
             progress: Progress | None = None, cache: Any = None, method: str = "block",
             nominal: "FEStage | None" = None) -> FEStage:
    """Mesh ``geometry``, solve the plate modes in ``band_hz`` and identify them.

    Parameters
    ----------
    geometry
        :class:`~discsqueal.meshes.geometry.DiscGeometry`.
    mesh_settings
        :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings` (default: the package default).
    band_hz
        ``(low, high)`` in Hz: every mode in the band is solved.
    element
        ``"argyris"`` (default) or ``"morley"``.
    m_max
        Highest nodal-circle count the identification considers.
    progress
        Called with a short message per step.
    cache
        On-disk cache (:func:`~discsqueal.analysis.cache.resolve_cache`): None
        or False (default) solves; True uses the user cache directory; a
        directory or an :class:`~discsqueal.analysis.cache.FECache`.  A valid
        entry replaces the solve; a corrupt or foreign one is recomputed.
    method
        Eigensolver (:func:`~discsqueal.fem.eigen.shift_invert_modes`): ``"block"`` or ``"legacy"``.
    nominal
        The solved stage of a nearby geometry (a tolerance study's nominal
        disc, same mesh settings, band and element): its mesh is morphed onto
        ``geometry`` (:func:`~discsqueal.meshes.morph.morph_mesh`; same
        topology and DOF numbering) and its modes start the eigensolver.  If
        the morph does not apply, ``geometry`` is meshed anew.  The result is
        a discretisation of the same geometry on another mesh: it agrees with
        the remeshed solve within the FE (mesh) error.
    """
    check_choice("element", element, ELEMENTS)
    settings = mesh_settings or MeshSettings()
    lo, hi = (float(x) for x in band_hz)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
        raise ParameterError("band_hz", [lo, hi], "Hz", "[low, high] with 0 <= low < high")
    say = progress or (lambda msg: None)
    gkey = geometry_key(geometry, settings, (lo, hi), element)
    dm = start = None
    if (nominal is not None and nominal.mesh is not None and nominal.element == element
            and nominal.mesh_settings == settings and tuple(nominal.band_hz) == (lo, hi)):
        from ..meshes.morph import morph_mesh

        dm = morph_mesh(nominal.mesh, geometry)
        if dm is not None:
            start = nominal.fe_modes.vectors
    store = None
    if cache is not None and cache is not False:
        from .cache import cache_key, resolve_cache

        store = resolve_cache(cache)
        ckey = cache_key(gkey if dm is None else f"{gkey}|morphed from {nominal.key}", m_max)
        hit = store.load(ckey, geometry, settings, (lo, hi), element)
        if hit is not None:
            say(f"FE modes in {lo:g}..{hi:g} Hz from the cache ({store.path(ckey).name})")
            return replace(hit, store=store)
    t0 = time.perf_counter()
    if dm is None:
        say("meshing")
        dm = mesh_disc(geometry, settings)
        say(f"{dm.n_elements} triangles, {dm.sectors}-fold mesh symmetry; FE modes in {lo:g}..{hi:g} Hz")
    else:
        say(f"{dm.n_elements} triangles morphed from the nominal mesh; FE modes in {lo:g}..{hi:g} Hz")
    t1 = time.perf_counter()
    fm = solve_modes(dm, element=element, band_hz=(lo, hi), method=method, start=start)
    t2 = time.perf_counter()
    if fm.n_modes == 0:
        raise ParameterError("band_hz", [lo, hi], "Hz", "a band containing at least one mode")
    table = identify_modes(fm, m_max=m_max)
    t3 = time.perf_counter()
    stage = FEStage(fe_modes=fm, table=table, key=gkey,
                    timings={"mesh": round(t1 - t0, 3), "fe_modes": round(t2 - t1, 3), "identify": round(t3 - t2, 3),
                             **({"morphed": 1} if start is not None else {})},
                    geometry=geometry, mesh_settings=settings, band_hz=(lo, hi), element=element, mesh=dm, store=store)
    if store is not None:
        try:
            store.store(ckey, stage)
        except OSError as exc:  # a full or read-only cache directory costs the next run a solve, nothing else
            say(f"FE cache not written ({type(exc).__name__}: {exc})")
    return stage
