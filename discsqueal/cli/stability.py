"""``discsqueal stability`` (one doublet at one point) and ``discsqueal map`` (a 2-D stability map)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..output import dumps_json
from ..quantities import QUANTITIES, VARIABLE
from .common import (add_allow_large, add_floquet_options, add_system_options, damping_from_args, floquet_settings, progress_bar,
                     system_from_args)

__all__ = ["add_parsers", "parse_axis"]

VERDICT_WORDS = {
    "stable": "stable (the exponent is below zero by more than its error)",
    "unstable": "UNSTABLE (squeals: the exponent exceeds zero by more than its error)",
    "marginal": "marginal (the exponent is within its error estimate of zero: refine --steps or --method)",
    "unresolved": "unresolved (the steps do not resolve the exponent: its error estimate failed its order or "
                  "consistency check, or it is not finite; raise --steps, e.g. x16, or use --method magnus4)",
}


def add_parsers(sub: Any) -> None:
    s = sub.add_parser("stability", help="Floquet stability of one doublet")
    s.add_argument("--n", type=int, required=True, help="nodal diameters of the doublet")
    add_system_options(s)
    s.add_argument("--split", type=float, default=0.0, help="frequency split eps_n in percent, (-100, 100)")
    add_floquet_options(s)
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=run_stability)

    mp = sub.add_parser("map", help="stability map of one doublet over two parameters")
    mp.add_argument("--n", type=int, required=True)
    names = ", ".join(f"{v} [{QUANTITIES[v].unit}]" if QUANTITIES[v].unit else v for v in VARIABLE).replace("%", "%%")
    mp.add_argument("--x", default="split:0:1:41", help=f"NAME:START:STOP:COUNT, NAME one of {names}")
    mp.add_argument("--y", default="friction:0:1:41")
    mp.add_argument("--out", default="out", help="output folder (netCDF + PNG)")
    add_system_options(mp)
    add_floquet_options(mp)
    mp.add_argument("--json", action="store_true")
    mp.add_argument("--quiet", action="store_true")
    add_allow_large(mp)
    mp.set_defaults(func=run_map)


def run_stability(args: argparse.Namespace) -> int:
    from ..analysis.grid import doublet_grid
    from ..errors import check_int
    from ..floquet.result import floquet_analysis
    from ..reduced.readings import readings_preset

    sysm = system_from_args(args)
    readings = readings_preset(args.readings)
    st = floquet_settings(args)
    split = QUANTITIES["split"].check(args.split, "--split")
    n = check_int("n", args.n, 1, 60)
    ps = doublet_grid(sysm, n, {"split": split}, readings=readings, damping=damping_from_args(args))
    res = floquet_analysis(ps, st, error_estimate=True)
    err = float(res.error_estimate)
    out = {
        "n": args.n,
        "split_percent": split,
        "friction": sysm.contact.friction,
        "readings": readings.name,
        "steps": st.steps,
        "method": st.method,
        "spectral_radius": float(res.spectral_radius),
        "log_spectral_radius": float(res.log_spectral_radius),
        **res.to_dict(),
    }
    if args.json:
        print(dumps_json(out))
    else:
        words = ("the physical default" if readings.name == "derived"
                 else "the readings that reproduce the paper's figures; 'derived' is the physical default")
        print(f"n = {args.n}, split = {split} %, friction = {sysm.contact.friction}, readings = {readings.name} ({words})")
        how = ("Hill harmonics K against K + 4" if st.method == "hill" else "step-halving error estimate")
        print(f"  Floquet exponent       {out['floquet_exponent']:.6g} +- {err:.2g} 1/s (growth rate of the least stable "
              f"Floquet mode; +-: {how})")
        print(f"  spectral radius        {res.spectral_radius:.6g} (largest |Floquet multiplier|: growth of a vibration "
              "over one revolution, > 1 grows)")
        print(f"  ln(spectral radius)    {res.log_spectral_radius:.6g} (its natural log; divided by the period it is the "
              "Floquet exponent)")
        print(f"  damping ratio          {out['damping_ratio']:.4g} (equivalent, of the least stable mode)")
        print(f"  verdict                {VERDICT_WORDS[str(res.verdict)]}")
    return 0


def parse_axis(text: str, flag: str) -> tuple[str, np.ndarray]:
    """``NAME:START:STOP:COUNT`` -> (registry name, values in its display unit)."""
    parts = text.split(":")
    if len(parts) != 4:
        raise ParameterError(flag, text, "", "NAME:START:STOP:COUNT, e.g. split:0:1:41")
    name = parts[0]
    if name not in VARIABLE:
        raise ParameterError(flag, name, "", "one of " + ", ".join(VARIABLE))
    try:
        lo, hi, cnt = float(parts[1]), float(parts[2]), int(parts[3])
    except ValueError:
        raise ParameterError(flag, text, "", "NAME:START:STOP:COUNT with numbers") from None
    if cnt < 1 or cnt > 2001:
        raise ParameterError(flag + " count", cnt, "", "[1, 2001]")
    q = QUANTITIES[name]
    q.check(lo, f"{flag} start")
    q.check(hi, f"{flag} stop")
    q.warn_implausible(max(lo, hi), f"{flag} {name}")
    return name, np.linspace(lo, hi, cnt)


def run_map(args: argparse.Namespace) -> int:
    from ..analysis.maps import stability_map
    from ..output import save_figure, write_netcdf
    from ..plotting import plot_stability_map
    from ..reduced.readings import readings_preset

    sysm = system_from_args(args)
    readings = readings_preset(args.readings)
    st = floquet_settings(args)
    x = parse_axis(args.x, "--x")
    y = parse_axis(args.y, "--y")
    if x[0] == y[0]:
        raise ParameterError("--y", y[0], "", f"an axis other than {x[0]!r}")
    from ..files.limits import MAX_MAP_POINTS, check_count

    check_count("--x count x --y count", len(x[1]) * len(y[1]), MAX_MAP_POINTS, "grid points (one Floquet analysis each) ")
    from ..output import check_output_folder

    out = check_output_folder(args.out)  # before the map is computed
    smap = stability_map(sysm, args.n, x, y, readings=readings, settings=st,
                         progress=progress_bar(f"map n={args.n}:", args.quiet or args.json, command="map"), damping=damping_from_args(args))
    stem = out / f"map_n{args.n}_{x[0]}_{y[0]}"
    nc = write_netcdf(stem.with_suffix(".nc"), smap.to_xarray())
    png = save_figure(stem.with_suffix(".png"), plot_stability_map(smap).figure)
    summary = {
        "n": args.n,
        "x": x[0],
        "y": y[0],
        "unstable_fraction": float(np.mean(smap.unstable)),
        "marginal_fraction": float(np.mean(smap.marginal)),
        "max_exponent_error": float(np.nanmax(smap.error)) if smap.error is not None else None,
        "max_exponent": float(np.max(smap.exponent)),
        "netcdf": str(nc),
        "figure": str(png),
    }
    if args.json:
        print(dumps_json(summary))
    else:
        print(f"wrote {nc} and {png}; unstable fraction {summary['unstable_fraction']:.3f}, "
              f"marginal (within the error estimate of zero) {summary['marginal_fraction']:.3f}, "
              f"largest exponent error estimate {summary['max_exponent_error']:.2g} 1/s")
    return 0
