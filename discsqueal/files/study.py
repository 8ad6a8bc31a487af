"""Study files (TOML): parsed and validated into :class:`~discsqueal.study.design.Study` before any work starts.

The full format, with every key, is in ``docs/studies.md``;
``examples/studies/*.toml`` are commented examples.  Every problem raises
:class:`~discsqueal.errors.FileFormatError` with one line naming the file and
the key.
"""

from __future__ import annotations

import math
from decimal import Decimal
from os import PathLike
from pathlib import Path
from typing import Any

from ..analysis.conditions import Conditions
from ..errors import DiscsquealError
from ..meshes.geometry import DiscGeometry
from ..study.design import (CONDITION_PARAMETERS, DISTRIBUTIONS, FIGURES, TOLERANCE_FIELDS, Distribution, Outputs,
                            Study, Sweep, Tolerance, nominal_condition)
from .conditions import CONDITION_SECTIONS, merge_conditions, parse_conditions
from .disc import parse_disc
from .limits import MAX_GRID_POINTS, MAX_SAMPLES, MAX_SWEEP_COUNT
from .toml import TomlReader, decode, read_text

__all__ = ["loads_study", "parse_study", "read_study"]

_STUDY_SECTIONS = ("study", "sweep", "tolerance", "outputs", "mesh", "contact", "operation", "analysis")
_STUDY_KEYS = ("name", "disc", "conditions", "samples", "seed", "out")
_OUTPUT_KEYS = ("netcdf", "summary", "figures", "confidence", "interval")


def _number(rd: TomlReader, where: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, Decimal)):
        raise rd.fail(where, f"must be a number, got {v!r}")
    x = float(v)
    if not math.isfinite(x):
        raise rd.fail(where, f"must be a finite number, got {x}")
    return x


def _distribution(rd: TomlReader, where: str, v: Any, mean: float | None) -> Distribution:
    """A number (fixed) or ``{distribution = "normal", mean = ..., sd = ...}`` / ``{... "uniform", low, high}``."""
    if not isinstance(v, dict):
        return Distribution("fixed", _number(rd, where, v))
    kind = rd.str(v, where, "distribution")
    if kind not in DISTRIBUTIONS:
        raise rd.fail(f"{where}.distribution", f"must be one of {', '.join(DISTRIBUTIONS)}, got {kind!r}")
    rd.keys(v, where, ("distribution",) + DISTRIBUTIONS[kind])
    if kind == "normal":
        if "mean" not in v and mean is None:
            raise rd.fail(f"{where}.mean", "missing key (no nominal value to default to)")
        m = rd.num(v, where, "mean", default=mean)
        sd = rd.num(v, where, "sd")
        if sd < 0:
            raise rd.fail(f"{where}.sd", f"must be >= 0, got {sd:g}")
        return Distribution("normal", float(m), sd)
    lo, hi = rd.num(v, where, "low"), rd.num(v, where, "high")
    if not lo < hi:
        raise rd.fail(where, f"needs low < high, got low = {lo:g}, high = {hi:g}")
    return Distribution("uniform", lo, hi)


def _tolerance(rd: TomlReader, where: str, t: dict[str, Any], geometry: DiscGeometry, conditions: Conditions,
               mesh: Any = None) -> Tolerance:
    kind = rd.str(t, where, "kind")
    if kind not in TOLERANCE_FIELDS:
        raise rd.fail(f"{where}.kind", f"must be one of {', '.join(TOLERANCE_FIELDS)}, got {kind!r}")
    extra = {"hole_position": ("pattern",), "hole_radius": ("pattern",), "thickness_harmonic": ("order",)}.get(kind, ())
    names = TOLERANCE_FIELDS[kind]
    rd.keys(t, where, ("kind",) + extra + names)
    pattern = order = 0
    if "pattern" in extra:
        pattern = rd.int(t, where, "pattern", default=0)
        if not 0 <= pattern < len(geometry.bolt_patterns):
            raise rd.fail(f"{where}.pattern", f"the disc has {len(geometry.bolt_patterns)} [[bolt_pattern]] (indices from 0), got {pattern}")
    if "order" in extra:
        order = rd.int(t, where, "order")
        if order < 1:
            raise rd.fail(f"{where}.order", f"must be an integer >= 1, got {order}")
        from .plausibility import check_harmonic_order

        check_harmonic_order(geometry, mesh, order, where, rd.source)
    required = {"point_mass": ("mass_g", "r_mm", "theta_deg"), "thickness_harmonic": ("relative_amplitude",)}.get(kind, ())
    fields = []
    for name in names:
        if name not in t:
            if name in required:
                raise rd.fail(f"{where}.{name}", "missing key")
            continue
        # a normal's mean defaults to the nominal value (deviations: 0); point masses have none
        mean = nominal_condition(conditions, name) if kind == "conditions" else (None if kind == "point_mass" else 0.0)
        fields.append((name, _distribution(rd, f"{where}.{name}", t[name], mean)))
    if not fields:
        raise rd.fail(where, f"draws nothing (give at least one of {', '.join(names)})")
    return Tolerance(kind=kind, fields=tuple(fields), pattern=pattern, order=order)


