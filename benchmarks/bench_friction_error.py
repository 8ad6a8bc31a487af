"""Check: the error bound of each critical friction of a time-stepped N-mode rung against the zero crossing.

The first rung of ``discsqueal analyse examples/discs/five_bolt.toml
examples/conditions/paper_pad.toml`` (35 Mindlin FE modes, FE modes from the
FE cache or solved once): Hill's method does not fit these models, so their
spectra are multiple shooting of ``steps`` (720) piecewise steps per
revolution, and the search counts a doublet as unstable only above the
time-stepping floor (``NOISE_FLOOR`` = 0.1 1/s), so it brackets the floor's
crossing, and the critical friction is the zero continued from that bracket
(``critical.zero_crossing``).  For every doublet that crosses, the benchmark
prints

* the floor's crossing (the bracket's midpoint, what the verdict reported
  before the continued zero);
* the critical friction and its error bound (``verdict._friction_errors``:
  the search's bracket, the exponent at the continued zero and twice its
  change from k to 2k steps, each over the slope);
* the reference: the friction where the doublet's group exponent at 4k steps
  is zero (secant steps from the critical friction, to 1e-7 in friction), and
  whether the bound covers the difference.

Run: ``python benchmarks/bench_friction_error.py [--workers 2] [--rung 0]`` (a few minutes on 2 cores).
"""

from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))

from five_bolt_rung import five_bolt_rung  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rung", type=int, default=0, help="ladder rung (0 = the smallest N-mode model)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes of the search (1: this process)")
    a = ap.parse_args()

    from discsqueal.analysis import critical, verdict
    from discsqueal.study.executors import LocalExecutor

    r = five_bolt_rung(a.rung)
    model, labels, st, cond, system = r.model, r.labels, r.analysis, r.conditions, r.system
    xtol = 2.5e-4
    res = critical.bisection_resolution(st.friction_max, 11, xtol)
    k = st.floquet.steps
    print(f"five_bolt.toml, rung {a.rung}: {model.n_modes} modes, {len(labels)} doublets, friction 0..{st.friction_max:g}, "
          f"k = {k} steps, bracket +-{res:.1e}; BLAS pinned to 1 thread")
    t0 = time.perf_counter()
    with LocalExecutor(a.workers) as pool:
        ds, search, thr, zeros = verdict._rung_search(model, labels, st.readings, st.floquet, cond.damping,
                                                      float(system.contact.friction), st.friction_max, xtol, 11,
                                                      pool=pool if a.workers > 1 else None)
        t1 = time.perf_counter()
        ds = verdict._friction_errors(search, labels, thr, ds, res, zeros)
    t2 = time.perf_counter()
    print(f"search {t1 - t0:.1f} s, error bounds {t2 - t1:.1f} s (spectra at {k} and {verdict.TIME_CHECK_FACTOR * k} "
          f"steps per crossing)")
    floor_crossing = {g: (0.5 * (z.low + z.high) if z is not None else math.nan) for g, z in zip(labels, zeros)}
    fine = st.floquet.with_(steps=4 * k)

    def x(mu: float, g: str) -> float:
        return verdict._group_spectrum(model, st.readings, fine, cond.damping, mu)[0][g]

    print(f"  {'doublet':<9} {'floor cr.':>10} {'critical':>10} {'bound':>9} {'zero at 4k':>11} {'|diff|':>9}  covered")
    worst, largest = 0.0, 0.0
    for d, g in zip(ds, labels):
        if not math.isfinite(d.critical_friction):
            continue
        m0, m1 = d.critical_friction, d.critical_friction - max(d.critical_friction_error, res)
        x0, x1 = x(m0, g), x(m1, g)
        for _ in range(6):  # secant steps to the zero of the 4k exponent
            m2 = m1 - x1 * (m1 - m0) / (x1 - x0)
            m0, x0, m1, x1 = m1, x1, m2, x(m2, g)
            if abs(m1 - m0) < 1e-7:
                break
        diff = abs(d.critical_friction - m1)
        worst = max(worst, diff / d.critical_friction_error)
        largest = max(largest, diff)
        print(f"  {g:<9} {floor_crossing[g]:>10.6f} {d.critical_friction:>10.6f} {d.critical_friction_error:>9.2e} "
              f"{m1:>11.6f} {diff:>9.2e}  "
              f"{'yes' if diff <= d.critical_friction_error else 'NO'}", flush=True)
    print(f"largest |diff| / bound: {worst:.2f} ({'all covered' if worst <= 1 else 'NOT covered'}); largest |diff| "
          f"{largest:.1e} against the bracket alone, +-{res:.1e}")


if __name__ == "__main__":
    main()
