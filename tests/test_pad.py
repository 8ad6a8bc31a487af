"""The pad as a rigid body, the friction-velocity slope and the pressure profile (oracle tests)."""

import math

import numpy as np
import pytest

from discsqueal.errors import ParameterError
from discsqueal.floquet.monodromy import monodromy
from discsqueal.floquet.result import floquet_analysis
from discsqueal.floquet.settings import FloquetSettings
from discsqueal.floquet.spectrum import floquet_spectrum
from discsqueal.parameters import Contact, Pad, seo_kang_2025
from discsqueal.reduced.contact import sector_quadrature
from discsqueal.reduced.doublet import angular_matrices, doublet_reduced_model
from discsqueal.reduced.model import build_reduced_model, periodic_system
from discsqueal.reduced.modes import analytic_mode_set
from discsqueal.reduced.pad import PAD_LABELS, pad_geometry, pad_matrices
from discsqueal.reduced.pressure import pressure_profile, weighted_quadrature
from discsqueal.reduced.readings import DERIVED

SYSTEM = seo_kang_2025()
FS = FloquetSettings(steps=720)


def series(mech, name, t):
    """Evaluate a MechanismTerms Fourier series at times t (revolution harmonics)."""
    ph = np.outer(t, mech.harmonics * SYSTEM.operation.speed)
    return np.einsum("hij,th->tij", mech.cos[name], np.cos(ph)) + np.einsum("hij,th->tij", mech.sin[name], np.sin(ph))


def radial(mode, f, n_r=64):
    c = SYSTEM.contact
    x, w = np.polynomial.legendre.leggauss(n_r)
    r = 0.5 * (c.outer_radius - c.inner_radius) * x + 0.5 * (c.outer_radius + c.inner_radius)
    return float(np.sum(0.5 * (c.outer_radius - c.inner_radius) * w * f(r, mode.radial(r))))


# ----------------------------------------------------------------------------- (a) the pad

def test_pad_coupling_integrals_equal_closed_forms():
    n = 5
    model = doublet_reduced_model(SYSTEM.with_(pad=Pad(mass=0.5, stiffness=1e8)), n)
    mech, md, c = model.mechanisms, model.shapes.modes[0], SYSTEM.contact
    t = np.random.default_rng(1).uniform(0, 2 * math.pi / SYSTEM.operation.speed, 11)
    a, Om = 0.5 * c.angle, SYSTEM.operation.speed
    I1 = radial(md, lambda r, R: R * r)
    Np = series(mech, "Np", t)
    assert np.allclose(Np[:, 0, 0], 4 * I1 * math.sin(n * a) * np.cos(n * Om * t) / n, rtol=0, atol=1e-12 * abs(I1))
    assert np.allclose(Np[:, 1, 0], -4 * I1 * math.sin(n * a) * np.sin(n * Om * t) / n, rtol=0, atol=1e-12 * abs(I1))
    g = pad_geometry(c)
    assert np.allclose(mech.S, np.diag([g.area, g.area * g.x2, g.area * g.y2]), rtol=1e-12, atol=1e-14 * g.area)
    # closed-form sector moments against brute-force quadrature
    q = sector_quadrature(c, 40, 80)
    R, T = np.meshgrid(q.r, q.theta, indexing="ij")
    yc = (q.weights * R * np.cos(T)).sum() / q.area
    assert g.area == pytest.approx(q.area, rel=1e-13)
    assert g.centroid_radius == pytest.approx(yc, rel=1e-13)
    assert g.x2 == pytest.approx((q.weights * (R * np.sin(T)) ** 2).sum() / q.area, rel=1e-12)
    assert g.y2 == pytest.approx((q.weights * (R * np.cos(T) - yc) ** 2).sum() / q.area, rel=1e-12)


def test_conservative_pad_coupling_is_symmetric():
    """mu = 0: disc, layer and pads are conservative, so K(t) of the scaled coordinates is symmetric."""
    shapes = analytic_mode_set(SYSTEM.disc, [(0, 0), (1, 0), (5, 0)])
    pad = Pad(mass=0.3, stiffness=5e7, pitch_inertia=2e-4, roll_inertia=1e-4)
    model = build_reduced_model(shapes, SYSTEM.contact, 3.0, SYSTEM.disc.thickness, max_order=5, pad=pad)
    ps = periodic_system(model, friction=0.0)
    assert ps.n_modes == 5 + 3 and ps.labels[-3:] == PAD_LABELS
    K = ps.K(np.linspace(0, 2, 7))
    assert np.abs(K - np.swapaxes(K, -1, -2)).max() <= 1e-12 * np.abs(K).max()
    # with friction the follower force breaks the symmetry, in the disc-pad block too
    K = periodic_system(model, friction=0.5).K(np.array([0.3]))[0]
    assert np.abs(K[:5, 5:] - K[5:, :5].T).max() > 1e-3 * np.abs(K[5:, :5]).max()


