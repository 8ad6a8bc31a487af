"""Benchmark: convergence of hole-induced splits and of the FE mesh-error estimate.

For hole patterns on the paper disc (and a point mass, and the hole-free disc),
solves at ``boundary_refinement`` levels -1, 0 (the default mesh), 1 and 2
(every circle's edge count doubled per level, interior size unchanged) and
prints, per case:

- the allowed splits (2n a multiple of the hole count; the point mass: all)
  and the m = 0 frequencies at every level, the finest level as reference;
- the default-mesh split error against that reference;
- the estimate of :func:`discsqueal.analysis.mesh_errors.compare_tables` at
  levels 0 (from -1) and 1 (from 0) against the actual difference to the
  finest level, per split and per frequency (estimate / actual);
- the baseline of the same run: the package at ``--baseline-commit`` (today's
  default mesh and its one-coarser-solve estimate), extracted with ``git
  archive`` and run in a subprocess, against the same reference, and the
  wall time of one default solve (``solve_fe``) old and new, the minimum of
  ``--repeats`` runs each, BLAS pinned to one thread.

Run (all cases and levels: about 25 min on an idle 2-core machine; the
tables in docs/fe.md come from the second line, made on a loaded machine)::

    PYTHONPATH=$PWD nice -n 10 python benchmarks/bench_hole_convergence.py --json out.json
    PYTHONPATH=$PWD nice -n 10 python benchmarks/bench_hole_convergence.py --cases 8x5@110 3x5@90 4x3@60 pm \
        --levels -1 0 1 --repeats 1
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from discsqueal.analysis.fe import default_band_hz, solve_fe
from discsqueal.analysis.mesh_errors import SPLIT_FLOOR_PERCENT, compare_tables
from discsqueal.fem.analytic import analytic_mode
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings, PointMass
from discsqueal.parameters import seo_kang_disc

ROOT = Path(__file__).resolve().parents[1]
LEVELS = (-1, 0, 1, 2)
N_MAX = 8

#: name -> (hole count, hole radius m, pitch radius m); "pm": 50 g at r = 140 mm; "plain": no holes.
CASES = {
    "3x5@90": (3, 0.005, 0.090),
    "3x8@120": (3, 0.008, 0.120),
    "4x3@60": (4, 0.003, 0.060),
    "5x6@120": (5, 0.006, 0.120),
    "6x3@100": (6, 0.003, 0.100),
    "6x8@70": (6, 0.008, 0.070),
    "8x5@110": (8, 0.005, 0.110),
    "pm": None,
    "plain": None,
}


def geometry(name: str) -> DiscGeometry:
    disc = seo_kang_disc()
    if name == "plain":
        return DiscGeometry(disc, name=name)
    if name == "pm":
        return DiscGeometry(disc, point_masses=(PointMass.polar(0.14, 0.5, 0.05),), name=name)
    n, r, rp = CASES[name]
    return DiscGeometry(disc, bolt_patterns=(BoltHolePattern(n, r, rp),), name=name)


def allowed(name: str, n: int) -> bool:
    """Doublets a case splits physically (the others stay at the floor)."""
    if name == "plain":
        return False
    if name == "pm":
        return n >= 1
    return (2 * n) % CASES[name][0] == 0


def table_dict(table) -> dict:
    """JSON-able modes and doublets of a ModeTable."""
    return {"modes": [[md.index, md.n, md.m, md.frequency_hz] for md in table.modes],
            "doublets": [[d.n, d.m, d.split_percent] for d in table.doublets]}


BASELINE = r"""
import json, sys, time
from discsqueal.analysis.fe import solve_fe
from discsqueal.meshes import BoltHolePattern, DiscGeometry, PointMass
from discsqueal.parameters import seo_kang_disc
spec, band, repeats = json.loads(sys.argv[1])
disc = seo_kang_disc()
if spec is None:
    g = DiscGeometry(disc)
elif spec == "pm":
    g = DiscGeometry(disc, point_masses=(PointMass.polar(0.14, 0.5, 0.05),))
else:
    g = DiscGeometry(disc, bolt_patterns=(BoltHolePattern(*spec),))
best = float("inf")
for _ in range(repeats):
    t = time.perf_counter()
    st = solve_fe(g, band_hz=tuple(band))
    best = min(best, time.perf_counter() - t)
err = st.mesh_errors()
print(json.dumps({"time": best, "dofs": st.fe_modes.ndofs,
                  "modes": [[md.index, md.n, md.m, md.frequency_hz] for md in st.table.modes],
                  "doublets": [[d.n, d.m, d.split_percent] for d in st.table.doublets],
                  "est_f": [float(x) for x in err.frequency_hz],
                  "est_s": [[k[0], k[1], v] for k, v in err.split_percent.items()]}))
