"""``discsqueal analyse DISC.toml [CONDITIONS.toml]``: geometry to squeal verdict."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import FileFormatError, ParameterError
from ..output import dumps_json
from .common import say

__all__ = ["add_parser", "load_inputs"]


def add_parser(sub: Any) -> None:
    a = sub.add_parser("analyse", help="geometry to squeal verdict: FE modes, splits, reduced models, Floquet")
    a.add_argument("disc", help="disc TOML file (may carry [contact], [operation], [analysis])")
    a.add_argument("conditions", nargs="?", help="TOML file with [contact], [operation], [analysis] (if not in the disc file)")
    a.add_argument("--out", default="results", help="output folder (netCDF, JSON, PNG)")
    a.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    a.add_argument("--quiet", action="store_true", help="no progress output")
    a.set_defaults(func=run)


def load_inputs(disc: str, conditions: str | None) -> tuple[Any, Any]:
    """(disc file, conditions) checked against each other before any meshing."""
    from ..files.conditions import parse_conditions, read_conditions
    from ..files.disc import read_disc
    from ..parameters import BrakeSystem

    df = read_disc(disc)
    if conditions is not None:
        cond = read_conditions(conditions)
    else:
        if "contact" not in df.extra:
            raise FileFormatError(f"{disc}: no [contact] section: add [contact] and [operation] to the disc file "
                                  "or give a conditions file as the second argument")
        cond = parse_conditions(df.extra, str(disc), strict=False)
    try:
        BrakeSystem(disc=df.geometry.disc, contact=cond.contact, operation=cond.operation)
    except ParameterError as exc:
        raise FileFormatError(f"{cond.source}: [contact]: {exc}") from None
    return df, cond


def run(args: argparse.Namespace) -> int:
    from ..analysis.pipeline import analyse
    from ..output import save_figure, write_json, write_netcdf
    from ..plotting import plot_verdicts

    df, cond = load_inputs(args.disc, args.conditions)
    quiet = args.quiet or args.json
    res = analyse(df.geometry, cond, mesh_settings=df.mesh, progress=say("analyse", quiet))
    out = Path(args.out)
    stem = Path(args.disc).stem
    nc = write_netcdf(out / f"{stem}.nc", res.to_xarray())
    summary = res.summary()
    summary["results_file"] = str(nc)
    summary["figure"] = str(save_figure(out / f"{stem}_verdicts.png", plot_verdicts(res).figure))
    write_json(out / f"{stem}_summary.json", summary)
    if args.json:
        print(dumps_json(summary))
        return 0
    c = res.system.contact
    print(f"{res.name}: {res.dofs} DOFs, friction {c.friction}, readings {res.settings.readings.name}, "
          f"{len(res.verdicts)} doublets in {res.settings.band_hz[0]:g}..{res.settings.band_hz[1]:g} Hz")
    hdr = (f"{'n':>2} {'m':>2} {'f_low [Hz]':>15} {'split [%]':>19} {'estimate [%]':>12} {'exponent [1/s]':>20} "
           f"{'zeta':>10} {'verdict':>9} {'mu_crit':>8} {'mu_crit paper-model':>19} {'N-mode exp.':>11}")
    print(hdr)
    for v in res.verdicts:
        print(f"{v.n:>2} {v.m:>2} {v.f_low_hz:>8.2f}+-{v.frequency_error_hz:<5.2g} {v.split_percent:>9.4f}+-{v.split_error_percent:<8.1g} "
              f"{v.split_estimate_percent:>12.4f} {v.floquet_exponent:>11.4g}+-{v.exponent_error:<7.1g} {v.damping_ratio:>10.3g} "
              f"{v.verdict.upper() if v.verdict == 'unstable' else v.verdict:>9} {v.critical_friction:>8.4f} {v.analytic_critical_friction:>19.4f}"
              f" {v.n_mode_floquet_exponent:>11.4g}")
    print("+- : estimated discretisation errors (exponent: step halving; frequency, split: one coarser mesh); "
          "'marginal' = exponent within its error of zero")
    if res.n_mode_dominant:
        parts = ", ".join(f"{g} {100 * p:.1f} %" for g, p in sorted(res.n_mode_participation.items(), key=lambda kv: -kv[1])[:4])
        print(f"N-mode model: largest exponent {res.n_mode_exponent:.4g} 1/s; participation in that Floquet mode: {parts}")
    print(f"wrote {nc}, {summary['figure']}; total {res.timings.get('total', float('nan')):.1f} s")
    return 0
