"""One rung of the five-bolt disc's verdict ladder, as ``discsqueal analyse`` builds it (the benchmarks' model).

``examples/discs/five_bolt.toml`` with ``examples/conditions/paper_pad.toml``:
Mindlin FE modes (from the FE cache, or solved once), projected on the pad's
contact, and the N-mode model of the ladder's rung ``rung`` (0: 35 modes, 1:
58, 2: 79) with the labels of the band's doublets.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def five_bolt_rung(rung: int = 0, *, cache: bool = True) -> SimpleNamespace:
    """``model``, ``labels``, ``analysis`` (the conditions' ``[analysis]``), ``conditions`` and ``system`` of a rung."""
    from discsqueal.analysis import verdict
    from discsqueal.analysis.pipeline import ANALYSE_PLATE_THEORY, _max_order, fe_stage
    from discsqueal.cli.analyse import load_inputs
    from discsqueal.parameters import BrakeSystem
    from discsqueal.reduced.contact import default_n_time
    from discsqueal.reduced.fe_projection import fe_projection

    df, cond = load_inputs(str(ROOT / "examples/discs/five_bolt.toml"), str(ROOT / "examples/conditions/paper_pad.toml"))
    st = cond.analysis
    fe = fe_stage(df.geometry, mesh_settings=df.mesh, band_hz=st.band_hz, element=st.element,
                  top_hz=st.solve_top_hz if st.n_mode else None, plate_theory=ANALYSE_PLATE_THEORY, cache=cache)
    system = BrakeSystem(disc=df.geometry.disc, contact=cond.contact, operation=cond.operation,
                         name=df.geometry.name, pad=cond.pad)
    table, fm = fe.table, fe.fe_modes
    mo = _max_order(max([md.n for md in table.modes] + [1]))
    sectors = fe.mesh.sectors if fe.mesh is not None else 1
    proj = fe_projection(fm, system, max_order=mo, sectors=sectors,
                         values=fe.tabulated(system.contact, default_n_time(mo, sectors)))
    lo, hi = st.band_hz
    doublets = [d for d in table.doublets if lo <= d.f_low_hz and d.f_high_hz <= hi]
    freqs = np.array([md.frequency_hz for md in table.modes])
    need = {i for d in doublets for i in (d.low, d.high)}
    rungs, prev = [], -1
    for f in st.ladder:
        idx = sorted(set(np.flatnonzero(freqs <= f * hi * (1 + 1e-9)).tolist()) | need)
        if len(idx) != prev:
            rungs.append(idx)
            prev = len(idx)
    return SimpleNamespace(model=proj.model(rungs[rung]), labels=[verdict.mode_label(d.n, d.m) for d in doublets],
                           analysis=st, conditions=cond, system=system)
