"""Physical parameters as frozen, validated data.

All quantities are SI: metres, pascals, kg/m^3, N/m^3, rad, rad/s.  Angles are
stored in radians; user-facing layers (CLI, TOML files) take degrees and convert
through the registry (:mod:`discsqueal.quantities`).  Split ``eps`` is in percent.

The paper's Table 1 (Seo & Kang, Lubricants 2025, 13, 69) is the preset
:func:`seo_kang_2025`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal

from .errors import ParameterError, check_choice, check_positive, check_range
from .quantities import QUANTITIES

EdgeCondition = Literal["clamped", "simply_supported", "free"]
EDGE_CONDITIONS: tuple[str, ...] = ("clamped", "simply_supported", "free")
#: Plate theories of the disc's bending modes (``[disc] plate_theory``): Kirchhoff (the
#: paper's) or Reissner-Mindlin (shear deformation and rotary inertia, docs/thick_plates.md).
PLATE_THEORIES = ("kirchhoff", "mindlin")


@dataclass(frozen=True)
class Material:
    """Isotropic linear elastic material.

    Parameters
    ----------
    youngs_modulus
        Young's modulus E in Pa.
    density
        Density rho in kg/m^3.
    poisson_ratio
        Poisson's ratio nu, in (-1, 0.5).
    name
        Optional label.
    """

    youngs_modulus: float
    density: float
    poisson_ratio: float
    name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "youngs_modulus", check_positive("material.youngs_modulus", self.youngs_modulus, "Pa"))
        object.__setattr__(self, "density", check_positive("material.density", self.density, "kg/m^3"))
        object.__setattr__(
            self,
            "poisson_ratio",
            check_range("material.poisson_ratio", self.poisson_ratio, -1.0, 0.5, lo_open=True, hi_open=True),
        )


@dataclass(frozen=True)
class AnnularDisc:
    """Annular Kirchhoff plate ``inner_radius <= r <= outer_radius``.

    Parameters
    ----------
    inner_radius, outer_radius
        a and b in m, ``0 < a < b``.
    thickness
        h in m, thin compared with the radii (``h < b - a``).
    material
        :class:`Material`.
    inner_edge, outer_edge
        Edge conditions: ``"clamped"``, ``"simply_supported"`` or ``"free"``.
        The paper's disc is clamped at the hub (inner) and free outside.
    """

    inner_radius: float
    outer_radius: float
    thickness: float
    material: Material
    inner_edge: EdgeCondition = "clamped"
    outer_edge: EdgeCondition = "free"

    def __post_init__(self) -> None:
        a = check_positive("disc.inner_radius", self.inner_radius, "m")
        b = check_positive("disc.outer_radius", self.outer_radius, "m")
        if not a < b:
            raise ParameterError("disc.inner_radius", a, "m", f"(0, {b:.6g})", "must be below disc.outer_radius")
        h = check_positive("disc.thickness", self.thickness, "m")
        if not h < b - a:
            raise ParameterError("disc.thickness", h, "m", f"(0, {b - a:.6g})", "a plate thinner than its radial width")
        if not isinstance(self.material, Material):
            raise ParameterError("disc.material", self.material, "", "a Material instance")
        check_choice("disc.inner_edge", self.inner_edge, EDGE_CONDITIONS)
        check_choice("disc.outer_edge", self.outer_edge, EDGE_CONDITIONS)
        if self.inner_edge == "free" and self.outer_edge == "free":
            pass  # free-free is allowed: rigid-body modes then have zero frequency
        object.__setattr__(self, "inner_radius", a)
        object.__setattr__(self, "outer_radius", b)
        object.__setattr__(self, "thickness", h)

    @property
    def flexural_rigidity(self) -> float:
        """D = E h^3 / (12 (1 - nu^2)) in N m."""
        m = self.material
        return m.youngs_modulus * self.thickness**3 / (12.0 * (1.0 - m.poisson_ratio**2))

    @property
    def mass_per_area(self) -> float:
        """rho h in kg/m^2."""
        return self.material.density * self.thickness

    def with_(self, **changes: object) -> "AnnularDisc":
        return replace(self, **changes)


@dataclass(frozen=True)
class Contact:
    r"""Annular-sector pad contact on both faces of the disc, fixed in space.

    Parameters
    ----------
    inner_radius, outer_radius
        r_i and r_o of the contact sector in m.
    angle
        Contact (span) angle theta_c in rad, in (0, 2 pi).
    stiffness
        Contact stiffness k_c per unit area in N/m^3 (pressure per deflection).
    pre_stress
        Steady contact pressure p_o in Pa.
    friction
        Coulomb friction coefficient mu, >= 0.
    center
        Angular position of the sector's centre line in rad (fixed frame).
    friction_velocity_slope
        :math:`d\mu/dv` in s/m: the friction coefficient is
        :math:`\mu + (d\mu/dv)\,\delta v_s` with :math:`\delta v_s` the variation
        of the sliding speed (default 0: Coulomb friction; negative slopes destabilise).
    pressure_tangential_slope, pressure_radial_slope
        Linear contact-pressure profile :math:`g = c\,(1 + s_t\xi_t + s_r\xi_r)`,
        :math:`\xi_t` from -1 at the leading edge to +1 at the trailing edge,
        :math:`\xi_r` from -1 at ``inner_radius`` to +1 at ``outer_radius``,
        :math:`c` keeping the mean 1; it weights the contact stiffness and the
        pre-stress alike (:mod:`discsqueal.reduced.pressure`).  Default 0, 0: uniform.
    """

    inner_radius: float
    outer_radius: float
    angle: float
    stiffness: float
    pre_stress: float
    friction: float
    center: float = 0.0
    friction_velocity_slope: float = 0.0
    pressure_tangential_slope: float = 0.0
    pressure_radial_slope: float = 0.0

    def __post_init__(self) -> None:
        for name in ("friction_velocity_slope", "pressure_tangential_slope", "pressure_radial_slope"):
            object.__setattr__(self, name, QUANTITIES[name].check_si(getattr(self, name)))
        st, sr = self.pressure_tangential_slope, self.pressure_radial_slope
        if abs(st) + abs(sr) > 1.0 + 1e-12:
            raise ParameterError("contact.pressure_radial_slope", sr, "", f"[{abs(st) - 1:.6g}, {1 - abs(st):.6g}]",
                                 f"|pressure_tangential_slope| + |pressure_radial_slope| <= 1 keeps the pressure >= 0 "
                                 f"(pressure_tangential_slope = {st:g})")
        ri = QUANTITIES["contact_inner_radius"].check_si(self.inner_radius)
        ro = QUANTITIES["contact_outer_radius"].check_si(self.outer_radius)
        if not ri < ro:
            raise ParameterError("contact.inner_radius", ri * 1e3, "mm", f"(0, {ro * 1e3:.6g})", "must be below contact.outer_radius")
        object.__setattr__(self, "inner_radius", ri)
        object.__setattr__(self, "outer_radius", ro)
        for name in ("angle", "stiffness", "pre_stress", "friction", "center"):
            object.__setattr__(self, name, QUANTITIES[name].check_si(getattr(self, name)))

    @classmethod
    def from_degrees(cls, *, angle_deg: float, center_deg: float = 0.0, **kw: float) -> "Contact":
        """Build with angles in degrees (the unit users think in)."""
        a = QUANTITIES["angle"].check(angle_deg, "contact.angle_deg")
        c = QUANTITIES["center"].check(center_deg, "contact.center_deg")
        return cls(angle=QUANTITIES["angle"].to_si(a), center=QUANTITIES["center"].to_si(c), **kw)

    @property
    def angle_deg(self) -> float:
        return math.degrees(self.angle)

    @property
    def area(self) -> float:
        """Area of one face of the contact in m^2."""
        return contact_area(self.inner_radius, self.outer_radius, self.angle)

    @property
    def uniform_pressure(self) -> bool:
        """True for the uniform pressure profile (both slopes zero)."""
        return self.pressure_tangential_slope == 0.0 and self.pressure_radial_slope == 0.0

    @property
    def pad_stiffness(self) -> float:
        """The contact stiffness as the pad's normal stiffness per face, :math:`k_c A` in N/m."""
        return self.stiffness * self.area

    def with_(self, **changes: object) -> "Contact":
        return replace(self, **changes)


