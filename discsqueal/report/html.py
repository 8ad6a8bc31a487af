"""Report contexts (plain dicts of numbers, words and inline figures) and their rendering with Jinja2."""

from __future__ import annotations

import base64
import datetime as _dt
import io
import math
import platform
import sys
import tomllib
from importlib import metadata
from pathlib import Path
from typing import Any, Iterable, Sequence

from ..output import write_text
from ..quantities import GLOSSARY, mode_title

__all__ = ["analysis_context", "analysis_report", "comparison_report", "figure_uri", "input_rows", "reproduction_report",
           "study_report", "unit_of_key", "versions", "write_report"]

TEMPLATES = Path(__file__).resolve().parent / "templates"

#: Unit suffixes of file keys (the files name their units in the keys), longest first.
KEY_UNITS = (("_N_per_m3", "N/m³"), ("_N_per_m", "N/m"), ("_kg_per_m3", "kg/m³"), ("_rad_s", "rad/s"),
             ("_per_s", "1/s"), ("_rpm", "rpm"), ("_hz", "Hz"), ("_Hz", "Hz"), ("_mm", "mm"), ("_deg", "deg"),
             ("_Pa", "Pa"), ("_g", "g"), ("_s", "s"))


def unit_of_key(key: str) -> str:
    """The unit a file key names (``"angle_deg"`` -> ``"deg"``; ``""`` if none)."""
    for suffix, unit in KEY_UNITS:
        if key.endswith(suffix):
            return unit
    return ""


def _flatten(prefix: str, value: Any, out: list[dict[str, str]], section: str) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else k, v, out, section)
        return
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        for i, v in enumerate(value):
            _flatten(f"{prefix}[{i}]", v, out, section)
        return
    key = prefix.rsplit(".", 1)[-1]
    out.append({"section": section, "key": prefix, "value": _value_text(value), "unit": unit_of_key(key)})


def _value_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(_value_text(v) for v in value) + "]"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value)


def input_rows(label: str, path: str | Path, text: str | None = None) -> dict[str, Any]:
    """One input file as the user wrote it: every key with its value and the unit its name carries, and the text."""
    p = Path(path)
    text = p.read_text(encoding="utf-8") if text is None else text
    rows: list[dict[str, str]] = []
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        doc = {}
    for section, table in doc.items():
        if isinstance(table, list):
            for i, t in enumerate(table):
                _flatten("", t, rows, f"[[{section}]] {i}")
        elif isinstance(table, dict):
            _flatten("", table, rows, f"[{section}]")
        else:
            _flatten(section, table, rows, "")
    return {"label": label, "path": str(path), "rows": rows, "text": text}


def versions() -> list[tuple[str, str]]:
    """Versions of Python and of the packages behind the numbers."""
    out = [("python", platform.python_version())]
    for dist in ("discsqueal", "numpy", "scipy", "scikit-fem", "gmsh", "matplotlib", "xarray", "jinja2", "dask"):
        try:
            out.append((dist, metadata.version(dist)))
        except metadata.PackageNotFoundError:
            continue
    return out


