"""Benchmark: samples per minute of the five-bolt tolerance study on 1 and 2 workers, local and Dask.

Runs ``examples/studies/five_bolt_tolerance.toml`` (its tolerances, mesh and
band; ``--samples`` of them) four times: local processes and a Dask
``LocalCluster`` on loopback, each with 1 and 2 workers, and prints samples
per minute and the speed-up against the 1-worker local run of the same
invocation (the baseline).  The local timings include starting the worker
processes (spawn); the Dask ones do not include starting the cluster (a
standing cluster).  It also checks that all four runs give the same numbers.

Wall times on the shared 2-core machine vary with other load (the load
average is printed).  Local workers get ``CPUs // workers`` BLAS threads
each, Dask's nanny gives its workers 1.

Run::

    python benchmarks/bench_study.py               # 8 samples per run
    python benchmarks/bench_study.py --samples 16
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "examples/studies/five_bolt_tolerance.toml"


def _numbers(res) -> str:
    return json.dumps([{k: v for k, v in r.items() if k != "seconds"} for r in res.records])


def cpu_since(c0) -> float:
    """CPU seconds of this process and its finished children (the workers, once their pool has closed) since ``c0``."""
    c = os.times()
    return (c.user - c0.user) + (c.system - c0.system) + (c.children_user - c0.children_user) + (c.children_system - c0.children_system)


def timed(study, executor, out: Path) -> tuple[float, object, object]:
    from discsqueal.study import run_study

    t0, c0 = time.perf_counter(), os.times()
    res = run_study(study, executor, out=out, write=False)
    return time.perf_counter() - t0, res, c0


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args(argv)

    from distributed import Client, LocalCluster

    from discsqueal.files.study import read_study
    from discsqueal.study import DaskExecutor, LocalExecutor

    study = read_study(STUDY).with_(samples=args.samples)
    load0 = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in args.workers:
            with LocalExecutor(workers=k) as ex:
                dt, res, c0 = timed(study, ex, Path(tmp) / f"local{k}")
            rows.append(("local", k, dt, res, cpu_since(c0)))
            with LocalCluster(n_workers=k, threads_per_worker=1, processes=True, host="127.0.0.1",
                              dashboard_address=None) as cluster, Client(cluster) as client:
                dt, res, c0 = timed(study, DaskExecutor(client=client), Path(tmp) / f"dask{k}")
            rows.append(("dask", k, dt, res, cpu_since(c0)))  # includes the workers' idle CPU until the cluster closes
    base = rows[0][2]
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"five-bolt tolerance study, {args.samples} samples, {rows[0][3].fe_solves} FE solves per run; "
          f"{os.cpu_count()} CPUs, load average before {load0}, after {load}")
    print(f"{'executor':>8} {'workers':>7} {'time [s]':>9} {'samples/min':>11} {'speed-up':>8} {'CPU s/sample':>12} {'cores used':>10}")
    for name, k, dt, _, cpu in rows:
        print(f"{name:>8} {k:>7} {dt:>9.1f} {60 * args.samples / dt:>11.2f} {base / dt:>8.2f} {cpu / args.samples:>12.2f} "
              f"{cpu / dt:>10.2f}")
    same = len({_numbers(r[3]) for r in rows}) == 1
    print(f"identical numbers across all runs: {same}")


if __name__ == "__main__":
    main()
