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


def _crit_value(x: float, top: float) -> float:
    """A critical friction to draw: NaN (stable up to ``top``) is drawn at ``top``."""
    return top if x is None or not np.isfinite(x) else float(x)


def plot_verdicts(result: Any, axes: Any = None) -> Any:
    """The verdict figure of ``discsqueal analyse``: split, exponents and critical friction per doublet.

    Three panels, one group of bars per doublet (labelled "n = 4, m = 0" with its
    frequency in Hz): the FE split and its first-order estimate on a log axis
    with the numerical floor drawn; the largest Floquet exponent of the FE 2x2
    model (coloured by verdict), of the paper's model with the FE split and of
    the converged N-mode model; the critical friction of the same three models
    beside the operating friction (a bar at the top with a hatch: stable up to
    ``friction_max``).  Returns the array of the three axes.
    """
    from matplotlib.patches import Patch

    from .analysis.mesh_errors import SPLIT_FLOOR_PERCENT

    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(3, 1, figsize=(7, 8.0), layout="constrained", sharex=True)
    axes = np.asarray(axes).ravel()
    ax0, ax1, ax2 = axes
    vs = result.verdicts
    labels = [f"{mode_title(v.n, v.m)}\n{v.f_low_hz:.0f} Hz" for v in vs]
    x = np.arange(len(vs))
    w = 0.27
    floor = SPLIT_FLOOR_PERCENT
    ax0.bar(x - w / 2, [max(v.split_percent, floor / 10) for v in vs], w, color="tab:purple", label="FE split")
    ax0.bar(x + w / 2, [max(v.split_estimate_percent, floor / 10) for v in vs], w, color="plum",
            label="first-order estimate")
    ax0.errorbar(x - w / 2, [max(v.split_percent, floor / 10) for v in vs],
                 yerr=[v.split_error_percent if np.isfinite(v.split_error_percent) else 0.0 for v in vs],
                 fmt="none", ecolor="k", capsize=3, lw=0.8, label="mesh error")
    ax0.axhline(floor, color="k", ls=":", lw=1, label=f"numerical floor {floor:g} % (splits below: none)")
    ax0.set_yscale("log")
    ax0.set_ylabel(label("split"))
    ax0.legend(fontsize=7, loc="best")
    ax0.grid(alpha=0.3, axis="y")
    c = result.system.contact
    ax0.set_title(f"{result.name}: operating friction {c.friction:g}")

    colors = [VERDICT_COLOURS.get(v.verdict, "0.5") for v in vs]
    ax1.bar(x - w, [v.floquet_exponent for v in vs], w, color=colors,
            yerr=[v.exponent_error if np.isfinite(v.exponent_error) else 0.0 for v in vs], capsize=2)
    ax1.bar(x, [v.analytic_floquet_exponent for v in vs], w, color="0.75")
    nm = [v.n_mode_floquet_exponent for v in vs]
    has_nm = any(np.isfinite(e) for e in nm)
    if has_nm:
        ax1.bar(x + w, nm, w, color="k")
    ax1.axhline(0, color="k", lw=0.8)
    seen = [k for k in VERDICT_COLOURS if any(v.verdict == k for v in vs)]
    handles = [Patch(color=VERDICT_COLOURS[k], label=f"FE 2x2 model: {k}") for k in seen]
    handles.append(Patch(color="0.75", label="paper model, FE split"))
    if has_nm:
        handles.append(Patch(color="k", label="N-mode model (the verdict)"))
    ax1.set_ylabel("largest Floquet exponent [1/s]\n(> 0: vibration grows)")
    ax1.legend(handles=handles, fontsize=7, loc="best")
    ax1.grid(alpha=0.3, axis="y")

    top = float(result.settings.friction_max)
    series = []
    if result.settings.critical_friction:
        series += [("FE 2x2 model", [v.critical_friction for v in vs], "tab:red"),
                   ("paper model, FE split", [v.analytic_critical_friction for v in vs], "0.75")]
    if result.verdict is not None:
        series.append(("N-mode model", [v.n_mode_critical_friction for v in vs], "k"))
    if not series:
        ax2.text(0.5, 0.5, "critical friction not computed\n([analysis] critical_friction = false, n_mode = false)",
                 ha="center", va="center", transform=ax2.transAxes, fontsize=8)
    for j, (name, vals, col) in enumerate(series):
        xs = x + (j - (len(series) - 1) / 2) * w
        ys = [_crit_value(u, top) for u in vals]
        hatch = ["//" if not np.isfinite(u) else "" for u in vals]
        bars = ax2.bar(xs, ys, w, color=col, label=name)
        for b, h in zip(bars, hatch):
            if h:
                b.set_hatch(h)
                b.set_alpha(0.35)
    ax2.axhline(c.friction, color="tab:red", ls="--", lw=1, label=f"operating friction {c.friction:g}")
    ax2.bar([np.nan], [np.nan], color="w", edgecolor="k", hatch="//", label=f"hatched: stable up to {top:g}")
    ax2.set_ylim(0, top * 1.08)
    ax2.set_ylabel("critical friction coefficient\n(squeal above it)")
    ax2.set_xticks(x, labels, fontsize=7)
    ax2.set_xlabel("doublet (n nodal diameters, m nodal circles; lower frequency)")
    ax2.legend(fontsize=7, loc="best")
    ax2.grid(alpha=0.3, axis="y")
    return axes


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


