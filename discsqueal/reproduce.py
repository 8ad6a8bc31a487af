"""Reproduce the paper: Table 2, the Fig. 3 convergence study, Figs. 4-6 maps.

``discsqueal reproduce --out DIR`` writes into DIR:

``table2.csv``            analytic frequencies beside the paper's Table 2
``fig3_convergence.png``  spectral radius versus steps per revolution (4 cases)
``fig4_n{n}.png``         (split, mu) maps with the root-found boundary, n = 4..7
``fig4_boundaries.png``   critical mu versus split, both readings presets
``fig5_n{n}.png``         (split, contact angle) maps at mu = 0.5
``fig6_n{n}.png``         (split, contact stiffness) maps at mu = 0.5
``maps.nc``               every map and boundary, labelled (xarray/netCDF)
``summary.json``          the paper's claims beside ours, with numbers

The figures use the ``paper`` readings preset (the one meant to reproduce the
print); the boundaries are computed with both presets.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .fem.analytic import analytic_mode
from .floquet.maps import FloquetSettings, StabilityMap, critical_boundary, stability_map
from .floquet.result import floquet_analysis
from .output import save_figure, write_json, write_netcdf, write_text
from .parameters import seo_kang_2025
from .reduced.doublet import doublet_system
from .reduced.readings import DERIVED, PAPER

TABLE2_HZ = {1: 1012, 2: 1366, 3: 2673, 4: 4629, 5: 7089, 6: 10022, 7: 13418}
FIG3_CASES = [(4, 0.25), (5, 0.1), (6, 0.3), (7, 0.6)]
PAPER_MINIMA = {4: 0.7, 5: 0.3, 6: 0.2}


def table2(system=None) -> list[dict[str, Any]]:
    system = system or seo_kang_2025()
    rows = []
    for n, paper in TABLE2_HZ.items():
        f = analytic_mode(system.disc, n, 0).frequency_hz
        rows.append({"n": n, "paper_hz": paper, "discsqueal_hz": f, "rounded_equal": round(f) == paper})
    return rows


def convergence_study(steps: list[int], readings=PAPER, split: float = 0.2) -> dict[str, Any]:
    """Spectral radius over one revolution versus k (piecewise-constant, left points) for Fig. 3."""
    system = seo_kang_2025()
    out: dict[str, Any] = {"steps": steps, "cases": []}
    for n, mu in FIG3_CASES:
        ps = doublet_system(system, n, split, readings=readings, friction=mu)
        rho = [float(floquet_analysis(ps, k, form=readings.state_form, over="revolution").log_spectral_radius) for k in steps]
        ref = floquet_analysis(ps, 4 * max(steps), method="magnus4", form=readings.state_form, over="minimal")
        out["cases"].append({
            "n": n,
            "friction": mu,
            "log_spectral_radius": rho,
            "reference_log_spectral_radius": float(ref.log_spectral_radius),
            "reference_exponent": float(ref.floquet_exponent),
        })
    return out


def _critical_angle(smap: StabilityMap) -> np.ndarray:
    """Smallest unstable contact angle at each split (NaN if none)."""
    unst = smap.unstable  # (angle, split)
    ang = smap.y_values
    out = np.full(smap.x_values.size, np.nan)
    for j in range(smap.x_values.size):
        k = np.flatnonzero(unst[:, j])
        if k.size:
            out[j] = ang[k[0]]
    return out


def reproduce(out: Path, *, quick: bool = False, progress: bool = False) -> dict[str, Any]:
    """Run the whole reproduction into ``out``; returns the summary (also written as JSON)."""
    import xarray as xr

    from .plotting import plot_boundaries, plot_convergence, plot_stability_map

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    system = seo_kang_2025()
    g = 9 if quick else 41
    splits = np.linspace(0.0, 1.0, g)
    mus = np.linspace(0.0, 1.0, g)
    angles = np.linspace(10.0, 90.0, g)
    kcs = np.linspace(0.0, 1.0e11, g)
    settings = FloquetSettings(steps=720, method="piecewise", sample="left", over="minimal")
    lines: list[str] = []
    summary: dict[str, Any] = {"preset": "seo-kang-2025", "figure_readings": PAPER.describe(), "quick": quick}

    # Table 2
    rows = table2(system)
    csv = "n,paper_hz,discsqueal_hz,rounded_equal\n" + "".join(
        f"{r['n']},{r['paper_hz']},{r['discsqueal_hz']:.3f},{r['rounded_equal']}\n" for r in rows
    )
    write_text(out / "table2.csv", csv)
    summary["table2"] = rows
    lines.append("Table 2: " + ", ".join(f"n={r['n']} {r['discsqueal_hz']:.1f} Hz ({r['paper_hz']})" for r in rows))

    # Fig. 3
    steps = [45, 90, 180, 360, 720] if quick else [45, 90, 180, 360, 720, 1440, 2880]
    conv = convergence_study(steps)
    summary["fig3"] = conv
    ax = plot_convergence(np.array(steps), {f"n={c['n']}, mu={c['friction']}": np.exp(c["log_spectral_radius"]) for c in conv["cases"]},
                          ylabel="spectral radius over one revolution")
    ax.set_yscale("log")
    save_figure(out / "fig3_convergence.png", ax.figure)
    for c in conv["cases"]:
        k720 = steps.index(720)
        err = abs(c["log_spectral_radius"][k720] - c["reference_log_spectral_radius"]) / max(abs(c["reference_log_spectral_radius"]), 1e-300)
        c["relative_error_log_rho_at_720"] = err
        lines.append(f"Fig. 3: n={c['n']} mu={c['friction']}: ln(rho) at k=720 {c['log_spectral_radius'][k720]:.5g}, converged {c['reference_log_spectral_radius']:.5g} (rel. error {err:.2%})")

    datasets = {}
    # Fig. 4: maps over (split, mu) and root-found boundaries
    bounds = {"paper": [], "derived": []}
    for n in (4, 5, 6, 7):
        m4 = stability_map(system, n, ("split", splits), ("friction", mus), readings=PAPER, settings=settings)
        b = critical_boundary(system, n, splits, readings=PAPER, settings=settings, scan=g, xtol=1e-5)
        bd = critical_boundary(system, n, splits, readings=DERIVED, settings=settings, scan=g, xtol=1e-5)
        bounds["paper"].append(b)
        bounds["derived"].append(bd)
        ax = plot_stability_map(m4, boundary=b)
        save_figure(out / f"fig4_n{n}.png", ax.figure)
        datasets[f"fig4_n{n}"] = m4.to_xarray()
        if progress:
            print(f"  fig4 n={n} done", flush=True)
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 2, figsize=(10, 4), layout="constrained", sharey=True)
    plot_boundaries(bounds["paper"], ax=axs[0]).set_title("paper readings")
    plot_boundaries(bounds["derived"], ax=axs[1]).set_title("derived readings")
    save_figure(out / "fig4_boundaries.png", fig)
    plt.close("all")
    summary["fig4"] = {}
    for name, bl in bounds.items():
        summary["fig4"][name] = [
            {"n": b.n, "split_at_min": b.minimum()[0], "min_critical_mu": b.minimum()[1], "critical_mu": b.critical.tolist(), "split": b.split.tolist()}
            for b in bl
        ]
    for rec_p, rec_d in zip(summary["fig4"]["paper"], summary["fig4"]["derived"]):
        n = rec_p["n"]
        claim = f"paper: min near {PAPER_MINIMA[n]} %" if n in PAPER_MINIMA else "paper: unstable region below mu = 0.2"
        lines.append(
            f"Fig. 4: n={n}: min critical mu {rec_p['min_critical_mu']:.3f} at split {rec_p['split_at_min']:.3f} % (paper readings), "
            f"{rec_d['min_critical_mu']:.3f} at {rec_d['split_at_min']:.3f} % (derived); {claim}"
        )

    # n = 1..3 stable at mu = 0.5 (over the split range)
    low = {}
    for name, rd in (("paper", PAPER), ("derived", DERIVED)):
        worst = []
        for n in (1, 2, 3):
            ps = doublet_system(system, n, splits, readings=rd, friction=0.5)
            res = floquet_analysis(ps, 720, form=rd.state_form, over="minimal")
            worst.append(float(np.max(res.floquet_exponent)))
        low[name] = worst
    summary["n1_3_max_exponent_mu05"] = low
    lines.append("n = 1..3 at mu = 0.5, max exponent over split 0..1 %: paper " + ", ".join(f"{x:.3g}" for x in low["paper"]) +
                 "; derived " + ", ".join(f"{x:.3g}" for x in low["derived"]) + " 1/s (all < 0 means stable, as the paper says)")

    # Figs. 5 and 6 at mu = 0.5
    summary["fig5"] = {}
    summary["fig6"] = {}
    for n in (4, 5, 6, 7):
        m5 = stability_map(system, n, ("split", splits), ("angle", angles), readings=PAPER, settings=settings)
        save_figure(out / f"fig5_n{n}.png", plot_stability_map(m5).figure)
        datasets[f"fig5_n{n}"] = m5.to_xarray()
        ca = _critical_angle(m5)
        summary["fig5"][str(n)] = {"split": splits.tolist(), "smallest_unstable_angle_deg": ca.tolist(),
                                   "unstable_fraction": float(np.mean(m5.unstable))}
        m6 = stability_map(system, n, ("split", splits), ("stiffness", kcs), readings=PAPER, settings=settings)
        save_figure(out / f"fig6_n{n}.png", plot_stability_map(m6).figure)
        datasets[f"fig6_n{n}"] = m6.to_xarray()
        # critical k_c at each split: smallest unstable stiffness on the grid
        ck = np.full(splits.size, np.nan)
        for j in range(splits.size):
            k = np.flatnonzero(m6.unstable[:, j])
            if k.size:
                ck[j] = kcs[k[0]]
        summary["fig6"][str(n)] = {"split": splits.tolist(), "smallest_unstable_kc": ck.tolist(),
                                   "unstable_fraction": float(np.mean(m6.unstable))}
        plt.close("all")
        lines.append(
            f"Fig. 5: n={n}: smallest unstable angle {ca[0]:.1f} deg at split 0, {np.nanmin(ca) if np.any(np.isfinite(ca)) else float('nan'):.1f} deg min over splits; "
            f"Fig. 6: smallest unstable k_c {ck[0]:.3g} N/m^3 at split 0, {ck[-1]:.3g} at split 1 %"
        )
        if progress:
            print(f"  fig5/6 n={n} done", flush=True)

    ds = xr.Dataset()
    for name, d in datasets.items():
        for var in ("floquet_exponent", "unstable"):
            da = d[var].rename({dim: f"{name}_{dim}" for dim in d[var].dims})
            ds[f"{name}_{var}"] = da
    for name, bl in bounds.items():
        for b in bl:
            ds[f"boundary_{name}_n{b.n}"] = xr.DataArray(b.critical, dims=["boundary_split"], coords={"boundary_split": b.split},
                                                          attrs={"long_name": "critical friction coefficient", "readings": name})
    ds.attrs.update({"source": "discsqueal reproduce", "paper": "Seo & Kang, Lubricants 2025, 13, 69", "quick": int(quick)})
    write_netcdf(out / "maps.nc", ds)
    summary["lines"] = lines
    write_json(out / "summary.json", summary)
    return summary
