"""Disc geometry as frozen, validated data: holes, bolt patterns, point masses, thickness.

All lengths are in m, masses in kg, angles in rad (counter-clockwise from the
x axis, disc centred at the origin).  A :class:`DiscGeometry` is an
:class:`~discsqueal.parameters.AnnularDisc` plus the imperfections that make
the disc slightly asymmetric:

- through holes (single :class:`Hole` s and :class:`BoltHolePattern` s, each
  hole optionally off its nominal position or size),
- concentrated :class:`PointMass` es (balancing weights, casting lumps),
- a circumferential thickness variation (:class:`ThicknessHarmonic`)

.. math::

    h(\\theta) = h_0 \\Big(1 + \\sum_k A_k \\cos\\big(k (\\theta - \\phi_k)\\big)\\Big).

Validation rules for the combination (checked by :class:`DiscGeometry`):

- every hole keeps a ligament of at least :data:`MIN_LIGAMENT` (0.5 mm) of
  material to every other hole, to the outer edge (``r_c + R <= b - 0.5 mm``)
  and to the hub (``r_c - R >= a + 0.5 mm``); the hub margin applies whatever
  the inner edge condition, the clamped hub ``r < a`` being the paper's case;
- point masses lie on the material: ``a <= r <= b`` and not inside a hole
  (on a hole edge is allowed);
- ``sum_k |A_k| < 0.5`` so that ``h(theta) >= h_0 / 2 > 0`` everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import ParameterError, as_float, check_int, check_positive, check_range
from ..parameters import AnnularDisc

#: Minimum ligament of material (m) between two holes, and between a hole and
#: the inner or outer edge.  Thinner ligaments cannot be meshed sensibly.
MIN_LIGAMENT = 0.5e-3

#: Largest number of holes in one bolt pattern (the checks are O(count^2); a
#: count of millions from a typo would otherwise hang before any message).
MAX_BOLT_COUNT = 1000

#: Largest allowed ``sum_k |A_k|`` of the thickness harmonics.
MAX_THICKNESS_VARIATION = 0.5

#: Absolute tolerance (as a fraction of the outer radius) used to decide
#: whether two features coincide after a rotation (:meth:`DiscGeometry.symmetry_order`).
SYMMETRY_TOLERANCE = 1e-9


class GeometryError(ParameterError):
    """A combination of geometric features that is not a valid disc.

    A :class:`~discsqueal.errors.ParameterError` whose message is written out in
    full, e.g. ``"bolt_patterns[0] hole 3 (r = 0.146 m, radius 0.008 m) cuts
    the outer edge (r = 0.15 m)"``.

    Parameters
    ----------
    name
        Which item is wrong, e.g. ``"bolt_patterns[0] hole 3"``.
    message
        What is wrong with it (the rest of the sentence).
    value, unit
        The offending value and its unit, kept as attributes.
    """

    def __init__(self, name: str, message: str, value: Any = None, unit: str = "m") -> None:
        self.name = name
        self.value = value
        self.unit = unit
        self.valid = ""
        ValueError.__init__(self, f"{name} {message}")


def _finite(name: str, value: Any, unit: str) -> float:
    return as_float(name, value, unit)


@dataclass(frozen=True)
class Hole:
    """A circular through hole.

    Parameters
    ----------
    x, y
        Centre in m (disc centre at the origin).
    radius
        Hole radius R in m, > 0.
    """

    x: float
    y: float
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", _finite("hole.x", self.x, "m"))
        object.__setattr__(self, "y", _finite("hole.y", self.y, "m"))
        object.__setattr__(self, "radius", check_positive("hole.radius", self.radius, "m"))

    @classmethod
    def polar(cls, r: float, theta: float, radius: float) -> "Hole":
        """Hole with its centre at radius ``r`` (m) and angle ``theta`` (rad)."""
        return cls(x=r * math.cos(theta), y=r * math.sin(theta), radius=radius)

    @property
    def r(self) -> float:
        """Radial position of the centre in m."""
        return math.hypot(self.x, self.y)

    @property
    def theta(self) -> float:
        """Angular position of the centre in rad, in (-pi, pi]."""
        return math.atan2(self.y, self.x)

    @property
    def area(self) -> float:
        """pi R^2 in m^2."""
        return math.pi * self.radius**2

    def with_(self, **changes: object) -> "Hole":
        return replace(self, **changes)


@dataclass(frozen=True)
class BoltHolePattern:
    """``count`` equal holes equally spaced on a pitch circle, with optional per-hole deviations.

    Hole ``i`` (0-based) has its centre at radius ``pitch_radius + dr_i`` and
    angle ``offset + 2 pi i / count + dtheta_i``, and radius
    ``hole_radius + dR_i``.

    Parameters
    ----------
    count
        Number of holes, >= 1.
    hole_radius
        Nominal hole radius in m, > 0.
    pitch_radius
        Radius of the pitch circle in m, > 0.
    offset
        Angle of hole 0 in rad.
    position_deviations
        Per-hole ``(dr, dtheta)`` in (m, rad); empty for none, otherwise exactly
        ``count`` pairs.
    radius_deviations
        Per-hole ``dR`` in m; empty for none, otherwise exactly ``count`` values.
    """

    count: int
    hole_radius: float
    pitch_radius: float
    offset: float = 0.0
    position_deviations: tuple[tuple[float, float], ...] = ()
    radius_deviations: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        n = check_int("bolt_pattern.count", self.count, 1, MAX_BOLT_COUNT)
        object.__setattr__(self, "count", n)
        r0 = check_positive("bolt_pattern.hole_radius", self.hole_radius, "m")
        rp = check_positive("bolt_pattern.pitch_radius", self.pitch_radius, "m")
        object.__setattr__(self, "hole_radius", r0)
        object.__setattr__(self, "pitch_radius", rp)
        object.__setattr__(self, "offset", _finite("bolt_pattern.offset", self.offset, "rad"))
        pos = tuple(self.position_deviations)
        if pos and len(pos) != n:
            raise ParameterError(
                "bolt_pattern.position_deviations", f"{len(pos)} entries", "", f"0 or {n} (dr, dtheta) pairs", "one pair per hole"
            )
        clean_pos = []
        for i, pair in enumerate(pos):
            try:
                dr, dth = pair
            except (TypeError, ValueError):
                raise ParameterError(
                    f"bolt_pattern.position_deviations[{i}]", pair, "", "a pair (dr in m, dtheta in rad)"
                ) from None
            dr = _finite(f"bolt_pattern.position_deviations[{i}].dr", dr, "m")
            dth = _finite(f"bolt_pattern.position_deviations[{i}].dtheta", dth, "rad")
            if not rp + dr > 0.0:
                raise ParameterError(
                    f"bolt_pattern.position_deviations[{i}].dr", dr, "m", f"> {-rp:.6g}", "the hole centre radius must stay positive"
                )
            clean_pos.append((dr, dth))
        object.__setattr__(self, "position_deviations", tuple(clean_pos))
        rad = tuple(self.radius_deviations)
        if rad and len(rad) != n:
            raise ParameterError("bolt_pattern.radius_deviations", f"{len(rad)} entries", "", f"0 or {n} values", "one per hole")
        clean_rad = []
        for i, d in enumerate(rad):
            d = _finite(f"bolt_pattern.radius_deviations[{i}]", d, "m")
            if not r0 + d > 0.0:
                raise ParameterError(
                    f"bolt_pattern.radius_deviations[{i}]", d, "m", f"> {-r0:.6g}", "the hole radius must stay positive"
                )
            clean_rad.append(d)
        object.__setattr__(self, "radius_deviations", tuple(clean_rad))

    @property
    def has_deviations(self) -> bool:
        """True if any per-hole deviation is non-zero."""
        return any(d != 0.0 for pair in self.position_deviations for d in pair) or any(
            d != 0.0 for d in self.radius_deviations
        )

    def holes(self) -> tuple[Hole, ...]:
        """The ``count`` holes, in order of their index ``i``."""
        out = []
        for i in range(self.count):
            dr, dth = self.position_deviations[i] if self.position_deviations else (0.0, 0.0)
            d_rad = self.radius_deviations[i] if self.radius_deviations else 0.0
            theta = self.offset + 2.0 * math.pi * i / self.count + dth
            out.append(Hole.polar(self.pitch_radius + dr, theta, self.hole_radius + d_rad))
        return tuple(out)

    def with_(self, **changes: object) -> "BoltHolePattern":
        return replace(self, **changes)


@dataclass(frozen=True)
class PointMass:
    """A concentrated mass on the disc (balancing weight, casting lump).

    Parameters
    ----------
    x, y
        Position in m.
    mass
        Mass in kg, > 0.
    """

    x: float
    y: float
    mass: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", _finite("point_mass.x", self.x, "m"))
        object.__setattr__(self, "y", _finite("point_mass.y", self.y, "m"))
        object.__setattr__(self, "mass", check_positive("point_mass.mass", self.mass, "kg"))

    @classmethod
    def polar(cls, r: float, theta: float, mass: float) -> "PointMass":
        """Point mass at radius ``r`` (m) and angle ``theta`` (rad)."""
        return cls(x=r * math.cos(theta), y=r * math.sin(theta), mass=mass)

    @property
    def r(self) -> float:
        return math.hypot(self.x, self.y)

    @property
    def theta(self) -> float:
        return math.atan2(self.y, self.x)

    def with_(self, **changes: object) -> "PointMass":
        return replace(self, **changes)


@dataclass(frozen=True)
class ThicknessHarmonic:
    """One circumferential harmonic of the thickness variation.

    Contributes ``h_0 * amplitude * cos(order * (theta - phase))`` to ``h(theta)``.

    Parameters
    ----------
    order
        Circumferential order k, >= 1.
    amplitude
        Relative amplitude A_k (dimensionless), ``|A_k| < 0.5``.
    phase
        Angle phi_k of a thickness maximum in rad.
    """

    order: int
    amplitude: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "order", check_int("thickness_harmonic.order", self.order, 1))
        a = check_range(
            "thickness_harmonic.amplitude",
            self.amplitude,
            -MAX_THICKNESS_VARIATION,
            MAX_THICKNESS_VARIATION,
            lo_open=True,
            hi_open=True,
            why="relative to the nominal thickness",
        )
        object.__setattr__(self, "amplitude", a)
        object.__setattr__(self, "phase", _finite("thickness_harmonic.phase", self.phase, "rad"))

    def with_(self, **changes: object) -> "ThicknessHarmonic":
        return replace(self, **changes)


def _mm(x: float) -> str:
    return f"{x:.6g}"


@dataclass(frozen=True)
class DiscGeometry:
    """An annular disc with holes, point masses and a thickness variation.

    Parameters
    ----------
    disc
        The nominal :class:`~discsqueal.parameters.AnnularDisc` (radii, nominal
        thickness h_0, material, edge conditions).
    bolt_patterns
        :class:`BoltHolePattern` s.
    holes
        Extra single :class:`Hole` s.
    point_masses
        :class:`PointMass` es.
    thickness_harmonics
        :class:`ThicknessHarmonic` s.
    name
        Optional label.

    Notes
    -----
    The holes are numbered by :meth:`all_holes`: the holes of
    ``bolt_patterns[0]``, then of ``bolt_patterns[1]``, ..., then ``holes``.
    Meshes name the boundary of hole ``i`` ``"hole_<i>"`` in this order.
    """

    disc: AnnularDisc
    bolt_patterns: tuple[BoltHolePattern, ...] = ()
    holes: tuple[Hole, ...] = ()
    point_masses: tuple[PointMass, ...] = ()
    thickness_harmonics: tuple[ThicknessHarmonic, ...] = ()
    name: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.disc, AnnularDisc):
            raise ParameterError("geometry.disc", self.disc, "", "an AnnularDisc instance")
        for attr, cls in (
            ("bolt_patterns", BoltHolePattern),
            ("holes", Hole),
            ("point_masses", PointMass),
            ("thickness_harmonics", ThicknessHarmonic),
        ):
            items = tuple(getattr(self, attr))
            for i, item in enumerate(items):
                if not isinstance(item, cls):
                    raise ParameterError(f"{attr}[{i}]", item, "", f"a {cls.__name__} instance")
            object.__setattr__(self, attr, items)
        self._check_holes()
        self._check_point_masses()
        self._check_thickness()

    # ------------------------------------------------------------------ checks
    def _labelled_holes(self) -> list[tuple[str, Hole]]:
        out: list[tuple[str, Hole]] = []
        for p, pattern in enumerate(self.bolt_patterns):
            out.extend((f"bolt_patterns[{p}] hole {i}", h) for i, h in enumerate(pattern.holes()))
        out.extend((f"holes[{i}]", h) for i, h in enumerate(self.holes))
        return out

    def _check_holes(self) -> None:
        a, b = self.disc.inner_radius, self.disc.outer_radius
        lig = MIN_LIGAMENT
        labelled = self._labelled_holes()
        for label, h in labelled:
            if h.r + h.radius > b - lig:
                raise GeometryError(
                    label,
                    f"(r = {_mm(h.r)} m, radius {_mm(h.radius)} m) cuts the outer edge (r = {_mm(b)} m; "
                    f"a ligament of at least {_mm(lig)} m is required)",
                    h.r + h.radius,
                )
            if h.r - h.radius < a + lig:
                where = "clamped hub" if self.disc.inner_edge == "clamped" else "inner edge"
                verb = "lies inside" if h.r + h.radius <= a else "cuts"
                raise GeometryError(
                    label,
                    f"(r = {_mm(h.r)} m, radius {_mm(h.radius)} m) {verb} the {where} region r < a + "
                    f"{_mm(lig)} m = {_mm(a + lig)} m",
                    h.r - h.radius,
                )
        # pairwise ligaments (O(n^2); hole counts are small)
        if len(labelled) > 1:
            xy = np.array([[h.x, h.y] for _, h in labelled])
            rad = np.array([h.radius for _, h in labelled])
            for i in range(len(labelled)):
                d = np.hypot(xy[i + 1 :, 0] - xy[i, 0], xy[i + 1 :, 1] - xy[i, 1])
                gap = d - rad[i] - rad[i + 1 :]
                bad = np.nonzero(gap < lig)[0]
                if bad.size:
                    j = i + 1 + int(bad[0])
                    li, hi = labelled[i]
                    lj, hj = labelled[j]
                    what = "overlaps" if gap[bad[0]] < 0 else "is too close to"
                    raise GeometryError(
                        li,
                        f"(centre ({_mm(hi.x)}, {_mm(hi.y)}) m, radius {_mm(hi.radius)} m) {what} {lj} "
                        f"(centre ({_mm(hj.x)}, {_mm(hj.y)}) m, radius {_mm(hj.radius)} m): ligament "
                        f"{_mm(float(gap[bad[0]]))} m, at least {_mm(lig)} m required",
                        float(gap[bad[0]]),
                    )

    def _check_point_masses(self) -> None:
        a, b = self.disc.inner_radius, self.disc.outer_radius
        tol = 1e-12 * b
        holes = self._labelled_holes()
        for i, pm in enumerate(self.point_masses):
            label = f"point_masses[{i}]"
            r = pm.r
            if r < a - tol or r > b + tol:
                raise GeometryError(
                    label,
                    f"at ({_mm(pm.x)}, {_mm(pm.y)}) m (r = {_mm(r)} m) is off the disc material "
                    f"{_mm(a)} m <= r <= {_mm(b)} m",
                    r,
                )
            for hl, h in holes:
                if math.hypot(pm.x - h.x, pm.y - h.y) < h.radius - tol:
                    raise GeometryError(
                        label,
                        f"at ({_mm(pm.x)}, {_mm(pm.y)}) m lies inside {hl} "
                        f"(centre ({_mm(h.x)}, {_mm(h.y)}) m, radius {_mm(h.radius)} m)",
                        (pm.x, pm.y),
                    )

    def _check_thickness(self) -> None:
        total = sum(abs(t.amplitude) for t in self.thickness_harmonics)
        if total >= MAX_THICKNESS_VARIATION:
            raise GeometryError(
                "thickness_harmonics",
                f"have sum |amplitude| = {total:.6g}, which must be < {MAX_THICKNESS_VARIATION} so that "
                f"h(theta) >= h0/2 > 0 everywhere",
                total,
                "",
            )

    # ------------------------------------------------------------------ queries
    def all_holes(self) -> tuple[Hole, ...]:
        """All holes: bolt patterns expanded in order, then the extra holes."""
        return tuple(h for _, h in self._labelled_holes())

    def hole_labels(self) -> tuple[str, ...]:
        """Human-readable label of each hole of :meth:`all_holes`, e.g. ``"bolt_patterns[0] hole 3"``."""
        return tuple(label for label, _ in self._labelled_holes())

    @property
    def inner_radius(self) -> float:
        """a in m."""
        return self.disc.inner_radius

    @property
    def outer_radius(self) -> float:
        """b in m."""
        return self.disc.outer_radius

    @property
    def area(self) -> float:
        """Mid-surface area ``pi (b^2 - a^2) - sum_i pi R_i^2`` in m^2."""
        a, b = self.disc.inner_radius, self.disc.outer_radius
        return math.pi * (b * b - a * a) - sum(h.area for h in self.all_holes())

    @property
    def is_axisymmetric(self) -> bool:
        """True if the disc has no holes, point masses or thickness harmonics."""
        return not (self.all_holes() or self.point_masses or self.thickness_harmonics)

    def thickness(self, x: Any, y: Any) -> np.ndarray:
        """Thickness h in m at points ``(x, y)`` (any broadcastable array shapes).

        .. math::

            h = h_0 \\Big(1 + \\sum_k A_k \\cos\\big(k (\\theta - \\phi_k)\\big)\\Big),
            \\quad \\theta = \\operatorname{atan2}(y, x)
        """
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        shape = np.broadcast_shapes(x.shape, y.shape)
        factor = np.ones(shape)
        if self.thickness_harmonics:
            theta = np.arctan2(y, x)
            for t in self.thickness_harmonics:
                factor = factor + t.amplitude * np.cos(t.order * (theta - t.phase))
        return self.disc.thickness * factor

    def hole_symmetry_order(self) -> int:
        """N-fold rotational symmetry of the hole set alone.

        Returns
        -------
        int
            0 if there are no holes, otherwise the largest N such that rotating
            the holes by 2 pi / N maps them onto themselves (1 if none).  This
            is the symmetry a mesh can have: point masses and thickness do not
            shape the mesh.
        """
        holes = self.all_holes()
        if not holes:
            return 0
        feats = [(h.x, h.y, (0, h.radius)) for h in holes]
        return _rotational_order(feats, (), self.disc.outer_radius)

    def symmetry_order(self) -> int:
        """N-fold rotational symmetry of the whole geometry.

        Returns
        -------
        int
            0 for a fully axisymmetric disc (no holes, point masses or thickness
            harmonics); otherwise the largest N >= 1 such that a rotation by
            2 pi / N maps holes, point masses and thickness onto themselves
            (1 if there is no symmetry).
        """
        if self.is_axisymmetric:
            return 0
        feats = [(h.x, h.y, (0, h.radius)) for h in self.all_holes()]
        feats += [(p.x, p.y, (1, p.mass)) for p in self.point_masses]
        return _rotational_order(feats, _active_orders(self.thickness_harmonics), self.disc.outer_radius)

    def with_(self, **changes: object) -> "DiscGeometry":
        """Copy with fields replaced (validated again)."""
        return replace(self, **changes)


def _active_orders(harmonics: tuple[ThicknessHarmonic, ...]) -> tuple[int, ...]:
    """Orders whose combined complex amplitude is non-zero."""
    combined: dict[int, complex] = {}
    for t in harmonics:
        combined[t.order] = combined.get(t.order, 0j) + t.amplitude * complex(
            math.cos(t.order * t.phase), -math.sin(t.order * t.phase)
        )
    return tuple(sorted(k for k, c in combined.items() if abs(c) > 1e-15))


def _rotational_order(
    features: list[tuple[float, float, tuple[int, float]]], orders: tuple[int, ...], scale: float
) -> int:
    """Largest N with features and thickness orders invariant under rotation by 2 pi / N."""
    if not features:
        if not orders:
            return 0
        return math.gcd(*orders)
    n_max = len(features)
    tol = SYMMETRY_TOLERANCE * scale
    xy = np.array([[f[0], f[1]] for f in features])
    keys = [f[2] for f in features]
    for n in range(n_max, 1, -1):
        if n_max % n or any(k % n for k in orders):
            continue
        c, s = math.cos(2 * math.pi / n), math.sin(2 * math.pi / n)
        rot = xy @ np.array([[c, s], [-s, c]])
        ok = True
        for i in range(len(features)):
            d = np.hypot(xy[:, 0] - rot[i, 0], xy[:, 1] - rot[i, 1])
            match = [
                j
                for j in np.nonzero(d < tol)[0]
                if keys[j][0] == keys[i][0] and abs(keys[j][1] - keys[i][1]) <= 1e-9 * abs(keys[i][1])
            ]
            if not match:
                ok = False
                break
        if ok:
            return n
    return 1
