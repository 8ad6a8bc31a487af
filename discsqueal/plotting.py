"""Figures (matplotlib, imported here only).  Every function takes ``ax=None`` and returns the axes.

Numerics never import this module; compute first, then plot the result object.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np


def _axes(ax: Any = None, figsize: tuple[float, float] = (5.0, 4.0)) -> Any:
    if ax is not None:
        return ax
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    return ax


_LABELS = {
    "split": r"frequency split $\varepsilon_n$ [%]",
    "friction": r"friction coefficient $\mu$",
    "angle": r"contact angle $\theta_c$ [deg]",
    "stiffness": r"contact stiffness $k_c$ [N/m$^3$]",
    "pre_stress": r"pre-stress $p_o$ [Pa]",
}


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
    ax.set_xlabel(_LABELS.get(smap.x_name, smap.x_name))
    ax.set_ylabel(_LABELS.get(smap.y_name, smap.y_name))
    ax.set_title(f"n = {smap.n} ({smap.readings.name} readings)")
    return ax


def plot_boundaries(boundaries: Sequence[Any], ax: Any = None) -> Any:
    """Critical friction (or stiffness) versus split for several doublets."""
    ax = _axes(ax)
    for b in boundaries:
        ax.plot(b.split, b.critical, label=f"n = {b.n}")
        s, c = b.minimum()
        if np.isfinite(c):
            ax.plot([s], [c], "o", color=ax.lines[-1].get_color(), ms=4)
    ax.set_xlabel(_LABELS["split"])
    ax.set_ylabel("critical " + _LABELS.get(boundaries[0].parameter, boundaries[0].parameter))
    ax.legend()
    ax.grid(alpha=0.3)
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
