"""Benchmark: mesh + assemble + eigensolve of the paper disc with a 5-hole pattern.

Prints the time per stage, DOFs and peak memory for the holed disc, and for the
hole-free disc meshed with the same settings (the baseline of the same run, with
the ratio) its error against the Bessel frequencies n = 0..8 (m = 0) and the
spurious doublet split.  ``--scan`` repeats this for candidate default settings.

Wall times on the shared 2-core machine vary 2-5x with other load (OpenBLAS
threads contend); the CPU time printed beside them is steadier, and
``OPENBLAS_NUM_THREADS=1`` costs nothing here.

Run::

    python benchmarks/bench_fe.py                 # current MeshSettings defaults
    python benchmarks/bench_fe.py --size 0.03 --boundary-size 0.002
    python benchmarks/bench_fe.py --scan
"""

from __future__ import annotations

import argparse
import math
import resource
import time
from dataclasses import dataclass

import numpy as np

from discsqueal.fem.analytic import analytic_mode
from discsqueal.fem.eigen import solve_modes
from discsqueal.fem.evaluate import nodal_diameters
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings, mesh_disc
from discsqueal.parameters import seo_kang_disc

N_MAX = 8
N_MODES = 26  # n = 0..8 (m = 0) plus the m = 1 modes below 17.3 kHz


@dataclass
class Run:
    label: str
    ndofs: int
    stages: dict[str, float]
    total: float
    cpu: float
    peak_mb: float
    mean_hz: np.ndarray
    split: np.ndarray


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: kB


def per_diameter(modes, n_max: int = N_MAX) -> tuple[np.ndarray, np.ndarray]:
    nd = nodal_diameters(modes.basis, modes.vectors, 0.13)
    f = modes.frequency_hz
    mean = np.full(n_max + 1, np.nan)
    split = np.zeros(n_max + 1)
    for n in range(n_max + 1):
        i = np.flatnonzero(nd == n)
        if n == 0 and i.size:
            mean[0] = f[i[0]]
        elif i.size >= 2:
            mean[n] = 0.5 * (f[i[0]] + f[i[1]])
            split[n] = (f[i[1]] - f[i[0]]) / mean[n]
    return mean, split


def run(label: str, geometry: DiscGeometry, settings: MeshSettings) -> Run:
    t0, c0 = time.perf_counter(), time.process_time()
    dm = mesh_disc(geometry, settings)
    t_mesh = time.perf_counter() - t0
    marks: dict[str, float] = {}
    modes = solve_modes(dm, n_modes=N_MODES, progress=lambda s, t: marks.__setitem__(s, t))
    total, cpu = time.perf_counter() - t0, time.process_time() - c0
    stages = {
        "mesh": t_mesh,
        "assembly": marks["factorisation"] - marks["assembly"],
        "factorisation": marks["eigensolve"] - marks["factorisation"],
        "eigensolve": marks["done"] - marks["eigensolve"],
    }
    mean, split = per_diameter(modes)
    return Run(label, modes.ndofs, stages, total, cpu, _peak_mb(), mean, split)


def report(settings: MeshSettings) -> tuple[float, float]:
    disc = seo_kang_disc()
    ref = np.array([analytic_mode(disc, n).frequency_hz for n in range(N_MAX + 1)])
    # radius 6 mm: reproduces the fe-notes n = 5 split of 0.0038 % (3 mm radius gives 0.0013 %)
    holes = BoltHolePattern(count=5, hole_radius=0.006, pitch_radius=0.045)
    base = run("hole-free", DiscGeometry(disc), settings)
    holed = run("5 holes", DiscGeometry(disc, bolt_patterns=(holes,)), settings)
    print(f"\nMeshSettings(size={settings.size}, boundary_size={settings.boundary_size}, "
          f"grading={settings.grading}, sector_symmetric={settings.sector_symmetric})")
    for r in (base, holed):
        st = "  ".join(f"{k} {v:5.2f}s" for k, v in r.stages.items())
        print(f"  {r.label:9s} DOFs {r.ndofs:6d}  {st}  total {r.total:5.2f}s (cpu {r.cpu:5.2f}s)  peak RSS {r.peak_mb:6.0f} MB")
    print(f"  ratio 5 holes / hole-free: time {holed.total / base.total:.2f}, DOFs {holed.ndofs / base.ndofs:.2f}")
    err = base.mean_hz / ref - 1
    print("  hole-free rel. error n=0..8: " + " ".join(f"{e:+.1e}" for e in err))
    print(f"  hole-free max |error| {np.nanmax(np.abs(err)):.2e}, max spurious split {100 * base.split[1:].max():.1e} %")
    print("  5-hole splits (%) n=1..8:   " + " ".join(f"{100 * s:.1e}" for s in holed.split[1:]))
    return float(np.nanmax(np.abs(err))), holed.total


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=float, default=None, help="interior element size in m")
    p.add_argument("--boundary-size", type=float, default=None, help="boundary edge length in m")
    p.add_argument("--scan", action="store_true", help="scan candidate default settings")
    a = p.parse_args(argv)
    if a.scan:
        rows = []
        for size, b in [(0.03, 0.003), (0.03, 0.0025), (0.03, 0.002), (0.02, 0.002), (0.03, 0.0015), (0.008, 0.001)]:
            s = MeshSettings(size=size, boundary_size=b)
            rows.append((size, b, *report(s)))
        print("\nsize      boundary  max|err| (hole-free)  time (5 holes)")
        for size, b, e, t in rows:
            print(f"{size:<9} {b:<9} {e:.2e}              {t:.2f}s {'<- meets 1e-4' if e < 1e-4 else ''}")
        return
    s = MeshSettings()
    if a.size is not None:
        s = s.with_(size=a.size)
    if a.boundary_size is not None:
        s = s.with_(boundary_size=a.boundary_size)
    report(s)


if __name__ == "__main__":
    main()
