"""Bad-input corpus: every bad disc, conditions or study file and every bad CLI argument
gives exit status 2, exactly one line on stderr naming the problem, nothing on stdout,
no traceback and no file left behind, and fails before any meshing or FE solve.

Each case is run through :func:`discsqueal.cli.main` in a fresh ``tmp_path`` (also
the working directory, so default output folders would be caught there).  The
meshing entry point is replaced by a tripwire, so a case that only fails after
meshing shows up as a test failure, not as a slow pass.  The table of the input
classes and the messages they produce is in ``docs/validation.md``; regenerate
it with ``python tests/test_bad_inputs.py``.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from discsqueal.cli import main

# --------------------------------------------------------------------- templates
DISC = """\
[disc]
name = "corpus"
inner_radius_mm = 30
outer_radius_mm = 150
thickness_mm = 28
inner_edge = "clamped"
outer_edge = "free"

[material]
youngs_modulus_Pa = 88.9e9
density_kg_per_m3 = 7150
poisson_ratio = 0.285

[[bolt_pattern]]
count = 5
hole_radius_mm = 6
pitch_radius_mm = 45
offset_deg = 0
"""

COND = """\
[contact]
inner_radius_mm = 90
outer_radius_mm = 150
angle_deg = 40
center_deg = 0
stiffness_N_per_m3 = 0.35e11
pre_stress_Pa = 8e5
friction = 0.5

[operation]
speed_rad_s = 3

[analysis]
band_hz = [4000, 15000]
readings = "derived"
steps = 720
method = "piecewise"
critical_friction = true
friction_max = 1.0
n_mode = true
"""

STUDY = """\
[study]
name = "corpus study"
disc = "disc.toml"
conditions = "cond.toml"
samples = 4
seed = 1

[[sweep]]
parameter = "friction"
values = [0.3, 0.5]

[[tolerance]]
kind = "hole_position"
pattern = 0
dr_mm = {distribution = "normal", sd = 0.05}

