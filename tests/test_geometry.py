"""Disc geometry dataclasses and TOML disc files (no meshing)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from discsqueal.errors import DiscsquealError, FileFormatError, ParameterError
from discsqueal.meshes import (
    MIN_LIGAMENT,
    BoltHolePattern,
    DiscGeometry,
    Hole,
    MeshSettings,
    PointMass,
    ThicknessHarmonic,
)
from discsqueal.files.disc import dumps_disc, load_disc, loads_disc, read_disc, reads_disc
from discsqueal.parameters import Material, seo_kang_disc

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "discs"


@pytest.fixture
def disc():
    return seo_kang_disc()


def five_bolt(disc, **kw):
    return DiscGeometry(disc, bolt_patterns=(BoltHolePattern(5, 0.006, 0.045, **kw),))


# --------------------------------------------------------------- single items
@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: Hole(0.1, 0.0, 0.0), "hole.radius"),
        (lambda: Hole(0.1, 0.0, -1e-3), "hole.radius"),
        (lambda: Hole(math.nan, 0.0, 1e-3), "hole.x"),
        (lambda: PointMass(0.1, 0.0, 0.0), "point_mass.mass"),
        (lambda: BoltHolePattern(0, 0.006, 0.045), "bolt_pattern.count"),
        (lambda: BoltHolePattern(2.5, 0.006, 0.045), "bolt_pattern.count"),
        (lambda: BoltHolePattern(5, 0.0, 0.045), "bolt_pattern.hole_radius"),
        (lambda: BoltHolePattern(5, 0.006, -0.045), "bolt_pattern.pitch_radius"),
        (lambda: BoltHolePattern(5, 0.006, 0.045, radius_deviations=(0.0,) * 4), "bolt_pattern.radius_deviations"),
        (lambda: BoltHolePattern(5, 0.006, 0.045, position_deviations=((0.0, 0.0),) * 6), "bolt_pattern.position_deviations"),
        (lambda: BoltHolePattern(2, 0.006, 0.045, radius_deviations=(0.0, -0.007)), "bolt_pattern.radius_deviations[1]"),
        (lambda: ThicknessHarmonic(0, 0.01), "thickness_harmonic.order"),
        (lambda: ThicknessHarmonic(2, 0.6), "thickness_harmonic.amplitude"),
    ],
)
def test_item_validation_names_the_parameter(make, name):
    with pytest.raises(ParameterError, match=r"^" + name.replace("[", r"\[").replace("]", r"\]") + " "):
        make()


def test_bolt_pattern_holes_positions():
    p = BoltHolePattern(4, 0.005, 0.1, offset=0.1, position_deviations=((0.001, 0.0),) + ((0.0, 0.0),) * 3,
                        radius_deviations=(0.0, 0.001, 0.0, 0.0))
    h = p.holes()
    assert len(h) == 4
    assert h[0].r == pytest.approx(0.101) and h[0].theta == pytest.approx(0.1)
    assert h[1].theta == pytest.approx(0.1 + math.pi / 2) and h[1].radius == pytest.approx(0.006)
    assert p.has_deviations and not BoltHolePattern(4, 0.005, 0.1).has_deviations


def test_lists_are_frozen_to_tuples():
    p = BoltHolePattern(2, 0.005, 0.1, position_deviations=[[0.0, 0.0], [0.0, 0.0]], radius_deviations=[0.0, 0.0])
    assert isinstance(p.position_deviations, tuple) and isinstance(p.radius_deviations, tuple)
    assert hash(p) == hash(BoltHolePattern(2, 0.005, 0.1, 0.0, ((0.0, 0.0), (0.0, 0.0)), (0.0, 0.0)))


# --------------------------------------------------------- combination checks
def test_hole_cutting_outer_edge(disc):
    with pytest.raises(ParameterError, match=r"bolt_patterns\[0\] hole 0 \(r = 0.146 m, radius 0.008 m\) cuts the outer edge \(r = 0.15 m"):
        DiscGeometry(disc, bolt_patterns=(BoltHolePattern(5, 0.008, 0.146),))


def test_hole_too_close_to_outer_edge(disc):
    with pytest.raises(ParameterError, match=r"holes\[0\] .* cuts the outer edge"):
        DiscGeometry(disc, holes=(Hole(0.150 - 0.005 - 0.4 * MIN_LIGAMENT, 0.0, 0.005),))
    DiscGeometry(disc, holes=(Hole(0.150 - 0.005 - 1.01 * MIN_LIGAMENT, 0.0, 0.005),))


def test_hole_cutting_hub(disc):
    with pytest.raises(ParameterError, match=r"bolt_patterns\[0\] hole 0 .* cuts the clamped hub region"):
        DiscGeometry(disc, bolt_patterns=(BoltHolePattern(5, 0.008, 0.035),))


def test_hole_inside_hub(disc):
    with pytest.raises(ParameterError, match=r"holes\[1\] .* lies inside the clamped hub region"):
        DiscGeometry(disc, holes=(Hole(0.1, 0.0, 0.005), Hole(0.0, 0.01, 0.005)))


def test_hole_inside_free_inner_edge_names_inner_edge(disc):
    with pytest.raises(ParameterError, match=r"holes\[0\] .* the inner edge region"):
        DiscGeometry(disc.with_(inner_edge="free"), holes=(Hole(0.031, 0.0, 0.002),))


def test_holes_overlapping(disc):
    with pytest.raises(ParameterError, match=r"bolt_patterns\[0\] hole 0 .* overlaps holes\[0\]"):
        DiscGeometry(disc, bolt_patterns=(BoltHolePattern(5, 0.006, 0.045),), holes=(Hole(0.05, 0.0, 0.004),))


def test_holes_too_close(disc):
    # 0.2 mm ligament between two holes of the same pattern
    r, n = 0.1, 30
    R = (2 * r * math.sin(math.pi / n) - 0.2e-3) / 2
    gap = 2 * r * math.sin(math.pi / n) - 2 * R
    assert 0 < gap < MIN_LIGAMENT
    with pytest.raises(ParameterError, match=r"bolt_patterns\[0\] hole 0 .* is too close to bolt_patterns\[0\] hole 1"):
        DiscGeometry(disc, bolt_patterns=(BoltHolePattern(n, R, r),))


def test_point_mass_off_disc(disc):
    with pytest.raises(ParameterError, match=r"point_masses\[0\] .* is off the disc material"):
        DiscGeometry(disc, point_masses=(PointMass(0.2, 0.0, 0.01),))
    with pytest.raises(ParameterError, match=r"point_masses\[1\] .* is off the disc material"):
        DiscGeometry(disc, point_masses=(PointMass(0.1, 0.0, 0.01), PointMass(0.01, 0.0, 0.01)))


def test_point_mass_in_hole(disc):
    with pytest.raises(ParameterError, match=r"point_masses\[0\] .* lies inside bolt_patterns\[0\] hole 0"):
        five_bolt(disc).with_(point_masses=(PointMass(0.047, 0.0, 0.01),))


def test_point_mass_on_edges_allowed(disc):
    g = five_bolt(disc).with_(point_masses=(PointMass(0.15, 0.0, 0.01), PointMass(0.051, 0.0, 0.01)))
    assert len(g.point_masses) == 2


def test_thickness_harmonics_nonpositive(disc):
    with pytest.raises(ParameterError, match=r"thickness_harmonics have sum \|amplitude\| = 0.6"):
        DiscGeometry(disc, thickness_harmonics=(ThicknessHarmonic(2, 0.3), ThicknessHarmonic(3, -0.3)))


def test_wrong_item_type(disc):
    with pytest.raises(ParameterError, match=r"holes\[0\]"):
        DiscGeometry(disc, holes=((0.1, 0.0, 0.005),))


def test_errors_are_discsqueal_errors(disc):
    with pytest.raises(DiscsquealError):
        DiscGeometry(disc, holes=(Hole(0.3, 0.0, 0.005),))


# ---------------------------------------------------------------------- queries
def test_all_holes_order(disc):
    g = DiscGeometry(disc, bolt_patterns=(BoltHolePattern(3, 0.004, 0.05), BoltHolePattern(4, 0.005, 0.12)),
                     holes=(Hole(0.0, 0.085, 0.003),))
    holes = g.all_holes()
    assert len(holes) == 8
    assert holes[:3] == g.bolt_patterns[0].holes() and holes[3:7] == g.bolt_patterns[1].holes()
    assert holes[7] == g.holes[0]
    assert g.hole_labels()[4] == "bolt_patterns[1] hole 1"
    assert g.area == pytest.approx(math.pi * (0.15**2 - 0.03**2) - math.pi * (3 * 0.004**2 + 4 * 0.005**2 + 0.003**2))


def test_thickness_vectorised(disc):
    g = DiscGeometry(disc, thickness_harmonics=(ThicknessHarmonic(2, 0.01, phase=0.3), ThicknessHarmonic(3, -0.02)))
    th = np.linspace(-math.pi, math.pi, 11)
    x, y = 0.1 * np.cos(th), 0.1 * np.sin(th)
    h = g.thickness(x, y)
    expect = 0.028 * (1 + 0.01 * np.cos(2 * (th - 0.3)) - 0.02 * np.cos(3 * th))
    np.testing.assert_allclose(h, expect, rtol=1e-14)
    assert g.thickness(np.zeros((2, 3)), 0.1).shape == (2, 3)
    np.testing.assert_array_equal(DiscGeometry(disc).thickness(x, y), np.full(11, 0.028))


@pytest.mark.parametrize(
    "kw, order, hole_order",
    [
        ({}, 0, 0),
        ({"bolt_patterns": (BoltHolePattern(5, 0.006, 0.045),)}, 5, 5),
        ({"bolt_patterns": (BoltHolePattern(6, 0.006, 0.045), BoltHolePattern(4, 0.006, 0.12, offset=0.2))}, 2, 2),
        ({"bolt_patterns": (BoltHolePattern(5, 0.006, 0.045),), "thickness_harmonics": (ThicknessHarmonic(10, 0.01),)}, 5, 5),
        ({"bolt_patterns": (BoltHolePattern(6, 0.006, 0.045),), "thickness_harmonics": (ThicknessHarmonic(4, 0.01),)}, 2, 6),
        ({"thickness_harmonics": (ThicknessHarmonic(4, 0.01), ThicknessHarmonic(6, 0.01))}, 2, 0),
        ({"thickness_harmonics": (ThicknessHarmonic(3, 0.01), ThicknessHarmonic(3, -0.01))}, 0, 0),
        ({"point_masses": (PointMass(0.1, 0.0, 0.01), PointMass(-0.1, 0.0, 0.01))}, 2, 0),
        ({"point_masses": (PointMass(0.1, 0.0, 0.01), PointMass(-0.1, 0.0, 0.02))}, 1, 0),
        ({"bolt_patterns": (BoltHolePattern(5, 0.006, 0.045),), "point_masses": (PointMass(0.1, 0.0, 0.01),)}, 1, 5),
        ({"bolt_patterns": (BoltHolePattern(5, 0.006, 0.045, radius_deviations=(1e-4, 0, 0, 0, 0)),)}, 1, 1),
    ],
)
def test_symmetry_order(disc, kw, order, hole_order):
    g = DiscGeometry(disc, **kw)
    assert g.symmetry_order() == order
    assert g.hole_symmetry_order() == hole_order


def test_with_revalidates(disc):
    g = five_bolt(disc)
    assert g.with_(name="x").name == "x"
    with pytest.raises(ParameterError, match="outer edge"):
        g.with_(disc=disc.with_(outer_radius=0.05, thickness=0.005))


# ------------------------------------------------------------------- TOML files
MINIMAL = """
[disc]
inner_radius_mm = 30
outer_radius_mm = 150
thickness_mm = 28
[material]
youngs_modulus_Pa = 88.9e9
density_kg_per_m3 = 7150
poisson_ratio = 0.285
"""


def test_minimal_file_is_the_paper_disc(disc):
    g = loads_disc(MINIMAL)
    assert g.disc.inner_radius == 0.03 and g.disc.outer_radius == 0.15 and g.disc.thickness == 0.028
    assert g.disc.material.youngs_modulus == 88.9e9
    assert g.disc.inner_edge == "clamped" and g.disc.outer_edge == "free"
    assert g == DiscGeometry(disc.with_(material=Material(88.9e9, 7150.0, 0.285)))


def test_examples_load():
    files = sorted(EXAMPLES.glob("*.toml"))
    assert {f.name for f in files} >= {"plain.toml", "five_bolt.toml", "ring_holes.toml", "tolerance.toml"}
    plain = load_disc(EXAMPLES / "plain.toml")
    ref = seo_kang_disc()
    assert (plain.disc.inner_radius, plain.disc.outer_radius, plain.disc.thickness) == (0.03, 0.15, 0.028)
    m, r = plain.disc.material, ref.material
    assert (m.youngs_modulus, m.density, m.poisson_ratio) == (r.youngs_modulus, r.density, r.poisson_ratio)
    assert read_disc(EXAMPLES / "plain.toml").mesh == MeshSettings()
    assert load_disc(EXAMPLES / "five_bolt.toml").hole_symmetry_order() == 5
    assert load_disc(EXAMPLES / "ring_holes.toml").hole_symmetry_order() == 8
    tol = load_disc(EXAMPLES / "tolerance.toml")
    assert tol.symmetry_order() == 1
    assert tol.point_masses[0].mass == pytest.approx(0.02)
    assert tol.point_masses[0].theta == pytest.approx(math.radians(100))


@pytest.mark.parametrize("name", ["plain.toml", "five_bolt.toml", "ring_holes.toml", "tolerance.toml"])
def test_example_round_trip(name):
    f = read_disc(EXAMPLES / name)
    back = reads_disc(dumps_disc(f.geometry, f.mesh))
    assert back.geometry == f.geometry and back.mesh == f.mesh


def test_round_trip_exact_for_awkward_values(disc):
    rng = np.random.default_rng(0)
    for _ in range(20):
        g = DiscGeometry(
            disc.with_(inner_radius=float(rng.uniform(0.02, 0.04)), thickness=float(rng.uniform(0.01, 0.03))),
            bolt_patterns=(BoltHolePattern(
                5, float(rng.uniform(0.003, 0.007)), float(rng.uniform(0.06, 0.07)), offset=float(rng.uniform(-3, 3)),
                position_deviations=tuple((float(rng.uniform(-1e-4, 1e-4)), float(rng.uniform(-1e-2, 1e-2))) for _ in range(5)),
                radius_deviations=tuple(float(x) for x in rng.uniform(-1e-4, 1e-4, 5))),),
            holes=(Hole.polar(0.12, float(rng.uniform(0, 1)), 0.005),),
            point_masses=(PointMass.polar(0.1, float(rng.uniform(2, 3)), float(rng.uniform(1e-3, 5e-2))),),
            thickness_harmonics=(ThicknessHarmonic(2, float(rng.uniform(-0.1, 0.1)), float(rng.uniform(-3, 3))),),
            name='odd "name"',
        )
        ms = MeshSettings(size=float(rng.uniform(0.005, 0.01)), boundary_size=float(rng.uniform(1e-3, 2e-3)),
                          hole_boundary_size=5e-4, order=2, sector_symmetric=False)
        back = reads_disc(dumps_disc(g, ms))
        assert back.geometry == g
        assert back.mesh == ms


def test_contact_and_operation_sections_pass_through():
    f = reads_disc(MINIMAL + "\n[contact]\nfriction = 0.5\n[operation]\nspeed_rad_s = 3\n")
    assert f.extra == {"contact": {"friction": pytest.approx(0.5)}, "operation": {"speed_rad_s": 3}}
    # every key is read or refused (issue 14): an unknown one in a condition section is an error
    with pytest.raises(FileFormatError, match=r"\[contact\]\.anything: unknown key"):
        reads_disc(MINIMAL + "\n[contact]\nfriction = 0.5\nanything = 'x'\n")


def test_polar_and_cartesian_positions():
    g = loads_disc(MINIMAL + "[[hole]]\nr_mm = 100\ntheta_deg = 90\nradius_mm = 5\n"
                   "[[point_mass]]\nx_mm = -100\ny_mm = 0\nmass_g = 10\n")
    assert g.holes[0].x == pytest.approx(0.0, abs=1e-15) and g.holes[0].y == pytest.approx(0.1)
    assert g.point_masses[0].x == -0.1 and g.point_masses[0].mass == 0.01


@pytest.mark.parametrize(
    "text, match",
    [
        (MINIMAL + "[bogus]\nx = 1\n", r"<string>: bogus: unknown section"),
        (MINIMAL.replace("thickness_mm = 28", "thickness_mm = 28\nthickness = 0.028"), r"\[disc\]\.thickness: unknown key"),
        (MINIMAL.replace("thickness_mm = 28", ""), r"\[disc\]\.thickness_mm: missing key"),
        (MINIMAL.replace("[material]", "[materia]"), r"materia: unknown section"),
        (MINIMAL.replace("thickness_mm = 28", 'thickness_mm = "28"'), r"\[disc\]\.thickness_mm: must be a number, got a string"),
        (MINIMAL.replace("thickness_mm = 28", "thickness_mm = true"), r"\[disc\]\.thickness_mm: must be a number, got a boolean"),
        (MINIMAL.replace("thickness_mm = 28", "thickness_mm = inf"), r"\[disc\]\.thickness_mm: must be a finite number"),
        (MINIMAL.replace("thickness_mm = 28", "thickness_mm = 28\ninner_edge = 'welded'"), r"\[disc\]\.inner_edge: 'welded' is not one of"),
        (MINIMAL + "[[bolt_pattern]]\ncount = 5.0\nhole_radius_mm = 6\npitch_radius_mm = 45\n", r"\[\[bolt_pattern\]\]\[0\]\.count: must be an integer"),
        (MINIMAL + "[[bolt_pattern]]\ncount = 5\npitch_radius_mm = 45\n", r"\[\[bolt_pattern\]\]\[0\]\.hole_radius_mm: missing key"),
        (MINIMAL + "[[bolt_pattern]]\ncount = 2\nhole_radius_mm = 6\npitch_radius_mm = 45\nposition_deviations_mm_deg = [[1, 2], [3]]\n",
         r"position_deviations_mm_deg\[1\]: must be a pair"),
        (MINIMAL + "[[bolt_pattern]]\ncount = 2\nhole_radius_mm = 6\npitch_radius_mm = 45\nradius_deviations_mm = ['a', 0]\n",
         r"radius_deviations_mm\[0\]: must be a number"),
        (MINIMAL + "[bolt_pattern]\ncount = 5\n", r"\[\[bolt_pattern\]\]: must be an array of tables"),
        (MINIMAL + "[[hole]]\nx_mm = 100\nradius_mm = 5\n", r"\[\[hole\]\]\[0\]\.y_mm: missing key"),
        (MINIMAL + "[[hole]]\nx_mm = 100\ny_mm = 0\nr_mm = 100\nradius_mm = 5\n", r"\[\[hole\]\]\[0\]: give either"),
        (MINIMAL + "[[hole]]\nradius_mm = 5\n", r"\[\[hole\]\]\[0\]\.x_mm: missing key"),
        (MINIMAL + "[[point_mass]]\nx_mm = 100\ny_mm = 0\nmass_kg = 1\n", r"\[\[point_mass\]\]\[0\]\.mass_kg: unknown key"),
        (MINIMAL + "[mesh]\nsize = 8\n", r"\[mesh\]\.size: unknown key"),
        (MINIMAL + "[mesh]\nsector_symmetric = 1\n", r"\[mesh\]\.sector_symmetric: must be true or false"),
        (MINIMAL + "[[hole]]\nx_mm = 148\ny_mm = 0\nradius_mm = 5\n", r"<string>: holes\[0\] .* cuts the outer edge"),
        (MINIMAL + "[mesh]\nboundary_size_mm = 30\n", r"<string>: mesh.boundary_size = 0.03 m is invalid"),
        (MINIMAL + "this is not toml\n", r"<string>: malformed TOML"),
        ("[material]\nyoungs_modulus_Pa = 1e9\n", r"<string>: \[disc\]: missing section"),
    ],
)
def test_file_errors_name_key_and_file(text, match):
    with pytest.raises(FileFormatError, match=match) as info:
        loads_disc(text)
    assert "\n" not in str(info.value)


def test_file_errors_name_the_path(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text(MINIMAL + "[[hole]]\nradius_mm = 5\n")
    with pytest.raises(FileFormatError, match=r"d\.toml: \[\[hole\]\]\[0\]\.x_mm"):
        load_disc(p)
    with pytest.raises(FileFormatError, match=r"missing\.toml: cannot read"):
        load_disc(tmp_path / "missing.toml")
    p.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(FileFormatError, match=r"d\.toml"):
        load_disc(p)
