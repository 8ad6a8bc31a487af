"""Benchmark: the converged exponent of the 2x2 doublet model by Hill's method (issue 13 item 5).

(a) Spot points n = 1..7 (paper readings, split 0.5 %, mu = 0.3): Hill's
    method (``FloquetSettings(method="hill")`` with its checked error estimate)
    against DOP853 at rtol 1e-12 (:func:`discsqueal.floquet.reference.reference_monodromy`);
    the relative error must be <= 1e-6.
(b) Cost of one point, Hill (converged, estimate included) against the naive
    k = 720 per-point loop of scipy expm (the paper's method, about 2e-3
    accurate; ``benchmarks/bench_maps.py``).  Hill runs its fast path (the
    matrix continued fraction for rotating-frame doublets, Rayleigh-quotient
    iteration on the banded Hill matrix otherwise, dense fallback);
    the column "dense ms" is the dense eigen-decomposition path alone
    (``fast=False``), the earlier implementation.
(c) A 41x41 (split 0..1 %, mu 0..1) map for n = 4: Hill with the estimate
    (every point checked to 1e-6 relative or raised / recomputed) against the
    naive loop timed on a sample of points and extrapolated (``--dense``: the
    dense Hill path over the map as well, about 2 minutes).

Both sides run in this process with BLAS pinned to one thread.  DOP853 at
1e-12 is slow (50-230 s per point on a loaded machine): ``--rtol 1e-10``
for a quicker check.

Run: ``python benchmarks/bench_converged_exponent.py [--rtol 1e-12] [--sample 20] [--skip-reference] [--dense]``.
"""

from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_maps import naive_exponent  # noqa: E402

from discsqueal.analysis.maps import stability_map  # noqa: E402
from discsqueal.floquet import FloquetSettings, floquet_analysis  # noqa: E402
from discsqueal.floquet.reference import reference_monodromy  # noqa: E402
from discsqueal.floquet.hill import hill_exponents  # noqa: E402
from discsqueal.floquet.result import _hill_analysis, log_multipliers  # noqa: E402
from discsqueal.parameters import seo_kang_2025  # noqa: E402
from discsqueal.reduced.doublet import doublet_reduced_model, doublet_system  # noqa: E402
from discsqueal.reduced.readings import PAPER  # noqa: E402

HILL = FloquetSettings(method="hill")


