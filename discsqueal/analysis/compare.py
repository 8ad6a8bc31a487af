"""Two analyses side by side (``discsqueal compare``): verdicts, splits and friction margins.

The margin of a doublet is its critical friction minus the operating friction:
positive, the friction may rise by that much before the doublet squeals;
negative, it squeals at the operating point.  A doublet stable up to
``friction_max`` has the margin ``friction_max - friction`` as a lower bound
("at least").  Doublets are matched by (n, m); one missing on a disc (outside
its band) is shown as absent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

from ..quantities import mode_title

__all__ = ["Comparison", "ComparisonRow", "compare_analyses", "margin"]


@dataclass(frozen=True)
class ComparisonRow:
    """One quantity of both discs: values (NaN: absent), their text, and the difference in words."""

    quantity: str
    values: tuple[float, float]
    text: tuple[str, str]
    difference: str


@dataclass(frozen=True)
class Comparison:
    """Result of :func:`compare_analyses`."""

    names: tuple[str, str]
    statements: tuple[str, str]
    squeals: tuple[bool, bool]
    rows: tuple[ComparisonRow, ...]

    def to_dict(self) -> dict[str, Any]:
        def num(x: float) -> float | None:
            return float(x) if math.isfinite(x) else None

        return {"names": list(self.names), "statements": list(self.statements), "squeals": list(self.squeals),
                "rows": [{"quantity": r.quantity, "values": [num(v) for v in r.values], "text": list(r.text),
                          "difference": r.difference} for r in self.rows]}


def margin(critical_friction: float, friction: float, friction_max: float) -> tuple[float, bool]:
    """(critical friction - operating friction, exact); not exact: stable up to ``friction_max``, a lower bound."""
    if math.isfinite(critical_friction):
        return critical_friction - friction, True
    return friction_max - friction, False


def _diff(a: float, b: float, unit: str, fmt: str) -> str:
    if not (math.isfinite(a) and math.isfinite(b)):
        return "–"
    d = b - a
    rel = f" ({100 * d / abs(a):+.0f} %)" if a != 0 and abs(a) > 1e-300 else ""
    return f"{format(d, '+' + fmt.lstrip('+'))}{(' ' + unit) if unit else ''}{rel}"


def _row(quantity: str, a: float, b: float, fmt: str, unit: str = "", text: Sequence[str] | None = None) -> ComparisonRow:
    t = tuple(text) if text is not None else tuple("–" if not math.isfinite(x) else format(x, fmt) for x in (a, b))
    return ComparisonRow(quantity, (float(a), float(b)), (t[0], t[1]), _diff(a, b, unit, fmt))


def _crit_text(x: float, top: float) -> str:
    return f"{x:.3f}" if math.isfinite(x) else f"none up to {top:g}"


def _margin_text(m: tuple[float, bool]) -> str:
    return f"{m[0]:+.3f}" if m[1] else f"at least {m[0]:+.3f}"


def compare_analyses(a: Any, b: Any) -> Comparison:
    """Side-by-side rows of two :class:`~discsqueal.analysis.pipeline.AnalysisResult` s."""
    nan = float("nan")
    rows: list[ComparisonRow] = []
    res = (a, b)
    crit = [r.verdict.critical_friction if r.verdict is not None else nan for r in res]
    fric = [r.system.contact.friction for r in res]
    tops = [float(r.settings.friction_max) for r in res]
    rows.append(_row("operating friction", fric[0], fric[1], ".3g"))
    if any(r.verdict is not None for r in res):
        rows.append(_row("disc critical friction (N-mode verdict)", crit[0], crit[1], ".3f",
                         text=[_crit_text(c, t) if r.verdict is not None else "no N-mode verdict"
                               for c, t, r in zip(crit, tops, res)]))
        ms = [margin(c, f, t) if r.verdict is not None else (nan, False) for c, f, t, r in zip(crit, fric, tops, res)]
        rows.append(_row("friction margin (critical - operating)", ms[0][0], ms[1][0], ".3f",
                         text=[_margin_text(m) if math.isfinite(m[0]) else "no N-mode verdict" for m in ms]))
    keys: list[tuple[int, int]] = []
    for r in res:
        for v in r.verdicts:
            if (v.n, v.m) not in keys:
                keys.append((v.n, v.m))
    for n, m in sorted(keys):
        vs = [next((v for v in r.verdicts if (v.n, v.m) == (n, m)), None) for r in res]
        t = mode_title(n, m)

        def get(name: str) -> tuple[float, float]:
            return tuple(float(getattr(v, name)) if v is not None else nan for v in vs)  # type: ignore[return-value]

        rows.append(_row(f"{t}: lower frequency [Hz]", *get("f_low_hz"), ".1f", "Hz"))
        rows.append(_row(f"{t}: split [%]", *get("split_percent"), ".4f", "%"))
        e = get("floquet_exponent")
        rows.append(_row(f"{t}: 2x2 Floquet exponent [1/s]", *e, "+.4g", "1/s",
                         text=["absent" if v is None else f"{v.floquet_exponent:+.4g} ({v.verdict})" for v in vs]))
        computed = {"critical_friction": any(r.settings.critical_friction for r in res),
                    "n_mode_critical_friction": any(r.verdict is not None for r in res)}
        for label, name in (("2x2", "critical_friction"), ("N-mode", "n_mode_critical_friction")):
            if not computed[name]:
                continue
            c = get(name)
            mg = [margin(x, f, tp) for x, f, tp in zip(c, fric, tops)]
            rows.append(_row(f"{t}: {label} friction margin", mg[0][0] if vs[0] else nan, mg[1][0] if vs[1] else nan,
                             ".3f", text=["absent" if v is None else _margin_text(mm) for v, mm in zip(vs, mg)]))
    return Comparison(names=(a.name, b.name), statements=(a.statement, b.statement),
                      squeals=tuple(bool(r.verdict is not None and r.verdict.squeals) for r in res),  # type: ignore[arg-type]
                      rows=tuple(rows))
