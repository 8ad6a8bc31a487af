"""Benchmark: N-mode critical friction, today's time-stepping path against Hill's method (issue 10 item 6, issue 13 item 4).

The n = 4 doublet of the paper's disc with analytic modes and the derived
readings, as ``examples/truncation_study.py``:

* 26 modes: the 14 default candidate groups (n <= 8, m <= 1, below 20 kHz);
* 53 modes: the 28 groups with n <= 12, m <= 2 below 40 kHz.

Both sides run :func:`discsqueal.analysis.truncation.critical_friction_n_mode`
in this process, with BLAS pinned to one thread, the same scan (11 points),
bisection tolerance and threshold (the time-stepping path's default,
``NOISE_FLOOR`` = 0.1 1/s, so the two critical values are comparable; they
differ by 1.2e-4, today's k = 720 discretisation error: 0.086 1/s in the
n = 4 group exponent at its crossing, which halves the steps' way to Hill's
exact value at order 2, docs/nmode.md):

* today: ``FloquetSettings(steps=720)`` (piecewise, k = 720), every point a
  full Floquet spectrum by multiple shooting;
* new: ``FloquetSettings(method="hill")``.

``--refine 1440 2880`` also runs today's path at those steps: its critical value
approaches Hill's as the discretisation error falls (53 modes: 0.66984 at
k = 720, 0.66993 at k = 1440, Hill 0.66996).

Run: ``python benchmarks/bench_nmode_critical.py [--sizes 26 53] [--xtol 2e-5] [--refine 1440]``.
"""

from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

from discsqueal import seo_kang_2025  # noqa: E402
from discsqueal.analysis.truncation import NOISE_FLOOR, candidate_orders, critical_friction_n_mode  # noqa: E402
from discsqueal.floquet import FloquetSettings  # noqa: E402
from discsqueal.reduced.model import build_reduced_model  # noqa: E402
from discsqueal.reduced.modes import analytic_mode_set  # noqa: E402
from discsqueal.reduced.readings import DERIVED  # noqa: E402

SYSTEM = seo_kang_2025()
CANDIDATES = {26: dict(), 53: dict(n_max=12, m_max=2, f_max_hz=40000.0)}


def model_of(size: int):
    """The n = 4 doublet first, then the other candidates (all of them: 26 or 53 coordinates)."""
    cand = candidate_orders(SYSTEM, **CANDIDATES[size])
    orders = [(4, 0)] + [c for c in cand if c != (4, 0)]
    t0 = time.perf_counter()
    model = build_reduced_model(analytic_mode_set(SYSTEM.disc, orders), SYSTEM.contact, SYSTEM.operation.speed,
                                SYSTEM.disc.thickness)
    assert model.n_modes == size, model.n_modes
    return model, time.perf_counter() - t0


def timed(model, settings: FloquetSettings, xtol: float, threshold: float | None) -> tuple[float, float]:
    t0 = time.perf_counter()
    mu = critical_friction_n_mode(model, "n=4,m=0", readings=DERIVED, settings=settings, xtol=xtol,
                                  threshold=threshold)
    return mu, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[26, 53], choices=sorted(CANDIDATES))
    ap.add_argument("--xtol", type=float, default=2e-5, help="bisection tolerance (relative to upper = 1)")
    ap.add_argument("--skip-baseline", action="store_true", help="only the Hill path (no comparison)")
    ap.add_argument("--refine", type=int, nargs="*", default=[], metavar="STEPS",
                    help="also today's path at these steps per revolution (its convergence towards Hill's value)")
    args = ap.parse_args()
    print(f"n = 4 critical friction, derived readings, analytic modes, xtol {args.xtol:g}, "
          f"threshold {NOISE_FLOOR} 1/s on both sides; BLAS 1 thread")
    print(f"{'modes':>5} {'model s':>8} {'today s':>9} {'Hill s':>8} {'ratio':>7} {'mu today':>10} {'mu Hill':>10} "
          f"{'diff':>9}")
    for size in args.sizes:
        model, tm = model_of(size)
        mu_h, th = timed(model, FloquetSettings(method="hill"), args.xtol, NOISE_FLOOR)
        if args.skip_baseline:
            mu_t, tt = float("nan"), float("nan")
        else:
            mu_t, tt = timed(model, FloquetSettings(steps=720), args.xtol, NOISE_FLOOR)
        print(f"{size:>5} {tm:>8.2f} {tt:>9.1f} {th:>8.2f} {tt / th:>7.1f} {mu_t:>10.5f} {mu_h:>10.5f} "
              f"{abs(mu_t - mu_h):>9.1e}", flush=True)
        for k in args.refine:
            mu_k, tk = timed(model, FloquetSettings(steps=k), args.xtol, NOISE_FLOOR)
            print(f"      today's path at k = {k}: mu {mu_k:.5f} ({tk:.1f} s), |mu - mu Hill| {abs(mu_k - mu_h):.1e}",
                  flush=True)


if __name__ == "__main__":
    main()
