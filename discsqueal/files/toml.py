"""The one checked TOML reader behind every file discsqueal reads (disc, conditions, study).

One error style for all of them (:class:`~discsqueal.errors.FileFormatError`)::

    FILE: [section].key = VALUE UNIT is invalid: valid range is RANGE UNIT (why)
    FILE: [section].key: must be a number, got a string 'x'
    FILE: [section].key: unknown key (allowed: ...)

naming the file, the key as the user wrote it, the value in the file's unit
and the valid range.  Numbers are decoded as :class:`~decimal.Decimal` so that
unit conversions (mm -> m, deg -> rad) are exact
(:mod:`discsqueal.quantities`).
"""

from __future__ import annotations

import math
import os
import stat
import tomllib
from decimal import Decimal
from pathlib import Path
from typing import Any, Callable

from ..errors import DiscsquealError, FileFormatError
from ..quantities import Quantity

__all__ = ["MAX_FILE_BYTES", "TomlReader", "decode", "read_text", "show", "type_name"]

#: Largest input file read (bytes): discsqueal's files are a few kB.
MAX_FILE_BYTES = 1_000_000


def read_text(path: str | os.PathLike[str], what: str) -> str:
    """UTF-8 text of a regular file of at most :data:`MAX_FILE_BYTES` (a byte-order mark is accepted)."""
    p = Path(path)
    try:
        st = os.stat(p)
    except OSError as e:
        raise FileFormatError(f"{p}: cannot read {what}: {e.strerror or e}") from None
    if not stat.S_ISREG(st.st_mode):
        kind = "a directory" if stat.S_ISDIR(st.st_mode) else "not a regular file"
        raise FileFormatError(f"{p}: cannot read {what}: {kind}")
    if st.st_size > MAX_FILE_BYTES:
        raise FileFormatError(f"{p}: cannot read {what}: {st.st_size} bytes, more than the limit of {MAX_FILE_BYTES}")
    try:
        with open(p, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise FileFormatError(f"{p}: cannot read {what}: {e.strerror or e}") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise FileFormatError(f"{p}: cannot read {what}: not UTF-8 text ({e.reason} at byte {e.start})") from None


def decode(text: str, source: str) -> dict[str, Any]:
    """TOML text -> document (floats as Decimal), or a one-line :class:`FileFormatError`."""
    try:
        return tomllib.loads(text.lstrip("\ufeff"), parse_float=Decimal)
    except tomllib.TOMLDecodeError as e:
        raise FileFormatError(f"{source}: malformed TOML: {e}") from None


def type_name(v: Any) -> str:
    return {dict: "a table", list: "an array", str: "a string", bool: "a boolean", int: "an integer",
            Decimal: "a float"}.get(type(v), type(v).__name__)


def show(v: Any) -> str:
    if isinstance(v, Decimal):
        return str(v)
    if isinstance(v, list):
        return "[" + ", ".join(show(x) for x in v) + "]"
    return repr(v)


def _is_number(v: Any) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, Decimal, float))