#: Brake squeal's frequency range (Hz): the doublets ``modes --figure`` draws by default.
SQUEAL_BAND_HZ = (1000.0, 16000.0)


def plot_splits(table: Any, ax: Any = None, floor: float | None = None, highlight: Sequence[tuple[int, int]] = ()) -> Any:
    """Bar chart of the doublet splits (percent, log scale) per nodal-diameter count n.

    ``table`` is a :class:`~discsqueal.fem.identify.ModeTable`; doublets with
    m > 0 are drawn next to the m = 0 bars.  ``floor`` (percent, default the
    identification floor :data:`~discsqueal.fem.identify.ORIENTATION_FLOOR_PERCENT`)
    is drawn as a line: bars below it are numerical noise, not splits.
    ``highlight`` ((n, m) pairs) outlines those bars.
    """
    from .fem.identify import ORIENTATION_FLOOR_PERCENT

    ax = _axes(ax)
    floor = ORIENTATION_FLOOR_PERCENT if floor is None else float(floor)
    ds = list(table.doublets)
    ms = sorted({d.m for d in ds}) or [0]
    width = 0.8 / len(ms)
    for j, m in enumerate(ms):
        sel = [d for d in ds if d.m == m]
        x = np.array([d.n for d in sel], dtype=float) + (j - (len(ms) - 1) / 2) * width
        y = np.array([max(d.split_percent, 1e-12) for d in sel])
        bars = ax.bar(x, y, width=width, label=f"m = {m} (nodal circles)")
        for b, d in zip(bars, sel):
            if (d.n, d.m) in set(highlight):
                b.set_edgecolor("k")
                b.set_linewidth(1.5)
    ax.axhline(floor, color="k", ls=":", lw=1, label=f"numerical floor {floor:g} %: below it, not split")
    ax.set_yscale("log")
    ax.set_xlabel("nodal diameters n")
    ax.set_ylabel(label("split"))
    if ds:
        ax.set_xticks(sorted({d.n for d in ds}))
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    return ax


#: Most doublets :func:`plot_fe_doublets` draws by default (the largest splits of the squeal band).
MAX_DEFAULT_SHAPES = 6


def squeal_band_doublets(table: Any, band_hz: tuple[float, float] = SQUEAL_BAND_HZ) -> list[Any]:
    """The doublets of ``table`` with both frequencies in ``band_hz`` (default :data:`SQUEAL_BAND_HZ`)."""
    lo, hi = band_hz
    return [d for d in table.doublets if lo <= d.f_low_hz and d.f_high_hz <= hi]