def _sweep(rd: TomlReader, where: str, t: dict[str, Any]) -> Sweep:
    rd.keys(t, where, ("parameter", "values", "start", "stop", "count"))
    p = rd.str(t, where, "parameter")
    if p not in CONDITION_PARAMETERS:
        raise rd.fail(f"{where}.parameter", f"must be one of {', '.join(CONDITION_PARAMETERS)}, got {p!r}")
    if "values" in t:
        if any(k in t for k in ("start", "stop", "count")):
            raise rd.fail(where, "give either values or start, stop, count, not both")
        _limit(rd, f"{where}.values", len(t["values"]) if isinstance(t["values"], list) else 0, MAX_SWEEP_COUNT, "values ")
        vals = rd.nums(t, where, "values", float)
    else:
        a, b, n = rd.num(t, where, "start"), rd.num(t, where, "stop"), rd.int(t, where, "count")
        if n < 1:
            raise rd.fail(f"{where}.count", f"must be >= 1, got {n}")
        _limit(rd, f"{where}.count", n, MAX_SWEEP_COUNT, "values ")
        vals = tuple(float(a + (b - a) * k / (n - 1)) if n > 1 else float(a) for k in range(n))
    if not vals:
        raise rd.fail(f"{where}.values", "must not be empty")
    return Sweep(parameter=p, values=tuple(vals))


def _outputs(rd: TomlReader, t: dict[str, Any] | None) -> Outputs:
    t = t or {}
    rd.keys(t, "[outputs]", _OUTPUT_KEYS)
    figs = t.get("figures", list(FIGURES))
    if not isinstance(figs, list) or not all(isinstance(f, str) for f in figs):
        raise rd.fail("[outputs].figures", f"must be an array of names out of {', '.join(FIGURES)}")
    for f in figs:
        if f not in FIGURES:
            raise rd.fail("[outputs].figures", f"unknown figure {f!r} (allowed: {', '.join(FIGURES)})")
    conf = rd.num(t, "[outputs]", "confidence", default=0.95)
    if not 0 < conf < 1:
        raise rd.fail("[outputs].confidence", f"must be in (0, 1), got {conf:g}")
    interval = rd.str(t, "[outputs]", "interval", default="wilson")
    if interval not in ("wilson", "clopper-pearson"):
        raise rd.fail("[outputs].interval", f"must be 'wilson' or 'clopper-pearson', got {interval!r}")
    return Outputs(netcdf=rd.bool(t, "[outputs]", "netcdf", default=True), summary=rd.bool(t, "[outputs]", "summary", default=True),
                   figures=tuple(figs), confidence=conf, interval=interval)


def _merge(base: dict[str, Any], over: dict[str, Any], sections: tuple[str, ...]) -> dict[str, Any]:
    out = dict(base)
    for s in sections:
        if s in over:
            out[s] = {**(base.get(s) or {}), **over[s]}
    return out


