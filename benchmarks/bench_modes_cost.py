"""Cost of a ``discsqueal modes DISC.toml`` run: Mindlin against Kirchhoff, same disc, same run.

What the command does, timed end to end in one process (min of ``--repeats``):
meshing, FE solve in the band, identification and the mesh-error estimate
(one coarser solve), each theory on its default mesh
(:func:`discsqueal.analysis.fe.default_mesh`; a file's ``[mesh]`` is ignored
so that both run on their own defaults).  Two bands: each theory's default
band (``default_band_hz``, as the command picks it) and the Kirchhoff band for
both (the same modes-per-band work for Mindlin; its modes are denser there).
The issue's target: Mindlin at most twice Kirchhoff.  The ratio is taken of
the CPU time of the process (one BLAS thread), which a shared, loaded machine
distorts far less than the wall time (both printed).

Run::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_modes_cost.py examples/discs/five_bolt.toml
"""

from __future__ import annotations

import argparse
import math
import time

from threadpoolctl import threadpool_limits

from discsqueal.analysis.fe import default_band_hz, solve_fe
from discsqueal.files.disc import read_disc


def run_once(geometry, band, theory) -> tuple[float, float, int, int]:
    """(CPU seconds of this process, wall seconds, DOFs, modes) of one ``modes`` run."""
    c, t = time.process_time(), time.perf_counter()
    stage = solve_fe(geometry, band_hz=band, m_max=3, plate_theory=theory)
    stage.mesh_errors()
    return time.process_time() - c, time.perf_counter() - t, stage.fe_modes.ndofs, stage.fe_modes.n_modes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("disc", nargs="+")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--n-max", type=int, default=8)
    args = ap.parse_args()
    with threadpool_limits(1):
        for path in args.disc:
            g = read_disc(path).geometry
            bands = {t: default_band_hz(g.disc, args.n_max, 0, t) for t in ("kirchhoff", "mindlin")}
            cases = [("kirchhoff", "kirchhoff"), ("mindlin", "mindlin"), ("mindlin", "kirchhoff")]
            res = {}
            for theory, band_of in cases:
                best, wall = math.inf, math.inf
                for _ in range(args.repeats):
                    dt, wt, ndofs, nm = run_once(g, bands[band_of], theory)
                    best, wall = min(best, dt), min(wall, wt)
                res[(theory, band_of)] = (best, ndofs, nm)
                print(f"{path}: {theory:9s} band 0-{bands[band_of][1]:.0f} Hz ({band_of}'s default): {ndofs} DOFs, "
                      f"{nm} modes, CPU {best:.2f} s, wall {wall:.2f} s (min of {args.repeats})", flush=True)
            k = res[("kirchhoff", "kirchhoff")][0]
            print(f"{path}: Mindlin/Kirchhoff CPU-time ratio: {res[('mindlin', 'mindlin')][0] / k:.2f} (each its default band), "
                  f"{res[('mindlin', 'kirchhoff')][0] / k:.2f} (Kirchhoff's band for both)", flush=True)


if __name__ == "__main__":
    main()
