"""The parameter registry: one row per user-facing quantity.

Every place a person names a quantity (CLI flags, TOML keys of disc,
conditions and study files, map axes, study sweeps and tolerances, plot
labels, error messages) looks it up here, so that a quantity has one name,
one unit conversion and one valid range.

A :class:`Quantity` knows

- ``name``: the canonical name (``"friction"``, ``"angle"``), used for map
  axes and in Python;
- ``field``: the dataclass field it sets (``"contact.friction"``);
- ``unit``: the user's (display) unit, in which files and flags are written,
  and ``si_unit``; conversions go through the exact decimal helpers of
  :data:`UNITS` (``30`` mm is exactly ``0.03`` m, degrees use a 50-digit pi);
- ``key``: the file key with its unit (``"angle_deg"``);
- ``flags``: the CLI flags (first one shown in help);
- the valid range in display units, checked by :meth:`Quantity.check`, which
  raises :class:`~discsqueal.errors.ParameterError` naming the parameter as
  the user wrote it, the value in the user's unit and the range.

Internally everything is SI (:mod:`discsqueal.parameters`); display units are
converted once, at the edge, with :meth:`Quantity.to_si` /
:meth:`Quantity.from_si`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from decimal import Context, Decimal
from typing import Any, Callable

import numpy as np

from .errors import ParameterError, as_float

__all__ = ["QUANTITIES", "Quantity", "UNITS", "Unit", "by_key", "mode_label", "mode_title", "quantity"]

_PI = Decimal("3.14159265358979323846264338327950288419716939937510")
_CTX = Context(prec=50)


def _exact_mm(v: Any) -> float:
    # exact decimal shift, then one rounding: "30" -> 0.03, the same as typing 0.03
    return float(Decimal(v).scaleb(-3))


def _exact_deg(v: Any) -> float:
    # correctly rounded deg -> rad (50-digit pi): disc files round-trip exactly
    return float(_CTX.divide(_CTX.multiply(Decimal(v), _PI), 180))


@dataclass(frozen=True)
class Unit:
    """A display unit: ``SI value = factor * display value``.

    ``exact`` (optional) converts a decimal file value (``int`` or
    :class:`~decimal.Decimal`) with one rounding, so that ``30`` mm reads as
    exactly the float ``0.03``.
    """

    name: str
    si: str
    factor: float = 1.0
    exact: Callable[[Any], float] | None = None

    def to_si(self, value: Any) -> Any:
        if self.exact is not None and isinstance(value, (int, Decimal)) and not isinstance(value, bool):
            return self.exact(value)
        if isinstance(value, (np.ndarray, list, tuple)):
            return np.asarray(value, float) * self.factor
        return float(value) * self.factor if self.factor != 1.0 else float(value)

    def from_si(self, value: Any) -> Any:
        if isinstance(value, (np.ndarray, list, tuple)):
            return np.asarray(value, float) / self.factor
        return float(value) / self.factor if self.factor != 1.0 else float(value)


UNITS: dict[str, Unit] = {u.name: u for u in (
    Unit("", ""),
    Unit("mm", "m", 1e-3, _exact_mm),
    Unit("g", "kg", 1e-3, _exact_mm),
    Unit("deg", "rad", math.pi / 180.0, _exact_deg),
    Unit("%", "%"),
    Unit("Pa", "Pa"),
    Unit("MPa", "Pa", 1e6),
    Unit("bar", "Pa", 1e5),
    Unit("N/m^3", "N/m^3"),
    Unit("N/m", "N/m"),
    Unit("rad/s", "rad/s"),
    Unit("rpm", "rad/s", math.pi / 30.0),
    Unit("Hz", "Hz"),
    Unit("s", "s"),
    Unit("kg", "kg"),
    Unit("mm^2", "m^2", 1e-6),
    Unit("1/s", "1/s"),
    Unit("s/m", "s/m"),
    Unit("kg m^2", "kg m^2"),
    Unit("N m/rad", "N m/rad"),
)}

#: Key suffix per display unit (units are in the key names of every file).
KEY_SUFFIX = {"": "", "mm": "_mm", "g": "_g", "deg": "_deg", "%": "_percent", "Pa": "_Pa", "MPa": "_MPa", "bar": "_bar",
              "N/m^3": "_N_per_m3",
              "N/m": "_N_per_m", "rad/s": "_rad_s", "rpm": "_rpm", "Hz": "_hz", "s": "_s", "kg": "_kg",
              "mm^2": "_mm2", "1/s": "_per_s", "s/m": "_s_per_m", "kg m^2": "_kg_m2", "N m/rad": "_N_m_per_rad"}


@dataclass(frozen=True)
class Quantity:
    """One user-facing quantity (see the module docstring).

    Parameters
    ----------
    name
        Canonical name.
    field
        Dotted dataclass field it sets (``"contact.angle"``), or ``""``.
    unit
        Display unit (key of :data:`UNITS`).
    lo, hi
        Valid range in the display unit (``None``: unbounded on that side).
    lo_open, hi_open
        Whether the range ends are excluded.
    symbol
        Mathematical symbol (plot labels, help texts).
    description
        Words for help texts and labels.
    flags
        CLI flags, the first one canonical.
    key
        File key; default ``name`` + the unit suffix of :data:`KEY_SUFFIX`.
    why
        Reason for the range, appended to error messages.
    """

    name: str
    field: str
    unit: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    symbol: str = ""
    description: str = ""
    flags: tuple[str, ...] = ()
    key: str = ""
    why: str = ""
    plausible_hi: float | None = None
    plausible_why: str = ""

    def __post_init__(self) -> None:
        if self.unit not in UNITS:
            raise ValueError(f"unknown unit {self.unit!r} of quantity {self.name!r}")
        if not self.key:
            object.__setattr__(self, "key", self.name + KEY_SUFFIX[self.unit])

    # -- units --------------------------------------------------------------
    @property
    def si_unit(self) -> str:
        return UNITS[self.unit].si

    def to_si(self, value: Any) -> float:
        """Display unit -> SI (exact decimal conversion for file values)."""
        return UNITS[self.unit].to_si(value)

    def from_si(self, value: Any) -> Any:
        """SI -> display unit (arrays allowed)."""
        return UNITS[self.unit].from_si(value)

    # -- ranges --------------------------------------------------------------
    @property
    def valid(self) -> str:
        """The valid range in words, e.g. ``"(0, 360)"`` or ``">= 0"``."""
        def f(x: float) -> str:
            return f"{x:.6g}"

        if self.lo is not None and self.hi is not None:
            return f"{'(' if self.lo_open else '['}{f(self.lo)}, {f(self.hi)}{')' if self.hi_open else ']'}"
        if self.lo is not None:
            return f"{'>' if self.lo_open else '>='} {f(self.lo)}"
        if self.hi is not None:
            return f"{'<' if self.hi_open else '<='} {f(self.hi)}"
        return "a finite number"

    def contains(self, value: float | np.ndarray) -> np.ndarray:
        """Element-wise: finite and inside the range (display units)."""
        x = np.asarray(value, float)
        ok = np.isfinite(x)
        with np.errstate(invalid="ignore"):
            if self.lo is not None:
                ok &= (x > self.lo) if self.lo_open else (x >= self.lo)
            if self.hi is not None:
                ok &= (x < self.hi) if self.hi_open else (x <= self.hi)
        return ok

    def warn_implausible(self, value: Any, name: str | None = None) -> None:
        """A :class:`~discsqueal.errors.PlausibilityWarning` where a valid value (display unit) lies above
        :attr:`plausible_hi` (the user's edge: CLI flags, map axes, file keys; computed as given)."""
        if self.plausible_hi is None:
            return
        x = np.asarray(value, float)
        if np.any(x > self.plausible_hi):
            import warnings

            from .errors import PlausibilityWarning

            u = f" {self.unit}" if self.unit else ""
            worst = float(np.max(x))
            warnings.warn(f"{name or self.key} = {worst:.6g}{u} is above {self.plausible_hi:.6g}{u}, "
                          f"{self.plausible_why}; computed as given", PlausibilityWarning, stacklevel=2)

    def check(self, value: Any, name: str | None = None) -> float:
        """``value`` (display unit) as a float, or :class:`ParameterError` naming ``name`` (default: the key)."""
        label = name or self.key
        x = as_float(label, value, self.unit)
        if not bool(self.contains(x)):
            raise ParameterError(label, x, self.unit, self.valid, self.why)
        return x

    def check_all(self, values: Any, name: str | None = None) -> np.ndarray:
        """Every element of ``values`` (display units) checked; the first bad one is named."""
        label = name or self.key
        try:
            x = np.asarray(values, float)
        except (TypeError, ValueError):
            raise ParameterError(label, values, self.unit, "numbers") from None
        ok = self.contains(x)
        if not np.all(ok):
            bad = x[~ok].ravel()[0] if x.ndim else float(x)
            raise ParameterError(label, float(bad), self.unit, self.valid, self.why)
        return x

    def check_si(self, value: Any, name: str | None = None) -> float:
        """An SI value checked against the range (message in the display unit)."""
        label = name or self.field or self.name
        x = as_float(label, value, self.si_unit)
        disp = self.from_si(x)
        if not bool(self.contains(disp)):
            raise ParameterError(label, disp, self.unit, self.valid, self.why)
        return x

    def check_all_si(self, values: Any, name: str | None = None) -> np.ndarray:
        """Every element of SI ``values`` checked (message in the display unit)."""
        label = name or self.field or self.name
        x = np.asarray(values, float)
        disp = np.asarray(self.from_si(x), float)
        ok = self.contains(disp)
        if not np.all(ok):
            bad = disp[~ok].ravel()[0] if disp.ndim else float(disp)
            raise ParameterError(label, float(bad), self.unit, self.valid, self.why)
        return x

    # -- words ----------------------------------------------------------------
    @property
    def label(self) -> str:
        """Plot/axis label: description, symbol and unit, e.g. ``"contact angle θ_c [deg]"``."""
        sym = f" ${self.symbol}$" if self.symbol else ""
        unit = f" [{self.unit}]" if self.unit else ""
        return f"{self.description}{sym}{unit}"

    @property
    def flag(self) -> str:
        return self.flags[0] if self.flags else "--" + self.name.replace("_", "-")


_Q = Quantity
QUANTITIES: dict[str, Quantity] = {q.name: q for q in (
    # contact (the pad), fixed in space
    _Q("friction", "contact.friction", "", 0.0, 10.0, symbol=r"\mu", description="friction coefficient",
       flags=("--friction", "--mu"), why="Coulomb friction coefficient", plausible_hi=2.0,
       plausible_why="far beyond brake pads (0.3-0.6; the paper's maps end at 1): a typo for a tenth of it?"),
    _Q("angle", "contact.angle", "deg", 0.0, 360.0, True, True, symbol=r"\theta_c", description="contact angle",
       flags=("--angle-deg",)),
    _Q("center", "contact.center", "deg", -360.0, 360.0, symbol=r"\theta_0", description="pad centre angle",
       flags=("--center-deg",)),
    _Q("stiffness", "contact.stiffness", "N/m^3", 0.0, 1e14, symbol="k_c", description="contact stiffness",
       flags=("--stiffness", "--kc"), key="stiffness_N_per_m3",
       why="stiffer than a 2 mm steel layer the pad is rigid: the Floquet exponent is not resolved (from 1e13 at 720 steps)"),
    _Q("pre_stress", "contact.pre_stress", "Pa", 0.0, symbol="p_o", description="contact pre-stress",
       flags=("--pre-stress", "--po")),
    _Q("contact_inner_radius", "contact.inner_radius", "mm", 0.0, lo_open=True, symbol="r_i",
       description="contact inner radius", flags=("--contact-inner-mm",), key="inner_radius_mm"),
    _Q("contact_outer_radius", "contact.outer_radius", "mm", 0.0, lo_open=True, symbol="r_o",
       description="contact outer radius", flags=("--contact-outer-mm",), key="outer_radius_mm"),
    _Q("pad_stiffness", "contact.stiffness", "N/m", 0.0, 1e12, symbol="k_p", description="pad normal stiffness per face",
       flags=("--pad-stiffness",), key="pad_stiffness_N_per_m",
       why="converted to the contact stiffness k_c = k_p / A with the contact area A of one face"),
    _Q("braking_pressure", "contact.pre_stress", "Pa", 0.0, symbol="p_b", description="braking (line) pressure",
       flags=("--braking-pressure",), why="converted to the contact pre-stress p_o = p_b A_piston / A_pad"),
    _Q("piston_area_ratio", "", "", 0.0, 100.0, lo_open=True, symbol="A_piston/A_pad",
       description="piston to pad area ratio", flags=("--piston-area-ratio",)),
    # the friction law and the pressure profile over the pad (docs/pad_and_mechanisms.md)
    _Q("friction_velocity_slope", "contact.friction_velocity_slope", "s/m", -10.0, 10.0, symbol=r"d\mu/dv",
       description="friction-velocity slope", flags=("--friction-velocity-slope",),
       why="mu = mu_0 + (dmu/dv) x (sliding-speed variation); negative slopes destabilise"),
    _Q("pressure_tangential_slope", "contact.pressure_tangential_slope", "", -1.0, 1.0, symbol="s_t",
       description="contact pressure slope, leading (-1) to trailing (+1) edge",
       why="pressure profile 1 + s_t xi_t + s_r xi_r (mean 1) must stay >= 0: |s_t| + |s_r| <= 1"),
    _Q("pressure_radial_slope", "contact.pressure_radial_slope", "", -1.0, 1.0, symbol="s_r",
       description="contact pressure slope, inner (-1) to outer (+1) radius",
       why="pressure profile 1 + s_t xi_t + s_r xi_r (mean 1) must stay >= 0: |s_t| + |s_r| <= 1"),
    # the pad as a rigid body on its mount (one pad per face, [pad] section)
    _Q("pad_mass", "pad.mass", "kg", 0.0, lo_open=True, symbol="m_p", description="pad mass (pad and backplate, per face)",
       key="mass_kg"),
    _Q("pad_mount_stiffness", "pad.stiffness", "N/m", 0.0, lo_open=True, symbol="k_m",
       description="normal stiffness of the pad mount to the caliper (per pad)", key="stiffness_N_per_m"),
    _Q("pad_damping_ratio", "pad.damping_ratio", "", 0.0, 1.0, symbol=r"\zeta_p",
       description="damping ratio of the pad on its mount", key="damping_ratio"),
    _Q("pad_pitch_inertia", "pad.pitch_inertia", "kg m^2", 0.0, lo_open=True, symbol="I_t",
       description="pad rotary inertia about the radial axis (pitch)", key="pitch_inertia_kg_m2"),
    _Q("pad_roll_inertia", "pad.roll_inertia", "kg m^2", 0.0, lo_open=True, symbol="I_r",
       description="pad rotary inertia about the tangential axis (roll)", key="roll_inertia_kg_m2"),
    _Q("pad_pitch_stiffness", "pad.pitch_stiffness", "N m/rad", 0.0, lo_open=True, symbol="k_t",
       description="rotational stiffness of the pad mount about the radial axis", key="pitch_stiffness_N_m_per_rad"),
    _Q("pad_roll_stiffness", "pad.roll_stiffness", "N m/rad", 0.0, lo_open=True, symbol="k_r",
       description="rotational stiffness of the pad mount about the tangential axis", key="roll_stiffness_N_m_per_rad"),
    # operation
    # issue 14: below about 0.1 rad/s the model's 1/speed terms dominate and the Floquet exponent over one
    # revolution is not resolved (n = 4 doublet, 720 steps: unresolved at 0.03 rad/s, -inf at 0.001, overflow at 1e-300)
    _Q("speed", "operation.speed", "rad/s", 0.1, symbol=r"\Omega", description="rotation speed",
       flags=("--speed",), why="the moving-mode model divides by the speed: below 0.1 rad/s its Floquet exponent is not resolved"),
    _Q("speed_rpm", "operation.speed", "rpm", 1.0, symbol=r"\Omega", description="rotation speed",
       flags=("--speed-rpm",), key="speed_rpm",
       why="the moving-mode model divides by the speed: below 0.1 rad/s its Floquet exponent is not resolved"),
    # damping of the disc modes
    _Q("damping_ratio", "damping.ratio", "", 0.0, 0.1, symbol=r"\zeta", description="modal damping ratio of the disc",
       flags=("--damping-ratio",), key="ratio"),
    _Q("rayleigh_alpha", "damping.alpha", "1/s", 0.0, symbol=r"\alpha", description="Rayleigh mass coefficient",
       flags=("--rayleigh-alpha",), key="rayleigh_alpha_per_s"),
    _Q("rayleigh_beta", "damping.beta", "s", 0.0, symbol=r"\beta", description="Rayleigh stiffness coefficient",
       flags=("--rayleigh-beta",), key="rayleigh_beta_s"),
    # the doublet
    _Q("split", "split_percent", "%", -100.0, 100.0, True, True, symbol=r"\varepsilon_n",
       description="frequency split", flags=("--split",)),
    # analysis settings
    _Q("friction_max", "analysis.friction_max", "", 0.0, 10.0, lo_open=True, symbol=r"\mu_{max}",
       description="upper end of the critical-friction search", flags=("--friction-max",)),
    _Q("steps", "floquet.steps", "", 1, 10**7, description="Floquet steps per revolution", flags=("--steps",)),
    _Q("tolerance", "analysis.tolerance", "", 1e-4, 0.5, description="convergence tolerance of the mode-count ladder",
       flags=("--tolerance",), why="relative change of the critical friction over the last two rungs"),
)}

#: Quantities of the doublet model that a map axis, a sweep or a tolerance can vary.
VARIABLE = ("split", "friction", "angle", "center", "stiffness", "pre_stress", "speed")


def quantity(name: str) -> Quantity:
    """The registry row of ``name`` (canonical name or file key)."""
    if name in QUANTITIES:
        return QUANTITIES[name]
    q = by_key(name)
    if q is None:
        raise ParameterError("quantity", name, "", "one of " + ", ".join(QUANTITIES))
    return q


def by_key(key: str) -> Quantity | None:
    """The row whose file key is ``key`` (``"angle_deg"``), or None."""
    for q in QUANTITIES.values():
        if q.key == key:
            return q
    return None


def mode_label(n: int, m: int) -> str:
    """The one label of a mode family in data (groups, JSON keys): ``"n=4,m=0"`` (n first)."""
    return f"n={int(n)},m={int(m)}"


def mode_title(n: int, m: int) -> str:
    """The same for a person to read (tables, figures): ``"n = 4, m = 0"``."""
    return f"n = {int(n)}, m = {int(m)}"


#: Every printed quantity in words, once: the CLI prints the entries its output uses, the HTML report all of them.
GLOSSARY: dict[str, str] = {
    "Floquet exponent": "the largest growth rate of a vibration over one revolution, in 1/s (ln of the spectral "
                        "radius divided by the period): > 0 grows (squeal), < 0 decays",
    "spectral radius": "the largest modulus |Λ| of the Floquet multipliers (the growth of a vibration over one "
                       "revolution, > 1 unstable); what is printed is its log per second, the Floquet exponent",
    "damping ratio": "the Floquet exponent as the equivalent modal damping ratio -exponent / ω (negative: growing)",
    "split": "the relative frequency gap of a doublet, (f_high - f_low) / f_low in %, from holes, masses and "
             "thickness variation",
    "numerical floor": "splits below 1e-5 % are mesh noise of a symmetric doublet, not real splits",
    "verdict": "stable / marginal / unstable from the exponent against its error: marginal = within its "
               "error estimate (or round-off) of zero, neither verdict can be trusted",
    "critical friction": "the smallest friction coefficient at which a Floquet mode grows; 'none up to X' (or '-') "
                         "= stable at every friction up to the search limit X",
    "N-mode model": "the reduced model with all FE modes below a cutoff (the lowest modes included): the verdict; "
                    "the 2x2 model of each doublet alone is the paper's model, shown as explanation",
    "mode-count ladder": "the N-mode model with more and more modes (cutoffs 1, 1.5, 2, ... x the top of the band) "
                         "until the critical friction changes by less than the tolerance over two rungs",
    "CEA": "frozen complex eigenvalue analysis: the largest real part over 64 frozen rotor angles; it ignores "
           "the rotation and can be wrong both ways",
    "purity": "the fraction of a mode shape's energy in its identified nodal-diameter count n (1 = clean)",
    "MAC": "modal assurance criterion of a mode against its analytic (Bessel) counterpart: 1 = the same shape",
    "mesh error": "1.5 |x_h - x_2h| / 3 from one solve with every boundary edge count halved",
    "P(unstable)": "the fraction of samples with a positive Floquet exponent, with its confidence interval",
    "Spearman ρ": "rank correlation of a sampled input with the Floquet exponent; inside the grey band it is "
                  "not distinguishable from zero at the stated confidence",
}


def glossary_line(*terms: str) -> str:
    """``"where: term = meaning; ..."`` for the CLI (each term named once in words)."""
    return "where: " + "; ".join(f"{t} = {GLOSSARY[t]}" for t in terms)
