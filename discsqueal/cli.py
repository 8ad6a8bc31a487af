"""Command line: ``discsqueal <command> ...`` (one function per subcommand).

Every command that reports numbers takes ``--json`` and then prints exactly one
JSON object on stdout.  Bad input exits with status 2 and one line on stderr.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Sequence

from .errors import DiscsquealError, FileFormatError, ParameterError
from .output import dumps_json


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line (exit 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _stderr_progress(label: str, quiet: bool):
    """A tqdm progress bar on stderr, or nothing."""
    if quiet:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return None
    bar = {"b": None}

    def cb(done: int, total: int) -> None:
        if total <= 0:
            return
        if bar["b"] is None:
            bar["b"] = tqdm(total=total, desc=label, file=sys.stderr, leave=False, disable=None)
        bar["b"].n = done
        bar["b"].refresh()
        if done >= total:
            bar["b"].close()
            bar["b"] = None

    return cb


# -- shared options -----------------------------------------------------------

def _add_system_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("system (defaults: the preset)")
    g.add_argument("--preset", default="seo-kang-2025", help="named parameter set (default: seo-kang-2025, the paper's Table 1)")
    g.add_argument("--mu", type=float, help="friction coefficient (default 0.5)")
    g.add_argument("--angle-deg", type=float, help="contact angle theta_c in deg (Table 1: 40)")
    g.add_argument("--kc", type=float, help="contact stiffness k_c in N/m^3 (Table 1: 0.35e11)")
    g.add_argument("--po", type=float, help="contact pre-stress p_o in Pa (default 8e5 = 8 bar)")
    g.add_argument("--speed", type=float, help="rotation speed Omega in rad/s (Table 1: 3)")
    g.add_argument("--contact-inner-mm", type=float, help="r_i in mm (Table 1: 90)")
    g.add_argument("--contact-outer-mm", type=float, help="r_o in mm (Table 1: 150)")
    g.add_argument("--readings", default="derived", help="model readings preset: derived (default) or paper")


def _add_floquet_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("Floquet integration")
    g.add_argument("--steps", type=int, default=720, help="time steps per revolution (default 720, as the paper)")
    g.add_argument("--method", default="piecewise", help="piecewise (paper), magnus4 or interaction")
    g.add_argument("--sample", default="left", help="piecewise sampling: left (paper) or midpoint")


def _system_from_args(args: argparse.Namespace):
    from .parameters import Operation, preset

    sysm = preset(args.preset)
    changes = {}
    if args.mu is not None:
        changes["friction"] = args.mu
    if args.angle_deg is not None:
        if not 0 < args.angle_deg < 360:
            raise ParameterError("--angle-deg", args.angle_deg, "deg", "(0, 360)")
        changes["angle"] = math.radians(args.angle_deg)
    if args.kc is not None:
        changes["stiffness"] = args.kc
    if args.po is not None:
        changes["pre_stress"] = args.po
    if args.contact_inner_mm is not None:
        changes["inner_radius"] = args.contact_inner_mm / 1000.0
    if args.contact_outer_mm is not None:
        changes["outer_radius"] = args.contact_outer_mm / 1000.0
    if changes:
        sysm = sysm.with_contact(**changes)
    if args.speed is not None:
        sysm = sysm.with_(operation=Operation(speed=args.speed))
    return sysm


def _settings_from_args(args: argparse.Namespace):
    from .floquet.maps import FloquetSettings

    return FloquetSettings(steps=args.steps, method=args.method, sample=args.sample, over="minimal")


# -- commands -------------------------------------------------------------------

def cmd_modes(args: argparse.Namespace) -> int:
    if args.disc is not None:
        from .fem.report import fe_modes_command

        return fe_modes_command(args)
    from .fem.analytic import analytic_modes
    from .parameters import preset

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


def cmd_stability(args: argparse.Namespace) -> int:
    from .floquet.result import floquet_analysis
    from .reduced.doublet import doublet_system
    from .reduced.readings import readings_preset

    sysm = _system_from_args(args)
    readings = readings_preset(args.readings)
    st = _settings_from_args(args)
    if not -100 < args.split < 100:
        raise ParameterError("--split", args.split, "%", "(-100, 100)")
    ps = doublet_system(sysm, args.n, args.split, readings=readings)
    res = floquet_analysis(ps, st.steps, method=st.method, sample=st.sample, form=readings.state_form, over="minimal",
                           error_estimate=True)
    from .floquet.maps import ROUNDOFF
    from .pipeline import classify

    err = float(res.error_estimate)
    verdict = classify(float(res.floquet_exponent), err, ROUNDOFF * float(ps.reference_frequency))
    out = {
        "n": args.n,
        "split_percent": args.split,
        "friction": sysm.contact.friction,
        "readings": readings.name,
        "steps": st.steps,
        "method": st.method,
        "spectral_radius": float(res.spectral_radius),
        "log_spectral_radius": float(res.log_spectral_radius),
        **res.to_dict(),
        "verdict": verdict,
    }
    if args.json:
        print(dumps_json(out))
    else:
        print(f"n = {args.n}, split = {args.split} %, mu = {sysm.contact.friction}, readings = {readings.name}")
        print(f"  Floquet exponent   {out['floquet_exponent']:.6g} +- {err:.2g} 1/s (error estimate: step halving)")
        print(f"  spectral radius    {res.log_spectral_radius:.6g} (log, over one revolution)")
        print(f"  damping ratio      {out['damping_ratio']:.4g}")
        print(f"  verdict            {verdict.upper() if verdict == 'unstable' else verdict}")
    return 0


def _parse_axis(text: str, flag: str) -> tuple[str, "object"]:
    import numpy as np

    from .floquet.maps import AXES

    parts = text.split(":")
    if len(parts) != 4:
        raise ParameterError(flag, text, "", "NAME:START:STOP:COUNT, e.g. split:0:1:41")
    name = parts[0]
    if name not in AXES:
        raise ParameterError(flag, name, "", "one of " + ", ".join(AXES))
    try:
        lo, hi, cnt = float(parts[1]), float(parts[2]), int(parts[3])
    except ValueError:
        raise ParameterError(flag, text, "", "NAME:START:STOP:COUNT with numbers") from None
    if cnt < 1 or cnt > 2001:
        raise ParameterError(flag + " count", cnt, "", "[1, 2001]")
    return name, np.linspace(lo, hi, cnt)


def cmd_map(args: argparse.Namespace) -> int:
    from .floquet.maps import stability_map
    from .output import save_figure, write_netcdf
    from .reduced.readings import readings_preset

    sysm = _system_from_args(args)
    readings = readings_preset(args.readings)
    st = _settings_from_args(args)
    x = _parse_axis(args.x, "--x")
    y = _parse_axis(args.y, "--y")
    out = Path(args.out)
    smap = stability_map(sysm, args.n, x, y, readings=readings, settings=st,
                         progress=_stderr_progress(f"map n={args.n}", args.quiet or args.json))
    stem = out / f"map_n{args.n}_{x[0]}_{y[0]}"
    nc = write_netcdf(stem.with_suffix(".nc"), smap.to_xarray())
    from .plotting import plot_stability_map

    fig = plot_stability_map(smap).figure
    png = save_figure(stem.with_suffix(".png"), fig)
    import numpy as np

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


def cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce

    summary = reproduce(Path(args.out), quick=args.quick, progress=not (args.quiet or args.json))
    if args.json:
        print(dumps_json(summary))
    else:
        for line in summary["lines"]:
            print(line)
    return 0


def cmd_analyse(args: argparse.Namespace) -> int:
    import sys as _sys

    from .conditions import parse_conditions, read_conditions
    from .meshes.discfile import read_disc
    from .output import save_figure, write_json, write_netcdf
    from .pipeline import analyse

    df = read_disc(args.disc)
    if args.conditions is not None:
        cond = read_conditions(args.conditions)
    else:
        if "contact" not in df.extra:
            raise FileFormatError(f"{args.disc}: no [contact] section: add [contact] and [operation] to the disc file "
                                  "or give a conditions file as the second argument")
        cond = parse_conditions(df.extra, str(args.disc))
    from .parameters import BrakeSystem

    try:  # check the contact against this disc before any meshing
        BrakeSystem(disc=df.geometry.disc, contact=cond.contact, operation=cond.operation)
    except ParameterError as exc:
        raise FileFormatError(f"{cond.source}: [contact]: {exc}") from None
    quiet = args.quiet or args.json
    say = None if quiet else (lambda msg: print(f"  {msg} ...", file=_sys.stderr, flush=True))
    res = analyse(df.geometry, cond, mesh_settings=df.mesh, progress=say)
    out = Path(args.out)
    stem = out / (Path(args.disc).stem)
    nc = write_netcdf(stem.with_suffix(".nc"), res.to_xarray())
    summary = res.summary()
    summary["results_file"] = str(nc)
    from .plotting import plot_verdicts

    fig = plot_verdicts(res).figure
    summary["figure"] = str(save_figure(out / f"{Path(args.disc).stem}_verdicts.png", fig))
    write_json(out / f"{Path(args.disc).stem}_summary.json", summary)
    if args.json:
        print(dumps_json(summary))
        return 0
    c = res.system.contact
    print(f"{res.name}: {res.dofs} DOFs, mu = {c.friction}, readings = {res.settings.readings.name}, "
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


def cmd_study(args: argparse.Namespace) -> int:
    from .study import make_executor, read_study, run_study

    study = read_study(args.study)
    if args.check:
        print(f"{args.study}: valid: {study.n_samples} samples ({len(study.grid)} grid points x {study.samples}), seed {study.seed}")
        return 0
    bar = _stderr_progress("samples", args.quiet or args.json)
    with make_executor(workers=args.workers, scheduler=args.scheduler, scheduler_file=args.scheduler_file) as ex:
        res = run_study(study, ex, resume=args.resume, restart=args.restart, out=args.out, progress=bar)
    if args.json:
        print(dumps_json({**res.report.to_dict(), "files": res.files, "fe_solves": res.fe_solves,
                          "computed": res.computed, "resumed": res.resumed, "seconds": res.seconds}))
        return 0
    rep = res.report
    print(f"{rep.name}: {rep.samples} samples ({res.resumed} from the journal, {res.computed} computed, "
          f"{rep.failed} failed), {res.fe_solves} FE solves, {res.seconds:.1f} s on {res.executor} x {res.workers}")
    for s in rep.statistics:
        where = ", ".join(f"{k} = {v:g}" for k, v in rep.grid[s.grid_point].items())
        top = s.sensitivity[0] if s.sensitivity else ("-", float("nan"))
        print(f"  {where + ': ' if where else ''}n = {s.n}, m = {s.m}: P(unstable) = {s.probability:.3f} "
              f"[{s.ci_low:.3f}, {s.ci_high:.3f}] ({s.unstable}/{s.valid}), split median {s.split_quantiles[1]:.4f} %, "
              f"exponent median {s.exponent_quantiles[1]:.4g} 1/s, most sensitive: {top[0]} (rho = {top[1]:.2f})")
    for e, c in rep.errors:
        print(f"  {c} failed: {e}")
    print("wrote " + ", ".join(res.files.values()))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="discsqueal", description="Brake squeal of slightly asymmetric rotating discs.")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, required=True)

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
    m.set_defaults(func=cmd_modes)

    s = sub.add_parser("stability", help="Floquet stability of one doublet")
    s.add_argument("--n", type=int, required=True, help="nodal diameters of the doublet")
    s.add_argument("--split", type=float, default=0.0, help="frequency split eps_n in percent")
    _add_system_options(s)
    _add_floquet_options(s)
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_stability)

    mp = sub.add_parser("map", help="stability map of one doublet over two parameters")
    mp.add_argument("--n", type=int, required=True)
    mp.add_argument("--x", default="split:0:1:41", help="NAME:START:STOP:COUNT (split %%, friction, angle deg, stiffness N/m^3, pre_stress Pa)")
    mp.add_argument("--y", default="friction:0:1:41")
    mp.add_argument("--out", default="out", help="output folder (netCDF + PNG)")
    _add_system_options(mp)
    _add_floquet_options(mp)
    mp.add_argument("--json", action="store_true")
    mp.add_argument("--quiet", action="store_true")
    mp.set_defaults(func=cmd_map)

    a = sub.add_parser("analyse", help="geometry to squeal verdict: FE modes, splits, reduced models, Floquet")
    a.add_argument("disc", help="disc TOML file (may carry [contact], [operation], [analysis])")
    a.add_argument("conditions", nargs="?", help="TOML file with [contact], [operation], [analysis] (if not in the disc file)")
    a.add_argument("--out", default="results", help="output folder (netCDF, JSON, PNG)")
    a.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    a.add_argument("--quiet", action="store_true", help="no progress output")
    a.set_defaults(func=cmd_analyse)

    r = sub.add_parser("reproduce", help="the paper's Table 2, Fig. 3 and Figs. 4-6 into a folder")
    r.add_argument("--out", default="reproduction")
    r.add_argument("--quick", action="store_true", help="coarse grids (seconds, for tests)")
    r.add_argument("--json", action="store_true")
    r.add_argument("--quiet", action="store_true")
    r.set_defaults(func=cmd_reproduce)

    st = sub.add_parser("study", help="tolerance (Monte Carlo) and parameter studies from a study file")
    st.add_argument("study", help="study TOML file (see docs/studies.md)")
    st.add_argument("--out", help="output folder (default: [study].out or <study>_study)")
    st.add_argument("--resume", action="store_true", help="continue the journal of an interrupted run")
    st.add_argument("--restart", action="store_true", help="discard an existing journal and start afresh")
    st.add_argument("--workers", type=int, help="local worker processes (default: all CPUs; 0: in this process)")
    st.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster at this scheduler address")
    st.add_argument("--scheduler-file", metavar="PATH", help="run on the Dask cluster of this scheduler file")
    st.add_argument("--check", action="store_true", help="validate the study file and stop")
    st.add_argument("--json", action="store_true", help="print the statistics as one JSON object")
    st.add_argument("--quiet", action="store_true", help="no progress output")
    st.set_defaults(func=cmd_study)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage errors (2) and --help (0), as return codes for main([...])
        return int(exc.code or 0)
    try:
        return int(args.func(args) or 0)
    except DiscsquealError as exc:
        msg = str(exc).replace("\n", " ")
        print(f"discsqueal {args.command}: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"discsqueal {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
