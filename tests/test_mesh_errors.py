"""FE mesh-error estimates (analysis.mesh_errors) against the difference to a finer level.

Coarse settings so that the file runs in seconds (holes get 24 edges at
level 0, 12 on the coarser level: with the 8 edges the default angle leaves
a small hole on the coarser level the split estimate was up to 16x
pessimistic against level 1, docs/fe.md): three levels
``boundary_refinement`` -1, 0, 1 of ``COARSE`` (every circle's edge count
doubled per level, exactly).  The estimate at level 0 (from level -1) is
compared with the actual difference to the finest level, level 1, for every
frequency and every split not at the numerical floor.  Splits at the floor
(below ``SPLIT_FLOOR_PERCENT`` on both levels: forbidden splits of a symmetric
pattern) carry no convergence information: they are checked to be reported
as at the floor with an estimate below the floor, and left out of the ratios.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from discsqueal.analysis.fe import solve_fe
from discsqueal.analysis.mesh_errors import (
    COVERED_ORDER,
    FACTOR,
    RATE,
    SAFETY,
    SPLIT_FLOOR_PERCENT,
    MeshErrors,
    coarser,
    compare_tables,
    mesh_errors,
)
from discsqueal.errors import ParameterError
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings, PointMass
from discsqueal.parameters import seo_kang_disc

COARSE = MeshSettings(size=0.03, boundary_size=0.006, hole_boundary_size=0.004, grading=0.5, boundary_angle=2 * math.pi / 24)
BAND = (0.0, 8000.0)  # n = 0..5 (m = 0) and the lowest m = 1 modes


def _geometries():
    disc = seo_kang_disc()
    return {
        # 4 holes of 5 mm at 100 mm (n = 2, 4 split) and a 40 g mass at 140 mm (every n splits)
        "holes+mass": DiscGeometry(disc, bolt_patterns=(BoltHolePattern(4, 0.005, 0.100),),
                                   point_masses=(PointMass.polar(0.14, 0.3, 0.04),)),
        # 6 holes of 6 mm at 110 mm: n = 3 splits, n = 1, 2, 4, 5 stay at the floor
        "six": DiscGeometry(disc, bolt_patterns=(BoltHolePattern(6, 0.006, 0.110),)),
    }


@pytest.fixture(scope="module")
def levels():
    out = {}
    for name, g in _geometries().items():
        out[name] = {lev: solve_fe(g, mesh_settings=COARSE.with_(boundary_refinement=lev), band_hz=BAND)
                     for lev in (-1, 0, 1)}
    return out


def _ranked(table):
    out, seen = {}, {}
    for md in sorted(table.modes, key=lambda x: x.frequency_hz):
        r = seen.get((md.n, md.m), 0)
        seen[(md.n, md.m)] = r + 1
        out[md.index] = (md.n, md.m, r)
    return out


def _pairs(stages):
    """(estimate, actual) of every frequency and every split off the floor; the floor doublets."""
    est = stages[0].mesh_errors()
    fine, ref = stages[0].table, stages[1].table
    rk, rr = _ranked(fine), {v: k for k, v in _ranked(ref).items()}
    f_ref = {md.index: md.frequency_hz for md in ref.modes}
    pairs = []
    for md in fine.modes:
        key = rk[md.index]
        if key in rr:
            pairs.append((est.frequency_hz[md.index], abs(md.frequency_hz - f_ref[rr[key]])))
    floor = []
    for d in fine.doublets:
        dr = ref.doublet(d.n, d.m)
        if (d.n, d.m) in est.at_floor:
            floor.append((d, est.split_percent[(d.n, d.m)]))
        elif dr is not None:
            pairs.append((est.split_percent[(d.n, d.m)], abs(d.split_percent - dr.split_percent)))
    return est, np.array(pairs), floor


def test_estimate_bounds_the_difference_to_the_finest_level(levels):
    ratios = []
    for name, stages in levels.items():
        _, pairs, floor = _pairs(stages)
        assert pairs.shape[0] >= 10, name
        assert np.all(np.isfinite(pairs)), name
        ratios.append(pairs[:, 0] / pairs[:, 1])
        for d, e in floor:
            assert d.split_percent < SPLIT_FLOOR_PERCENT and e < SPLIT_FLOOR_PERCENT, (name, d)
    r = np.concatenate(ratios)
    # measured: every one of the 28 frequencies and 7 splits bounded, estimate / actual 1.26 .. 5.8
    # (the largest: the hole-and-mass n = 2 split, 0.6213, 0.6063, 0.6050 % at levels -1, 0, 1)
    assert np.mean(r >= 1.0) >= 0.9, np.sort(r)
    assert r.max() <= 10.0, np.sort(r)


def test_floor_splits_of_a_symmetric_pattern(levels):
    est, _, floor = _pairs(levels["six"])
    ns = {d.n for d, _ in floor}
    assert {1, 2, 4, 5} <= ns  # forbidden for 6 holes (2n not a multiple of 6)
    assert 3 not in ns and (3, 0) not in est.at_floor
    assert est.split_percent[(3, 0)] > 0


def test_mesh_errors_api(levels):
    stage = levels["six"][0]
    est = stage.mesh_errors()
    assert est is stage.mesh_errors()  # cached on the stage
    assert isinstance(est, MeshErrors)
    assert est.coarse_settings == COARSE.with_(boundary_refinement=-1)
    assert (est.rate, est.factor, est.safety) == (RATE, FACTOR, SAFETY)
    assert "boundary_refinement -1" in est.method and "2^2" in est.method
    assert est.frequency_hz.shape == (len(stage.table.modes),)
    f_err, s_err = est.of_doublet(stage.table, 3, 0)
    assert f_err == est.frequency_hz[stage.table.doublet(3, 0).low] and s_err == est.split_percent[(3, 0)]
    assert mesh_errors(stage).split_percent == est.split_percent  # the same estimate, recomputed
    with pytest.raises(ParameterError, match="^mesh.boundary_refinement "):
        coarser(COARSE.with_(boundary_refinement=-1))
    assert coarser(COARSE.with_(boundary_refinement=2)).boundary_refinement == 1


def _table(values, splits):
    """A fake ModeTable: modes (index, n, m, frequency) and doublets {(n, m): split}."""
    modes = [SimpleNamespace(index=i, n=n, m=m, frequency_hz=f) for i, (n, m, f) in enumerate(values)]
    ds = {k: SimpleNamespace(n=k[0], m=k[1], split_percent=v, low=0) for k, v in splits.items()}
    return SimpleNamespace(modes=modes, doublets=list(ds.values()), doublet=lambda n, m: ds.get((n, m)))


def test_richardson_oracle():
    """x_h = x + C h^p: the estimate is S times the exact error for p = RATE, and bounds it for p >= COVERED_ORDER."""
    x, c = 1000.0, 3.0
    for p, bounded in ((RATE, True), (COVERED_ORDER + 1e-9, True), (COVERED_ORDER - 0.05, False)):
        h = 0.01
        fine = _table([(0, 0, x + c * h**p), (2, 0, x + 2 * c * h**p)], {(2, 0): 0.5 + c * h**p})
        coarse = _table([(0, 0, x + c * (2 * h) ** p), (2, 0, x + 2 * c * (2 * h) ** p)], {(2, 0): 0.5 + c * (2 * h) ** p})
        est = compare_tables(fine, coarse)
        exact = np.array([c * h**p, 2 * c * h**p])
        if p == RATE:
            np.testing.assert_allclose(est.frequency_hz, SAFETY * exact, rtol=1e-9)
            assert est.split_percent[(2, 0)] == pytest.approx(SAFETY * c * h**p, rel=1e-9)
        assert np.all(est.frequency_hz >= exact) == bounded
    # the floor: both splits below SPLIT_FLOOR_PERCENT -> the larger split, marked
    est = compare_tables(_table([(1, 0, 1.0)], {(1, 0): 3e-9}), _table([(1, 0, 1.0)], {(1, 0): 7e-9}))
    assert est.split_percent[(1, 0)] == 7e-9 and (1, 0) in est.at_floor
    assert math.isnan(compare_tables(_table([], {(1, 0): 0.1}), _table([], {})).split_percent[(1, 0)])
