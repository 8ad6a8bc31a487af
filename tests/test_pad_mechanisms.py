"""Headlines of examples/pad_mechanisms.py (module level: the coarse tables)."""

import runpy
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "pad_mechanisms.py"


@pytest.mark.slow
def test_pad_mechanisms_coarse():
    ns = runpy.run_path(str(EXAMPLE), run_name="example")
    t = ns["TABLES"]
    assert set(t) == {"pad", "slope", "speed", "profile"}
    # the grounded pad is today's 2x2 n = 4 doublet (0.300 undamped; disc damping ratio 2e-4 here)
    assert ns["HEADLINE_GROUNDED"] == pytest.approx(0.316, abs=0.012)
    # the 9-mode model (n <= 4) is stable at mu = 0.5: its critical friction is the 9-mode rung (0.606 undamped)
    g = ns["GROUNDED"]
    assert g.n_mode_exponent < 0 and g.n_mode_critical == pytest.approx(0.61, abs=0.02)
    # a 0.5 kg pad on a 1e8 N/m mount: the 2x2 doublet grows faster at mu = 0.5 but needs more friction to start
    pad = next(r for r in t["pad"] if r.case.startswith("m = 0.5 kg, k_m = 1e+08"))
    assert pad.exponent[4] > g.exponent[4] + 10 and ns["HEADLINE_PAD"] > ns["HEADLINE_GROUNDED"]
    # friction damping falls as 1 / Omega: at 30 rad/s the doublet squeals at a tenth of the friction
    fast = t["speed"][-1]
    assert fast.critical[4] < 0.2 * g.critical[4]
    # a negative friction-velocity slope destabilises
    assert t["slope"][1].exponent[4] > g.exponent[4]
