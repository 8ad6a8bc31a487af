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

``--compare`` instead runs the old and the new FE path against each other
(issue 13): in this process, one core, BLAS pinned, the same samples --
baseline with every disc meshed anew, the ARPACK eigensolver
(``method="legacy"``), the inertia integrals by bilinear-form assembly and the
analytic roots rescanned, new with the nominal mesh morphed onto each disc and
the nominal modes as the starting block, the block solver, the quadrature-point
integrals and the memoised roots --
prints samples per minute of each, the ratio and the largest differences of
the sampled numbers; then local worker processes (``--workers``, default 2;
worker start-up included, paid once per study), meshing anew (the default)
and with ``--morph`` (issue 13's target: 100 samples/min on 2 cores).

Run::

    python benchmarks/bench_study.py               # 8 samples per run
    python benchmarks/bench_study.py --samples 16
    python benchmarks/bench_study.py --compare --samples 16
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


def _legacy(on: bool) -> None:
    """Switch the FE path of this process to the pre-issue-13 kernels (baseline) or back."""
    from discsqueal.fem import analytic, eigen
    from discsqueal.reduced import fe_projection

    eigen.shift_invert_modes.__kwdefaults__["method"] = "legacy" if on else "block"
    fe_projection.fe_inertia_integrals.__kwdefaults__["method"] = "assembly" if on else "fields"
    if on:
        analytic._ROOTS.clear()  # noqa: SLF001


def _compare(study, workers: list[int]) -> None:
    import numpy as np
    from threadpoolctl import threadpool_limits

    from discsqueal.fem import analytic
    from discsqueal.study import LocalExecutor, run_study
    from discsqueal.study.executors import SerialExecutor

    n = study.samples
    with tempfile.TemporaryDirectory() as tmp, threadpool_limits(limits=1, user_api="blas"):
        run_study(study.with_(samples=1), SerialExecutor(), out=Path(tmp) / "warm", write=False)  # imports
        rows = {}
        for label, legacy in (("baseline", True), ("new", False)):
            _legacy(legacy)
            scan = analytic._lambda_roots
            if legacy:  # rescan the roots on every call, as before the memo
                analytic._lambda_roots = analytic._scan_roots  # noqa: SLF001
            c0 = time.process_time()
            res = run_study(study, SerialExecutor(), out=Path(tmp) / label, write=False, morph=not legacy)
            rows[label] = (time.process_time() - c0, res)
            analytic._lambda_roots = scan
        _legacy(False)
        par = []
        for k in workers:
            for morph in (False, True):
                with LocalExecutor(workers=k) as ex:
                    t0 = time.perf_counter()
                    res = run_study(study, ex, out=Path(tmp) / f"local{k}{morph}", write=False, morph=morph)
                    par.append((k, morph, time.perf_counter() - t0, res))
    (cb, rb), (cn, rn) = rows["baseline"], rows["new"]
    print(f"five-bolt tolerance study, {n} samples, {rn.fe_solves} FE solves; load average {os.getloadavg()[0]:.1f}")
    print(f"one core, in process (CPU):  baseline {cb:.1f} s = {60 * n / cb:.1f} samples/min,  new {cn:.1f} s = "
          f"{60 * n / cn:.1f} samples/min,  ratio new / baseline {cn / cb:.2f}")
    diffs = {}
    same = total = 0
    for a, b in zip(rb.records, rn.records):
        va_, vb_ = [v.get("verdict") for v in a["verdicts"]], [v.get("verdict") for v in b["verdicts"]]
        same += sum(x == y for x, y in zip(va_, vb_))
        total += len(va_)
        for va, vb in zip(a["verdicts"], b["verdicts"]):
            for key in ("f_low_hz", "split_percent", "floquet_exponent"):
                if key in va and isinstance(va[key], float) and np.isfinite(va[key]):
                    d = abs(vb[key] - va[key]) / max(abs(va[key]), 1e-300)
                    diffs[key] = max(diffs.get(key, 0.0), d)
    print("largest relative differences baseline (meshed anew) / new (morphed): "
          + ", ".join(f"{k} {v:.1e}" for k, v in diffs.items()) + f"; verdicts equal in {same} of {total} doublets")
    print("  (the baseline meshes every disc anew, the new path morphs the nominal mesh: they agree within the FE "
          "error, tests/test_morph.py)")
    for k, morph, dt, res in par:
        print(f"local x {k} workers, {'morphed (--morph)' if morph else 'meshed anew (default)'}, wall, worker start-up "
              f"included: {dt:.1f} s = {60 * n / dt:.1f} samples/min")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--workers", type=int, nargs="+", default=None)
    ap.add_argument("--compare", action="store_true", help="old against new FE path (issue 13)")
    args = ap.parse_args(argv)
    if args.compare:
        from discsqueal.files.study import read_study

        _compare(read_study(STUDY).with_(samples=args.samples), args.workers or [2])
        return
    args.workers = args.workers or [1, 2]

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
