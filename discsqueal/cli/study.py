"""``discsqueal study STUDY.toml``: tolerance and parameter studies, locally or on Dask."""

from __future__ import annotations

import argparse
from typing import Any

from ..output import dumps_json
from .common import progress_bar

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
    st.add_argument("--check", action="store_true", help="validate the study file and stop")
    st.add_argument("--remesh", action="store_true",
                    help="mesh every perturbed disc anew instead of morphing the nominal mesh (slower; same within the FE error)")
    st.add_argument("--json", action="store_true", help="print the statistics as one JSON object")
    st.add_argument("--quiet", action="store_true", help="no progress output")
    st.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..files.study import read_study
    from ..plotting import write_study_figures
    from ..study import make_executor, run_study

    study = read_study(args.study)
    if args.check:
        print(f"{args.study}: valid: {study.n_samples} samples ({len(study.grid)} grid points x {study.samples}), seed {study.seed}")
        return 0
    bar = progress_bar("samples", args.quiet or args.json)
    with make_executor(workers=args.workers, scheduler=args.scheduler, scheduler_file=args.scheduler_file) as ex:
        res = run_study(study, ex, resume=args.resume, restart=args.restart, out=args.out, progress=bar,
                        figures=write_study_figures, morph=not args.remesh)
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
