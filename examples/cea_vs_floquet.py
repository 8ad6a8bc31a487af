"""Frozen-time CEA versus Floquet on the doublet model, and a time-domain check.

At module level (fast; the test suite asserts ``HEADLINE``): agreement maps of
the frozen complex eigenvalue analysis and the Floquet verdict for n = 4..7,
paper readings, mu in 0..1, split 0..1 %, on a 15 x 15 grid.

``python examples/cea_vs_floquet.py`` recomputes the maps on a 31 x 31 grid
(paper and derived readings), prints the disagreement fractions, the critical
friction of both analyses at a few splits and the time-domain table, and
writes ``docs/figures/cea_vs_floquet.png`` and ``docs/figures/timedomain_check.png``.
"""

from pathlib import Path

import numpy as np

from discsqueal import seo_kang_2025
from discsqueal.analysis.cea import AGREEMENT, cea_floquet_map
from discsqueal.floquet.frozen import frozen_eigenvalues
from discsqueal.analysis.maps import critical_boundary
from discsqueal.floquet import FloquetSettings
from discsqueal.reduced.doublet import doublet_reduced_model, doublet_system
from discsqueal.reduced.readings import DERIVED, PAPER

SYSTEM = seo_kang_2025()
NS = (4, 5, 6, 7)
SETTINGS = FloquetSettings(steps=720)


def agreement_maps(n_grid: int, readings=PAPER) -> dict:
    """CEA/Floquet maps for n = 4..7 on an ``n_grid`` x ``n_grid`` grid (split 0..1 %, mu 0..1)."""
    x = ("split", np.linspace(0.0, 1.0, n_grid))
    y = ("friction", np.linspace(0.0, 1.0, n_grid))
    return {n: cea_floquet_map(SYSTEM, n, x, y, readings=readings, settings=SETTINGS) for n in NS}


MAPS = agreement_maps(15)
FRACTIONS = {n: m.fractions() for n, m in MAPS.items()}

#: headline: fraction of the n = 4 grid (paper readings) where CEA alarms but Floquet clears
HEADLINE = FRACTIONS[4]["CEA alarm, Floquet stable"]


def cea_critical(n: int, splits: np.ndarray, readings, which: str = "max", upper: float = 1.0,
                 iterations: int = 30) -> np.ndarray:
    """Smallest mu at which the frozen CEA (``max`` over angles or ``mean``) goes unstable (NaN: none <= upper)."""
    model = doublet_reduced_model(SYSTEM, n)

    def unstable(mu: np.ndarray) -> np.ndarray:
        fr = frozen_eigenvalues(doublet_system(SYSTEM, n, splits, readings=readings, friction=mu, model=model), 64)
        return fr.unstable_any if which == "max" else fr.unstable_mean

    scan = np.linspace(0.0, upper, 41)
    U = np.stack([unstable(np.full(splits.shape, mu)) for mu in scan], axis=1)
    has = U.any(axis=1)
    first = np.argmax(U, axis=1)
    a = scan[np.maximum(first - 1, 0)]
    b = scan[first]
    for _ in range(iterations):
        c = 0.5 * (a + b)
        up = unstable(c)
        a, b = np.where(up, a, c), np.where(up, c, b)
    out = np.where(first == 0, 0.0, 0.5 * (a + b))
    return np.where(has, out, np.nan)


# time-domain check points: (readings, n, split, offset of mu from mu_crit, far mu values)
TIME_CASES = [
    (PAPER, 4, 0.7, 0.01, (0.8,), 5, 2),
    (PAPER, 7, 0.0, 0.003, (0.15, 0.8), 4, 1),
    (DERIVED, 5, 0.2, 0.003, (0.1, 0.8), 4, 1),
    (DERIVED, 6, 0.0, 0.002, (), 3, 1),
]