"""


def baseline(src: Path, name: str, band: tuple[float, float], repeats: int) -> dict:
    spec = None if name == "plain" else ("pm" if name == "pm" else list(CASES[name]))
    env = dict(os.environ, PYTHONPATH=str(src))
    out = subprocess.run([sys.executable, "-c", BASELINE, json.dumps([spec, list(band), repeats])], env=env,
                         capture_output=True, text=True, check=True, cwd=src)
    return json.loads(out.stdout.strip().splitlines()[-1])


def ranked(modes: list) -> dict:
    """(n, m, rank) -> frequency."""
    out, seen = {}, {}
    for _, n, m, f in sorted(modes, key=lambda x: x[3]):
        r = seen.get((n, m), 0)
        seen[(n, m)] = r + 1
        out[(n, m, r)] = f
    return out


def run_case(name: str, src: Path | None, repeats: int, levels: tuple[int, ...] = LEVELS) -> dict:
    g = geometry(name)
    band = default_band_hz(g.disc, N_MAX, 0)
    base = MeshSettings()
    stages, times = {}, {}
    for lev in levels:
        t = time.perf_counter()
        stages[lev] = solve_fe(g, mesh_settings=base.with_(boundary_refinement=lev), band_hz=band)
        times[lev] = time.perf_counter() - t
        print(f"  {name}: level {lev:+d}, {stages[lev].fe_modes.ndofs} DOFs, {times[lev]:.1f} s", file=sys.stderr, flush=True)
    old = None
    new_time = times[0]
    for _ in range(max(0, repeats - 1)):
        t = time.perf_counter()
        solve_fe(g, mesh_settings=base, band_hz=band)
        new_time = min(new_time, time.perf_counter() - t)
    if src is not None:
        old = baseline(src, name, band, repeats)
    est = {lev: compare_tables(stages[lev].table, stages[lev - 1].table) for lev in levels[1:-1]}
    out = {"name": name, "band_hz": list(band), "levels": list(levels),
           "dofs": {lev: st.fe_modes.ndofs for lev, st in stages.items()}, "time": times, "new_time": new_time,
           "tables": {lev: table_dict(st.table) for lev, st in stages.items()},
           "estimates": {lev: {"f": [float(x) for x in e.frequency_hz],
                               "s": [[k[0], k[1], v] for k, v in e.split_percent.items()],
                               "floor": sorted(e.at_floor)} for lev, e in est.items()},
           "segments": {lev: {k: st.mesh.boundary_segments(k) for k in ("inner", "outer", "hole_0") if k in st.mesh.boundary_names
                              and st.mesh.boundary_segments(k) > 0} for lev, st in stages.items()},
           "baseline": old}
    return out


def ratios(res: dict) -> dict:
    """Estimate / actual (difference to the finest level) of every frequency and split, per estimated level."""
    fin = max(res["levels"])
    ref_f = ranked(res["tables"][fin]["modes"])
    ref_s = {(n, m): s for n, m, s in res["tables"][fin]["doublets"]}
    out = {}
    for lev, e in res["estimates"].items():
        lev = int(lev)
        tab = res["tables"][lev]
        idx = {md[0]: md for md in tab["modes"]}
        rk = {}
        seen = {}
        for i, n, m, f in sorted(tab["modes"], key=lambda x: x[3]):
            r = seen.get((n, m), 0)
            seen[(n, m)] = r + 1
            rk[i] = (n, m, r)
        fr = []
        for i, est in enumerate(e["f"]):
            key = rk[idx[i][0]]
            if key in ref_f and math.isfinite(est):
                fr.append((key, est, abs(idx[i][3] - ref_f[key])))
        floor = {tuple(x) for x in e["floor"]}
        sr = []
        for n, m, est in e["s"]:
            s = next(x[2] for x in tab["doublets"] if x[0] == n and x[1] == m)
            if (n, m) in ref_s and (n, m) not in floor:
                sr.append(((n, m), est, abs(s - ref_s[(n, m)])))
        out[lev] = {"f": fr, "s": sr, "floor": sorted(floor)}
    return out


def report(res: dict) -> str:
    name, levels = res["name"], res["levels"]
    fin = max(levels)
    lines = [f"### {name}  (DOFs per level: " + ", ".join(f"{lev:+d}: {res['dofs'][lev]}" for lev in levels)
             + "; segments inner/outer/hole per level: "
             + ", ".join("/".join(str(v) for v in res["segments"][lev].values()) for lev in levels) + ")", ""]
    ref_s = {(n, m): s for n, m, s in res["tables"][fin]["doublets"]}
    rows = [(n, m) for n, m, _ in res["tables"][0]["doublets"] if m == 0 and allowed(name, n) and n <= N_MAX]
    est0 = {(n, m): v for n, m, v in res["estimates"][0]["s"]}
    old = res["baseline"]
    head = "| n | " + " | ".join(f"split {lev:+d} [%]" for lev in levels) + " | error at 0 | estimate at 0 / actual |"
    if old:
        head += " today: split [%] | today: error | today: estimate / actual |"
    lines += [head, "|" + "---|" * (head.count("|") - 1)]
    for n, m in rows:
        vals = {lev: next((s for a, b, s in res["tables"][lev]["doublets"] if (a, b) == (n, m)), float("nan"))
                for lev in levels}
        ref = ref_s[(n, m)]
        act = abs(vals[0] - ref)
        row = f"| {n} | " + " | ".join(f"{vals[lev]:.6g}" for lev in levels)
        row += f" | {100 * (vals[0] / ref - 1):+.3f} % | {est0[(n, m)] / act:.2f} |"
        if old:
            os_ = next((s for a, b, s in old["doublets"] if (a, b) == (n, m)), float("nan"))
            oe = next((v for a, b, v in old["est_s"] if (a, b) == (n, m)), float("nan"))
            row += f" {os_:.6g} | {100 * (os_ / ref - 1):+.3f} % | {oe / abs(os_ - ref):.3g} |"
        lines.append(row)
    # frequencies (m = 0, lowest of each n): relative difference to the finest level per level
    ref_f = ranked(res["tables"][fin]["modes"])
    lines += ["", "| n | " + " | ".join(f"f {lev:+d} - f {fin:+d} (rel.)" for lev in levels[:-1]) + " | f finest [Hz] |"
              + (" Bessel - finest (rel.) |" if name == "plain" else ""),
              "|" + "---|" * (len(levels) + 1 + (name == "plain"))]
    for n in range(N_MAX + 1):
        if (n, 0, 0) not in ref_f:
            continue
        f_ref = ref_f[(n, 0, 0)]
        cells = []
        for lev in levels[:-1]:
            f = ranked(res["tables"][lev]["modes"]).get((n, 0, 0), float("nan"))
            cells.append(f"{f / f_ref - 1:+.2e}")
        row = f"| {n} | " + " | ".join(cells) + f" | {f_ref:.3f} |"
        if name == "plain":
            row += f" {analytic_mode(seo_kang_disc(), n).frequency_hz / f_ref - 1:+.1e} |"
        lines.append(row)
    return "\n".join(lines)


def summary(results: list[dict]) -> str:
    fin = max(max(res["levels"]) for res in results)
    lines = ["", f"## Estimate / actual (difference to the finest level, level {fin:+d})", "",
             "| level | quantity | count | bounded | min ratio | median | max ratio |", "|---|---|---|---|---|---|---|"]
    for lev in sorted({int(k) for res in results for k in res["estimates"]}):
        for q in ("f", "s"):
            r = np.array([est / act if act > 0 else np.inf for res in results for (_, est, act) in ratios(res).get(lev, {q: []})[q]])
            if not r.size:
                continue
            lines.append(f"| {lev:+d} | {'frequency' if q == 'f' else 'split'} | {r.size} | {np.mean(r >= 1):.0%} | "
                         f"{r.min():.2f} | {np.median(r):.2f} | {r.max():.3g} |")
    for lev in sorted({int(k) for res in results for k in res["estimates"]}):
        rows = sorted(((est / act if act > 0 else np.inf), res["name"], q, key, est, act) for res in results
                      for q in ("f", "s") for (key, est, act) in ratios(res).get(lev, {q: []})[q])
        lines.append(f"\nlevel {lev:+d}, lowest and highest estimate/actual (case, f/s, (n, m[, rank]), estimate, actual):")
        for r, nm, q, key, est, act in rows[:4] + rows[-4:]:
            lines.append(f"  {r:8.3g}  {nm:8s} {q} {key} {est:.3g} {act:.3g}")
    nfloor = sum(len(ratios(res).get(0, {"floor": []})["floor"]) for res in results)
    lines.append(f"\nsplits at the floor (< {SPLIT_FLOOR_PERCENT:g} % on both levels, excluded): {nfloor} at level 0")
    olds = [res for res in results if res["baseline"]]
    if olds:
        lines += ["", "## Cost of one default solve (solve_fe, min of repeats), today vs new", "",
                  "| case | DOFs today | DOFs new | time today [s] | time new [s] | ratio |", "|---|---|---|---|---|---|"]
        tot_o = tot_n = 0.0
        for res in olds:
            o, nw = res["baseline"]["time"], res["new_time"]
            tot_o += o
            tot_n += nw
            lines.append(f"| {res['name']} | {res['baseline']['dofs']} | {res['dofs'][0]} | {o:.2f} | {nw:.2f} | {nw / o:.2f} |")
        lines.append(f"| all | | | {tot_o:.2f} | {tot_n:.2f} | {tot_n / tot_o:.2f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    p.add_argument("--baseline-commit", default="1b00f9e", help="commit of today's default ('' : no baseline)")
    p.add_argument("--repeats", type=int, default=2, help="timing repeats of the default solve (minimum taken)")
    p.add_argument("--json", default=None, help="write the raw results here")
    p.add_argument("--levels", type=int, nargs="*", default=list(LEVELS), help="boundary_refinement levels, from -1")
    a = p.parse_args(argv)
    tmp = tempfile.TemporaryDirectory()
    src = None
    if a.baseline_commit:
        src = Path(tmp.name)
        arc = subprocess.run(["git", "-C", str(ROOT), "archive", a.baseline_commit, "discsqueal"], capture_output=True,
                             check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(src)], input=arc, check=True)
    results = []
    for name in a.cases:
        res = run_case(name, src, a.repeats, tuple(a.levels))
        results.append(res)
        print(report(res), "\n", flush=True)
        if a.json:
            Path(a.json).write_text(json.dumps(results, default=str))
    print(summary(results))


if __name__ == "__main__":
    main()
