"""Reduced models from Reissner-Mindlin modes (issue 11, item 4).

The contact integrals use the rotation theta for the in-plane face displacement
(h/2 theta instead of h/2 grad w).  Oracles: the analytic Mindlin doublet
(Bessel solution) for the FE projection, and the Kirchhoff coefficients in the
thin limit.  Numbers in comments were measured on this machine.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from discsqueal.errors import ParameterError
from discsqueal.fem.eigen import solve_modes
from discsqueal.fem.evaluate import nodal_diameters
from discsqueal.fem.mindlin import solve_mindlin_modes
from discsqueal.meshes import DiscGeometry, MeshSettings, mesh_disc
from discsqueal.parameters import seo_kang_2025
from discsqueal.reduced.doublet import doublet_reduced_model
from discsqueal.reduced.fe_projection import align_pair, fe_reduced_model, rotated
from discsqueal.reduced.model import build_reduced_model, periodic_system
from discsqueal.reduced.modes import MindlinModeShapes, mode_set
from discsqueal.reduced.polar import grid_sector_quadrature, tabulate_analytic

SYSTEM = seo_kang_2025()
TERMS = ("N", "F", "D", "P", "V")
COARSE = MeshSettings(size=0.06, boundary_size=0.016, inner_boundary_size=0.0048, grading=1.5)


def thin(h_over_b: float):
    return replace(SYSTEM, disc=SYSTEM.disc.with_(thickness=h_over_b * SYSTEM.disc.outer_radius))


def rel_diff(a, b) -> dict[str, float]:
    """max |a - b| / max |b| per contact term, over all Fourier harmonics (extra harmonics of a count)."""
    out = {}
    for k in TERMS:
        A, B = a.terms.cos[k], b.terms.cos[k]
        H = min(A.shape[0], B.shape[0])
        SA, SB = a.terms.sin[k], b.terms.sin[k]
        d = max(np.abs(A[:H] - B[:H]).max(), np.abs(SA[:H] - SB[:H]).max(), np.abs(A[H:]).max(initial=0.0))
        out[k] = float(d / np.abs(B).max())
    return out


def test_analytic_mindlin_coefficients_tend_to_kirchhoff():
    """Bessel-Mindlin n = 4 doublet: every contact term -> Kirchhoff's as h/b -> 0, at first order.

    N and F converge like h^2; D, P, V (the radial rotation theta_r, which has a
    boundary layer of width ~h at the free edge, inside the pad) like h.
    Measured max relative difference 4.5e-3, 2.5e-3, 1.3e-3 at h/b = 0.01, 0.005, 0.0025.
    """
    hs = np.array([0.01, 0.005, 0.0025])
    worst = []
    for hb in hs:
        s = thin(hb)
        d = rel_diff(doublet_reduced_model(s, 4, plate_theory="mindlin"), doublet_reduced_model(s, 4))
        worst.append(max(d.values()))
    worst = np.array(worst)
    assert worst[-1] < 2e-3, worst
    rates = np.log(worst[:-1] / worst[1:]) / math.log(2.0)
    assert np.all(rates > 0.7), rates
    # the paper's 28 mm disc: the theories differ by 7-23 % (so the limit above is not trivially met)
    d = rel_diff(doublet_reduced_model(SYSTEM, 4, plate_theory="mindlin"), doublet_reduced_model(SYSTEM, 4))
    assert min(d.values()) > 0.05 and max(d.values()) < 0.3, d


def test_mindlin_shapes_carry_rotations_kirchhoff_shapes_do_not():
    """The lever fields: rotations for Mindlin (sin partner of theta_phi is -cos), slopes for Kirchhoff."""
    r, phi = np.array([0.1, 0.12, 0.15]), np.array([0.3, 1.0, 2.0])
    k = mode_set(SYSTEM.disc, [(3, 0)]).evaluate(r, phi)
    assert k.rot_r is None and all(a is b for a, b in zip(k.levers(), (k.dr, k.dphi, k.drdphi)))
    ms = mode_set(SYSTEM.disc, [(3, 0)], "mindlin")
    assert isinstance(ms, MindlinModeShapes) and ms.plate_theory == "mindlin"
    v = ms.evaluate(r, phi)
    md = ms.modes[0]
    W, Tr, Tp = md.radial(r)
    assert np.allclose(v.rot_r[1], Tr * np.sin(3 * phi)) and np.allclose(v.rot_phi[1], -r * Tp * np.cos(3 * phi))
    x, y = r * np.cos(phi), r * np.sin(phi)
    _, tx, ty = md.cartesian(x, y, "sin")  # theta_r = c tx + s ty from the independent Cartesian evaluation
    assert np.allclose(v.rot_r[1], np.cos(phi) * tx + np.sin(phi) * ty, rtol=1e-10, atol=1e-14)
    with pytest.raises(ParameterError, match="plate_theory"):
        mode_set(SYSTEM.disc, [(3, 0)], "timoshenko")


def _doublet(system, theory: str):
    dm = mesh_disc(DiscGeometry(system.disc), COARSE)
    fm = solve_mindlin_modes(dm, n_modes=10) if theory == "mindlin" else solve_modes(dm, n_modes=10)
    nd = nodal_diameters(fm.basis, getattr(fm, "deflection_vectors", fm.vectors), 0.13)
    idx = list(np.flatnonzero(nd == 4)[:2])
    assert len(idx) == 2
    return fm, idx


def _aligned(fm, idx, reference, system):
    """FE n = 4 doublet model, pair rotated onto the analytic cos/sin pair."""
    m = fe_reduced_model(fm, idx, system, max_order=6)
    shapes = rotated(m.shapes, align_pair(m.shapes, tabulate_analytic(reference.shapes, m.shapes.grid)))
    quad = grid_sector_quadrature(system.contact, shapes.grid)
    return build_reduced_model(shapes, system.contact, 3.0, system.disc.thickness, n_time=m.terms.n_time, quadrature=quad)


@pytest.fixture(scope="module")
def paper_disc_models():
    fm, idx = _doublet(SYSTEM, "mindlin")
    an = doublet_reduced_model(SYSTEM, 4, plate_theory="mindlin")
    return fm, idx, _aligned(fm, idx, an, SYSTEM), an


def test_fe_mindlin_projection_matches_analytic_mindlin(paper_disc_models):
    """Plain 28 mm disc, coarse mesh (10k DOFs): FE-Mindlin contact terms = Bessel-Mindlin ones.

    Measured: N 7e-6, F 4e-5, D = P 8.7e-4, V 4.2e-4 (the rotation field is P2-accurate, w Argyris).
    """
    fm, idx, fe, an = paper_disc_models
    assert fe.shapes.plate_theory == "mindlin"
    d = rel_diff(fe, an)
    assert d["N"] < 1e-4 and d["F"] < 2e-4, d
    assert d["D"] < 3e-3 and d["P"] < 3e-3 and d["V"] < 2e-3, d
    # W1 of the translational inertia: below n = 4 by the rotary-inertia share of the modal mass (3.7295)
    assert np.allclose(fe.W1, an.W1, atol=2e-4) and 3.6 < an.W1[0, 1] < 3.8
    assert np.allclose(fm.omega[idx].mean(), an.omegas[0], rtol=2e-4)


def test_fe_mindlin_coefficients_tend_to_fe_kirchhoff():
    """h/b = 0.005, the same coarse mesh: FE-Mindlin and FE-Kirchhoff contact terms within 1e-3 (measured <= 2.2e-4)."""
    s = thin(0.005)
    ref = doublet_reduced_model(s, 4)
    fm, im = _doublet(s, "mindlin")
    fk, ik = _doublet(s, "kirchhoff")
    d = rel_diff(_aligned(fm, im, ref, s), _aligned(fk, ik, ref, s))
    assert max(d.values()) < 1e-3, d


def test_mindlin_model_runs_through_the_periodic_system(paper_disc_models):
    """The Mindlin FE model gives a PeriodicSystem like any other (contact stiffness on the diagonal)."""
    _, _, fe, an = paper_disc_models
    ps = periodic_system(fe)
    pa = periodic_system(an)
    h0 = int(np.flatnonzero(ps.harmonics == 0)[0])
    assert np.allclose(np.diag(ps.K_cos[h0]), np.diag(pa.K_cos[h0]), rtol=1e-3)
