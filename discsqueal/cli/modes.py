"""``discsqueal modes [DISC.toml]``: analytic Bessel modes of the preset, or FE modes of a disc file."""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..errors import check_choice, check_int
from ..output import dumps_json
from .common import add_allow_large, add_plate_theory_option, plate_theory_from, say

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
    m.add_argument("--figure", help="FE: write a figure of doublet shapes and all splits to this PNG file")
    m.add_argument("--doublet", action="append", metavar="N,M", type=_doublet_arg,
                   help="FE figure: draw this doublet (n nodal diameters, m nodal circles; repeatable); "
                        "default: the doublets in brake squeal's 1-16 kHz")
    m.add_argument("--no-mesh-error", action="store_true", help="FE: skip the mesh-error estimate (one coarser solve)")
    m.add_argument("--json", action="store_true", help="print one JSON object")
    m.add_argument("--quiet", action="store_true", help="no progress output")
    add_plate_theory_option(m, "mindlin", "; kirchhoff for the preset's analytic modes")
    add_allow_large(m)
    m.add_argument("--no-cache", action="store_true", help="FE: solve even if the FE cache holds the modes")
    m.set_defaults(func=run)


#: ``modes DISC.toml`` without --plate-theory or [disc] plate_theory: the thick-plate model (as ``analyse``).
FILE_DEFAULT = "mindlin"
#: ``modes`` of the preset (no file): the paper's Kirchhoff Bessel modes.
PRESET_DEFAULT = "kirchhoff"

def _doublet_arg(text: str) -> tuple[int, int]:
    try:
        n, m = (int(x) for x in text.replace(" ", "").split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give N,M (nodal diameters, nodal circles), e.g. 4,0") from None
    if n < 1 or m < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: a doublet has n >= 1 nodal diameters and m >= 0 nodal circles")
    return n, m


def run(args: argparse.Namespace) -> int:
    from ..files.limits import MAX_M, MAX_N, check_count

    # soft limits (time), and hard ones: the analytic root finder loses accuracy beyond n = 100
    check_count("--n-max", check_int("--n-max", args.n_max, 0, 100), MAX_N, "nodal diameters ")
    check_count("--m-max", check_int("--m-max", args.m_max, 0, 50), MAX_M, "nodal circles ")
    if args.disc is not None:
        return _fe(args)
    from ..fem.analytic import analytic_modes
    from ..fem.mindlin_analytic import mindlin_modes
    from ..parameters import preset

    disc = preset(args.preset).disc
    theory = plate_theory_from(args, None, PRESET_DEFAULT)
    modes = (mindlin_modes if theory == "mindlin" else analytic_modes)(disc, n_max=args.n_max, m_max=args.m_max)
    rows = [{"n": md.n, "m": md.m, "frequency_hz": md.frequency_hz} for md in modes]
    if args.json:
        print(dumps_json({"source": "analytic", "disc": args.preset, "plate_theory": theory, "modes": rows}))
    else:
        print(f"Analytic {theory.capitalize()} modes of the {args.preset} disc (clamped inner edge, free outer edge)")
        print(f"{'n':>3} {'m':>3} {'frequency [Hz]':>16}")
        for r in rows:
            print(f"{r['n']:>3} {r['m']:>3} {r['frequency_hz']:>16.2f}")
    return 0


def _band(args: argparse.Namespace, disc: Any, n_max: int, m_max: int, theory: str = "kirchhoff") -> tuple[float, float]:
    from ..analysis.fe import default_band_hz
    from ..errors import ParameterError

    if args.band_hz is None:
        return default_band_hz(disc, n_max, m_max, theory)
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
    if args.doublet and not args.figure:
        from ..errors import InputError

        raise InputError("--doublet chooses what --figure draws: give --figure FILE.png too")
    emit = say("modes", bool(args.quiet or args.json))
    from ..output import FIGURE_SUFFIXES, check_output_file

    df = read_disc(args.disc)
    if args.vtu:  # the output files checked before the FE solve, not after it
        check_output_file(args.vtu, "--vtu", (".vtu", ".xdmf"))
    if args.figure:
        check_output_file(args.figure, "--figure", FIGURE_SUFFIXES)
    theory = plate_theory_from(args, df.plate_theory, FILE_DEFAULT)
    band = _band(args, df.geometry.disc, n_max, m_max, theory)
    from ..files.limits import check_fe

    check_fe(df.geometry, df.mesh, band[1], element, source=str(args.disc))
    t0 = time.perf_counter()
    stage = solve_fe(df.geometry, mesh_settings=df.mesh, band_hz=band, element=element, m_max=max(3, m_max + 1),
                     progress=emit, plate_theory=theory, cache=not args.no_cache)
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
        files["figure"] = str(_write_figure(args.figure, stage, args.doublet))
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
    theory = report.get("plate_theory", "kirchhoff")
    lines = [f"FE modes of {report.get('disc') or report.get('file')} ({theory.capitalize()} plate theory, "
             f"{report['element']}, {report['dofs']} DOFs, band {report['band_hz'][0]:.0f}-{report['band_hz'][1]:.0f} Hz)",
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
    from ..quantities import glossary_line

    lines.append(glossary_line("purity", "MAC", "split", "numerical floor"))
    if any("frequency_error_hz" in md for md in report["modes"]):
        from ..analysis.mesh_errors import SAFETY, SPLIT_FLOOR_PERCENT

        lines.append(f"mesh error: {SAFETY:g} |x_h - x_2h| / 3 from one solve with every boundary edge count halved "
                     f"(rate 2); unsplit doublets (< {SPLIT_FLOOR_PERCENT:g} % on both): the split itself")
    lines += [f"note: {n}" for n in report.get("notes", [])]
    return "\n".join(lines)


def _write_figure(path: Any, stage: Any, chosen: Any = None) -> Any:
    import matplotlib.pyplot as plt

    from ..errors import InputError
    from ..output import save_figure
    from ..plotting import plot_fe_doublets

    doublets = None
    if chosen:
        have = {(d.n, d.m): d for d in stage.table.doublets}
        missing = [nm for nm in chosen if nm not in have]
        if missing:
            n, m = missing[0]
            raise InputError(f"--doublet {n},{m}: no such doublet in the solved band; solved: "
                             + ", ".join(f"{a},{b}" for a, b in sorted(have)))
        doublets = [have[nm] for nm in chosen]
    axes = plot_fe_doublets(stage.fe_modes, stage.table, doublets=doublets)
    fig = axes[0].figure
    try:
        return save_figure(path, fig)
    finally:
        plt.close(fig)
