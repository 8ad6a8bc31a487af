"""FE modes projected into the reduced model equal the analytic closed forms (hole-free disc)."""

import numpy as np
import pytest

from discsqueal.errors import ParameterError
from discsqueal.fem.eigen import solve_modes
from discsqueal.floquet import FloquetSettings, floquet_analysis
from discsqueal.analysis.maps import critical_boundary
from discsqueal.floquet import ROUNDOFF
from discsqueal.meshes import DiscGeometry, Hole, MeshSettings, mesh_disc
from discsqueal.parameters import seo_kang_2025
from discsqueal.reduced.doublet import doublet_reduced_model, split_omegas
from discsqueal.reduced.fe_projection import align_pair, fe_reduced_model, rotated, tabulate_fe
from discsqueal.reduced.model import build_reduced_model, periodic_system
from discsqueal.reduced.polar import contact_polar_grid, grid_sector_quadrature, tabulate_analytic
from discsqueal.reduced.readings import PAPER

SYSTEM = seo_kang_2025()
N4 = [7, 8]  # modes 7, 8 of the clamped-free paper disc are the n = 4 doublet


@pytest.fixture(scope="module")
def plain_modes():
    dm = mesh_disc(DiscGeometry(disc=SYSTEM.disc), MeshSettings(size=0.015, boundary_size=0.003))
    return solve_modes(dm, n_modes=12)


@pytest.fixture(scope="module")
def aligned_n4(plain_modes):
    m = fe_reduced_model(plain_modes, N4, SYSTEM, max_order=6)
    an = doublet_reduced_model(SYSTEM, 4)
    ref = tabulate_analytic(an.shapes, m.shapes.grid)
    shapes = rotated(m.shapes, align_pair(m.shapes, ref))
    quad = grid_sector_quadrature(SYSTEM.contact, shapes.grid)
    fe = build_reduced_model(shapes, SYSTEM.contact, 3.0, SYSTEM.disc.thickness, n_time=m.terms.n_time, quadrature=quad)
    return fe, an


def test_fe_contact_terms_equal_closed_forms(aligned_n4):
    """All five contact matrices (Fourier coefficients) within 1e-3 of the analytic doublet's.

    Tolerance: the coarse test mesh (15 mm interior, 3 mm boundary edges) has
    frequency errors of ~5e-5 and mode-shape errors of ~2e-4 in these integrals;
    the grid quadrature itself agrees with the Gauss rule to 1e-5.
    """
    fe, an = aligned_n4
    for k in ("N", "F", "D", "P", "V"):
        a, b = fe.terms.cos[k], an.terms.cos[k]
        H = min(a.shape[0], b.shape[0])
        assert np.abs(a[:H] - b[:H]).max() <= 1e-3 * np.abs(b).max(), k
        # nothing at harmonics the analytic doublet does not have
        assert np.abs(a[H:]).max(initial=0.0) <= 1e-3 * np.abs(b).max(), k
    # whole-disc inertia integrals: W1 = [[0, n], [-n, 0]], W2 = -n^2 I
    assert np.allclose(fe.W1, [[0, 4], [-4, 0]], atol=1e-6)
    assert np.allclose(fe.W2, -16 * np.eye(2), rtol=1e-5)


def test_fe_critical_friction_matches_analytic(aligned_n4, plain_modes):
    """Critical mu versus imposed split from FE modes equals the analytic curve (to 1e-3 in mu)."""
    fe, _ = aligned_n4
    splits = np.array([0.0, 0.3, 0.675, 0.9])
    ref = critical_boundary(SYSTEM, 4, splits, readings=PAPER, scan=11, xtol=1e-6).critical
    omega = float(np.mean(plain_modes.omega[N4]))
    thr = ROUNDOFF * omega

    def expo(eps, mu):
        ps = periodic_system(fe, omegas=split_omegas(omega, eps), friction=mu, readings=PAPER)
        return float(floquet_analysis(ps, FloquetSettings(steps=720, over="minimal")).floquet_exponent)

    for e, mc in zip(splits, ref):
        assert expo(e, mc - 1e-3) <= thr
        assert expo(e, mc + 1e-3) > thr


