"""The plate theory as a user choice (issue 11, item 5): file key, Python arguments, the Kirchhoff warning."""

from __future__ import annotations

from pathlib import Path

import pytest

from discsqueal.analysis.fe import (CORRECTION_NOTE, default_band_hz, default_mesh, geometry_key, mindlin_correction,
                                    plate_theory_note, solve_fe)
from discsqueal.analysis.pipeline import ANALYSE_PLATE_THEORY
from discsqueal.errors import FileFormatError, ParameterError
from discsqueal.fem.analytic import analytic_mode
from discsqueal.fem.mindlin import DEFAULT_MESH
from discsqueal.fem.mindlin_analytic import mindlin_mode
from discsqueal.files.disc import DiscFile, dumps_disc, read_disc, reads_disc
from discsqueal.meshes import DiscGeometry, MeshSettings
from discsqueal.parameters import seo_kang_disc

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "discs"
DISC = seo_kang_disc()


def test_file_key_round_trip_and_errors():
    f = read_disc(EXAMPLES / "plain.toml")
    assert f.plate_theory is None  # absent: the command's default applies
    for theory in ("kirchhoff", "mindlin"):
        back = reads_disc(dumps_disc(f.geometry, f.mesh, theory))
        assert back.plate_theory == theory and back.geometry == f.geometry and back.mesh == f.mesh
    text = dumps_disc(f.geometry, None, "mindlin")
    assert 'plate_theory = "mindlin"' in text
    with pytest.raises(FileFormatError, match=r"\[disc\]\.plate_theory: 'reissner' is not one of 'kirchhoff', 'mindlin'"):
        reads_disc(text.replace('"mindlin"', '"reissner"'))
    with pytest.raises(FileFormatError, match="plate_theory"):
        reads_disc(text.replace('"mindlin"', "3"))
    with pytest.raises(ParameterError, match="plate_theory"):
        dumps_disc(f.geometry, None, "Mindlin")
    with pytest.raises(ParameterError, match="plate_theory"):
        DiscFile(geometry=f.geometry, plate_theory="shell")


def test_python_arguments_are_checked():
    g = DiscGeometry(DISC)
    with pytest.raises(ParameterError, match="plate_theory"):
        solve_fe(g, plate_theory="3d")
    with pytest.raises(ParameterError, match="element"):
        solve_fe(g, plate_theory="mindlin", element="morley")
    with pytest.raises(ParameterError, match="plate_theory"):
        default_band_hz(DISC, 4, 0, "thick")
    assert default_mesh("mindlin") == DEFAULT_MESH and default_mesh() == MeshSettings()
    assert ANALYSE_PLATE_THEORY == "mindlin"
    # Kirchhoff cache keys unchanged, Mindlin keys differ
    k = geometry_key(g, None, (0.0, 1e4), "argyris")
    assert k == geometry_key(g, MeshSettings(), (0.0, 1e4), "argyris", "kirchhoff")
    assert k != geometry_key(g, MeshSettings(), (0.0, 1e4), "argyris", "mindlin")


def test_mindlin_band_from_mindlin_frequencies():
    lo, hi = default_band_hz(DISC, 8, 0, "mindlin")
    assert lo == 0.0 and hi == pytest.approx(1.1 * mindlin_mode(DISC, 8).frequency_hz, rel=1e-9)


def test_correction_estimate_and_note():
    """The worst 1 - f_M / f_K of the Bessel modes in the band (28 mm disc: n = 7 at 25 %, docs/thick_plates.md)."""
    c, n, m = mindlin_correction(DISC, (4000.0, 15000.0))
    assert (n, m) == (7, 0)
    assert c == pytest.approx(1 - mindlin_mode(DISC, 7).frequency_hz / analytic_mode(DISC, 7).frequency_hz, rel=1e-9)
    assert c == pytest.approx(0.2533, abs=5e-4)
    note = plate_theory_note(DISC, (4000.0, 15000.0), "kirchhoff")
    assert note is not None and "\n" not in note and "25 %" in note and "n = 7, m = 0" in note
    assert plate_theory_note(DISC, (4000.0, 15000.0), "mindlin") is None
    # a 3 mm disc, low band: the correction is below 2 % -> no note
    thin = DISC.with_(thickness=0.003)
    c_thin, *_ = mindlin_correction(thin, (0.0, 3000.0))
    assert 0 < c_thin < CORRECTION_NOTE
    assert plate_theory_note(thin, (0.0, 3000.0), "kirchhoff") is None
    assert mindlin_correction(DISC, (1e6, 2e6)) == (0.0, -1, -1)
