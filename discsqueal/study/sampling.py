"""Tolerance draws: per-sample random streams and their application to the nominal disc and conditions.

Replicate ``r`` of a study draws from its own stream
``numpy.random.default_rng(SeedSequence(seed, spawn_key=(r,)))`` (the same as
``SeedSequence(seed).spawn(R)[r]``), so its draws depend on the seed and
``r`` only: not on the executor, the number of workers or the order in which
samples finish.  The variables are drawn in a fixed order (tolerances in
file order, then holes, then fields) and all in file units (mm, deg, g).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..analysis.conditions import Conditions
from ..meshes.geometry import DiscGeometry, PointMass, ThicknessHarmonic
from ..parameters import Operation
from ..quantities import KEY_SUFFIX, UNITS, by_key
from .design import Distribution, Study, Tolerance

_DEG = UNITS["deg"].factor  # file units -> SI, from the registry
_MM = UNITS["mm"].factor
_G = UNITS["g"].factor


@dataclass(frozen=True)
class Variable:
    """One scalar random input of a study.

    Parameters
    ----------
    name
        Label, e.g. ``"pattern0.hole3.dr_mm"`` or ``"friction"``.
    unit
        Its unit (file units: mm, deg, g, or SI).
    tolerance
        Index of the ``[[tolerance]]`` it belongs to.
    field
        Field name within that tolerance (``"dr_mm"``).
    hole
        Hole index within the bolt pattern (hole kinds), else -1.
    distribution
        Its :class:`~discsqueal.study.design.Distribution`.
    """

    name: str
    unit: str
    tolerance: int
    field: str
    hole: int
    distribution: Distribution


def _unit(field: str) -> str:
    """The unit of a file key (units are in the key names)."""
    q = by_key(field)
    if q is not None:
        return q.unit or "1"
    for unit, suffix in KEY_SUFFIX.items():
        if suffix and field.endswith(suffix):
            return unit
    return "1"


def _prefix(i: int, t: Tolerance) -> str:
    if t.kind in ("hole_position", "hole_radius"):
        return f"pattern{t.pattern}"
    if t.kind == "thickness_harmonic":
        return f"thickness{t.order}"
    if t.kind == "point_mass":
        return f"point_mass{i}"
    return ""


def variables(study: Study) -> tuple[Variable, ...]:
    """All random scalar inputs, in draw order (fixed fields are not variables)."""
    out = []
    for i, t in enumerate(study.tolerances):
        pre = _prefix(i, t)
        holes = range(study.geometry.bolt_patterns[t.pattern].count) if t.kind.startswith("hole") else [-1]
        for h in holes:
            for name, dist in t.fields:
                if not dist.random:
                    continue
                label = ".".join(x for x in (pre, f"hole{h}" if h >= 0 else "", name) if x)
                out.append(Variable(label, _unit(name), i, name, h, dist))
    return tuple(out)


def replicate_rng(seed: int, replicate: int) -> np.random.Generator:
    """The random stream of one replicate: ``SeedSequence(seed, spawn_key=(replicate,))``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(replicate,)))


def draw(study: Study, replicate: int) -> dict[str, float]:
    """The values of all :func:`variables` for one replicate, by name (file units)."""
    rng = replicate_rng(study.seed, replicate)
    return {v.name: v.distribution.draw(rng) for v in variables(study)}


def _value(study: Study, draws: dict[str, float], i: int, field: str, hole: int = -1) -> float | None:
    """The drawn or fixed value of a field of tolerance ``i`` (``None`` if the tolerance lacks it)."""
    t = study.tolerances[i]
    dist = dict(t.fields).get(field)
    if dist is None:
        return None
    if not dist.random:
        return dist.a
    pre = _prefix(i, t)
    return draws[".".join(x for x in (pre, f"hole{hole}" if hole >= 0 else "", field) if x)]


def apply_geometry(study: Study, draws: dict[str, float]) -> DiscGeometry:
    """The nominal geometry with the drawn deviations added (raises GeometryError for an impossible draw)."""
    g = study.geometry
    patterns = list(g.bolt_patterns)
    masses = list(g.point_masses)
    harmonics = list(g.thickness_harmonics)
    for i, t in enumerate(study.tolerances):
        if t.kind in ("hole_position", "hole_radius"):
            p = patterns[t.pattern]
            n = p.count
            if t.kind == "hole_position":
                pos = list(p.position_deviations or [(0.0, 0.0)] * n)
                for h in range(n):
                    dr = _value(study, draws, i, "dr_mm", h) or 0.0
                    dth = _value(study, draws, i, "dtheta_deg", h) or 0.0
                    pos[h] = (pos[h][0] + dr * _MM, pos[h][1] + dth * _DEG)
                patterns[t.pattern] = p.with_(position_deviations=tuple(pos))
            else:
                rad = list(p.radius_deviations or [0.0] * n)
                for h in range(n):
                    rad[h] = rad[h] + (_value(study, draws, i, "dR_mm", h) or 0.0) * _MM
                patterns[t.pattern] = p.with_(radius_deviations=tuple(rad))
        elif t.kind == "thickness_harmonic":
            amp = _value(study, draws, i, "relative_amplitude")
            phase = _value(study, draws, i, "phase_deg") or 0.0
            harmonics.append(ThicknessHarmonic(order=t.order, amplitude=amp, phase=phase * _DEG))
        elif t.kind == "point_mass":
            r = _value(study, draws, i, "r_mm") * _MM
            th = _value(study, draws, i, "theta_deg") * _DEG
            masses.append(PointMass.polar(r, th, _value(study, draws, i, "mass_g") * _G))
    return replace(g, bolt_patterns=tuple(patterns), point_masses=tuple(masses), thickness_harmonics=tuple(harmonics))


def apply_conditions(conditions: Conditions, values: dict[str, float]) -> Conditions:
    """``conditions`` with condition parameters (file units, see ``CONDITION_PARAMETERS``) replaced."""
    if not values:
        return conditions
    contact: dict[str, float] = {}
    operation: dict[str, float] = {}
    for k, v in values.items():
        q = by_key(k)
        section, attr = q.field.split(".")
        (contact if section == "contact" else operation)[attr] = q.to_si(float(v))
    c = replace(conditions.contact, **contact) if contact else conditions.contact
    op = Operation(**operation) if operation else conditions.operation
    return replace(conditions, contact=c, operation=op)


def sample_conditions(study: Study, draws: dict[str, float], point: dict[str, Any]) -> Conditions:
    """Conditions of one sample: the grid point's swept values, then the drawn condition tolerances."""
    vals = dict(point)
    for i, t in enumerate(study.tolerances):
        if t.kind == "conditions":
            for name, _ in t.fields:
                vals[name] = _value(study, draws, i, name)
    return apply_conditions(study.conditions, vals)
