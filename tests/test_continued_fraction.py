"""Oracle tests of the continued-fraction kernel of Hill's method (discsqueal.floquet.continued_fraction) and of
the sampling helpers it made the cost of (hill._transform, hill._dft, reduced.periodic.state_matrix_from)."""

import math

import numpy as np
import pytest

from discsqueal import seo_kang_2025
from discsqueal.floquet import continued_fraction as cf
from discsqueal.floquet import hill as hill_module
from discsqueal.floquet.hill import hill_exponents
from discsqueal.reduced.doublet import doublet_system
from discsqueal.reduced.periodic import state_matrix_from
from discsqueal.reduced.readings import PAPER

pytestmark = pytest.mark.skipif(not cf.AVAILABLE, reason="the continued fraction is a compiled (numba) kernel")

SYSTEM = seo_kang_2025()
SPLITS = np.linspace(0.0, 1.0, 6)
FRICTIONS = np.linspace(0.0, 1.0, 5)


def _grid(n):
    return doublet_system(SYSTEM, n, SPLITS[None, :], readings=PAPER, friction=FRICTIONS[:, None])


def _without_fraction(monkeypatch, f):
    with monkeypatch.context() as mp:
        mp.setattr(hill_module, "mcf_coefficients", lambda k, B: None)
        return f()


def _fourier_data(ps):
    cand = hill_module.frame_pairs(ps.labels, ps.n_modes)
    pairs = hill_module.choose_frame(ps, cand)
    k, B, omega, _ = hill_module.active_fourier(ps, pairs)
    return k, B.reshape((-1,) + B.shape[-3:]), omega


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_same_exponents_as_the_shift_invert_kernel(monkeypatch, n):
    """Paper doublets on a split x friction grid (the rotating frame: a constant first block row): the continued
    fraction solves the same truncated Hill problem as the banded shift-invert kernel, so the exponents (same
    copies) and the K versus K + 4 estimates agree to round-off of |lambda| (3e4 rad/s)."""
    ps = _grid(n)
    k, Bf, _ = _fourier_data(ps)
    assert hill_module.mcf_coefficients(k, Bf) is not None  # the kernel applies here
    new = hill_exponents(ps, 12)
    old = _without_fraction(monkeypatch, lambda: hill_exponents(ps, 12))
    both = new.fast & old.fast
    assert np.sum(both) >= 0.9 * both.size
    scale = np.max(np.abs(old.exponents))
    # (undamped entries have real parts 0 to round-off, so their order by real part is arbitrary: by imaginary)
    by_im = lambda h, x: np.take_along_axis(x, np.argsort(h.exponents.imag, axis=-1), axis=-1)  # noqa: E731
    assert np.max(np.abs(by_im(new, new.exponents) - by_im(old, old.exponents))[both]) <= 1e-12 * scale
    assert np.max(np.abs(by_im(new, new.errors) - by_im(old, old.errors))[both]) <= 1e-12 * scale
    # and with the modes (the eigenvector rule): the same exponents and Floquet modes up to a phase
    nv = hill_exponents(ps, 12, vectors=True)
    ov = _without_fraction(monkeypatch, lambda: hill_exponents(ps, 12, vectors=True))
    both = nv.fast & ov.fast
    assert np.max(np.abs(by_im(nv, nv.exponents) - by_im(ov, ov.exponents))[both]) <= 1e-12 * scale
    order = lambda h: np.argsort(h.exponents.imag, axis=-1)[..., None, :]  # noqa: E731
    vn, vo = (np.take_along_axis(h.vectors, order(h), axis=-1) for h in (nv, ov))
    overlap = np.abs(np.sum(np.conj(vn) * vo, axis=-2))
    assert np.min(overlap[both]) == pytest.approx(1.0, abs=1e-8)


