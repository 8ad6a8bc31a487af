"""Benchmark: ``discsqueal modes`` of a 30k-DOF disc with holes, with its mesh-error estimate, old path against new.

Both paths run in this process with BLAS pinned to one thread (threadpoolctl),
on the same meshes: the fine solve of ``examples/discs/five_bolt.toml``
(29.9k DOFs at the default mesh, default band n <= 8 of the ``modes``
command) and the coarser solve of the mesh-error estimate (every boundary
edge count halved).

* baseline: the path when issue 13 was filed -- the plate assembled as then
  (``legacy_fe.py``: all basis tables of the mesh built with the basis, COO ->
  CSR), ARPACK asked for k = 12, 24, 48 (``method="legacy"``), the analytic
  roots of the identification rescanned for every mode (memo cleared);
* new: element matrices block by block of triangles, K and M summed into a
  CSR pattern built from the DOF map's entities, one LU at the band top whose
  inertia counts the modes, block Krylov solver on it
  (:func:`discsqueal.fem.eigen.shift_invert_modes`), memoised analytic roots.

Each path runs ``--repeat`` times (default 3), alternating; the run of least
total CPU time of each counts.  It prints CPU seconds per stage, the ratio new / baseline, the largest
relative frequency difference (fine and coarse meshes; the target is 1e-9)
and the largest difference of the mesh-error estimates.  Then the wall time
of the ``modes`` command end to end: first run (cold cache) and second run
(FE cache hit), each in a fresh interpreter.

Run::

    python benchmarks/bench_modes.py
    python benchmarks/bench_modes.py --disc examples/discs/ring_holes.toml
    python benchmarks/bench_modes.py --no-cli      # skip the end-to-end runs
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))  # legacy_fe: the baseline's assembly


def run_path(geometry, settings, band, method: str, clear_roots: bool) -> dict:
    from discsqueal.analysis.mesh_errors import coarser, compare_tables
    from discsqueal.fem import analytic
    from discsqueal.fem.eigen import solve_modes
    from discsqueal.fem.identify import identify_modes
    from discsqueal.meshes.gmsh_mesh import mesh_disc
    from legacy_fe import legacy_assemble_plate

    out: dict = {"cpu": {}}
    tables, modes = [], []
    for level, s in (("fine", settings), ("coarse", coarser(settings))):
        c0 = time.process_time()
        dm = mesh_disc(geometry, s)
        marks: dict = {}
        system = legacy_assemble_plate(dm) if method == "legacy" else None
        fm = solve_modes(dm, band_hz=band, method=method, system=system,
                         progress=lambda st, t: marks.__setitem__(st, time.process_time()))
        c1 = time.process_time()
        if clear_roots:
            analytic._ROOTS.clear()  # noqa: SLF001 - the baseline rescans the roots as the old code did
        table = identify_modes(fm, m_max=3)
        c2 = time.process_time()
        out["cpu"][f"{level} mesh+assembly"] = marks["factorisation"] - c0
        out["cpu"][f"{level} eigensolve"] = c1 - marks["factorisation"]
        out["cpu"][f"{level} identify"] = c2 - c1
        out[f"{level} dofs"] = fm.ndofs
        tables.append(table)
        modes.append(fm)
    out["errors"] = compare_tables(tables[0], tables[1])
    out["modes"] = modes
    out["total"] = sum(out["cpu"].values())
    return out


def cli_seconds(disc: Path, cache_dir: str, extra: list[str]) -> str:
    """Wall and CPU seconds of one ``discsqueal modes`` in a fresh interpreter."""
    import resource

    env = dict(os.environ, DISCSQUEAL_CACHE_DIR=cache_dir, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "discsqueal", "modes", str(disc), "--quiet", *extra], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return f"{wall:.2f} s wall / {cpu:.2f} s CPU"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--disc", default=str(ROOT / "examples/discs/five_bolt.toml"))
    ap.add_argument("--no-cli", action="store_true", help="skip the end-to-end command timings")
    ap.add_argument("--repeat", type=int, default=3,
                    help="runs of each path, alternating; the one with the least total CPU time counts")
    a = ap.parse_args(argv)

    from threadpoolctl import threadpool_limits

    from discsqueal.analysis.fe import default_band_hz
    from discsqueal.files.disc import read_disc
    from discsqueal.meshes.gmsh_mesh import MeshSettings

    df = read_disc(a.disc)
    settings = df.mesh or MeshSettings()
    band = default_band_hz(df.geometry.disc, 8, 0)
    load0 = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    with threadpool_limits(limits=1, user_api="blas"):
        run_path(df.geometry, settings.with_(size=0.05, boundary_size=0.01), band, "block", False)  # warm imports
        olds, news = [], []
        for _ in range(max(1, a.repeat)):  # alternating: a slow spell of the shared machine hits both paths
            olds.append(run_path(df.geometry, settings, band, "legacy", True))
            news.append(run_path(df.geometry, settings, band, "block", False))
        old = min(olds, key=lambda r: r["total"])
        new = min(news, key=lambda r: r["total"])
        spread = (f"totals over {len(olds)} runs: baseline {min(r['total'] for r in olds):.2f}-"
                  f"{max(r['total'] for r in olds):.2f} s, new {min(r['total'] for r in news):.2f}-"
                  f"{max(r['total'] for r in news):.2f} s")
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"modes of {Path(a.disc).name}: {old['fine dofs']} DOFs (coarse {old['coarse dofs']}), band 0-{band[1]:.0f} Hz, "
          f"{new['modes'][0].n_modes} modes; BLAS pinned to 1 thread; load average before {load0}, after {load}")
    print(f"{'CPU seconds':<24} {'baseline':>9} {'new':>9} {'ratio':>7}")
    for k in old["cpu"]:
        print(f"{k:<24} {old['cpu'][k]:>9.2f} {new['cpu'][k]:>9.2f} {new['cpu'][k] / old['cpu'][k]:>7.2f}")
    print(f"{'total':<24} {old['total']:>9.2f} {new['total']:>9.2f} {new['total'] / old['total']:>7.2f}")
    print(f"(the run of least total CPU time of each path; {spread})")
    for i, level in enumerate(("fine", "coarse")):
        fo, fn = old["modes"][i].omega, new["modes"][i].omega
        print(f"{level}: {fo.size} / {fn.size} modes, max relative frequency difference "
              f"{np.max(np.abs(fn / fo - 1)) if fo.size == fn.size else float('nan'):.1e}")
    ef, nf = old["errors"].frequency_hz, new["errors"].frequency_hz
    es = np.array([old["errors"].split_percent[k] for k in sorted(old["errors"].split_percent)])
    ns = np.array([new["errors"].split_percent[k] for k in sorted(new["errors"].split_percent)])
    print(f"mesh-error estimates: max |difference| {np.nanmax(np.abs(nf - ef)):.1e} Hz (largest estimate "
          f"{np.nanmax(ef):.2g} Hz); splits above the floor: max |difference| "
          f"{np.nanmax(np.abs(ns - es)[es > 1e-5], initial=0.0):.1e} %")
    if a.no_cli:
        return
    with tempfile.TemporaryDirectory() as tmp:
        first = cli_seconds(Path(a.disc), tmp, [])
        second = cli_seconds(Path(a.disc), tmp, [])
        nocache = cli_seconds(Path(a.disc), tmp, ["--no-cache"])
    print(f"discsqueal modes {Path(a.disc).name} end to end (fresh interpreter): first run {first}, "
          f"second run (FE cache hit) {second}, --no-cache {nocache}")


if __name__ == "__main__":
    main()