[outputs]
figures = ["histograms"]
confidence = 0.95
"""

DIRECTORY = object()  #: marker: create a directory instead of a file
FIFO = object()  #: marker: create a named pipe instead of a file


def sub(text: str, old: str, new: str) -> str:
    """``text`` with ``old`` replaced once (``old`` must occur, so the table cannot go stale)."""
    assert old in text, old
    return text.replace(old, new, 1)


def drop(text: str, line: str) -> str:
    return sub(text, line + "\n", "")


@dataclass(frozen=True)
class Case:
    id: str
    klass: str
    argv: tuple[str, ...]
    expect: str
    files: dict = field(default_factory=dict)


def disc_case(id: str, klass: str, text, expect: str) -> Case:
    return Case(id, klass, ("modes", "{d}/disc.toml", "--json"), expect, {"disc.toml": text})


def cond_case(id: str, klass: str, text, expect: str) -> Case:
    return Case(id, klass, ("analyse", "{d}/disc.toml", "{d}/cond.toml", "--out", "{d}/out", "--quiet"), expect,
                {"disc.toml": DISC, "cond.toml": text})


def study_case(id: str, klass: str, text, expect: str, disc=DISC, check: bool = True) -> Case:
    argv = ("study", "{d}/study.toml", "--workers", "0", "--quiet") + (("--check",) if check else ())
    return Case(id, klass, argv, expect, {"study.toml": text, "disc.toml": disc, "cond.toml": COND})


def cli_case(id: str, klass: str, argv: tuple[str, ...], expect: str, files: dict | None = None) -> Case:
    return Case(id, klass, argv, expect, files or {})


BINARY = bytes(range(256)) * 4  # not UTF-8
GARBAGE = "\x00\x01\x02 not = toml [[[\n"

CASES: list[Case] = [
    # ---- disc files: structure
    disc_case("disc-missing-disc-section", "missing section", sub(DISC, "[disc]", "[rotor]"), "rotor"),
    disc_case("disc-only-material", "missing section", "[material]" + DISC.split("[material]")[1], "[disc]: missing section"),
    disc_case("disc-missing-material", "missing section", DISC.split("[material]")[0], "[material]: missing section"),
    disc_case("disc-missing-key", "missing key", drop(DISC, "outer_radius_mm = 150"), "[disc].outer_radius_mm: missing key"),
    disc_case("disc-unknown-key", "unknown key", sub(DISC, "thickness_mm = 28", "thickness_mm = 28\ndiameter_mm = 300"),
              "[disc].diameter_mm: unknown key"),
    disc_case("disc-unit-missing", "wrong unit", sub(DISC, "outer_radius_mm = 150", "outer_radius = 150"),
              "[disc].outer_radius: unknown key"),
    disc_case("disc-unit-wrong", "wrong unit", sub(DISC, "outer_radius_mm = 150", "outer_radius_m = 0.15"),
              "[disc].outer_radius_m: unknown key"),
    disc_case("disc-string-number", "wrong type", sub(DISC, "outer_radius_mm = 150", 'outer_radius_mm = "150"'),
              "[disc].outer_radius_mm: must be a number"),
    disc_case("disc-bool-number", "wrong type", sub(DISC, "thickness_mm = 28", "thickness_mm = true"),
              "[disc].thickness_mm: must be a number"),
    disc_case("disc-nan", "not finite", sub(DISC, "youngs_modulus_Pa = 88.9e9", "youngs_modulus_Pa = nan"),
              "[material].youngs_modulus_Pa: must be a finite number"),
    disc_case("disc-bolt-as-table", "wrong type", sub(DISC, "[[bolt_pattern]]", "[bolt_pattern]"),
              "[[bolt_pattern]]: must be an array of tables"),
    disc_case("disc-edge-unknown", "unknown choice", sub(DISC, 'inner_edge = "clamped"', 'inner_edge = "welded"'),
              "[disc].inner_edge: 'welded'"),
    # ---- disc files: values
    disc_case("disc-negative-thickness", "negative size", sub(DISC, "thickness_mm = 28", "thickness_mm = -28"),
              "disc.thickness = -0.028 m"),
    disc_case("disc-inner-above-outer", "inconsistent sizes", sub(DISC, "inner_radius_mm = 30", "inner_radius_mm = 200"),
              "disc.inner_radius"),
    disc_case("disc-too-thick", "inconsistent sizes", sub(DISC, "thickness_mm = 28", "thickness_mm = 130"),
              "disc.thickness"),
    disc_case("disc-poisson", "out of range", sub(DISC, "poisson_ratio = 0.285", "poisson_ratio = 0.5"),
              "material.poisson_ratio"),
    disc_case("disc-density-negative", "negative size", sub(DISC, "density_kg_per_m3 = 7150", "density_kg_per_m3 = -7150"),
              "material.density"),
    disc_case("bolt-count-zero", "out of range", sub(DISC, "count = 5", "count = 0"), "bolt_pattern.count"),
    disc_case("bolt-count-huge", "out of range", sub(DISC, "count = 5", "count = 3000000"), "bolt_pattern.count"),
    disc_case("bolt-count-float", "wrong type", sub(DISC, "count = 5", "count = 2.5"),
              "[[bolt_pattern]][0].count: must be an integer, got a float 2.5"),
    disc_case("bolt-hole-negative", "negative size", sub(DISC, "hole_radius_mm = 6", "hole_radius_mm = -6"),
              "bolt_pattern.hole_radius"),
    disc_case("bolt-holes-overlap", "overlapping holes", sub(DISC, "count = 5", "count = 30"), "overlaps"),
    disc_case("bolt-hole-cuts-outer-edge", "hole cuts an edge",
              sub(sub(DISC, "pitch_radius_mm = 45", "pitch_radius_mm = 145"), "count = 5", "count = 8"),
              "cuts the outer edge"),
    disc_case("bolt-hole-cuts-hub", "hole cuts an edge", sub(DISC, "pitch_radius_mm = 45", "pitch_radius_mm = 33"),
              "cuts the clamped hub"),
    disc_case("bolt-hole-inside-hub", "hole cuts an edge", sub(DISC, "pitch_radius_mm = 45", "pitch_radius_mm = 15"),
              "lies inside the clamped hub"),
    disc_case("bolt-deviations-count", "wrong length",
              DISC + "position_deviations_mm_deg = [[0.1, 0.0], [0.0, 0.1]]\n", "bolt_pattern.position_deviations"),
    disc_case("bolt-deviations-not-pairs", "wrong type",
              DISC + "position_deviations_mm_deg = [0.1, 0.0, 0.0, 0.1, 0.2]\n",
              "position_deviations_mm_deg[0]: must be a pair"),
    disc_case("bolt-radius-deviation-negative", "negative size",
              DISC + "radius_deviations_mm = [0, 0, -7, 0, 0]\n", "bolt_pattern.radius_deviations[2]"),
    disc_case("hole-both-positions", "conflicting keys",
              DISC + "\n[[hole]]\nx_mm = 100\ny_mm = 0\nr_mm = 100\ntheta_deg = 0\nradius_mm = 5\n", "not both"),
    disc_case("hole-missing-radius", "missing key", DISC + "\n[[hole]]\nx_mm = 100\ny_mm = 0\n",
              "[[hole]][0].radius_mm: missing key"),
    disc_case("hole-missing-position", "missing key", DISC + "\n[[hole]]\nradius_mm = 5\n", "[[hole]][0].x_mm: missing key"),
    disc_case("holes-overlap", "overlapping holes",
              DISC + "\n[[hole]]\nx_mm = 100\ny_mm = 0\nradius_mm = 5\n\n[[hole]]\nx_mm = 106\ny_mm = 0\nradius_mm = 5\n",
              "holes[0]"),
    disc_case("hole-overlaps-bolt", "overlapping holes", DISC + "\n[[hole]]\nx_mm = 52\ny_mm = 0\nradius_mm = 4\n",
              "bolt_patterns[0] hole 0"),
    disc_case("point-mass-in-hole", "point mass in a hole", DISC + "\n[[point_mass]]\nr_mm = 45\ntheta_deg = 0\nmass_g = 20\n",
              "point_masses[0]"),
    disc_case("point-mass-off-disc", "point mass off the disc", DISC + "\n[[point_mass]]\nr_mm = 200\ntheta_deg = 0\nmass_g = 20\n",
              "off the disc material"),
    disc_case("point-mass-negative", "negative size", DISC + "\n[[point_mass]]\nr_mm = 100\ntheta_deg = 0\nmass_g = -20\n",
              "point_mass.mass"),
    disc_case("harmonic-amplitude-large", "thickness variation too large",
              DISC + "\n[[thickness_harmonic]]\norder = 2\nrelative_amplitude = 0.6\n", "thickness_harmonic.amplitude"),
    disc_case("harmonics-sum-large", "thickness variation too large",
              DISC + "\n[[thickness_harmonic]]\norder = 2\nrelative_amplitude = 0.3\n"
              "\n[[thickness_harmonic]]\norder = 3\nrelative_amplitude = -0.25\n", "thickness_harmonics"),
    disc_case("harmonic-order-zero", "out of range", DISC + "\n[[thickness_harmonic]]\norder = 0\nrelative_amplitude = 0.01\n",
              "thickness_harmonic.order"),
    disc_case("mesh-boundary-above-size", "inconsistent sizes", DISC + "\n[mesh]\nsize_mm = 10\nboundary_size_mm = 20\n",
              "mesh.boundary_size"),
    disc_case("mesh-size-zero", "negative size", DISC + "\n[mesh]\nsize_mm = 0\n", "mesh.size"),
    disc_case("mesh-order", "out of range", DISC + "\n[mesh]\norder = 3\n", "mesh.order"),
    disc_case("mesh-unknown-key", "unknown key", DISC + "\n[mesh]\nelement_size_mm = 10\n", "[mesh].element_size_mm"),
    # ---- disc files: the file itself
    disc_case("disc-malformed-toml", "malformed TOML", sub(DISC, "thickness_mm = 28", "thickness_mm = = 28"), "malformed TOML"),
    disc_case("disc-empty-file", "empty file", "", "[disc]: missing section"),
    disc_case("disc-binary", "binary file", BINARY, "cannot read disc file"),
    disc_case("disc-garbage-text", "malformed TOML", GARBAGE, "malformed TOML"),
    disc_case("disc-directory", "directory", DIRECTORY, "cannot read disc file"),
    cli_case("disc-nonexistent", "nonexistent file", ("modes", "{d}/nope.toml", "--json"), "nope.toml"),
    # ---- conditions files ([contact], [operation], [analysis])
    cond_case("cond-missing-contact", "missing section", "[operation]" + COND.split("[operation]")[1],
              "[contact]: missing section"),
    cond_case("cond-missing-operation", "missing section", sub(COND, "[operation]\nspeed_rad_s = 3\n", ""),
              "[operation]: missing section"),
    cond_case("cond-missing-friction", "missing key", drop(COND, "friction = 0.5"), "[contact].friction: missing key"),
    cond_case("cond-unknown-contact-key", "unknown key", sub(COND, "friction = 0.5", "friction = 0.5\nmu = 0.5"),
              "[contact].mu: unknown key"),
    cond_case("cond-unknown-analysis-key", "unknown key", sub(COND, "steps = 720", "stepz = 720"),
              "[analysis].stepz: unknown key"),
    cond_case("cond-unit-missing", "wrong unit", sub(COND, "angle_deg = 40", "angle = 40"), "[contact].angle: unknown key"),
    cond_case("cond-friction-negative", "out of range", sub(COND, "friction = 0.5", "friction = -0.1"), "[contact].friction: -0.1 is invalid: valid range is [0, 10]"),
    cond_case("cond-friction-string", "wrong type", sub(COND, "friction = 0.5", 'friction = "high"'),
              "[contact].friction: must be a number"),
    cond_case("cond-angle-zero", "out of range", sub(COND, "angle_deg = 40", "angle_deg = 0"), "[contact].angle_deg"),
    cond_case("cond-angle-400", "out of range", sub(COND, "angle_deg = 40", "angle_deg = 400"), "[contact].angle_deg"),
    cond_case("cond-center-720", "out of range", sub(COND, "center_deg = 0", "center_deg = 720"), "[contact].center_deg: 720 deg is invalid: valid range is [-360, 360] deg"),
    cond_case("cond-contact-outside-disc", "contact off the disc", sub(COND, "outer_radius_mm = 150", "outer_radius_mm = 200"),
              "outer_radius_mm = 200 mm is invalid: the pad must lie on the disc"),
    cond_case("cond-contact-on-hub", "contact off the disc", sub(COND, "inner_radius_mm = 90", "inner_radius_mm = 10"),
              "inner_radius_mm = 10 mm is invalid: the pad must lie on the disc"),
    cond_case("cond-contact-inverted", "inconsistent sizes", sub(COND, "inner_radius_mm = 90", "inner_radius_mm = 160"),
              "contact.inner_radius"),
    cond_case("cond-stiffness-negative", "negative size", sub(COND, "stiffness_N_per_m3 = 0.35e11", "stiffness_N_per_m3 = -1e9"),
              "[contact].stiffness_N_per_m3: -1E+9 N/m^3 is invalid: valid range is [0, 1e+14] N/m^3"),
    cond_case("cond-speed-zero", "out of range", sub(COND, "speed_rad_s = 3", "speed_rad_s = 0"), "[operation].speed_rad_s: 0 rad/s is invalid"),
    cond_case("cond-steps-zero", "too few time steps", sub(COND, "steps = 720", "steps = 0"), "steps"),
    cond_case("cond-steps-float", "wrong type", sub(COND, "steps = 720", "steps = 7.5"), "[analysis].steps: must be an integer"),
    cond_case("cond-readings-unknown", "unknown choice", sub(COND, 'readings = "derived"', 'readings = "exact"'),
              "[analysis].readings"),
    cond_case("cond-method-unknown", "unknown choice", sub(COND, 'method = "piecewise"', 'method = "rk45"'), "method"),
    cond_case("cond-element-unknown", "unknown choice", COND + 'element = "quad"\n', "[analysis].element"),
    cond_case("cond-band-inverted", "out of range", sub(COND, "band_hz = [4000, 15000]", "band_hz = [15000, 4000]"),
              "[analysis].band_hz"),
    cond_case("cond-band-one-value", "wrong length", sub(COND, "band_hz = [4000, 15000]", "band_hz = [4000]"),
              "[analysis].band_hz"),
    cond_case("cond-friction-max-zero", "out of range", sub(COND, "friction_max = 1.0", "friction_max = 0"),
              "[analysis].friction_max"),
    cond_case("cond-flag-string", "wrong type", sub(COND, "n_mode = true", 'n_mode = "yes"'), "[analysis].n_mode: must be true or false"),
    cond_case("cond-malformed-toml", "malformed TOML", sub(COND, "friction = 0.5", "friction = 0.5.1"), "malformed TOML"),
    cond_case("cond-empty-file", "empty file", "", "[contact]: missing section"),
    cond_case("cond-binary", "binary file", BINARY, "cond.toml"),
    cond_case("cond-directory", "directory", DIRECTORY, "cond.toml"),
    cli_case("cond-nonexistent", "nonexistent file",
             ("analyse", "{d}/disc.toml", "{d}/nope.toml", "--out", "{d}/out"), "nope.toml", {"disc.toml": DISC}),
    cli_case("cond-none-given", "missing section", ("analyse", "{d}/disc.toml", "--out", "{d}/out"), "[contact]",
             {"disc.toml": DISC}),
    cli_case("cond-in-disc-file-bad", "out of range", ("analyse", "{d}/disc.toml", "--out", "{d}/out"), "[contact].friction: 11 is invalid",
             {"disc.toml": DISC + "\n" + sub(COND, "friction = 0.5", "friction = 11")}),
    cli_case("analyse-bad-disc", "hole cuts an edge", ("analyse", "{d}/disc.toml", "{d}/cond.toml", "--out", "{d}/out"),
             "cuts the outer edge", {"disc.toml": sub(DISC, "pitch_radius_mm = 45", "pitch_radius_mm = 146"), "cond.toml": COND}),
    # ---- CLI arguments
    cli_case("cli-no-command", "usage", (), "required"),
    cli_case("cli-unknown-command", "usage", ("squeal",), "invalid choice"),
    cli_case("cli-unknown-option", "usage", ("reproduce", "--bogus"), "--bogus"),
    cli_case("stability-missing-n", "usage", ("stability", "--json"), "--n"),
    cli_case("stability-n-not-int", "wrong type", ("stability", "--n", "four"), "--n"),
    cli_case("stability-n-negative", "out of range", ("stability", "--n", "-1", "--json"), "n"),
    cli_case("stability-mu-negative", "out of range", ("stability", "--n", "4", "--mu", "-0.5", "--json"), "--mu = -0.5 is invalid: valid range is [0, 10]"),
    cli_case("stability-mu-string", "wrong type", ("stability", "--n", "4", "--mu", "high"), "--mu"),
    cli_case("stability-split-range", "out of range", ("stability", "--n", "4", "--split", "150", "--json"), "--split"),
    cli_case("stability-steps-zero", "too few time steps", ("stability", "--n", "4", "--steps", "0", "--json"), "steps"),
    cli_case("stability-method", "unknown choice", ("stability", "--n", "4", "--method", "rk45", "--json"), "method"),
    cli_case("stability-sample", "unknown choice", ("stability", "--n", "4", "--sample", "right", "--json"), "sample"),
    cli_case("stability-readings", "unknown choice", ("stability", "--n", "4", "--readings", "exact", "--json"), "readings"),
    cli_case("stability-preset", "unknown choice", ("stability", "--n", "4", "--preset", "my-disc", "--json"), "preset"),
    cli_case("stability-angle-zero", "out of range", ("stability", "--n", "4", "--angle-deg", "0", "--json"), "--angle-deg"),
    cli_case("stability-angle-400", "out of range", ("stability", "--n", "4", "--angle-deg", "400", "--json"), "--angle-deg"),
    cli_case("stability-contact-outside", "contact off the disc",
             ("stability", "--n", "4", "--contact-outer-mm", "200", "--json"), "contact.outer_radius"),
    cli_case("stability-speed-zero", "out of range", ("stability", "--n", "4", "--speed", "0", "--json"), "--speed = 0 rad/s is invalid"),
    cli_case("stability-kc-negative", "negative size", ("stability", "--n", "4", "--kc", "-1", "--json"), "--kc = -1 N/m^3 is invalid"),
    cli_case("map-axis-unknown", "unknown choice", ("map", "--n", "4", "--x", "speed:0:1:5", "--out", "{d}/out"), "--x"),
    cli_case("map-axis-format", "malformed argument", ("map", "--n", "4", "--x", "split:0:1", "--out", "{d}/out"), "--x"),
    cli_case("map-axis-number", "wrong type", ("map", "--n", "4", "--y", "friction:a:1:5", "--out", "{d}/out"), "--y"),
    cli_case("map-axis-count", "out of range", ("map", "--n", "4", "--x", "split:0:1:0", "--out", "{d}/out"), "--x count"),
    cli_case("map-friction-negative", "out of range",
             ("map", "--n", "4", "--x", "split:0:1:3", "--y", "friction:-1:1:3", "--out", "{d}/out"), "friction"),
    cli_case("map-steps-zero", "too few time steps", ("map", "--n", "4", "--steps", "0", "--out", "{d}/out"), "steps"),
    cli_case("modes-n-max-negative", "out of range", ("modes", "--n-max", "-1", "--json"), "n"),
    cli_case("modes-element", "unknown choice", ("modes", "{d}/disc.toml", "--element", "quad", "--json"), "--element",
             {"disc.toml": DISC}),
    cli_case("modes-band-inverted", "out of range", ("modes", "{d}/disc.toml", "--band-hz", "5000", "100", "--json"),
             "--band-hz", {"disc.toml": DISC}),
    cli_case("analyse-no-disc", "usage", ("analyse",), "disc"),
    # ---- issue 14, class 1: every key of every file read or refused
    cond_case("cond-misspelt-section", "unknown section", sub(COND, "[analysis]", "[anaylsis]"),
              "anaylsis: unknown section in a conditions file"),
    cond_case("cond-mesh-section", "unknown section", COND + "\n[mesh]\nsize_mm = 10\n",
              "mesh: unknown section in a conditions file"),
    cond_case("cond-top-level-key", "unknown section", "friction = 0.1\n" + COND,
              "friction: unknown top-level key in a conditions file"),
    cli_case("disc-contact-conflicts-cond", "conflicting files",
             ("analyse", "{d}/disc.toml", "{d}/cond.toml", "--out", "{d}/out", "--quiet"),
             "disc.toml: [contact].friction = 0.05 conflicts with",
             {"disc.toml": DISC + "\n" + sub(COND, "friction = 0.5", "friction = 0.05"), "cond.toml": COND}),
    cli_case("disc-stiffness-conflicts-cond", "conflicting files",
             ("analyse", "{d}/disc.toml", "{d}/cond.toml", "--out", "{d}/out", "--quiet"),
             "[contact].pad_stiffness_N_per_m = 1E+8 conflicts with",
             {"disc.toml": DISC + "\n[contact]\npad_stiffness_N_per_m = 1e8\n", "cond.toml": COND}),
    cli_case("disc-contact-bad-with-cond", "out of range",
             ("analyse", "{d}/disc.toml", "{d}/cond.toml", "--out", "{d}/out", "--quiet"),
             "disc.toml: [contact].friction: -1 is invalid",
             {"disc.toml": DISC + "\n[contact]\nfriction = -1\n", "cond.toml": drop(COND, "friction = 0.5")}),
    disc_case("modes-disc-contact-misspelt", "unknown key", DISC + "\n[contact]\nfrictio = 0.5\n",
              "[contact].frictio: unknown key"),
    disc_case("modes-disc-contact-invalid", "out of range", DISC + "\n[contact]\nfriction = -1\n",
              "[contact].friction: -1 is invalid"),
    disc_case("modes-disc-analysis-invalid", "unknown choice", DISC + '\n[analysis]\nmethod = "rk45"\n', "method"),
    disc_case("modes-disc-operation-zero", "out of range", DISC + "\n[operation]\nspeed_rad_s = 0\n",
              "[operation].speed_rad_s: 0 rad/s is invalid"),
    disc_case("disc-top-level-key", "unknown section", "friction = 0.1\n" + DISC, "friction: unknown top-level key"),
    disc_case("disc-fifo", "not a regular file", FIFO, "not a regular file"),
    cli_case("disc-dev-zero", "not a regular file", ("modes", "/dev/zero", "--json"), "/dev/zero: cannot read disc file"),
    disc_case("disc-too-large", "file too large", DISC + "#" * 1_000_001 + "\n", "more than the limit"),
    # ---- issue 14, class 3: resource guards before any work (estimates in the message; --allow-large lifts them)
    disc_case("mesh-size-tiny", "resource limit", DISC + "\n[mesh]\nsize_mm = 1e-5\nboundary_size_mm = 1e-5\n",
              "the FE solve would need about"),
    disc_case("mesh-size-0.2mm", "resource limit", DISC + "\n[mesh]\nsize_mm = 0.2\nboundary_size_mm = 0.2\n",
              "GB of memory, more than the limit of"),
    cond_case("cond-band-huge", "resource limit", sub(COND, "band_hz = [4000, 15000]", "band_hz = [4000, 1e7]"),
              "modes below 3.09e+07 Hz"),
    disc_case("holes-10000", "resource limit",
              DISC + "".join(f"\n[[hole]]\nr_mm = {60 + i % 80}\ntheta_deg = {i * 0.036:.3f}\nradius_mm = 0.01\n"
                             for i in range(10000)), "10005 holes (bolt holes and [[hole]] entries) exceeds the limit"),
    cli_case("modes-n-max-large", "resource limit", ("modes", "--n-max", "80", "--json"),
             "--n-max = 80 nodal diameters exceeds the limit of 60"),
    cli_case("modes-n-max-huge", "out of range", ("modes", "--n-max", "1000000", "--json"),
             "--n-max = 1000000 is invalid: valid range is integers [0, 100]"),
    cli_case("analyse-out-is-file", "output not writable",
             ("analyse", "{d}/disc.toml", "{d}/cond.toml", "--out", "{d}/afile", "--quiet"), "afile: is a file, not a folder",
             {"disc.toml": DISC, "cond.toml": COND, "afile": "x"}),
    cli_case("analyse-out-under-file", "output not writable",
             ("analyse", "{d}/disc.toml", "{d}/cond.toml", "--out", "{d}/afile/sub", "--quiet"), "cannot be created",
             {"disc.toml": DISC, "cond.toml": COND, "afile": "x"}),
    cli_case("map-out-is-file", "output not writable", ("map", "--n", "4", "--out", "{d}/afile"), "is a file, not a folder",
             {"afile": "x"}),
    cli_case("reproduce-out-is-file", "output not writable", ("reproduce", "--quick", "--out", "{d}/afile"),
             "is a file, not a folder", {"afile": "x"}),
    cli_case("modes-figure-suffix", "output not writable", ("modes", "{d}/disc.toml", "--figure", "{d}/x.xyz", "--json"),
             "x.xyz: unknown file type '.xyz'", {"disc.toml": DISC}),
    cli_case("modes-vtu-suffix", "output not writable", ("modes", "{d}/disc.toml", "--vtu", "{d}/x.txt", "--json"),
             "unknown file type '.txt'", {"disc.toml": DISC}),
    cli_case("modes-figure-folder", "output not writable", ("modes", "{d}/disc.toml", "--figure", "{d}/afile/x.png", "--json"),
             "afile: is a file, not a folder", {"disc.toml": DISC, "afile": "x"}),
    # ---- issue 14, class 6: physical plausibility
    cli_case("stability-speed-tiny", "outside the model", ("stability", "--n", "4", "--speed", "1e-300", "--json"),
             "--speed = 1e-300 rad/s is invalid: valid range is >= 0.1 rad/s"),
    cli_case("stability-speed-0.01", "outside the model", ("stability", "--n", "4", "--speed", "0.01", "--json"),
             "its Floquet exponent is not resolved"),
    cond_case("cond-speed-rpm-tiny", "outside the model", sub(COND, "speed_rad_s = 3", "speed_rpm = 0.05"),
              "[operation].speed_rpm: 0.05 rpm is invalid: valid range is >= 1 rpm"),
    cli_case("stability-kc-huge", "outside the model", ("stability", "--n", "4", "--kc", "1e20", "--json"),
             "--kc = 1e+20 N/m^3 is invalid: valid range is [0, 1e+14] N/m^3"),
    cond_case("cond-stiffness-huge", "outside the model", sub(COND, "stiffness_N_per_m3 = 0.35e11", "stiffness_N_per_m3 = 1e20"),
              "[contact].stiffness_N_per_m3: 1E+20 N/m^3 is invalid"),
    disc_case("disc-radius-huge", "outside the model",
              sub(DISC, "outer_radius_mm = 150", "outer_radius_mm = 1e308"), "[disc].outer_radius_mm = 1e+308 mm is invalid"),
    disc_case("harmonic-order-unresolved", "outside the model",
              DISC + "\n[[thickness_harmonic]]\norder = 1000000\nrelative_amplitude = 0.01\n",
              "[[thickness_harmonic]][0].order = 1000000 is not resolved by the mesh: valid range is [1, 117]"),
    disc_case("point-mass-heavier-than-disc", "outside the model",
              DISC + "\n[[point_mass]]\nr_mm = 100\ntheta_deg = 0\nmass_g = 1e9\n", "times the disc's"),
    cli_case("map-grid-huge", "resource limit",
             ("map", "--n", "4", "--x", "split:0:1:2001", "--y", "friction:0:1:2001", "--out", "{d}/out"),
             "grid points (one Floquet analysis each) exceeds the limit"),
]

_STUDY_CASES: list[Case] = [
    study_case("study-missing-section", "missing section", sub(STUDY, "[study]", "[experiment]"), "experiment"),
    study_case("study-missing-seed", "missing key", drop(STUDY, "seed = 1"), "[study].seed: missing key"),
    study_case("study-unknown-key", "unknown key", sub(STUDY, "seed = 1", "seed = 1\nworkers = 4"), "[study].workers"),
    study_case("study-samples-zero", "out of range", sub(STUDY, "samples = 4", "samples = 0"), "[study].samples"),
    study_case("study-seed-string", "wrong type", sub(STUDY, "seed = 1", 'seed = "one"'), "[study].seed: must be an integer"),
    study_case("study-disc-missing", "nonexistent file", sub(STUDY, 'disc = "disc.toml"', 'disc = "nope.toml"'), "nope.toml"),
    study_case("study-disc-invalid", "hole cuts an edge", STUDY, "cuts the outer edge",
               disc=sub(DISC, "pitch_radius_mm = 45", "pitch_radius_mm = 146")),
    study_case("study-sweep-parameter", "unknown choice", sub(STUDY, 'parameter = "friction"', 'parameter = "temperature"'),
               "[[sweep]][0].parameter"),
    study_case("study-sweep-invalid-value", "out of range", sub(STUDY, "values = [0.3, 0.5]", "values = [0.3, -0.5]"),
               "[[sweep]][0].values"),
    study_case("study-sweep-empty", "wrong length", sub(STUDY, "values = [0.3, 0.5]", "values = []"), "[[sweep]][0].values"),
    study_case("study-tolerance-kind", "unknown choice", sub(STUDY, 'kind = "hole_position"', 'kind = "hole_shape"'),
               "[[tolerance]][0].kind"),
    study_case("study-tolerance-sd-negative", "negative size", sub(STUDY, "sd = 0.05", "sd = -0.05"), "sd"),
    study_case("study-tolerance-distribution", "unknown choice", sub(STUDY, '"normal"', '"lognormal"'), "distribution"),
    study_case("study-tolerance-pattern", "out of range", sub(STUDY, "pattern = 0", "pattern = 3"), "[[tolerance]][0].pattern"),
    study_case("study-outputs-figure", "unknown choice", sub(STUDY, '["histograms"]', '["pie"]'), "[outputs].figures"),
    study_case("study-outputs-confidence", "out of range", sub(STUDY, "confidence = 0.95", "confidence = 1.5"),
               "[outputs].confidence"),
    study_case("study-malformed-toml", "malformed TOML", STUDY + "[[sweep]\n", "malformed TOML"),
    study_case("study-empty-file", "empty file", "", "[study]: missing section"),
    study_case("study-binary", "binary file", BINARY, "study.toml"),
    study_case("study-run-bad-samples", "out of range", sub(STUDY, "samples = 4", "samples = -1"), "[study].samples",
               check=False),
    cli_case("study-nonexistent", "nonexistent file", ("study", "{d}/nope.toml", "--check"), "nope.toml"),
    study_case("study-disc-contact-conflicts-cond", "conflicting files", STUDY, "[contact].friction = 0.05 conflicts with",
               disc=DISC + "\n[contact]\nfriction = 0.05\n"),
    study_case("study-top-level-key", "unknown section", "workers = 4\n" + STUDY, "workers: unknown top-level key"),
    study_case("study-sweep-count-huge", "resource limit", sub(STUDY, "values = [0.3, 0.5]", "start = 0.1\nstop = 0.5\ncount = 1000000000"),
               "[[sweep]][0].count: 1000000000 values exceeds the limit"),
    study_case("study-samples-huge", "resource limit", sub(STUDY, "samples = 4", "samples = 100000000"),
               "[study].samples: 100000000 samples exceeds the limit"),
    study_case("study-grid-huge", "resource limit",
               sub(STUDY, "[[tolerance]]", "[[sweep]]\nparameter = \"angle_deg\"\nstart = 30\nstop = 50\ncount = 900\n\n"
                   "[[sweep]]\nparameter = \"center_deg\"\nstart = 0\nstop = 10\ncount = 900\n\n[[tolerance]]"),
               "grid points (the product of the sweeps' counts) exceeds the limit"),
    cli_case("study-workers-above-cores", "resource limit",
             ("study", "{d}/study.toml", "--workers", str(4 * (os.cpu_count() or 1)), "--quiet"),
             "cores of this machine", {"study.toml": STUDY, "disc.toml": DISC, "cond.toml": COND}),
    # ---- issue 14, class 4: outputs checked before the work starts
    Case("study-out-is-file", "output not writable", ("study", "{d}/study.toml", "--workers", "0", "--quiet", "--out", "{d}/afile"),
         "is a file, not a folder", {"study.toml": STUDY, "disc.toml": DISC, "cond.toml": COND, "afile": "x"}),
    Case("study-check-out-is-file", "output not writable", ("study", "{d}/study.toml", "--check", "--out", "{d}/afile"),
         "is a file, not a folder", {"study.toml": STUDY, "disc.toml": DISC, "cond.toml": COND, "afile": "x"}),
    study_case("study-harmonic-order-unresolved", "outside the model",
               STUDY + '\n[[tolerance]]\nkind = "thickness_harmonic"\norder = 5000\nrelative_amplitude = 0.01\n',
               "[[tolerance]][1].order = 5000 is not resolved by the mesh"),
    # ---- issue 14, class 2: every sample's complete input checked before any work
    study_case("study-contact-off-disc", "no sample can succeed", sub(STUDY, "[outputs]", "[contact]\nouter_radius_mm = 200\n\n[outputs]"),
               "no sample can succeed: 8 of 8 samples invalid (8 x ParameterError: contact.outer_radius = 0.2 m"),
    study_case("study-contact-off-disc-run", "no sample can succeed",
               sub(STUDY, "[outputs]", "[contact]\nouter_radius_mm = 200\n\n[outputs]"), "no sample can succeed", check=False),
    study_case("study-mass-zero", "no sample can succeed",
               STUDY + '\n[[tolerance]]\nkind = "point_mass"\nmass_g = 0\nr_mm = 100\ntheta_deg = 0\n', "point_mass.mass = 0 kg"),
    study_case("study-mass-off-disc", "no sample can succeed",
               STUDY + '\n[[tolerance]]\nkind = "point_mass"\nmass_g = 10\nr_mm = 300\ntheta_deg = 0\n', "off the disc material"),
    study_case("study-fixed-condition-invalid", "no sample can succeed",
               STUDY + '\n[[tolerance]]\nkind = "conditions"\nstiffness_N_per_m3 = -1\n', "no sample can succeed"),
]

_STUDY_FILES = {"study.toml": STUDY, "disc.toml": DISC, "cond.toml": COND}
_DASK_CASES: list[Case] = [  # issue 14, class 5: Dask connection errors in one line, nothing written
    Case("dask-bad-address", "dask connection", ("study", "{d}/study.toml", "--quiet", "--scheduler", "notanaddress"),
         "--scheduler notanaddress: cannot connect to the Dask scheduler: missing port number", _STUDY_FILES),
    Case("dask-unreachable", "dask connection",
         ("study", "{d}/study.toml", "--quiet", "--scheduler", "tcp://127.0.0.1:1", "--connect-timeout", "1"),
         "cannot connect to the Dask scheduler: Timed out", _STUDY_FILES),
    Case("dask-no-scheduler-file", "dask connection",
         ("study", "{d}/study.toml", "--quiet", "--scheduler-file", "{d}/nope.json", "--connect-timeout", "0.5"),
         "nope.json: no such file after waiting 0.5 s", _STUDY_FILES),
    Case("dask-bad-scheduler-file", "dask connection",
         ("study", "{d}/study.toml", "--quiet", "--scheduler-file", "{d}/sched.json", "--connect-timeout", "0.5"),
         "sched.json: not a Dask scheduler file", {**_STUDY_FILES, "sched.json": "{}"}),
]

try:
    import distributed  # noqa: F401

    _STUDY_CASES += _DASK_CASES
except ImportError:  # pragma: no cover
    pass

try:  # the study file format belongs to the study subpackage; test it when it is there
    import discsqueal.files.study  # noqa: F401

    CASES += _STUDY_CASES
except ImportError:  # pragma: no cover
    pass


class MeshingReached(Exception):
    """Raised by the tripwire: a bad input got as far as meshing."""


@pytest.fixture
def no_meshing(monkeypatch):
    import discsqueal.meshes.gmsh_mesh as gm

    def tripwire(*args, **kwargs):
        raise MeshingReached("validation came too late: this input reached meshing")

    monkeypatch.setattr(gm, "mesh_disc", tripwire)
    import discsqueal.analysis.fe as fe  # it binds mesh_disc at import: the tripwire must be there too

    monkeypatch.setattr(fe, "mesh_disc", tripwire)


def _write_files(d: Path, files: dict) -> None:
    for name, content in files.items():
        p = d / name
        if content is DIRECTORY:
            p.mkdir()
        elif content is FIFO:
            os.mkfifo(p)
        elif isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content, encoding="utf-8")


def _tree(d: Path) -> set[str]:
    return {str(p.relative_to(d)) for p in d.rglob("*")}


def run_case(case: Case, d: Path) -> tuple[int, str, str]:
    """Write the case's files into ``d`` and run ``main(argv)``; returns (code, stdout, stderr)."""
    _write_files(d, case.files)
    argv = [a.replace("{d}", str(d)) for a in case.argv]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def test_corpus_is_large_enough():
    assert len(CASES) >= 45
    assert len({c.id for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input(case: Case, tmp_path, monkeypatch, no_meshing):
    monkeypatch.chdir(tmp_path)  # default output folders would land here
    _write_files(tmp_path, case.files)
    before = _tree(tmp_path)
    try:
        code, out, err = run_case(Case(case.id, case.klass, case.argv, case.expect), tmp_path)
    except MeshingReached as e:
        pytest.fail(f"{case.id}: {e}")
    assert "Traceback" not in out + err
    assert code == 2, (code, err)
    assert out == "", out
    lines = err.splitlines()
    assert len(lines) == 1 and err.endswith("\n"), err
    assert case.expect in lines[0], lines[0]
    assert "error" in lines[0]
    for name in case.files:  # the file is named once, not in a repeated "file: [section]: file: ..." prefix
        assert lines[0].count(f"{name}: ") <= 1, lines[0]
    # nothing written: no output folder, no temporary dot-file, no stray file anywhere under tmp_path
    assert _tree(tmp_path) == before, _tree(tmp_path) - before


def test_valid_inputs_accepted(tmp_path):
    """Issue 14: valid files that were refused, and the merge of a disc file's conditions with a conditions file."""
    from discsqueal.cli.analyse import load_inputs
    from discsqueal.files.disc import read_disc

    (tmp_path / "bom.toml").write_bytes(b"\xef\xbb\xbf" + DISC.encode())
    assert read_disc(tmp_path / "bom.toml").geometry.name == "corpus"  # a UTF-8 byte-order mark
    (tmp_path / "disc.toml").write_text(DISC + "\n[analysis]\nband_hz = [4000, 8000]\n\n[damping]\nratio = 1e-3\n")
    (tmp_path / "cond.toml").write_text(COND.split("[analysis]")[0])  # no [analysis]: documented as optional
    df, cond = load_inputs(str(tmp_path / "disc.toml"), str(tmp_path / "cond.toml"))
    assert cond.analysis.band_hz == (4000.0, 8000.0)  # from the disc file: the conditions file does not set it
    assert cond.damping.ratio == 1e-3
    assert cond.contact.friction == 0.5
    assert "disc.toml" in cond.source and "cond.toml" in cond.source
    (tmp_path / "disc.toml").write_text(DISC + "\n" + COND)  # the same values in both files: no conflict
    (tmp_path / "cond.toml").write_text(COND)
    df, cond = load_inputs(str(tmp_path / "disc.toml"), str(tmp_path / "cond.toml"))
    assert cond.contact.friction == 0.5 and cond.analysis.band_hz == (4000.0, 15000.0)
    df, cond = load_inputs(str(tmp_path / "disc.toml"), None)
    assert cond.operation.speed == 3.0


def test_allow_large_lifts_the_limits(tmp_path, monkeypatch, no_meshing):
    """--allow-large lets a run beyond the limits through to the work (here: the meshing tripwire)."""
    _write_files(tmp_path, {"disc.toml": DISC + "\n[mesh]\nsize_mm = 0.2\nboundary_size_mm = 0.2\n"})
    with pytest.raises(MeshingReached):
        run_case(Case("x", "x", ("modes", "{d}/disc.toml", "--json", "--allow-large", "--no-mesh-error"), ""), tmp_path)
    files = {"study.toml": sub(STUDY, "values = [0.3, 0.5]", "start = 0.1\nstop = 0.5\ncount = 1001"), "disc.toml": DISC,
             "cond.toml": COND}
    code, out, err = run_case(Case("x", "x", ("study", "{d}/study.toml", "--check"), "", files), tmp_path)
    assert code == 2 and "1001 values exceeds the limit of 1000" in err
    code, out, err = run_case(Case("x", "x", ("study", "{d}/study.toml", "--check", "--allow-large"), "", files), tmp_path)
    assert code == 0 and "valid: 4004 of 4004 samples" in out, err


def test_fe_estimate_against_meshes():
    """The triangle estimate of files.limits against gmsh's counts of the example discs (within 25 %)."""
    from discsqueal.files.disc import read_disc
    from discsqueal.files.limits import estimate_fe

    examples = Path(__file__).resolve().parents[1] / "examples" / "discs"
    # counts from mesh_disc (gmsh 4, default MeshSettings where the file has no [mesh])
    for name, triangles in (("five_bolt.toml", 6100), ("ring_holes.toml", 7920)):
        df = read_disc(examples / name)
        est = estimate_fe(df.geometry, df.mesh, 15000.0)
        assert 0.75 < est.triangles / triangles < 1.25, (name, est.triangles)
        assert 4 < est.dofs / est.triangles < 6


def test_result_files_follow_the_umask(tmp_path):
    """Atomic writes give the umask's mode (mkstemp's 0600 was kept before issue 14)."""
    from discsqueal.output import write_json

    old = os.umask(0o022)
    try:
        mode = write_json(tmp_path / "a.json", {"x": 1}).stat().st_mode & 0o777
        os.umask(0o027)
        mode2 = write_json(tmp_path / "b.json", {"x": 1}).stat().st_mode & 0o777
    finally:
        os.umask(old)
    assert (mode, mode2) == (0o644, 0o640)


def _study_run(tmp_path, monkeypatch, *extra, study=STUDY):
    import discsqueal.analysis.fe as fe
    import discsqueal.meshes.gmsh_mesh as gm

    def broken(*args, **kwargs):
        raise RuntimeError("meshing failed")

    monkeypatch.setattr(gm, "mesh_disc", broken)
    monkeypatch.setattr(fe, "mesh_disc", broken)
    _write_files(tmp_path, {"study.toml": study, "disc.toml": DISC, "cond.toml": COND})
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["study", str(tmp_path / "study.toml"), "--workers", "0", "--quiet", "--out", str(tmp_path / "out"),
                     *extra])
    return code, out.getvalue(), err.getvalue()


def test_study_folder_lock(tmp_path, monkeypatch):
    """A second run on one --out is refused while the first holds it; the lock file goes with a clean exit."""
    from discsqueal.output import FolderLock

    with FolderLock(tmp_path / "out"):
        code, out, err = _study_run(tmp_path, monkeypatch)
    assert code == 2 and "in use by another run (pid" in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "out" / "journal.jsonl").exists()
    code, out, err = _study_run(tmp_path, monkeypatch)
    assert code == 1  # every sample fails (meshing is broken here), but the run went through
    assert not (tmp_path / "out" / FolderLock.NAME).exists()