@dataclass(frozen=True)
class Pad:
    r"""The pad and its backplate as a rigid body on a mount to the caliper (one pad per face).

    The two pads (one on each face of the disc) are identical and move
    symmetrically: the disc's bending pushes both the same way, and the
    antisymmetric motion (pads moving apart) is not driven by it, so it is left
    out.  Each pad has three degrees of freedom: the normal translation
    :math:`z` and the slopes :math:`arphi_t` (pitch, rotation about the radial
    axis) and :math:`arphi_r` (roll, rotation about the tangential axis) of
    its face, about the centroid of the contact sector; its face moves by
    :math:`w_p = z + arphi_t x + arphi_r y` (x tangential, y radial).  In-plane
    the pad is held by the caliper.  See :mod:`discsqueal.reduced.pad`.

    Parameters
    ----------
    mass
        m in kg, per pad.
    stiffness
        Normal stiffness of the mount to the caliper in N/m, per pad.
    damping_ratio
        Damping ratio of each pad DOF on its mount (default 0.05, a lossy
        friction material); the damping is :math:`2\zeta\sqrt{k\,m}` per DOF.
    pitch_inertia, roll_inertia
        Rotary inertias about the centroid in kg m^2 (default: a uniform plate
        of the contact sector's shape, :math:`m\int x^2 dA/A`, :math:`m\int y^2 dA/A`).
    pitch_stiffness, roll_stiffness
        Rotational mount stiffnesses in N m/rad (default: ``stiffness``
        spread uniformly over the sector, :math:`k\int x^2dA/A`, :math:`k\int y^2 dA/A`).
    """

    mass: float
    stiffness: float
    damping_ratio: float = 0.05
    pitch_inertia: float | None = None
    roll_inertia: float | None = None
    pitch_stiffness: float | None = None
    roll_stiffness: float | None = None

    def __post_init__(self) -> None:
        for name in ("mass", "stiffness", "damping_ratio", "pitch_inertia", "roll_inertia", "pitch_stiffness",
                     "roll_stiffness"):
            v = getattr(self, name)
            if v is None:
                continue
            q = QUANTITIES["pad_mount_stiffness" if name == "stiffness" else "pad_" + name]
            object.__setattr__(self, name, q.check_si(v, "pad." + name))

    def with_(self, **changes: object) -> "Pad":
        return replace(self, **changes)