def test_contact_over_a_hole_has_no_contact(plain_modes):
    """Grid points inside a hole carry zero mode values (no contact over a hole)."""
    from dataclasses import replace

    hole = Hole(x=0.12, y=0.0, radius=0.01)
    fake = replace(plain_modes, geometry=DiscGeometry(disc=SYSTEM.disc, holes=(hole,)))
    grid = contact_polar_grid(SYSTEM.contact, 29)
    pv = tabulate_fe(fake, N4, grid)
    R, P = np.meshgrid(grid.r, grid.phi, indexing="ij")
    inside = (R * np.cos(P) - 0.12) ** 2 + (R * np.sin(P)) ** 2 < 0.01**2
    assert inside.sum() > 10
    assert np.all(pv.w[:, inside] == 0) and np.all(pv.drdphi[:, inside] == 0)
    assert np.all(np.abs(pv.w[:, ~inside]).max(axis=1) > 0)


def test_bad_indices(plain_modes):
    grid = contact_polar_grid(SYSTEM.contact, 29)
    with pytest.raises(ParameterError, match="indices"):
        tabulate_fe(plain_modes, [99], grid)


def test_inertia_integrals_by_fields_equal_assembly_and_the_rotation_operator(plain_modes):
    r"""W1, W2 from the batched quadrature-point fields equal the two assembled bilinear forms to round-off; on
    the axisymmetric disc W1 (the rotation :math:`\partial_\theta`) is skew and W2 (:math:`\partial_\theta^2`)
    symmetric, and for unit-mass modes of order n, W2's diagonal is -n^2 (the inertia carries the 1e-5 mesh
    error of the shapes only)."""
    from discsqueal.fem.evaluate import nodal_diameters
    from discsqueal.reduced.fe_projection import fe_inertia_integrals

    idx = list(range(plain_modes.n_modes))
    W1, W2 = fe_inertia_integrals(plain_modes, idx)
    A1, A2 = fe_inertia_integrals(plain_modes, idx, method="assembly")
    assert np.max(np.abs(W1 - A1)) <= 1e-12 * np.max(np.abs(A1))
    assert np.max(np.abs(W2 - A2)) <= 1e-12 * np.max(np.abs(A2))
    # skew / symmetric up to the boundary terms of the polygonal edges (n . e_theta != 0 on the chords): 3e-8
    assert np.max(np.abs(W1 + W1.T)) <= 1e-6 * np.max(np.abs(W1))
    assert np.max(np.abs(W2 - W2.T)) <= 1e-6 * np.max(np.abs(W2))
    n = nodal_diameters(plain_modes.basis, plain_modes.vectors, 0.13)
    assert np.allclose(np.diag(W2), -(n.astype(float) ** 2), rtol=1e-5, atol=1e-5), np.c_[n, np.diag(W2)]


@pytest.mark.parametrize("theory", ["kirchhoff", "mindlin"])
def test_polar_values_gather_equals_fancy_indexing(theory):
    """PolarModeValues.evaluate (a take from a point-by-mode table) returns the tables indexed at the grid radii
    and angles, angles wrapped around the circle, for every field (the Mindlin rotations too), three modes."""
    from discsqueal.reduced.polar import PolarModeValues

    rng = np.random.default_rng(7)
    grid = contact_polar_grid(SYSTEM.contact, 21)
    m, shape = 3, (3, grid.r.size, grid.n_phi)
    fields = {k: rng.standard_normal(shape) for k in ("w", "dr", "dphi", "drdphi")}
    if theory == "mindlin":
        fields.update({k: rng.standard_normal(shape) for k in ("rot_r", "rot_phi", "rot_r_dphi")})
    pv = PolarModeValues(grid=grid, omegas=np.ones(m), labels=("a", "b", "c"), W1=np.zeros((m, m)),
                         W2=np.zeros((m, m)), **fields)
    ir = rng.integers(0, grid.r.size, (5, 4))
    ip = rng.integers(-2 * grid.n_phi, 2 * grid.n_phi, (5, 4))
    v = pv.evaluate(grid.r[ir], grid.phi0 + ip * grid.dphi)
    for k, F in fields.items():
        assert np.array_equal(getattr(v, k), F[:, ir, ip % grid.n_phi]), k
