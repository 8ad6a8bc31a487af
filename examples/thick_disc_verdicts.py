"""The paper's 28 mm disc under Kirchhoff and Mindlin plate theory: splits, verdicts, critical friction.

The plain disc (examples/discs/plain.toml) and the disc with five bolt holes
(examples/discs/five_bolt.toml) under the paper's pad
(examples/conditions/paper_pad.toml), analysed by
:func:`discsqueal.analysis.pipeline.analyse` with ``plate_theory="kirchhoff"``
and ``"mindlin"``, side by side: per doublet in the band the frequency, the FE
split, the 2x2 verdict and critical friction and the N-mode critical friction;
per disc the verdict of the converged N-mode model.

Module level: a coarse version (coarse meshes, band 4-8 kHz, no N-mode ladder,
no mesh-error estimate) that the test suite runs.  The full version (each
theory's default mesh, the conditions file as it is) is what
docs/thick_plates.md tabulates::

    python examples/thick_disc_verdicts.py [--jobs 2] # full: prints the markdown table, writes the figure
    python examples/thick_disc_verdicts.py --no-ladder  # full meshes and band, 2x2 columns only (no N-mode ladder)
    python examples/thick_disc_verdicts.py --coarse   # the module-level version, printed
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

from discsqueal.analysis.pipeline import analyse
from discsqueal.files.conditions import read_conditions
from discsqueal.files.disc import read_disc
from discsqueal.meshes import MeshSettings

HERE = Path(__file__).parent
DISCS = ("plain.toml", "five_bolt.toml")
THEORIES = ("kirchhoff", "mindlin")
#: coarse meshes (seconds per solve): Kirchhoff as the pipeline tests, Mindlin coarse inside with fine hub edges
COARSE_MESH = {"kirchhoff": MeshSettings(size=0.03, boundary_size=0.006),
               "mindlin": MeshSettings(size=0.06, boundary_size=0.01, inner_boundary_size=0.003, grading=1.5)}


def _one(name: str, theory: str, coarse: bool, ladder: bool = True) -> Any:
    """:func:`~discsqueal.analysis.pipeline.analyse` of one disc file under one theory."""
    cond = read_conditions(HERE / "conditions" / "paper_pad.toml")
    if not ladder:  # the 2x2 columns only: no N-mode ladder, no mesh-error estimate
        cond = replace(cond, analysis=replace(cond.analysis, n_mode=False, mesh_error=False))
    if coarse:
        cond = replace(cond, analysis=replace(cond.analysis, band_hz=(4000.0, 8000.0), n_mode=False, mesh_error=False))
    geometry = read_disc(HERE / "discs" / name).geometry
    # full: each theory's default mesh (plain.toml's [mesh] is the Kirchhoff default; not used)
    return analyse(geometry, cond, mesh_settings=COARSE_MESH[theory] if coarse else None, plate_theory=theory)


def compute(coarse: bool = True, progress: Any = None, jobs: int = 1, ladder: bool = True) -> dict[tuple[str, str], Any]:
    """``{(disc file, theory): AnalysisResult}`` of both discs under both theories (``jobs`` processes).

    ``ladder=False``: the conditions without the N-mode ladder and mesh-error estimate (2x2 columns only).
    """
    keys = [(name, theory) for name in DISCS for theory in THEORIES]
    if jobs <= 1:
        out = {}
        for k in keys:
            if progress:
                progress(f"{k[0]}, {k[1]}")
            out[k] = _one(*k, coarse, ladder)
        return out
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {k: pool.submit(_one, *k, coarse, ladder) for k in keys}
        out = {}
        for k in keys:
            out[k] = futures[k].result()
            if progress:
                progress(f"{k[0]}, {k[1]}: done")
        return out


def _f(x: float, fmt: str) -> str:
    return "-" if x != x else format(x, fmt)


def doublet_rows(results: dict) -> list[dict]:
    """One row per (disc, n, m) found under either theory, the two theories' columns side by side."""
    rows = []
    for name in DISCS:
        by = {t: {(v.n, v.m): v for v in results[(name, t)].verdicts} for t in THEORIES}
        keys = sorted(set(by["kirchhoff"]) | set(by["mindlin"]), key=lambda k: (k[1], k[0]))
        for k in keys:
            rows.append({"disc": name, "n": k[0], "m": k[1], **{t: by[t].get(k) for t in THEORIES}})
    return rows


