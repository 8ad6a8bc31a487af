"""Reproduce the paper: Table 2, the Fig. 3 convergence study, Figs. 4-6 maps (the numbers).

:func:`reproduce_paper` computes everything and returns a :class:`Reproduction`;
``discsqueal reproduce --out DIR`` (:mod:`discsqueal.cli.reproduce`) draws and
writes it into DIR:

``table2.csv``            analytic frequencies beside the paper's Table 2
``fig3_convergence.png``  spectral radius versus steps per revolution (4 cases)
``fig4_n{n}.png``         (split, mu) maps with the root-found boundary, n = 4..7
``fig4_boundaries.png``   critical mu versus split, both readings presets
``fig4_nmode.png``        with ``--nmode``: critical mu versus split, N-mode model (9 modes) beside the 2x2, n = 4, 5
``fig5_n{n}.png``         (split, contact angle) maps at mu = 0.5
``fig6_n{n}.png``         (split, contact stiffness) maps at mu = 0.5
``maps.nc``               every map and boundary, labelled (xarray/netCDF)
``summary.json``          the paper's claims beside ours, with numbers

The figures use the ``paper`` readings preset (the one meant to reproduce the
print); the boundaries are computed with both presets.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..fem.analytic import analytic_mode
from ..floquet.result import floquet_analysis
from ..floquet.settings import PAPER_METHOD, FloquetSettings
from ..parameters import seo_kang_2025
from ..reduced.doublet import doublet_system
from ..reduced.readings import DERIVED, PAPER
from .maps import StabilityBoundary, StabilityMap, critical_boundary, stability_map
from .nmode_boundary import NModeBoundary, nmode_critical_boundary

__all__ = ["FIG3_CASES", "PAPER_MINIMA", "TABLE2_HZ", "Reproduction", "convergence_study", "reproduce_paper", "table2"]

TABLE2_HZ = {1: 1012, 2: 1366, 3: 2673, 4: 4629, 5: 7089, 6: 10022, 7: 13418}
FIG3_CASES = [(4, 0.25), (5, 0.1), (6, 0.3), (7, 0.6)]
PAPER_MINIMA = {4: 0.7, 5: 0.3, 6: 0.2}

#: The N-mode curves of Fig. 4 (the paper's figure as a multi-mode model draws it):
#: Hill's method, converged (a 26-mode critical friction takes about a second).
NMODE_SETTINGS = FloquetSettings(method="hill")


def table2(system: Any = None) -> list[dict[str, Any]]:
    """Analytic (m = 0, n) frequencies beside the paper's Table 2."""
    system = system or seo_kang_2025()
    rows = []
    for n, paper in TABLE2_HZ.items():
        f = analytic_mode(system.disc, n, 0).frequency_hz
        rows.append({"n": n, "paper_hz": paper, "discsqueal_hz": f, "rounded_equal": round(f) == paper})
    return rows


def convergence_study(steps: list[int], readings: Any = PAPER, split: float = 0.2) -> dict[str, Any]:
    """Spectral radius over one revolution versus k (piecewise-constant, left points) for Fig. 3."""
    system = seo_kang_2025()
    out: dict[str, Any] = {"steps": steps, "cases": []}
    for n, mu in FIG3_CASES:
        ps = doublet_system(system, n, split, readings=readings, friction=mu)
        rho = [float(floquet_analysis(ps, FloquetSettings(steps=k, over="revolution")).log_spectral_radius) for k in steps]
        ref = floquet_analysis(ps, FloquetSettings(steps=4 * max(steps), method="magnus4"))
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


@dataclass(frozen=True, eq=False)
class Reproduction:
    """Everything :func:`reproduce_paper` computed.

    Attributes
    ----------
    quick
        Coarse grids (9 points per axis instead of 41).
    table2
        Rows of :func:`table2`.
    fig3
        :func:`convergence_study` output (steps, cases).
    maps
        ``"fig4_n4"`` ... ``"fig6_n7"``: the :class:`~discsqueal.analysis.maps.StabilityMap` s.
    boundaries
        ``{"paper": [...], "derived": [...]}``: critical friction versus split, n = 4..7.
    nmode_boundaries
        :class:`~discsqueal.analysis.nmode_boundary.NModeBoundary` per doublet n = 4..6
        (paper readings): the N-mode model's critical friction versus split beside the 2x2.
    summary
        The paper's claims beside ours (JSON-ready), with ``"lines"``: one sentence per claim.
    """

    quick: bool
    table2: list
    fig3: dict
    maps: dict
    boundaries: dict
    summary: dict = field(default_factory=dict)
    nmode_boundaries: list = field(default_factory=list)

    @property
    def lines(self) -> list[str]:
        return list(self.summary.get("lines", []))


