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
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rung", type=int, default=0, help="ladder rung (0 = the smallest N-mode model)")
    ap.add_argument("--no-cache", action="store_true", help="solve the FE modes even if the FE cache holds them")
    ap.add_argument("--workers", type=int, default=0, help="compare this process with N worker processes instead")
    a = ap.parse_args()

    from discsqueal.analysis import critical, verdict
    from discsqueal.analysis.pipeline import ANALYSE_PLATE_THEORY, _max_order, fe_stage
    from discsqueal.cli.analyse import load_inputs
    from discsqueal.parameters import BrakeSystem
    from discsqueal.reduced.contact import default_n_time
    from discsqueal.reduced.fe_projection import fe_projection

    df, cond = load_inputs(str(ROOT / "examples/discs/five_bolt.toml"), str(ROOT / "examples/conditions/paper_pad.toml"))
    st = cond.analysis
    fe = fe_stage(df.geometry, mesh_settings=df.mesh, band_hz=st.band_hz, element=st.element,
                  top_hz=st.solve_top_hz if st.n_mode else None, plate_theory=ANALYSE_PLATE_THEORY,
                  cache=not a.no_cache)
    system = BrakeSystem(disc=df.geometry.disc, contact=cond.contact, operation=cond.operation,
                         name=df.geometry.name, pad=cond.pad)
    table, fm = fe.table, fe.fe_modes
    mo = _max_order(max([md.n for md in table.modes] + [1]))
    sectors = fe.mesh.sectors if fe.mesh is not None else 1
    proj = fe_projection(fm, system, max_order=mo, sectors=sectors,
                         values=fe.tabulated(system.contact, default_n_time(mo, sectors)))
    lo, hi = st.band_hz
    doublets = [d for d in table.doublets if lo <= d.f_low_hz and d.f_high_hz <= hi]
    freqs = np.array([md.frequency_hz for md in table.modes])
    need = {i for d in doublets for i in (d.low, d.high)}
    rungs, prev = [], -1
    for f in st.ladder:
        idx = sorted(set(np.flatnonzero(freqs <= f * hi * (1 + 1e-9)).tolist()) | need)
        if len(idx) != prev:
            rungs.append(idx)
            prev = len(idx)
    idx = rungs[a.rung]
    model = proj.model(idx)
    labels = [verdict.mode_label(d.n, d.m) for d in doublets]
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
