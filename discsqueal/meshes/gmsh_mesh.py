r"""Triangular meshes of a :class:`~discsqueal.meshes.geometry.DiscGeometry` with gmsh.

This is the one module that imports :mod:`gmsh`, and only inside functions.

Mesh size control (all lengths in m):

- every circle (inner edge, outer edge, hole edges) is a transfinite curve of
  N equal straight edges, at most ``*_boundary_size`` long *and* subtending at
  most ``boundary_angle`` at the circle's centre (a size field alone does not
  control boundary edge length, and the polygonal boundary sets the error of
  straight-edged elements): the relative geometric error of every circle is
  then bounded by a setting relative to its radius, however small the hole;
- the vertices of each circle are *snapped* outward (``snap``, see
  :func:`snap_factor`).  An inscribed N-gon of a circle of radius R has area
  and perimeter

  .. math::

      A_N = \tfrac{N}{2} R^2 \sin\phi = \pi R^2 (1 - \phi^2/6 + \dots), \qquad
      L_N = 2 N R \sin(\phi/2) = 2 \pi R (1 - \phi^2/24 + \dots), \qquad \phi = 2\pi/N,

  so a hole meshed with 16 edges is 2.6 % too small and its allowed splits
  were up to 5 % off.  Free circles (hole edges, the free outer edge) go on
  the area-preserving radius :math:`R_s = R \sqrt{\phi / \sin\phi}` (area
  exact, perimeter :math:`2\pi R (1 + \phi^2/24 + \dots)`).  The clamped
  hub stays inscribed by default: the clamp is imposed at the vertices and
  the chord midpoints (:mod:`discsqueal.fem.plate`); on the inscribed polygon
  the plate is too large and every frequency converges from below at order
  2, which the mesh-error estimate relies on.  ``snap = "supported"`` puts a
  clamped or simply supported circle on the perimeter-preserving radius
  :math:`R (\phi/2)/\sin(\phi/2)`, half-way in :math:`\phi^2` between the
  inscribed (too soft) and the area-preserving (too stiff) polygon: hole-free
  n = 0..8 at the default mesh within 7.2e-6 of the Bessel values instead of
  5.6e-5, but the remaining n = 0..2 error changes its rate with the mesh
  (docs/fe.md), so the two-level estimate can be 2-4x low there;
- the edge count of every circle is even, and ``boundary_refinement`` r
  multiplies all of them by :math:`2^r` (r = -1 halves them exactly: the
  coarser solve of the mesh-error estimate);
- inside, the target element size grows linearly with the distance d to each
  circle, ``h(d) = h_boundary + grading * d``, capped at ``size``.

Sector-symmetric meshing: if the holes have an N-fold symmetry (N > 1), or
there are no holes (N = ``settings.axisymmetric_sectors``), one sector of angle
2 pi / N is meshed with periodic radial cut lines, rotated N times and the
duplicated cut nodes merged, so that the mesh is exactly N-fold symmetric (to
round-off).  The cut lines are placed in the widest angular gap between holes.
Point masses and the thickness variation do not shape the mesh.  Otherwise the
whole disc is meshed unstructured.

Output is deterministic: one thread, fixed random seed, fixed algorithm; the
same input gives byte-identical node and element arrays.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import (
    DiscsquealError,
    OptionalDependencyError,
    ParameterError,
    check_choice,
    check_int,
    check_positive,
)
from .geometry import DiscGeometry, Hole

if TYPE_CHECKING:  # pragma: no cover
    import skfem

#: Tolerance, as a fraction of the outer radius, for "a node lies on a circle".
ON_CIRCLE_TOLERANCE = 1e-9

#: Largest admissible ``MeshSettings.boundary_angle`` (rad): 8 edges per circle.
MAX_BOUNDARY_ANGLE = math.pi / 4

#: ``MeshSettings.snap`` choices.
SNAP_CHOICES: tuple[str, ...] = ("free", "supported", "none")


@dataclass(frozen=True)
class MeshSettings:
    """Element sizes and options for :func:`mesh_disc` (lengths in m).

    Parameters
    ----------
    size
        Interior element size in m, > 0.
    boundary_size
        Edge length along the circles in m (default for all edges), ``<= size``.
    inner_boundary_size, outer_boundary_size, hole_boundary_size
        Edge lengths along the inner edge, the outer edge and the hole edges in
        m; ``None`` uses ``boundary_size``.
    boundary_angle
        Largest angle in rad that one straight boundary edge may subtend at its
        circle's centre, in ``(0, pi/4]``; every circle gets at least
        ``ceil(2 pi / boundary_angle)`` edges.  It bounds the geometric error
        of small circles relative to their radius (the inscribed polygon's
        relative area error is ``phi^2 / 6``, its sagitta ``phi^2 / 8`` of the
        radius, phi the edge angle).  Default ``2 pi / 16`` (16 edges).
    snap
        Radius the vertices of each N-edged circle are placed on
        (:func:`snap_factor`): ``"free"`` (default) the area-preserving radius
        for the free circles (hole edges always, a free outer or inner
        edge), a clamped or simply supported circle inscribed;
        ``"supported"`` as ``"free"`` and the supported circle on the
        perimeter-preserving radius; ``"none"``: every circle inscribed.
        Ignored for ``order = 2`` (vertices and edge midpoints on the circle).
    grading
        Growth rate of the element size with the distance from a circle (m per
        m), > 0; ``h(d) = h_boundary + grading * d``.
    sector_symmetric
        Mesh one sector and rotate it when the holes allow (see module notes).
    axisymmetric_sectors
        Number of sectors for a disc without holes, >= 1 (1: unstructured).
        Only doublets with 2 n a multiple of the sector count can be split by
        the mesh; the default 36 keeps n <= 17 exactly degenerate.
    order
        Geometric order of the triangles: 1 (straight, ``MeshTri``) or 2
        (``MeshTri2``, boundary edge midpoints on the exact circles).
    """

    size: float = 0.02
    boundary_size: float = 0.002
    inner_boundary_size: float | None = None
    hole_boundary_size: float | None = None
    grading: float = 0.3
    sector_symmetric: bool = True
    order: int = 1
    outer_boundary_size: float | None = None
    axisymmetric_sectors: int = 36
    boundary_angle: float = 2.0 * math.pi / 16
    snap: str = "free"
    boundary_refinement: int = 0

    def __post_init__(self) -> None:
        size = check_positive("mesh.size", self.size, "m")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "boundary_size", self._check_bnd("mesh.boundary_size", self.boundary_size))
        for name in ("inner_boundary_size", "outer_boundary_size", "hole_boundary_size"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, self._check_bnd(f"mesh.{name}", v))
        object.__setattr__(self, "grading", check_positive("mesh.grading", self.grading, "m/m"))
        if not isinstance(self.sector_symmetric, (bool, np.bool_)):
            raise ParameterError("mesh.sector_symmetric", self.sector_symmetric, "", "true or false")
        object.__setattr__(self, "sector_symmetric", bool(self.sector_symmetric))
        object.__setattr__(self, "order", check_int("mesh.order", self.order, 1, 2))
        object.__setattr__(self, "axisymmetric_sectors", check_int("mesh.axisymmetric_sectors", self.axisymmetric_sectors, 1, 720))
        ang = check_positive("mesh.boundary_angle", self.boundary_angle, "rad")
        if ang > MAX_BOUNDARY_ANGLE * (1 + 1e-12):
            raise ParameterError("mesh.boundary_angle", ang, "rad", f"(0, {MAX_BOUNDARY_ANGLE:.6g}]",
                                 "at most 45 degrees per boundary edge")
        object.__setattr__(self, "boundary_angle", min(ang, MAX_BOUNDARY_ANGLE))
        object.__setattr__(self, "snap", check_choice("mesh.snap", self.snap, SNAP_CHOICES))
        object.__setattr__(self, "boundary_refinement",
                           check_int("mesh.boundary_refinement", self.boundary_refinement, -1, 4))

    def _check_bnd(self, name: str, value: Any) -> float:
        v = check_positive(name, value, "m")
        if v > self.size:
            raise ParameterError(name, v, "m", f"(0, {self.size:.6g}]", "boundary edges no longer than mesh.size")
        return v

    @property
    def inner_size(self) -> float:
        """Edge length on the inner edge in m."""
        return self.boundary_size if self.inner_boundary_size is None else self.inner_boundary_size

    @property
    def outer_size(self) -> float:
        """Edge length on the outer edge in m."""
        return self.boundary_size if self.outer_boundary_size is None else self.outer_boundary_size

    @property
    def hole_size(self) -> float:
        """Edge length on the hole edges in m."""
        return self.boundary_size if self.hole_boundary_size is None else self.hole_boundary_size

    def with_(self, **changes: object) -> MeshSettings:
        return replace(self, **changes)


def arc_segments(radius: float, span: float, edge: float, settings: MeshSettings) -> tuple[int, int]:
    r"""``(k, per)``: an arc of ``span`` rad on a circle of ``radius`` m is cut into k pieces of ``per`` equal edges.

    ``k = ceil(span / (pi/2))`` (gmsh circle arcs stay below pi) and

    .. math::

        \text{per} = 2 \left\lceil \frac{n_0}{2} \right\rceil 2^{\,r}, \qquad
        n_0 = \max\Big(\Big\lceil \frac{R\,\text{span}}{k\,\text{edge}} \Big\rceil,
                        \Big\lceil \frac{\text{span}}{k\,\phi_{max}} \Big\rceil\Big),

    with ``edge`` the boundary size of that circle, :math:`\phi_{max}` =
    ``settings.boundary_angle`` and r = ``settings.boundary_refinement``: the
    fewest edges no longer than ``edge`` and subtending at most
    :math:`\phi_{max}`, rounded up to an even count so that r = -1 halves
    every circle exactly (the mesh-error estimate's coarser level).
    """
    k = max(1, math.ceil(span / (0.5 * math.pi) - 1e-9))
    n0 = max(1, math.ceil(radius * span / (k * edge) - 1e-9), math.ceil(span / (k * settings.boundary_angle) - 1e-9))
    per = 2 * math.ceil(n0 / 2)
    r = settings.boundary_refinement
    per = per << r if r >= 0 else per >> -r
    return k, per


def snap_factor(segments: int, kind: str = "area") -> float:
    r"""Radius factor that gives a regular ``segments``-gon the area (or perimeter) of its circle.

    .. math::

        \text{area: } \frac{R_s}{R} = \sqrt{\frac{\phi}{\sin\phi}}, \qquad
        \text{perimeter: } \frac{R_s}{R} = \frac{\phi/2}{\sin(\phi/2)}, \qquad \phi = \frac{2\pi}{N},

    from :math:`\tfrac{N}{2} R_s^2 \sin\phi = \pi R^2` and
    :math:`2 N R_s \sin(\phi/2) = 2\pi R`.  To leading order
    :math:`R_s/R = 1 + \phi^2/12` (area; the perimeter is then
    :math:`2\pi R(1 + \phi^2/24)`) and :math:`1 + \phi^2/24` (perimeter; the
    area is then :math:`\pi R^2 (1 - \phi^2/12)`).
    """
    n = check_int("segments", segments, 3)
    check_choice("kind", kind, ("area", "perimeter"))
    phi = 2.0 * math.pi / n
    if kind == "area":
        return math.sqrt(phi / math.sin(phi))
    return 0.5 * phi / math.sin(0.5 * phi)


@dataclass(frozen=True)
class DiscMesh:
    """A scikit-fem triangle mesh of a disc geometry, with named boundaries.

    Parameters
    ----------
    mesh
        ``skfem.MeshTri`` (or ``MeshTri2`` for ``settings.order == 2``),
        coordinates in m, centred at the origin, triangles sorted.  Boundaries
        ``"inner"``, ``"outer"``, ``"holes"`` (all hole edges, possibly empty)
        and ``"hole_<i>"`` for hole ``i`` of ``geometry.all_holes()``.
    geometry
        The :class:`~discsqueal.meshes.geometry.DiscGeometry` meshed.
    settings
        The :class:`MeshSettings` used (``None`` for a mesh read from a file).
    sectors
        Exact rotational symmetry built into the mesh: N for a sector-symmetric
        mesh, 1 for an unstructured one.
    boundary_radii
        Radius in m of the circle each boundary's vertices lie on (``"inner"``,
        ``"outer"``, ``"hole_<i>"``): the geometry's radius, or times
        :func:`snap_factor` for a snapped circle.  Empty for a mesh read from
        a file.
    """

    mesh: skfem.MeshTri
    geometry: DiscGeometry
    settings: MeshSettings | None
    sectors: int = 1
    boundary_radii: dict = field(default_factory=dict)

    def boundary_segments(self, name: str) -> int:
        """Number of straight edges of boundary ``name``."""
        return int(self.mesh.boundaries[name].size)

    @property
    def n_nodes(self) -> int:
        """Number of mesh vertices (triangle corners)."""
        return int(self.mesh.nvertices)

    @property
    def n_elements(self) -> int:
        """Number of triangles."""
        return int(self.mesh.t.shape[1])

    @property
    def boundary_names(self) -> tuple[str, ...]:
        """Names of the boundaries of :attr:`mesh`."""
        return tuple(self.mesh.boundaries or {})

    def boundary_edge_lengths(self, name: str) -> np.ndarray:
        """Lengths in m of the straight edges of boundary ``name``."""
        f = self.mesh.facets[:, self.mesh.boundaries[name]]
        p = self.mesh.p
        return np.hypot(*(p[:, f[1]] - p[:, f[0]]))

    @property
    def area(self) -> float:
        """Area of the (straight-edged) triangles in m^2."""
        p, t = self.mesh.p, self.mesh.t
        d1 = p[:, t[1]] - p[:, t[0]]
        d2 = p[:, t[2]] - p[:, t[0]]
        return float(0.5 * np.abs(d1[0] * d2[1] - d1[1] * d2[0]).sum())


# ---------------------------------------------------------------------- gmsh
def _import_gmsh() -> Any:
    try:
        import gmsh
    except ImportError:  # pragma: no cover - gmsh is a declared dependency
        raise OptionalDependencyError("gmsh", "Meshing a disc") from None
    return gmsh


class _Session:
    """Initialise gmsh quietly and deterministically; finalise only if we initialised."""

    def __enter__(self) -> Any:
        gmsh = _import_gmsh()
        self.gmsh = gmsh
        self.owner = not gmsh.isInitialized()
        if self.owner:
            gmsh.initialize(readConfigFiles=False, interruptible=False)
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.Verbosity", 0)
        if self.owner:
            gmsh.clear()
        self.model = f"discsqueal-{id(self)}"
        gmsh.model.add(self.model)
        for key, val in (
            ("General.NumThreads", 1),
            ("Mesh.MaxNumThreads1D", 1),
            ("Mesh.MaxNumThreads2D", 1),
            ("Mesh.RandomSeed", 1),
            ("Mesh.RandomFactor", 1e-9),
            ("Mesh.Algorithm", 6),
            ("Mesh.MeshSizeExtendFromBoundary", 0),
            ("Mesh.MeshSizeFromPoints", 0),
            ("Mesh.MeshSizeFromCurvature", 0),
            ("Mesh.ElementOrder", 1),
        ):
            gmsh.option.setNumber(key, val)
        return gmsh

    def __exit__(self, *exc: object) -> None:
        gmsh = self.gmsh
        try:
            gmsh.model.setCurrent(self.model)
            gmsh.model.remove()
        finally:
            if self.owner:
                gmsh.finalize()


def _fmt(x: float) -> str:
    return f"{x:.17g}"


class _Builder:
    """Built-in (geo) kernel construction of circles, arcs, loops and the size field."""

    def __init__(self, gmsh: Any, geometry: DiscGeometry, settings: MeshSettings) -> None:
        self.gmsh = gmsh
        self.geo = gmsh.model.geo
        self.g = geometry
        self.s = settings
        self.origin = self.geo.addPoint(0.0, 0.0, 0.0)
        self.radii: dict[str, float] = {}
        self.chords: dict[str, float] = {}

    def snap_kind(self, name: str) -> str | None:
        """How the vertices of circle ``name`` ("inner", "outer", "hole_<i>") are snapped (None: not)."""
        s = self.s
        if s.order != 1 or s.snap == "none":
            return None
        if name.startswith("hole_"):
            return "area"
        edge = self.g.disc.inner_edge if name == "inner" else self.g.disc.outer_edge
        if edge == "free":
            return "area"
        return "perimeter" if s.snap == "supported" else None

    def arc_chain(self, name: str, xc: float, yc: float, radius: float, t0: float, t1: float, edge: float,
                  start: int | None = None, end: int | None = None) -> list[int]:
        """Transfinite arcs from angle t0 to t1 (ccw) split into pieces <= pi/2.

        For a closed circle pass ``t1 = t0 + 2 pi``; the end point is the start point.
        Each piece gets ``per`` equal edges, no longer than ``edge`` and
        subtending at most ``settings.boundary_angle``; the vertices lie on
        ``radius * snap_factor`` if circle ``name`` is snapped (recorded in
        :attr:`radii`).
        """
        span = t1 - t0
        closed = abs(span - 2 * math.pi) < 1e-14
        k, per = arc_segments(radius, span, edge, self.s)
        phi = span / (k * per)
        kind = self.snap_kind(name)
        if kind is not None:
            radius = radius * snap_factor(round(2 * math.pi / phi), kind)
        self.radii[name] = radius
        self.chords[name] = 2.0 * radius * math.sin(0.5 * phi)
        centre = self.origin if xc == 0.0 and yc == 0.0 else self.geo.addPoint(xc, yc, 0.0)
        pts = []
        for i in range(k + 1):
            if i == 0 and start is not None:
                pts.append(start)
            elif i == k and closed:
                pts.append(pts[0])
            elif i == k and end is not None:
                pts.append(end)
            else:
                t = t0 + span * i / k
                pts.append(self.geo.addPoint(xc + radius * math.cos(t), yc + radius * math.sin(t), 0.0))
        arcs = []
        for i in range(k):
            c = self.geo.addCircleArc(pts[i], centre, pts[i + 1])
            arcs.append(c)
        for c in arcs:
            self.geo.mesh.setTransfiniteCurve(c, per + 1)
        self.pts = pts
        return arcs

    def size_field(self, holes: tuple[Hole, ...]) -> None:
        """Background size min_i(h_i + grading * d_i), capped at ``size``; h_i the chord length on circle i."""
        a, b = self.g.disc.inner_radius, self.g.disc.outer_radius
        s, gr = self.s, _fmt(self.s.grading)
        fld = self.gmsh.model.mesh.field
        exprs = [
            f"{_fmt(self.chords['inner'])} + {gr}*Fabs(Sqrt(x*x+y*y) - {_fmt(a)})",
            f"{_fmt(self.chords['outer'])} + {gr}*Fabs({_fmt(b)} - Sqrt(x*x+y*y))",
        ]
        for h in holes:
            k, per = arc_segments(h.radius, 2 * math.pi, s.hole_size, s)
            chord = 2.0 * h.radius * math.sin(math.pi / (k * per))
            dx, dy = f"(x{-h.x:+.17g})", f"(y{-h.y:+.17g})"
            exprs.append(f"{_fmt(chord)} + {gr}*Fabs(Sqrt({dx}*{dx}+{dy}*{dy}) - {_fmt(h.radius)})")
        tags = []
        for e in exprs:
            f = fld.add("MathEval")
            fld.setString(f, "F", e)
            tags.append(f)
        fmin = fld.add("Min")
        fld.setNumbers(fmin, "FieldsList", tags)
        fld.setAsBackgroundMesh(fmin)
        self.gmsh.option.setNumber("Mesh.MeshSizeMax", s.size)
        self.gmsh.option.setNumber("Mesh.MeshSizeMin", 0.0)

    def hole_loop(self, i: int, h: Hole) -> int:
        arcs = self.arc_chain(f"hole_{i}", h.x, h.y, h.radius, 0.0, 2 * math.pi, self.s.hole_size)
        return self.geo.addCurveLoop(arcs)


def _triangles(gmsh: Any) -> tuple[np.ndarray, np.ndarray, dict[int, int]]:
    """Nodes used by the triangles (2, n) and triangles (3, m); node tag -> index."""
    _, tri_nodes = gmsh.model.mesh.getElementsByType(2)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    coords = np.asarray(coords).reshape(-1, 3)
    tri_nodes = np.asarray(tri_nodes, dtype=np.int64).reshape(-1, 3)
    used = np.unique(tri_nodes)
    order = np.argsort(tags)
    pos = order[np.searchsorted(tags[order], used)]
    p = np.ascontiguousarray(coords[pos, :2].T)
    index = {int(t): i for i, t in enumerate(used)}
    t = np.searchsorted(used, tri_nodes).T
    return p, np.ascontiguousarray(t), index


def _mesh_full(geometry: DiscGeometry, settings: MeshSettings) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
    a, b = geometry.disc.inner_radius, geometry.disc.outer_radius
    holes = geometry.all_holes()
    with _Session() as gmsh:
        bld = _Builder(gmsh, geometry, settings)
        outer = bld.geo.addCurveLoop(bld.arc_chain("outer", 0.0, 0.0, b, 0.0, 2 * math.pi, settings.outer_size))
        inner = bld.geo.addCurveLoop(bld.arc_chain("inner", 0.0, 0.0, a, 0.0, 2 * math.pi, settings.inner_size))
        loops = [outer, inner] + [bld.hole_loop(i, h) for i, h in enumerate(holes)]
        bld.geo.addPlaneSurface(loops)
        bld.geo.synchronize()
        bld.size_field(holes)
        gmsh.model.mesh.generate(2)
        p, t, _ = _triangles(gmsh)
    return p, t, bld.radii


def _sector_start(geometry: DiscGeometry, n: int, clearance: float) -> float | None:
    """Start angle of a sector whose radial cuts keep ``clearance`` from every hole, or None."""
    holes = geometry.all_holes()
    if not holes:
        return 0.0
    alpha = 2 * math.pi / n
    intervals = []
    for h in holes:
        w = math.asin(min(1.0, (h.radius + clearance) / h.r))
        lo = (h.theta - w) % alpha
        intervals.append((lo, lo + 2 * w))
        if 2 * w >= alpha:
            return None
    # free gaps on the circle of length alpha: unroll the intervals
    ivs = sorted(intervals + [(lo + alpha, hi + alpha) for lo, hi in intervals])
    best, best_at = 0.0, None
    reach = ivs[0][1]
    for lo, hi in ivs[1:]:
        if lo > reach and lo - reach > best:
            best, best_at = lo - reach, 0.5 * (lo + reach)
        reach = max(reach, hi)
    if best_at is None:
        return None
    return best_at % alpha


def _rot(p: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def _mesh_sector(geometry: DiscGeometry, settings: MeshSettings, n: int,
                 t0: float) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
    a, b = geometry.disc.inner_radius, geometry.disc.outer_radius
    alpha = 2 * math.pi / n
    t1 = t0 + alpha
    holes = geometry.all_holes()
    mine = tuple((i, h) for i, h in enumerate(holes) if 0.0 < (h.theta - t0) % (2 * math.pi) < alpha)
    with _Session() as gmsh:
        bld = _Builder(gmsh, geometry, settings)
        geo = bld.geo
        inner_arcs = bld.arc_chain("inner", 0.0, 0.0, a, t0, t1, settings.inner_size)
        pi0, pi1 = bld.pts[0], bld.pts[-1]
        outer_arcs = bld.arc_chain("outer", 0.0, 0.0, b, t0, t1, settings.outer_size)
        po0, po1 = bld.pts[0], bld.pts[-1]
        cut0 = geo.addLine(pi0, po0)
        cut1 = geo.addLine(pi1, po1)
        loop = geo.addCurveLoop([cut0] + outer_arcs + [-cut1] + [-c for c in reversed(inner_arcs)])
        loops = [loop] + [bld.hole_loop(i, h) for i, h in mine]
        geo.addPlaneSurface(loops)
        geo.synchronize()
        c, s = math.cos(alpha), math.sin(alpha)
        gmsh.model.mesh.setPeriodic(1, [cut1], [cut0], [c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])
        bld.size_field(holes)
        gmsh.model.mesh.generate(2)
        p, t, index = _triangles(gmsh)
        m_tags, _, _ = gmsh.model.mesh.getNodes(1, cut0, includeBoundary=True)
        s_tags, _, _ = gmsh.model.mesh.getNodes(1, cut1, includeBoundary=True)
    master = np.array([index[int(x)] for x in m_tags])
    slave = np.array([index[int(x)] for x in s_tags])
    # pair each slave-cut node with the master-cut node it is the rotation of
    back = _rot(p[:, slave], -alpha)
    d = np.hypot(back[0][:, None] - p[0, master][None, :], back[1][:, None] - p[1, master][None, :])
    j = np.argmin(d, axis=1)
    if master.size != slave.size or np.max(d[np.arange(slave.size), j]) > ON_CIRCLE_TOLERANCE * b:
        raise DiscsquealError("gmsh did not mesh the periodic sector cuts identically")  # pragma: no cover
    partner = master[j]
    n_sec = p.shape[1]
    is_slave = np.zeros(n_sec, dtype=bool)
    is_slave[slave] = True
    keep = np.nonzero(~is_slave)[0]
    local = np.full(n_sec, -1, dtype=np.int64)
    local[keep] = np.arange(keep.size)
    nk = keep.size
    pts, tris = [], []
    for k in range(n):
        glob = k * nk + local
        glob[slave] = ((k + 1) % n) * nk + local[partner]
        pts.append(_rot(p[:, keep], k * alpha))
        tris.append(glob[t])
    # every hole is a rotated copy of one in the sector (same edge count, same snapped radius)
    radii = dict(bld.radii)
    for i, h in enumerate(holes):
        if f"hole_{i}" not in radii:
            j = next(j for j, _ in mine if abs(holes[j].radius - h.radius) <= 1e-12 * h.radius)
            radii[f"hole_{i}"] = radii[f"hole_{j}"] * h.radius / holes[j].radius
    return np.hstack(pts), np.hstack(tris), radii


def _circles(geometry: DiscGeometry) -> list[tuple[str, float, float, float]]:
    out = [("inner", 0.0, 0.0, geometry.disc.inner_radius), ("outer", 0.0, 0.0, geometry.disc.outer_radius)]
    out += [(f"hole_{i}", h.x, h.y, h.radius) for i, h in enumerate(geometry.all_holes())]
    return out


def classify_boundaries(mesh: skfem.Mesh, geometry: DiscGeometry, tol: float | None = None,
                        radii: dict[str, float] | None = None) -> dict[str, np.ndarray]:
    """Name the boundary facets of ``mesh`` by the circle of ``geometry`` their vertices lie on.

    Parameters
    ----------
    mesh
        A scikit-fem triangle mesh of the disc (m).
    geometry
        The disc geometry.
    tol
        Distance in m from a circle within which a vertex counts as on it;
        default ``ON_CIRCLE_TOLERANCE * b``.
    radii
        Radius in m the vertices of each circle (``"inner"``, ``"outer"``,
        ``"hole_<i>"``) lie on, as :attr:`DiscMesh.boundary_radii` records
        for snapped circles; a missing name uses the geometry's radius.  With
        ``radii=None`` (a mesh from a file) a facet belongs to the circle of
        radius R whose centre is at a distance in ``[R - tol, R snap_factor(8) + tol]``
        from both its vertices (inscribed or snapped polygons with at least 8
        edges), the nearest such radius if several circles qualify.

    Returns
    -------
    dict
        ``"inner"``, ``"outer"``, ``"holes"`` and ``"hole_<i>"``: sorted facet
        indices.

    Raises
    ------
    DiscsquealError
        If a boundary facet lies on none of the circles.
    """
    b = geometry.disc.outer_radius
    tol = ON_CIRCLE_TOLERANCE * b if tol is None else tol
    bf = mesh.boundary_facets()
    ends = mesh.facets[:, bf]
    p = mesh.p
    circles = _circles(geometry)
    # deviation of each facet from each circle (inf: not on it)
    dev = np.full((len(circles), bf.size), np.inf)
    widest = math.sqrt(MAX_BOUNDARY_ANGLE / math.sin(MAX_BOUNDARY_ANGLE))
    for c, (name, xc, yc, r) in enumerate(circles):
        d = np.hypot(p[0, ends] - xc, p[1, ends] - yc)  # (2, n_facets)
        if radii is not None:
            rc = r if radii is None else radii.get(name, r)
            on = np.all(np.abs(d - rc) <= tol, axis=0)
        else:
            on = np.all((d >= r - tol) & (d <= r * widest + tol), axis=0) & (np.abs(d[0] - d[1]) <= tol)
        dev[c, on] = np.abs(d.mean(axis=0)[on] - r)
    best = np.argmin(dev, axis=0)
    found = np.isfinite(dev[best, np.arange(bf.size)])
    out: dict[str, np.ndarray] = {}
    holes = []
    for c, (name, _, _, _) in enumerate(circles):
        out[name] = np.sort(bf[found & (best == c)]).astype(np.int64)
        if name.startswith("hole_"):
            holes.append(out[name])
    out["holes"] = np.sort(np.concatenate(holes)).astype(np.int64) if holes else np.zeros(0, dtype=np.int64)
    if not found.all():
        i = int(np.nonzero(~found)[0][0])
        x = p[:, ends[:, i]].mean(axis=1)
        raise DiscsquealError(
            f"mesh boundary edge at ({x[0]:.6g}, {x[1]:.6g}) m lies on none of the geometry's circles "
            f"(inner, outer or hole edges, tolerance {tol:.3g} m): the mesh does not match the geometry"
        )
    # fixed name order: inner, outer, holes, hole_0, hole_1, ...
    order = ["inner", "outer", "holes"] + [k for k in out if k.startswith("hole_")]
    return {k: out[k] for k in order}


def _order2(mesh: skfem.MeshTri, geometry: DiscGeometry) -> skfem.MeshTri2:
    from skfem import MeshTri2

    m2 = MeshTri2.from_mesh(mesh)
    doflocs = m2.doflocs.copy()
    doflocs[:, : mesh.nvertices] = mesh.p  # exact vertices (from_mesh re-maps them with round-off)
    for name, xc, yc, r in _circles(geometry):
        facets = mesh.boundaries[name]
        if facets.size == 0:
            continue
        dofs = m2.dofs.get_facet_dofs(facets).flatten()
        v = doflocs[:, dofs] - np.array([[xc], [yc]])
        doflocs[:, dofs] = np.array([[xc], [yc]]) + r * v / np.linalg.norm(v, axis=0)
    return replace(m2, doflocs=doflocs, _boundaries=dict(mesh.boundaries))


def mesh_symmetry(geometry: DiscGeometry, settings: MeshSettings = MeshSettings()) -> tuple[int, float]:
    """Sector count and start angle (rad) :func:`mesh_disc` would use.

    Returns ``(1, 0.0)`` for an unstructured full mesh.
    """
    if not settings.sector_symmetric:
        return 1, 0.0
    n = geometry.hole_symmetry_order()
    if n == 0:
        n = settings.axisymmetric_sectors
    if n <= 1:
        return 1, 0.0
    start = _sector_start(geometry, n, settings.hole_size)
    if start is None:
        warnings.warn(
            f"no radial cut line clears the holes of the {n}-fold pattern; meshing the whole disc unstructured",
            stacklevel=3,
        )
        return 1, 0.0
    return n, start


def mesh_disc(geometry: DiscGeometry, settings: MeshSettings = MeshSettings()) -> DiscMesh:
    """Mesh a disc geometry with straight-edged (or quadratic) triangles.

    Parameters
    ----------
    geometry
        :class:`~discsqueal.meshes.geometry.DiscGeometry` (m).
    settings
        :class:`MeshSettings`.

    Returns
    -------
    DiscMesh
        Mesh in m centred at the origin, boundaries ``"inner"``, ``"outer"``,
        ``"holes"``, ``"hole_<i>"``; sector-symmetric when the holes allow.

    Raises
    ------
    OptionalDependencyError
        If gmsh is not installed.
    """
    from skfem import MeshTri

    if not isinstance(geometry, DiscGeometry):
        raise ParameterError("geometry", geometry, "", "a DiscGeometry instance")
    if not isinstance(settings, MeshSettings):
        raise ParameterError("settings", settings, "", "a MeshSettings instance")
    n, start = mesh_symmetry(geometry, settings)
    if n > 1:
        p, t, radii = _mesh_sector(geometry, settings, n, start)
    else:
        p, t, radii = _mesh_full(geometry, settings)
    mesh = MeshTri(np.ascontiguousarray(p, dtype=np.float64), np.ascontiguousarray(t, dtype=np.int64))
    mesh = mesh.with_boundaries(classify_boundaries(mesh, geometry, radii=radii))
    if settings.order == 2:
        mesh = _order2(mesh, geometry)
    return DiscMesh(mesh=mesh, geometry=geometry, settings=settings, sectors=n, boundary_radii=radii)
