"""Thick discs: Kirchhoff, Mindlin and 3-D elasticity frequencies side by side.

For the paper's disc (a = 30 mm, b = 150 mm, h = 28 mm, E = 88.9 GPa,
rho = 7150 kg/m^3, nu = 0.285) and the same disc at h = 12 mm, tabulates the
n = 0..8, m = 0 and 1 frequencies of

- Kirchhoff: Bessel (``analytic_mode``) and Argyris FE (``MeshSettings()``),
- Mindlin (kappa = pi^2/12): Bessel (``mindlin_mode``) and Argyris + P2 shear FE
  (``mindlin.DEFAULT_MESH``),
- 3-D elasticity: P2 tetrahedra on the extruded disc, clamped on r = a, on
  three meshes; Richardson extrapolation (rate 2, the polygonal boundary)
  gives the error estimate of the finest,

identifies the 3-D bending modes by n (angular FFT of u_z on the mid-plane) and
m (sign changes of its n-th Fourier coefficient along r), lists the 3-D
in-plane modes (radial / tangential) in the squeal band 1-16 kHz, and times a
26-mode Kirchhoff and Mindlin run on their default meshes (BLAS pinned to one
thread, minimum of 3).  Writes ``thick_plates.md`` and ``thick_ratio.png`` to
the output folder.

Run::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 nice -n 10 python benchmarks/bench_thick.py OUT_DIR
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from discsqueal.fem.analytic import analytic_mode
from discsqueal.fem.eigen import solve_modes
from discsqueal.fem.identify import identify_modes
from discsqueal.fem.mindlin import DEFAULT_MESH, solve_mindlin_modes
from discsqueal.fem.mindlin_analytic import mindlin_mode
from discsqueal.fem.solid import observed_rate, richardson, solid_evaluation, solve_solid_modes
from discsqueal.meshes import DiscGeometry, MeshSettings, mesh_disc
from discsqueal.meshes.gmsh_solid import mesh_disc_solid
from discsqueal.parameters import seo_kang_disc

N_MAX, M_MAX = 8, 1
#: 3-D levels (interior size s in m, layers): boundary edges s/4, grading 1, 4 sectors, so that the
#: element size scales with s in-plane and through the thickness (s * layers = 72 mm); the
#: rate is observed on the three finest, Richardson extrapolation from the two finest
LEVELS = [(0.036, 2), (0.024, 3), (0.018, 4), (0.012, 6)]


def solid_settings(size: float) -> MeshSettings:
    return MeshSettings(size=size, boundary_size=size / 4, grading=1.0, axisymmetric_sectors=4)
BAND = (1000.0, 16000.0)


def fe_table(modes) -> dict[tuple[int, int], float]:
    """Mean frequency (Hz) of each identified (n, m) of a plate FE run."""
    tab = identify_modes(modes, m_max=M_MAX + 2)
    out: dict[tuple[int, int], float] = {}
    ok = {md.index for md in tab.modes if md.mac > 0.5}  # drop modes that match no Bessel shape
    for d in sorted(tab.doublets, key=lambda d: d.f_low_hz):
        if d.low in ok and d.high in ok:
            out.setdefault((d.n, d.m), 0.5 * (d.f_low_hz + d.f_high_hz))
    for md in sorted(tab.singlets, key=lambda md: md.frequency_hz):
        if md.n == 0 and md.index in ok:
            out.setdefault((0, md.m), md.frequency_hz)
    return out


def classify_3d(modes, disc) -> list[dict]:
    """Kind (bending / radial / tangential), n and (bending) m of every 3-D mode."""
    a, b = disc.inner_radius, disc.outer_radius
    x, _ = np.polynomial.legendre.leggauss(24)
    r = 0.5 * (b - a) * x + 0.5 * (b + a)
    th = 2 * math.pi * np.arange(64) / 64
    R, T = np.meshgrid(r, th, indexing="ij")
    pts = np.vstack([(R * np.cos(T)).ravel(), (R * np.sin(T)).ravel(), np.zeros(R.size)])
    Ux, Uy, Uz = solid_evaluation(modes, pts)
    V = modes.vectors
    ux, uy, uz = (np.asarray(E @ V).reshape(r.size, th.size, -1) for E in (Ux, Uy, Uz))
    ur = ux * np.cos(T)[..., None] + uy * np.sin(T)[..., None]
    ut = -ux * np.sin(T)[..., None] + uy * np.cos(T)[..., None]
    w = r[:, None] * (b - a)
    out = []
    for i, f in enumerate(modes.frequency_hz):
        e = {k: float(np.sum(w * u[..., i] ** 2)) for k, u in (("z", uz), ("r", ur), ("t", ut))}
        kind = "bending" if e["z"] > e["r"] + e["t"] else ("radial" if e["r"] >= e["t"] else "tangential")
        u = uz if kind == "bending" else ur if kind == "radial" else ut
        c = np.fft.rfft(u[..., i], axis=1)
        n = int(np.argmax(np.sum(r[:, None] * np.abs(c) ** 2, axis=0)))
        m = None
        if kind == "bending":
            cn = c[:, n]
            cn = np.real(cn * np.exp(-1j * np.angle(cn[np.argmax(np.abs(cn))])))
            big = np.abs(cn) > 1e-3 * np.max(np.abs(cn))
            s = np.sign(cn[big])
            m = int(np.sum(s[1:] != s[:-1]))
        out.append({"f": float(f), "kind": kind, "n": n, "m": m})
    return out


def bending_3d(cls: list[dict]) -> dict[tuple[int, int], float]:
    groups: dict[tuple[int, int], list[float]] = {}
    for c in cls:
        if c["kind"] == "bending":
            groups.setdefault((c["n"], c["m"]), []).append(c["f"])
    return {k: float(np.mean(sorted(v)[: (1 if k[0] == 0 else 2)])) for k, v in groups.items()}


def timed(fn, repeats: int = 3) -> tuple[float, object]:
    best, res = math.inf, None
    for _ in range(repeats):
        t = time.perf_counter()
        res = fn()
        best = min(best, time.perf_counter() - t)
    return best, res


def run_disc(h: float, log) -> dict:
    disc = seo_kang_disc().with_(thickness=h)
    geom = DiscGeometry(disc)
    keys = [(n, m) for m in range(M_MAX + 1) for n in range(N_MAX + 1)]
    kir = {k: analytic_mode(disc, *k).frequency_hz for k in keys}
    mind = {k: mindlin_mode(disc, *k).frequency_hz for k in keys}
    fmax = 1.1 * max(kir.values())
    dk = mesh_disc(geom, MeshSettings())
    dmm = mesh_disc(geom, DEFAULT_MESH)
    tk, km = timed(lambda: solve_modes(dk, n_modes=26))
    tm, mm = timed(lambda: solve_mindlin_modes(dmm, n_modes=26))
    log(f"h = {1e3 * h:.0f} mm: Kirchhoff Argyris {km.ndofs} DOFs {tk:.2f} s, Mindlin {mm.ndofs} DOFs {tm:.2f} s, "
        f"ratio {tm / tk:.2f}")
    kfe = fe_table(solve_modes(dk, band_hz=(1.0, fmax)))
    mfe = fe_table(solve_mindlin_modes(dmm, band_hz=(1.0, 1.1 * max(mind.values()))))
    levels, inplane = [], []
    f3 = 1.1 * max(mind.values())
    count = None
    for size, layers in LEVELS:
        t = time.perf_counter()
        sm = mesh_disc_solid(geom, solid_settings(size), layers=layers)
        if count is None:  # first (coarsest) level: the band; then that many modes and a margin, one eigsh call
            modes = solve_solid_modes(sm.mesh, disc.material, band_hz=(1.0, f3))
            count = modes.frequency_hz.size + 8
        else:
            modes = solve_solid_modes(sm.mesh, disc.material, n_modes=count)
        cls = classify_3d(modes, disc)
        levels.append(bending_3d(cls))
        inplane = [c for c in cls if c["kind"] != "bending" and BAND[0] <= c["f"] <= BAND[1]]
        log(f"  3-D level (size {size} m, {layers} layers): {modes.ndofs} DOFs, {modes.frequency_hz.size} modes, "
            f"{time.perf_counter() - t:.1f} s")
    hs = np.array([lv[0] for lv in LEVELS])
    solid, err, rate = {}, {}, {}
    for k in keys:
        vals = np.array([lv.get(k, np.nan) for lv in levels])
        solid[k] = vals[-1]
        p = observed_rate(vals[-3:], hs[-3:]) if np.all(np.isfinite(vals[-3:])) else math.nan
        rate[k] = p
        # Richardson with the observed rate; the last difference where the levels do not converge monotonically
        err[k] = abs(richardson(vals[-2:], hs[-2:], p) - vals[-1]) if np.isfinite(p) else abs(vals[-1] - vals[-2])
    return {"h": h, "keys": keys, "kir": kir, "kfe": kfe, "mind": mind, "mfe": mfe, "solid": solid, "err": err,
            "levels": levels, "inplane": inplane, "rate": rate, "timing": (tk, tm, km.ndofs, mm.ndofs)}


def markdown(results: list[dict], command: str) -> str:
    lines = ["# Thick discs: Kirchhoff, Mindlin and 3-D elasticity", "", f"Command: `{command}`", ""]
    for res in results:
        tk, tm, nk, nm = res["timing"]
        lines += [f"## h = {1e3 * res['h']:.0f} mm", "",
                  f"Cost (26 modes, one BLAS thread, min of 3): Kirchhoff Argyris {nk} DOFs {tk:.2f} s, "
                  f"Mindlin Argyris+P2 {nm} DOFs {tm:.2f} s, ratio {tm / tk:.2f}.", "",
                  "| n | m | Kirchhoff Bessel (Hz) | Kirchhoff FE | Mindlin Bessel | Mindlin FE | Mindlin FE err | "
                  "3-D (Hz) | 3-D err est. (Hz) | 3-D rate | 3-D / Kirchhoff | Mindlin / 3-D |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for k in res["keys"]:
            K, M, S = res["kir"][k], res["mind"][k], res["solid"][k]
            kf, mf = res["kfe"].get(k, np.nan), res["mfe"].get(k, np.nan)
            lines.append(f"| {k[0]} | {k[1]} | {K:.1f} | {kf:.1f} | {M:.1f} | {mf:.1f} | {mf / M - 1:+.1e} | "
                         f"{S:.1f} | {res['err'][k]:.1f} | {res['rate'][k]:.1f} | {S / K:.4f} | {M / S:.4f} |")
        lines += ["", "3-D mesh levels " + ", ".join(f"(size {lv[0]} m, {lv[1]} layers)" for lv in LEVELS)
                  + ", bending modes (Hz): " + "; ".join(
            f"({k[0]},{k[1]}): " + ", ".join(f"{lv.get(k, float('nan')):.1f}" for lv in res["levels"]) for k in res["keys"]), "",
            f"In-plane 3-D modes in {BAND[0]:.0f}-{BAND[1]:.0f} Hz (finest mesh):", "",
            "| f (Hz) | kind | n |", "|---|---|---|"]
        lines += [f"| {c['f']:.1f} | {c['kind']} | {c['n']} |" for c in res["inplane"]]
        lines.append("")
    return "\n".join(lines)


def figure(results: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(results), figsize=(5.5 * len(results), 4), sharey=True)
    for ax, res in zip(np.atleast_1d(axes), results):
        for m, ls in ((0, "-"), (1, "--")):
            ks = [(n, m) for n in range(N_MAX + 1)]
            K = np.array([res["kir"][k] for k in ks])
            for label, src, mk in (("Kirchhoff FE", "kfe", "s"), ("Mindlin Bessel", "mind", "o"),
                                   ("Mindlin FE", "mfe", "x"), ("3-D", "solid", "^")):
                y = np.array([res[src].get(k, np.nan) if isinstance(res[src], dict) else np.nan for k in ks]) / K
                ax.plot(range(N_MAX + 1), y, ls, marker=mk, label=f"{label}, m = {m}" if True else None)
        ax.set_title(f"h = {1e3 * res['h']:.0f} mm")
        ax.set_xlabel("nodal diameters n")
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("frequency / Kirchhoff (Bessel)")
    np.atleast_1d(axes)[-1].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", type=Path, help="output folder for thick_plates.md and thick_ratio.png")
    p.add_argument("--thickness-mm", type=float, nargs="+", default=[28.0, 12.0])
    a = p.parse_args(argv)
    command = "python benchmarks/bench_thick.py " + " ".join(argv if argv is not None else sys.argv[1:])
    print(command, flush=True)
    a.out.mkdir(parents=True, exist_ok=True)
    with threadpool_limits(1):
        results = [run_disc(1e-3 * h, lambda s: print(s, flush=True)) for h in a.thickness_mm]
    md = markdown(results, command)
    (a.out / "thick_plates.md").write_text(md)
    figure(results, a.out / "thick_ratio.png")
    print(md)


if __name__ == "__main__":
    main()
