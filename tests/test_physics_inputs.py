"""Inputs an NVH engineer expects: modal damping, pad stiffness in N/m, speed in rpm, braking pressure."""

from __future__ import annotations

import math

import numpy as np
import pytest

from discsqueal import seo_kang_2025
from discsqueal.analysis.grid import doublet_grid
from discsqueal.cli import main
from discsqueal.errors import FileFormatError, ParameterError
from discsqueal.files.conditions import parse_conditions
from discsqueal.files.toml import decode
from discsqueal.floquet import FloquetSettings, floquet_analysis
from discsqueal.parameters import DEFAULT_DAMPING, NO_DAMPING, ModalDamping
from discsqueal.reduced.readings import DERIVED

SYSTEM = seo_kang_2025()
COND = """
[contact]
inner_radius_mm = 90
outer_radius_mm = 150
angle_deg = 40
stiffness_N_per_m3 = 0.35e11
pre_stress_Pa = 8e5
friction = 0.5
[operation]
speed_rad_s = 3
"""


def cond(text: str):
    return parse_conditions(decode(text, "c.toml"), "c.toml")


def test_modal_damping_formula():
    d = ModalDamping(ratio=1e-3, alpha=2.0, beta=1e-8)
    w = np.array([1000.0, 3e4])
    assert np.allclose(d.modal(w), 2e-3 * w + 2.0 + 1e-8 * w**2)
    assert NO_DAMPING.is_zero and DEFAULT_DAMPING.ratio == 2e-4
    with pytest.raises(ParameterError, match="damping.ratio"):
        ModalDamping(ratio=0.5)


def test_equal_modal_damping_shifts_every_exponent_by_minus_zeta_omega():
    """Zero split, no friction: the doublet is conservative; C = 2 zeta omega I commutes with everything,
    so the exponent moves from 0 to exactly -zeta omega_n."""
    st = FloquetSettings(steps=720, method="magnus4")
    zeta = 1e-3
    ps = doublet_grid(SYSTEM, 4, {"split": 0.0, "friction": 0.0}, readings=DERIVED, damping=ModalDamping(ratio=zeta))
    om = float(ps.reference_frequency)
    x = float(floquet_analysis(ps, st).floquet_exponent)
    assert x == pytest.approx(-zeta * om, rel=1e-6)


def test_damping_raises_the_critical_friction():
    st = FloquetSettings(steps=720)
    e = [float(floquet_analysis(doublet_grid(SYSTEM, 5, {"split": 0.1, "friction": 0.3}, readings=DERIVED,
                                             damping=ModalDamping(ratio=z)), st).floquet_exponent) for z in (0, 1e-3)]
    assert e[1] < e[0]


def test_pad_stiffness_and_braking_pressure_and_rpm_convert_once():
    base = cond(COND)
    area = 0.5 * math.radians(40) * (0.15**2 - 0.09**2)
    alt = cond(COND.replace("stiffness_N_per_m3 = 0.35e11", f"pad_stiffness_N_per_m = {0.35e11 * area!r}")
               .replace("pre_stress_Pa = 8e5", "braking_pressure_Pa = 4e6\npiston_area_ratio = 0.2")
               .replace("speed_rad_s = 3", f"speed_rpm = {3 * 30 / math.pi!r}"))
    assert alt.contact.stiffness == pytest.approx(base.contact.stiffness, rel=1e-14)
    assert alt.contact.pre_stress == pytest.approx(8e5, rel=1e-14)
    assert alt.operation.speed == pytest.approx(3.0, rel=1e-14)
    assert base.contact.pad_stiffness == pytest.approx(0.35e11 * area, rel=1e-14)
    assert base.damping == DEFAULT_DAMPING
    assert cond(COND + "[damping]\nratio = 0\n").damping == NO_DAMPING


@pytest.mark.parametrize("edit, needle", [
    (("friction = 0.5", "friction = 0.5\npad_stiffness_N_per_m = 1e8"), "give either stiffness_N_per_m3 or pad_stiffness_N_per_m"),
    (("speed_rad_s = 3", "speed_rad_s = 3\nspeed_rpm = 30"), "give either speed_rad_s or speed_rpm"),
    (("pre_stress_Pa = 8e5", "pre_stress_Pa = 8e5\npiston_area_ratio = 2"), "piston_area_ratio: needs braking_pressure_Pa"),
    (("stiffness_N_per_m3 = 0.35e11", ""), "stiffness_N_per_m3: missing key (or give pad_stiffness_N_per_m)"),
    (("speed_rad_s = 3", "speed_rpm = 0"), "speed_rpm: 0 rpm is invalid"),
])
def test_alternatives_are_exclusive(edit, needle):
    with pytest.raises(FileFormatError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        cond(COND.replace(*edit))


def test_damping_section_checked():
    with pytest.raises(FileFormatError, match=r"\[damping\]\.ratio: 0.5 is invalid: valid range is \[0, 0.1\]"):
        cond(COND + "[damping]\nratio = 0.5\n")
    with pytest.raises(FileFormatError, match=r"\[damping\]\.zeta: unknown key"):
        cond(COND + "[damping]\nzeta = 0.001\n")


def test_cli_flags(capsys):
    import json

    assert main(["stability", "--n", "4", "--speed-rpm", "28.6478897565", "--pad-stiffness", "1.759291886e8",
                 "--json"]) == 0
    a = json.loads(capsys.readouterr().out)
    assert main(["stability", "--n", "4", "--json"]) == 0
    b = json.loads(capsys.readouterr().out)
    assert a["floquet_exponent"] == pytest.approx(b["floquet_exponent"], rel=1e-6)
    assert main(["stability", "--n", "4", "--damping-ratio", "1e-3", "--json"]) == 0
    c = json.loads(capsys.readouterr().out)
    assert c["floquet_exponent"] < b["floquet_exponent"]
    assert main(["stability", "--n", "4", "--speed", "3", "--speed-rpm", "28"]) == 2
    assert "set the same quantity" in capsys.readouterr().err
