"""The block shift-invert solver against the legacy ARPACK path, and the inertia count it is sized by."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from discsqueal.fem.eigen import LU_OPTIONS, negative_pivots, shift_invert_modes
from discsqueal.fem.plate import assemble_plate
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings, mesh_disc
from discsqueal.parameters import seo_kang_disc


def test_negative_pivots_count_eigenvalues_below_the_shift():
    rng = np.random.default_rng(3)
    n = 60
    lam = np.sort(rng.uniform(1.0, 100.0, n))
    Qm, _ = np.linalg.qr(rng.standard_normal((n, n)))
    K = sp.csc_matrix(Qm @ np.diag(lam) @ Qm.T)
    M = sp.identity(n, format="csc")
    for sigma in (0.5, 17.3, 55.0, 120.0):
        lu = sla.splu((K - sigma * M).tocsc(), **LU_OPTIONS)
        assert negative_pivots(lu) == int(np.count_nonzero(lam < sigma))


def _plate():
    g = DiscGeometry(seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=3, hole_radius=0.008, pitch_radius=0.11),))
    ps = assemble_plate(mesh_disc(g, MeshSettings(size=0.04, boundary_size=0.008, grading=0.5)))
    return ps.reduced()


def _no_fallback(monkeypatch):
    """The block solver must converge itself: its ARPACK fallback raises."""
    from discsqueal.fem import eigen

    def refuse(*a, **kw):
        raise AssertionError("the block solver fell back to ARPACK")

    monkeypatch.setattr(eigen, "_legacy_modes", refuse)


def test_block_equals_legacy_on_the_same_mesh(monkeypatch):
    K, M = _plate()
    for band_hz in ((0.0, 12000.0), (4000.0, 9000.0)):
        band = tuple(2 * math.pi * f for f in band_hz)
        old = shift_invert_modes(K, M, band=band, method="legacy")
        with monkeypatch.context() as mp:
            _no_fallback(mp)
            new = shift_invert_modes(K, M, band=band)
        assert new.omega.size == old.omega.size > 3
        np.testing.assert_allclose(new.omega, old.omega, rtol=1e-9)
        # the same modes: unit M-norm, and each new vector lies in the span of the old ones of (nearly) equal frequency
        G = old.vectors.T @ (M @ new.vectors)
        np.testing.assert_allclose(np.sum(G**2, axis=0), 1.0, atol=1e-8)
        # exactly the modes below the band top: the inertia of K - w_max^2 M
        lu = sla.splu((K - band[1] ** 2 * M).tocsc(), **LU_OPTIONS)
        below_lo = np.count_nonzero(old.omega < band[0])  # none: the band keeps only omega >= lo
        assert below_lo == 0
        if band_hz[0] == 0.0:
            assert negative_pivots(lu) == new.omega.size
        else:
            assert negative_pivots(lu) > new.omega.size


def test_lowest_modes_block_equals_legacy(monkeypatch):
    K, M = _plate()
    old = shift_invert_modes(K, M, n_modes=10, method="legacy")
    _no_fallback(monkeypatch)
    new = shift_invert_modes(K, M, n_modes=10)
    np.testing.assert_allclose(new.omega, old.omega, rtol=1e-9)


def test_start_block_converges_by_rayleigh_ritz_on_the_pencil(monkeypatch):
    """From a starting block near the modes (the nominal modes of a morphed mesh), the pencil's Rayleigh-Ritz over
    the start and its image serves: the same modes as ARPACK, without the fallback."""
    K, M = _plate()
    band = (0.0, 2 * math.pi * 12000.0)
    old = shift_invert_modes(K, M, band=band, method="legacy")
    rng = np.random.default_rng(5)
    start = old.vectors + 1e-3 * rng.standard_normal(old.vectors.shape) * np.abs(old.vectors).max()
    _no_fallback(monkeypatch)
    new = shift_invert_modes(K, M, band=band, start=start)
    np.testing.assert_allclose(new.omega, old.omega, rtol=1e-9)


def test_band_edges_just_inside_and_outside_a_mode(monkeypatch):
    """The band is solved at its centre: a mode just inside either end (its Ritz value approaching from outside)
    is still found, one just outside is not; the count matches the inertia at the band top (an independent
    count), the frequencies ARPACK's."""
    K, M = _plate()
    ref = shift_invert_modes(K, M, band=(0.0, 2 * math.pi * 16000.0), method="legacy").omega
    gaps = np.diff(ref) / ref[1:]
    apart = np.flatnonzero((gaps[:-1] > 1e-2) & (gaps[1:] > 1e-2)) + 1  # modes 1 % from both neighbours
    j = int(apart[len(apart) // 2])
    assert 3 < j < ref.size - 3
    _no_fallback(monkeypatch)
    for top, found in ((ref[j] * (1 + 1e-9), j + 1), (ref[j] * (1 - 1e-9), j)):
        new = shift_invert_modes(K, M, band=(0.0, top))
        assert new.omega.size == found
        np.testing.assert_allclose(new.omega, ref[:found], rtol=1e-9)
        lu = sla.splu((K - top**2 * M).tocsc(), **LU_OPTIONS)
        assert negative_pivots(lu) == found
    lo = ref[j] * (1 - 1e-9)  # a band from just below a mode: that mode is its first
    new = shift_invert_modes(K, M, band=(lo, 2 * math.pi * 16000.0))
    np.testing.assert_allclose(new.omega, ref[j:], rtol=1e-9)


def test_scaling_and_norm_entry_by_entry_against_sparse_products():
    from discsqueal.fem import eigen

    K, M = _plate()
    Ks, Ms, S = eigen._scaled(K, M)
    for A, B in ((K, Ks), (M, Ms)):
        ref = (S @ A @ S).tocsc()
        assert B.format == "csc"
        assert abs(B - ref).max() <= 1e-15 * abs(ref).max()
        assert eigen._norm1(B) == pytest.approx(float(abs(ref).sum(axis=0).max()), rel=1e-14)
        C = eigen._as_csr(B)
        x = np.random.default_rng(1).standard_normal(B.shape[0])
        np.testing.assert_allclose(C @ x, B @ x, rtol=0, atol=1e-13 * np.abs(B @ x).max())
    assert np.allclose(np.asarray(Ks.diagonal()), 1.0)


def test_grown_symmetric_lu_is_refused():
    """The LDL^T without pivoting of [[d, 1], [1, d]] has the pivot d - 1/d after d: for d = 2e-8 a solve's
    residual is 3.4e-9 of the right-hand side (the earlier check, 1e-8, let it pass; the coarse Mindlin disc's
    grown LU had 7.6e-9).  The check refuses it: the partially pivoted LU (no inertia) solves to round-off."""
    from discsqueal.fem import eigen

    A = sp.csc_matrix(np.array([[2e-8, 1.0, 0.0], [1.0, 2e-8, 0.0], [0.0, 0.0, 2.0]]))
    assert eigen._symmetric_lu(A, 0, rtol=1e-8) is not None  # the growth the looser check missed
    assert eigen._symmetric_lu(A, 0) is None
    lu = eigen._factorise(A, 0)
    b = np.array([1.0, 2.0, 3.0])
    assert np.linalg.norm(A @ lu.solve(b) - b) <= 1e-14 * np.linalg.norm(b)
    assert negative_pivots(lu) is None


def test_band_shift_moves_off_a_grown_lu(monkeypatch):
    """Where the symmetric-mode LU at the band's centre fails its check (a tiny pivot: the coarse Mindlin five-bolt
    disc's 186-mode band, whose solve then stalled), the shift moves by 2 % of the band and keeps its inertia."""
    from discsqueal.fem import eigen

    K, M = _plate()
    band = (0.0, 2 * math.pi * 12000.0)
    old = shift_invert_modes(K, M, band=band, method="legacy")
    real = eigen._symmetric_lu
    tried = []

    def first_fails(A, seed, rtol=eigen.LU_RTOL):  # noqa: ANN001, ANN202
        tried.append(A)
        return None if len(tried) == 1 else real(A, seed, rtol)

    monkeypatch.setattr(eigen, "_symmetric_lu", first_fails)
    _no_fallback(monkeypatch)
    new = shift_invert_modes(K, M, band=band)
    assert len(tried) == 2
    lo2, hi2 = band[0] ** 2, band[1] ** 2
    assert new.sigma == pytest.approx(0.5 * (lo2 + hi2) + 0.02 * (hi2 - lo2), rel=1e-12)
    np.testing.assert_allclose(new.omega, old.omega, rtol=1e-9)


def test_block_solver_gives_up_when_the_backward_error_stalls():
    """An unattainable tolerance: the solver returns None after STALL_CHECKS exact checks without progress
    instead of growing its space to the limit (the caller then falls back)."""
    from discsqueal.fem import eigen

    K, M = _plate()
    Ks, Ms, S = eigen._scaled(K, M)
    hi2 = (2 * math.pi * 12000.0) ** 2
    lu, s = eigen._shifted_lu(Ks, Ms, 0.5 * hi2, hi2, 0)

    class Counting:
        solves = 0

        def solve(self, b):  # noqa: ANN001, ANN202
            Counting.solves += 1
            return lu.solve(b)

    out = eigen._block_krylov(Ks, Ms, Counting(), s, count=None, lowest=None, seed=0, tol=1e-30,
                              below=eigen.negative_pivots(lu), band=(0.0, hi2))
    assert out is None
    converged = Counting.solves
    Counting.solves = 0
    assert eigen._block_krylov(Ks, Ms, Counting(), s, count=None, lowest=None, seed=0,
                               below=eigen.negative_pivots(lu), band=(0.0, hi2)) is not None
    assert converged <= Counting.solves + eigen.STALL_CHECKS + 3


def test_band_without_modes_is_empty(monkeypatch):
    """A band below the first mode: no modes, from the block solver itself (its backward-error bookkeeping of an
    empty Ritz set once raised on the empty maximum)."""
    K, M = _plate()
    _no_fallback(monkeypatch)
    new = shift_invert_modes(K, M, band=(2 * math.pi * 10.0, 2 * math.pi * 20.0))
    assert new.omega.size == 0 and new.vectors.shape == (K.shape[0], 0)


def test_band_counts_match_the_inertia_on_a_mindlin_plate(monkeypatch):
    """Bands from 0 and inside the spectrum of a Mindlin plate (shear modes among the bending ones): the centre
    shift finds exactly the modes that the inertia at the band's two ends counts, at ARPACK's frequencies."""
    from discsqueal.fem import eigen
    from discsqueal.fem.mindlin import assemble_mindlin

    g = DiscGeometry(seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=3, hole_radius=0.008, pitch_radius=0.11),))
    K, M = assemble_mindlin(mesh_disc(g, MeshSettings(size=0.04, boundary_size=0.008, grading=0.5))).reduced()
    Ks, Ms, _ = eigen._scaled(K, M)

    def below(w):  # noqa: ANN001, ANN202 - eigenvalues below w^2, by the inertia
        return 0 if w == 0.0 else negative_pivots(sla.splu((Ks - w**2 * Ms).tocsc(), **LU_OPTIONS))

    bands = [(2 * math.pi * lo, 2 * math.pi * hi) for lo, hi in ((0.0, 9000.0), (0.0, 21000.0), (3000.0, 14000.0),
                                                                    (11000.0, 23000.0))]
    old = [shift_invert_modes(K, M, band=band, method="legacy").omega for band in bands]
    _no_fallback(monkeypatch)
    for band, ref in zip(bands, old):
        new = shift_invert_modes(K, M, band=band)
        assert new.omega.size == below(band[1]) - below(band[0]) > 3
        np.testing.assert_allclose(new.omega, ref, rtol=1e-9)
