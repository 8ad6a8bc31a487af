"""Benchmark: the FE-backed verdict (2x2 doublets + N-mode ladder) with time stepping against Hill's method.

The five-bolt disc of ``tests/test_pipeline.py`` (coarse mesh, Kirchhoff,
band 4-8 kHz, ladder 1.0 / 1.15 / 1.3 of the band top, 14-18 FE modes per
rung), analysed twice in this process with BLAS pinned to one thread and the
FE stage solved once:

* today: ``[analysis] method = "piecewise"`` (k = 720; every ladder point a
  Floquet spectrum by multiple shooting), the default before this change;
* new: ``method = "hill"`` (the default now).

Prints both times, their ratio, the two verdict statements and each
doublet's 2x2 and N-mode critical friction side by side.

Run: ``python benchmarks/bench_fe_ladder.py [--mesh 0.03 0.006]``.
"""

from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

from discsqueal.analysis.pipeline import analyse, fe_stage  # noqa: E402
from discsqueal.files.conditions import parse_conditions  # noqa: E402
from discsqueal.files.toml import decode  # noqa: E402
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings  # noqa: E402
from discsqueal.parameters import seo_kang_disc  # noqa: E402

GEOMETRY = DiscGeometry(disc=seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=5, hole_radius=0.006,
                                                                               pitch_radius=0.045),),
                        name="five bolt (test)")
CONDITIONS = """
[contact]
inner_radius_mm = 90
outer_radius_mm = 150
angle_deg = 40
stiffness_N_per_m3 = 0.35e11
pre_stress_Pa = 8e5
friction = 0.5
[operation]
speed_rad_s = 3
[analysis]
band_hz = [4000, 8000]
ladder = [1.0, 1.15, 1.3]
tolerance = 0.05
method = "{method}"
"""


def run(method: str, mesh: MeshSettings, fe) -> tuple[float, object]:  # noqa: ANN001
    cond = parse_conditions(decode(CONDITIONS.format(method=method), "bench"), "bench")
    t0 = time.perf_counter()
    res = analyse(GEOMETRY, cond, mesh_settings=mesh, fe=fe, plate_theory="kirchhoff")
    return time.perf_counter() - t0, res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", nargs=2, type=float, default=(0.03, 0.006), metavar=("SIZE", "BOUNDARY"),
                    help="mesh size and boundary size in m (default: the test mesh 0.03 0.006)")
    args = ap.parse_args()
    mesh = MeshSettings(size=args.mesh[0], boundary_size=args.mesh[1])
    cond = parse_conditions(decode(CONDITIONS.format(method="hill"), "bench"), "bench")
    st = cond.analysis
    fe = fe_stage(GEOMETRY, mesh_settings=mesh, band_hz=st.band_hz, element=st.element, top_hz=st.solve_top_hz,
                  plate_theory="kirchhoff")
    print(f"{GEOMETRY.name}: {fe.fe_modes.ndofs} DOFs, {fe.fe_modes.n_modes} FE modes up to the ladder's top")
    times, results = {}, {}
    for method in ("piecewise", "hill"):
        times[method], results[method] = run(method, mesh, fe)
        print(f"{method:>9}: {times[method]:8.1f} s  {results[method].statement}", flush=True)
    print(f"ratio piecewise / hill: {times['piecewise'] / times['hill']:.1f}x")
    print("| n | m | 2x2 mu_cr piecewise | 2x2 mu_cr hill | N-mode mu_cr piecewise | N-mode mu_cr hill |")
    print("|---|---|---|---|---|---|")
    for a, b in zip(results["piecewise"].verdicts, results["hill"].verdicts):
        print(f"| {a.n} | {a.m} | {a.critical_friction:.5f} | {b.critical_friction:.5f} "
              f"| {a.n_mode_critical_friction:.5f} | {b.n_mode_critical_friction:.5f} |")


if __name__ == "__main__":
    main()