def test_root_is_an_eigenvalue_of_the_truncated_hill_matrix():
    """Oracle: every exponent the kernel returns makes the dense Hill matrix H - lambda I singular (smallest
    singular value at round-off of the matrix scale), its harmonic centroid is in (-1/2, 1/2], and the mode is
    the sum over the harmonics of the null vector."""
    ps = doublet_system(SYSTEM, 3, 0.4, readings=PAPER, friction=0.5)
    k, Bf, omega = _fourier_data(ps)
    K = 12
    C = cf.coefficients(k, Bf)
    mu = np.linalg.eigvals(Bf[:, int(np.flatnonzero(k == 0)[0])])
    sig = mu[:, mu[0].imag > 0]
    scale = hill_module._matrix_scale(Bf, K, omega)
    lam, vec, status, iters, _ = cf.mcf(C, K, omega, sig, np.array([-1]), np.array([0]), np.zeros(1), scale,
                                        1e-12, 20, 4, 1e-9, vectors=True)
    assert np.all(status == 0) and np.all(iters <= 20)
    H = hill_module._hill_matrix(k, Bf, omega, K)[0]
    nh = 2 * K + 1
    for e in range(lam.shape[1]):
        U, S, Vh = np.linalg.svd(H - lam[0, e] * np.eye(H.shape[0]))
        assert S[-1] <= 1e-12 * scale[0]
        x = np.conj(Vh[-1]).reshape(nh, 4)
        w = np.sum(np.abs(x) ** 2, axis=-1)
        cen = float(np.arange(-K, K + 1) @ w / np.sum(w))
        assert -0.5 < cen <= 0.5
        x0 = np.sum(x, axis=0)
        x0 /= np.linalg.norm(x0)
        assert abs(np.vdot(x0, vec[0, e])) == pytest.approx(1.0, abs=1e-8)


def test_continuation_does_not_change_the_result():
    """A map row solved as one batch (each entry started from its neighbour's exponents) against every entry
    alone (started from the mean matrix): the same exponents to round-off."""
    ps = doublet_system(SYSTEM, 4, SPLITS, readings=PAPER, friction=0.3)
    hb = hill_exponents(ps, 12)
    pairs = hb.pairs
    for i, s in enumerate(SPLITS):
        h = hill_exponents(doublet_system(SYSTEM, 4, s, readings=PAPER, friction=0.3), 12, frame=pairs)
        assert np.allclose(h.exponents, hb.exponents[i], rtol=1e-13, atol=1e-9)


def test_structure_check():
    """The kernel takes 4-state systems with harmonics 0, +-1 and a constant, invertible first block row; else
    None (and the shift-invert kernel serves)."""
    rng = np.random.default_rng(0)
    B = rng.standard_normal((2, 3, 4, 4)) + 0j
    B[:, [0, 2], :2, :] = 0.0
    k = np.array([-1, 0, 1])
    assert cf.coefficients(k, B) is not None
    Bt = B.copy()
    Bt[:, 2, 0, 0] = 1e-6  # a time-varying first row (the symmetric form in the body frame)
    assert cf.coefficients(k, Bt) is None
    Bs = B.copy()
    Bs[:, 1, :2, 2:] = 0.0  # singular T12
    assert cf.coefficients(k, Bs) is None
    assert cf.coefficients(np.array([-2, 0, 2]), B) is None
    assert cf.coefficients(k, rng.standard_normal((2, 3, 6, 6))) is None
    # the paper's doublets at n >= 5 are in the body frame, symmetric form: their first row varies
    k5, B5, _ = _fourier_data(doublet_system(SYSTEM, 5, 0.5, readings=PAPER, friction=0.3))
    assert hill_module.mcf_coefficients(k5, B5) is None
    assert bool(hill_exponents(doublet_system(SYSTEM, 5, 0.5, readings=PAPER, friction=0.3), 12).fast)


def test_coefficients_reproduce_the_hill_blocks():
    """Q_jl of the coefficients equals the Schur complement of the first block row of the first-order Hill
    blocks: for random lambda, Q(lambda) y1 = 0 exactly when (H - lambda) c = 0 with y2 = G(s) y1."""
    rng = np.random.default_rng(1)
    B = rng.standard_normal((1, 3, 4, 4)) + 1j * rng.standard_normal((1, 3, 4, 4))
    B[:, [0, 2], :2, :] = 0.0
    C = cf.coefficients(np.array([-1, 0, 1]), B)[0].reshape(8, 2, 2)
    P, PT, E, F = C[0], C[1], C[2:5], C[5:8]
    T11, T12 = B[0, 1, :2, :2], B[0, 1, :2, 2:]
    assert np.allclose(P @ T12, np.eye(2)) and np.allclose(PT, P @ T11)
    s, sl = 0.3 + 2.0j, -0.7 + 1.1j
    G = lambda z: P @ (z * np.eye(2) - T11)  # noqa: E731
    for d in (-1, 1):  # off the diagonal: row 2 of harmonic j against y1 of harmonic l = j - d
        direct = B[0, d + 1, 2:, :2] + B[0, d + 1, 2:, 2:] @ G(sl)
        assert np.allclose(E[d + 1] + sl * F[d + 1], direct)
    direct = B[0, 1, 2:, :2] + B[0, 1, 2:, 2:] @ G(s) - s * G(s)
    assert np.allclose(E[1] + s * (F[1] + PT) - s * s * P, direct)


