"""Conditions files (TOML): ``[contact]``, ``[operation]``, ``[analysis]`` -> :class:`~discsqueal.analysis.conditions.Conditions`.

These sections may stand in the disc file itself or in a second file.  Units
are in the key names, as in disc files; the keys and their valid ranges come
from the registry (:mod:`discsqueal.quantities`)::

    [contact]
    inner_radius_mm = 90          # r_i
    outer_radius_mm = 150         # r_o
    angle_deg = 40                # theta_c, in (0, 360)
    center_deg = 0                # pad centre line, fixed frame (optional, default 0)
    stiffness_N_per_m3 = 0.35e11  # k_c
    pre_stress_Pa = 8e5           # p_o
    friction = 0.5                # mu (the operating point)

    # instead of stiffness_N_per_m3: the pad's normal stiffness per face, k_c = k_p / A
    # pad_stiffness_N_per_m = 1.76e8
    # instead of pre_stress_Pa: the braking (line) pressure and the piston/pad area ratio, p_o = p_b A_piston/A_pad
    # braking_pressure_Pa = 8e5
    # piston_area_ratio = 1.0
    friction_velocity_slope_s_per_m = 0   # dmu/dv (optional; < 0 destabilises)
    pressure_tangential_slope = 0         # pressure profile, leading (-1) to trailing (+1) edge (optional)
    pressure_radial_slope = 0             # pressure profile, inner (-1) to outer (+1) radius (optional)

    [pad]                         # the pad as a rigid body on its mount (optional; absent: grounded massless pad)
    mass_kg = 0.5                 # per pad (one on each face)
    stiffness_N_per_m = 1e8       # normal stiffness of the mount to the caliper, per pad
    damping_ratio = 0.05          # of each pad DOF on its mount (optional, default 0.05)
    # pitch_inertia_kg_m2, roll_inertia_kg_m2: default a uniform plate of the sector's shape
    # pitch_stiffness_N_m_per_rad, roll_stiffness_N_m_per_rad: default the mount stiffness spread over the sector

    [operation]
    speed_rad_s = 3               # Omega (or speed_rpm = 28.65)

    [damping]                     # modal damping of the disc (optional; default ratio = 2e-4)
    ratio = 2e-4                  # zeta for every mode (0: the paper's undamped disc)
    rayleigh_alpha_per_s = 0      # C = alpha M + beta K, added to the ratio
    rayleigh_beta_s = 0

    [analysis]                    # all optional
    band_hz = [3000, 15000]       # doublets analysed: those with both frequencies in the band
    readings = "derived"          # or "paper"
    steps = 720                   # Floquet steps per revolution (time-stepping methods and Hill's fallback)
    method = "hill"               # see discsqueal.floquet.METHODS ("piecewise": the paper's k = 720 stepping)
    critical_friction = true      # also find the critical mu of each doublet (bisection)
    friction_max = 1.0            # upper end of the critical-mu search
    n_mode = true                 # also the N-mode model of all modes in the band
    element = "argyris"           # or "morley"
    mesh_error = true             # estimate FE frequency/split errors from one coarser solve
    tolerance = 0.01              # mode-count ladder converged when the critical friction moves < 1 % over two rungs
    ladder = [1, 1.5, 2, 2.5, 3]  # N-mode rungs: all FE modes below these multiples of the band top
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Any

from ..analysis.conditions import AnalysisSettings, Conditions
from ..analysis.fe import ELEMENTS
from ..errors import DiscsquealError, FileFormatError
from ..floquet.settings import METHODS, FloquetSettings
from ..parameters import DEFAULT_DAMPING, Contact, ModalDamping, Operation, Pad, contact_area
from ..quantities import QUANTITIES
from ..reduced.readings import READINGS_PRESETS
from .toml import TomlReader, decode, read_text, show

__all__ = ["ANALYSIS_KEYS", "CONDITION_SECTIONS", "CONTACT_QUANTITIES", "DAMPING_QUANTITIES", "PAD_QUANTITIES",
           "check_condition_sections", "merge_conditions", "parse_conditions", "read_conditions"]

#: The sections a conditions file holds.
CONDITION_SECTIONS = ("contact", "operation", "analysis", "damping", "pad")

#: ``[contact]`` keys, from the registry (required unless a default is given here or an alternative is given).
CONTACT_QUANTITIES = ("contact_inner_radius", "contact_outer_radius", "angle", "center", "stiffness", "pre_stress",
                      "friction", "pad_stiffness", "braking_pressure", "piston_area_ratio",
                      "friction_velocity_slope", "pressure_tangential_slope", "pressure_radial_slope")
_CONTACT_DEFAULTS = {"center": 0.0, "friction_velocity_slope": 0.0, "pressure_tangential_slope": 0.0,
                     "pressure_radial_slope": 0.0}
#: ``[pad]`` keys: mass and mount stiffness required, the rest optional (:class:`~discsqueal.parameters.Pad`).
PAD_QUANTITIES = ("pad_mass", "pad_mount_stiffness", "pad_damping_ratio", "pad_pitch_inertia", "pad_roll_inertia",
                  "pad_pitch_stiffness", "pad_roll_stiffness")
_PAD_DEFAULTS = {"pad_mass": ..., "pad_mount_stiffness": ..., "pad_damping_ratio": 0.05}
DAMPING_QUANTITIES = ("damping_ratio", "rayleigh_alpha", "rayleigh_beta")

ANALYSIS_KEYS = ("band_hz", "readings", "steps", "method", "critical_friction", "friction_max", "n_mode", "element",
                 "mesh_error", "tolerance", "ladder")


def parse_conditions(doc: dict[str, Any], source: str = "<string>", *, strict: bool = True) -> Conditions:
    """Read the three sections from a decoded TOML document.

    With ``strict`` (a conditions file of its own), any other section or
    top-level key is refused; a disc file passes ``strict=False`` since its own
    sections are read by :func:`~discsqueal.files.disc.parse_disc`.
    """
    rd = TomlReader(source)
    if strict:
        rd.sections(doc, CONDITION_SECTIONS, "conditions file")
    c = rd.table(doc, "contact", required=True)
    Q = QUANTITIES
    rd.keys(c, "[contact]", tuple(Q[name].key for name in CONTACT_QUANTITIES))
    kw = {Q[name].field.split(".")[1]: rd.quantity(c, "[contact]", Q[name], _CONTACT_DEFAULTS.get(name, ...))
          for name in ("contact_inner_radius", "contact_outer_radius", "angle", "center", "friction",
                       "friction_velocity_slope", "pressure_tangential_slope", "pressure_radial_slope")}
    area = contact_area(kw["inner_radius"], kw["outer_radius"], kw["angle"])
    kw["stiffness"] = _one_of(rd, c, Q["stiffness"], Q["pad_stiffness"], lambda kp: kp / area)
    if Q["piston_area_ratio"].key in c and Q["braking_pressure"].key not in c:
        raise rd.fail(f"[contact].{Q['piston_area_ratio'].key}", f"needs {Q['braking_pressure'].key} beside it")
    ratio = rd.quantity(c, "[contact]", Q["piston_area_ratio"], 1.0)
    kw["pre_stress"] = _one_of(rd, c, Q["pre_stress"], Q["braking_pressure"], lambda pb: pb * ratio)
    try:
        contact = Contact(**kw)
    except DiscsquealError as exc:
        raise rd.wrap(exc, "[contact]") from None
    o = rd.table(doc, "operation", required=True)
    rd.keys(o, "[operation]", (Q["speed"].key, Q["speed_rpm"].key))
    operation = Operation(speed=_one_of(rd, o, Q["speed"], Q["speed_rpm"], lambda x: x, where="[operation]"))
    dt = rd.table(doc, "damping", required=False)
    damping = DEFAULT_DAMPING
    if dt is not None:
        rd.keys(dt, "[damping]", tuple(Q[name].key for name in DAMPING_QUANTITIES))
        damping = ModalDamping(*(rd.quantity(dt, "[damping]", Q[name], 0.0) for name in DAMPING_QUANTITIES))
    pt = rd.table(doc, "pad", required=False)
    pad = None
    if pt is not None:
        rd.keys(pt, "[pad]", tuple(Q[name].key for name in PAD_QUANTITIES))
        vals = [rd.quantity(pt, "[pad]", Q[name], _PAD_DEFAULTS.get(name)) for name in PAD_QUANTITIES]
        try:
            pad = Pad(*vals)
        except DiscsquealError as exc:
            raise rd.wrap(exc, "[pad]") from None
    a = rd.table(doc, "analysis", required=False) or {}
    rd.keys(a, "[analysis]", ANALYSIS_KEYS)
    band = a.get("band_hz", None)
    lo, hi = AnalysisSettings().band_hz
    if band is not None:
        if not isinstance(band, list) or len(band) != 2:
            raise rd.fail("[analysis].band_hz", "must be [low, high] in Hz")
        lo, hi = rd.nums(a, "[analysis]", "band_hz", float)
        if not 0 <= lo < hi:
            raise rd.fail("[analysis].band_hz", f"must satisfy 0 <= low < high, got [{lo:g}, {hi:g}] Hz")
    readings = rd.choice(a, "[analysis]", "readings", tuple(READINGS_PRESETS), default="derived")
    element = rd.choice(a, "[analysis]", "element", ELEMENTS, default="argyris")
    method = rd.choice(a, "[analysis]", "method", METHODS, default=AnalysisSettings().floquet.method)
    fmax = rd.quantity(a, "[analysis]", QUANTITIES["friction_max"], 1.0)
    steps = rd.int(a, "[analysis]", "steps", default=720)
    tolerance = rd.quantity(a, "[analysis]", QUANTITIES["tolerance"], AnalysisSettings().tolerance)
    ladder = AnalysisSettings().ladder
    if "ladder" in a:
        ladder = rd.nums(a, "[analysis]", "ladder", float)
        if not ladder or any(not 1.0 <= x <= 10.0 for x in ladder) or list(ladder) != sorted(set(ladder)):
            raise rd.fail("[analysis].ladder", f"must be increasing factors in [1, 10] (cutoffs in multiples of the band top), "
                                               f"got {list(ladder)}")
    try:
        floq = FloquetSettings(steps=steps, method=method)
    except DiscsquealError as exc:
        raise rd.wrap(exc, "[analysis]") from None
    analysis = AnalysisSettings(
        band_hz=(lo, hi),
        readings=READINGS_PRESETS[readings],
        floquet=floq,
        critical_friction=rd.bool(a, "[analysis]", "critical_friction", default=True),
        friction_max=fmax,
        n_mode=rd.bool(a, "[analysis]", "n_mode", default=True),
        element=element,
        mesh_error=rd.bool(a, "[analysis]", "mesh_error", default=True),
        tolerance=tolerance,
        ladder=tuple(ladder),
    )
    return Conditions(contact=contact, operation=operation, analysis=analysis, source=source, damping=damping, pad=pad)


def _one_of(rd: TomlReader, t: dict[str, Any], main: Any, alt: Any, convert: Any, where: str = "[contact]") -> float:
    """The quantity ``main`` or (converted) ``alt``: exactly one of the two keys must be given."""
    has_main, has_alt = main.key in t, alt.key in t
    if has_main and has_alt:
        raise rd.fail(f"{where}.{alt.key}", f"give either {main.key} or {alt.key}, not both")
    if not has_main and not has_alt:
        raise rd.fail(f"{where}.{main.key}", f"missing key (or give {alt.key})")
    if has_main:
        return rd.quantity(t, where, main)
    return float(convert(rd.quantity(t, where, alt)))


def read_conditions(path: str | PathLike[str]) -> Conditions:
    """Read and check a conditions file."""
    p = Path(path)
    return parse_conditions(decode(read_text(p, "conditions file"), str(p)), str(p))


def _section_keys() -> dict[str, tuple[str, ...]]:
    Q = QUANTITIES
    return {"contact": tuple(Q[name].key for name in CONTACT_QUANTITIES),
            "operation": (Q["speed"].key, Q["speed_rpm"].key),
            "damping": tuple(Q[name].key for name in DAMPING_QUANTITIES),
            "pad": tuple(Q[name].key for name in PAD_QUANTITIES),
            "analysis": ANALYSIS_KEYS}


#: Keys that set the same quantity (a file giving one and the other file the other is a conflict).
_SAME_QUANTITY = (("stiffness_N_per_m3", "pad_stiffness_N_per_m"), ("pre_stress_Pa", "braking_pressure_Pa"),
                  ("speed_rad_s", "speed_rpm"))

#: A complete, valid set of conditions used to check a partial set key by key (Table 1 of the paper).
_TEMPLATE = {"contact": {"inner_radius_mm": 90, "outer_radius_mm": 150, "angle_deg": 40, "stiffness_N_per_m3": 0.35e11,
                         "pre_stress_Pa": 8e5, "friction": 0.5},
             "operation": {"speed_rad_s": 3}}


def check_condition_sections(doc: dict[str, Any], source: str) -> None:
    """Check the condition sections a disc file carries, key by key, even where no command uses them.

    Every key must be known and every value valid in its unit; a partial
    ``[contact]`` (completed by a conditions file) is checked against the paper's
    values for the keys it lacks, so only its own keys can fail.
    """
    rd = TomlReader(source)
    allowed = _section_keys()
    present = [s for s in CONDITION_SECTIONS if s in doc]
    if not present:
        return
    for s in present:
        t = rd.table(doc, s, required=False)
        rd.keys(t, f"[{s}]", allowed[s])
    filled: dict[str, Any] = {}
    for s in CONDITION_SECTIONS:
        given = dict(doc.get(s) or {})
        base = dict(_TEMPLATE.get(s, {}))
        for a, b in _SAME_QUANTITY:
            if a in given or b in given:
                base.pop(a, None)
                base.pop(b, None)
        if "piston_area_ratio" in given and "braking_pressure_Pa" not in given and "pre_stress_Pa" not in given:
            base.pop("pre_stress_Pa", None)
            base["braking_pressure_Pa"] = 8e5
        if s in _TEMPLATE or s in doc:
            filled[s] = {**base, **given}
    from decimal import Decimal

    def dec(x: Any) -> Any:
        return Decimal(repr(x)) if isinstance(x, float) else x

    filled = {s: {k: dec(v) for k, v in t.items()} for s, t in filled.items()}
    parse_conditions(filled, source, strict=False)


def merge_conditions(disc_doc: dict[str, Any], disc_source: str, cond_doc: dict[str, Any],
                     cond_source: str) -> tuple[dict[str, Any], str]:
    """The condition sections of a disc file and of a conditions file, merged key by key.

    Precedence: there is none to remember.  A key given in only one of the two
    files is taken from it; a quantity given in both must have the same value in
    both (the same key, or two keys of one quantity such as ``stiffness_N_per_m3``
    and ``pad_stiffness_N_per_m``), otherwise the conflict is refused in one line
    naming both files.  Returns the merged document and the source to name in
    messages (the conditions file, or both files when the disc file contributes keys).
    """
    check_condition_sections(disc_doc, disc_source)
    merged: dict[str, Any] = {}
    contributes = False
    for s in CONDITION_SECTIONS:
        d = disc_doc.get(s)
        c = cond_doc.get(s)
        if d is None:
            if c is not None:
                merged[s] = c
            continue
        if c is None:
            merged[s] = d
            contributes = True
            continue
        if not isinstance(c, dict):
            merged[s] = c  # parse_conditions reports the type
            continue
        for k, v in d.items():
            other = next((b if a == k else a for a, b in _SAME_QUANTITY if k in (a, b)), None)
            if k in c and c[k] != v:
                raise FileFormatError(f"{disc_source}: [{s}].{k} = {show(v)} conflicts with {cond_source}: [{s}].{k} = "
                                      f"{show(c[k])} (a quantity set in both files must have one value; remove it from one)")
            if other is not None and other in c:
                raise FileFormatError(f"{disc_source}: [{s}].{k} = {show(v)} conflicts with {cond_source}: [{s}].{other} = "
                                      f"{show(c[other])} (both set one quantity; remove it from one file)")
            if k not in c:
                contributes = True
        merged[s] = {**d, **c}
    return merged, (f"{cond_source} (with {disc_source})" if contributes else cond_source)