def parse_study(doc: dict[str, Any], source: str = "<string>", base: str | PathLike[str] = ".") -> Study:
    """Validate a decoded study document; relative file names are resolved against ``base``."""
    rd = TomlReader(source)
    rd.sections(doc, _STUDY_SECTIONS, "study file")
    s = rd.table(doc, "study", required=True)
    rd.keys(s, "[study]", _STUDY_KEYS)
    for sec in ("mesh", "contact", "operation", "analysis", "outputs"):
        rd.table(doc, sec, required=False)
    base = Path(base)
    disc_path = base / rd.str(s, "[study]", "disc")
    disc_doc = decode(read_text(disc_path, "disc file"), str(disc_path))
    disc_file = parse_disc(disc_doc, str(disc_path))  # the disc file alone: its errors name it
    mesh = disc_file.mesh
    if "mesh" in doc:
        mesh = parse_disc(_merge(disc_doc, doc, ("mesh",)), source).mesh
    if "conditions" in s:
        cpath = base / rd.str(s, "[study]", "conditions")
        cdoc, csource = decode(read_text(cpath, "conditions file"), str(cpath)), str(cpath)
        TomlReader(csource).sections(cdoc, CONDITION_SECTIONS, "conditions file")
        # the disc file's condition sections and the conditions file, merged key by key (conflicts refused)
        cdoc, csource = merge_conditions(disc_file.extra, str(disc_path), cdoc, csource)
    else:
        cdoc, csource = disc_file.extra, str(disc_path)
    if "contact" in cdoc or "contact" not in doc:
        parse_conditions(cdoc, csource, strict=False)  # base conditions alone: their errors name their file
    merged = _merge(cdoc, doc, ("contact", "operation", "analysis"))
    conditions = parse_conditions(merged, source if any(k in doc for k in ("contact", "operation", "analysis")) else csource,
                                  strict=False)
    samples = rd.int(s, "[study]", "samples", default=1)
    if samples < 1:
        raise rd.fail("[study].samples", f"must be an integer >= 1, got {samples}")
    _limit(rd, "[study].samples", samples, MAX_SAMPLES, "samples ")
    seed = rd.int(s, "[study]", "seed")
    if seed < 0:
        raise rd.fail("[study].seed", f"must be an integer >= 0, got {seed}")
    geometry = disc_file.geometry
    sweeps = tuple(_sweep(rd, f"[[sweep]][{i}]", t) for i, t in enumerate(rd.array(doc, "sweep")))
    tols = tuple(_tolerance(rd, f"[[tolerance]][{i}]", t, geometry, conditions, mesh)
                 for i, t in enumerate(rd.array(doc, "tolerance")))
    _check_overlaps(rd, sweeps, tols)
    points = math.prod(len(sw.values) for sw in sweeps)
    _limit(rd, "[[sweep]]", points, MAX_GRID_POINTS, "grid points (the product of the sweeps' counts) ")
    _limit(rd, "[study].samples", points * samples, MAX_SAMPLES, f"samples ({samples} per grid point x {points} grid points) ")
    out = rd.str(s, "[study]", "out", default=None)
    study = Study(name=rd.str(s, "[study]", "name", default=Path(source).stem), source=source, geometry=geometry, mesh=mesh,
                  conditions=conditions, sweeps=sweeps, tolerances=tols, samples=samples, seed=seed,
                  outputs=_outputs(rd, rd.table(doc, "outputs", required=False)), out=out)
    _check_grid(rd, study)
    return study


def _limit(rd: TomlReader, where: str, n: int, limit: int, what: str = "") -> None:
    from .limits import check_count

    try:
        check_count("", n, limit, what)
    except DiscsquealError as e:
        raise rd.fail(where, str(e)) from None


def _check_overlaps(rd: TomlReader, sweeps: tuple[Sweep, ...], tols: tuple[Tolerance, ...]) -> None:
    seen: dict[tuple, str] = {}
    for i, sw in enumerate(sweeps):
        key = ("conditions", sw.parameter)
        if key in seen:
            raise rd.fail(f"[[sweep]][{i}].parameter", f"{sw.parameter!r} is already set by {seen[key]}")
        seen[key] = f"[[sweep]][{i}]"
    for i, t in enumerate(tols):
        for name, _ in t.fields:
            key = (t.kind, t.pattern, t.order, name) if t.kind != "conditions" else ("conditions", name)
            if t.kind in ("point_mass",):
                continue  # each point-mass entry adds its own mass
            if key in seen:
                raise rd.fail(f"[[tolerance]][{i}].{name}", f"is already set by {seen[key]}")
            seen[key] = f"[[tolerance]][{i}]"


def _check_grid(rd: TomlReader, study: Study) -> None:
    """Every grid point must give valid conditions (nominal values of the drawn ones)."""
    from ..study.sampling import apply_conditions

    for i, sw in enumerate(study.sweeps):
        for v in sw.values:
            try:
                apply_conditions(study.conditions, {sw.parameter: v})
            except DiscsquealError as e:
                raise rd.fail(f"[[sweep]][{i}].values", f"{sw.parameter} = {v:g}: {e}") from None


def read_study(path: str | PathLike[str]) -> Study:
    """Read and validate a study file (disc and conditions files relative to it)."""
    p = Path(path)
    doc = decode(read_text(p, "study file"), str(p))
    return parse_study(doc, str(p), base=p.parent)


def loads_study(text: str, source: str = "<string>", base: str | PathLike[str] = ".") -> Study:
    """Like :func:`read_study`, from TOML text."""
    return parse_study(decode(text, source), source, base=base)