def figure_uri(fig: Any, dpi: int = 110) -> str:
    """A matplotlib figure as an inline ``data:image/png;base64,...`` URI (the figure is closed)."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    finally:
        plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _f(x: Any, spec: str = ".4g", none: str = "–") -> str:
    if x is None:
        return none
    try:
        xf = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(xf):
        return none
    return format(xf, spec)


def _pm(x: Any, err: Any, spec: str, espec: str = ".1g") -> str:
    s = _f(x, spec)
    e = _f(err, espec, none="")
    return f"{s} ± {e}" if e and s != "–" else s


def _crit_words(x: Any, top: float) -> str:
    """Critical friction in words: a number, or "none up to 1 (stable)"."""
    s = _f(x, ".3f", none="")
    return s or f"none up to {top:g} (stable)"


def _environment() -> Any:
    import jinja2

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), autoescape=jinja2.select_autoescape(["j2", "html"]),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    return env


def _render(template: str, **context: Any) -> str:
    ctx = {"generated": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"), "versions": versions(),
           "glossary": GLOSSARY, "inputs": [], **context}
    ctx["command"] = ctx.get("command") or ""
    return _environment().get_template(template).render(**ctx)


# -- analyse ---------------------------------------------------------------------------------------------

def analysis_context(result: Any, geometry: Any, fe: Any = None, *, shapes: bool = True) -> dict[str, Any]:
    """Everything the analyse report (and a compare column) shows of one :class:`~discsqueal.analysis.pipeline.AnalysisResult`."""
    from ..plotting import plot_disc, plot_fe_doublets, plot_ladder, plot_verdicts

    st = result.settings
    top = float(st.friction_max)
    v = result.verdict
    c = result.system.contact
    doublets = []
    no_crit = not st.critical_friction

    def _crit(x: Any, top: float, computed: bool = True, err: Any = None) -> str:  # noqa: F811 - with "not computed"
        if not computed:
            return "not computed"
        e = _f(err, ".1g", none="")
        s = _crit_words(x, top)
        return f"{_f(x, '.4f')} ± {e}" if e and _f(x, ".3f", none="") else s

    for d in result.verdicts:
        doublets.append({
            "title": mode_title(d.n, d.m), "n": d.n, "m": d.m,
            "f_low": _pm(d.f_low_hz, d.frequency_error_hz, ".1f", ".2g"), "f_high": _f(d.f_high_hz, ".1f"),
            "split": _pm(d.split_percent, d.split_error_percent, ".4f"), "estimate": _f(d.split_estimate_percent, ".4f"),
            "orientation": _f(d.orientation_deg, ".1f"),
            "exponent": _pm(d.floquet_exponent, d.exponent_error, "+.4g"), "verdict": d.verdict,
            "damping_ratio": _f(d.damping_ratio, ".2e"),
            "crit": _crit(d.critical_friction, top, not no_crit),
            "paper_exponent": _f(d.analytic_floquet_exponent, "+.4g"),
            "paper_crit": _crit(d.analytic_critical_friction, top, not no_crit), "cea": _f(d.cea_max_real, "+.4g"),
            "nmode_exponent": _f(d.n_mode_floquet_exponent, "+.4g", none="not computed" if v is None else "–"),
            "nmode_crit": _crit(d.n_mode_critical_friction, top, v is not None, d.n_mode_critical_friction_error),
        })
    ladder, unstable, outside = [], [], []
    if v is not None:
        for i, s in enumerate(v.ladder):
            ladder.append({"rung": i, "modes": s.modes,
                           "cutoff": "each doublet's 2x2 model" if not math.isfinite(s.cutoff_hz) else f"{s.cutoff_hz:.0f}",
                           "crit": _crit(s.critical_friction, top), "exponent": _f(s.floquet_exponent, "+.4g"),
                           "per_doublet": ", ".join(f"{mode_title(x.n, x.m)}: {_crit(x.critical_friction, top)}"
                                                    for x in s.doublets)})
        for group, rows in ((v.unstable, unstable), (v.outside, outside)):
            for u in group:
                parts = sorted(u.participation.items(), key=lambda kv: -kv[1])[:4]
                rows.append({"driver": mode_title(u.n, u.m), "frequency": f"{u.frequency_hz:.1f}",
                             "growth": f"{u.growth_rate_per_s:+.3g}", "damping_ratio": f"{u.damping_ratio:.2e}",
                             "crit": _crit(u.critical_friction, top),
                             "participation": ", ".join(f"{g} {100 * p:.1f} %" for g, p in parts)})
    figs = {"disc": figure_uri(plot_disc(geometry, c).figure), "verdicts": figure_uri(plot_verdicts(result)[0].figure)}
    if v is not None:
        figs["ladder"] = figure_uri(plot_ladder(v).figure)
    if fe is not None and shapes and result.verdicts:
        chosen = [d for d in fe.table.doublets if any((d.n, d.m) == (x.n, x.m) for x in result.verdicts)]
        figs["shapes"] = figure_uri(plot_fe_doublets(fe.fe_modes, fe.table, doublets=chosen)[0].figure, dpi=80)
    modes = [{"n": int(n), "m": int(m), "f": f"{f:.1f}"}
             for f, n, m in zip(result.frequencies_hz, result.mode_n, result.mode_m)]
    return {
        "name": result.name, "statement": result.statement, "squeals": bool(v is not None and v.squeals),
        "converged": bool(v is not None and v.converged), "has_verdict": v is not None,
        "friction": c.friction, "friction_max": top, "readings": st.readings.name,
        "band": f"{st.band_hz[0]:g}–{st.band_hz[1]:g} Hz", "dofs": result.dofs,
        "floquet": st.floquet.describe(), "doublets": doublets, "ladder": ladder, "unstable": unstable,
        "outside": outside, "notes": list(result.notes), "figures": figs, "modes": modes,
        "timings": {k: f"{t:.1f}" for k, t in result.timings.items()},
        "critical_friction": _crit(None if v is None else v.critical_friction, top, v is not None,
                                   None if v is None or v.governing is None else v.governing.critical_friction_error),
        "tolerance": None if v is None else f"{100 * v.tolerance:g} %",
        "change": None if v is None else _f(100 * v.change, ".2f"),
    }


def analysis_report(result: Any, geometry: Any, *, fe: Any = None, inputs: Sequence[dict[str, Any]] = (),
                    command: str = "") -> str:
    """The HTML report of one analysis (see the package notes); ``inputs`` from :func:`input_rows`."""
    return _render("analyse.html.j2", title=f"discsqueal analyse: {result.name}", a=analysis_context(result, geometry, fe),
                   inputs=list(inputs), command=command)


# -- compare ---------------------------------------------------------------------------------------------

def comparison_report(comparison: Any, contexts: Sequence[dict[str, Any]], *, inputs: Sequence[dict[str, Any]] = (),
                      command: str = "") -> str:
    """The HTML report of ``discsqueal compare``: the comparison table first, then each disc's analysis section."""
    return _render("compare.html.j2", title=f"discsqueal compare: {comparison.names[0]} vs {comparison.names[1]}",
                   cmp=comparison.to_dict(), contexts=list(contexts), inputs=list(inputs), command=command)