def plot_fe_doublets(fe_modes: Any, table: Any, axes: Any = None, doublets: Sequence[Any] | None = None) -> Any:
    """Both shapes of each doublet in ``doublets`` (one row each) beside the bar chart of all splits.

    ``doublets`` defaults to :func:`squeal_band_doublets` (the doublets in
    brake squeal's 1-16 kHz; the :data:`MAX_DEFAULT_SHAPES` most split of them).  Returns the flat array of axes: two per
    doublet, then the split chart (created in one figure if ``axes`` is None).
    """
    if doublets is None:  # the squeal band; at most MAX_DEFAULT_SHAPES rows (the largest splits), in (n, m) order
        band = squeal_band_doublets(table)
        keep = sorted(band, key=lambda d: -d.split_percent)[:MAX_DEFAULT_SHAPES]
        doublets = sorted(keep, key=lambda d: (d.n, d.m))
    ds = list(doublets)
    rows = max(1, len(ds))
    if axes is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(12.5, 3.6 * rows), layout="constrained")
        gs = fig.add_gridspec(rows, 3)
        shape_axes = [fig.add_subplot(gs[i, j]) for i in range(rows) for j in range(2)]
        axes = np.array(shape_axes + [fig.add_subplot(gs[:, 2])], dtype=object)
    axes = np.asarray(axes, dtype=object).ravel()
    if not ds:
        for ax in axes[:2]:
            ax.set_axis_off()
            ax.text(0.5, 0.5, "no doublets in the chosen band", ha="center", va="center", transform=ax.transAxes)
    for i, d in enumerate(ds):
        psi = "" if not np.isfinite(d.orientation_deg) else rf", $\psi$ = {d.orientation_deg:.1f}$^\circ$"
        plot_mode_shape(fe_modes, d.low, axes[2 * i], f"{mode_title(d.n, d.m)} lower: {d.f_low_hz:.1f} Hz{psi}")
        plot_mode_shape(fe_modes, d.high, axes[2 * i + 1],
                        f"{mode_title(d.n, d.m)} upper: {d.f_high_hz:.1f} Hz (split {d.split_percent:.3g} %)")
    plot_splits(table, axes[-1], highlight=[(d.n, d.m) for d in ds])
    axes[-1].set_title("doublet splits (outlined: shapes drawn)")
    return axes