def test_corrupted_kernel_output_is_caught(monkeypatch):
    """The caller's checks apply to the continued fraction's output: a kernel that returns one exponent twice
    with status 0 sends every entry to the shift-invert kernel, with its result."""
    ps = _grid(4)
    ref = _without_fraction(monkeypatch, lambda: hill_exponents(ps, 12))
    real_mcf = cf.mcf

    def duplicating(*args, **kw):
        lam, vec, status, iters, moves = real_mcf(*args, **kw)
        lam[:, 1] = lam[:, 0]
        return lam, vec, status, iters, moves

    monkeypatch.setattr(cf, "mcf", duplicating)
    h = hill_exponents(ps, 12)
    assert np.array_equal(h.exponents, ref.exponents) and np.array_equal(h.fast, ref.fast)


def test_neighbours():
    assert hill_module._neighbours(()) is None and hill_module._neighbours((1,)) is None
    assert hill_module._neighbours((3,)).tolist() == [-1, 0, 1]
    assert hill_module._neighbours((2, 3)).tolist() == [-1, 0, 1, 0, 3, 4]
    assert hill_module._neighbours((2, 1, 2)).tolist() == [-1, 0, 0, 2]


def _rotated(A, t, m, pairs, Omega):
    """P^T A P - P^T dP/dt with the rotation matrices written out."""
    P = np.broadcast_to(np.eye(2 * m), (t.size, 2 * m, 2 * m)).copy()
    D = np.zeros((2 * m, 2 * m))
    for i, j, sn in pairs:
        c, s = np.cos(sn * Omega * t), np.sin(sn * Omega * t)
        for off in (0, m):
            P[:, i + off, i + off], P[:, i + off, j + off] = c, -s
            P[:, j + off, i + off], P[:, j + off, j + off] = s, c
            D[i + off, j + off], D[j + off, i + off] = -sn * Omega, sn * Omega
    return np.swapaxes(P, -1, -2) @ A @ P - D


def test_transform_equals_the_matrix_products():
    """hill._transform (rotations applied to rows and columns) against P^T A P - P^T dP/dt with the matrices:
    one pair in a batch, and two pairs on disjoint coordinates."""
    rng = np.random.default_rng(2)
    Omega = 7.0
    t = np.linspace(0.0, 1.0, 9)
    for shape, m, pairs in (((2,), 3, [(0, 2, 4)]), ((), 4, [(0, 1, 2), (2, 3, -5)])):
        A = rng.standard_normal(shape + (t.size, 2 * m, 2 * m))
        ref = _rotated(A, t, m, pairs, Omega)
        assert np.allclose(hill_module._transform(A, t, m, pairs, Omega), ref, rtol=1e-13, atol=1e-13)


def test_dft_equals_numpy_fft():
    rng = np.random.default_rng(3)
    for N in (9, 10):
        B = rng.standard_normal((3, N, 2, 2))
        assert np.allclose(hill_module._dft(B), np.fft.fft(B, axis=-3) / N, rtol=1e-14, atol=1e-15)
        Bc = B + 1j * rng.standard_normal(B.shape)
        assert np.allclose(hill_module._dft(Bc), np.fft.fft(Bc, axis=-3) / N, rtol=1e-14, atol=1e-15)


def test_state_matrix_small_systems_equal_the_matrix_product():
    """The elementwise C^2 of small systems (m <= 4) against C @ C."""
    rng = np.random.default_rng(4)
    for m in (1, 2, 4):
        K, C = rng.standard_normal((3, 5, m, m)), rng.standard_normal((3, 5, m, m))
        for form, c2 in (("symmetric", 0.25), ("literal", 0.5)):
            A = state_matrix_from(K, C, 2.0, form)
            assert np.allclose(A[..., m:, :m], (c2 * C @ C - K) / 2.0, rtol=1e-14, atol=1e-14)


def test_map_agrees_with_the_shift_invert_path(monkeypatch):
    """The whole converged map (harmonics raised where unresolved) is the same with and without the kernel,
    within the stated error estimates."""
    from discsqueal.analysis.maps import stability_map
    from discsqueal.floquet import FloquetSettings

    args = (SYSTEM, 4, ("split", SPLITS), ("friction", FRICTIONS))
    kw = dict(readings=PAPER, settings=FloquetSettings(method="hill"), error_estimate=True)
    new = stability_map(*args, **kw)
    old = _without_fraction(monkeypatch, lambda: stability_map(*args, **kw))
    x1, x0 = np.asarray(new.exponent), np.asarray(old.exponent)
    tol = np.maximum(np.asarray(new.error), np.asarray(old.error))
    assert np.all(np.abs(x1 - x0) <= tol + 1e-12 * np.abs(x0))
    assert math.isfinite(float(np.max(tol)))