def _smallest_unstable(values: np.ndarray, unstable: np.ndarray) -> np.ndarray:
    """Per column of ``unstable[i_value, i_split]``: the smallest value flagged unstable (NaN if none)."""
    out = np.full(unstable.shape[1], np.nan)
    for j in range(unstable.shape[1]):
        k = np.flatnonzero(unstable[:, j])
        if k.size:
            out[j] = values[k[0]]
    return out


def _min_text(x: np.ndarray) -> str:
    return f"{np.nanmin(x):.1f}" if np.any(np.isfinite(x)) else "none"


def reproduce_paper(*, quick: bool = False, progress: Callable[[str], None] | None = None,
                    settings: FloquetSettings = PAPER_METHOD, nmode: bool = False) -> Reproduction:
    """Table 2, Fig. 3 and Figs. 4-6 of the paper with the ``paper`` readings (boundaries also ``derived``).

    ``nmode=True`` adds Fig. 4 as the N-mode model draws it (:func:`_nmode_fig4`): a split
    doublet makes the analytic N-mode system time-periodic, so each critical friction
    is a full-spectrum search (about 2 CPU minutes per point for 9 modes on this
    machine); off by default.
    """
    say = progress or (lambda msg: None)
    system = seo_kang_2025()
    g = 9 if quick else 41
    splits = np.linspace(0.0, 1.0, g)
    mus = np.linspace(0.0, 1.0, g)
    angles = np.linspace(10.0, 90.0, g)
    kcs = np.linspace(0.0, 1.0e11, g)
    lines: list[str] = []
    summary: dict[str, Any] = {"preset": "seo-kang-2025", "figure_readings": PAPER.describe(), "quick": quick}

    rows = table2(system)
    summary["table2"] = rows
    lines.append("Table 2: " + ", ".join(f"n={r['n']} {r['discsqueal_hz']:.1f} Hz ({r['paper_hz']})" for r in rows))

    steps = [45, 90, 180, 360, 720] if quick else [45, 90, 180, 360, 720, 1440, 2880]
    conv = convergence_study(steps)
    for c in conv["cases"]:
        k720 = steps.index(720)
        err = abs(c["log_spectral_radius"][k720] - c["reference_log_spectral_radius"]) / max(abs(c["reference_log_spectral_radius"]), 1e-300)
        c["relative_error_log_rho_at_720"] = err
        lines.append(f"Fig. 3: n={c['n']} mu={c['friction']}: ln(rho) at k=720 {c['log_spectral_radius'][k720]:.5g}, "
                     f"converged {c['reference_log_spectral_radius']:.5g} (rel. error {err:.2%})")
    summary["fig3"] = conv

    maps: dict[str, StabilityMap] = {}
    bounds: dict[str, list[StabilityBoundary]] = {"paper": [], "derived": []}
    for n in (4, 5, 6, 7):
        maps[f"fig4_n{n}"] = stability_map(system, n, ("split", splits), ("friction", mus), readings=PAPER, settings=settings)
        for name, rd in (("paper", PAPER), ("derived", DERIVED)):
            bounds[name].append(critical_boundary(system, n, splits, readings=rd, settings=settings, scan=g, xtol=1e-5))
        say(f"fig4 n={n} done")
    summary["fig4"] = {name: [{"n": b.n, "split_at_min": b.minimum()[0], "min_critical_mu": b.minimum()[1],
                               "stable_everywhere": b.stable_everywhere, "critical_mu": b.critical.tolist(),
                               "split": b.split.tolist()} for b in bl] for name, bl in bounds.items()}
    for rec_p, rec_d in zip(summary["fig4"]["paper"], summary["fig4"]["derived"]):
        n = rec_p["n"]
        claim = f"paper: min near {PAPER_MINIMA[n]} %" if n in PAPER_MINIMA else "paper: unstable region below mu = 0.2"

        def said(rec: dict, name: str) -> str:
            if rec["stable_everywhere"]:
                return f"stable up to mu = 1 at every split ({name} readings)"
            return f"min critical mu {rec['min_critical_mu']:.3f} at split {rec['split_at_min']:.3f} % ({name} readings)"

        lines.append(f"Fig. 4: n={n}: {said(rec_p, 'paper')}, {said(rec_d, 'derived')}; {claim}")

    nmode_curves = _nmode_fig4(system, quick, lines, summary, say) if nmode else []

    low = {}
    for name, rd in (("paper", PAPER), ("derived", DERIVED)):
        low[name] = [float(np.max(floquet_analysis(doublet_system(system, n, splits, readings=rd, friction=0.5),
                                                   settings).floquet_exponent)) for n in (1, 2, 3)]
    summary["n1_3_max_exponent_mu05"] = low
    lines.append("n = 1..3 at mu = 0.5, max exponent over split 0..1 %: paper " + ", ".join(f"{x:.3g}" for x in low["paper"]) +
                 "; derived " + ", ".join(f"{x:.3g}" for x in low["derived"]) + " 1/s (all < 0 means stable, as the paper says)")

    summary["fig5"], summary["fig6"] = {}, {}
    for n in (4, 5, 6, 7):
        m5 = maps[f"fig5_n{n}"] = stability_map(system, n, ("split", splits), ("angle", angles), readings=PAPER, settings=settings)
        ca = _smallest_unstable(angles, m5.unstable)
        summary["fig5"][str(n)] = {"split": splits.tolist(), "smallest_unstable_angle_deg": ca.tolist(),
                                   "unstable_fraction": float(np.mean(m5.unstable))}
        m6 = maps[f"fig6_n{n}"] = stability_map(system, n, ("split", splits), ("stiffness", kcs), readings=PAPER, settings=settings)
        ck = _smallest_unstable(kcs, m6.unstable)
        summary["fig6"][str(n)] = {"split": splits.tolist(), "smallest_unstable_kc": ck.tolist(),
                                   "unstable_fraction": float(np.mean(m6.unstable))}
        lines.append(
            f"Fig. 5: n={n}: smallest unstable angle {ca[0]:.1f} deg at split 0, {_min_text(ca)} deg min over splits; "
            f"Fig. 6: smallest unstable k_c {ck[0]:.3g} N/m^3 at split 0, {ck[-1]:.3g} at split 1 %"
        )
        say(f"fig5/6 n={n} done")
    summary["lines"] = lines
    return Reproduction(quick=quick, table2=rows, fig3=conv, maps=maps, boundaries=bounds, summary=summary,
                        nmode_boundaries=nmode_curves)


def _nmode_fig4(system: Any, quick: bool, lines: list[str], summary: dict[str, Any],
                say: Callable[[str], None]) -> list[NModeBoundary]:
    """Fig. 4 as the N-mode model draws it: n = 4, 5, paper readings, 9 modes, 6 splits (quick: 4 modes, 3 splits)."""
    splits = np.linspace(0.0, 1.0, 3 if quick else 6)
    modes, doublets = (4, (4,)) if quick else (9, (4, 5))
    out = []
    for n in doublets:
        b = nmode_critical_boundary(system, n, splits, modes=modes, readings=PAPER, settings=NMODE_SETTINGS, xtol=1e-3)
        out.append(b)
        s, c = b.minimum()
        s2, c2 = b.minimum_2x2()
        where = "stable up to mu = 1 at every split" if b.stable_everywhere else f"min critical mu {c:.3f} at split {s:.2f} %"
        lines.append(f"Fig. 4 (N-mode, {b.modes} modes, paper readings): n={n}: {where}; "
                     f"2x2: min critical mu {c2:.3f} at split {s2:.2f} %")
        say(f"fig4 N-mode n={n} done")
    summary["fig4_nmode"] = [b.to_dict() for b in out]
    return out
