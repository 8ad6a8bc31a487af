"""``discsqueal study STUDY.toml``: tolerance and parameter studies, locally or on Dask."""

from __future__ import annotations

import argparse
from typing import Any

from ..output import dumps_json
from .common import add_allow_large, add_report_option, command_line, progress_bar, report_path

__all__ = ["add_parser"]


def add_parser(sub: Any) -> None:
    st = sub.add_parser("study", help="tolerance (Monte Carlo) and parameter studies from a study file")
    st.add_argument("study", help="study TOML file (see docs/studies.md)")
    st.add_argument("--out", help="output folder (default: [study].out or <study>_study)")
    st.add_argument("--resume", action="store_true", help="continue the journal of an interrupted run")
    st.add_argument("--restart", action="store_true", help="discard an existing journal and start afresh")
    st.add_argument("--workers", type=int, help="local worker processes (default: all CPUs; 0: in this process)")
    st.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster at this scheduler address")
    st.add_argument("--scheduler-file", metavar="PATH", help="run on the Dask cluster of this scheduler file")
    st.add_argument("--connect-timeout", type=float, default=30.0, metavar="S",
                    help="seconds to wait for the Dask scheduler or its scheduler file (default 30)")
    st.add_argument("--check", action="store_true", help="validate the study file and stop")
    st.add_argument("--morph", action="store_true",
                    help="solve perturbed discs on the nominal mesh morphed onto them, warm-started from the nominal modes "
                         "(faster; agrees with meshing anew within the FE error, but not bit for bit across executors)")
    st.add_argument("--json", action="store_true", help="print the statistics as one JSON object")
    st.add_argument("--quiet", action="store_true", help="no progress output")
    add_report_option(st)
    add_allow_large(st)
    st.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..files.study import read_study
    from ..plotting import write_study_figures
    from ..files.limits import check_fe, check_workers
    from ..study import make_executor, require_feasible, run_study

    report = report_path(args)
    study = read_study(args.study)
    chk = require_feasible(study)  # every sample's complete input, no FE work; refused if none can succeed
    local = args.scheduler is None and args.scheduler_file is None
    workers = check_workers(args.workers) if local and args.workers != 0 else 1
    st = study.conditions.analysis
    # the nominal geometry's FE solve, once per worker at a time (the runner solves the band's top +3 %)
    check_fe(study.geometry, study.mesh, 1.03 * st.band_hz[1], st.element, copies=workers if local else 1,
             source=str(args.study))
    from ..output import check_output_folder
    from ..study.runner import default_out

    check_output_folder(args.out if args.out else default_out(study))
    if args.check:
        bad = f"; {chk.describe()}" if chk.n_invalid else ""
        print(f"{args.study}: valid: {chk.n_valid} of {study.n_samples} samples ({len(study.grid)} grid points x "
              f"{study.samples}), seed {study.seed}{bad}")
        return 0
    bar = progress_bar("samples", args.quiet or args.json)
    from ..errors import check_range

    timeout = check_range("--connect-timeout", args.connect_timeout, 0.0, 3600.0, "s", lo_open=True)
    with make_executor(workers=args.workers, scheduler=args.scheduler, scheduler_file=args.scheduler_file,
                       timeout=timeout) as ex:
        res = run_study(study, ex, resume=args.resume, restart=args.restart, out=args.out, progress=bar,
                        figures=write_study_figures, morph=args.morph)
    if report is not None:
        res.files["report"] = str(write_study_report(report, res, args))
    rep = res.report
    all_failed = rep.samples > 0 and rep.failed == rep.samples
    if args.json:
        print(dumps_json({**res.report.to_dict(), "files": res.files, "fe_solves": res.fe_solves,
                          "computed": res.computed, "resumed": res.resumed, "seconds": res.seconds}))
        if all_failed:
            _all_failed(rep)
        return 1 if all_failed else 0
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
    if all_failed:
        _all_failed(rep)
        return 1
    return 0


def write_study_report(path: str, res: Any, args: argparse.Namespace) -> Any:
    """The study's HTML report: the study file and the nominal disc and conditions files as written."""
    from ..report import input_rows, study_report, write_report

    import tomllib
    from pathlib import Path

    files = [input_rows("study", args.study)]
    try:
        head = tomllib.loads(Path(args.study).read_text(encoding="utf-8")).get("study", {})
    except (OSError, tomllib.TOMLDecodeError):  # already read once by read_study: cannot happen but for a race
        head = {}
    base = Path(args.study).parent
    for label, key in (("nominal disc", "disc"), ("conditions", "conditions")):
        if isinstance(head.get(key), str) and (base / head[key]).is_file():
            files.append(input_rows(label, base / head[key]))
    return write_report(path, study_report(res, inputs=files, command=command_line(args)))
#: Exit status of a study that ran but in which every sample failed (2 is for input refused before any work).
ALL_FAILED_STATUS = 1


def _all_failed(rep: Any) -> None:
    import sys

    first = rep.errors[0][0] if rep.errors else "?"
    print(f"discsqueal study: error: all {rep.samples} samples failed (first: {first}); no statistics", file=sys.stderr)
