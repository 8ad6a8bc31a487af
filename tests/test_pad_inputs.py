"""Conditions-file inputs of the pad body, the friction-velocity slope and the pressure profile."""

from __future__ import annotations

import pytest

from discsqueal.errors import FileFormatError
from discsqueal.files.conditions import parse_conditions
from discsqueal.files.disc import reads_disc
from discsqueal.files.toml import decode
from discsqueal.parameters import Pad
from discsqueal.quantities import QUANTITIES

COND = """
[contact]
inner_radius_mm = 90
outer_radius_mm = 150
angle_deg = 40
stiffness_N_per_m3 = 0.35e11
pre_stress_Pa = 8e5
friction = 0.5
{contact}
[operation]
speed_rad_s = 3
{pad}
"""


def cond(contact: str = "", pad: str = ""):
    return parse_conditions(decode(COND.format(contact=contact, pad=pad), "c.toml"), "c.toml")


def test_defaults_are_todays_grounded_massless_pad():
    c = cond()
    assert c.pad is None
    assert c.contact.friction_velocity_slope == 0.0 and c.contact.uniform_pressure


def test_pad_section_and_contact_keys_are_read():
    c = cond("friction_velocity_slope_s_per_m = -0.02\npressure_tangential_slope = 0.4\npressure_radial_slope = -0.2",
             "[pad]\nmass_kg = 0.45\nstiffness_N_per_m = 2e8\ndamping_ratio = 0.1\npitch_inertia_kg_m2 = 3e-4\n"
             "roll_stiffness_N_m_per_rad = 5e4")
    assert c.contact.friction_velocity_slope == -0.02
    assert (c.contact.pressure_tangential_slope, c.contact.pressure_radial_slope) == (0.4, -0.2)
    assert c.pad == Pad(mass=0.45, stiffness=2e8, damping_ratio=0.1, pitch_inertia=3e-4, roll_stiffness=5e4)
    assert cond(pad="[pad]\nmass_kg = 0.5\nstiffness_N_per_m = 1e8").pad.damping_ratio == 0.05  # documented default


@pytest.mark.parametrize("contact,pad,match", [
    ("", "[pad]\nstiffness_N_per_m = 1e8", r"\[pad\]\.mass_kg: missing key"),
    ("", "[pad]\nmass_kg = 0\nstiffness_N_per_m = 1e8", r"\[pad\]\.mass_kg: 0 kg is invalid"),
    ("", "[pad]\nmass_kg = 1\nstiffness_N_per_m = 1e8\nmass_g = 3", r"mass_g"),
    ("friction_velocity_slope_s_per_m = 20", "", r"friction_velocity_slope_s_per_m: 20 s/m is invalid"),
    ("pressure_tangential_slope = 0.8\npressure_radial_slope = 0.8", "", r"pressure_radial_slope"),
])
def test_bad_inputs_name_the_key(contact, pad, match):
    with pytest.raises(FileFormatError, match=match):
        cond(contact, pad)


def test_registry_rows():
    assert QUANTITIES["pad_mass"].key == "mass_kg" and QUANTITIES["pad_mount_stiffness"].key == "stiffness_N_per_m"
    assert QUANTITIES["friction_velocity_slope"].key == "friction_velocity_slope_s_per_m"
    assert QUANTITIES["pad_pitch_inertia"].key == "pitch_inertia_kg_m2"


def test_a_disc_file_may_carry_the_pad_section():
    text = """
[disc]
inner_radius_mm = 30
outer_radius_mm = 150
thickness_mm = 28
[material]
youngs_modulus_Pa = 88.9e9
density_kg_per_m3 = 7150
poisson_ratio = 0.285
""" + COND.format(contact="", pad="[pad]\nmass_kg = 0.5\nstiffness_N_per_m = 1e8")
    df = reads_disc(text, "d.toml")
    assert parse_conditions(df.extra, "d.toml", strict=False).pad.mass == 0.5