def time_domain_table() -> list[dict]:
    """Floquet exponent (magnus4, 5760 steps) versus fitted growth rate at the TIME_CASES points."""
    from discsqueal.floquet import floquet_analysis
    from discsqueal.floquet.timedomain import growth_rate

    ref = FloquetSettings(steps=5760, method="magnus4")
    rows = []
    for rd, n, split, delta, far, periods, discard in TIME_CASES:
        mc = float(critical_boundary(SYSTEM, n, [split], readings=rd, settings=ref, scan=21, xtol=1e-7).critical[0])
        mu = np.array([mc - delta, mc + delta, *far])
        ps = doublet_system(SYSTEM, n, split, readings=rd, friction=mu)
        fl = floquet_analysis(ps, FloquetSettings(steps=ref.steps, method="magnus4", over="minimal")).floquet_exponent
        g = growth_rate(ps, periods=periods, discard=discard, seed=n)
        for k in range(mu.size):
            rows.append(dict(readings=rd.name, n=n, split=split, mu=float(mu[k]), mu_crit=mc, floquet=float(fl[k]),
                             fitted=float(g.rate[k]), spread=float(g.spread[k]), periods=periods, discard=discard))
    return rows


def tongue_search(readings, n: int, orders=(1, 2, 3), half_width: float = 0.004, points: int = 41,
                  frictions=(0.0, 0.002, 0.01, 0.03)) -> dict:
    """Look for parametric (difference-combination) tongues at eps_k = k 2 n Omega / omega_n (in %).

    Returns eps_1, the number of grid points where Floquet is unstable and CEA stable, and the
    largest Floquet exponent found (magnus4, 5760 steps) on splits eps_k +- half_width.
    """
    omega = float(doublet_reduced_model(SYSTEM, n).omegas[0])
    eps1 = 2 * n * SYSTEM.operation.speed / omega * 100.0
    sp = np.concatenate([np.linspace(k * eps1 - half_width, k * eps1 + half_width, points) for k in orders])
    m = cea_floquet_map(SYSTEM, n, ("split", sp), ("friction", np.array(frictions)), readings=readings,
                        settings=FloquetSettings(steps=5760, method="magnus4"), n_angles=32)
    return {"eps1": eps1, "missed": int(np.sum(m.agreement == 3)), "max_exponent": float(np.max(m.floquet_exponent)),
            "points": int(m.agreement.size)}


def _mu(v: float) -> str:
    """Critical mu for the tables: 4 decimals, or '< 1e-4' (alarm for any friction), '> 1' (none)."""
    if not np.isfinite(v):
        return "> 1"
    return "< 1e-4" if v < 1e-4 else f"{v:.4f}"


