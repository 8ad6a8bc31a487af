"""Figures (matplotlib, imported here only).  Every function takes ``ax=None`` and returns the axes.

Numerics never import this module; compute first, then plot the result object.
This module never changes the matplotlib backend (a notebook keeps its own;
scripts and the CLI without a display get matplotlib's non-interactive default).
Axis labels come from the registry (:mod:`discsqueal.quantities`), modes are
labelled "n = 4, m = 0" (n first).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .quantities import QUANTITIES, mode_title

#: Colour of each verdict in every figure.
VERDICT_COLOURS = {"stable": "tab:blue", "marginal": "tab:orange", "unstable": "tab:red", "unresolved": "0.5"}


def _axes(ax: Any = None, figsize: tuple[float, float] = (5.0, 4.0)) -> Any:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    return ax


def label(name: str) -> str:
    """Axis label of a registry quantity (description, symbol, unit)."""
    q = QUANTITIES.get(name)
    return q.label if q is not None else name


def plot_stability_map(smap: Any, ax: Any = None, boundary: Any = None) -> Any:
    """Unstable region (shaded) and exponent contours of a :class:`StabilityMap`.

    The zero contour of the exponent is the stability boundary; a
    :class:`StabilityBoundary` from root finding can be overlaid.
    """
    ax = _axes(ax)
    X, Y = np.meshgrid(smap.x_values, smap.y_values)
    E = smap.exponent
    vmax = float(np.nanmax(np.abs(E))) or 1.0
    pc = ax.pcolormesh(X, Y, E, cmap="RdBu_r", vmin=-vmax, vmax=vmax, shading="auto")
    ax.figure.colorbar(pc, ax=ax, label="largest Floquet exponent [1/s]")
    U = smap.unstable.astype(float)
    if U.any() and not U.all() and min(E.shape) > 1:
        # contour the verdict (exponent above the round-off threshold), not the raw zero level
        ax.contour(X, Y, U, levels=[0.5], colors="k", linewidths=1.2)
    if boundary is not None:
        ax.plot(boundary.split, boundary.critical, "y--", lw=1.5, label="root-found boundary")
        ax.legend(loc="best", fontsize=8)
    ax.set_xlabel(label(smap.x_name))
    ax.set_ylabel(label(smap.y_name))
    ax.set_title(f"n = {smap.n} ({smap.readings.name} readings)")
    return ax


def plot_nmode_boundaries(boundaries: Sequence[Any], ax: Any = None) -> Any:
    """Critical friction versus split: N-mode model (solid) beside the 2x2 model (dashed), per doublet."""
    ax = _axes(ax)
    for b in boundaries:
        line = ax.plot(b.split, b.critical, "-o", ms=3, label=f"n = {b.n}, N-mode ({b.modes} modes)"
                       + (": stable up to {:g} at every split".format(b.upper) if b.stable_everywhere else ""))[0]
        ax.plot(b.split, b.critical_2x2, "--", color=line.get_color(), label=f"n = {b.n}, 2x2 (doublet alone)")
    ax.set_xlabel(label("split"))
    ax.set_ylabel("critical " + label("friction"))
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return ax


def plot_boundaries(boundaries: Sequence[Any], ax: Any = None) -> Any:
    """Critical friction (or stiffness) versus split for several doublets."""
    ax = _axes(ax)
    for b in boundaries:
        if b.stable_everywhere:
            # nothing to draw: say so in the legend instead of an empty entry
            ax.plot([], [], " ", label=f"n = {b.n}: stable up to {b.upper:g} at every split")
            continue
        ax.plot(b.split, b.critical, label=f"n = {b.n}")
        s, c = b.minimum()
        if np.isfinite(c):
            ax.plot([s], [c], "o", color=ax.lines[-1].get_color(), ms=4)
    ax.set_xlabel(label("split"))
    ax.set_ylabel("critical " + label(boundaries[0].parameter))
    ax.legend()
    ax.grid(alpha=0.3)
    return ax


def plot_verdicts(result: Any, ax: Any = None) -> Any:
    """Split and largest Floquet exponent of every analysed doublet (``discsqueal analyse``)."""
    if ax is None:
        import matplotlib.pyplot as plt

        fig, (ax0, ax) = plt.subplots(2, 1, figsize=(6, 5.5), layout="constrained", sharex=True)
    else:
        ax0 = None
    vs = result.verdicts
    labels = [f"{mode_title(v.n, v.m)}\n{v.f_low_hz:.0f} Hz" for v in vs]
    x = np.arange(len(vs))
    if ax0 is not None:
        ax0.bar(x - 0.2, [v.split_percent for v in vs], 0.4, label="FE")
        ax0.bar(x + 0.2, [v.split_estimate_percent for v in vs], 0.4, label="first-order estimate")
        ax0.set_ylabel("split [%]")
        ax0.set_yscale("symlog", linthresh=1e-4)
        ax0.legend(fontsize=8)
        ax0.set_title(f"{result.name}: friction {result.system.contact.friction}")
    colors = [VERDICT_COLOURS.get(v.verdict, "0.5") for v in vs]
    ax.bar(x - 0.2, [v.floquet_exponent for v in vs], 0.4, color=colors)
    ax.bar(x + 0.2, [v.analytic_floquet_exponent for v in vs], 0.4, color="0.75")
    from matplotlib.patches import Patch

    seen = [k for k in VERDICT_COLOURS if any(v.verdict == k for v in vs)]
    handles = [Patch(color=VERDICT_COLOURS[k], label=f"FE 2x2 model: {k}") for k in seen]
    handles.append(Patch(color="0.75", label="paper model, FE split"))
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_xlabel("doublet")
    ax.set_ylabel("largest Floquet exponent [1/s]")
    ax.legend(handles=handles, fontsize=7)
    return ax


def plot_convergence(steps: np.ndarray, values: dict[str, np.ndarray], ax: Any = None, ylabel: str = "spectral radius") -> Any:
    """Convergence of a Floquet quantity with the number of steps per revolution."""
    ax = _axes(ax)
    for label, v in values.items():
        ax.plot(steps, v, "o-", ms=3, label=label)
    ax.set_xscale("log")
    ax.set_xlabel("time steps per revolution k")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return ax


# -- FE modes and doublet splits ------------------------------------------------------------

def plot_mode_shape(fe_modes: Any, index: int, ax: Any = None, title: str | None = None) -> Any:
    """Deflection of FE mode ``index`` (w at the mesh vertices), colour map on the mesh in mm."""
    ax = _axes(ax, figsize=(4.5, 4.0))
    import matplotlib.tri as mtri

    from .fem.export import vertex_values

    mesh = fe_modes.basis.mesh
    w = vertex_values(fe_modes)[:, index]
    vmax = float(np.max(np.abs(w))) or 1.0
    tri = mtri.Triangulation(mesh.p[0] * 1e3, mesh.p[1] * 1e3, mesh.t.T)
    pc = ax.tripcolor(tri, w, shading="gouraud", cmap="RdBu_r", vmin=-vmax, vmax=vmax)
    ax.tricontour(tri, w, levels=[0.0], colors="k", linewidths=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.figure.colorbar(pc, ax=ax, shrink=0.8, label=r"w [kg$^{-1/2}$]")
    ax.set_title(title if title is not None else f"mode {index}: {fe_modes.frequency_hz[index]:.1f} Hz")
    return ax


def plot_splits(table: Any, ax: Any = None, floor: float | None = None) -> Any:
    """Bar chart of the doublet splits (percent, log scale) per nodal-diameter count n.

    ``table`` is a :class:`~discsqueal.fem.identify.ModeTable`; doublets with
    m > 0 are drawn next to the m = 0 bars.  ``floor`` (percent) draws the
    numerical floor.
    """
    ax = _axes(ax)
    ds = list(table.doublets)
    ms = sorted({d.m for d in ds}) or [0]
    width = 0.8 / len(ms)
    for j, m in enumerate(ms):
        sel = [d for d in ds if d.m == m]
        x = np.array([d.n for d in sel], dtype=float) + (j - (len(ms) - 1) / 2) * width
        y = np.array([max(d.split_percent, 1e-12) for d in sel])
        ax.bar(x, y, width=width, label=f"m = {m}")
    if floor is not None:
        ax.axhline(floor, color="k", ls=":", lw=1, label="numerical floor")
    ax.set_yscale("log")
    ax.set_xlabel("nodal diameters n")
    ax.set_ylabel(label("split"))
    if ds:
        ax.set_xticks(sorted({d.n for d in ds}))
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    return ax


def plot_fe_doublets(fe_modes: Any, table: Any, axes: Any = None) -> Any:
    """Both shapes of the most-split doublet and the bar chart of splits (three axes).

    Returns the array of the three axes (created in one figure if ``axes`` is None).
    """
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(1, 3, figsize=(14.0, 4.2), layout="constrained")
    axes = np.asarray(axes).ravel()
    d = table.most_split()
    if d is None:
        for ax in axes[:2]:
            ax.set_axis_off()
            ax.text(0.5, 0.5, "no doublets", ha="center", va="center", transform=ax.transAxes)
    else:
        psi = "" if not np.isfinite(d.orientation_deg) else rf", $\psi$ = {d.orientation_deg:.1f}$^\circ$"
        plot_mode_shape(fe_modes, d.low, axes[0], f"{mode_title(d.n, d.m)} low: {d.f_low_hz:.1f} Hz{psi}")
        plot_mode_shape(fe_modes, d.high, axes[1],
                        f"high: {d.f_high_hz:.1f} Hz (split {d.split_percent:.3g} %)")
    plot_splits(table, axes[2])
    axes[2].set_title("doublet splits")
    return axes


def plot_split_comparison(comparison: Any, ax: Any = None) -> Any:
    """FE split and first-order estimates versus imperfection size (log-log).

    ``comparison`` is a :class:`~discsqueal.analysis.splits.SplitComparison`.
    """
    ax = _axes(ax)
    rows = comparison.rows
    x = np.array([r.size for r in rows])
    ax.plot(x, [r.fe_split_percent for r in rows], "ko-", label="FE (Argyris)")
    ax.plot(x, [r.removed_percent for r in rows], "s--", label="first order, energy removed")
    if any(r.polarized_percent != r.removed_percent for r in rows):
        ax.plot(x, [r.polarized_percent for r in rows], "^--", label="first order, free-edge polarised")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(comparison.label)
    ax.set_ylabel(label("split"))
    ax.set_title(mode_title(comparison.n, comparison.m))
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return ax


_AGREEMENT_COLOURS = ("#d9d9d9", "#b2182b", "#fdb863", "#2166ac")


def plot_cea_floquet(cmap: Any, ax: Any = None) -> Any:
    """Categorical map of frozen CEA versus Floquet (a :class:`CeaFloquetMap`), with a legend.

    Colours: both stable (grey), both unstable (red), CEA alarm that Floquet
    clears (orange), Floquet instability that CEA misses (blue).
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    from .analysis.cea import AGREEMENT

    ax = _axes(ax)
    X, Y = np.meshgrid(cmap.x_values, cmap.y_values)
    cm = ListedColormap(_AGREEMENT_COLOURS)
    norm = BoundaryNorm(np.arange(-0.5, len(AGREEMENT) + 0.5), cm.N)
    ax.pcolormesh(X, Y, cmap.agreement, cmap=cm, norm=norm, shading="auto")
    frac = cmap.fractions()
    handles = [Patch(facecolor=c, edgecolor="k", lw=0.3, label=f"{name} ({100 * frac[name]:.0f} %)")
               for c, name in zip(_AGREEMENT_COLOURS, AGREEMENT)]
    ax.legend(handles=handles, loc="lower right", fontsize=7, framealpha=0.85)
    ax.set_xlabel(label(cmap.x_name))
    ax.set_ylabel(label(cmap.y_name))
    ax.set_title(f"n = {cmap.n}: frozen CEA vs Floquet ({cmap.readings.name})")
    return ax