@dataclass(frozen=True)
class Operation:
    """Operating condition.

    Parameters
    ----------
    speed
        Disc rotation speed Omega in rad/s, > 0 (the moving-mode model divides by it).
    """

    speed: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed", QUANTITIES["speed"].check_si(self.speed))

    @property
    def revolution_period(self) -> float:
        """2 pi / Omega in s."""
        return 2 * math.pi / self.speed


@dataclass(frozen=True)
class ModalDamping:
    r"""Structural damping of the disc modes (material and joints), modal.

    .. math::

        c_i = 2\zeta\,\omega_i + \alpha + \beta\,\omega_i^2

    added to the diagonal of the modal damping matrix: a ratio ``ratio``
    (:math:`\zeta`) for every mode, a Rayleigh pair (:math:`C = \alpha M +
    \beta K`), or both.  Measured modal damping ratios of grey cast-iron
    brake discs lie around 1e-4 to 1e-3; the paper's model has none
    (:data:`NO_DAMPING`).

    Parameters
    ----------
    ratio
        :math:`\zeta`, in [0, 0.1].
    alpha
        Mass-proportional Rayleigh coefficient in 1/s, >= 0.
    beta
        Stiffness-proportional Rayleigh coefficient in s, >= 0.
    """

    ratio: float = 0.0
    alpha: float = 0.0
    beta: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "ratio", QUANTITIES["damping_ratio"].check_si(self.ratio, "damping.ratio"))
        object.__setattr__(self, "alpha", QUANTITIES["rayleigh_alpha"].check_si(self.alpha, "damping.rayleigh_alpha"))
        object.__setattr__(self, "beta", QUANTITIES["rayleigh_beta"].check_si(self.beta, "damping.rayleigh_beta"))

    def modal(self, omegas: object) -> object:
        """Diagonal modal damping :math:`c_i` in 1/s for natural frequencies ``omegas`` (rad/s, any shape)."""
        import numpy as np

        w = np.asarray(omegas, float)
        return 2.0 * self.ratio * w + self.alpha + self.beta * w * w

    @property
    def is_zero(self) -> bool:
        return self.ratio == 0.0 and self.alpha == 0.0 and self.beta == 0.0


