"""TOML disc files: read into :class:`~discsqueal.meshes.geometry.DiscGeometry`, write back.

(The one reader of disc files; :mod:`discsqueal.files.toml` checks every value.)

Units in the file are in the key names, so no one confuses them: lengths in
mm (``*_mm``), angles in degrees (``*_deg``), point masses in grams
(``mass_g``), material constants in SI (``youngs_modulus_Pa``,
``density_kg_per_m3``).  Internally everything is SI (m, rad, kg).

Sections::

    [disc]                      inner_radius_mm, outer_radius_mm, thickness_mm,
                                inner_edge, outer_edge ("clamped", "simply_supported", "free"), name,
                                plate_theory ("kirchhoff" or "mindlin"; optional: absent, each
                                command's default applies)
    [material]                  youngs_modulus_Pa, density_kg_per_m3, poisson_ratio, name
    [[bolt_pattern]]            count, hole_radius_mm, pitch_radius_mm, offset_deg,
                                position_deviations_mm_deg = [[dr_mm, dtheta_deg], ...],
                                radius_deviations_mm = [dR_mm, ...]
    [[hole]]                    radius_mm and either x_mm, y_mm or r_mm, theta_deg
    [[point_mass]]              mass_g and either x_mm, y_mm or r_mm, theta_deg
    [[thickness_harmonic]]      order, relative_amplitude, phase_deg
    [mesh]                      size_mm, boundary_size_mm, inner_boundary_size_mm,
                                outer_boundary_size_mm, hole_boundary_size_mm, grading,
                                sector_symmetric, axisymmetric_sectors, order   (all optional)

``[contact]``, ``[operation]``, ``[damping]`` and ``[analysis]`` belong to the analysis; this module keeps
them as raw tables (:attr:`DiscFile.extra`), after checking every key and value in them
(:func:`~discsqueal.files.conditions.check_condition_sections`), so that a command that does not
use them (``modes``) still refuses a misspelt or invalid one.  Any other
section or key, a missing key, a wrong type or malformed TOML raises
:class:`~discsqueal.errors.FileFormatError` naming the file and the key.

:func:`dumps_disc` writes SI values back in file units chosen so that
``loads_disc(dumps_disc(g)) == g`` exactly: numbers are read as decimals,
mm -> m and g -> kg are exact decimal shifts rounded once (``30`` mm gives
exactly ``0.03``), and degrees -> rad uses a 50-digit pi, rounded once.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from decimal import Context, Decimal
from os import PathLike
from pathlib import Path
from typing import Any

from ..errors import DiscsquealError, FileFormatError, check_choice
from ..meshes.geometry import MAX_BOLT_COUNT, BoltHolePattern, DiscGeometry, Hole, PointMass, ThicknessHarmonic
from ..meshes.gmsh_mesh import MeshSettings
from ..parameters import EDGE_CONDITIONS, PLATE_THEORIES, AnnularDisc, Material
from ..quantities import UNITS
from .toml import TomlReader, decode, read_text

#: Sections owned by the analysis layer: accepted and passed through unchecked.
PASSTHROUGH_SECTIONS = ("contact", "operation", "analysis", "damping", "pad")

_SECTIONS = ("disc", "material", "bolt_pattern", "hole", "point_mass", "thickness_harmonic", "mesh")
_ARRAY_SECTIONS = ("bolt_pattern", "hole", "point_mass", "thickness_harmonic")


_mm = UNITS["mm"].to_si  # exact decimal shift: "30" mm -> exactly 0.03 m
_g = UNITS["g"].to_si
_rad = UNITS["deg"].to_si  # correctly rounded (50-digit pi): dumps can always find an exact round trip
_PI = Decimal("3.14159265358979323846264338327950288419716939937510")
_CTX = Context(prec=50)


@dataclass(frozen=True)
class DiscFile:
    """Content of a disc file.

    Parameters
    ----------
    geometry
        The :class:`~discsqueal.meshes.geometry.DiscGeometry`.
    mesh
        :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings` from ``[mesh]``, or
        ``None`` if the file has no ``[mesh]`` section.
    extra
        Raw ``[contact]`` / ``[operation]`` / ``[damping]`` / ``[analysis]`` tables (checked key by key), by section name.
    source
        File name (or ``"<string>"``) for messages.
    plate_theory
        ``[disc] plate_theory``: ``"kirchhoff"``, ``"mindlin"`` or ``None`` (not in the file).
    """

    geometry: DiscGeometry
    mesh: MeshSettings | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    source: str = "<string>"
    plate_theory: str | None = None

    def __post_init__(self) -> None:
        if self.plate_theory is not None:
            check_choice("disc.plate_theory", self.plate_theory, PLATE_THEORIES)


def parse_disc(doc: dict[str, Any], source: str = "<string>") -> DiscFile:
    """A decoded disc-file document -> :class:`DiscFile` (the analysis sections are kept raw)."""
    rd = TomlReader(source)
    rd.sections(doc, _SECTIONS + PASSTHROUGH_SECTIONS, "disc file")
    try:
        d = rd.table(doc, "disc", True)
        rd.keys(d, "[disc]", ("name", "inner_radius_mm", "outer_radius_mm", "thickness_mm", "inner_edge", "outer_edge",
                              "plate_theory"))
        theory = rd.str(d, "[disc]", "plate_theory", None)
        if theory is not None and theory not in PLATE_THEORIES:
            raise rd.fail("[disc].plate_theory", f"{theory!r} is not one of " + ", ".join(repr(t) for t in PLATE_THEORIES))
        m = rd.table(doc, "material", True)
        rd.keys(m, "[material]", ("name", "youngs_modulus_Pa", "density_kg_per_m3", "poisson_ratio"))
        material = Material(
            youngs_modulus=rd.num(m, "[material]", "youngs_modulus_Pa"),
            density=rd.num(m, "[material]", "density_kg_per_m3"),
            poisson_ratio=rd.num(m, "[material]", "poisson_ratio"),
            name=rd.str(m, "[material]", "name", ""),
        )
        for edge in ("inner_edge", "outer_edge"):
            val = rd.str(d, "[disc]", edge, None)
            if val is not None and val not in EDGE_CONDITIONS:
                raise rd.fail(f"[disc].{edge}", f"{val!r} is not one of " + ", ".join(repr(c) for c in EDGE_CONDITIONS))
        disc = AnnularDisc(
            inner_radius=rd.num(d, "[disc]", "inner_radius_mm", _mm),
            outer_radius=rd.num(d, "[disc]", "outer_radius_mm", _mm),
            thickness=rd.num(d, "[disc]", "thickness_mm", _mm),
            material=material,
            inner_edge=rd.str(d, "[disc]", "inner_edge", "clamped"),
            outer_edge=rd.str(d, "[disc]", "outer_edge", "free"),
        )
        _check_hole_count(rd, doc)
        patterns = []
        for i, t in enumerate(rd.array(doc, "bolt_pattern")):
            w = f"[[bolt_pattern]][{i}]"
            rd.keys(t, w, ("count", "hole_radius_mm", "pitch_radius_mm", "offset_deg", "position_deviations_mm_deg",
                           "radius_deviations_mm"))
            patterns.append(BoltHolePattern(
                count=rd.int(t, w, "count"),
                hole_radius=rd.num(t, w, "hole_radius_mm", _mm),
                pitch_radius=rd.num(t, w, "pitch_radius_mm", _mm),
                offset=rd.num(t, w, "offset_deg", _rad, 0.0),
                position_deviations=rd.pairs(t, w, "position_deviations_mm_deg", (_mm, _rad)),
                radius_deviations=rd.nums(t, w, "radius_deviations_mm", _mm),
            ))
        holes = []
        for i, t in enumerate(rd.array(doc, "hole")):
            w = f"[[hole]][{i}]"
            rd.keys(t, w, ("x_mm", "y_mm", "r_mm", "theta_deg", "radius_mm"))
            x, y = rd.position(t, w, _mm, _rad)
            holes.append(Hole(x=x, y=y, radius=rd.num(t, w, "radius_mm", _mm)))
        masses = []
        for i, t in enumerate(rd.array(doc, "point_mass")):
            w = f"[[point_mass]][{i}]"
            rd.keys(t, w, ("x_mm", "y_mm", "r_mm", "theta_deg", "mass_g"))
            x, y = rd.position(t, w, _mm, _rad)
            masses.append(PointMass(x=x, y=y, mass=rd.num(t, w, "mass_g", _g)))
        harmonics = []
        for i, t in enumerate(rd.array(doc, "thickness_harmonic")):
            w = f"[[thickness_harmonic]][{i}]"
            rd.keys(t, w, ("order", "relative_amplitude", "phase_deg"))
            harmonics.append(ThicknessHarmonic(
                order=rd.int(t, w, "order"),
                amplitude=rd.num(t, w, "relative_amplitude"),
                phase=rd.num(t, w, "phase_deg", _rad, 0.0),
            ))
        geometry = DiscGeometry(
            disc=disc,
            bolt_patterns=tuple(patterns),
            holes=tuple(holes),
            point_masses=tuple(masses),
            thickness_harmonics=tuple(harmonics),
            name=rd.str(d, "[disc]", "name", ""),
        )
        mesh = None
        mt = rd.table(doc, "mesh", False)
        if mt is not None:
            w = "[mesh]"
            rd.keys(mt, w, tuple(_MESH_KEYS))
            kw: dict[str, Any] = {}
            for key, (attr, kind) in _MESH_KEYS.items():
                if key not in mt:
                    continue
                if kind == "mm":
                    kw[attr] = rd.num(mt, w, key, _mm)
                elif kind == "num":
                    kw[attr] = rd.num(mt, w, key)
                elif kind == "int":
                    kw[attr] = rd.int(mt, w, key)
                else:
                    kw[attr] = rd.bool(mt, w, key)
            mesh = MeshSettings(**kw)
        from .plausibility import check_disc

        check_disc(geometry, mesh, source)  # sizes, harmonics the mesh resolves, point masses against the disc
    except FileFormatError:
        raise
    except DiscsquealError as e:
        raise FileFormatError(f"{source}: {e}") from e
    extra = {k: doc[k] for k in PASSTHROUGH_SECTIONS if k in doc}
    from .conditions import check_condition_sections

    check_condition_sections(extra, source)
    return DiscFile(geometry=geometry, mesh=mesh, extra=extra, source=source, plate_theory=theory)


def _check_hole_count(rd: TomlReader, doc: dict[str, Any]) -> None:
    """Refuse more holes than :data:`~discsqueal.files.limits.MAX_HOLES` before the O(n^2) overlap checks."""
    from .limits import MAX_HOLES, check_count

    n = len(rd.array(doc, "hole"))
    for t in rd.array(doc, "bolt_pattern"):
        c = t.get("count")
        if isinstance(c, int) and not isinstance(c, bool) and 0 < c <= MAX_BOLT_COUNT:  # larger: refused by the pattern
            n += c
    try:
        check_count("", n, MAX_HOLES, "holes (bolt holes and [[hole]] entries) ")
    except DiscsquealError as e:
        raise rd.fail("[[hole]]", str(e)) from None


_MESH_KEYS: dict[str, tuple[str, str]] = {
    "size_mm": ("size", "mm"),
    "boundary_size_mm": ("boundary_size", "mm"),
    "inner_boundary_size_mm": ("inner_boundary_size", "mm"),
    "outer_boundary_size_mm": ("outer_boundary_size", "mm"),
    "hole_boundary_size_mm": ("hole_boundary_size", "mm"),
    "grading": ("grading", "num"),
    "sector_symmetric": ("sector_symmetric", "bool"),
    "axisymmetric_sectors": ("axisymmetric_sectors", "int"),
    "order": ("order", "int"),
}


def read_disc(path: str | PathLike[str]) -> DiscFile:
    """Read a TOML disc file with its optional ``[mesh]`` settings.

    Parameters
    ----------
    path
        File name.

    Returns
    -------
    DiscFile
        Geometry, mesh settings (or ``None``) and the raw analysis sections.

    Raises
    ------
    FileFormatError
        Unreadable file, malformed TOML, unknown/missing keys, wrong types or
        invalid values; the message names the file and the key.
    """
    p = Path(path)
    return parse_disc(decode(read_text(p, "disc file"), str(p)), str(p))


def reads_disc(text: str, source: str = "<string>") -> DiscFile:
    """Like :func:`read_disc`, from TOML text."""
    return parse_disc(decode(text, source), source)


def load_disc(path: str | PathLike[str]) -> DiscGeometry:
    """Read the :class:`~discsqueal.meshes.geometry.DiscGeometry` of a TOML disc file (see :func:`read_disc`)."""
    return read_disc(path).geometry


def loads_disc(text: str, source: str = "<string>") -> DiscGeometry:
    """Read a :class:`~discsqueal.meshes.geometry.DiscGeometry` from TOML text (see :func:`read_disc`)."""
    return reads_disc(text, source).geometry


# ---------------------------------------------------------------------- writing
class _Raw(str):
    """Text written verbatim as a TOML number."""


def _len(x: float) -> _Raw:
    """m (or kg) -> mm (or g) as the shortest decimal that reads back to exactly ``x``."""
    text = format(Decimal(repr(x)).scaleb(3), "f")
    if "." in text:
        text = text.rstrip("0")
        text = text + "0" if text.endswith(".") else text
    else:
        text += ".0"
    return _Raw(text)


def _deg(x: float) -> _Raw:
    """rad -> deg as the shortest decimal (<= 17 digits) that reads back to exactly ``x``."""
    exact = _CTX.divide(_CTX.multiply(Decimal(x), 180), _PI)
    for digits in range(1, 18):
        text = format(Context(prec=digits).plus(exact), "f")
        if _rad(Decimal(text)) == x:
            break
    if "." not in text:
        text += ".0"
    return _Raw(text)


def _toml_string(s: str) -> str:
    """A TOML basic string: characters beyond the BMP written as they are (json.dumps would
    write surrogate-pair escapes, which TOML rejects), controls and DEL escaped."""
    out = []
    for ch in s:
        o = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif o < 0x20 or o == 0x7F:
            out.append(f"\\u{o:04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _val(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, _Raw):
        return str(v)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_val(x) for x in v) + "]"
    raise TypeError(type(v))  # pragma: no cover


def _table(lines: list[str], header: str, items: list[tuple[str, Any]]) -> None:
    lines.append("")
    lines.append(header)
    lines.extend(f"{k} = {_val(v)}" for k, v in items)


def dumps_disc(geometry: DiscGeometry, mesh: MeshSettings | None = None, plate_theory: str | None = None) -> str:
    """Write a geometry (and optional mesh settings and plate theory) as TOML disc-file text.

    ``loads_disc(dumps_disc(g)) == g`` holds exactly, and
    ``reads_disc(dumps_disc(g, m, t))`` gives back ``m`` and ``t``.

    Parameters
    ----------
    geometry
        The :class:`~discsqueal.meshes.geometry.DiscGeometry`.
    mesh
        Optional :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings` for a ``[mesh]`` section.
    plate_theory
        Optional ``[disc] plate_theory`` (``"kirchhoff"`` or ``"mindlin"``).

    Returns
    -------
    str
        TOML text (lengths in mm, angles in degrees, masses in g).
    """
    d, m = geometry.disc, geometry.disc.material
    if plate_theory is not None:
        check_choice("plate_theory", plate_theory, PLATE_THEORIES)
    lines = ["# discsqueal disc file: lengths in mm, angles in degrees, masses in g, material in SI"]
    _table(lines, "[disc]", [("name", geometry.name), ("inner_radius_mm", _len(d.inner_radius)),
                             ("outer_radius_mm", _len(d.outer_radius)), ("thickness_mm", _len(d.thickness)),
                             ("inner_edge", d.inner_edge), ("outer_edge", d.outer_edge)]
           + ([("plate_theory", plate_theory)] if plate_theory is not None else []))
    _table(lines, "[material]", [("name", m.name), ("youngs_modulus_Pa", m.youngs_modulus),
                                 ("density_kg_per_m3", m.density), ("poisson_ratio", m.poisson_ratio)])
    for bp in geometry.bolt_patterns:
        items: list[tuple[str, Any]] = [("count", bp.count), ("hole_radius_mm", _len(bp.hole_radius)),
                                        ("pitch_radius_mm", _len(bp.pitch_radius)), ("offset_deg", _deg(bp.offset))]
        if bp.position_deviations:
            items.append(("position_deviations_mm_deg", [[_len(dr), _deg(dt)] for dr, dt in bp.position_deviations]))
        if bp.radius_deviations:
            items.append(("radius_deviations_mm", [_len(x) for x in bp.radius_deviations]))
        _table(lines, "[[bolt_pattern]]", items)
    for h in geometry.holes:
        _table(lines, "[[hole]]", [("x_mm", _len(h.x)), ("y_mm", _len(h.y)), ("radius_mm", _len(h.radius))])
    for pm in geometry.point_masses:
        _table(lines, "[[point_mass]]", [("x_mm", _len(pm.x)), ("y_mm", _len(pm.y)),
                                         ("mass_g", _len(pm.mass))])
    for th in geometry.thickness_harmonics:
        _table(lines, "[[thickness_harmonic]]", [("order", th.order), ("relative_amplitude", th.amplitude),
                                                 ("phase_deg", _deg(th.phase))])
    if mesh is not None:
        items = [("size_mm", _len(mesh.size)), ("boundary_size_mm", _len(mesh.boundary_size))]
        for key in ("inner_boundary_size", "outer_boundary_size", "hole_boundary_size"):
            v = getattr(mesh, key)
            if v is not None:
                items.append((f"{key}_mm", _len(v)))
        items += [("grading", mesh.grading), ("sector_symmetric", mesh.sector_symmetric),
                  ("axisymmetric_sectors", mesh.axisymmetric_sectors), ("order", mesh.order)]
        _table(lines, "[mesh]", items)
    return "\n".join(lines) + "\n"


def dump_disc(geometry: DiscGeometry, path: str | PathLike[str], mesh: MeshSettings | None = None,
              plate_theory: str | None = None) -> None:
    """Write :func:`dumps_disc` text to ``path`` (atomically)."""
    from ..output import write_text

    write_text(path, dumps_disc(geometry, mesh, plate_theory))
