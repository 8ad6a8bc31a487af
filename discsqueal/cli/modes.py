"""``discsqueal modes [DISC.toml]``: analytic Bessel modes of the preset, or FE modes of a disc file."""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..errors import check_choice, check_int
from ..output import dumps_json
from .common import say

__all__ = ["add_parser", "format_table"]


def add_parser(sub: Any) -> None:
    m = sub.add_parser("modes", help="natural frequencies: analytic (no file) or FE of a disc file")
    m.add_argument("disc", nargs="?", help="disc TOML file (FE modes); omit for the preset's analytic modes")
    m.add_argument("--preset", default="seo-kang-2025")
    m.add_argument("--n-max", type=int, default=8, help="highest nodal-diameter count (default 8)")
    m.add_argument("--m-max", type=int, default=0, help="highest nodal-circle count (default 0)")
    m.add_argument("--band-hz", type=float, nargs=2, metavar=("LOW", "HIGH"), help="FE: frequency band in Hz")
    m.add_argument("--element", default="argyris", help="FE element: argyris (default) or morley")
    m.add_argument("--vtu", help="FE: write the modes to this VTU file for ParaView")
    m.add_argument("--figure", help="FE: write a figure of the split doublets to this PNG file")
    m.add_argument("--no-mesh-error", action="store_true", help="FE: skip the mesh-error estimate (one coarser solve)")
    m.add_argument("--json", action="store_true", help="print one JSON object")
    m.add_argument("--quiet", action="store_true", help="no progress output")
    m.add_argument("--no-cache", action="store_true", help="FE: solve even if the FE cache holds the modes")
    m.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.disc is not None:
        return _fe(args)
    from ..fem.analytic import analytic_modes
    from ..parameters import preset

    disc = preset(args.preset).disc
    modes = analytic_modes(disc, n_max=args.n_max, m_max=args.m_max)
    rows = [{"n": md.n, "m": md.m, "frequency_hz": md.frequency_hz} for md in modes]
    if args.json:
        print(dumps_json({"source": "analytic", "disc": args.preset, "modes": rows}))
    else:
        print(f"Analytic modes of the {args.preset} disc (clamped inner edge, free outer edge)")
        print(f"{'n':>3} {'m':>3} {'frequency [Hz]':>16}")
        for r in rows:
            print(f"{r['n']:>3} {r['m']:>3} {r['frequency_hz']:>16.2f}")
    return 0


def _band(args: argparse.Namespace, disc: Any, n_max: int, m_max: int) -> tuple[float, float]:
    from ..analysis.fe import default_band_hz
    from ..errors import ParameterError

    if args.band_hz is None:
        return default_band_hz(disc, n_max, m_max)
    lo, hi = (float(x) for x in args.band_hz)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
        raise ParameterError("--band-hz", [lo, hi], "Hz", "LOW HIGH with 0 <= LOW < HIGH")
    return lo, hi


def _fe(args: argparse.Namespace) -> int:
    import time

    from ..analysis.fe import ELEMENTS, solve_fe
    from ..analysis.modes import modes_report
    from ..files.disc import read_disc

    n_max = check_int("--n-max", args.n_max, 0)
    m_max = check_int("--m-max", args.m_max, 0)
    element = check_choice("--element", args.element, ELEMENTS)
    emit = say("modes", bool(args.quiet or args.json))
    df = read_disc(args.disc)
    band = _band(args, df.geometry.disc, n_max, m_max)
    t0 = time.perf_counter()
    stage = solve_fe(df.geometry, mesh_settings=df.mesh, band_hz=band, element=element, m_max=max(3, m_max + 1),
                     progress=emit, cache=not args.no_cache)
    errors = None
    if not args.no_mesh_error:
        if emit:
            emit("mesh-error estimate: one solve with every boundary edge count halved")
        errors = stage.mesh_errors()
    files: dict[str, str] = {}
    if args.vtu:
        from ..fem.export import write_modes

        files["vtu"] = str(write_modes(args.vtu, stage.fe_modes, stage.table))
    if args.figure:
        files["figure"] = str(_write_figure(args.figure, stage))
    report = modes_report(stage, errors, source="fe", file=str(args.disc), elapsed_s=time.perf_counter() - t0)
    report["files"] = files
    if args.json:
        print(dumps_json(report))
    else:
        print(format_table(report))
        for kind, path in files.items():
            print(f"wrote {kind}: {path}")
    return 0


def format_table(report: dict[str, Any]) -> str:
    """Readable text of :func:`~discsqueal.analysis.modes.modes_report`."""
    lines = [f"FE modes of {report.get('disc') or report.get('file')} ({report['element']}, {report['dofs']} DOFs, "
             f"band {report['band_hz'][0]:.0f}-{report['band_hz'][1]:.0f} Hz)",
             f"{'mode':>4} {'n':>3} {'m':>3} {'frequency [Hz]':>15} {'+- mesh error':>13} {'purity':>7} {'MAC':>7}"]
    for md in report["modes"]:
        fe_err = md.get("frequency_error_hz", float("nan"))
        lines.append(f"{md['index']:>4} {md['n']:>3} {md['m']:>3} {md['frequency_hz']:>15.2f} {fe_err:>13.2g} "
                     f"{md['purity']:>7.3f} {md['mac']:>7.4f}")
    lines.append("")
    lines.append(f"{'n':>3} {'m':>3} {'f_low [Hz]':>12} {'f_high [Hz]':>12} {'split [%]':>11} {'+- mesh error':>13} {'psi [deg]':>10}")
    for d in report["doublets"]:
        psi = "-" if not math.isfinite(d["orientation_deg"]) else f"{d['orientation_deg']:.2f}"
        lines.append(f"{d['n']:>3} {d['m']:>3} {d['f_low_hz']:>12.2f} {d['f_high_hz']:>12.2f} "
                     f"{d['split_percent']:>11.3e} {d.get('split_error_percent', float('nan')):>13.1e} {psi:>10}")
    if any("frequency_error_hz" in md for md in report["modes"]):
        from ..analysis.mesh_errors import SAFETY, SPLIT_FLOOR_PERCENT

        lines.append(f"mesh error: {SAFETY:g} |x_h - x_2h| / 3 from one solve with every boundary edge count halved "
                     f"(rate 2); unsplit doublets (< {SPLIT_FLOOR_PERCENT:g} % on both): the split itself")
    return "\n".join(lines)


def _write_figure(path: Any, stage: Any) -> Any:
    import matplotlib.pyplot as plt

    from ..output import save_figure
    from ..plotting import plot_fe_doublets

    axes = plot_fe_doublets(stage.fe_modes, stage.table)
    fig = axes[0].figure
    try:
        return save_figure(path, fig)
    finally:
        plt.close(fig)
