"""Oracle tests of the moving-mode reduced model (design note sections 4-8)."""

import math

import numpy as np
import pytest

from discsqueal.errors import ParameterError
from discsqueal.fem.analytic import analytic_mode
from discsqueal.parameters import seo_kang_2025
from discsqueal.reduced.contact import contact_terms, sector_quadrature
from discsqueal.reduced.doublet import (
    angular_matrices,
    closed_form_matrices,
    doublet_reduced_model,
    doublet_system,
    radial_integrals,
    split_omegas,
)
from discsqueal.reduced.model import build_reduced_model, periodic_system
from discsqueal.reduced.modes import analytic_doublet, analytic_mode_set
from discsqueal.reduced.readings import DERIVED, PAPER, ModelReadings, readings_preset

SYSTEM = seo_kang_2025(friction=0.37)
READINGS = [
    PAPER,
    DERIVED,
    DERIVED.with_(po_stiffness="unit", s2_orientation="transposed", split_on="cos"),
    PAPER.with_(po_stiffness="RR", friction_damping="two_faces"),
    DERIVED.with_(po_stiffness="none", kinematics="fixed_frame"),
]


@pytest.mark.parametrize("n", [1, 2, 4, 5, 6, 7])
@pytest.mark.parametrize("readings", READINGS, ids=lambda r: r.describe().__repr__()[:60])
def test_area_integral_equals_closed_form(n, readings):
    """General quadrature path == Eq. (27) closed forms, contact parts to ~1e-13."""
    model = doublet_reduced_model(SYSTEM, n)
    eps = 0.31
    ps = doublet_system(SYSTEM, n, eps, readings=readings, model=model)
    rng = np.random.default_rng(n)
    t = rng.uniform(0, ps.period, 17)  # off the sampling grid: tests the Fourier series too
    K, C = closed_form_matrices(SYSTEM, model.shapes.modes[0], eps, t, readings)
    om = split_omegas(model.omegas[0], eps, readings.split_on)
    Kc_ref = K - np.diag(om**2)
    Kc = ps.K(t) - np.diag(om**2)
    assert np.abs(Kc - Kc_ref).max() <= 1e-12 * np.abs(Kc_ref).max()
    assert np.abs(ps.C(t) - C).max() <= 1e-12 * np.abs(C).max()


def test_closed_forms_against_exact_angular_integrals():
    """S1, S2 closed forms equal the angular integrals done numerically (S2 = -P^T/n)."""
    n, ang, Om = 5, math.radians(40), 3.0
    t = np.array([0.0, 0.013, 0.31])
    S1, S2 = angular_matrices(n, ang, Om, t)
    x, w = np.polynomial.legendre.leggauss(40)
    th = 0.5 * ang * x
    w = 0.5 * ang * w
    for k, tk in enumerate(t):
        psi = th - Om * tk
        Th = np.array([np.cos(n * psi), np.sin(n * psi)])
        dTh = np.array([-n * np.sin(n * psi), n * np.cos(n * psi)])
        S1n = np.einsum("ix,jx,x->ij", Th, Th, w)
        P = np.einsum("ix,jx,x->ij", Th, dTh, w)
        assert np.allclose(S1[k], S1n, atol=1e-14)
        assert np.allclose(S2[k], -P.T / n, atol=1e-14)


def test_unit_modal_mass_and_inertia_terms():
    n = 4
    shapes = analytic_doublet(SYSTEM.disc, n)
    assert np.allclose(shapes.mass_matrix(), np.eye(2), atol=1e-12)
    W1, W2 = shapes.inertia_integrals()
    # G = -2 Omega W1 = [[0, -2 n Omega], [2 n Omega, 0]];  K_Omega = Omega^2 W2 = -n^2 Omega^2 I
    assert np.allclose(W1, [[0, n], [-n, 0]], atol=1e-12)
    assert np.allclose(W2, -(n**2) * np.eye(2), atol=1e-11)


def test_design_note_scales():
    """The contact-anisotropy scale k_c R_A |sin n theta_c| / (2 n omega^2) is 0.55, 0.19, 0.20 %."""
    c = SYSTEM.contact
    got = []
    for n in (4, 5, 6):
        md = analytic_mode(SYSTEM.disc, n)
        ri = radial_integrals(md, c)
        got.append(100 * c.stiffness * ri.RA * abs(math.sin(n * c.angle)) / (2 * n * md.omega**2))
    assert np.round(got, 2).tolist() == [0.55, 0.19, 0.20]


def test_doublet_period_is_short_period():
    ps = doublet_system(SYSTEM, 6, 0.2)
    assert ps.period_divisor() == 12
    short = ps.with_minimal_period()
    assert short.period == pytest.approx(2 * math.pi / (12 * 3.0))
    t = np.linspace(0, short.period, 9)
    assert np.allclose(short.K(t), ps.K(t), rtol=1e-13, atol=0)


def test_batch_assembly_matches_pointwise():
    model = doublet_reduced_model(SYSTEM, 5)
    eps = np.array([0.0, 0.2, 0.7])[:, None]
    mu = np.array([0.1, 0.5])[None, :]
    ps = doublet_system(SYSTEM, 5, eps, friction=mu, readings=PAPER, model=model)
    assert ps.batch_shape == (3, 2)
    t = np.array([0.1, 0.7])
    for i in range(3):
        for j in range(2):
            one = doublet_system(SYSTEM, 5, float(eps[i, 0]), friction=float(mu[0, j]), readings=PAPER, model=model)
            assert np.allclose(ps[i, j].K(t), one.K(t), rtol=1e-14)
            assert np.allclose(ps[i, j].C(t), one.C(t), rtol=1e-14, atol=1e-15)


