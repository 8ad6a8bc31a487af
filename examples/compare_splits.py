"""User story 2: compare analytic and FE splits, and the stability verdicts they give.

For a few imperfection patterns of the paper's disc (5 bolt holes at the hub;
8 holes in the friction ring of radius 4, 6 and 8 mm; a point mass; a
thickness harmonic of order 2n), side by side:

- the FE split of the doublet the pattern splits and the first-order
  perturbation estimate (:func:`discsqueal.fem.perturbation.estimate_split`,
  the pipeline's hole model, and the plain "hole removed" model);
- the stability verdict (critical friction, largest Floquet exponent at the
  operating point mu = 0.5) of (a) the paper's analytic 2x2 model with the FE
  split imposed and (b) the FE-backed 2x2 model (the real perturbed FE pair),
  both from :func:`discsqueal.analysis.pipeline.analyse`.

Module level: a coarse mesh and two patterns (fast; the test suite asserts the
headline).  The one command::

    python examples/compare_splits.py

prints the full table (default mesh, all patterns, both readings presets) and
writes docs/figures/analytic_vs_fe.png.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from decimal import Decimal
from typing import Any

from discsqueal.files.conditions import parse_conditions
from discsqueal.fem.perturbation import estimate_split
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings, PointMass, ThicknessHarmonic
from discsqueal.parameters import seo_kang_disc
from discsqueal.analysis.pipeline import analyse, fe_stage

DISC = seo_kang_disc()

#: the paper's pad and speed (examples/conditions/paper_pad.toml), as a dict
CONDITIONS = {
    "contact": {"inner_radius_mm": 90, "outer_radius_mm": 150, "angle_deg": 40, "center_deg": 0,
                "stiffness_N_per_m3": 0.35e11, "pre_stress_Pa": 8e5, "friction": 0.5},
    "operation": {"speed_rad_s": 3},
    "analysis": {"readings": "derived", "steps": 720, "critical_friction": True, "friction_max": 1.0,
                 "n_mode": False},
}

#: band around each doublet (Hz): only that doublet is analysed
BANDS = {4: (4200.0, 5000.0), 5: (6500.0, 7600.0)}


def _toml_numbers(doc: Any) -> Any:
    """Floats as Decimal, as the TOML decoder gives them (``parse_conditions`` rejects plain floats)."""
    if isinstance(doc, dict):
        return {k: _toml_numbers(v) for k, v in doc.items()}
    if isinstance(doc, list):
        return [_toml_numbers(v) for v in doc]
    return Decimal(repr(doc)) if isinstance(doc, float) else doc


def ring_holes(radius_mm: float) -> DiscGeometry:
    """Eight holes of radius ``radius_mm`` on the 115 mm circle (mid friction ring); splits n = 4."""
    pat = BoltHolePattern(count=8, hole_radius=radius_mm * 1e-3, pitch_radius=0.115, offset=math.radians(22.5))
    return DiscGeometry(disc=DISC, bolt_patterns=(pat,), name=f"8 ring holes R {radius_mm:g} mm")


#: name -> (geometry, nodal diameters of the doublet it splits)
PATTERNS: dict[str, tuple[DiscGeometry, int]] = {
    "5 hub bolt holes R 6 mm": (DiscGeometry(disc=DISC, bolt_patterns=(BoltHolePattern(count=5, hole_radius=0.006,
                                                                                           pitch_radius=0.045),),
                                             name="5 hub bolt holes"), 5),
    "8 ring holes R 4 mm": (ring_holes(4.0), 4),
    "8 ring holes R 6 mm": (ring_holes(6.0), 4),
    "8 ring holes R 8 mm": (ring_holes(8.0), 4),
    "point mass 20 g at r 140 mm": (DiscGeometry(disc=DISC, point_masses=(PointMass.polar(0.140, 0.0, 0.020),),
                                                 name="point mass"), 4),
    "thickness k = 8, A = 0.5 %": (DiscGeometry(disc=DISC, thickness_harmonics=(ThicknessHarmonic(order=8,
                                                                                                   amplitude=0.005),),
                                                name="thickness harmonic"), 4),
}


@dataclass(frozen=True)
class SplitVerdict:
    """One pattern under one readings preset (split in %, exponents in 1/s at mu = 0.5)."""

    pattern: str
    readings: str
    n: int
    fe_split_percent: float
    estimate_percent: float
    estimate_removed_percent: float
    fe_critical_friction: float
    fe_exponent: float
    analytic_critical_friction: float
    analytic_exponent: float


def compare(name: str, mesh_settings: MeshSettings, readings: tuple[str, ...] = ("derived",)) -> list[SplitVerdict]:
    """FE stage once, then :func:`analyse` per readings preset; the doublet of ``PATTERNS[name]``."""
    geometry, n = PATTERNS[name]
    band = BANDS[n]
    fe = fe_stage(geometry, mesh_settings=mesh_settings, band_hz=band)
    removed = estimate_split(geometry, n, 0, hole_model="removed").split_percent
    rows = []
    for rd in readings:
        doc = {**CONDITIONS, "analysis": {**CONDITIONS["analysis"], "readings": rd, "band_hz": list(band)}}
        res = analyse(geometry, parse_conditions(_toml_numbers(doc), "compare_splits"), mesh_settings=mesh_settings, fe=fe)
        v = next(v for v in res.verdicts if (v.n, v.m) == (n, 0))
        rows.append(SplitVerdict(pattern=name, readings=rd, n=n, fe_split_percent=v.split_percent,
                                 estimate_percent=v.split_estimate_percent, estimate_removed_percent=removed,
                                 fe_critical_friction=v.critical_friction,
                                 fe_exponent=v.floquet_exponent, analytic_critical_friction=v.analytic_critical_friction,
                                 analytic_exponent=v.analytic_floquet_exponent))
    return rows


def table(rows: list[SplitVerdict]) -> str:
    """Markdown table of the rows."""
    out = ["| pattern | readings | n | FE split % | estimate % | estimate (hole removed) % | mu_cr analytic (FE split) | mu_cr FE 2x2 "
           "| exponent analytic @ 0.5 (1/s) | exponent FE 2x2 @ 0.5 (1/s) |",
           "|---|---|---|---|---|---|---|---|---|---|"]

    def mu(x: float) -> str:
        return "stable" if math.isnan(x) else f"{x:.4f}"

    for r in rows:
        out.append(f"| {r.pattern} | {r.readings} | {r.n} | {r.fe_split_percent:.4f} | {r.estimate_percent:.4f} | {r.estimate_removed_percent:.4f} "
                   f"| {mu(r.analytic_critical_friction)} | {mu(r.fe_critical_friction)} "
                   f"| {r.analytic_exponent:.2f} | {r.fe_exponent:.2f} |")
    return "\n".join(out)


COARSE = MeshSettings(size=0.03, boundary_size=0.006)
coarse_rows = [r for name in ("8 ring holes R 8 mm", "point mass 20 g at r 140 mm") for r in compare(name, COARSE)]

#: headline: critical friction of the FE-backed 2x2 model of the 8 ring holes R 8 mm disc (coarse mesh, derived)
HEADLINE = coarse_rows[0].fe_critical_friction


def plot(rows: list[SplitVerdict]):  # noqa: ANN201 - matplotlib figure
    """Splits (left) and critical friction (right) per pattern; returns the figure."""
    import matplotlib.pyplot as plt
    import numpy as np

    names = list(dict.fromkeys(r.pattern for r in rows))
    x = np.arange(len(names))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5.5))
    first = {r.pattern: r for r in rows if r.readings == rows[0].readings}
    a1.bar(x - 0.2, [first[p].fe_split_percent for p in names], 0.4, label="FE")
    a1.bar(x + 0.2, [first[p].estimate_percent for p in names], 0.4, label="first-order estimate")
    a1.set_yscale("log")
    a1.set_ylabel("split (%)")
    a1.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
    a1.legend()
    a1.set_title("doublet split")
    presets = list(dict.fromkeys(r.readings for r in rows))
    w = 0.8 / (2 * len(presets))
    k = 0
    for p in presets:
        sel = {r.pattern: r for r in rows if r.readings == p}
        for attr, lab in (("analytic_critical_friction", "analytic, FE split"), ("fe_critical_friction", "FE 2x2")):
            a2.bar(x - 0.4 + w * (k + 0.5), [getattr(sel[q], attr) for q in names], w, label=f"{lab} ({p})")
            k += 1
    a2.set_ylabel("critical friction coefficient")
    a2.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
    a2.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.45), ncol=2)
    a2.set_title("stability verdict")
    fig.tight_layout()
    return fig


def main() -> None:
    """The full comparison: default mesh, all patterns, both presets; table and figure."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    from discsqueal.output import save_figure

    print("coarse (module level):")
    print(table(coarse_rows))
    rows = [r for name in PATTERNS for r in compare(name, MeshSettings(), readings=("derived", "paper"))]
    print("\nfull (default mesh):")
    print(table(rows))
    root = Path(__file__).resolve().parents[1]
    print("figure:", save_figure(root / "docs" / "figures" / "analytic_vs_fe.png", plot(rows)))


if __name__ == "__main__":
    main()