def plot_growth_rate(growth: Any, floquet_exponent: float | None = None, ax: Any = None, response: Any = None) -> Any:
    """Norm envelope of free responses (a :class:`GrowthRate`) with the fitted and Floquet slopes.

    ``response`` (a :class:`TimeResponse` of the same system) adds the densely
    sampled log norm, showing the periodic modulation that sampling at whole
    periods removes.
    """
    ax = _axes(ax)
    if response is not None:
        ax.plot(response.t, response.log_norm, "-", color="0.6", lw=0.7, label="ln|state|, dense")
    t = growth.times
    ln = np.asarray(growth.log_norm)
    rates = np.asarray(growth.rates)
    b = np.asarray(growth.intercept)
    for j in range(ln.shape[0]):
        (line,) = ax.plot(t, ln[j], "o", ms=4, label=f"IC {j}: fit {rates[j]:.4g} 1/s")
        ax.plot(t, b[j] + rates[j] * t, "--", color=line.get_color(), lw=1)
    if floquet_exponent is not None:
        k = growth.discard
        b0 = float(np.mean(ln[:, k:] - floquet_exponent * t[k:]))
        ax.plot(t, b0 + floquet_exponent * t, "k:", lw=1.5, label=f"Floquet {floquet_exponent:.4g} 1/s")
    ax.axvspan(t[0], t[growth.discard], color="0.9", zorder=0, label="transient (not fitted)")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(r"$\ln\|[q,\ \dot q/\omega_s]\|$")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return ax


