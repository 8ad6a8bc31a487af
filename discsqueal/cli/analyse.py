"""``discsqueal analyse DISC.toml [CONDITIONS.toml]``: geometry to squeal verdict."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any

from ..errors import FileFormatError, ParameterError
from ..output import dumps_json
from .common import add_allow_large, add_plate_theory_option, add_report_option, command_line, plate_theory_from, report_path, say

__all__ = ["DEFAULT_WORKERS", "add_parser", "load_inputs"]

#: Default ``--workers``: at most this many (a rung's scan has 11 frictions and a search step one spectrum per
#: crossing doublet, so more workers mostly idle), never more than the CPUs.
DEFAULT_WORKERS = 4


def add_parser(sub: Any) -> None:
    a = sub.add_parser("analyse", help="geometry to squeal verdict: FE modes, splits, reduced models, Floquet")
    a.add_argument("disc", help="disc TOML file (may carry [contact], [operation], [analysis])")
    a.add_argument("conditions", nargs="?", help="TOML file with [contact], [operation], [analysis] (if not in the disc file)")
    a.add_argument("--out", default="results", help="output folder (netCDF, JSON, PNG)")
    a.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    a.add_argument("--quiet", action="store_true", help="no progress output")
    add_plate_theory_option(a, "mindlin", "")
    add_report_option(a)
    add_allow_large(a)
    a.add_argument("--no-cache", action="store_true", help="solve the FE modes even if the FE cache holds them")
    a.add_argument("--workers", type=int,
                   help=f"local worker processes for the N-mode ladder's spectra (default: the CPUs, at most "
                        f"{DEFAULT_WORKERS}: a search step has few independent spectra; started only for models of "
                        f"30 modes or more; 1: in this process)")
    a.set_defaults(func=run)


class _LazyPool:
    """Local worker processes started on first use (the N-mode ladder's spectra of a large model), closed by
    :meth:`close`: an analysis that never needs them pays no start-up."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._pool: Any = None

    def run(self, fn: Any, items: Any) -> Any:
        if self._pool is None:
            from ..study.executors import LocalExecutor

            self._pool = LocalExecutor(self.workers)
        return self._pool.run(fn, items)

    def close(self, interrupted: bool = False) -> None:
        """Shut the workers down (after Ctrl-C: stop them now instead of letting their spectra finish)."""
        if self._pool is not None:
            if interrupted:
                self._pool.terminate()
            self._pool.close()
            self._pool = None


def load_inputs(disc: str, conditions: str | None) -> tuple[Any, Any]:
    """(disc file, conditions) checked against each other before any meshing."""
    from ..files.conditions import CONDITION_SECTIONS, merge_conditions, parse_conditions
    from ..files.disc import read_disc
    from ..files.toml import TomlReader, decode, read_text
    from ..parameters import BrakeSystem

    df = read_disc(disc)
    if conditions is not None:
        # the disc file's own condition sections and the conditions file, merged key by key; a quantity
        # set in both with different values is refused (files.conditions.merge_conditions)
        cdoc = decode(read_text(conditions, "conditions file"), str(conditions))
        TomlReader(str(conditions)).sections(cdoc, CONDITION_SECTIONS, "conditions file")
        merged, source = merge_conditions(df.extra, str(disc), cdoc, str(conditions))
        cond = parse_conditions(merged, source, strict=False)
    else:
        if "contact" not in df.extra:
            raise FileFormatError(f"{disc}: no [contact] section: add [contact] and [operation] to the disc file "
                                  "or give a conditions file as the second argument")
        cond = parse_conditions(df.extra, str(disc), strict=False)
    try:
        BrakeSystem(disc=df.geometry.disc, contact=cond.contact, operation=cond.operation)
    except ParameterError as exc:
        raise FileFormatError(f"{cond.source}: [contact]: {_in_file_units(exc, df.geometry.disc)}") from None
    from ..files.limits import check_fe

    st = cond.analysis
    check_fe(df.geometry, df.mesh, fe_top_hz(st), st.element, source=str(disc))
    return df, cond


def fe_top_hz(st: Any) -> float:
    """Top of the FE solve of an analysis (the N-mode ladder's largest cutoff, else the band's top)."""
    return st.solve_top_hz if st.n_mode else 1.03 * st.band_hz[1]


def _in_file_units(exc: ParameterError, disc: Any) -> str:
    """A contact-radius error in the unit and key of the file (mm), not in the SI the check uses."""
    from ..quantities import QUANTITIES

    names = {"contact.inner_radius": "contact_inner_radius", "contact.outer_radius": "contact_outer_radius"}
    if exc.name not in names:
        return str(exc)
    q = QUANTITIES[names[exc.name]]
    a, b = (q.from_si(x) for x in (disc.inner_radius, disc.outer_radius))
    value = q.from_si(float(exc.value))
    return (f"{q.key} = {value:.6g} {q.unit} is invalid: the pad must lie on the disc, between the inner radius "
            f"{a:.6g} {q.unit} and the outer radius {b:.6g} {q.unit}")


def run(args: argparse.Namespace) -> int:
    from ..analysis.pipeline import ANALYSE_PLATE_THEORY, analyse
    from ..output import save_figure, write_json, write_netcdf
    from ..plotting import plot_verdicts

    report = report_path(args)
    from ..output import check_output_folder

    df, cond = load_inputs(args.disc, args.conditions)
    check_output_folder(args.out)  # before the FE solve, not after it
    from ..files.limits import check_workers

    if args.workers is not None and args.workers < 1:
        raise ParameterError("--workers", args.workers, "", ">= 1 (1: in this process)")
    workers = check_workers(args.workers if args.workers is not None else min(os.cpu_count() or 1, DEFAULT_WORKERS))
    quiet = args.quiet or args.json
    theory = plate_theory_from(args, df.plate_theory, ANALYSE_PLATE_THEORY)
    emit = say("analyse", quiet)  # one clock for every stage
    fe = None
    if report is not None:  # the report draws the mode shapes: keep the FE stage
        from ..analysis.pipeline import fe_stage

        st = cond.analysis
        fe = fe_stage(df.geometry, mesh_settings=df.mesh, band_hz=st.band_hz, element=st.element,
                      progress=emit, top_hz=st.solve_top_hz if st.n_mode else None, plate_theory=theory,
                      cache=not args.no_cache)
    pool = _LazyPool(workers)
    try:
        res = analyse(df.geometry, cond, mesh_settings=df.mesh, progress=emit, fe=fe, plate_theory=theory,
                      cache=not args.no_cache, pool=pool)
    except KeyboardInterrupt:
        pool.close(interrupted=True)  # stop the workers now; the finally below is then a no-op
        raise
    finally:
        pool.close()
    out = Path(args.out)
    stem = Path(args.disc).stem
    nc = write_netcdf(out / f"{stem}.nc", res.to_xarray())
    summary = res.summary()
    summary["results_file"] = str(nc)
    summary["figure"] = str(save_figure(out / f"{stem}_verdicts.png", plot_verdicts(res)[0].figure))
    if report is not None:
        summary["report"] = str(write_analysis_report(report, res, df.geometry, fe, args))
    write_json(out / f"{stem}_summary.json", summary)
    if args.json:
        print(dumps_json(summary))
        return 0
    print_result(res)
    if report is not None:
        print(f"wrote report {summary['report']}")
    print(f"wrote {nc}, {summary['figure']}; total {res.timings.get('total', float('nan')):.1f} s")
    return 0


def report_inputs(args: argparse.Namespace) -> list[Any]:
    """The disc and conditions files as written, for a report."""
    from ..report import input_rows

    files = [input_rows("disc", args.disc)]
    if getattr(args, "conditions", None):
        files.append(input_rows("conditions", args.conditions))
    return files


def write_analysis_report(path: str, res: Any, geometry: Any, fe: Any, args: argparse.Namespace) -> Any:
    from ..report import analysis_report, write_report

    return write_report(path, analysis_report(res, geometry, fe=fe, inputs=report_inputs(args), command=command_line(args)))


def _f(x: float, fmt: str) -> str:
    return "-" if x is None or x != x else format(x, fmt)


def _pm(value: float, error: float) -> str:
    """``+-error`` (9 characters) after a finite value with an estimated error, blanks otherwise."""
    return f"+-{error:<7.1g}" if math.isfinite(value) and math.isfinite(error) else " " * 9


def print_result(res: Any) -> None:
    """The verdict first (one sentence), the evidence after it."""
    c = res.system.contact
    print(f"VERDICT: {res.name}: {res.statement}")
    rd = res.settings.readings.name
    print(f"  {res.plate_theory.capitalize()} plate theory, friction {c.friction}, readings {rd} "
          f"({'the physical default' if rd == 'derived' else 'the paper figures'}), {res.dofs} FE DOFs, doublets analysed: {len(res.verdicts)} in {res.settings.band_hz[0]:g}..{res.settings.band_hz[1]:g} Hz")
    v = res.verdict
    if v is not None:
        print("  mode-count ladder (N-mode model; rung 0 = each doublet's 2x2 model):")
        print(f"    {'modes':>5} {'cutoff [Hz]':>11} {'critical friction':>17} {'exponent at friction [1/s]':>27}")
        for s in v.ladder:
            print(f"    {s.modes:>5} {_f(s.cutoff_hz, '11.0f'):>11} {_f(s.critical_friction, '17.4f'):>17} "
                  f"{_f(s.floquet_exponent, '27.4g'):>27}")
        for u in v.unstable:
            parts = ", ".join(f"{g} {100 * p:.1f} %" for g, p in sorted(u.participation.items(), key=lambda kv: -kv[1])[:4])
            print(f"  unstable Floquet mode: driven by {u.driver}, heard at {u.frequency_hz:.1f} Hz beside the pad, "
                  f"growth {u.growth_rate_per_s:+.2f} 1/s (damping ratio {u.damping_ratio:.2e}); participation: {parts}")
    for note in res.notes:
        print(f"  note: {note}")
    print("  per doublet (explanation columns):")
    hdr = (f"  {'n':>2} {'m':>2} {'f_low [Hz]':>15} {'split [%]':>19} {'estimate [%]':>12} {'2x2 exponent [1/s]':>20} "
           f"{'2x2':>9} {'mu_crit 2x2':>11} {'paper model':>11} {'CEA [1/s]':>10} {'N-mode exp.':>11} {'N-mode mu_crit':>22}")
    print(hdr)
    for d in res.verdicts:
        print(f"  {d.n:>2} {d.m:>2} {d.f_low_hz:>8.2f}+-{d.frequency_error_hz:<5.2g} {d.split_percent:>9.4f}+-{d.split_error_percent:<8.1g} "
              f"{d.split_estimate_percent:>12.4f} {d.floquet_exponent:>11.4g}+-{d.exponent_error:<7.1g} "
              f"{d.verdict:>9} {_f(d.critical_friction, '11.4f'):>11} {_f(d.analytic_critical_friction, '11.4f'):>11} "
              f"{d.cea_max_real:>10.4g} {_f(d.n_mode_floquet_exponent, '11.4g'):>11} "
              f"{_f(d.n_mode_critical_friction, '13.4f'):>13}{_pm(d.n_mode_critical_friction, d.n_mode_critical_friction_error)}")
    crit_words = (f"'-' in a critical-friction column = none up to friction_max {res.settings.friction_max:g} (stable at "
                  "every friction up to it)" if res.settings.critical_friction
                  else "critical friction not computed ([analysis] critical_friction = false)")
    print("  +- : estimated discretisation errors (exponent: step halving; frequency, split: one coarser mesh; "
          "N-mode mu_crit: the search's bracket, the zero continued from it and the time steps; "
          f"nan: not estimated, inf: not resolved); {crit_words}")
    from ..quantities import glossary_line

    print("  " + glossary_line("Floquet exponent", "verdict", "critical friction", "CEA", "N-mode model"))