# -- study -----------------------------------------------------------------------------------------------

def study_report(result: Any, *, inputs: Sequence[dict[str, Any]] = (), command: str = "") -> str:
    """The HTML report of a study (:class:`~discsqueal.study.runner.StudyResult`)."""
    from ..plotting import (plot_instability_probability, plot_study_heatmaps, plot_study_histogram,
                            plot_study_sensitivity, sweep_axes)

    import matplotlib.pyplot as plt

    rep = result.report
    rows = []
    for s in rep.statistics:
        rows.append({"where": ", ".join(f"{k} = {v:g}" for k, v in rep.grid[s.grid_point].items()) or "nominal",
                     "title": mode_title(s.n, s.m), "p": _f(s.probability, ".3f"),
                     "ci": f"[{_f(s.ci_low, '.3f')}, {_f(s.ci_high, '.3f')}]", "count": f"{s.unstable}/{s.valid}",
                     "split": f"{_f(s.split_quantiles[1], '.4f')} ({_f(s.split_quantiles[0], '.4f')}–{_f(s.split_quantiles[2], '.4f')})",
                     "exponent": f"{_f(s.exponent_quantiles[1], '+.3g')} ({_f(s.exponent_quantiles[0], '+.3g')} to {_f(s.exponent_quantiles[2], '+.3g')})",
                     "top": (f"{_words(s.sensitivity[0][0])} (ρ = {s.sensitivity[0][1]:+.2f})" if s.sensitivity else "–")})
    figs: dict[str, str] = {}
    two_d = len(sweep_axes(rep)) == 2
    if rep.doublets:
        if not two_d:  # a 2-D sweep is drawn as heatmaps, not as one line per grid point
            figs["probability"] = figure_uri(plot_instability_probability(rep).figure)
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
        plot_study_histogram(rep, "split_percent", ax=axes[0])
        plot_study_histogram(rep, "floquet_exponent", ax=axes[1])
        figs["histograms"] = figure_uri(fig)
        if rep.variables:
            nd = len(rep.doublets)
            fig, axes = plt.subplots(1, nd, figsize=(4.6 * nd, 4.0), squeeze=False, layout="constrained")
            for j in range(nd):
                plot_study_sensitivity(rep, doublet=j, ax=axes[0, j])
            figs["sensitivity"] = figure_uri(fig)
        if two_d:
            figs["heatmaps"] = figure_uri(plot_study_heatmaps(rep).flat[0].figure)
    study = result.study
    settings = {"samples per grid point": study.samples, "grid points": len(rep.grid), "seed": study.seed,
                "confidence": f"{rep.confidence:.0%} ({rep.interval} interval)",
                "run": f"{result.computed} computed, {result.resumed} from the journal, {rep.failed} failed, "
                       f"{result.fe_solves} FE solves, {result.seconds:.1f} s on {result.executor} x {result.workers}"}
    top = max(rep.statistics, key=lambda s: (s.probability if math.isfinite(s.probability) else -1), default=None)
    if top is None:
        statement = "no doublet analysed in any sample"
    else:
        where = ", ".join(f"{k} = {v:g}" for k, v in rep.grid[top.grid_point].items())
        statement = (f"highest probability of squeal: {mode_title(top.n, top.m)}, P(unstable) = {top.probability:.2f} "
                     f"[{top.ci_low:.2f}, {top.ci_high:.2f}] ({top.unstable} of {top.valid} samples"
                     f"{', at ' + where if where else ''})")
    return _render("study.html.j2", title=f"discsqueal study: {rep.name}", name=rep.name, statement=statement,
                   rows=rows, figures=figs, settings=settings, variables=list(rep.variables),
                   errors=[{"error": e, "count": c} for e, c in rep.errors], files=dict(result.files),
                   inputs=list(inputs), command=command)


def _words(name: str) -> str:
    """A sampled input in words, without matplotlib's mathtext (``$\\mu$``)."""
    import re

    from ..plotting import input_words

    return re.sub(r"\s*\$[^$]*\$", "", input_words(name)) + f" ({name})"


# -- reproduce -------------------------------------------------------------------------------------------

def reproduction_report(lines: Sequence[str], table2: Sequence[dict[str, Any]], figures: dict[str, Any], *,
                        command: str = "") -> str:
    """The HTML report of ``discsqueal reproduce``: the paper's claims beside ours, Table 2, the figures (PNG files, inlined)."""
    figs = {}
    for name, path in figures.items():
        figs[name] = "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return _render("reproduce.html.j2", title="discsqueal reproduce: Seo & Kang 2025", lines=list(lines),
                   table2=list(table2), figures=figs, command=command)


def write_report(path: str | Path, html: str) -> Path:
    """Write a report atomically (the old file stays until the new one is complete)."""
    return write_text(path, html)


def command_line(argv: Iterable[str] | None = None) -> str:
    """The command line as typed (``discsqueal`` + arguments, shell-quoted)."""
    import shlex

    args = list(sys.argv[1:] if argv is None else argv)
    return shlex.join(["discsqueal", *args])