def _grid_label(point: dict) -> str:
    return ", ".join(f"{k} = {v:g}" for k, v in point.items()) or "nominal"


def plot_instability_probability(report: Any, ax: Any = None) -> Any:
    """Probability of instability versus nodal diameters n with its confidence interval, one line per grid point.

    ``report`` is a :class:`~discsqueal.study.report.StudyReport`.
    """
    ax = _axes(ax)
    G = len(report.grid)
    for g in range(G):
        st = [s for s in report.of(g) if s.valid]
        if not st:
            continue
        n = np.array([s.n + 0.04 * (g - (G - 1) / 2) for s in st])
        p = np.array([s.probability for s in st])
        err = np.array([[s.probability - s.ci_low for s in st], [s.ci_high - s.probability for s in st]])
        ax.errorbar(n, p, yerr=err, fmt="o-", capsize=3, label=_grid_label(report.grid[g]))
    ax.set_xlabel("nodal diameters n")
    ax.set_ylabel(f"P(unstable), {report.confidence:.0%} {report.interval} interval")
    ax.set_ylim(-0.03, 1.03)
    ax.set_xticks(sorted({d[0] for d in report.doublets}))
    if G > 1:
        ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    ax.set_title(report.name, fontsize=9)
    return ax


def plot_study_histogram(report: Any, quantity: str = "floquet_exponent", ax: Any = None, grid_point: int = 0) -> Any:
    """Histograms of ``"split_percent"`` or ``"floquet_exponent"`` over the samples of one grid point, per doublet."""
    ax = _axes(ax)
    key = "split_values" if quantity == "split_percent" else "exponent_values"
    for s in report.of(grid_point):
        vals = np.asarray(getattr(s, key))
        if vals.size:
            ax.hist(vals, bins=max(5, min(30, vals.size // 2)), alpha=0.55, label=f"n = {s.n}, m = {s.m}")
    if quantity != "split_percent":
        ax.axvline(0.0, color="k", lw=0.8, ls="--")
    ax.set_xlabel(label("split") if quantity == "split_percent" else "largest Floquet exponent [1/s]")
    ax.set_ylabel("samples")
    ax.legend(fontsize=7)
    ax.set_title(_grid_label(report.grid[grid_point]), fontsize=8)
    return ax


def plot_study_sensitivity(report: Any, doublet: int = 0, ax: Any = None, grid_point: int = 0, top: int = 10) -> Any:
    """Spearman rank correlation of the sampled tolerances with the Floquet exponent of one doublet (largest first)."""
    ax = _axes(ax)
    s = report.of(grid_point)[doublet]
    items = [(v, r) for v, r in s.sensitivity if np.isfinite(r)][:top][::-1]
    y = np.arange(len(items))
    ax.barh(y, [r for _, r in items], color=["C3" if r > 0 else "C0" for _, r in items])
    ax.set_yticks(y, [v for v, _ in items], fontsize=7)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlim(-1, 1)
    ax.set_xlabel(r"Spearman $\rho$ with the Floquet exponent")
    ax.set_title(f"n = {s.n}, m = {s.m} ({s.valid} samples)", fontsize=9)
    return ax


def write_study_figures(report: Any, out: Any, which: tuple[str, ...]) -> dict[str, str]:
    """The PNG figures of a study report named in ``which`` (:data:`~discsqueal.study.design.FIGURES`), written atomically."""
    from pathlib import Path

    import matplotlib.pyplot as plt

    from .output import save_figure as save

    out = Path(out)
    files = {}
    if "probability" in which:
        ax = plot_instability_probability(report)
        files["probability"] = str(save(out / "probability.png", ax.figure))
        plt.close(ax.figure)
    if "histograms" in which:
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
        plot_study_histogram(report, "split_percent", ax=axes[0])
        plot_study_histogram(report, "floquet_exponent", ax=axes[1])
        files["histograms"] = str(save(out / "histograms.png", fig))
        plt.close(fig)
    if "sensitivity" in which and report.variables and report.doublets:
        nd = len(report.doublets)
        fig, axes = plt.subplots(1, nd, figsize=(4.2 * nd, 3.8), squeeze=False)
        for j in range(nd):
            plot_study_sensitivity(report, doublet=j, ax=axes[0, j])
        fig.tight_layout()
        files["sensitivity"] = str(save(out / "sensitivity.png", fig))
        plt.close(fig)
    return files