def markdown(results: dict) -> str:
    """The verdicts and the per-doublet table, Kirchhoff | Mindlin."""
    lines = ["| disc | theory | DOFs | verdict (N-mode model) |", "|---|---|---|---|"]
    for name in DISCS:
        for t in THEORIES:
            r = results[(name, t)]
            lines.append(f"| {name} | {t} | {r.dofs} | {r.statement} |")
    lines += ["", "| disc | n | m | f (Hz) K | f (Hz) M | split (%) K | split (%) M | 2x2 K | 2x2 M "
              "| mu_crit 2x2 K | mu_crit 2x2 M | mu_crit N-mode K | mu_crit N-mode M |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in doublet_rows(results):
        k, m = row["kirchhoff"], row["mindlin"]

        def col(v: Any, attr: str, fmt: str) -> str:
            return "(outside band)" if v is None else (getattr(v, attr) if fmt == "s" else _f(getattr(v, attr), fmt))

        lines.append(f"| {row['disc']} | {row['n']} | {row['m']} | {col(k, 'f_low_hz', '.0f')} | {col(m, 'f_low_hz', '.0f')} "
                     f"| {col(k, 'split_percent', '.2e')} | {col(m, 'split_percent', '.2e')} "
                     f"| {col(k, 'verdict', 's')} | {col(m, 'verdict', 's')} "
                     f"| {col(k, 'critical_friction', '.3f')} | {col(m, 'critical_friction', '.3f')} "
                     f"| {col(k, 'n_mode_critical_friction', '.3f')} | {col(m, 'n_mode_critical_friction', '.3f')} |")
    return "\n".join(lines)


def figure(results: dict, path: Path) -> Path:
    import matplotlib.pyplot as plt

    from discsqueal.output import save_figure

    fig, axes = plt.subplots(1, len(DISCS), figsize=(11, 4), sharey=True)
    for ax, name in zip(axes, DISCS):
        for t, mk in zip(THEORIES, ("o", "s")):
            vs = results[(name, t)].verdicts
            ax.plot([v.f_low_hz for v in vs], [v.critical_friction for v in vs], mk, mfc="none", label=f"{t}: 2x2")
            ax.plot([v.f_low_hz for v in vs], [v.n_mode_critical_friction for v in vs], mk, label=f"{t}: N-mode")
            for v in vs:
                ax.annotate(f"{v.n},{v.m}", (v.f_low_hz, v.critical_friction), fontsize=7, xytext=(3, 3),
                            textcoords="offset points")
        ax.set_title(name)
        ax.set_xlabel("doublet frequency [Hz]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("critical friction")
    axes[0].legend(fontsize=8)
    try:
        return save_figure(path, fig)
    finally:
        plt.close(fig)


_T0 = __import__("time").perf_counter()
COARSE = not (__name__ == "__main__" and "--coarse" not in sys.argv)
RESULTS = compute(coarse=True) if COARSE else None
#: headline (coarse version): Mindlin / Kirchhoff frequency of the plain disc's n = 4 doublet
HEADLINE = (next(v for v in RESULTS[("plain.toml", "mindlin")].verdicts if (v.n, v.m) == (4, 0)).f_low_hz
            / next(v for v in RESULTS[("plain.toml", "kirchhoff")].verdicts if (v.n, v.m) == (4, 0)).f_low_hz
            if RESULTS is not None else float("nan"))

if __name__ == "__main__":
    import time

    jobs = int(sys.argv[sys.argv.index("--jobs") + 1]) if "--jobs" in sys.argv else 1
    res = RESULTS if COARSE else compute(coarse=False, jobs=jobs, ladder="--no-ladder" not in sys.argv,
                                         progress=lambda m: print(f"... {m}", file=sys.stderr, flush=True))
    print(markdown(res))
    if not COARSE and "--no-ladder" not in sys.argv:
        print("\nfigure:", figure(res, HERE.parent / "docs" / "figures" / "thick_disc_verdicts.png"))
    print(f"\n({'coarse' if COARSE else 'full'} run, {time.perf_counter() - _T0:.0f} s)")
