"""User story 1: analyse an asymmetric disc geometry, from its drawing to a squeal verdict.

The paper's disc with eight 16 mm holes in the friction ring (examples/discs/ring_holes.toml)
under the paper's pad (examples/conditions/paper_pad.toml).  An 8-fold pattern
splits the doublets with 2n a multiple of 8: n = 4 here.  The script computes
at module level (a coarse mesh, so the test suite runs it in seconds) and,
run as a script, prints the verdict table and writes the verdict figure.

    python examples/analyse_asymmetric_disc.py
"""

from dataclasses import replace
from pathlib import Path

from discsqueal.files.conditions import read_conditions
from discsqueal.meshes import MeshSettings
from discsqueal.files.disc import load_disc
from discsqueal.analysis.pipeline import analyse

HERE = Path(__file__).parent
geometry = load_disc(HERE / "discs" / "ring_holes.toml")
conditions = read_conditions(HERE / "conditions" / "paper_pad.toml")
# a quick run: doublets n = 4..7 only, no N-mode model; coarse mesh
conditions = replace(conditions, analysis=replace(conditions.analysis, band_hz=(4000.0, 15000.0), n_mode=False))
# Kirchhoff (the paper's plate theory; analyse defaults to Mindlin, see examples/thick_disc_verdicts.py)
result = analyse(geometry, conditions, mesh_settings=MeshSettings(size=0.015, boundary_size=0.003), plate_theory="kirchhoff")

n4 = next(v for v in result.verdicts if (v.n, v.m) == (4, 0))
#: headline: the FE split of the n = 4 doublet in percent (allowed by the 8-fold pattern)
HEADLINE = n4.split_percent

if __name__ == "__main__":
    from discsqueal.output import save_figure
    from discsqueal.plotting import plot_verdicts

    print(result.statement)
    for v in result.verdicts:
        print(f"n = {v.n}, m = {v.m}: {v.f_low_hz:9.1f} Hz  split {v.split_percent:.4f} % (estimate {v.split_estimate_percent:.4f} %)"
              f"  2x2 exponent {v.floquet_exponent:8.3f} 1/s  {v.verdict}  critical friction {v.critical_friction:.3f}")
    print("figure:", save_figure("ring_holes_verdicts.png", plot_verdicts(result)[0].figure))
