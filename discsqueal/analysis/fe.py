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
from ..fem.mindlin import DEFAULT_MESH as MINDLIN_MESH
from ..fem.mindlin import solve_mindlin_modes
from ..fem.mindlin_analytic import mindlin_frequency_roots
from ..meshes.geometry import DiscGeometry
from ..meshes.gmsh_mesh import DiscMesh, MeshSettings, mesh_disc
from ..parameters import PLATE_THEORIES

__all__ = ["BAND_MARGIN", "CORRECTION_NOTE", "ELEMENTS", "FEStage", "PLATE_THEORIES", "default_band_hz",
           "default_mesh", "geometry_key", "mindlin_correction", "plate_theory_note", "solve_fe"]

Progress = Callable[[str], None]

#: Plate elements offered (Kirchhoff).
ELEMENTS: tuple[str, ...] = ("argyris", "morley")

#: Relative margin of the default ``modes`` band above the highest requested analytic frequency.
BAND_MARGIN = 0.10


#: Relative Mindlin correction of the band's frequencies above which a Kirchhoff run says so.
CORRECTION_NOTE = 0.02


def _roots(disc: Any, n: int, count: int, plate_theory: str) -> Any:
    if plate_theory == "mindlin":
        return mindlin_frequency_roots(disc, n, count)
    return frequency_roots(disc, n, count)


def default_band_hz(disc: Any, n_max: int, m_max: int, plate_theory: str = "kirchhoff") -> tuple[float, float]:
    """``(0, 1.1 max f_{n,m})`` over ``n <= n_max, m <= m_max`` of the nominal (Bessel) disc, in Hz.

    ``plate_theory`` chooses the Bessel solution: Kirchhoff or Mindlin (whose
    frequencies of a thick disc are lower, so its band is narrower).
    """
    check_choice("plate_theory", plate_theory, PLATE_THEORIES)
    top = max(float(_roots(disc, n, m_max + 1, plate_theory)[-1]) for n in range(n_max + 1))
    return 0.0, (1.0 + BAND_MARGIN) * top / (2.0 * math.pi)


def mindlin_correction(disc: Any, band_hz: tuple[float, float], *, n_max: int = 40, m_max: int = 2) -> tuple[float, int, int]:
    """Largest ``1 - f_Mindlin / f_Kirchhoff`` over the Bessel modes of ``disc`` whose Kirchhoff frequency is in ``band_hz``.

    The estimate of how much a Kirchhoff run overestimates the band's
    frequencies: the analytic modes of the equivalent annular disc (the
    nominal :class:`~discsqueal.parameters.AnnularDisc`: same radii, thickness,
    edges; holes and other perturbations ignored), ``n <= n_max``,
    ``m <= m_max`` (n stops at the first n >= 2 whose lowest mode lies above the band).  Returns ``(correction, n, m)`` of the worst mode, or
    ``(0.0, -1, -1)`` when no mode is in the band.
    """
    lo, hi = (float(x) for x in band_hz)
    worst = (0.0, -1, -1)
    for n in range(n_max + 1):
        fk = frequency_roots(disc, n, m_max + 1) / (2.0 * math.pi)
        if n >= 2 and fk[0] > hi:  # (m = 0) frequencies rise with n from n = 2 on
            break
        inside = [m for m in range(m_max + 1) if lo <= fk[m] <= hi]
        if not inside:
            continue
        fm = mindlin_frequency_roots(disc, n, max(inside) + 1) / (2.0 * math.pi)
        for m in inside:
            c = 1.0 - float(fm[m] / fk[m])
            if c > worst[0]:
                worst = (c, n, m)
    return worst


def plate_theory_note(disc: Any, band_hz: tuple[float, float], plate_theory: str) -> str | None:
    """One line when Kirchhoff is used where the Mindlin correction in the band exceeds :data:`CORRECTION_NOTE`, else None."""
    if plate_theory != "kirchhoff":
        return None
    c, n, m = mindlin_correction(disc, band_hz)
    if c <= CORRECTION_NOTE:
        return None
    return (f"Kirchhoff plate theory on a disc where shear deformation matters: the Mindlin frequencies of the "
            f"equivalent annular disc are up to {100 * c:.0f} % lower in the band (n = {n}, m = {m}); "
            "use plate_theory = \"mindlin\" (docs/thick_plates.md)")


def default_mesh(plate_theory: str = "kirchhoff") -> MeshSettings:
    """The package's default mesh of each plate theory (``MeshSettings()``, :data:`discsqueal.fem.mindlin.DEFAULT_MESH`)."""
    check_choice("plate_theory", plate_theory, PLATE_THEORIES)
    return MINDLIN_MESH if plate_theory == "mindlin" else MeshSettings()