class TomlReader:
    """Checked access to a decoded TOML document; every failure names ``source`` and the key."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, what: str) -> FileFormatError:
        return FileFormatError(f"{self.source}: {where}: {what}")

    def wrap(self, exc: DiscsquealError, where: str = "") -> FileFormatError:
        """A :class:`FileFormatError` from another package error (e.g. a dataclass check), naming the file."""
        if isinstance(exc, FileFormatError):
            return exc
        return FileFormatError(f"{self.source}: {where + ': ' if where else ''}{exc}")

    # -- structure ------------------------------------------------------------
    def sections(self, doc: dict[str, Any], allowed: tuple[str, ...], what: str = "file") -> None:
        """Refuse any top-level section or key not in ``allowed``."""
        for k, v in doc.items():
            if k not in allowed:
                kind = "section" if isinstance(v, (dict, list)) else "top-level key"
                raise self.fail(k, f"unknown {kind} in a {what} (allowed sections: {', '.join(allowed)})")

    def table(self, doc: dict[str, Any], name: str, required: bool) -> dict[str, Any] | None:
        if name not in doc:
            if required:
                raise self.fail(f"[{name}]", "missing section")
            return None
        t = doc[name]
        if not isinstance(t, dict):
            raise self.fail(f"[{name}]", f"must be a table [{name}], got {type_name(t)}")
        return t

    def array(self, doc: dict[str, Any], name: str) -> list[dict[str, Any]]:
        if name not in doc:
            return []
        t = doc[name]
        if not isinstance(t, list) or not all(isinstance(x, dict) for x in t):
            raise self.fail(f"[[{name}]]", f"must be an array of tables [[{name}]], got {type_name(t)}")
        return t

    def keys(self, t: dict[str, Any], where: str, allowed: tuple[str, ...]) -> None:
        for k in t:
            if k not in allowed:
                raise self.fail(f"{where}.{k}", "unknown key (allowed: " + ", ".join(allowed) + ")")

    # -- values ----------------------------------------------------------------
    def _get(self, t: dict[str, Any], where: str, key: str, default: Any, ok: Callable[[Any], bool], what: str) -> Any:
        """``t[key]`` checked by ``ok`` (message "must be <what>"), or ``default`` when absent."""
        if key not in t:
            if default is ...:
                raise self.fail(f"{where}.{key}", "missing key")
            return default
        v = t[key]
        if not ok(v):
            raise self.fail(f"{where}.{key}", f"must be {what}, got {type_name(v)} {show(v)}")
        return v

    def finite(self, where: str, x: float) -> float:
        if not math.isfinite(x):
            raise self.fail(where, f"must be a finite number, got {x}")
        return x

    def num(self, t: dict[str, Any], where: str, key: str, conv: Callable[[Any], float] = float,
            default: Any = ...) -> Any:
        """A number, converted by ``conv``; ``default`` (unconverted) when absent."""
        v = self._get(t, where, key, default, _is_number, "a number")
        if key not in t:
            return v
        return self.finite(f"{where}.{key}", conv(v))

    def int(self, t: dict[str, Any], where: str, key: str, default: Any = ...) -> Any:
        return self._get(t, where, key, default, lambda v: not isinstance(v, bool) and isinstance(v, int), "an integer")

    def str(self, t: dict[str, Any], where: str, key: str, default: Any = ...) -> Any:
        return self._get(t, where, key, default, lambda v: isinstance(v, str), "a string")

    def bool(self, t: dict[str, Any], where: str, key: str, default: Any = ...) -> Any:
        return self._get(t, where, key, default, lambda v: isinstance(v, bool), "true or false")

    def choice(self, t: dict[str, Any], where: str, key: str, choices: tuple[str, ...], default: Any = ...) -> Any:
        v = self.str(t, where, key, default)
        if key in t and v not in choices:
            raise self.fail(f"{where}.{key}", f"must be one of {', '.join(repr(c) for c in choices)}, got {v!r}")
        return v

    def nums(self, t: dict[str, Any], where: str, key: str, conv: Callable[[Any], float] = float) -> tuple[float, ...]:
        v = t.get(key, [])
        if not isinstance(v, list):
            raise self.fail(f"{where}.{key}", f"must be an array of numbers, got {type_name(v)}")
        out = []
        for i, x in enumerate(v):
            if not _is_number(x):
                raise self.fail(f"{where}.{key}[{i}]", f"must be a number, got {type_name(x)} {show(x)}")
            out.append(self.finite(f"{where}.{key}[{i}]", conv(x)))
        return tuple(out)

    def pairs(self, t: dict[str, Any], where: str, key: str,
              conv: tuple[Callable[[Any], float], Callable[[Any], float]]) -> tuple[tuple[float, float], ...]:
        v = t.get(key, [])
        if not isinstance(v, list):
            raise self.fail(f"{where}.{key}", f"must be an array of [number, number] pairs, got {type_name(v)}")
        out = []
        for i, x in enumerate(v):
            if not isinstance(x, list) or len(x) != 2 or not all(_is_number(y) for y in x):
                raise self.fail(f"{where}.{key}[{i}]", f"must be a pair [number, number], got {show(x)}")
            w = f"{where}.{key}[{i}]"
            out.append((self.finite(w, conv[0](x[0])), self.finite(w, conv[1](x[1]))))
        return tuple(out)

    def quantity(self, t: dict[str, Any], where: str, q: Quantity, default: Any = ..., key: str | None = None) -> Any:
        """A registry quantity under its file key, range-checked in the file's unit, returned in SI.

        ``default`` (display units) when absent; ``None`` stays ``None``.
        """
        k = key or q.key
        if k not in t:
            if default is ...:
                raise self.fail(f"{where}.{k}", "missing key")
            return None if default is None else q.to_si(default)
        v = self._get(t, where, k, ..., _is_number, "a number" + (f" in {q.unit}" if q.unit else ""))
        x = self.finite(f"{where}.{k}", float(v))
        if not bool(q.contains(x)):
            u = f" {q.unit}" if q.unit else ""
            why = f" ({q.why})" if q.why else ""
            raise self.fail(f"{where}.{k}", f"{show(v)}{u} is invalid: valid range is {q.valid}{u}{why}")
        q.warn_implausible(x, f"{self.source}: {where}.{k}")
        return q.to_si(v)

    def position(self, t: dict[str, Any], where: str, mm: Callable[[Any], float],
                 deg: Callable[[Any], float]) -> tuple[float, float]:
        """``x_mm, y_mm`` or ``r_mm, theta_deg`` -> (x, y) in m."""
        cart = "x_mm" in t or "y_mm" in t
        polar = "r_mm" in t or "theta_deg" in t
        if cart and polar:
            raise self.fail(where, "give either x_mm, y_mm or r_mm, theta_deg, not both")
        if polar:
            r = self.num(t, where, "r_mm", mm)
            th = self.num(t, where, "theta_deg", deg)
            return r * math.cos(th), r * math.sin(th)
        if not cart:
            raise self.fail(f"{where}.x_mm", "missing key (give x_mm, y_mm or r_mm, theta_deg)")
        return self.num(t, where, "x_mm", mm), self.num(t, where, "y_mm", mm)