def plot_disc(geometry: Any, contact: Any = None, ax: Any = None) -> Any:
    """Drawing of the disc (mm): hub, outer edge, holes (numbered), point masses (g) and the pad sector.

    ``geometry`` is a :class:`~discsqueal.meshes.geometry.DiscGeometry`,
    ``contact`` a :class:`~discsqueal.parameters.Contact` (optional).
    """
    from matplotlib.patches import Circle, Patch, Wedge

    ax = _axes(ax, figsize=(4.8, 4.8))
    a, b = geometry.inner_radius * 1e3, geometry.outer_radius * 1e3
    handles = []
    ax.add_patch(Circle((0, 0), b, facecolor="0.88", edgecolor="k", lw=1))
    ax.add_patch(Circle((0, 0), a, facecolor="0.55", edgecolor="k", lw=1, hatch="xx"))
    handles.append(Patch(facecolor="0.88", edgecolor="k", label=f"disc, {a:g}-{b:g} mm, h = {geometry.disc.thickness * 1e3:g} mm"))
    handles.append(Patch(facecolor="0.55", edgecolor="k", hatch="xx", label=f"hub ({geometry.disc.inner_edge})"))
    if contact is not None:
        c0 = np.degrees(contact.center)
        half = np.degrees(contact.angle) / 2
        ax.add_patch(Wedge((0, 0), contact.outer_radius * 1e3, c0 - half, c0 + half,
                           width=(contact.outer_radius - contact.inner_radius) * 1e3,
                           facecolor="tab:orange", alpha=0.55, edgecolor="tab:orange"))
        handles.append(Patch(facecolor="tab:orange", alpha=0.55,
                             label=f"pad: {np.degrees(contact.angle):g} deg, {contact.inner_radius * 1e3:g}-"
                                   f"{contact.outer_radius * 1e3:g} mm"))
    holes = geometry.all_holes()
    for i, h in enumerate(holes):
        ax.add_patch(Circle((h.x * 1e3, h.y * 1e3), h.radius * 1e3, facecolor="w", edgecolor="k", lw=0.8))
        if len(holes) <= 24:
            ax.annotate(str(i), (h.x * 1e3, h.y * 1e3), ha="center", va="center", fontsize=6)
    if holes:
        handles.append(Patch(facecolor="w", edgecolor="k", label=f"{len(holes)} holes (numbered)"))
    for pm in geometry.point_masses:
        ax.plot(pm.x * 1e3, pm.y * 1e3, "D", color="tab:green", ms=6)
        ax.annotate(f"{pm.mass * 1e3:.3g} g", (pm.x * 1e3, pm.y * 1e3), xytext=(4, 4), textcoords="offset points",
                    fontsize=7, color="tab:green")
    if geometry.point_masses:
        handles.append(ax.plot([], [], "D", color="tab:green", label="point masses")[0])
    if geometry.thickness_harmonics:
        desc = ", ".join(f"k = {t.order}: {t.amplitude:+.2g}" for t in geometry.thickness_harmonics)
        handles.append(Patch(facecolor="none", edgecolor="none", label=f"thickness harmonics {desc}"))
    ax.set_xlim(-1.08 * b, 1.08 * b)
    ax.set_ylim(-1.08 * b, 1.08 * b)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    ax.set_title(geometry.name or "disc", fontsize=9)
    return ax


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
            ax.hist(vals, bins=max(5, min(30, vals.size // 2)), alpha=0.55, label=mode_title(s.n, s.m))
    if quantity != "split_percent":
        ax.axvline(0.0, color="k", lw=0.8, ls="--")
    ax.set_xlabel(label("split") if quantity == "split_percent" else "largest Floquet exponent [1/s]")
    ax.set_ylabel("samples")
    ax.legend(fontsize=7)
    ax.set_title(_grid_label(report.grid[grid_point]), fontsize=8)
    return ax


_FIELD_WORDS = {"dr_mm": "radial position error [mm]", "dtheta_deg": "angular position error [deg]",
                "dR_mm": "radius error [mm]", "mass_g": "mass [g]", "theta_deg": "angle [deg]", "r_mm": "radius [mm]",
                "relative_amplitude": "relative amplitude", "phase_deg": "phase [deg]"}


def input_words(name: str) -> str:
    """A sampled study input in words: ``"pattern0.hole3.dr_mm"`` -> ``"bolt hole 3: radial position error [mm]"``."""
    import re

    m = re.fullmatch(r"pattern(\d+)\.hole(\d+)\.(\w+)", name)
    if m:
        pat = f" (pattern {m.group(1)})" if m.group(1) != "0" else ""
        return f"bolt hole {m.group(2)}{pat}: {_FIELD_WORDS.get(m.group(3), m.group(3))}"
    m = re.fullmatch(r"point_mass(\d+)\.(\w+)", name)
    if m:
        return f"added point mass: {_FIELD_WORDS.get(m.group(2), m.group(2))}"
    m = re.fullmatch(r"thickness(\d+)\.(\w+)", name)
    if m:
        return f"thickness harmonic k = {m.group(1)}: {_FIELD_WORDS.get(m.group(2), m.group(2))}"
    q = QUANTITIES.get(name)
    if q is None:
        from .quantities import by_key

        q = by_key(name)
    return q.label if q is not None else name


def spearman_band(samples: int, confidence: float = 0.95) -> float:
    """Half-width of the band in which Spearman's rho of ``samples`` independent pairs falls with ``confidence``.

    Under no correlation rho is about normal with standard deviation
    1 / sqrt(N - 1); a rho inside +-z / sqrt(N - 1) is not distinguishable from zero.
    """
    from scipy.stats import norm

    if samples < 3:
        return 1.0
    return float(norm.ppf(0.5 + confidence / 2) / np.sqrt(samples - 1))


def plot_study_sensitivity(report: Any, doublet: int = 0, ax: Any = None, grid_point: int = 0, top: int = 10) -> Any:
    """Spearman rank correlation of the sampled tolerances with the Floquet exponent of one doublet (largest first).

    The grey band is :func:`spearman_band` at the report's confidence: bars
    inside it are not distinguishable from zero with this many samples.
    """
    from matplotlib.patches import Patch

    ax = _axes(ax)
    s = report.of(grid_point)[doublet]
    items = [(v, r) for v, r in s.sensitivity if np.isfinite(r)][:top][::-1]
    y = np.arange(len(items))
    band = spearman_band(s.valid, report.confidence)
    ax.axvspan(-band, band, color="0.85", zorder=0)
    ax.barh(y, [r for _, r in items], color=["C3" if r > 0 else "C0" for _, r in items])
    ax.set_yticks(y, [input_words(v) for v, _ in items], fontsize=7)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlim(-1, 1)
    ax.set_xlabel(r"Spearman $\rho$ with the Floquet exponent")
    handles = [Patch(color="C3", label="raises the exponent"), Patch(color="C0", label="lowers it"),
               Patch(color="0.85", label=f"|rho| < {band:.2f}: not significant ({report.confidence:.0%})")]
    ax.legend(handles=handles, fontsize=6, loc="lower right")
    ax.set_title(f"{mode_title(s.n, s.m)} ({s.valid} samples)", fontsize=9)
    return ax


def sweep_axes(report: Any) -> list[str]:
    """Names of the swept parameters of a study report that take more than one value, in grid order."""
    names: list[str] = []
    for point in report.grid:
        for k in point:
            if k not in names:
                names.append(k)
    return [k for k in names if len({p.get(k) for p in report.grid}) > 1]


def plot_study_heatmaps(report: Any, quantity: str = "probability", axes: Any = None) -> Any:
    """One heatmap per doublet over a 2-D sweep: P(unstable) (or ``"exponent"``, the median exponent) on the grid.

    Returns the array of axes (one figure, one panel per doublet).
    """
    xs_name, ys_name = sweep_axes(report)[:2]
    xs = sorted({p[xs_name] for p in report.grid})
    ys = sorted({p[ys_name] for p in report.grid})
    nd = len(report.doublets)
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(1, nd, figsize=(4.4 * nd, 3.8), squeeze=False, layout="constrained")
    axes = np.asarray(axes, dtype=object).ravel()
    for j, (n, m) in enumerate(report.doublets):
        Z = np.full((len(ys), len(xs)), np.nan)
        for s in report.statistics:
            if (s.n, s.m) != (n, m):
                continue
            pt = report.grid[s.grid_point]
            val = s.probability if quantity == "probability" else s.exponent_quantiles[1]
            Z[ys.index(pt[ys_name]), xs.index(pt[xs_name])] = val
        ax = axes[j]
        if quantity == "probability":
            pc = ax.pcolormesh(xs, ys, Z, cmap="Reds", vmin=0, vmax=1, shading="nearest")
            cl = "P(unstable)"
        else:
            v = float(np.nanmax(np.abs(Z))) if np.isfinite(Z).any() else 1.0
            pc = ax.pcolormesh(xs, ys, Z, cmap="RdBu_r", vmin=-v, vmax=v, shading="nearest")
            cl = "median Floquet exponent [1/s]"
        ax.figure.colorbar(pc, ax=ax, label=cl)
        for yi, yv in enumerate(ys):
            for xi, xv in enumerate(xs):
                if np.isfinite(Z[yi, xi]):
                    ax.text(xv, yv, f"{Z[yi, xi]:.2g}", ha="center", va="center", fontsize=6)
        ax.set_xlabel(label(xs_name))
        ax.set_ylabel(label(ys_name))
        ax.set_title(mode_title(n, m), fontsize=9)
    return axes


def plot_ladder(verdict: Any, ax: Any = None) -> Any:
    """The mode-count ladder of a :class:`~discsqueal.analysis.verdict.SquealVerdict`: critical friction per doublet versus modes.

    A doublet with no critical friction up to ``friction_max`` on a rung is
    drawn as an open marker at the top ("stable up to").
    """
    ax = _axes(ax, figsize=(5.5, 3.6))
    top = float(verdict.friction_max)
    modes = [s.modes for s in verdict.ladder]
    keys = []
    for s in verdict.ladder:
        for d in s.doublets:
            if (d.n, d.m) not in keys:
                keys.append((d.n, d.m))
    for j, (n, m) in enumerate(keys):
        ys = [s.of(n, m).critical_friction if s.of(n, m) is not None else np.nan for s in verdict.ladder]
        col = f"C{j % 10}"
        if any(np.isfinite(ys)):
            ax.plot(modes, ys, "o-", color=col, label=mode_title(n, m))
        else:
            ax.plot([], [], "o", mfc="none", color=col, label=f"{mode_title(n, m)}: stable up to {top:g} on every rung")
        miss = [mo for mo, y in zip(modes, ys) if not np.isfinite(y)]
        if miss and any(np.isfinite(ys)):
            ax.plot(miss, [top] * len(miss), "o", mfc="none", color=col)
        elif miss:
            ax.plot(miss, [top] * len(miss), "o", mfc="none", color=col)
    ax.axhline(verdict.friction, color="tab:red", ls="--", lw=1, label=f"operating friction {verdict.friction:g}")
    ax.set_xscale("log")
    ax.set_xlabel("modes in the model (2 = each doublet's 2x2 model)")
    ax.set_ylabel("critical friction coefficient")
    ax.set_ylim(0, top * 1.08)
    ax.legend(fontsize=7, title=f"open markers at {top:g}: stable up to {top:g}", title_fontsize=7)
    ax.grid(alpha=0.3)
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
    if "heatmaps" in which and report.doublets and len(sweep_axes(report)) == 2:
        fig = plot_study_heatmaps(report).flat[0].figure
        files["heatmaps"] = str(save(out / "heatmaps.png", fig))
        plt.close(fig)
    return files
