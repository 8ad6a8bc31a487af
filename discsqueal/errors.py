"""Errors raised for bad input, and the small checks that produce them.

Every check names the parameter, the value given, its unit and the valid range,
so that a user reading one line knows what to change.  The CLI turns a
:class:`ParameterError` (or any :class:`DiscsquealError`) into one line on
stderr and exit status 2.
"""

from __future__ import annotations

import math
from typing import Any


class DiscsquealError(Exception):
    """Base class of the errors discsqueal raises for bad input or bad files."""


class ParameterError(DiscsquealError, ValueError):
    """A parameter value outside its valid range.

    Parameters
    ----------
    name
        Dotted name of the parameter, e.g. ``"contact.inner_radius"``.
    value
        The value given.
    unit
        Its unit (``""`` for dimensionless).
    valid
        Human-readable valid range, e.g. ``"> 0"`` or ``"[0.03, 0.15]"``.
    """

    def __init__(self, name: str, value: Any, unit: str, valid: str, why: str = "") -> None:
        self.name = name
        self.value = value
        self.unit = unit
        self.valid = valid
        u = f" {unit}" if unit else ""
        msg = f"{name} = {_fmt(value)}{u} is invalid: valid range is {valid}{u}"
        if why:
            msg += f" ({why})"
        super().__init__(msg)


class InputError(DiscsquealError, ValueError):
    """Inputs that are valid one by one but not together (two flags that set the same quantity, ...)."""


class ResourceError(DiscsquealError):
    """An input whose estimated cost (memory, DOFs, modes, samples, ...) exceeds a documented limit of this machine."""


class FileFormatError(DiscsquealError, ValueError):
    """A disc, study or mesh file that cannot be read or has wrong content."""


class PlausibilityWarning(UserWarning):
    """An input the model accepts but may not represent faithfully (the CLI prints it as one ``warning:`` line)."""


class OptionalDependencyError(DiscsquealError, ImportError):
    """An optional dependency (gmsh, xarray, ...) is missing."""

    def __init__(self, package: str, purpose: str) -> None:
        super().__init__(
            f"{purpose} needs the optional package '{package}': pip install {package}"
        )


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return repr(value) if isinstance(value, str) else str(value)


def as_float(name: str, value: Any, unit: str = "") -> float:
    """Convert to a finite float or raise :class:`ParameterError`."""
    if isinstance(value, bool):
        raise ParameterError(name, value, unit, "a finite number", "got a boolean")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, unit, "a finite number", "not a number") from None
    if not math.isfinite(x):
        raise ParameterError(name, value, unit, "a finite number")
    return x


def check_positive(name: str, value: Any, unit: str = "") -> float:
    x = as_float(name, value, unit)
    if not x > 0.0:
        raise ParameterError(name, x, unit, "> 0")
    return x


def check_nonnegative(name: str, value: Any, unit: str = "") -> float:
    x = as_float(name, value, unit)
    if not x >= 0.0:
        raise ParameterError(name, x, unit, ">= 0")
    return x


def check_range(
    name: str,
    value: Any,
    lo: float,
    hi: float,
    unit: str = "",
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    why: str = "",
) -> float:
    """Check ``lo <= value <= hi`` (open ends as flagged)."""
    x = as_float(name, value, unit)
    ok_lo = x > lo if lo_open else x >= lo
    ok_hi = x < hi if hi_open else x <= hi
    if not (ok_lo and ok_hi):
        lb = "(" if lo_open else "["
        rb = ")" if hi_open else "]"
        raise ParameterError(name, x, unit, f"{lb}{_fmt(float(lo))}, {_fmt(float(hi))}{rb}", why)
    return x


def check_int(name: str, value: Any, lo: int, hi: int | None = None) -> int:
    """Check an integer ``lo <= value (<= hi)``."""
    if isinstance(value, bool) or not isinstance(value, (int,)) and not (
        isinstance(value, float) and value.is_integer()
    ):
        try:
            import numpy as np

            if isinstance(value, np.integer):
                value = int(value)
            else:
                raise TypeError
        except TypeError:
            rng = f">= {lo}" if hi is None else f"[{lo}, {hi}]"
            raise ParameterError(name, value, "", f"an integer {rng}") from None
    v = int(value)
    if v < lo or (hi is not None and v > hi):
        rng = f">= {lo}" if hi is None else f"[{lo}, {hi}]"
        raise ParameterError(name, v, "", f"integers {rng}")
    return v


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ParameterError(name, value, "", "one of " + ", ".join(repr(c) for c in choices))
    return value
