"""``discsqueal modes DISC.toml``: mesh, solve, identify, print; optional VTU and figure.

:func:`fe_modes_command` is called by :func:`discsqueal.cli.cmd_modes` when a
disc file is given.  The pipeline is

    read_disc -> mesh_disc(geometry, [mesh] settings) -> solve_modes(band) -> identify_modes

with the band defaulting to ``0 .. 1.1 x`` the highest analytic frequency of
the nominal disc among ``n <= n_max, m <= m_max``.  ``--json`` prints exactly
one JSON object::

    {"source": "fe", "disc": ..., "file": ..., "element": ..., "dofs": ..., "band_hz": [lo, hi],
     "modes": [{"index", "n", "m", "frequency_hz", "purity", "mac"}, ...],
     "doublets": [{"n", "m", "split_percent", "orientation_deg", "f_low_hz", "f_high_hz",
                   "low", "high"}, ...],
     "singlets": [index, ...], "files": {"vtu": ..., "figure": ...}}

(``orientation_deg`` is ``null`` for a numerically unsplit doublet).  Bad input
raises :class:`~discsqueal.errors.DiscsquealError` subclasses, which the CLI
prints as one line with exit status 2; no output file is written then.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

from ..errors import ParameterError, check_choice, check_int
from .analytic import frequency_roots
from .identify import ModeTable

#: Relative margin of the default band above the highest requested analytic frequency.
BAND_MARGIN = 0.10


def default_band_hz(disc: Any, n_max: int, m_max: int) -> tuple[float, float]:
    """``(0, 1.1 max f_{n,m})`` over ``n <= n_max, m <= m_max`` of the nominal (Bessel) disc, in Hz."""
    top = max(float(frequency_roots(disc, n, m_max + 1)[-1]) for n in range(n_max + 1))
    return 0.0, (1.0 + BAND_MARGIN) * top / (2.0 * math.pi)


def _band(args: Any, disc: Any, n_max: int, m_max: int) -> tuple[float, float]:
    if getattr(args, "band_hz", None) is None:
        return default_band_hz(disc, n_max, m_max)
    lo, hi = (float(x) for x in args.band_hz)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
        raise ParameterError("--band-hz", [lo, hi], "Hz", "LOW HIGH with 0 <= LOW < HIGH")
    return lo, hi


def modes_report(fe_modes: Any, table: ModeTable, **extra: Any) -> dict[str, Any]:
    """The JSON-able result: ``extra`` keys first, then modes, doublets and singlets."""
    out = dict(extra)
    out["modes"] = [{"index": md.index, "n": md.n, "m": md.m, "frequency_hz": md.frequency_hz,
                     "purity": md.purity, "mac": md.mac} for md in table.modes]
    out["doublets"] = [{"n": d.n, "m": d.m, "split_percent": d.split_percent, "orientation_deg": d.orientation_deg,
                        "f_low_hz": d.f_low_hz, "f_high_hz": d.f_high_hz, "low": d.low, "high": d.high}
                       for d in table.doublets]
    out["singlets"] = [md.index for md in table.singlets]
    return out


def format_table(report: dict[str, Any]) -> str:
    """Readable text of :func:`modes_report`."""
    lines = [f"FE modes of {report.get('disc') or report.get('file')} ({report['element']}, {report['dofs']} DOFs, "
             f"band {report['band_hz'][0]:.0f}-{report['band_hz'][1]:.0f} Hz)",
             f"{'mode':>4} {'n':>3} {'m':>3} {'frequency [Hz]':>15} {'+- mesh error':>13} {'purity':>7} {'MAC':>7}"]
    for md in report["modes"]:
        fe_err = md.get("frequency_error_hz", float("nan"))
        lines.append(f"{md['index']:>4} {md['n']:>3} {md['m']:>3} {md['frequency_hz']:>15.2f} {fe_err:>13.2g} "
                     f"{md['purity']:>7.3f} {md['mac']:>7.4f}")
    lines.append("")
    lines.append(f"{'n':>3} {'m':>3} {'f_low [Hz]':>12} {'f_high [Hz]':>12} {'split [%]':>11} {'+- mesh error':>13} {'psi [deg]':>10}")
    for d in report["doublets"]:
        psi = "-" if not math.isfinite(d["orientation_deg"]) else f"{d['orientation_deg']:.2f}"
        lines.append(f"{d['n']:>3} {d['m']:>3} {d['f_low_hz']:>12.2f} {d['f_high_hz']:>12.2f} "
                     f"{d['split_percent']:>11.3e} {d.get('split_error_percent', float('nan')):>13.1e} {psi:>10}")
    if any("frequency_error_hz" in md for md in report["modes"]):
        lines.append("mesh error: |x_h - x_2h| / 3 from one solve with boundary edges twice as long (rate 2)")
    return "\n".join(lines)


def _progress(quiet: bool) -> Any:
    if quiet:
        return None, None

    def say(msg: str) -> None:
        print(f"discsqueal modes: {msg}", file=sys.stderr, flush=True)

    def stage(name: str, elapsed: float) -> None:
        say(f"{name} ({elapsed:.1f} s)" if name == "done" else f"{name} ...")

    return say, stage


def fe_modes_command(args: Any) -> int:
    """Run ``discsqueal modes DISC.toml`` (see the module docstring).

    Parameters
    ----------
    args
        Namespace with ``disc`` (path), ``n_max``, ``m_max``, ``band_hz``
        (None or [lo, hi] in Hz), ``element``, ``vtu`` (path or None),
        ``figure`` (path or None), ``json`` and ``quiet``.

    Returns
    -------
    int
        0 on success.
    """
    from ..meshes.discfile import read_disc
    from ..meshes.gmsh_mesh import MeshSettings, mesh_disc
    from ..output import dumps_json
    from .eigen import solve_modes
    from .identify import identify_modes

    n_max = check_int("--n-max", args.n_max, 0)
    m_max = check_int("--m-max", args.m_max, 0)
    element = check_choice("--element", args.element, ("argyris", "morley"))
    say, stage = _progress(bool(args.quiet or args.json))
    df = read_disc(args.disc)
    geometry = df.geometry
    settings = df.mesh if df.mesh is not None else MeshSettings()
    band = _band(args, geometry.disc, n_max, m_max)
    t0 = time.perf_counter()
    if say:
        say(f"meshing {args.disc}")
    dm = mesh_disc(geometry, settings)
    if say:
        say(f"{dm.n_elements} triangles, {dm.sectors}-fold mesh symmetry; solving {band[0]:.0f}-{band[1]:.0f} Hz")
    fm = solve_modes(dm, element=element, band_hz=band, progress=stage)
    table = identify_modes(fm, m_max=max(3, m_max + 1))
    errors = None
    if not getattr(args, "no_mesh_error", False):
        from .accuracy import mesh_errors

        if say:
            say("mesh-error estimate: one solve with boundary edges twice as long")
        errors = mesh_errors(geometry, settings, table, band_hz=band, element=element)
    files: dict[str, str] = {}
    if args.vtu:
        from .export import write_modes

        files["vtu"] = str(write_modes(args.vtu, fm, table))
    if args.figure:
        files["figure"] = str(_write_figure(args.figure, fm, table))
    report = modes_report(fm, table, source="fe", disc=geometry.name, file=str(args.disc), element=element,
                          dofs=fm.ndofs, n_free=fm.n_free, nodes=dm.n_nodes, elements=dm.n_elements,
                          mesh_sectors=dm.sectors, band_hz=list(band),
                          elapsed_s=time.perf_counter() - t0)
    if errors is not None:
        for md in report["modes"]:
            md["frequency_error_hz"] = float(errors.frequency_hz[md["index"]])
        for d in report["doublets"]:
            d["split_error_percent"] = errors.split_percent.get((d["n"], d["m"]), float("nan"))
    report["files"] = files
    if args.json:
        print(dumps_json(report))
    else:
        print(format_table(report))
        for kind, path in files.items():
            print(f"wrote {kind}: {path}")
    return 0


def _write_figure(path: Any, fm: Any, table: ModeTable) -> Any:
    from ..output import save_figure
    from ..plotting import plot_fe_doublets

    axes = plot_fe_doublets(fm, table)
    fig = axes[0].figure
    try:
        return save_figure(path, fig)
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)
