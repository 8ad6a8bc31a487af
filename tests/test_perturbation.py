"""First-order perturbation estimate of doublet splits against FE (coarse Argyris meshes).

Paper disc (Seo & Kang 2025, Table 1).  The measured tables are in docs/fe.md;
regenerate them with ``python tests/test_perturbation.py``.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from discsqueal.analysis.splits import compare_doublets, compare_splits
from discsqueal.fem.perturbation import estimate_split, hole_matrices
from discsqueal.fem.analytic import analytic_mode
from discsqueal.meshes import DiscGeometry, Hole, MeshSettings, PointMass, ThicknessHarmonic
from discsqueal.parameters import seo_kang_disc

DISC = seo_kang_disc()
#: Hole-free geometries: 12-sector symmetric meshes (n <= 5 exactly degenerate without imperfections).
SMOOTH = MeshSettings(size=0.02, boundary_size=0.004, grading=0.5, axisymmetric_sectors=12)
MASSES_KG = (0.1, 0.025, 0.00625)
AMPLITUDES = (0.02, 0.01, 0.005)
HOLE_RADII_M = (0.008, 0.004, 0.002)


def hole_settings(g: DiscGeometry) -> MeshSettings:
    """Hole edges of R / 5 (at least 31 segments), unstructured mesh (one hole: no symmetry)."""
    return MeshSettings(size=0.012, boundary_size=0.003, hole_boundary_size=g.holes[0].radius / 5, grading=0.3)


@functools.lru_cache(maxsize=None)
def point_mass_study():
    gs = [DiscGeometry(DISC, point_masses=(PointMass.polar(0.14, 0.5, m),)) for m in MASSES_KG]
    return compare_splits(gs, [m * 1e3 for m in MASSES_KG], 3, label="point mass at r = 140 mm [g], n = 3",
                          settings=SMOOTH)


@functools.lru_cache(maxsize=None)
def thickness_study():
    gs = [DiscGeometry(DISC, thickness_harmonics=(ThicknessHarmonic(6, a, 0.2),)) for a in AMPLITUDES]
    return compare_splits(gs, AMPLITUDES, 3, label="thickness amplitude A (k = 6), n = 3", settings=SMOOTH)


@functools.lru_cache(maxsize=None)
def hole_study():
    gs = [DiscGeometry(DISC, holes=(Hole.polar(0.11, 0.3, r),)) for r in HOLE_RADII_M]
    return compare_doublets(gs, [r * 1e3 for r in HOLE_RADII_M], ((2, 0), (3, 0)),
                            label="hole radius at r = 110 mm [mm]", settings=hole_settings, band_hz=(900.0, 3000.0))


# ------------------------------------------------------------------ analytic checks (fast)
def test_point_mass_closed_form():
    """One mass: dM = m Phi Phi^T has rank one, so eps ~ m R(r0)^2 / 2 * 100 to first order."""
    m, r0 = 1e-3, 0.14
    g = DiscGeometry(DISC, point_masses=(PointMass.polar(r0, 0.5, m),))
    est = estimate_split(g, 3)
    R = float(analytic_mode(DISC, 3).radial(r0))
    assert est.split_percent == pytest.approx(50.0 * m * R**2, rel=1e-3)
    # the lower mode has its antinode at the mass: cos(3 (theta - 0.5))
    assert est.orientation_deg == pytest.approx(math.degrees(0.5), abs=1e-9)


def test_harmonic_selection_first_order():
    for k in (1, 2, 3, 4, 5, 7, 8):
        g = DiscGeometry(DISC, thickness_harmonics=(ThicknessHarmonic(k, 0.01, 0.3),))
        est = estimate_split(g, 3)
        assert est.split_percent < 1e-12 and math.isnan(est.orientation_deg)
    g = DiscGeometry(DISC, thickness_harmonics=(ThicknessHarmonic(6, 0.01, 0.3),))
    assert estimate_split(g, 3).split_percent > 0.1


def test_hole_models_agree_on_mass():
    mode = analytic_mode(DISC, 2)
    h = Hole.polar(0.11, 0.0, 0.001)
    rem, pol = hole_matrices(mode, h), hole_matrices(mode, h, model="polarized")
    np.testing.assert_allclose(rem.dM, pol.dM)
    # mass removed: trace of dM = -rho h int_hole R^2 dA (cos^2 + sin^2 = 1)
    expected = -DISC.mass_per_area * h.area * float(mode.radial(0.11)) ** 2
    assert np.trace(rem.dM) == pytest.approx(expected, rel=5e-4)  # R(r)^2 varies over the hole


# ------------------------------------------------------------------ against FE
def test_point_mass_converges():
    rows = point_mass_study().rows
    diffs = [r.relative_difference for r in rows]
    assert diffs[0] > diffs[1] > diffs[2]
    assert diffs[2] < 0.05
    # first-order error: halving... quartering the mass quarters the difference (roughly)
    assert 3.0 < diffs[0] / diffs[1] < 6.0
    for r in rows:
        assert r.fe_orientation_deg == pytest.approx(r.estimate_orientation_deg, abs=0.05)


def test_thickness_harmonic_2n():
    for r in thickness_study().rows:
        assert r.relative_difference < 0.02
        assert r.fe_orientation_deg == pytest.approx(r.estimate_orientation_deg, abs=0.05)


def test_thickness_harmonic_other_order_no_split():
    """k = 4 on n = 3: no first-order coupling, and no higher-order one either (4 j != 6)."""
    g = DiscGeometry(DISC, thickness_harmonics=(ThicknessHarmonic(4, 0.01, 0.2),))
    row = compare_splits([g], [0.01], 3, settings=SMOOTH).rows[0]
    assert row.removed_percent == 0.0
    assert row.fe_split_percent < 1e-7  # the 12-sector floor is ~1e-9 %


def test_hole_polarized_converges_removed_does_not():
    """Removed energy alone misses the free-edge relaxation, an O(R^2) term of its own."""
    for comp in hole_study():
        pol = [r.polarized_difference for r in comp.rows]
        rem = [r.removed_percent / r.fe_split_percent for r in comp.rows]
        assert pol[0] > pol[1] > pol[2], (comp.n, pol)
        assert pol[2] < 0.05, (comp.n, pol)
        assert all(0.5 < x < 3.5 for x in rem), (comp.n, rem)  # right order of magnitude only
        for r in comp.rows:
            assert r.fe_orientation_deg == pytest.approx(r.estimate_orientation_deg, abs=0.2)
    n3 = hole_study()[1]
    assert n3.rows[-1].removed_percent / n3.rows[-1].fe_split_percent > 2.0  # does not tend to 1


if __name__ == "__main__":  # pragma: no cover - prints the docs/fe.md tables
    for comp in (point_mass_study(), thickness_study(), *hole_study()):
        print(f"\n(n, m) = ({comp.n}, {comp.m})")
        print(comp.as_text())
