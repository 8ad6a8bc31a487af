"""Where the reproduction record says "no" or "partly": the Fig. 3 cases, the Fig. 5b boundary, n = 7 at 23 deg.

The paper calls its four Fig. 3 cases "unstable mode pairs"; under the paper
readings at its 8 bar only n = 4 is unstable.  Module level: the ln rho of the
four cases (k = 720, the paper's method); the headline is how many of them are
unstable.  As a script it also bisects the contact pre-stress below which all
four are unstable (both readings), the n = 5 critical contact angle against
the split (Fig. 5b) and the largest split at which n = 7 is still unstable at
23 deg (Fig. 5), as quoted in docs/reproduction.md::

    python examples/reproduction_checks.py
"""

import math

import numpy as np

from discsqueal import seo_kang_2025
from discsqueal.floquet import FloquetSettings, floquet_analysis
from discsqueal.reduced.doublet import doublet_system
from discsqueal.reduced.readings import DERIVED, PAPER

SYSTEM = seo_kang_2025()
FIG3 = [(4, 0.25), (5, 0.1), (6, 0.3), (7, 0.6)]
PAPER_METHOD = FloquetSettings(steps=720, over="revolution")
CONVERGED = FloquetSettings(steps=5760, method="magnus4")


def log_rho(system, readings, settings=PAPER_METHOD) -> list[float]:
    """ln of the spectral radius over one revolution of the four Fig. 3 cases (split 0.2 %)."""
    return [float(floquet_analysis(doublet_system(system, n, 0.2, readings=readings, friction=mu),
                                   settings).log_spectral_radius) for n, mu in FIG3]


LOG_RHO = log_rho(SYSTEM, PAPER)
#: headline: how many of the paper's four "unstable" Fig. 3 cases are unstable (paper readings, 8 bar)
HEADLINE = sum(x > 0 for x in LOG_RHO)


def all_unstable_below(readings, hi=8e5, iterations=30) -> float:
    """The contact pre-stress (Pa) below which all four Fig. 3 cases are unstable (bisection)."""
    lo = 0.0
    for _ in range(iterations):
        c = 0.5 * (lo + hi)
        lo, hi = (c, hi) if min(log_rho(SYSTEM.with_contact(pre_stress=c), readings, CONVERGED)) > 0 else (lo, c)
    return lo


def unstable(n: int, angle_deg: float, split: float) -> bool:
    ps = doublet_system(SYSTEM.with_contact(angle=math.radians(angle_deg)), n, split, readings=PAPER)
    return float(floquet_analysis(ps, FloquetSettings(steps=720)).floquet_exponent) > 1e-9 * 3e4


def critical_angle(n: int, split: float, lo: float = 10.0, hi: float = 90.0) -> float:
    grid = np.arange(lo, hi + 0.01, 1.0)
    k = next((i for i, a in enumerate(grid) if unstable(n, a, split)), None)
    if k is None:
        return float("nan")
    if k == 0:
        return lo
    a, b = grid[k - 1], grid[k]
    for _ in range(14):
        c = 0.5 * (a + b)
        a, b = (a, c) if unstable(n, c, split) else (c, b)
    return 0.5 * (a + b)


def largest_unstable_split(n: int, angle_deg: float, hi: float = 0.3) -> float:
    lo = 0.0
    for _ in range(25):
        c = 0.5 * (lo + hi)
        lo, hi = (c, hi) if unstable(n, angle_deg, c) else (lo, c)
    return lo


if __name__ == "__main__":
    print("Fig. 3 cases, ln rho (paper readings, k = 720):", [round(x, 3) for x in LOG_RHO])
    print("           converged (magnus4, 5760 steps):", [round(x, 3) for x in log_rho(SYSTEM, PAPER, CONVERGED)])
    for rd in (PAPER, DERIVED):
        print(f"all four unstable for p_o below {all_unstable_below(rd) / 1e6:.3f} MPa ({rd.name} readings)")
    print("Fig. 5b, n = 5 critical angle (deg) vs split (%):",
          [(s, round(critical_angle(5, s), 1)) for s in (0.0, 0.2, 0.4, 0.45, 0.5, 0.55, 0.6, 0.8, 1.0)])
    print(f"n = 7 at 23 deg: unstable up to split {largest_unstable_split(7, 23.0):.4f} %")
