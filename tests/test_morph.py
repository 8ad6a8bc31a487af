"""Morphing the nominal mesh onto a toleranced disc: the geometry is right, and the FE numbers agree with meshing anew
within the stated FE (mesh) error."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from discsqueal.analysis.fe import solve_fe
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings, mesh_disc
from discsqueal.meshes.geometry import PointMass
from discsqueal.meshes.morph import morph_mesh
from discsqueal.parameters import seo_kang_disc

SETTINGS = MeshSettings(size=0.03, boundary_size=0.006)
PATTERN = BoltHolePattern(count=5, hole_radius=0.006, pitch_radius=0.045)
NOMINAL = DiscGeometry(seo_kang_disc(), bolt_patterns=(PATTERN,))
#: as manufactured: holes 0.1-0.2 mm off, radii +-0.05 mm, a 20 g balancing weight (the example tolerance disc)
PERTURBED = DiscGeometry(seo_kang_disc(), bolt_patterns=(replace(
    PATTERN, position_deviations=((1e-4, 0.0), (-5e-5, 0.0035), (0.0, -0.0026), (8e-5, 0.0009), (-1e-4, 0.0)),
    radius_deviations=(2e-5, 0.0, -3e-5, 5e-5, 0.0)),), point_masses=(PointMass(x=-0.024, y=0.138, mass=0.02),))
BAND = (0.0, 7344.0)


@pytest.fixture(scope="module")
def nominal_mesh():
    return mesh_disc(NOMINAL, SETTINGS)


def test_hole_vertices_land_on_the_perturbed_circles(nominal_mesh):
    dm = morph_mesh(nominal_mesh, PERTURBED)
    assert dm is not None and dm.mesh.t.shape == nominal_mesh.mesh.t.shape
    p0, p1 = nominal_mesh.mesh.p, dm.mesh.p
    for i, h in enumerate(PERTURBED.all_holes()):
        v = np.unique(dm.mesh.facets[:, dm.mesh.boundaries[f"hole_{i}"]])
        r = np.hypot(p1[0, v] - h.x, p1[1, v] - h.y)
        np.testing.assert_allclose(r, dm.boundary_radii[f"hole_{i}"], rtol=1e-12)
        rho0 = nominal_mesh.boundary_radii[f"hole_{i}"]
        assert dm.boundary_radii[f"hole_{i}"] == pytest.approx(rho0 * h.radius / NOMINAL.all_holes()[i].radius, rel=1e-14)
    # the hub and the rim do not move
    for name in ("inner", "outer"):
        v = np.unique(dm.mesh.facets[:, dm.mesh.boundaries[name]])
        np.testing.assert_array_equal(p1[:, v], p0[:, v])
    assert np.max(np.hypot(*(p1 - p0))) < 3e-4


def test_refused_when_it_does_not_apply(nominal_mesh):
    other_disc = replace(NOMINAL, disc=replace(NOMINAL.disc, outer_radius=0.151))
    assert morph_mesh(nominal_mesh, other_disc) is None
    fewer = DiscGeometry(seo_kang_disc(), bolt_patterns=(replace(PATTERN, count=4),))
    assert morph_mesh(nominal_mesh, fewer) is None
    far = DiscGeometry(seo_kang_disc(), bolt_patterns=(replace(PATTERN, position_deviations=((0.003, 0.0),) + ((0.0, 0.0),) * 4),))
    assert morph_mesh(nominal_mesh, far) is None  # 3 mm: more than a quarter of the 4.5 mm influence length


def test_morphed_solve_agrees_with_meshing_anew_within_the_mesh_error():
    nominal = solve_fe(NOMINAL, mesh_settings=SETTINGS, band_hz=BAND)
    full = solve_fe(PERTURBED, mesh_settings=SETTINGS, band_hz=BAND)
    morphed = solve_fe(PERTURBED, mesh_settings=SETTINGS, band_hz=BAND, nominal=nominal)
    assert morphed.timings.get("morphed") == 1 and "morphed" not in full.timings
    assert morphed.fe_modes.ndofs == nominal.fe_modes.ndofs != full.fe_modes.ndofs
    err = full.mesh_errors()
    assert morphed.fe_modes.n_modes == full.fe_modes.n_modes
    checked = 0
    for d in full.table.doublets:
        dm = morphed.table.doublet(d.n, d.m)
        assert dm is not None
        ef, es = err.of_doublet(full.table, d.n, d.m)
        assert abs(dm.f_low_hz - d.f_low_hz) <= ef
        assert abs(dm.split_percent - d.split_percent) <= max(es, 0.02 * d.split_percent)
        checked += 1
    assert checked >= 5
    # the nominal solve does not move when the geometry is the nominal one: identical to it
    same = solve_fe(NOMINAL, mesh_settings=SETTINGS, band_hz=BAND, nominal=nominal)
    np.testing.assert_allclose(same.fe_modes.omega, nominal.fe_modes.omega, rtol=1e-10)
