"""Reissner-Mindlin FE (Argyris w + P2 shear strain) against the analytic Mindlin modes.

Coarse meshes only.  Numbers in comments were measured on this machine.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from discsqueal.errors import ParameterError
from discsqueal.fem.analytic import analytic_mode
from discsqueal.fem.eigen import solve_modes
from discsqueal.fem.evaluate import nodal_diameters
from discsqueal.fem.identify import identify_modes
from discsqueal.fem.mindlin import assemble_mindlin, mindlin_evaluation, solve_mindlin_modes
from discsqueal.fem.mindlin_analytic import mindlin_frequency_roots, mindlin_mode
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings, PointMass, mesh_disc
from discsqueal.parameters import seo_kang_disc

DISC = seo_kang_disc()
N_MAX = 8


def _coarse(bs: float) -> MeshSettings:
    return MeshSettings(size=0.06, boundary_size=bs, inner_boundary_size=0.3 * bs, grading=1.5)


def per_diameter(modes, vectors) -> np.ndarray:
    nd = nodal_diameters(modes.basis, vectors, 0.13)
    f = modes.frequency_hz
    out = []
    for n in range(N_MAX + 1):
        i = np.flatnonzero(nd == n)
        assert i.size >= (1 if n == 0 else 2), f"n = {n} not found"
        out.append(f[i[0]] if n == 0 else 0.5 * (f[i[0]] + f[i[1]]))
    return np.array(out)


def _mindlin_ref(disc=DISC) -> np.ndarray:
    return np.array([mindlin_frequency_roots(disc, n, 1)[0] for n in range(N_MAX + 1)]) / (2 * math.pi)


@pytest.fixture(scope="module")
def coarse():
    dm = mesh_disc(DiscGeometry(DISC), _coarse(0.008))
    return dm, solve_mindlin_modes(dm, n_modes=26)


def test_matches_analytic_mindlin_and_converges(coarse):
    """Errors against the Bessel-Mindlin values fall as O(h_b^2) with the boundary edge length.

    Measured (n >= 2): max 6.6e-4, 3.1e-4, 1.9e-4 at 12, 8, 6 mm; fitted rate 1.8,
    the polygonal boundary as for Kirchhoff (docs/fe.md).  The default mesh
    (mindlin.DEFAULT_MESH) reaches 8e-5 for every n = 0..8 (benchmarks/bench_thick.py).
    """
    ref = _mindlin_ref()
    errs, hb = [], []
    for bs in (0.012, 0.008, 0.006):
        modes = coarse[1] if bs == 0.008 else solve_mindlin_modes(mesh_disc(DiscGeometry(DISC), _coarse(bs)), n_modes=26)
        err = per_diameter(modes, modes.deflection_vectors) / ref - 1
        assert np.max(np.abs(err)) < 1e-3
        errs.append(np.max(np.abs(err[2:])))
        hb.append(bs)
    rate = np.polyfit(np.log(hb), np.log(errs), 1)[0]
    assert 1.5 < rate < 2.5, rate


def test_unit_mass_and_evaluation_against_analytic(coarse):
    """V^T M V = I; w and theta at points match the analytic n = 0 mode (sign-aligned)."""
    dm, modes = coarse
    ms = assemble_mindlin(dm)
    G = modes.vectors[:, :6].T @ (ms.M @ modes.vectors[:, :6])
    assert np.allclose(G, np.eye(6), atol=1e-9)
    nd = nodal_diameters(modes.basis, modes.deflection_vectors, 0.13)
    i0 = int(np.flatnonzero(nd == 0)[0])
    ex = mindlin_mode(DISC, 0)
    r = np.linspace(0.05, 0.145, 7)
    phi = np.linspace(0.0, 2.0, 7)
    pts = np.array([r * np.cos(phi), r * np.sin(phi)])
    E = mindlin_evaluation(modes, pts)
    w, tx, ty = (Ei @ modes.vectors[:, i0] for Ei in (E.W, E.THETA_X, E.THETA_Y))
    we, txe, tye = ex.cartesian(pts[0], pts[1])
    s = np.sign(w @ we)
    scale = np.max(np.abs(we))
    assert np.max(np.abs(s * w - we)) < 2e-3 * scale
    tscale = np.max(np.hypot(txe, tye))
    assert np.max(np.abs(s * tx - txe)) < 3e-3 * tscale and np.max(np.abs(s * ty - tye)) < 3e-3 * tscale
    assert not np.any(E.extrapolated)


def test_no_shear_locking_in_the_thin_limit():
    """h/b = 0.005: Mindlin FE -> Argyris Kirchhoff on the same mesh (a locking element is far stiffer).

    Measured fM/fK - 1 between -8e-4 and -2e-4 (analytic Mindlin/Kirchhoff:
    -5e-5 .. -1.4e-3; the rest is the unresolved free-edge boundary layer of width ~h).
    CI (gmsh 4.15) measured -2.4e-4, -4.1e-4, -4.4e-4, ... -7.7e-4 for n = 0..8 against
    exact -0.5e-4, -1.8e-4, -4.7e-4, ... -13.5e-4: the coarse mesh does not resolve the
    boundary layer, so the FE gap may exceed the exact one by up to 3e-4 at n = 1.
    """
    thin = DISC.with_(thickness=0.005 * DISC.outer_radius)
    dm = mesh_disc(DiscGeometry(thin), _coarse(0.008))
    fm = per_diameter(m := solve_mindlin_modes(dm, n_modes=26), m.deflection_vectors)
    fk = per_diameter(k := solve_modes(dm, n_modes=26), k.vectors)
    gap = fm / fk - 1
    assert np.all(gap < 1e-5) and np.all(gap > -1.5e-3), gap
    exact = _mindlin_ref(thin) / np.array([analytic_mode(thin, n).frequency_hz for n in range(N_MAX + 1)]) - 1
    assert np.all(gap > exact - 4e-4), (gap, exact)  # between Kirchhoff and exact Mindlin, to the boundary layer


def test_four_holes_split_even_n_only():
    """4 equal holes split only doublets with 2n a multiple of 4 (n = 2, 4), not n = 1, 3."""
    geom = DiscGeometry(DISC, bolt_patterns=(BoltHolePattern(count=4, hole_radius=0.008, pitch_radius=0.09),))
    dm = mesh_disc(geom, _coarse(0.008).with_(hole_boundary_size=0.002))
    table = identify_modes(solve_mindlin_modes(dm, n_modes=14), m_max=1)
    split = {d.n: d.split_percent for d in table.doublets if d.m == 0}
    # measured: n = 2: 0.83 %, n = 4: 0.027 %; n = 1, 3, 5 about 1e-9 % (the mesh floor)
    assert split[2] > 0.1 and split[4] > 0.005
    assert max(split[1], split[3], split[5]) < 1e-6


def test_point_mass_first_order():
    """A small point mass m_p at x_k lowers omega^2 by m_p w(x_k)^2 to first order (unit-mass n = 0 mode)."""
    dm0 = mesh_disc(DiscGeometry(DISC), _coarse(0.012))
    m0 = solve_mindlin_modes(dm0, n_modes=3)
    nd = nodal_diameters(m0.basis, m0.deflection_vectors, 0.13)
    i0 = int(np.flatnonzero(nd == 0)[0])
    x = np.array([[0.12], [0.0]])
    wk = float((mindlin_evaluation(m0, x).W @ m0.vectors[:, i0])[0])
    mp = 2e-3
    dm1 = mesh_disc(DiscGeometry(DISC, point_masses=(PointMass(x=0.12, y=0.0, mass=mp),)), _coarse(0.012))
    m1 = solve_mindlin_modes(dm1, n_modes=3)
    nd1 = nodal_diameters(m1.basis, m1.deflection_vectors, 0.13)
    om1 = m1.omega[int(np.flatnonzero(nd1 == 0)[0])]
    rel = (om1**2 - m0.omega[i0] ** 2) / m0.omega[i0] ** 2
    assert rel == pytest.approx(-mp * wk**2, rel=0.03)


def test_bad_input(coarse):
    dm, _ = coarse
    with pytest.raises(ParameterError):
        assemble_mindlin(dm, shear_factor=1.5)
    with pytest.raises(ParameterError):
        solve_mindlin_modes(dm, n_modes=3, band_hz=(1.0, 2.0))
    ss = mesh_disc(DiscGeometry(DISC.with_(outer_edge="simply_supported")), _coarse(0.012))
    with pytest.raises(ParameterError):
        assemble_mindlin(ss)
    with pytest.raises(ParameterError):
        mindlin_evaluation(coarse[1], np.zeros((3, 2)))


def test_rotation_derivatives_match_finite_differences(coarse):
    """THETA_*_D* and W_D* are the derivatives of THETA_* and W (central differences, interior points)."""
    _, modes = coarse
    pts = np.array([[0.061, -0.083, 0.1], [0.042, 0.05, -0.071]])
    e = 1e-6
    E0 = mindlin_evaluation(modes, pts)
    V = modes.vectors[:, :5]
    for axis, suffix in ((0, "DX"), (1, "DY")):
        shift = np.zeros((2, 1))
        shift[axis] = e
        Ep, Em = mindlin_evaluation(modes, pts + shift), mindlin_evaluation(modes, pts - shift)
        for field, deriv in (("W", f"W_{suffix}"), ("THETA_X", f"THETA_X_{suffix}"), ("THETA_Y", f"THETA_Y_{suffix}")):
            fd = (getattr(Ep, field) @ V - getattr(Em, field) @ V) / (2 * e)
            exact = getattr(E0, deriv) @ V
            assert np.max(np.abs(fd - exact)) < 1e-5 * np.max(np.abs(exact))


def test_identify_matches_mindlin_shapes(coarse):
    """identify_modes names Mindlin modes against the Mindlin Bessel deflections (MAC ~ 1 for all 26)."""
    _, modes = coarse
    table = identify_modes(modes, m_max=2)
    assert min(md.mac for md in table.modes) > 0.999  # measured > 0.9999
    ref = {(n, m): mindlin_mode(DISC, n, m).frequency_hz for n, m in ((2, 1), (6, 0), (0, 1))}
    for (n, m), f in ref.items():
        d = table.doublet(n, m)
        got = table.modes[0].frequency_hz if d is None else 0.5 * (d.f_low_hz + d.f_high_hz)
        if n == 0:
            got = next(md.frequency_hz for md in table.singlets if (md.n, md.m) == (0, m))
        assert got == pytest.approx(f, rel=1e-3)


def test_thickness_harmonic_splits_only_matching_doublets():
    """h(theta) with cos(6 theta) (D, kappa G h, rho h, rho h^3/12 all vary) splits n = 3 and 6 only."""
    from discsqueal.meshes import ThicknessHarmonic

    geo = DiscGeometry(DISC, thickness_harmonics=(ThicknessHarmonic(order=6, amplitude=0.02),))
    modes = solve_mindlin_modes(mesh_disc(geo, _coarse(0.012)), n_modes=18)
    nd = nodal_diameters(modes.basis, modes.deflection_vectors, 0.13)
    f = modes.frequency_hz
    split = {}
    for n in range(1, 7):
        i = np.flatnonzero(nd == n)[:2]
        split[n] = (f[i[1]] - f[i[0]]) / f[i[0]]
    assert split[3] > 1e-4 and split[6] > 1e-5  # measured 2.9e-3 and 3.1e-4
    assert max(split[n] for n in (1, 2, 4, 5)) < 1e-9  # measured <= 1.5e-12


@pytest.mark.parametrize("theory", ["kirchhoff", "mindlin"])
def test_fe_solves_run_on_one_blas_thread(theory, monkeypatch):
    """Both plate theories run their eigensolver with BLAS pinned to one thread (threadpoolctl) and release it
    after: threaded BLAS on a busy 2-core machine cost 9.9 s CPU for a 6.2 s Mindlin `modes` run."""
    from threadpoolctl import threadpool_info, threadpool_limits

    from discsqueal.fem import eigen, mindlin

    def blas_threads():
        return {d["num_threads"] for d in threadpool_info() if d["user_api"] == "blas"}

    seen = []
    module = mindlin if theory == "mindlin" else eigen
    real = module.shift_invert_modes

    def spy(*a, **kw):
        seen.append(blas_threads())
        return real(*a, **kw)

    monkeypatch.setattr(module, "shift_invert_modes", spy)
    dm = mesh_disc(DiscGeometry(DISC), _coarse(0.01))
    with threadpool_limits(limits=2, user_api="blas"):  # as an unpinned 2-core process (CI may pin the env to 1)
        before = blas_threads()
        (solve_mindlin_modes if theory == "mindlin" else solve_modes)(dm, n_modes=4)
        after = blas_threads()
    assert before == {2} and seen == [{1}] and after == before


def _element_matrices_whole_mesh(bw, bg, D, nu, kGh, rhoh, rhoI):
    """The oracle: the element matrices from the whole mesh's basis tables at once (the earlier assembly)."""
    def gram(a, b, w):
        return np.matmul(np.moveaxis(a, 0, -2), np.moveaxis(b * w, 0, -1))

    T = bw.elem.tables(bw.mapping, bw.X, bw.tind)
    nw, ng, shape = T["value"].shape[0], bg.Nbfun, T["value"].shape[1:]
    gv = np.stack([np.broadcast_to(np.asarray(bg.basis[i][0]), shape) for i in range(ng)])
    gg = np.stack([np.broadcast_to(bg.basis[i][0].grad, (2,) + shape) for i in range(ng)])
    zw, zg = np.zeros((nw,) + shape), np.zeros((ng,) + shape)
    H = T["hess"]
    exx = np.concatenate([H[:, 0, 0], -gg[:, 0], zg])
    eyy = np.concatenate([H[:, 1, 1], zg, -gg[:, 1]])
    exy = np.concatenate([H[:, 0, 1], -0.5 * gg[:, 1], -0.5 * gg[:, 0]])
    tx = np.concatenate([T["grad"][:, 0], -gv, zg])
    ty = np.concatenate([T["grad"][:, 1], zg, -gv])
    sx, sy = np.concatenate([zw, gv, zg]), np.concatenate([zw, zg, gv])
    dx = bw.dx
    cross = gram(exx, eyy, dx * D)
    Ke = gram(exx, exx, dx * D) + gram(eyy, eyy, dx * D) + nu * (cross + np.swapaxes(cross, 1, 2))
    Ke += 2.0 * (1.0 - nu) * gram(exy, exy, dx * D) + gram(sx, sx, dx * kGh) + gram(sy, sy, dx * kGh)
    wv = np.concatenate([T["value"], zg, zg])
    Me = gram(wv, wv, dx * rhoh) + gram(tx, tx, dx * rhoI) + gram(ty, ty, dx * rhoI)
    return Ke, Me


