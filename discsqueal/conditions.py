"""Contact, operating and analysis conditions from TOML (``[contact]``, ``[operation]``, ``[analysis]``).

These sections may stand in the disc file itself or in a second file.  Units
are in the key names, as in disc files::

    [contact]
    inner_radius_mm = 90          # r_i
    outer_radius_mm = 150         # r_o
    angle_deg = 40                # theta_c, in (0, 360)
    center_deg = 0                # pad centre line, fixed frame (optional, default 0)
    stiffness_N_per_m3 = 0.35e11  # k_c
    pre_stress_Pa = 8e5           # p_o
    friction = 0.5                # mu (the operating point)

    [operation]
    speed_rad_s = 3               # Omega

    [analysis]                    # all optional
    band_hz = [3000, 15000]       # doublets analysed: those with both frequencies in the band
    readings = "derived"          # or "paper"
    steps = 720                   # Floquet steps per revolution
    method = "piecewise"          # or "magnus4"
    critical_friction = true      # also find the critical mu of each doublet (bisection)
    friction_max = 1.0            # upper end of the critical-mu search
    n_mode = true                 # also the N-mode model of all modes in the band
    element = "argyris"           # or "morley"
    mesh_error = true             # estimate FE frequency/split errors from one coarser solve
"""

from __future__ import annotations

from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

from .errors import DiscsquealError, FileFormatError
from .floquet.maps import FloquetSettings
from .meshes.discfile import _decode, _mm, _rad, _Reader  # the shared TOML reader of disc files
from .parameters import Contact, Operation
from .reduced.readings import READINGS_PRESETS, ModelReadings


@dataclass(frozen=True)
class AnalysisSettings:
    """What ``discsqueal analyse`` computes, besides the geometry and the contact."""

    band_hz: tuple[float, float] = (0.0, 15000.0)
    readings: ModelReadings = field(default_factory=lambda: READINGS_PRESETS["derived"])
    floquet: FloquetSettings = field(default_factory=FloquetSettings)
    critical_friction: bool = True
    friction_max: float = 1.0
    n_mode: bool = True
    element: str = "argyris"
    mesh_error: bool = True


@dataclass(frozen=True)
class Conditions:
    contact: Contact
    operation: Operation
    analysis: AnalysisSettings
    source: str = "<string>"


_CONTACT_KEYS = ("inner_radius_mm", "outer_radius_mm", "angle_deg", "center_deg", "stiffness_N_per_m3", "pre_stress_Pa", "friction")
_ANALYSIS_KEYS = ("band_hz", "readings", "steps", "method", "critical_friction", "friction_max", "n_mode", "element", "mesh_error")


def _wrap(rd: _Reader, where: str, exc: DiscsquealError) -> FileFormatError:
    return rd.fail(where, str(exc))


def parse_conditions(doc: dict[str, Any], source: str = "<string>") -> Conditions:
    """Read the three sections from a decoded TOML document (other sections are ignored)."""
    rd = _Reader(source)
    c = rd.table(doc, "contact", required=True)
    rd.keys(c, "[contact]", _CONTACT_KEYS)
    angle = rd.num(c, "[contact]", "angle_deg")
    if not 0 < angle < 360:
        raise rd.fail("[contact].angle_deg", f"must be in (0, 360) deg, got {angle:g}")
    center = rd.num(c, "[contact]", "center_deg", default=0.0)
    if not -360 <= center <= 360:
        raise rd.fail("[contact].center_deg", f"must be in [-360, 360] deg, got {center:g}")
    try:
        contact = Contact(
            inner_radius=rd.num(c, "[contact]", "inner_radius_mm", _mm),
            outer_radius=rd.num(c, "[contact]", "outer_radius_mm", _mm),
            angle=rd.num(c, "[contact]", "angle_deg", _rad),
            center=rd.num(c, "[contact]", "center_deg", _rad, default=0.0),
            stiffness=rd.num(c, "[contact]", "stiffness_N_per_m3"),
            pre_stress=rd.num(c, "[contact]", "pre_stress_Pa"),
            friction=rd.num(c, "[contact]", "friction"),
        )
    except DiscsquealError as exc:
        if isinstance(exc, FileFormatError):
            raise
        raise _wrap(rd, "[contact]", exc) from None
    o = rd.table(doc, "operation", required=True)
    rd.keys(o, "[operation]", ("speed_rad_s",))
    try:
        operation = Operation(speed=rd.num(o, "[operation]", "speed_rad_s"))
    except DiscsquealError as exc:
        if isinstance(exc, FileFormatError):
            raise
        raise _wrap(rd, "[operation]", exc) from None
    a = rd.table(doc, "analysis", required=False) or {}
    rd.keys(a, "[analysis]", _ANALYSIS_KEYS)
    band = a.get("band_hz", [0.0, 15000.0])
    if not isinstance(band, list) or len(band) != 2:
        raise rd.fail("[analysis].band_hz", "must be [low, high] in Hz")
    lo, hi = rd.nums({"band_hz": band}, "[analysis]", "band_hz", float)
    if not 0 <= lo < hi:
        raise rd.fail("[analysis].band_hz", f"must satisfy 0 <= low < high, got [{lo:g}, {hi:g}]")
    readings = rd.str(a, "[analysis]", "readings", default="derived")
    if readings not in READINGS_PRESETS:
        raise rd.fail("[analysis].readings", f"must be one of {', '.join(READINGS_PRESETS)}, got {readings!r}")
    element = rd.str(a, "[analysis]", "element", default="argyris")
    if element not in ("argyris", "morley"):
        raise rd.fail("[analysis].element", f"must be 'argyris' or 'morley', got {element!r}")
    fmax = rd.num(a, "[analysis]", "friction_max", default=1.0)
    if not 0 < fmax <= 10:
        raise rd.fail("[analysis].friction_max", f"must be in (0, 10], got {fmax:g}")
    try:
        floq = FloquetSettings(steps=rd.int(a, "[analysis]", "steps", default=720),
                               method=rd.str(a, "[analysis]", "method", default="piecewise"))
    except DiscsquealError as exc:
        if isinstance(exc, FileFormatError):
            raise
        raise _wrap(rd, "[analysis]", exc) from None
    analysis = AnalysisSettings(
        band_hz=(lo, hi),
        readings=READINGS_PRESETS[readings],
        floquet=floq,
        critical_friction=rd.bool(a, "[analysis]", "critical_friction", default=True),
        friction_max=fmax,
        n_mode=rd.bool(a, "[analysis]", "n_mode", default=True),
        element=element,
        mesh_error=rd.bool(a, "[analysis]", "mesh_error", default=True),
    )
    return Conditions(contact=contact, operation=operation, analysis=analysis, source=source)


def read_conditions(path: str | PathLike[str]) -> Conditions:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise FileFormatError(f"{p}: cannot read file ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise FileFormatError(f"{p}: cannot read file (not UTF-8 text: {exc.reason} at byte {exc.start})") from None
    return parse_conditions(_decode(text, str(p)), str(p))