def geometry_key(geometry: DiscGeometry, mesh_settings: MeshSettings | None, band_hz: tuple[float, float],
                 element: str, plate_theory: str = "kirchhoff") -> str:
    """SHA-256 of everything the FE stage depends on (geometry, mesh settings, band, element, plate theory).

    Built from the ``repr`` of the frozen dataclasses (floats print with their
    exact round-trip digits), so equal inputs give equal keys on any machine.
    Kirchhoff keys are those of the inputs without the theory (unchanged caches).
    """
    check_choice("plate_theory", plate_theory, PLATE_THEORIES)
    parts: tuple = (geometry, mesh_settings or default_mesh(plate_theory), tuple(float(x) for x in band_hz), element)
    if plate_theory != "kirchhoff":
        parts = parts + (plate_theory,)
    return hashlib.sha256(repr(parts).encode()).hexdigest()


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
    geometry, mesh_settings, band_hz, element, plate_theory
        The inputs (``element``: the element of the deflection w; the Mindlin
        modes name theirs, ``fe_modes.element = "argyris+P2"``).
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
    plate_theory: str = "kirchhoff"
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
             progress: Progress | None = None, plate_theory: str = "kirchhoff", cache: Any = None,
             method: str = "block", nominal: "FEStage | None" = None) -> FEStage:
    """Mesh ``geometry``, solve the plate modes in ``band_hz`` and identify them.

    Parameters
    ----------
    geometry
        :class:`~discsqueal.meshes.geometry.DiscGeometry`.
    mesh_settings
        :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings` (default: :func:`default_mesh` of the theory).
    band_hz
        ``(low, high)`` in Hz: every mode in the band is solved.
    element
        ``"argyris"`` (default) or ``"morley"`` (Kirchhoff only).
    m_max
        Highest nodal-circle count the identification considers.
    progress
        Called with a short message per step.
    plate_theory
        ``"kirchhoff"`` (default: :func:`~discsqueal.fem.eigen.solve_modes`) or
        ``"mindlin"`` (:func:`~discsqueal.fem.mindlin.solve_mindlin_modes`: Argyris
        w + P2 shear strain, kappa = pi^2/12; docs/thick_plates.md).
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
    check_choice("plate_theory", plate_theory, PLATE_THEORIES)
    if plate_theory == "mindlin" and element != "argyris":
        raise ParameterError("element", element, "", "'argyris'", "the Mindlin plate uses the Argyris deflection")
    settings = mesh_settings or default_mesh(plate_theory)
    lo, hi = (float(x) for x in band_hz)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
        raise ParameterError("band_hz", [lo, hi], "Hz", "[low, high] with 0 <= low < high")
    say = progress or (lambda msg: None)
    gkey = geometry_key(geometry, settings, (lo, hi), element, plate_theory)
    dm = start = None
    kirchhoff = plate_theory == "kirchhoff"  # the morphed warm start holds Kirchhoff FE modes only
    if (kirchhoff and nominal is not None and nominal.mesh is not None and nominal.element == element
            and nominal.mesh_settings == settings and tuple(nominal.band_hz) == (lo, hi)):
        from ..meshes.morph import morph_mesh

        dm = morph_mesh(nominal.mesh, geometry)
        if dm is not None:
            start = nominal.fe_modes.vectors
    store = None
    if cache is not None and cache is not False:
        from .cache import cache_key, resolve_cache

        store = resolve_cache(cache)
        ckey = cache_key(gkey if dm is None else f"{gkey}|morphed from {nominal.key}", m_max, plate_theory)
        hit = store.load(ckey, geometry, settings, (lo, hi), element)
        if hit is not None:
            say(f"FE modes in {lo:g}..{hi:g} Hz from the cache ({store.path(ckey).name})")
            return replace(hit, store=store)
    t0 = time.perf_counter()
    if dm is None:
        say("meshing")
        dm = mesh_disc(geometry, settings)
        say(f"{dm.n_elements} triangles, {dm.sectors}-fold mesh symmetry; {plate_theory} FE modes in {lo:g}..{hi:g} Hz")
    else:
        say(f"{dm.n_elements} triangles morphed from the nominal mesh; FE modes in {lo:g}..{hi:g} Hz")
    t1 = time.perf_counter()
    if plate_theory == "mindlin":
        fm = solve_mindlin_modes(dm, band_hz=(lo, hi))
    else:
        fm = solve_modes(dm, element=element, band_hz=(lo, hi), method=method, start=start)
    t2 = time.perf_counter()
    if fm.n_modes == 0:
        raise ParameterError("band_hz", [lo, hi], "Hz", "a band containing at least one mode")
    table = identify_modes(fm, m_max=m_max)
    t3 = time.perf_counter()
    stage = FEStage(fe_modes=fm, table=table, key=gkey,
                    timings={"mesh": round(t1 - t0, 3), "fe_modes": round(t2 - t1, 3), "identify": round(t3 - t2, 3),
                             **({"morphed": 1} if start is not None else {})},
                    geometry=geometry, mesh_settings=settings, band_hz=(lo, hi), element=element, mesh=dm, store=store,
                    plate_theory=plate_theory)
    if store is not None:
        try:
            store.store(ckey, stage)
        except OSError as exc:  # a full or read-only cache directory costs the next run a solve, nothing else
            say(f"FE cache not written ({type(exc).__name__}: {exc})")
    return stage
