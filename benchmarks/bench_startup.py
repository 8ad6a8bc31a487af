"""Benchmark: start-up cost of ``discsqueal stability`` and of a small map, old path against new.

Each command runs in a fresh interpreter (wall and CPU seconds of the child,
median of ``--repeat`` runs):

* baseline (the path before issue 13): every process imports numba and
  compiles the expm kernel (the old closures never hit numba's on-disk
  cache); reproduced by the time-stepping method of then (``--method
  piecewise``: today's default, Hill's method, never reaches the expm kernel
  for a single point), the compiled path forced for every batch and an empty
  numba cache directory on every run;
* new: a single point stays on numpy (numba not imported); a map large
  enough for the compiled kernel loads it from numba's on-disk cache.

It also prints what the first run after install costs (an empty numba cache:
the one compile of the kernel, paid by the first large map only) and counts
the files in the numba cache after the runs (they must not grow).

Run::

    python benchmarks/bench_startup.py
    python benchmarks/bench_startup.py --repeat 5
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
POINT = ["stability", "--n", "4", "--split", "0.2", "--friction", "0.3"]
MAP = ["map", "--n", "4", "--x", "split:0:1:41", "--y", "friction:0:1:41", "--steps", "720"]

RUN = """
import sys
from discsqueal.floquet import expm
if {force}:
    expm.COMPILED_MIN_BATCH = 0
from discsqueal.cli import main
sys.exit(main({args!r}))
"""


def timed(args: list[str], numba_dir: str, force: bool, out: str) -> tuple[float, float]:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg", NUMBA_CACHE_DIR=numba_dir)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", RUN.format(force=force, args=args)], env=env, check=True, cwd=out,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def median(runs: list[tuple[float, float]]) -> tuple[float, float]:
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    load0 = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    with tempfile.TemporaryDirectory() as tmp:
        warm = str(Path(tmp) / "numba")
        out = str(Path(tmp) / "out")
        os.makedirs(out)
        old = [timed(POINT + ["--method", "piecewise"], tempfile.mkdtemp(dir=tmp), True, out) for _ in range(a.repeat)]
        new = [timed(POINT, warm, False, out) for _ in range(a.repeat)]
        first_map = timed(MAP + ["--out", out], warm, False, out)
        files = sorted(p.name for p in Path(warm).rglob("*") if p.is_file())
        maps = [timed(MAP + ["--out", out], warm, False, out) for _ in range(a.repeat)]
        old_map = [timed(MAP + ["--out", out], tempfile.mkdtemp(dir=tmp), False, out) for _ in range(a.repeat)]
        grown = sorted(p.name for p in Path(warm).rglob("*") if p.is_file()) != files
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"{os.cpu_count()} CPUs, load average before {load0}, after {load}; median of {a.repeat} fresh interpreters")
    print(f"{'command':<44} {'wall [s]':>9} {'CPU [s]':>8}")
    for label, runs in (("stability (baseline: numba compile per run)", old), ("stability (new: numpy, no numba)", new),
                        ("41x41 map, numba cache empty every run", old_map), ("41x41 map, numba cache warm", maps)):
        w, c = median(runs)
        print(f"{label:<44} {w:>9.2f} {c:>8.2f}")
    (wo, co), (wn, cn) = median(old), median(new)
    print(f"stability ratio new / baseline: wall {wn / wo:.2f}, CPU {cn / co:.2f}")
    print(f"first map after install (empty numba cache: one compile): {first_map[0]:.2f} s wall, {first_map[1]:.2f} s CPU; "
          f"numba cache files: {len(files)}, grown after {a.repeat} more runs: {grown}")


if __name__ == "__main__":
    main()
