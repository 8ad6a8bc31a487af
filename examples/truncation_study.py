"""Is one doublet enough?  Critical friction from the 2x2 model and from N-mode models.

For each doublet (n, 0) of the paper's disc the critical friction coefficient
(smallest mu at which a Floquet mode dominated by that doublet grows) is
computed from the 2x2 model and from N-mode models that add the analytic modes
nearest in frequency (n <= 8, m <= 1, below 20 kHz: up to 14 groups, 26 modes),
under both readings presets, by Hill's method (exact for these models: they
are constant in the rotating frame).  Module level: a coarse version (n = 4
and 5, derived readings, 3 set sizes) whose headline is the n = 4 critical
friction of the largest of those sets.  As a script: the full table (n = 4..7,
both presets, 8 set sizes), written to docs/figures/truncation.png and
out/truncation.nc::

    python examples/truncation_study.py [--jobs 2]

``--ladder`` runs the mode-count ladder instead, at full size: the lowest
modes first, from the candidates n <= 12, m <= 2 below 40 kHz, with 2, 4, 9,
16, 26, 39 and 53 modes (issue 10's ladder, docs/nmode.md), written to
docs/figures/ladder.png and out/ladder.nc; ``--time-domain`` runs only the
time-domain check of the headline (one revolution simulated, 2x2 against the
model with the four lowest modes).
"""

import time

from discsqueal import seo_kang_2025
from discsqueal.floquet import FloquetSettings
from discsqueal.analysis.truncation import candidate_orders, sets_of_size, truncation_study

SYSTEM = seo_kang_2025()
SETTINGS = FloquetSettings(method="hill")

t0 = time.perf_counter()
coarse = truncation_study(SYSTEM, doublets=(4, 5), sizes=(1, 3, 6), presets=("derived",), settings=SETTINGS,
                          scan=6, xtol=2e-3)
ELAPSED = time.perf_counter() - t0

#: headline: critical mu of the n = 4 doublet with 6 groups (11 modes), derived readings;
#: the 2x2 model says 0.300
HEADLINE = float(coarse.series("derived", 4)[1][-1])
TWO_MODE = float(coarse.series("derived", 4)[1][0])

FULL_SIZES = (1, 2, 3, 4, 6, 8, 11, 14)
#: modes of the full-size ladder (a doublet counts 2; the sets hold at least this many)
LADDER_MODES = (2, 4, 9, 16, 26, 39, 53)


def mode_count_ladder(doublets=(4, 5, 6, 7), modes=LADDER_MODES, presets=("derived", "paper"), xtol=1e-4,
                      progress=None):
    """Critical friction against the number of modes, the lowest modes first (candidates below 40 kHz).

    Each doublet's sets start with the doublet and add the candidates
    (n <= 12, m <= 2, below 40 kHz: 28 groups, 53 modes) in order of
    frequency, as the FE verdict's ladder does; a set holds at least
    ``modes`` coordinates.  Returns a
    :class:`~discsqueal.analysis.truncation.TruncationStudy`.
    """
    cand = candidate_orders(SYSTEM, n_max=12, m_max=2, f_max_hz=40000.0)
    sets = {n: sets_of_size(SYSTEM, n, cand, modes) for n in doublets}
    return truncation_study(SYSTEM, doublets=doublets, mode_sets=sets, presets=presets, settings=SETTINGS,
                            xtol=xtol, progress=progress)