@pytest.mark.parametrize("n", [4, 5])
def test_stiff_mount_gives_the_grounded_pad(n):
    """Mount stiffness -> infinity: today's exponent, the difference falling as 1 / k_m."""
    e0 = floquet_analysis(periodic_system(doublet_reduced_model(SYSTEM, n)), FS).floquet_exponent
    diff = []
    for k in (1e11, 1e12, 1e13):
        pad = Pad(mass=0.5, stiffness=k, damping_ratio=0.0)
        e = floquet_analysis(periodic_system(doublet_reduced_model(SYSTEM.with_(pad=pad), n)), FS).floquet_exponent
        diff.append(e - e0)
    assert abs(diff[-1]) < 2e-3 * abs(e0)
    assert 7 < diff[0] / diff[1] < 13 and 7 < diff[1] / diff[2] < 13


def test_pad_modes_at_their_analytic_frequencies_when_the_contact_is_soft():
    """k_c -> 0: three Floquet modes with exponents -zeta w + i w_d (mod Omega), w = sqrt(k/m) of each pad DOF."""
    sys = seo_kang_2025(stiffness=1.0)
    pad = Pad(mass=0.4, stiffness=2e8, damping_ratio=1e-4, pitch_inertia=3e-4, roll_inertia=1e-4,
              pitch_stiffness=2e5, roll_stiffness=4e4)
    model = doublet_reduced_model(sys.with_(pad=pad), 5)
    w = np.sqrt(np.array([2e8 / 0.4, 2e5 / 3e-4, 4e4 / 1e-4]))
    assert np.allclose(pad_matrices(pad, sys.contact).frequencies, w, rtol=1e-14)
    ps = periodic_system(model)
    lam = floquet_spectrum(ps, FloquetSettings(steps=720, spectrum="full")).exponents
    mono = monodromy(ps, FloquetSettings(steps=720, over="revolution"))
    mult = np.linalg.eigvals(mono.matrix)
    T = 2 * math.pi / sys.operation.speed
    for wi in w:
        re = lam.real[np.argmin(np.abs(lam.real + 1e-4 * wi))]
        assert re == pytest.approx(-1e-4 * wi, rel=1e-6)
        # the frequency, known modulo Omega: the phase of the multiplier over one revolution
        wd = wi * math.sqrt(1 - 1e-8)
        assert np.min(np.abs(np.exp(1j * wd * T) - mult / np.abs(mult))) < 1e-6


def test_pad_validation_names_the_parameter():
    with pytest.raises(ParameterError, match="pad.mass"):
        Pad(mass=0.0, stiffness=1e8)
    with pytest.raises(ParameterError, match="pad.damping_ratio"):
        Pad(mass=1.0, stiffness=1e8, damping_ratio=2.0)
    shapes = analytic_mode_set(SYSTEM.disc, [(5, 0)])
    model = build_reduced_model(shapes, SYSTEM.contact, 3.0, 0.028, max_order=5)
    with pytest.raises(ParameterError, match="pad"):
        model.with_pad(Pad(mass=1.0, stiffness=1e8))
    with pytest.raises(ParameterError, match="friction_velocity_slope"):
        periodic_system(model, friction_velocity_slope=-0.1)


# ----------------------------------------------------------------------------- (b) dmu/dv

def test_friction_velocity_integral_equals_closed_form():
    n = 4
    sysm = SYSTEM.with_contact(friction_velocity_slope=-0.02)
    model = doublet_reduced_model(sysm, n)
    md, h = model.shapes.modes[0], SYSTEM.disc.thickness
    X = 0.5 * h * h * radial(md, lambda r, R: R * R / r)
    t = np.random.default_rng(2).uniform(0, 2, 9)
    S1, _ = angular_matrices(n, SYSTEM.contact.angle, SYSTEM.operation.speed, t)
    cc, cs, ss = S1[:, 0, 0], S1[:, 0, 1], S1[:, 1, 1]
    ref = n * n * X * np.stack([np.stack([ss, -cs], -1), np.stack([-cs, cc], -1)], -2)
    got = series(model.mechanisms, "Dv", t)
    assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()
    # it enters the damping as mu' p_o Dv, nothing else changes
    base = periodic_system(doublet_reduced_model(SYSTEM, n))
    ps = periodic_system(model)
    assert np.allclose(ps.C(t) - base.C(t), -0.02 * SYSTEM.contact.pre_stress * ref, rtol=1e-12, atol=0)
    assert np.array_equal(ps.K(t), base.K(t))


