"""Estimate-versus-actual table of the Floquet error estimate (docs/model.md).

For the paper's doublet (n = 1..7, readings `paper` and `derived`, split 0.2 %,
a stable, an unstable and two near-boundary frictions where they exist) and
every method of ``floquet.settings.METHODS``: the baseline step-halving
estimate (today's |x(k) - x(k/2)| / (2^p - 1)) and the checked estimate of
``floquet_analysis(..., error_estimate=True)``, against a converged reference
(4th-order Magnus at 2^18 steps; ``--dop853`` also integrates DOP853 at
rtol 1e-12 and prints the two references' difference).

    PYTHONPATH=$PWD OMP_NUM_THREADS=1 nice python benchmarks/floquet_error_estimates.py [--dop853] [--steps 720]
"""

import argparse
import math

import numpy as np

from discsqueal import seo_kang_2025
from discsqueal.errors import ParameterError
from discsqueal.floquet import METHODS, FloquetSettings, floquet_analysis
from discsqueal.floquet.reference import reference_monodromy
from discsqueal.floquet.result import log_multipliers
from discsqueal.reduced.doublet import doublet_reduced_model, doublet_system
from discsqueal.reduced.readings import DERIVED, PAPER

POINTS = {  # (readings, n): {kind: friction}, frictions from a scan (boundary: mu_c -+ 0.2 %)
    ("paper", 1): {"stable": 0.25, "boundary-": 0.01}, ("paper", 2): {"stable": 1.0, "boundary-": 0.01},
    ("paper", 3): {"stable": 0.95, "boundary-": 0.01},
    ("paper", 4): {"stable": 0.15, "unstable": 0.35, "boundary-": 0.2385, "boundary+": 0.2404},
    ("paper", 5): {"stable": 0.05, "unstable": 0.25, "boundary-": 0.1005, "boundary+": 0.1013},
    ("paper", 6): {"stable": 0.2, "unstable": 0.45, "boundary-": 0.3329, "boundary+": 0.3356},
    ("paper", 7): {"stable": 0.35, "unstable": 1.0, "boundary-": 0.6133, "boundary+": 0.6182},
    ("derived", 1): {"stable": 0.25, "boundary-": 0.01}, ("derived", 2): {"stable": 1.0, "boundary-": 0.01},
    ("derived", 3): {"stable": 1.0, "boundary-": 0.01},
    ("derived", 4): {"stable": 0.2, "unstable": 0.45, "boundary-": 0.3007, "boundary+": 0.3031},
    ("derived", 5): {"stable": 0.2, "unstable": 0.5, "boundary-": 0.3585, "boundary+": 0.3613},
    ("derived", 6): {"stable": 0.4, "unstable": 1.0, "boundary-": 0.8555, "boundary+": 0.8624},
    ("derived", 7): {"stable": 0.6, "boundary-": 0.01},
}
ORDER = {"piecewise": 2, "magnus4": 4, "magnus6": 6}
#: a Hill estimate counts as within [1, 10] x when it bounds an actual error below the reference's accuracy
#: (magnus4 at 2^18 steps: <= 2e-9 1/s against DOP853) and stays below the 1e-6 relative it was refined to
REF_ACCURACY = 2e-9


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, nargs="+", default=[720, 5760])
    ap.add_argument("--dop853", action="store_true")
    ap.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    args = ap.parse_args()
    bs = seo_kang_2025()
    print("| readings | n | point | method | steps | exponent 1/s | actual | halving est. (ratio) | checked est. (ratio) |")
    print("|---|---|---|---|---|---|---|---|---|")
    summary = {m: [0, 0, 0, 0] for m in args.methods}  # ok, unresolved, under, over
    for (rd_name, n), pts in POINTS.items():
        rd = PAPER if rd_name == "paper" else DERIVED
        model = doublet_reduced_model(bs, n)
        for kind, mu in pts.items():
            ps = doublet_system(bs, n, 0.2, readings=rd, friction=mu, model=model)
            ref = float(floquet_analysis(ps, FloquetSettings(steps=2**18, method="magnus4")).floquet_exponent)
            if args.dop853:
                m = reference_monodromy(ps, 1e-12)
                dop = float(log_multipliers(m).real.max() / ps.revolution_period)
                print(f"<!-- {rd_name} n={n} {kind}: |magnus4(2^18) - DOP853(1e-12)| = {abs(dop - ref):.1e} -->")
            for method in args.methods:
                if method == "hill":  # no steps: the K = 12 truncation, refined by its own estimate
                    res = floquet_analysis(ps, FloquetSettings(method="hill"), error_estimate=True)
                    x, est = float(res.floquet_exponent), float(res.error_estimate)
                    act = abs(x - ref)
                    K = int(np.asarray(res.harmonics_used).ravel()[0])
                    if not math.isfinite(est):
                        summary[method][1] += 1
                        chk = "unresolved"
                    else:
                        ok = (act <= est + REF_ACCURACY) and (est <= 10 * act or (act < REF_ACCURACY and est <= 1e-6 * abs(x) + 1e-9))
                        summary[method][0 if ok else (2 if act > est + REF_ACCURACY else 3)] += 1
                        chk = f"{est:.1e} ({est / act if act > 0 else math.inf:.2g})"
                    print(f"| {rd_name} | {n} | {kind} | hill | K = {K} | {x:.6g} | {act:.1e} | - | {chk} |", flush=True)
                    continue
                for k in args.steps:
                    st = FloquetSettings(steps=k, method=method)
                    try:
                        x = float(floquet_analysis(ps, st).floquet_exponent)
                        x2 = float(floquet_analysis(ps, st.with_(steps=k // 2)).floquet_exponent)
                        halving = abs(x - x2) / (2 ** ORDER[method] - 1)
                        res = floquet_analysis(ps, st, error_estimate=True)
                        est = float(res.error_estimate)
                    except ParameterError:
                        print(f"| {rd_name} | {n} | {kind} | {method} | {k} | refused (ParameterError) | | | |")
                        summary[method][1] += 1
                        continue
                    act = abs(x - ref)
                    r = est / act if act > 0 else math.inf
                    if not math.isfinite(est):
                        summary[method][1] += 1
                        chk = "unresolved"
                    else:
                        summary[method][0 if 1 <= r <= 10 or act < 1e-9 else (2 if r < 1 else 3)] += 1
                        chk = f"{est:.1e} ({r:.2g})"
                    hr = halving / act if act > 0 else math.inf
                    print(f"| {rd_name} | {n} | {kind} | {method} | {k} | {x:.6g} | {act:.1e} | {halving:.1e} ({hr:.2g}) | {chk} |",
                          flush=True)
    print()
    print("| method | within [1, 10] x actual | unresolved/refused | under | over 10 x |")
    print("|---|---|---|---|---|")
    for m, (ok, un, lo, hi) in summary.items():
        print(f"| {m} | {ok} | {un} | {lo} | {hi} |")


if __name__ == "__main__":
    main()