def _figures(maps: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from discsqueal.floquet import floquet_analysis
    from discsqueal.floquet.timedomain import growth_rate, simulate
    from discsqueal.output import save_figure
    from discsqueal.plotting import plot_cea_floquet, plot_growth_rate

    fig, axs = plt.subplots(2, 2, figsize=(10, 8.5), layout="constrained")
    for ax, n in zip(axs.flat, NS):
        plot_cea_floquet(maps[n], ax=ax)
    save_figure(out / "cea_vs_floquet.png", fig)

    ref = FloquetSettings(steps=5760, method="magnus4")
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for ax, (rd, n, split, dmu) in zip(axs, ((DERIVED, 4, 0.5, 0.01), (PAPER, 7, 0.0, -0.003))):
        mc = float(critical_boundary(SYSTEM, n, [split], readings=rd, settings=ref, scan=21, xtol=1e-7).critical[0])
        ps = doublet_system(SYSTEM, n, split, readings=rd, friction=mc + dmu)
        fl = float(floquet_analysis(ps, FloquetSettings(steps=ref.steps, method="magnus4", over="minimal")).floquet_exponent)
        g = growth_rate(ps, periods=4, discard=1, seed=n)
        rng = np.random.default_rng(n)
        eta0 = rng.standard_normal(ps.state_size)
        dense = simulate(ps, eta0[:2], eta0[2:] * ps.frequency_scale, 4 * ps.with_minimal_period().period / ps.revolution_period,
                         samples_per_period=48, rtol=1e-8)
        plot_growth_rate(g, fl, ax=ax, response=dense)
        ax.set_title(f"n = {n}, {rd.name}, eps = {split} %, mu = mu_crit {dmu:+.3f} = {mc + dmu:.4f}", fontsize=9)
    save_figure(out / "timedomain_check.png", fig)


if __name__ == "__main__":
    print(f"module-level grid 15 x 15, paper readings: HEADLINE (n = 4, CEA alarm / Floquet stable) = {HEADLINE:.4f}")
    print("  CEA alarm / Floquet stable, 15 x 15, n = 4..7: "
          + ", ".join(f"{FRACTIONS[n]['CEA alarm, Floquet stable']:.3f}" for n in NS))
    fine = {}
    for rd in (PAPER, DERIVED):
        fine[rd.name] = agreement_maps(31, rd)
        print(f"\n31 x 31 grid, {rd.name} readings: fraction of grid points")
        print("| n | " + " | ".join(AGREEMENT) + " | mean-CEA verdict = Floquet |")
        print("|---|" + "---|" * (len(AGREEMENT) + 1))
        for n, m in fine[rd.name].items():
            fr = m.fractions()
            agree_mean = float(np.mean(m.cea_mean_unstable == m.floquet_unstable))
            print(f"| {n} | " + " | ".join(f"{fr[a]:.3f}" for a in AGREEMENT) + f" | {agree_mean:.3f} |")
        for n, m in fine[rd.name].items():
            iy, ix = np.nonzero(m.agreement == 3)
            for i, j in zip(iy, ix):
                print(f"  n = {n}: Floquet unstable, CEA stable at split {m.x_values[j]:.4f} %, mu {m.y_values[i]:.4f}: "
                      f"Floquet {m.floquet_exponent[i, j]:.4g} 1/s, CEA max {m.cea_max_real[i, j]:.4g} 1/s")
    splits = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    for rd in (PAPER, DERIVED):
        print(f"\ncritical mu, {rd.name} readings (Floquet: piecewise 720; CEA: bisection, 64 angles)")
        print("| n | split % | Floquet | CEA max over angles | CEA period mean |")
        print("|---|---|---|---|---|")
        for n in NS:
            fl = critical_boundary(SYSTEM, n, splits, readings=rd, settings=SETTINGS, scan=41, xtol=1e-6).critical
            cmax = cea_critical(n, splits, rd, "max")
            cmean = cea_critical(n, splits, rd, "mean")
            for s, a, b, c in zip(splits, fl, cmax, cmean):
                print(f"| {n} | {s:.2f} | {_mu(a)} | {_mu(b)} | {_mu(c)} |")
    print("\nparametric tongue search at eps_k = k 2n Omega / omega_n, k = 1..3 (+-0.004 %, 41 splits each),"
          " mu = 0, 0.002, 0.01, 0.03")
    print("| readings | n | eps_1 % | grid points | Floquet unstable, CEA stable | largest Floquet exponent 1/s |")
    print("|---|---|---|---|---|---|")
    for rd in (PAPER, DERIVED):
        for n in NS:
            r = tongue_search(rd, n)
            print(f"| {rd.name} | {n} | {r['eps1']:.4f} | {r['points']} | {r['missed']} | {r['max_exponent']:.3g} |")
    rows = time_domain_table()
    print("\ntime domain vs Floquet (magnus4 5760, exact form); fitted = mean over 3 random initial states")
    print("| readings | n | split % | mu | mu - mu_crit | Floquet 1/s | fitted 1/s | difference 1/s | spread over ICs 1/s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['readings']} | {r['n']} | {r['split']} | {r['mu']:.4f} | {r['mu'] - r['mu_crit']:+.4f} | "
              f"{r['floquet']:.4f} | {r['fitted']:.4f} | {r['fitted'] - r['floquet']:+.4f} | {r['spread']:.4f} |")
    worst = max(rows, key=lambda r: abs(r["fitted"] - r["floquet"]))
    print(f"largest |difference| = {abs(worst['fitted'] - worst['floquet']):.4f} 1/s at {worst['readings']} n = {worst['n']}, mu = {worst['mu']:.4f}")
    out = Path(__file__).resolve().parents[1] / "docs" / "figures"
    _figures(fine["paper"], out)
    print(f"\nwrote {out / 'cea_vs_floquet.png'} and {out / 'timedomain_check.png'}")