def test_n_mode_set_blocks_equal_doublets_and_couple():
    shapes = analytic_mode_set(SYSTEM.disc, [(4, 0), (5, 0), (0, 0)])
    assert shapes.labels[0].startswith("n=4,m=0") and len(shapes.labels) == 5
    model = build_reduced_model(shapes, SYSTEM.contact, 3.0, SYSTEM.disc.thickness)
    ps = periodic_system(model, readings=DERIVED)
    one = doublet_system(SYSTEM, 4, 0.0, readings=DERIVED)
    t = np.array([0.0, 0.05, 0.4])
    assert np.allclose(ps.K(t)[:, :2, :2], one.K(t), rtol=1e-12)
    # different orders couple through the finite contact sector
    assert np.abs(ps.K(t)[:, :2, 2:4]).max() > 1e3
    assert ps.period_divisor() == 1  # n = 4 and n = 5 harmonics 1 and 9... share no common divisor


def test_literal_readings_need_a_doublet():
    shapes = analytic_mode_set(SYSTEM.disc, [(4, 0), (5, 0)])
    model = build_reduced_model(shapes, SYSTEM.contact, 3.0, SYSTEM.disc.thickness)
    with pytest.raises(ParameterError, match="po_stiffness"):
        periodic_system(model, readings=PAPER.with_(po_stiffness="unit"))


def test_readings_validation_and_presets():
    assert readings_preset("paper") is PAPER
    with pytest.raises(ParameterError, match="readings.kinematics"):
        ModelReadings(kinematics="rotating")
    with pytest.raises(ParameterError, match="readings"):
        readings_preset("tuned")


def test_bad_parameters_are_named():
    model = doublet_reduced_model(SYSTEM, 4)
    with pytest.raises(ParameterError, match="contact.friction"):
        periodic_system(model, friction=np.array([0.1, -0.2]))
    with pytest.raises(ParameterError, match="omegas"):
        periodic_system(model, omegas=np.array([1.0, 2.0, 3.0]))
    with pytest.raises(ParameterError, match="n "):
        doublet_reduced_model(SYSTEM, 0)


def test_midpoint_rule_converges_to_gauss():
    """The uniform-midpoint angular rule (polar-grid path) converges to the Gauss result."""
    shapes = analytic_doublet(SYSTEM.disc, 5)
    ref = contact_terms(shapes, sector_quadrature(SYSTEM.contact, 16, 48), 3.0, 0.028, 25)
    errs = []
    for nth in (20, 40, 80):
        q = sector_quadrature(SYSTEM.contact, 16, nth, rule="midpoint")
        ct = contact_terms(shapes, q, 3.0, 0.028, 25)
        errs.append(np.abs(ct.cos["N"] - ref.cos["N"]).max() / np.abs(ref.cos["N"]).max())
    rate = -np.polyfit(np.log([20, 40, 80]), np.log(errs), 1)[0]
    assert rate == pytest.approx(2.0, abs=0.2)


def test_derived_drops_the_fixed_frame_sliding_term():
    """The derived preset's p_o stiffness is the -Omega v part alone (nRC); the fixed-frame -Omega d_theta Phi_r
    part (nRR) changes the critical friction by ~1e-4 only (docs/model.md)."""
    import numpy as np

    from discsqueal import seo_kang_2025
    from discsqueal.analysis.maps import critical_boundary
    from discsqueal.reduced.readings import DERIVED

    assert DERIVED.po_stiffness == "nRC"
    s = seo_kang_2025()
    sp = np.array([0.0, 0.3, 0.6])
    a = critical_boundary(s, 5, sp, readings=DERIVED.with_(po_stiffness="nRR+nRC"), xtol=1e-6).critical
    b = critical_boundary(s, 5, sp, readings=DERIVED, xtol=1e-6).critical
    assert np.all(np.abs(a - b) < 4e-4) and np.all(np.abs(a - b) > 0)


@pytest.mark.parametrize("layout", ["modes-first", "modes-last"])
def test_contact_products_equal_the_einsum(layout):
    """The contact matrices' weighted products (one batched matrix product per sample) against the plain einsum,
    for the analytic fields' layout (mode axis first) and the FE fields' (mode axis innermost), m != m'."""
    from discsqueal.reduced.contact import _weighted_products

    rng = np.random.default_rng(3)
    m, mb, nt, nx, ny = 3, 5, 7, 4, 6
    if layout == "modes-first":
        a, b = rng.standard_normal((m, nt, nx, ny)), rng.standard_normal((mb, nt, nx, ny))
    else:
        a = np.moveaxis(rng.standard_normal((nt, nx, ny, m)), -1, 0)
        b = np.moveaxis(rng.standard_normal((nt, nx, ny, mb)), -1, 0)
    w = rng.random((nx, ny))
    ref = np.einsum("itxy,jtxy,xy->tij", a, b, w)
    got = _weighted_products(a, b, w)
    assert got.shape == (nt, m, mb)
    assert np.allclose(got, ref, rtol=0, atol=1e-13 * np.max(np.abs(ref)))
