"""Mode identification: (n, m), purity, MAC, doublet pairing and orientation."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from discsqueal.fem.analytic import analytic_modes, analytic_mode
from discsqueal.fem.eigen import solve_modes
from discsqueal.fem.identify import (
    ModeId,
    _pair,
    best_rotated_mac,
    identify_modes,
    orientation_deg,
    polar_samples,
)
from discsqueal.fem.perturbation import estimate_split
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings, mesh_disc
from discsqueal.parameters import seo_kang_disc

DISC = seo_kang_disc()
COARSE = MeshSettings(size=0.025, boundary_size=0.005, hole_boundary_size=0.002, grading=0.5,
                      axisymmetric_sectors=12)


@functools.lru_cache(maxsize=None)
def solved(offset: float | None):
    """FE modes (and table) of the plain disc (None) or a 4-hole pattern at angle ``offset`` (rad)."""
    pats = () if offset is None else (BoltHolePattern(4, 0.009, 0.110, offset=offset),)
    fm = solve_modes(mesh_disc(DiscGeometry(DISC, bolt_patterns=pats), COARSE), n_modes=20)
    return fm, identify_modes(fm)


# ------------------------------------------------------------------ synthetic (no FE)
def _grid(n_r=12, n_t=64):
    x, w = np.polynomial.legendre.leggauss(n_r)
    a, b = DISC.inner_radius, DISC.outer_radius
    r = 0.5 * (b - a) * x + 0.5 * (b + a)
    th = 2 * math.pi * np.arange(n_t) / n_t
    W = (0.5 * (b - a) * w * r)[:, None] * np.full((n_r, n_t), 2 * math.pi / n_t)
    return r, th, W


@pytest.mark.parametrize("n, psi_deg", [(1, 0.0), (2, 17.0), (3, 59.9), (5, 5.0), (4, 44.0)])
def test_best_rotated_mac_and_orientation(n, psi_deg):
    r, th, W = _grid()
    mode = analytic_mode(DISC, n)
    R = mode.radial(r)[:, None]
    psi = math.radians(psi_deg)
    for sign in (1.0, -1.0):
        w = sign * 3.0 * R * np.cos(n * (th[None, :] - psi))
        phi = np.stack([R * np.cos(n * th)[None, :], R * np.sin(n * th)[None, :]], axis=-1)
        mac, x = best_rotated_mac(w, phi, W)
        assert mac == pytest.approx(1.0, abs=1e-12)
        assert orientation_deg(n, x) == pytest.approx(psi_deg % (180.0 / n), abs=1e-9)
    # a different radial shape lowers the MAC below 1
    w = R * (r[:, None] / r[-1]) ** 2 * np.cos(n * th)[None, :]
    assert best_rotated_mac(w, phi, W)[0] < 0.999


def test_orientation_range():
    for n in (1, 2, 3, 7):
        for ang in np.linspace(-7.0, 7.0, 41):
            psi = orientation_deg(n, np.array([math.cos(ang), math.sin(ang)]))
            assert 0.0 <= psi < 180.0 / n


def _ids(freqs, n=2, m=0):
    return [ModeId(index=i, n=n, m=m, frequency_hz=f, purity=1.0, mac=1.0) for i, f in enumerate(freqs)]


def test_pairing_closest_and_degenerate():
    ids = _ids([100.0, 130.0, 130.5])  # three modes of one (n, m): the close two pair, one singlet
    coeffs = {i: np.array([1.0, 0.0]) for i in range(3)}
    doublets, paired = _pair(ids, coeffs, floor=1e-5)
    assert len(doublets) == 1 and paired == {1, 2}
    d = doublets[0]
    assert (d.low, d.high) == (1, 2) and d.split_percent == pytest.approx(0.5 / 130.0 * 100)
    assert d.orientation_deg == 0.0
    doublets, _ = _pair(_ids([100.0, 100.0 * (1 + 1e-10)]), coeffs, floor=1e-5)
    assert math.isnan(doublets[0].orientation_deg)  # below the floor: arbitrary basis of a degenerate pair


def test_hole_samples_have_zero_weight():
    fm, _ = solved(0.1)
    s = polar_samples(fm.basis, fm.geometry)
    R, T = np.meshgrid(s.r, s.theta, indexing="ij")
    X, Y = R * np.cos(T), R * np.sin(T)
    for h in fm.geometry.all_holes():
        inside = np.hypot(X - h.x, Y - h.y) < h.radius
        assert inside.any() and np.all(s.weight[inside] == 0.0)
        rows = np.nonzero(inside.ravel())[0]
        assert s.E[rows].nnz == 0


# ------------------------------------------------------------------ FE
def test_plain_disc_matches_bessel_order():
    fm, table = solved(None)
    expected = []
    for md in analytic_modes(DISC, n_max=8, m_max=2):
        expected += [(md.n, md.m)] * (1 if md.n == 0 else 2)
    got = [(md.n, md.m) for md in table.modes]
    assert got == expected[: len(got)]
    for md in table.modes:
        assert md.mac > 0.99 and md.purity > 0.95
        f_exact = analytic_mode(DISC, md.n, md.m).frequency_hz
        assert md.frequency_hz == pytest.approx(f_exact, rel=2e-3)
    for d in table.doublets:  # 12-sector mesh: every n <= 5 doublet degenerate to round-off
        if d.n <= 5:
            assert d.split_percent < 1e-7 and math.isnan(d.orientation_deg)
    assert {md.index for md in table.singlets} == {md.index for md in table.modes if md.n == 0}


def test_four_holes_orientation_follows_the_pattern():
    """Rotating the holes by d rotates psi by d (mod 180/n); psi agrees with the perturbation estimate."""
    (fa, ta), (fb, tb) = solved(0.1), solved(0.3)
    for n in (2, 4, 6):
        da, db = ta.doublet(n), tb.doublet(n)
        # the two meshes are not rotations of each other: splits agree to discretisation error
        assert da.split_percent > 1e-3 and db.split_percent == pytest.approx(da.split_percent, rel=1e-3)
        period = 180.0 / n
        miss = (db.orientation_deg - da.orientation_deg - math.degrees(0.2)) % period
        assert min(miss, period - miss) < 0.05, (n, da.orientation_deg, db.orientation_deg)
    est = estimate_split(fb.geometry, 2)
    assert tb.doublet(2).orientation_deg == pytest.approx(est.orientation_deg, abs=0.05)
    assert tb.doublet(2).split_percent == pytest.approx(est.split_percent, rel=0.05)
    for n in (1, 3, 5):
        assert tb.doublet(n).split_percent < 1e-7