def test_resume_and_restart_clean_up(tmp_path, monkeypatch):
    """--resume removes the temporary files of a killed write; --restart also the results it replaces."""
    code, _, _ = _study_run(tmp_path, monkeypatch)
    assert code == 1 and (tmp_path / "out" / "histograms.png").exists()
    tmp = tmp_path / "out" / ".samples.nc.k9x2ab7q.nc"  # as atomic_path names them
    tmp.write_bytes(b"half a netCDF file")
    code, _, err = _study_run(tmp_path, monkeypatch, "--resume")
    assert code == 1 and not tmp.exists(), err
    code, _, err = _study_run(tmp_path, monkeypatch, "--restart", study=sub(STUDY, '["histograms"]', "[]"))
    assert code == 1, err
    assert not (tmp_path / "out" / "histograms.png").exists()  # the earlier run's figure is not left beside new results
    assert (tmp_path / "out" / "summary.json").exists()


_DRIVER = """
import sys, time
from discsqueal.study.executors import LocalExecutor
ex = LocalExecutor(workers=1)
print(*ex._pool._processes, flush=True)
it = ex.run(time.sleep, [120])
next(it)
"""


def test_workers_end_when_the_driver_is_killed(tmp_path):
    """kill -9 of a study driver: its local workers (here busy in a 120 s task) end within seconds."""
    import signal
    import subprocess
    import time

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    drv = subprocess.Popen([sys.executable, "-c", _DRIVER], stdout=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    try:
        pids = [int(x) for x in drv.stdout.readline().split()]
        assert pids
        time.sleep(1.0)  # the task is running
        for pid in pids:
            os.kill(pid, 0)  # alive
        os.kill(drv.pid, signal.SIGKILL)
        drv.wait(10)
        deadline = time.monotonic() + 10
        alive = list(pids)
        while alive and time.monotonic() < deadline:
            time.sleep(0.2)
            alive = [p for p in alive if _alive(p)]
        assert not alive, f"workers {alive} outlived their driver"
    finally:
        if drv.poll() is None:
            drv.kill()
        for pid in locals().get("pids", []):  # do not leave this test's own workers behind when it fails
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (exited, not yet reaped by init) counts as gone
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def test_heavy_point_mass_warned(tmp_path):
    """A point mass of 7 % of the disc's mass is read, with one PlausibilityWarning naming the ratio."""
    from discsqueal.files.disc import read_disc
    from discsqueal.files.plausibility import PlausibilityWarning

    (tmp_path / "disc.toml").write_text(DISC + "\n[[point_mass]]\nr_mm = 100\ntheta_deg = 0\nmass_g = 1000\n")
    with pytest.warns(PlausibilityWarning, match=r"1000 g in total is 0.07\d* times the disc's"):
        df = read_disc(tmp_path / "disc.toml")
    assert df.geometry.point_masses[0].mass == 1.0


def test_harmonic_resolution_follows_the_mesh(tmp_path):
    """The highest resolved order doubles when the outer boundary size halves (4 edges per wavelength)."""
    from discsqueal.files.disc import read_disc
    from discsqueal.files.plausibility import max_resolved_order

    (tmp_path / "a.toml").write_text(DISC + "\n[mesh]\nboundary_size_mm = 2\n")
    (tmp_path / "b.toml").write_text(DISC + "\n[mesh]\nboundary_size_mm = 1\n")
    a, b = read_disc(tmp_path / "a.toml"), read_disc(tmp_path / "b.toml")
    ka, kb = max_resolved_order(a.geometry, a.mesh), max_resolved_order(b.geometry, b.mesh)
    assert ka == int(2 * 3.141592653589793 * 150 / 2 // 4) == 117 and kb == 235


def test_non_finite_exponent_is_never_a_verdict():
    from discsqueal.floquet.result import verdict

    for x in (float("-inf"), float("inf"), float("nan")):
        assert verdict(x, 0.1, 1e-9) == "unresolved"


def test_study_all_samples_failed_exits_nonzero(tmp_path, monkeypatch):
    """Issue 14: a study whose samples all fail (here: meshing raises in every sample) exits 1, with one error line."""
    import discsqueal.meshes.gmsh_mesh as gm

    def broken(*args, **kwargs):
        raise RuntimeError("meshing failed")

    import discsqueal.analysis.fe as fe

    monkeypatch.setattr(gm, "mesh_disc", broken)
    monkeypatch.setattr(fe, "mesh_disc", broken)
    monkeypatch.chdir(tmp_path)
    _write_files(tmp_path, {"study.toml": sub(STUDY, '["histograms"]', "[]"), "disc.toml": DISC, "cond.toml": COND})
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["study", str(tmp_path / "study.toml"), "--workers", "0", "--quiet"])
    assert code == 1
    lines = [x for x in err.getvalue().splitlines() if "error" in x]
    assert lines == ["discsqueal study: error: all 8 samples failed (first: RuntimeError: meshing failed); no statistics"]
    assert "Traceback" not in err.getvalue()


def test_study_check_counts_invalid_samples(tmp_path):
    """--check reports how many samples are valid when only some are (a point mass off the disc in some draws)."""
    from discsqueal.files.study import read_study
    from discsqueal.study import check_samples

    _write_files(tmp_path, {"study.toml": STUDY + '\n[[tolerance]]\nkind = "point_mass"\nmass_g = 10\ntheta_deg = 0\n'
                            'r_mm = {distribution = "uniform", low = 100, high = 200}\n', "disc.toml": DISC, "cond.toml": COND})
    chk = check_samples(read_study(tmp_path / "study.toml"))
    # r uniform in [100, 200] mm on a 150 mm disc: about half the replicates are off the disc, at both grid points
    assert chk.n_samples == 8 and 0 < chk.n_valid < 8 and chk.n_invalid % 2 == 0
    assert "off the disc material" in chk.describe()


def test_garbage_mesh_file(tmp_path):
    """meshes.io.load_mesh on garbage bytes with a .msh suffix: one-line FileFormatError naming the file."""
    from discsqueal.errors import FileFormatError
    from discsqueal.meshes.io import load_mesh

    for name, content in (("garbage.msh", BINARY), ("text.msh", b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\nbroken\n"),
                          ("empty.msh", b""), ("garbage.vtu", b"<VTKFile> not really")):
        p = tmp_path / name
        p.write_bytes(content)
        with pytest.raises(FileFormatError) as exc:
            load_mesh(p)
        msg = str(exc.value)
        assert name in msg and "\n" not in msg, msg
    with pytest.raises(FileFormatError, match="no such mesh file"):
        load_mesh(tmp_path / "missing.msh")
    with pytest.raises(FileFormatError):
        load_mesh(tmp_path)  # a directory


def table_rows() -> list[tuple[str, str, str]]:
    """(class, case id, the one stderr line) of every case, for docs/validation.md."""
    import tempfile

    rows = []
    for case in CASES:
        with tempfile.TemporaryDirectory() as t:
            code, out, err = run_case(case, Path(t))
            rows.append((case.klass, case.id, err.strip().replace(t, "DIR")))
    return rows


if __name__ == "__main__":  # regenerate the table in docs/validation.md
    for klass, cid, line in sorted(table_rows()):
        print(f"| {klass} | `{cid}` | `{line}` |")
    sys.exit(0)