#: The paper's undamped disc.
NO_DAMPING = ModalDamping()

#: The default of ``discsqueal analyse``: a modal damping ratio of 2e-4, at the low end of
#: measured grey cast-iron brake discs (1e-4 .. 1e-3), so that marginal cases are not
#: decided by a disc without any damping.
DEFAULT_DAMPING = ModalDamping(ratio=2e-4)


def contact_area(inner_radius: float, outer_radius: float, angle: float) -> float:
    """Area of one face of the annular-sector contact in m^2: :math:`\theta_c (r_o^2 - r_i^2)/2`."""
    return 0.5 * angle * (outer_radius**2 - inner_radius**2)


@dataclass(frozen=True)
class BrakeSystem:
    """Disc, pad contact and operating condition, checked against each other.

    ``pad`` is the pad as a rigid body on its mount (:class:`Pad`); None (default)
    is the grounded massless pad: the contact layer ends on rigid ground.
    """

    disc: AnnularDisc
    contact: Contact
    operation: Operation
    name: str = field(default="")
    pad: Pad | None = None

    def __post_init__(self) -> None:
        a, b = self.disc.inner_radius, self.disc.outer_radius
        c = self.contact
        if c.inner_radius < a * (1 - 1e-12) or c.inner_radius >= b:
            raise ParameterError("contact.inner_radius", c.inner_radius, "m", f"[{a:.6g}, {b:.6g})", "the contact must lie on the disc")
        if c.outer_radius > b * (1 + 1e-12):
            raise ParameterError("contact.outer_radius", c.outer_radius, "m", f"({c.inner_radius:.6g}, {b:.6g}]", "the contact must lie on the disc")

    def with_(self, **changes: object) -> "BrakeSystem":
        return replace(self, **changes)

    def with_contact(self, **changes: object) -> "BrakeSystem":
        return replace(self, contact=replace(self.contact, **changes))


#: Braking pressure printed in the paper's Table 1 (8 bar).  The paper uses it
#: as the contact pre-stress p_o; no pad/piston area ratio is given.
PAPER_BRAKING_PRESSURE = 8e5


def seo_kang_material() -> Material:
    """Table 1 material: E = 88.9 GPa, rho = 7150 kg/m^3, nu = 0.285 (grey cast iron)."""
    return Material(youngs_modulus=88.9e9, density=7150.0, poisson_ratio=0.285, name="grey cast iron (Seo & Kang 2025)")


def seo_kang_disc() -> AnnularDisc:
    """Table 1 disc: a = 30 mm, b = 150 mm, h = 28 mm, clamped inside, free outside."""
    return AnnularDisc(inner_radius=0.030, outer_radius=0.150, thickness=0.028, material=seo_kang_material())


def seo_kang_2025(**contact_changes: float) -> BrakeSystem:
    """The paper's Table 1 as a :class:`BrakeSystem`.

    r_i = 90 mm, r_o = 150 mm, theta_c = 40 deg, k_c = 0.35e11 N/m^3,
    p_o = 8 bar = 0.8 MPa (taken as contact pre-stress), Omega = 3 rad/s.
    The friction coefficient is not in Table 1; the preset uses mu = 0.5, the
    value of the paper's Figs. 5 and 6.  Keyword arguments override contact
    fields (SI units).
    """
    contact = Contact.from_degrees(
        inner_radius=0.090,
        outer_radius=0.150,
        angle_deg=40.0,
        stiffness=0.35e11,
        pre_stress=PAPER_BRAKING_PRESSURE,
        friction=0.5,
    )
    if contact_changes:
        contact = replace(contact, **contact_changes)
    return BrakeSystem(disc=seo_kang_disc(), contact=contact, operation=Operation(speed=3.0), name="seo-kang-2025")


PRESETS = {"seo-kang-2025": seo_kang_2025}


def preset(name: str) -> BrakeSystem:
    """Look up a named preset (``discsqueal.parameters.PRESETS``)."""
    check_choice("preset", name, tuple(PRESETS))
    return PRESETS[name]()
