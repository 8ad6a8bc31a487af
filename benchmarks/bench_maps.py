"""Benchmark: stability maps, package versus the naive per-point expm loop (issue 2, item 9).

Both sides run in this process with BLAS pinned to one thread (set before
numpy is imported), so the ratio is not distorted by threaded BLAS on 4x4
matrices.

(a) 41x41 (split, mu) map for n = 4 with the paper's method: k = 720
    piecewise-constant (left-point) step exponentials over one revolution.
    Naive: for each grid point, 720 scipy.linalg.expm calls and matrix
    products (sampled on ``--sample`` points and extrapolated).
    Package: :func:`discsqueal.analysis.maps.stability_map` (batched over the
    grid and the steps, over the short period 2 pi / (2 n Omega), whose 8th
    power is the revolution monodromy).  Prints the ratio and the largest
    exponent difference on the sampled points.
(b) Cost to reach the converged exponent (relative error 1e-6 against a
    tightly converged reference) with the package's higher-order integrators,
    against the naive loop at k = 720 (which is only about 1 % accurate).
(c) A 101x101 map for one n, with where the time goes.

Run: ``python benchmarks/bench_maps.py`` (add ``--quick`` for a short run).
"""

from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import io  # noqa: E402
import pstats  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402

from discsqueal.floquet import floquet_analysis  # noqa: E402
from discsqueal.analysis.maps import stability_map
from discsqueal.floquet import FloquetSettings  # noqa: E402
from discsqueal.parameters import seo_kang_2025  # noqa: E402
from discsqueal.reduced.doublet import doublet_reduced_model, doublet_system  # noqa: E402
from discsqueal.reduced.readings import PAPER  # noqa: E402


def naive_exponent(ps, k: int = 720) -> float:
    """The paper's method, literally: a Python loop of scipy expm over one revolution."""
    T = ps.revolution_period
    dt = T / k
    A = ps.state_matrix(np.arange(k) * dt, form=PAPER.state_form)
    M = np.eye(A.shape[-1])
    log_scale = 0.0
    for i in range(k):
        M = scipy.linalg.expm(A[i] * dt) @ M
        s = np.abs(M).max()
        M /= s
        log_scale += np.log(s)
    rho = np.max(np.abs(np.linalg.eigvals(M)))
    return (np.log(rho) + log_scale) / T


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--sample", type=int, default=40, help="grid points timed with the naive loop")
    args = ap.parse_args()
    system = seo_kang_2025()
    n = 4
    g = 41
    splits = np.linspace(0, 1, g)
    mus = np.linspace(0, 1, g)
    paper = FloquetSettings(steps=720, method="piecewise", sample="left", over="minimal")
    model = doublet_reduced_model(system, n)

    print(f"(a) {g}x{g} (split, mu) map, n = {n}, k = 720 piecewise-left (the paper's method), BLAS 1 thread")
    # The machine is shared: both sides are timed several times, interleaved, and the
    # fastest run of each is kept (the least disturbed one).
    rng = np.random.default_rng(0)
    ns = min(args.sample if not args.quick else 8, g * g)
    pick = rng.choice(g * g, ns, replace=False)
    t_pkg, t_naive_pt, diffs = np.inf, np.inf, []
    for rep in range(3):
        t0 = time.perf_counter()
        smap = stability_map(system, n, ("split", splits), ("friction", mus), readings=PAPER, settings=paper,
                             error_estimate=False)
        t_pkg = min(t_pkg, time.perf_counter() - t0)
        sub = pick[rep::3]
        t0 = time.perf_counter()
        for p in sub:
            i, j = divmod(int(p), g)
            ps = doublet_system(system, n, splits[j], readings=PAPER, friction=mus[i], model=model)
            diffs.append(abs(naive_exponent(ps) - smap.exponent[i, j]))
        t_naive_pt = min(t_naive_pt, (time.perf_counter() - t0) / max(len(sub), 1))
    t_naive = t_naive_pt * g * g
    print(f"    naive loop: {t_naive_pt * 1e3:.1f} ms/point x {g * g} points = {t_naive:.1f} s (extrapolated from {ns} points, best of 3 batches)")
    print(f"    package:    {t_pkg:.3f} s (best of 3)   ratio {t_naive / t_pkg:.0f}x   max |exponent difference| {max(diffs):.2e} 1/s")

    print("\n(b) cost to a converged exponent (relative error 1e-6), per map of the same grid")
    pts = [(0.2, 0.25), (0.675, 0.3), (0.9, 0.6)]
    ref = {}
    for e, u in pts:
        ps = doublet_system(system, n, e, readings=PAPER, friction=u, model=model)
        ref[(e, u)] = float(floquet_analysis(ps, FloquetSettings(steps=2**14, method="magnus4", over="minimal")).floquet_exponent)
    rows = []
    for method, sample in (("piecewise", "left"), ("magnus4", "left")):
        for k in (720, 1440, 2880, 4320, 5760, 11520, 23040):
            errs = []
            for e, u in pts:
                ps = doublet_system(system, n, e, readings=PAPER, friction=u, model=model)
                x = float(floquet_analysis(ps, FloquetSettings(steps=k, method=method, sample=sample, over="minimal")).floquet_exponent)
                errs.append(abs(x - ref[(e, u)]) / abs(ref[(e, u)]))
            if max(errs) <= 1e-6 or k == 23040:
                st = FloquetSettings(steps=k, method=method, sample=sample, over="minimal")
                t0 = time.perf_counter()
                stability_map(system, n, ("split", splits), ("friction", mus), readings=PAPER.with_(state_form="exact"), settings=st,
                              error_estimate=False)
                t = time.perf_counter() - t0
                rows.append((method, sample, k, max(errs), t))
                break
    e720 = []
    for e, u in pts:
        ps = doublet_system(system, n, e, readings=PAPER, friction=u, model=model)
        e720.append(abs(naive_exponent(ps) - ref[(e, u)]) / abs(ref[(e, u)]))
    print(f"    naive loop at k = 720: {t_naive:.1f} s per map, relative error {max(e720):.1e} (paper's method)")
    for method, sample, k, err, t in rows:
        ok = "reached" if err <= 1e-6 else "NOT reached"
        print(f"    {method:11s} {sample:8s} k = {k:6d}: rel. error {err:.1e} ({ok}), {t:.3f} s per map, {t_naive / t:.0f}x faster than the naive k=720 loop")

    if not args.quick:
        print("\n(c) 101x101 map, n = 5, paper's method")
        pr = cProfile.Profile()
        t0 = time.perf_counter()
        pr.enable()
        stability_map(system, 5, ("split", np.linspace(0, 1, 101)), ("friction", np.linspace(0, 1, 101)), readings=PAPER, settings=paper,
                      error_estimate=False)
        pr.disable()
        print(f"    {time.perf_counter() - t0:.2f} s; where the time goes:")
        s = io.StringIO()
        pstats.Stats(pr, stream=s).sort_stats("tottime").print_stats(6)
        for line in s.getvalue().splitlines():
            if line.strip() and ("{" in line or "/" in line) and "ncalls" not in line:
                print("     ", line.strip()[:110])


if __name__ == "__main__":
    main()
