"""Benchmark: the N-mode verdict's critical-friction searches, bisection against ITP refinement.

One rung of the verdict's mode-count ladder (``discsqueal analyse
examples/discs/five_bolt.toml examples/conditions/paper_pad.toml``: Mindlin FE
modes from the FE cache, or solved once), the critical friction of every
doublet of the band in the N-mode model of the first rung (35 modes by
default), run twice in this process with BLAS pinned to one thread:

* baseline: the scan cell bisected (``critical_value(..., refine="bisection")``, the search before ITP);
* new: ITP refinement (the default).

Both keep the scan (11 points) and end with the same bracket width, so the
same error bound (:func:`~discsqueal.analysis.critical.bisection_resolution`).
Each distinct friction is one Floquet spectrum of the N-mode model (memoised
per friction, as in the verdict).  Prints the spectra computed, the time, the
ratio, and each doublet's two critical frictions with their difference
against the bound.

``--workers N`` compares instead ITP in this process (the baseline) with ITP on N local worker processes
(``discsqueal analyse --workers``: the scan N frictions per call, each search step's doublets at once; the
results must be identical, bit for bit); the workers' start-up is included.

Run: ``python benchmarks/bench_critical_search.py [--rung 0] [--workers 2] [--no-cache]`` (rung 0: 35 modes,
1: 58, 2: 79).
"""

from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import functools  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))

from five_bolt_rung import five_bolt_rung  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rung", type=int, default=0, help="ladder rung (0 = the smallest N-mode model)")
    ap.add_argument("--no-cache", action="store_true", help="solve the FE modes even if the FE cache holds them")
    ap.add_argument("--workers", type=int, default=0, help="compare this process with N worker processes instead")
    a = ap.parse_args()

    from discsqueal.analysis import critical, verdict

    r = five_bolt_rung(a.rung, cache=not a.no_cache)
    model, labels, st, cond, system = r.model, r.labels, r.analysis, r.conditions, r.system
    res = critical.bisection_resolution(st.friction_max, 11, 2.5e-4)
    print(f"five_bolt.toml, rung {a.rung}: {model.n_modes} modes, {len(labels)} doublets ({', '.join(labels)}), "
          f"friction 0..{st.friction_max:g}, scan 11, bound {res:.1e}; BLAS pinned to 1 thread")

    if a.workers:
        _workers(a.workers, verdict, model, labels, st, cond, system, res)
        return
    out = {}
    for refine in ("bisection", "itp"):
        spectra = [0]
        real_at = verdict._GroupExponents.at

        def counted(self, mu, real_at=real_at, spectra=spectra):  # noqa: ANN001, ANN202
            if float(mu) not in self.cache:
                spectra[0] += 1
            return real_at(self, mu)

        verdict._GroupExponents.at = counted
        verdict.critical_value = functools.partial(critical.critical_value, refine=refine)
        try:
            t0 = time.perf_counter()
            rung = verdict._rung(model, labels, st.readings, st.floquet, cond.damping, float(system.contact.friction),
                                 st.friction_max, 2.5e-4, 11)
            out[refine] = (time.perf_counter() - t0, spectra[0], rung)
        finally:
            verdict._GroupExponents.at = real_at
            verdict.critical_value = critical.critical_value
        print(f"  {refine:<10} {out[refine][1]:>4} spectra {out[refine][0]:>8.1f} s", flush=True)
    (tb, nb, rb), (ti, ni, ri) = out["bisection"], out["itp"]
    print(f"  ratio ITP / bisection: time {ti / tb:.2f}, spectra {ni / nb:.2f}")
    print(f"  {'doublet':<10} {'bisection':>10} {'ITP':>10} {'|diff|':>9}  (bound {res:.1e} each)")
    worst = 0.0
    for x, y in zip(rb, ri):
        d = abs(x.critical_friction - y.critical_friction)
        worst = max(worst, d) if np.isfinite(d) else worst
        print(f"  n={x.n},m={x.m:<5} {x.critical_friction:>10.5f} {y.critical_friction:>10.5f} {d:>9.1e}")
    print(f"  largest difference {worst:.1e} ({'within' if worst <= 2 * res else 'OUTSIDE'} the two bounds, {2 * res:.1e})")


def _workers(n, verdict, model, labels, st, cond, system, res) -> None:  # noqa: ANN001
    """ITP in this process against ITP on ``n`` worker processes (start-up included): time, ratio, identity."""
    from discsqueal.study.executors import LocalExecutor

    args = (model, labels, st.readings, st.floquet, cond.damping, float(system.contact.friction), st.friction_max,
            2.5e-4, 11)
    t0 = time.perf_counter()
    here = verdict._rung(*args)
    t_here = time.perf_counter() - t0
    print(f"  this process   {t_here:>8.1f} s", flush=True)
    t0 = time.perf_counter()
    with LocalExecutor(n) as pool:
        t_start = time.perf_counter() - t0
        there = verdict._rung(*args, pool=pool)
    t_there = time.perf_counter() - t0
    print(f"  {n} workers      {t_there:>8.1f} s (start-up {t_start:.1f} s)")
    same = all(np.array_equal([x.critical_friction, x.floquet_exponent], [y.critical_friction, y.floquet_exponent],
                              equal_nan=True) and (x.n, x.m) == (y.n, y.m) for x, y in zip(here, there))
    print(f"  ratio workers / this process: {t_there / t_here:.2f}; identical results (bit for bit, NaN = NaN where "
          f"no crossing): {same and len(here) == len(there)}")
    for x in here:
        print(f"  n={x.n},m={x.m:<5} critical friction {x.critical_friction:.5f} (bound {res:.1e})")


if __name__ == "__main__":
    main()