def time_domain_check(orders=((4, 0), (0, 0), (1, 0), (2, 0), (3, 0)), friction: float = 0.5) -> dict:
    """Simulate one revolution from a state in the (0,4) doublet: 2x2 model vs the model with ``orders``.

    Returns, per model, the Floquet exponent of the (0,4)-dominated modes
    (QR spectrum), the slope of ln|(0,4) part of the state| over the first
    0.12 s and over the revolution, and the growth of the whole state over the
    revolution (ln of the norm ratio).
    """
    import numpy as np

    from discsqueal.floquet.participation import default_groups
    from discsqueal.floquet.spectrum import floquet_spectrum, group_exponents
    from discsqueal.floquet.timedomain import simulate
    from discsqueal.reduced.model import build_reduced_model, periodic_system
    from discsqueal.reduced.modes import analytic_mode_set
    from discsqueal.reduced.readings import DERIVED

    out = {}
    for label, oo in (("2x2", ((4, 0),)), (f"{len(orders)} groups", tuple(orders))):
        shapes = analytic_mode_set(SYSTEM.disc, oo)
        model = build_reduced_model(shapes, SYSTEM.contact, SYSTEM.operation.speed, SYSTEM.disc.thickness)
        ps = periodic_system(model, friction=friction, readings=DERIVED)
        g = group_exponents(floquet_spectrum(ps, FloquetSettings(steps=SETTINGS.steps)), default_groups(ps))["n=4,m=0"]
        m = ps.n_modes
        q0 = np.zeros(m)
        q0[:2] = (1.0, 0.3)
        spp = round(256 * ps.with_minimal_period().period / ps.revolution_period)
        r = simulate(ps, q0, np.zeros(m), 1.0, samples_per_period=max(spp, 1))
        ln4 = r.log_scale + np.log(np.linalg.norm(r.states[:, [0, 1, m, m + 1]], axis=-1))
        early = r.t <= 0.12
        out[label] = {
            "modes": m,
            "spectrum_exponent": float(g),
            "slope_first_0.12_s": float(np.polyfit(r.t[early], ln4[early], 1)[0]),
            "slope_revolution": float(np.polyfit(r.t, ln4, 1)[0]),
            "ln_growth_revolution": float(r.log_norm[-1] - r.log_norm[0]),
        }
    return out


def _one(n: int):
    return truncation_study(SYSTEM, doublets=(n,), sizes=FULL_SIZES, settings=SETTINGS,
                            progress=lambda msg: print(msg, flush=True))


if __name__ == "__main__":
    import argparse
    from concurrent.futures import ProcessPoolExecutor
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from discsqueal.analysis.truncation import combine
    from discsqueal.output import save_figure, write_netcdf

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (one doublet each)")
    ap.add_argument("--time-domain", action="store_true", help="only the time-domain check of the headline")
    ap.add_argument("--ladder", action="store_true", help="only the mode-count ladder to 53 modes (40 kHz)")
    args = ap.parse_args()
    root = Path(__file__).resolve().parents[1]

    def plot(st, xlabel: str, title: str, name: str) -> None:
        """Critical friction against the mode count, one panel per readings preset, to docs/figures/``name``."""
        fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
        for ax, p in zip(axes, st.presets):
            for n in st.doublets:
                nm, c = st.series(p, n)
                ax.plot(nm, c, "o-", label=f"n = {n}")
            ax.set_xlabel(xlabel)
            ax.set_title(f"{p} readings")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("critical friction coefficient")
        axes[0].legend()
        fig.suptitle(title)
        fig.tight_layout()
        print("figure:", save_figure(root / "docs" / "figures" / name, fig))
    if args.ladder:
        t1 = time.perf_counter()
        lad = mode_count_ladder(progress=lambda msg: print(msg, flush=True))
        print(f"ladder: {time.perf_counter() - t1:.0f} s")
        print(lad.table())
        print("data:", write_netcdf(root / "out" / "ladder.nc", lad.to_xarray()))
        plot(lad, "modes in the model (doublet = 2), lowest modes first",
             "Critical friction vs mode count to 40 kHz (Seo & Kang disc, analytic modes, Hill)", "ladder.png")
        raise SystemExit(0)
    if args.time_domain:
        for k, v in time_domain_check().items():
            print(k, {a: round(b, 3) if isinstance(b, float) else b for a, b in v.items()})
        raise SystemExit(0)
    print(f"coarse (module level, {ELAPSED:.1f} s): n = 4 derived, 2x2 {TWO_MODE:.4f}, 11 modes {HEADLINE:.4f}")
    print(coarse.table())
    t1 = time.perf_counter()
    ns = (4, 5, 6, 7)
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as ex:
            study = combine(list(ex.map(_one, ns)))
    else:
        study = combine([_one(n) for n in ns])
    print(f"full study: {time.perf_counter() - t1:.0f} s")
    print(study.table())
    for j, n in enumerate(study.doublets):
        print(f"n={n} largest set:", " ".join(f"{a},{b}" for a, b in study.mode_sets[j][-1]))
    print("data:", write_netcdf(root / "out" / "truncation.nc", study.to_xarray()))
    plot(study, "modes in the model (doublet = 2)",
         "Critical friction of each doublet vs truncation (Seo & Kang disc, analytic modes)", "truncation.png")
