"""``discsqueal compare A.toml B.toml [CONDITIONS.toml]``: two discs' verdicts, splits and margins side by side."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..output import dumps_json
from .common import add_report_option, command_line, report_path, say

__all__ = ["add_parser", "format_comparison"]


def add_parser(sub: Any) -> None:
    c = sub.add_parser("compare", help="two discs side by side: verdicts, splits and friction margins")
    c.add_argument("disc_a", help="first disc TOML file")
    c.add_argument("disc_b", help="second disc TOML file")
    c.add_argument("conditions", nargs="?", help="TOML file with [contact], [operation], [analysis] for both discs "
                                                 "(if not in the disc files)")
    c.add_argument("--out", help="also write both analyses (netCDF, JSON) and compare.json to this folder")
    c.add_argument("--json", action="store_true", help="print the comparison as one JSON object")
    c.add_argument("--quiet", action="store_true", help="no progress output")
    add_report_option(c)
    c.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..analysis.compare import compare_analyses
    from ..analysis.pipeline import analyse, fe_stage
    from ..output import write_json, write_netcdf
    from .analyse import load_inputs

    report = report_path(args)
    if Path(args.disc_a).resolve() == Path(args.disc_b).resolve():
        raise InputError(f"disc_b = {args.disc_b!r} is the same file as disc_a: give two different discs")
    inputs = [load_inputs(d, args.conditions) for d in (args.disc_a, args.disc_b)]  # both checked before any meshing
    quiet = args.quiet or args.json
    results, stages = [], []
    for path, (df, cond) in zip((args.disc_a, args.disc_b), inputs):
        emit = say(f"compare: {Path(path).name}", quiet)
        fe = None
        if report is not None:
            st = cond.analysis
            fe = fe_stage(df.geometry, mesh_settings=df.mesh, band_hz=st.band_hz, element=st.element, progress=emit,
                          top_hz=st.solve_top_hz if st.n_mode else None)
        results.append(analyse(df.geometry, cond, mesh_settings=df.mesh, progress=emit, fe=fe))
        stages.append(fe)
    cmp = compare_analyses(*results)
    out = cmp.to_dict()
    out["analyses"] = [r.summary() for r in results]
    if args.out:
        folder = Path(args.out)
        for path, r in zip((args.disc_a, args.disc_b), results):
            write_netcdf(folder / f"{Path(path).stem}.nc", r.to_xarray())
        out["results_file"] = str(write_json(folder / "compare.json", out))
    if report is not None:
        from ..report import comparison_report, input_rows, write_report
        from ..report.html import analysis_context

        files = [input_rows("disc A", args.disc_a), input_rows("disc B", args.disc_b)]
        if args.conditions:
            files.append(input_rows("conditions", args.conditions))
        ctx = [analysis_context(r, df.geometry, fe) for r, (df, _), fe in zip(results, inputs, stages)]
        out["report"] = str(write_report(report, comparison_report(cmp, ctx, inputs=files, command=command_line(args))))
    if args.json:
        print(dumps_json(out))
        return 0
    print(format_comparison(cmp))
    for key in ("results_file", "report"):
        if key in out:
            print(f"wrote {out[key]}")
    return 0


def format_comparison(cmp: Any) -> str:
    """The comparison as text: both verdicts, then one line per quantity."""
    lines = [f"A: {cmp.names[0]}: {cmp.statements[0]}", f"B: {cmp.names[1]}: {cmp.statements[1]}", ""]
    w = max([len(r.quantity) for r in cmp.rows] + [8])
    wa = max([len(r.text[0]) for r in cmp.rows] + [len(cmp.names[0][:24])])
    wb = max([len(r.text[1]) for r in cmp.rows] + [len(cmp.names[1][:24])])
    lines.append(f"{'quantity':<{w}}  {'A':>{wa}}  {'B':>{wb}}  B - A")
    for r in cmp.rows:
        lines.append(f"{r.quantity:<{w}}  {r.text[0]:>{wa}}  {r.text[1]:>{wb}}  {r.difference}")
    lines.append("")
    lines.append("where: friction margin = critical friction - operating friction (negative: squeals at the operating "
                 "point; 'at least': stable up to the search limit friction_max); split = (f_high - f_low) / f_low; "
                 "Floquet exponent = growth rate per second of the vibration (> 0: grows)")
    return "\n".join(lines)