def test_block_element_matrices_equal_the_whole_mesh_tables(coarse):
    """The element matrices summed block by block of triangles (more than one block here) equal those from the
    whole mesh's tables to round-off."""
    from skfem import Basis

    from discsqueal.fem import mindlin

    mesh = coarse[0].mesh
    bw = mindlin.plate_basis(mesh, "argyris", mindlin.INTORDER)
    bg = Basis(mesh, mindlin._LAGRANGE[2](), intorder=mindlin.INTORDER)
    rng = np.random.default_rng(4)
    shape = np.asarray(bw.dx).shape
    D, kGh, rhoh, rhoI = (rng.uniform(0.5, 2.0, shape) for _ in range(4))
    from discsqueal.fem.elements import EVALUATE_BLOCK

    assert mesh.t.shape[1] > EVALUATE_BLOCK
    Ke, Me = mindlin._element_matrices(bw, bg, D, 0.3, kGh, rhoh, rhoI)
    Kr, Mr = _element_matrices_whole_mesh(bw, bg, D, 0.3, kGh, rhoh, rhoI)
    assert np.allclose(Ke, Kr, rtol=0, atol=1e-12 * np.abs(Kr).max())
    assert np.allclose(Me, Mr, rtol=0, atol=1e-12 * np.abs(Mr).max())