@pytest.mark.parametrize("slope", [-0.05, 0.05])
def test_friction_velocity_slope_closed_form_limit(slope):
    """k_c = 0, mu = 0, equal frequencies: C = mu' p_o Dv(t), whose mean is mu' p_o n^2 X theta_c/2 I.

    Exact (Liouville): the four exponents sum to -tr C = -mu' p_o n^2 X theta_c; averaging: each is a quarter,
    to O(c / omega).  A negative slope destabilises.
    """
    n = 5
    sysm = seo_kang_2025(stiffness=0.0, friction=0.0, friction_velocity_slope=slope)
    model = doublet_reduced_model(sysm, n)
    md, h = model.shapes.modes[0], SYSTEM.disc.thickness
    X = 0.5 * h * h * radial(md, lambda r, R: R * R / r)
    sigma = -slope * SYSTEM.contact.pre_stress * n * n * X * SYSTEM.contact.angle / 4
    ps = periodic_system(model, readings=DERIVED)
    assert float(ps.mean_trace()) == pytest.approx(4 * sigma, rel=1e-12)  # four exponents -c/2 +- i w
    lam = floquet_spectrum(ps, FloquetSettings(steps=720, spectrum="full")).exponents.real
    assert lam.max() == pytest.approx(sigma, rel=1e-4)
    assert lam.min() == pytest.approx(sigma, rel=1e-4)
    assert (lam.max() > 0) == (slope < 0)


# ----------------------------------------------------------------------------- (d) pressure profile

def test_uniform_profile_is_today():
    c = SYSTEM.contact
    q = sector_quadrature(c)
    assert weighted_quadrature(q, c) is q
    assert np.allclose(pressure_profile(c, q), 1.0, rtol=0, atol=1e-15)


@pytest.mark.parametrize("st,sr", [(0.6, 0.0), (-0.5, 0.3), (0.0, 1.0)])
def test_profile_preserves_the_mean_and_weights_the_contact(st, sr):
    c = SYSTEM.contact.with_(pressure_tangential_slope=st, pressure_radial_slope=sr)
    q = sector_quadrature(c)
    g = pressure_profile(c, q)
    assert (q.weights * g).sum() == pytest.approx(q.area, rel=1e-14)
    assert g.min() >= -1e-14
    # leading edge (theta < 0: the material enters there) carries 1 - st before normalisation
    if sr == 0:
        lead, trail = g[:, 0].mean(), g[:, -1].mean()
        assert (trail > lead) == (st > 0)
    # mean contact stiffness of the doublet: 2 int R^2 g r dr dtheta (the tangential slope averages out)
    n = 5
    sysm = SYSTEM.with_(contact=c)
    model = doublet_reduced_model(sysm, n)
    md = model.shapes.modes[0]
    a = c.outer_radius - c.inner_radius

    def gr(r):
        return 1 + sr * (2 * r - c.inner_radius - c.outer_radius) / a

    mean_g = radial(md, lambda r, R: gr(r) * r) / radial(md, lambda r, R: r)
    ref = 2 * c.angle * radial(md, lambda r, R: R * R * gr(r) * r) / mean_g
    h0 = int(np.flatnonzero(model.terms.harmonics == 0)[0])
    assert np.trace(model.terms.cos["N"][h0]) == pytest.approx(ref, rel=1e-10)


def test_profile_range_is_checked():
    with pytest.raises(ParameterError, match="pressure_radial_slope"):
        SYSTEM.contact.with_(pressure_tangential_slope=0.7, pressure_radial_slope=0.5)
    with pytest.raises(ParameterError, match="pressure_tangential_slope"):
        SYSTEM.contact.with_(pressure_tangential_slope=1.5)
    assert isinstance(SYSTEM.contact.with_(pressure_tangential_slope=1.0), Contact)


def test_verdict_kernels_accept_pad_coordinates():
    """The pad's coordinates form a group of their own; the heard frequency uses the disc coordinates."""
    from discsqueal.analysis.verdict import fixed_frame_frequency
    from discsqueal.floquet.participation import participation

    sysm = SYSTEM.with_(pad=Pad(mass=0.5, stiffness=1e8))
    model = doublet_reduced_model(sysm, 4)
    assert model.labels[-3:] == PAD_LABELS and model.n_modes == 2
    ps = periodic_system(model)
    groups = {"n=4,m=0": [0, 1], "pad": [2, 3, 4]}
    part = participation(ps, groups, settings=FS.with_(over="revolution"))
    j = int(np.argmax(part.exponents.real))
    assert part.dominant_group[j] == "n=4,m=0" and part.exponents.real[j] > 0
    f = fixed_frame_frequency(ps, model, FS, part.vectors[:, j], part.exponents[j], 0.12, 0.0,
                              frozen_frequency=float(np.sqrt(ps.K_cos[0, 0, 0])))
    assert f == pytest.approx(model.omegas[0] / (2 * math.pi), rel=0.05)
