"""``discsqueal reproduce --out DIR``: the paper's Table 2, Fig. 3 and Figs. 4-6, drawn and written.

The numbers come from :func:`discsqueal.analysis.reproduction.reproduce_paper`;
this module only writes them (one function per figure).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from ..output import dumps_json, save_figure, write_json, write_netcdf, write_text
from .common import add_report_option, command_line, report_path

__all__ = ["add_parser", "write_reproduction"]


def add_parser(sub: Any) -> None:
    r = sub.add_parser("reproduce", help="the paper's Table 2, Fig. 3 and Figs. 4-6 into a folder")
    r.add_argument("--out", default="reproduction")
    r.add_argument("--quick", action="store_true", help="coarse grids (seconds, for tests)")
    r.add_argument("--nmode", action="store_true",
                   help="also Fig. 4 from the 9-mode model beside the 2x2 (fig4_nmode.png; slow: about 2 CPU minutes per point)")
    r.add_argument("--json", action="store_true")
    r.add_argument("--quiet", action="store_true")
    add_report_option(r)
    r.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..analysis.reproduction import reproduce_paper
    from .common import say

    report = report_path(args)
    from ..output import check_output_folder

    check_output_folder(args.out)  # before the computing, not after it
    quiet = args.quiet or args.json
    rep = reproduce_paper(quick=args.quick, progress=say("reproduce", quiet), nmode=args.nmode)
    out = Path(args.out)
    write_reproduction(rep, out)
    if report is not None:
        from ..report import reproduction_report, write_report

        figures = {p.stem: p for p in sorted(out.glob("fig*.png"))}
        write_report(report, reproduction_report(rep.lines, rep.table2, figures, command=command_line(args)))
    if args.json:
        print(dumps_json(rep.summary))
    else:
        for line in rep.lines:
            print(line)
    return 0


def _table2(rep: Any, out: Path) -> None:
    csv = "n,paper_hz,discsqueal_hz,rounded_equal\n" + "".join(
        f"{r['n']},{r['paper_hz']},{r['discsqueal_hz']:.3f},{r['rounded_equal']}\n" for r in rep.table2)
    write_text(out / "table2.csv", csv)


def _fig3(rep: Any, out: Path) -> None:
    import matplotlib.pyplot as plt

    from ..plotting import plot_convergence

    conv = rep.fig3
    ax = plot_convergence(np.array(conv["steps"]),
                          {f"n = {c['n']}, friction {c['friction']}": np.exp(c["log_spectral_radius"]) for c in conv["cases"]},
                          ylabel="spectral radius over one revolution")
    ax.set_yscale("log")
    save_figure(out / "fig3_convergence.png", ax.figure)
    plt.close(ax.figure)


def _map_figures(rep: Any, out: Path) -> None:
    import matplotlib.pyplot as plt

    from ..plotting import plot_stability_map

    paper = {b.n: b for b in rep.boundaries["paper"]}
    for name, smap in rep.maps.items():
        boundary = paper.get(smap.n) if name.startswith("fig4") else None
        ax = plot_stability_map(smap, boundary=boundary)
        save_figure(out / f"{name}.png", ax.figure)
        plt.close(ax.figure)


def _boundaries_figure(rep: Any, out: Path) -> None:
    import matplotlib.pyplot as plt

    from ..plotting import plot_boundaries

    fig, axs = plt.subplots(1, 2, figsize=(10, 4), layout="constrained", sharey=True)
    plot_boundaries(rep.boundaries["paper"], ax=axs[0]).set_title("paper readings")
    plot_boundaries(rep.boundaries["derived"], ax=axs[1]).set_title("derived readings")
    save_figure(out / "fig4_boundaries.png", fig)
    plt.close(fig)


def _nmode_figure(rep: Any, out: Path) -> None:
    import matplotlib.pyplot as plt

    from ..plotting import plot_nmode_boundaries

    if not rep.nmode_boundaries:
        return
    ax = plot_nmode_boundaries(rep.nmode_boundaries)
    ax.set_title("Fig. 4 with the multi-mode model (paper readings)")
    save_figure(out / "fig4_nmode.png", ax.figure)
    plt.close(ax.figure)


def _netcdf(rep: Any, out: Path) -> None:
    import xarray as xr

    ds = xr.Dataset()
    for name, smap in rep.maps.items():
        d = smap.to_xarray()
        for var in ("floquet_exponent", "unstable"):
            ds[f"{name}_{var}"] = d[var].rename({dim: f"{name}_{dim}" for dim in d[var].dims})
    for name, bl in rep.boundaries.items():
        for b in bl:
            ds[f"boundary_{name}_n{b.n}"] = xr.DataArray(b.critical, dims=["boundary_split"],
                                                          coords={"boundary_split": b.split},
                                                          attrs={"long_name": "critical friction coefficient", "readings": name})
    for b in rep.nmode_boundaries:
        ds[f"nmode_boundary_n{b.n}"] = xr.DataArray(b.critical, dims=[f"nmode_split_n{b.n}"], coords={f"nmode_split_n{b.n}": b.split},
                                                     attrs={"long_name": f"critical friction coefficient, N-mode model ({b.modes} modes)",
                                                            "readings": "paper"})
    ds.attrs.update({"source": "discsqueal reproduce", "paper": "Seo & Kang, Lubricants 2025, 13, 69", "quick": int(rep.quick)})
    write_netcdf(out / "maps.nc", ds)


def write_reproduction(rep: Any, out: Path) -> None:
    """Write every file of the reproduction into ``out`` (atomically, one by one)."""
    out.mkdir(parents=True, exist_ok=True)
    _table2(rep, out)
    _fig3(rep, out)
    _map_figures(rep, out)
    _boundaries_figure(rep, out)
    _nmode_figure(rep, out)
    _netcdf(rep, out)
    write_json(out / "summary.json", rep.summary)
