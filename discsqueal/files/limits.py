"""Resource guards: what a run would cost, estimated from its inputs before any work, against limits of this machine.

A typo (an element size of ``1e-5`` mm, a band up to ``1e7`` Hz, a sweep of
``1e9`` values) must not fill the memory or run for hours before saying a word.
Every command estimates what it is about to do and refuses, in one line with
the estimate, an input beyond these limits (:class:`~discsqueal.errors.ResourceError`);
``--allow-large`` lifts them (:func:`allowing_large`).

======================  =====================================================================
quantity                limit
======================  =====================================================================
FE memory               :data:`MEMORY_FRACTION` of this machine's RAM (all workers together)
FE DOFs                 what fits in that memory (:data:`BYTES_PER_DOF`, :data:`BASE_BYTES`)
FE modes solved         :data:`MAX_MODES` (Weyl's law of a Kirchhoff plate, below the solve top)
holes                   :data:`MAX_HOLES` (bolt holes and single holes together)
sweep values            :data:`MAX_SWEEP_COUNT` per ``[[sweep]]``
grid points, samples    :data:`MAX_GRID_POINTS`, :data:`MAX_SAMPLES` per study
map grid points         :data:`MAX_MAP_POINTS` (Floquet analyses of a stability map)
analytic ``--n-max``    :data:`MAX_N` nodal diameters, ``--m-max`` :data:`MAX_M` nodal circles
workers                 the number of cores (:func:`os.cpu_count`)
======================  =====================================================================

The FE estimate (:func:`estimate_fe`): the mesh generator grades the element
size from the boundary size ``b`` at each circle to the interior size ``h``
at a rate ``g``, so a circle of length ``L`` carries about
``L (1/b - 1/h) / g`` element areas of its graded band and the interior
``A / h^2``; triangles = 1.25 x (4 / sqrt 3) x their sum (1.25 measured on the
example discs: 1.19-1.27), DOFs = 4.9 per triangle for Argyris (measured:
35820 DOFs on 7344 triangles), 2.1 for Morley, memory = 150 MB + 16 kB per
DOF (measured peak: 596 MB at 35820 DOFs, 663 MB at 41004 DOFs, with the
default band).
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import os
from dataclasses import dataclass
from typing import Any, Iterator

from ..errors import ResourceError

__all__ = ["FEEstimate", "MAX_GRID_POINTS", "MAX_HOLES", "MAX_M", "MAX_MAP_POINTS", "MAX_MODES", "MAX_N", "MAX_SAMPLES",
           "MAX_SWEEP_COUNT", "allowing_large", "check_count", "check_fe", "check_workers", "estimate_fe",
           "large_allowed", "machine_memory", "memory_limit"]

#: Fraction of this machine's RAM that a run may plan to use.
MEMORY_FRACTION = 0.5
#: Measured memory per FE DOF (stiffness, mass, factorisation, eigenvectors), bytes; and the interpreter's base.
BYTES_PER_DOF = 16_000
BASE_BYTES = 150_000_000
#: FE DOFs per triangle of the plate elements.
DOFS_PER_TRIANGLE = {"argyris": 4.9, "morley": 2.1}
#: Most FE modes one solve may have to find.
MAX_MODES = 500
MAX_HOLES = 200
MAX_SWEEP_COUNT = 1_000
MAX_GRID_POINTS = 2_000
MAX_SAMPLES = 10_000
MAX_MAP_POINTS = 20_000
MAX_N = 60
MAX_M = 20

_ALLOW = contextvars.ContextVar("discsqueal_allow_large", default=False)


@contextlib.contextmanager
def allowing_large(allow: bool = True) -> Iterator[None]:
    """Within this block the limits are lifted (the CLI's ``--allow-large``)."""
    token = _ALLOW.set(bool(allow))
    try:
        yield
    finally:
        _ALLOW.reset(token)


def large_allowed() -> bool:
    return _ALLOW.get()


def machine_memory() -> int:
    """Physical memory of this machine in bytes (8 GB if it cannot be read)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        return 8 * 2**30


def memory_limit() -> int:
    return int(MEMORY_FRACTION * machine_memory())


def _gb(x: float) -> str:
    return f"{x / 1e9:.3g} GB"


def _refuse(what: str, hint: str) -> None:
    if not large_allowed():
        raise ResourceError(f"{what}; {hint} (or pass --allow-large)")


def check_count(name: str, value: int, limit: int, what: str = "") -> int:
    """Refuse ``value > limit`` (``name`` as the user wrote it)."""
    if value > limit:
        _refuse(f"{name + ' = ' if name else ''}{value} {what}exceeds the limit of {limit}", "reduce it")
    return value


@dataclass(frozen=True)
class FEEstimate:
    """What one FE solve would cost (see the module notes)."""

    triangles: float
    dofs: float
    modes: float
    memory_bytes: float
    top_hz: float

    def describe(self) -> str:
        return (f"about {self.triangles:.3g} triangles, {self.dofs:.3g} DOFs, {self.modes:.3g} modes below "
                f"{self.top_hz:.6g} Hz, {_gb(self.memory_bytes)} of memory")


def estimate_fe(geometry: Any, mesh: Any, top_hz: float, element: str = "argyris") -> FEEstimate:
    """Triangles, DOFs, modes below ``top_hz`` and memory of the FE solve of ``geometry`` (no meshing)."""
    from ..meshes.gmsh_mesh import MeshSettings

    ms = mesh if mesh is not None else MeshSettings()
    d = geometry.disc
    h, g = ms.size, ms.grading
    refine = 2.0 ** ms.boundary_refinement  # edge counts doubled per level
    a, b = d.inner_radius, d.outer_radius
    holes = list(geometry.all_holes()) if hasattr(geometry, "all_holes") else []
    area = math.pi * (b * b - a * a) - sum(math.pi * ho.radius ** 2 for ho in holes)
    circles = [(2 * math.pi * a, ms.inner_boundary_size or ms.boundary_size),
               (2 * math.pi * b, ms.outer_boundary_size or ms.boundary_size)]
    circles += [(2 * math.pi * ho.radius, ms.hole_boundary_size or ms.boundary_size) for ho in holes]
    band = sum(L * max(0.0, refine / min(s, h) - 1.0 / h) / g for L, s in circles)
    triangles = 1.25 * (4.0 / math.sqrt(3.0)) * (max(area, 0.0) / (h * h) + band)
    dofs = DOFS_PER_TRIANGLE.get(element, 4.9) * triangles
    # Weyl's law of a Kirchhoff plate: N(omega) = A omega / (4 pi) sqrt(rho h / D)
    m = d.material
    D = m.youngs_modulus * d.thickness ** 3 / (12.0 * (1.0 - m.poisson_ratio ** 2))
    modes = max(area, 0.0) * 2.0 * math.pi * top_hz / (4.0 * math.pi) * math.sqrt(m.density * d.thickness / D)
    memory = BASE_BYTES + BYTES_PER_DOF * dofs + 8.0 * 3.0 * dofs * modes
    return FEEstimate(triangles=triangles, dofs=dofs, modes=modes, memory_bytes=memory, top_hz=top_hz)


def check_fe(geometry: Any, mesh: Any, top_hz: float, element: str = "argyris", *, copies: int = 1,
             source: str = "") -> FEEstimate:
    """:func:`estimate_fe`, refused beyond :data:`MAX_MODES` or the memory limit (``copies`` solves at once)."""
    est = estimate_fe(geometry, mesh, top_hz, element)
    where = f"{source}: " if source else ""
    lim = memory_limit()
    many = f" x {copies} workers" if copies > 1 else ""
    if est.modes > MAX_MODES:
        _refuse(f"{where}the FE solve would need {est.describe()}, more than the limit of {MAX_MODES} modes",
                "lower the top of the band (band_hz, or the N-mode ladder)")
    if not math.isfinite(est.memory_bytes) or est.memory_bytes * copies > lim:
        _refuse(f"{where}the FE solve would need {est.describe()}{many}, more than the limit of {_gb(lim)} "
                f"({MEMORY_FRACTION:g} of this machine's {_gb(machine_memory())})",
                "use a larger [mesh] size_mm / boundary_size_mm" + (" or fewer workers" if copies > 1 else ""))
    return est


def check_workers(workers: int | None, per_worker_bytes: float = BASE_BYTES) -> int:
    """Local worker processes: at most the number of cores, and their memory within the limit."""
    cores = os.cpu_count() or 1
    n = cores if workers is None else workers
    if n > cores:
        _refuse(f"--workers = {n} exceeds the {cores} cores of this machine", "use at most one worker per core")
    if n > 1 and n * per_worker_bytes > memory_limit():
        _refuse(f"--workers = {n} x {_gb(per_worker_bytes)} per worker exceeds the memory limit of {_gb(memory_limit())}",
                "use fewer workers")
    return n