def best_time(f, repeat: int = 3) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol", type=float, default=1e-12, help="DOP853 tolerance of the reference")
    ap.add_argument("--sample", type=int, default=20, help="map points timed with the naive loop")
    ap.add_argument("--split", type=float, default=0.5)
    ap.add_argument("--mu", type=float, default=0.3)
    ap.add_argument("--skip-reference", action="store_true", help="no DOP853 (costs only: Hill against the naive loop)")
    ap.add_argument("--dense", action="store_true", help="also time the dense Hill path (fast=False) over the map")
    args = ap.parse_args()
    system = seo_kang_2025()

    print(f"(a) spot points n = 1..7, paper readings, split {args.split} %, mu = {args.mu}: Hill against DOP853 "
          f"rtol {args.rtol:g}")
    print(f"    {'n':>2} {'DOP853 1/s':>20} {'Hill 1/s':>20} {'rel. error':>10} {'estimate':>9} {'K':>3} {'fast':>4} "
          f"{'Hill ms':>8} {'dense ms':>9} {'naive ms':>9} {'ratio':>7} {'dense/Hill':>10}")
    worst, worst_dense, ratios, speedups = 0.0, 0.0, [], []
    for n in range(1, 8):
        model = doublet_reduced_model(system, n)
        ps = doublet_system(system, n, args.split, readings=PAPER, friction=args.mu, model=model)
        T = ps.revolution_period
        ref = (float("nan") if args.skip_reference
               else float(np.max(log_multipliers(reference_monodromy(ps, args.rtol)).real) / T))
        th, res = best_time(lambda: floquet_analysis(
            doublet_system(system, n, args.split, readings=PAPER, friction=args.mu, model=model), HILL,
            error_estimate=True), repeat=10)
        td, dres = best_time(lambda: _hill_analysis(
            doublet_system(system, n, args.split, readings=PAPER, friction=args.mu, model=model), HILL, True,
            fast=False))
        tn, _ = best_time(lambda: naive_exponent(
            doublet_system(system, n, args.split, readings=PAPER, friction=args.mu, model=model)), repeat=2)
        x = float(res.floquet_exponent)
        rel = abs(x - ref) / abs(ref)
        worst = max(worst, rel) if np.isfinite(rel) else worst
        if not args.skip_reference:
            worst_dense = max(worst_dense, abs(float(dres.floquet_exponent) - ref) / abs(ref))
        fast = bool(hill_exponents(ps, int(res.harmonics_used)).fast) if int(res.harmonics_used) > 0 else False
        ratios.append(tn / th)
        speedups.append(td / th)
        print(f"    {n:>2} {ref:>20.12f} {x:>20.12f} {rel:>10.1e} {float(res.error_estimate) / abs(x):>9.1e} "
              f"{int(res.harmonics_used):>3} {'yes' if fast else 'no':>4} {th * 1e3:>8.2f} {td * 1e3:>9.1f} "
              f"{tn * 1e3:>9.1f} {tn / th:>7.0f} {td / th:>10.1f}", flush=True)
    check = ("no reference (--skip-reference)" if args.skip_reference else
             f"worst relative error {worst:.1e} ({'<= 1e-6: reached' if worst <= 1e-6 else 'NOT reached'}; "
             f"dense Hill path {worst_dense:.1e})")
    print(f"    {check}; "
          f"one point: Hill {min(ratios):.0f}x to {max(ratios):.0f}x cheaper than the naive k = 720 loop "
          f"({min(speedups):.0f}x to {max(speedups):.0f}x cheaper than the dense Hill path)")

    n, g = 4, 41
    splits, mus = np.linspace(0, 1, g), np.linspace(0, 1, g)
    model = doublet_reduced_model(system, n)
    print(f"\n(c) {g}x{g} (split 0..1 %, mu 0..1) map, n = {n}, paper readings")
    t_hill, smap = best_time(lambda: stability_map(system, n, ("split", splits), ("friction", mus), readings=PAPER,
                                                   settings=HILL, error_estimate=True), repeat=2)
    near_zero = np.abs(np.asarray(smap.exponent)) < 1e-6  # mu = 0: conservative, exponent ~ 1e-16
    rel_est = (np.asarray(smap.error) / np.maximum(np.abs(smap.exponent), 1e-300))[~near_zero]
    ps_map = doublet_system(system, n, splits[None, :], readings=PAPER, friction=mus[:, None], model=model)
    h_map = hill_exponents(ps_map, HILL.harmonics)
    n_dense = int(np.sum(~h_map.fast))
    rng = np.random.default_rng(0)
    pick = rng.choice(g * g, min(args.sample, g * g), replace=False)
    t0 = time.perf_counter()
    diffs = []
    for p in pick:
        i, j = divmod(int(p), g)
        ps = doublet_system(system, n, splits[j], readings=PAPER, friction=mus[i], model=model)
        diffs.append(abs(naive_exponent(ps) - smap.exponent[i, j]) / max(abs(smap.exponent[i, j]), 1e-9))
    t_naive = (time.perf_counter() - t0) / pick.size * g * g
    print(f"    naive k = 720 loop: {t_naive:.1f} s (extrapolated from {pick.size} points), its relative error against "
          f"Hill: median {np.median(diffs):.1e}, max {np.max(diffs):.1e}")
    print(f"    Hill, converged and checked: {t_hill:.2f} s; estimated relative error: median {np.median(rel_est):.1e}, "
          f"max {np.max(rel_est):.1e} (the {int(np.sum(near_zero))} points at |exponent| < 1e-6 excluded; their largest "
          f"absolute error estimate {np.max(np.asarray(smap.error)[near_zero], initial=0.0):.1e} 1/s); "
          f"fast path at K = {HILL.harmonics}: {g * g - n_dense} points, dense fallback: {n_dense}")
    print(f"    ratio {t_naive / t_hill:.0f}x (target 1000x)")
    if args.dense:
        t_dense, dx, de = _dense_map(system, n, splits, mus, model)
        x = np.asarray(smap.exponent)
        diff = np.max(np.abs(dx - x) / np.maximum(np.maximum(np.asarray(smap.error), de), 1e-9 * np.abs(dx)))
        print(f"    dense Hill path (fast=False): {t_dense:.1f} s, {t_dense / t_hill:.0f}x the fast path; "
              f"largest difference of the exponents {diff:.2f} times the larger error estimate")


def _dense_map(system, n: int, splits: np.ndarray, mus: np.ndarray, model) -> tuple[float, np.ndarray, np.ndarray]:
    """The map's exponents and error estimates by the dense Hill path (``fast=False``), timed (the points of
    ``stability_map``, rows friction, columns split)."""
    t0 = time.perf_counter()
    ps = doublet_system(system, n, splits[None, :], readings=PAPER, friction=mus[:, None], model=model)
    res = _hill_analysis(ps, HILL, True, fast=False)
    return time.perf_counter() - t0, np.asarray(res.floquet_exponent), np.asarray(res.error_estimate)


if __name__ == "__main__":
    main()
