"""3-D P2-tetrahedra elasticity against closed forms; the extruded disc mesh."""

from __future__ import annotations

import math

import numpy as np
import pytest
from skfem import MeshTet

from discsqueal.errors import ParameterError
from discsqueal.fem.solid import observed_rate, richardson, solid_evaluation, solve_solid_modes
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings
from discsqueal.meshes.gmsh_solid import mesh_disc_solid
from discsqueal.parameters import Material, seo_kang_disc

STEEL0 = Material(2.0e11, 7800.0, 0.0)  # nu = 0: the 1-D bar theory is exact
L = 1.0


def _bar(nx: int):
    m = MeshTet.init_tensor(np.linspace(0, L, nx + 1), np.linspace(0, 0.1, 2), np.linspace(0, 0.1, 2))
    return m.with_boundaries({"root": lambda x: x[0] < 1e-12})


def _axial(nx: int) -> float:
    modes = solve_solid_modes(_bar(nx), STEEL0, clamped=("root",), n_modes=8)
    Ux, Uy, Uz = solid_evaluation(modes, np.array([[0.999 * L], [0.05], [0.05]]))
    ax = np.abs(Ux @ modes.vectors)[0] / (np.abs(Uy @ modes.vectors)[0] + np.abs(Uz @ modes.vectors)[0] + 1e-30)
    return float(modes.frequency_hz[int(np.argmax(ax))])


def test_clamped_bar_axial_frequency_converges():
    """Clamped-free bar, nu = 0: f = sqrt(E / rho) / (4 L) exactly; P2 error O(h^4).

    Measured relative errors 1.2e-5, 5.9e-7, 3.5e-8 at 4, 8, 16 elements (rate 4.2).
    """
    exact = math.sqrt(STEEL0.youngs_modulus / STEEL0.density) / (4 * L)
    nxs = np.array([4, 8, 16])
    f = np.array([_axial(nx) for nx in nxs])
    err = np.abs(f / exact - 1)
    assert err[-1] < 1e-6
    rate = -np.polyfit(np.log(nxs), np.log(err), 1)[0]
    assert 3.5 < rate < 4.8, rate
    # the rate seen by three levels and the Richardson estimate of the finest error against the true error
    p = observed_rate(f, L / nxs)
    assert 3.5 < p < 4.8, p
    est = abs(richardson(f[-2:], L / nxs[-2:], p) - f[-1]) / exact
    assert 0.5 < est / err[-1] < 2.0


def test_free_cube_has_six_rigid_modes():
    m = MeshTet.init_tensor(*(np.linspace(0, 1, 3),) * 3)
    modes = solve_solid_modes(m, Material(1e9, 1000.0, 0.3), clamped=(), n_modes=8, sigma=-1e3)
    f = modes.frequency_hz
    assert np.all(f[:6] < 1e-3 * f[6])  # measured: below 1.3e-5 Hz against 294 Hz
    M_ok = modes.vectors.T @ modes.vectors
    assert np.all(np.isfinite(M_ok))


def test_extruded_disc_mesh_is_conforming_and_named():
    geom = DiscGeometry(seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=4, hole_radius=0.006, pitch_radius=0.06),))
    sm = mesh_disc_solid(geom, MeshSettings(size=0.04, boundary_size=0.008), layers=2)
    m = sm.mesh
    x = m.p[:, m.t]
    vol = np.einsum("ij,ij->j", np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0], axis=0), x[:, 3] - x[:, 0]) / 6
    assert np.all(vol > 0)
    d = geom.disc
    exact = (math.pi * (d.outer_radius**2 - d.inner_radius**2) - 4 * math.pi * 0.006**2) * d.thickness
    assert vol.sum() == pytest.approx(exact, rel=5e-3)  # polygonal circles
    # conforming: every boundary facet is an outer surface named once (no hanging interior faces)
    names = ("hub", "rim", "top", "bottom", "holes")
    assert sum(m.boundaries[k].size for k in names) == m.boundary_facets().size
    r_hub = np.hypot(*m.p[:2, m.facets[:, m.boundaries["hub"]]].reshape(2, -1))
    assert np.allclose(r_hub, d.inner_radius, rtol=1e-9)
    with pytest.raises(ParameterError):
        mesh_disc_solid(geom, MeshSettings(order=2), layers=2)


def test_bad_input():
    with pytest.raises(ParameterError):
        solve_solid_modes(_bar(2), STEEL0, clamped=("nope",), n_modes=3)
    with pytest.raises(ParameterError):
        richardson(np.array([1.0, 2.0]), np.array([1.0, 2.0]), 2.0)
    assert math.isnan(observed_rate(np.array([1.0, 2.0, 1.5]), np.array([3.0, 2.0, 1.0])))
