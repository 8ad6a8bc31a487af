"""Oracle tests of Hill's method (discsqueal.floquet.hill) and its use through FloquetSettings(method="hill")."""

import math

import numpy as np
import pytest

from discsqueal import seo_kang_2025
from discsqueal.errors import ParameterError
from discsqueal.floquet import FloquetSettings, floquet_analysis
from discsqueal.floquet import hill as hill_module
from discsqueal.floquet.hill import frame_pairs, hill_exponents
from discsqueal.floquet.result import _hill_analysis
from discsqueal.floquet.participation import default_groups
from discsqueal.floquet.spectrum import floquet_spectrum, group_exponents
from discsqueal.reduced.doublet import doublet_system, split_omegas
from discsqueal.reduced.model import build_reduced_model, periodic_system
from discsqueal.reduced.modes import analytic_mode_set
from discsqueal.reduced.periodic import PeriodicSystem, constant_system
from discsqueal.reduced.readings import DERIVED, PAPER

SYSTEM = seo_kang_2025()


def random_system(seed=0, m=2, harmonics=(0, 1, 2), amp=0.3, period=2 * math.pi, damping=0.0):
    rng = np.random.default_rng(seed)
    shape = (len(harmonics), m, m)
    Kc, Ks, Cc, Cs = (amp * rng.standard_normal(shape) for _ in range(4))
    Kc[0] += np.diag(np.arange(2.0, 2.0 + m) ** 2)
    Cc[0] += damping * np.eye(m)
    return PeriodicSystem(period=period, harmonics=np.array(harmonics), K_cos=Kc, K_sin=Ks, C_cos=Cc, C_sin=Cs,
                          frequency_scale=2.0, reference_frequency=2.0)


def mathieu(a, q):
    r""":math:`x'' + (a - 2q\cos 2t)x = 0`, period pi."""
    return PeriodicSystem(period=math.pi, harmonics=np.array([0, 1]),
                          K_cos=np.array([[[a]], [[-2.0 * q]]]), K_sin=np.zeros((2, 1, 1)),
                          C_cos=np.zeros((2, 1, 1)), C_sin=np.zeros((2, 1, 1)))


def test_constant_coefficients_are_the_eigenvalues():
    rng = np.random.default_rng(3)
    K = rng.standard_normal((5, 3, 3)) + np.diag([4.0, 9.0, 16.0])
    C = 0.3 * rng.standard_normal((5, 3, 3))
    ps = constant_system(K, C, 1.0)
    h = hill_exponents(ps, 12)
    assert h.harmonics == 0  # a constant system is solved exactly with no harmonics
    ref = np.linalg.eigvals(ps.state_matrix(np.array([0.0]))[:, 0])
    ref = -np.sort(-ref.real, axis=-1)
    assert np.allclose(h.exponents.real, ref, rtol=1e-12, atol=1e-12)
    assert np.all(h.errors < 1e-12)


# Abramowitz & Stegun Table 20.1, q = 1: at a characteristic value the exponent is i*nu, nu = 0 or 1 (mod 2)
MATHIEU_Q1 = {"a0": (-0.45513860, 0), "b1": (-0.11024882, 1), "a1": (1.85910807, 1),
              "b2": (3.91702477, 0), "a2": (4.37130098, 0)}


@pytest.mark.parametrize("name", MATHIEU_Q1)
def test_mathieu_characteristic_values(name):
    a, nu = MATHIEU_Q1[name]
    h = hill_exponents(mathieu(a, 1.0), 16)
    lam = h.exponents
    # the table's 8 decimals leave |a - a_r| ~ 5e-9, so |Re| ~ sqrt(5e-9) at most
    assert np.max(np.abs(lam.real)) < 2e-4
    frac = np.mod(np.abs(lam.imag), 2.0)
    assert np.min(np.abs(frac - nu)) < 2e-4 or (nu == 0 and np.min(np.abs(frac - 2.0)) < 2e-4)


@pytest.mark.parametrize("a,stable", [(-0.8, False), (-0.3, True), (0.0, False), (1.0, False),
                                      (3.0, True), (4.1, False), (5.5, True)])
def test_mathieu_stability_intervals_and_magnus4(a, stable):
    h = hill_exponents(mathieu(a, 1.0), 16)
    assert bool(h.floquet_exponent > 1e-6) is not stable
    ref = floquet_analysis(mathieu(a, 1.0), FloquetSettings(steps=2000, method="magnus4", over="revolution"))
    assert float(h.floquet_exponent) == pytest.approx(float(ref.floquet_exponent), abs=1e-9)


@pytest.mark.parametrize("a", [-0.8, 0.0, 1.0, 4.1])
def test_mathieu_tongue_keeps_each_exponent_once_at_every_truncation(a):
    """In a resonance tongue both exponents sit at Im = omega / 2, their copies at +-omega / 2 have harmonic
    centroids near +-1/2, and round-off decided which came first: the eigenvector rule kept one exponent
    twice at 8 of these (a, K) (a = 0: +0.281 twice at K = 13 and 17, -0.281 twice at K = 20, a stable
    verdict for an unstable point).  Copies of a kept exponent are now skipped: the pair is +-sigma at
    every K (Liouville: the trace is 0) and the largest is magnus4's."""
    ref = float(floquet_analysis(mathieu(a, 1.0), FloquetSettings(steps=2000, method="magnus4",
                                                                  over="revolution")).floquet_exponent)
    for K in range(8, 33):
        h = hill_exponents(mathieu(a, 1.0), K, fast=False)
        assert abs(float(np.sum(h.exponents.real))) < 1e-8, (K, h.exponents)
        assert float(h.floquet_exponent) == pytest.approx(ref, abs=1e-8), (K, h.exponents)


def test_liouville_trace_identity():
    """Sum of all exponents = time average of trace A (central copies are one per exponent)."""
    ps = random_system(seed=5, m=3, damping=0.4)
    h = hill_exponents(ps, 20)
    assert bool(h.centred)
    assert float(np.sum(h.exponents.real)) == pytest.approx(float(ps.mean_trace()), rel=1e-10)
    # and time stepping agrees exponent by exponent
    spec = floquet_spectrum(ps, FloquetSettings(steps=2000, method="magnus4"))
    assert np.allclose(h.exponents.real, spec.exponents, atol=1e-8)


# DOP853 at rtol 1e-12 (discsqueal.floquet.reference.reference_monodromy) of the paper's doublet, paper
# readings, split 0.5 %, mu = 0.3, computed on this branch by benchmarks/bench_converged_exponent.py
# (the same points; DOP853 takes 50-230 s per point, too slow for a unit test).
DOP853 = {1: -0.48494175668519307, 2: -2.1999066544395083, 3: -6.0821829238291505, 4: 13.67594907059741,
          5: -4.286959432268917, 6: -13.896987735871656, 7: -21.76851399776827}


@pytest.mark.parametrize("n", sorted(DOP853))
def test_doublet_against_dop853(n, monkeypatch):
    """The converged exponent and its estimate against DOP853 at 1e-12, through the fast path: for n <= 4 (the
    rotating frame) the continued fraction resolves every start, for n >= 5 the shift-invert kernel."""
    import discsqueal.floquet.hill_kernels  # noqa: F401 - numba loaded: single points take the fast path too
    from discsqueal.floquet import continued_fraction
    from discsqueal.floquet.hill import FAST_MIN_BATCH, fast_applicable

    statuses = []
    real_mcf = continued_fraction.mcf

    def recorded(*a, **kw):
        out = real_mcf(*a, **kw)
        statuses.append(out[2])
        return out

    monkeypatch.setattr(continued_fraction, "mcf", recorded)
    ps = doublet_system(SYSTEM, n, 0.5, readings=PAPER, friction=0.3)
    assert fast_applicable(np.array([-1, 0, 1]), 4, 1) and FAST_MIN_BATCH > 1
    res = floquet_analysis(ps, FloquetSettings(method="hill"), error_estimate=True)
    assert (len(statuses) >= 2 and all(np.all(st == 0) for st in statuses)) if n <= 4 else not statuses
    x = float(res.floquet_exponent)
    assert x == pytest.approx(DOP853[n], rel=1e-6)
    err = float(res.error_estimate)
    assert abs(x - DOP853[n]) <= max(10 * err, 1e-9 * abs(DOP853[n]))  # the estimate is not optimistic
    assert res.harmonics_used is not None and int(res.harmonics_used) >= 12
    assert bool(hill_exponents(ps, int(res.harmonics_used)).fast)  # the fast path gave it (no dense fallback)
    dense = _hill_analysis(ps, FloquetSettings(method="hill"), True, fast=False)
    assert abs(float(dense.floquet_exponent) - DOP853[n]) <= 1e-6 * abs(DOP853[n])


# DOP853 at rtol 1e-12 at points of the 41 x 41 n = 4 map of benchmarks/bench_converged_exponent.py (paper
# readings) near the stability boundary, where the exponent is small: (friction, split %) -> 1/s.
NEAR_ZERO = {(0.175, 0.85): -0.10524954911824685, (0.175, 0.825): 0.10866287984831378,
             (0.025, 0.65): -0.06544283055865231, (0.1, 0.55): -0.3424599040874832}


@pytest.mark.parametrize("point", sorted(NEAR_ZERO))
def test_small_exponents_are_converged_to_1e6_relative(point):
    """Near the boundary the exponent is resolved to 1e-6 relative as well, not only to the time steppers'
    round-off threshold (2.9e-5 1/s here): at that level K = 12 was kept at 2.2e-4 relative (-0.105227 for
    -0.105250 1/s, its estimate exact); the estimate is honest against DOP853."""
    mu, split = point
    res = floquet_analysis(doublet_system(SYSTEM, 4, split, readings=PAPER, friction=mu),
                           FloquetSettings(method="hill"), error_estimate=True)
    x, err, ref = float(res.floquet_exponent), float(res.error_estimate), NEAR_ZERO[point]
    assert abs(x - ref) <= 1e-6 * abs(ref)
    assert err <= 1e-6 * abs(x)
    assert abs(x - ref) <= max(10 * err, 1e-9 * abs(ref))  # the estimate is not optimistic


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 6, 7])
def test_doublet_against_magnus4(n):
    """n = 1..7, derived readings, split 0.3 %: magnus4 at 11520 steps (its error <~ 1e-7 relative)."""
    ps = doublet_system(SYSTEM, n, 0.3, readings=DERIVED, friction=0.5)
    h = hill_exponents(ps, 16)
    ref = floquet_analysis(ps, FloquetSettings(steps=11520, method="magnus4"), error_estimate=True)
    x, r, e = float(h.floquet_exponent), float(ref.floquet_exponent), float(ref.error_estimate)
    assert abs(x - r) <= max(1e-6 * abs(r), 3 * e)


def test_frames_agree_and_rotation_makes_axisymmetric_constant():
    ps = doublet_system(SYSTEM, 4, 0.0, readings=DERIVED, friction=0.5)
    rot = hill_exponents(ps, 12)
    assert rot.harmonics == 0 and rot.pairs == ((0, 1, -4),)  # exact: the contact is constant in the rotating frame
    body = hill_exponents(ps, 24, frame="body")
    assert body.harmonics == 24
    assert float(body.floquet_exponent) == pytest.approx(float(rot.floquet_exponent), rel=1e-9)
    # the wrong sense doubles the harmonics instead of removing them, and still converges
    wrong = hill_exponents(ps, 24, frame=[(0, 1, 4)])
    assert float(wrong.floquet_exponent) == pytest.approx(float(rot.floquet_exponent), rel=1e-7)


def test_frame_pairs_from_labels():
    assert frame_pairs(("n=4,m=0 cos", "n=4,m=0 sin", "n=0,m=0 cos", "n=2,m=1 a", "n=2,m=1 b"), 5) == [
        (0, 1, 4), (3, 4, 2)]
    assert frame_pairs(("q0", "q1"), 2) == []


def nmode_model(orders):
    return build_reduced_model(analytic_mode_set(SYSTEM.disc, orders), SYSTEM.contact, SYSTEM.operation.speed,
                               SYSTEM.disc.thickness)


def test_nmode_agrees_with_time_stepping():
    """Three groups (5 modes) with a split on the n = 4 doublet (time-varying in every frame): group exponents
    against magnus4 at 5760 and 11520 steps, Richardson-extrapolated (4th order)."""
    model = nmode_model([(4, 0), (0, 0), (1, 0)])
    om = model.omegas.copy()
    om[1] *= 1.004
    ps = periodic_system(model, friction=0.5, omegas=om, readings=DERIVED)
    g = default_groups(ps)
    hs = floquet_spectrum(ps, FloquetSettings(method="hill"))
    assert hs.method == "hill" and np.all(hs.resolved)
    t1 = floquet_spectrum(ps, FloquetSettings(steps=5760, method="magnus4"))
    t2 = floquet_spectrum(ps, FloquetSettings(steps=11520, method="magnus4"))
    a, b1, b2 = group_exponents(hs, g), group_exponents(t1, g), group_exponents(t2, g)
    for k in a:
        ref = b2[k] + (b2[k] - b1[k]) / 15.0
        assert a[k] == pytest.approx(ref, abs=1e-4 + 0.1 * abs(b2[k] - b1[k]))
    assert np.allclose(hs.exponents, t2.exponents, atol=1e-4 * np.max(np.abs(t2.exponents)) + 1e-3)
    assert float(np.sum(hs.exponents)) == pytest.approx(float(ps.mean_trace()), abs=1e-8)


def test_floquet_analysis_hill_batched_and_fallback():
    n = 4
    split = np.array([0.0, 0.3, 1.0])
    ps = doublet_system(SYSTEM, n, split, readings=PAPER, friction=0.3)
    res = floquet_analysis(ps, FloquetSettings(method="hill"), error_estimate=True)
    assert res.method == "hill" and res.floquet_exponent.shape == (3,)
    assert np.all(res.error_estimate <= 1e-6 * np.abs(res.floquet_exponent) + 1e-9)
    ref = floquet_analysis(ps, FloquetSettings(steps=5760, method="magnus4"))
    assert np.allclose(res.floquet_exponent, ref.floquet_exponent, rtol=1e-6, atol=1e-6)
    # too few harmonics and no room to raise them: those entries fall back to time stepping (marked -1)
    few = floquet_analysis(ps, FloquetSettings(method="hill", harmonics=1, max_harmonics=1, steps=2880),
                           error_estimate=True)
    # (the unsplit entry has no time variation in the rotating frame: resolved with K = 1)
    assert int(few.harmonics_used[0]) == 1 and np.all(few.harmonics_used[1:] == -1)
    assert np.allclose(few.floquet_exponent, ref.floquet_exponent, rtol=1e-5, atol=1e-5)
    assert few.to_dict()["harmonics_used"] == [1, -1, -1]


# ---- the fast path (Rayleigh-quotient iteration on the banded Hill matrix) against the dense path

SPLITS = np.array([0.0, 0.2, 0.5, 1.0])
FRICTIONS = np.array([0.0, 0.3, 0.6, 1.0])


def _doublet_grid(n, readings, splits=SPLITS, frictions=FRICTIONS):
    return doublet_system(SYSTEM, n, splits[:, None], readings=readings, friction=frictions[None, :])


#: a 3 x 3 grid (paper readings) and a 2 x 2 grid of split doublets (derived), for the suite's time
GRIDS = {"paper": (PAPER, np.array([0.0, 0.2, 1.0]), np.array([0.0, 0.6, 1.0]), 40),
         "derived": (DERIVED, np.array([0.2, 0.7]), np.array([0.3, 1.0]), 28)}


@pytest.mark.parametrize("grid", list(GRIDS))
def test_fast_path_matches_dense(grid):
    """n = 1..7, splits 0..1 %, frictions 0..1 in one batch each: all N exponents of the fast path equal the
    dense eigen-decomposition's to 1e-9 relative or to the dense error estimate (K = 12 with its K + 4
    estimate), and so do the converged exponents of floquet_analysis (refinement included).  Nearly every
    time-varying entry is solved by the fast path (else this compares the dense path with itself)."""
    readings, splits, frictions, least = GRIDS[grid]
    n_fast = n_varying = 0
    for n in range(1, 8):
        ps = _doublet_grid(n, readings, splits, frictions)
        fast = hill_exponents(ps, 12)
        dense = hill_exponents(ps, 12, fast=False)
        assert fast.harmonics == dense.harmonics
        if fast.harmonics:
            n_varying += fast.fast.size
            n_fast += int(np.sum(fast.fast))
            assert np.all(dense.centred[~fast.fast]) or not np.any(~fast.fast)
        x, r = fast.exponents.real, dense.exponents.real
        tol = np.maximum(1e-9 * np.abs(r), dense.errors)
        assert np.all(np.abs(x - r) <= tol), (n, np.max(np.abs(x - r) / tol))
        a = floquet_analysis(ps, FloquetSettings(method="hill"), error_estimate=True)
        b = _hill_analysis(ps, FloquetSettings(method="hill"), True, fast=False)
        assert np.array_equal(a.harmonics_used, b.harmonics_used)
        x, r = a.exponents.real, b.exponents.real
        tol = np.maximum(1e-9 * np.abs(r), b.exponent_errors)
        assert np.all(np.abs(x - r) <= tol), (n, np.max(np.abs(x - r) / tol))
        assert np.all(a.error_estimate <= np.maximum(b.error_estimate, 1e-9 * np.abs(b.floquet_exponent)) * 10)
    assert n_varying >= least and n_fast >= 0.95 * n_varying, (n_fast, n_varying)


def test_fast_path_small_random_systems():
    """Two-mode systems with harmonics 0, 1 (the eigenvector rule, no doublet labels): the fast path gives
    the dense exponents to round-off, and Liouville's trace identity holds."""
    for seed in range(4):
        ps = random_system(seed=seed, m=2, harmonics=(0, 1), damping=0.2)
        f, d = hill_exponents(ps, 16), hill_exponents(ps, 16, fast=False)
        assert bool(f.fast) and bool(f.centred)
        assert np.allclose(f.exponents.real, d.exponents.real, rtol=1e-10, atol=1e-12)
        assert float(np.sum(f.exponents.real)) == pytest.approx(float(ps.mean_trace()), rel=1e-10)


def test_fast_path_batch_equals_per_point():
    """A batch (derived n = 6, split and friction varied, with the large-split entry 0.7 % at mu = 0.5 that
    falls back to the dense path) gives every entry's per-point result: the fast path and its fallback are
    decided per entry, not per batch."""
    split = np.array([0.2, 0.5, 0.7, 1.0])
    mu = np.array([0.3, 0.6, 0.5, 0.3])
    ps = doublet_system(SYSTEM, 6, split, readings=DERIVED, friction=mu)
    hb = hill_exponents(ps, 12)
    assert np.array_equal(hb.fast, [True, True, False, True])
    rb = floquet_analysis(ps, FloquetSettings(method="hill"), error_estimate=True)
    for i in range(split.size):
        pi = doublet_system(SYSTEM, 6, split[i], readings=DERIVED, friction=mu[i])
        # the frame is chosen per batch (body here; the 0.2 % point alone would rotate), so it is passed on
        h = hill_exponents(pi, 12, frame=hb.pairs)
        assert bool(h.fast) == bool(hb.fast[i])
        assert np.allclose(h.exponents, hb.exponents[i], rtol=1e-12, atol=1e-12)
        # the estimates are |lambda_K - lambda_K+4| plus the floor: in a batch the continued fraction starts
        # from the neighbour's exponents, which moves both by round-off of |lambda| (1e-16 of 6e4 rad/s)
        assert np.allclose(h.errors, hb.errors[i], rtol=1e-9, atol=1e-15 * np.max(np.abs(h.exponents)))
        r = floquet_analysis(pi, FloquetSettings(method="hill"), error_estimate=True)
        assert int(r.harmonics_used) == int(rb.harmonics_used[i])
        assert float(r.floquet_exponent) == pytest.approx(float(rb.floquet_exponent[i]), rel=1e-12, abs=1e-12)


def _same_as_dense(ps, K):
    f, d = hill_exponents(ps, K), hill_exponents(ps, K, fast=False)
    assert np.array_equal(f.exponents, d.exponents) and np.array_equal(f.errors, d.errors)
    assert np.array_equal(f.centred, d.centred)
    return f


def test_fast_path_falls_back_where_it_cannot_converge():
    """Mathieu in its first instability tongue: the exponent's imaginary part is w/2, its copies are pairwise
    equidistant from every shift and the iteration never settles (and a large split, derived n = 6, 0.7 %,
    mu = 0.5, whose start keeps moving between copies): the dense path answers, bit for bit."""
    f = _same_as_dense(mathieu(1.0, 1.0), 16)
    assert not bool(f.fast)
    assert float(f.floquet_exponent) == pytest.approx(0.45345353, abs=1e-6)
    f = _same_as_dense(doublet_system(SYSTEM, 6, 0.7, readings=DERIVED, friction=0.5), 12)
    assert not bool(f.fast)
    # the stable Mathieu point and a small split are solved by the fast path
    assert bool(hill_exponents(mathieu(3.0, 1.0), 16).fast)
    assert bool(hill_exponents(doublet_system(SYSTEM, 6, 0.2, readings=DERIVED, friction=0.5), 12).fast)


def test_fast_path_checks_catch_a_wrong_exponent(monkeypatch):
    """Derived n = 6, split 0.5 %, mu = 0.6: from the mean matrix's eigenpairs both upper starts converge on
    the exponent at -114 1/s (the one at -72 is missed).  With the retries disabled the duplicate check sends
    the entry to the dense path; with the duplicate check disabled too the trace identity still does; with
    one solve allowed nothing time-varying converges.  Every time the result is the dense one.  (The checks
    of the shift-invert kernel: the continued fraction, which finds both exponents here, is switched off.)"""
    monkeypatch.setattr(hill_module, "mcf_coefficients", lambda k, B: None)
    ps = doublet_system(SYSTEM, 6, 0.5, readings=DERIVED, friction=0.6)
    ok = hill_exponents(ps, 12)
    assert bool(ok.fast)  # rescued by the retry with fixed first shifts
    assert ok.exponents.real[0] == pytest.approx(-71.98457993, rel=1e-9)
    monkeypatch.setattr(hill_module, "FAST_TRIES", (0,))
    assert not bool(_same_as_dense(ps, 12).fast)
    monkeypatch.setattr(hill_module, "FAST_DUPLICATE", 0.0)
    assert not bool(_same_as_dense(ps, 12).fast)
    monkeypatch.setattr(hill_module, "FAST_TRACE", 1e300)  # no check left: the wrong answer comes out
    wrong = hill_exponents(ps, 12)
    assert bool(wrong.fast) and wrong.exponents.real[0] == pytest.approx(-114.03281092, rel=1e-9)
    monkeypatch.undo()
    monkeypatch.setattr(hill_module, "mcf_coefficients", lambda k, B: None)
    monkeypatch.setattr(hill_module, "FAST_MAXIT", 1)
    batch = doublet_system(SYSTEM, 4, SPLITS[1:, None], readings=PAPER, friction=FRICTIONS[None, :])
    f = _same_as_dense(batch, 12)
    assert not np.any(f.fast)


def test_bad_inputs():
    with pytest.raises(ParameterError, match="harmonics"):
        FloquetSettings(method="hill", harmonics=-1)
    with pytest.raises(ParameterError, match="frame"):
        hill_exponents(mathieu(1.0, 1.0), 4, frame="spin")
    with pytest.raises(ParameterError, match="frame"):
        hill_exponents(mathieu(1.0, 1.0), 4, frame=[(0, 3, 1)])
    with pytest.raises(ParameterError, match="fast"):
        hill_exponents(mathieu(1.0, 1.0), 4, fast="yes")


def test_fe_doublet_friction_scan_never_sees_an_unresolved_truncation():
    """The FE-backed 2x2 of the 8 ring-hole disc (coarse mesh), scanned over friction 0..1 in one batch as the
    critical-friction search does, without asking for the estimate: every entry agrees with magnus4 at 2880
    steps (a K = 12 copy at -67 1/s for +9 1/s at mu = 0.35 came out of an unrefined batch once)."""
    from discsqueal.analysis.pipeline import fe_stage
    from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings
    from discsqueal.parameters import BrakeSystem, ModalDamping, seo_kang_disc
    from discsqueal.reduced.contact import default_n_time
    from discsqueal.reduced.fe_projection import fe_projection

    pat = BoltHolePattern(count=8, hole_radius=0.008, pitch_radius=0.115, offset=math.radians(22.5))
    geometry = DiscGeometry(disc=seo_kang_disc(), bolt_patterns=(pat,))
    fe = fe_stage(geometry, mesh_settings=MeshSettings(size=0.03, boundary_size=0.006), band_hz=(4200.0, 5000.0))
    system = BrakeSystem(disc=geometry.disc, contact=SYSTEM.contact, operation=SYSTEM.operation)
    proj = fe_projection(fe.fe_modes, system, max_order=10, values=fe.tabulated(system.contact, default_n_time(10)))
    d = next(d for d in fe.table.doublets if d.n == 4)
    model = proj.model([d.low, d.high], doublet_n=4)
    mu = np.linspace(0.0, 1.0, 21)
    batch = periodic_system(model, friction=mu, readings=DERIVED, damping=ModalDamping(ratio=2e-4))
    hill = floquet_analysis(batch, FloquetSettings(method="hill")).floquet_exponent
    ref = floquet_analysis(batch, FloquetSettings(method="magnus4", steps=2880)).floquet_exponent
    assert np.all(np.abs(hill - ref) < 0.02 + 1e-4 * np.abs(ref)), np.c_[mu, hill, ref]
    assert np.sum(ref > 0) >= 10 and np.sum(ref < 0) >= 5  # the scan crosses the boundary


@pytest.fixture(scope="module")
def five_bolt_fe():
    """FE stage and projection of the five-bolt disc (modes n = 0..4), coarse mesh."""
    from discsqueal.analysis.pipeline import fe_stage
    from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings
    from discsqueal.parameters import BrakeSystem, seo_kang_disc
    from discsqueal.reduced.contact import default_n_time
    from discsqueal.reduced.fe_projection import fe_projection

    geometry = DiscGeometry(disc=seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=5, hole_radius=0.006,
                                                                                   pitch_radius=0.045),))
    fe = fe_stage(geometry, mesh_settings=MeshSettings(size=0.03, boundary_size=0.006), band_hz=(0.0, 5000.0))
    system = BrakeSystem(disc=geometry.disc, contact=SYSTEM.contact, operation=SYSTEM.operation)
    proj = fe_projection(fe.fe_modes, system, max_order=10, values=fe.tabulated(system.contact, default_n_time(10)))
    return fe, proj


@pytest.fixture(scope="module")
def five_bolt_fe_model(five_bolt_fe):
    """Nine FE modes (n = 0..4) of the five-bolt disc, coarse mesh, as a reduced model."""
    return five_bolt_fe[1].model(list(range(9)))


def test_fe_doublets_take_the_dense_rqi_path_and_match_the_dense_path(five_bolt_fe):
    """The FE-backed 2x2 doublets n = 1..4 of the five-bolt disc carry harmonics up to 4..6 of the revolution
    (block band 16..24 rows, too wide for the banded kernel): every entry is solved by the dense Rayleigh-quotient
    path, and its exponents equal the dense eigen-decomposition's (real parts to 1e-9 relative or the dense error
    estimate, imaginary parts modulo the fundamental), at K = 12 and through floquet_analysis's ladder."""
    from discsqueal.floquet.hill import active_fourier, choose_frame, dense_rqi_applicable
    from discsqueal.parameters import ModalDamping

    fe, proj = five_bolt_fe
    for d in fe.table.doublets:
        if not 1 <= d.n <= 4:
            continue
        ps = periodic_system(proj.model([d.low, d.high], doublet_n=d.n), friction=np.array([0.2, 0.5, 0.8]),
                             readings=DERIVED, damping=ModalDamping(ratio=2e-4))
        k, _, omega, _ = active_fourier(ps, choose_frame(ps, frame_pairs(ps.labels, ps.n_modes)))
        assert dense_rqi_applicable(k, 4) and 4 * int(np.max(np.abs(k))) > hill_module.FAST_MAX_BAND
        f, g = hill_exponents(ps, 12), hill_exponents(ps, 12, fast=False)
        assert np.all(f.fast), d.n
        tol = np.maximum(1e-9 * np.abs(g.exponents.real), g.errors)
        assert np.all(np.abs(f.exponents.real - g.exponents.real) <= tol), d.n
        wrap = np.angle(np.exp(2j * math.pi * (np.sort(f.exponents.imag) - np.sort(g.exponents.imag)) / omega))
        assert np.all(np.abs(wrap) * omega / (2 * math.pi) <= 1e-9 * np.abs(g.exponents)), d.n
        assert np.all(f.errors <= 10 * np.maximum(g.errors, 1e-12 * np.abs(g.exponents)))
        a = floquet_analysis(ps, FloquetSettings(method="hill"), error_estimate=True)
        b = _hill_analysis(ps, FloquetSettings(method="hill"), True, fast=False)
        assert np.array_equal(a.harmonics_used, b.harmonics_used)
        assert np.all(np.abs(a.floquet_exponent - b.floquet_exponent)
                      <= np.maximum(1e-9 * np.abs(b.floquet_exponent), b.error_estimate))


def test_dense_rqi_falls_back_bit_for_bit_and_needs_numba(five_bolt_fe, monkeypatch):
    """With one solve allowed nothing converges and the dense path answers, bit for bit; without numba the dense
    Rayleigh-quotient path is not tried."""
    from discsqueal.floquet import hill_kernels
    from discsqueal.floquet.hill import dense_rqi_applicable
    from discsqueal.parameters import ModalDamping

    fe, proj = five_bolt_fe
    d = next(d for d in fe.table.doublets if d.n == 2)
    ps = periodic_system(proj.model([d.low, d.high], doublet_n=2), friction=np.array([0.3, 0.6]), readings=DERIVED,
                         damping=ModalDamping(ratio=2e-4))
    assert np.all(hill_exponents(ps, 12).fast)
    monkeypatch.setattr(hill_module, "FAST_MAXIT", 1)
    assert not np.any(_same_as_dense(ps, 12).fast)
    monkeypatch.setattr(hill_kernels, "AVAILABLE", False)
    assert not dense_rqi_applicable(np.arange(-6, 7), 4)


def test_unitary_real_basis_and_real_hill_matrix():
    """The real basis of the dense RQI path is orthonormal (norms kept, round trip exact), and the Hill matrix of a
    real system in it is real and is U^H H U applied to any vector."""
    from discsqueal.floquet.hill import _hill_matrix, _unitary_harmonic, _unitary_real, _unitary_real_hill

    rng = np.random.default_rng(5)
    K, ns = 7, 4
    M = (2 * K + 1) * ns
    w = rng.standard_normal(M) + 1j * rng.standard_normal(M)
    assert np.linalg.norm(_unitary_real(w, K, ns)) == pytest.approx(np.linalg.norm(w), rel=1e-14)
    assert np.allclose(_unitary_harmonic(_unitary_real(w, K, ns), K, ns), w, rtol=0, atol=1e-14)
    k = np.arange(-9, 10)  # reaches beyond 2K on purpose: those harmonics do not couple within the truncation
    B = rng.standard_normal((k.size, ns, ns)) + 1j * rng.standard_normal((k.size, ns, ns))
    B[k < 0] = np.conj(B[k > 0][::-1])
    B[k == 0] = B[k == 0].real
    H = _hill_matrix(k, B, 1.3, K)
    R = _unitary_real_hill(k, B, 1.3, K)
    x = rng.standard_normal(M)
    image = _unitary_real(H @ _unitary_harmonic(x + 0j, K, ns), K, ns)
    assert np.max(np.abs(image.imag)) <= 1e-13 * np.max(np.abs(image))
    assert np.allclose(R @ x, image.real, rtol=0, atol=1e-12 * np.max(np.abs(image)))


@pytest.mark.parametrize("case", ["random", "pivots", "singular"])
def test_hessenberg_shifted_solve_against_lapack(case):
    """(T - s I) y = z for a real upper Hessenberg T and complex s: the O(M^2) elimination of the dense RQI path
    against numpy's LU; with tiny diagonals (every step pivots on the next row) and at an exact eigenvalue (the
    zero pivot replaced by the floor: a finite, huge solution along the eigenvector)."""
    from discsqueal.floquet.hill_kernels import _hess_solve

    rng = np.random.default_rng({"random": 0, "pivots": 1, "singular": 2}[case])
    M = 30
    T = np.triu(rng.standard_normal((M, M)), -1)
    s = 0.7 + 0.3j
    if case == "pivots":
        T[np.arange(M), np.arange(M)] = 1e-6
        s = 0.0 + 1e-7j
    tiny = 1e-300
    if case == "singular":  # upper triangular, T[0, 0] = s: the first pivot is exactly 0, e_0 the eigenvector
        T = np.triu(T)
        T[0, 0] = 2.0
        s, tiny = 2.0 + 0.0j, 1e-12
    z = rng.standard_normal(M) + 1j * rng.standard_normal(M)
    U, w, y = np.empty((M, M), complex), np.empty(M, complex), np.empty(M, complex)
    _hess_solve(np.ascontiguousarray(T), s, z, tiny, U, w, y)
    A = T - s * np.eye(M)
    if case == "singular":
        assert np.all(np.isfinite(y)) and np.linalg.norm(A @ y) <= 1e-9 * np.linalg.norm(y)
        assert abs(y[0]) == pytest.approx(np.linalg.norm(y), rel=1e-9)
    else:
        ref = np.linalg.solve(A, z)
        assert np.allclose(y, ref, rtol=1e-10, atol=1e-10 * np.max(np.abs(ref)))


def test_fe_round_off_harmonics_are_dropped_and_bounded(five_bolt_fe_model):
    """The projection leaves harmonics of every order at 1e-12 of the mean; dropped, the holes' 5 Omega is the
    fundamental and Hill's method resolves the 18 exponents (K = 2, no time-stepping fallback); magnus4
    converges to them (5760 / 11520 steps: within the last step doubling's change; at 2880 steps the strongly
    damped modes are still 2e-3 off)."""
    from discsqueal.floquet.hill import active_fourier, choose_frame, rotated_fourier
    from discsqueal.parameters import ModalDamping
    from discsqueal.floquet.spectrum import hill_spectrum

    ps = periodic_system(five_bolt_fe_model, friction=0.5, readings=DERIVED, damping=ModalDamping(ratio=2e-4))
    pairs = choose_frame(ps, frame_pairs(ps.labels, ps.n_modes))
    Omega = 2 * math.pi / ps.revolution_period
    assert rotated_fourier(ps, pairs)[2] == pytest.approx(Omega)  # every order present at round-off
    k, B, omega, (w, nrm) = active_fourier(ps, pairs)
    assert omega == pytest.approx(5 * Omega) and w.size > 0
    # dropped: the round-off orders, and at most the highest physical ones (multiples of 5) whose norms, summed
    # with them, stay below DROP_RTOL of the mean (30 Omega at 4e-11 of it, dropped or not as the round-off goes)
    physical = np.round(w / Omega) % 5 == 0
    assert np.sum(~physical) >= 40
    assert np.sum(nrm[physical]) <= hill_module.DROP_RTOL * np.linalg.norm(B[int(np.flatnonzero(k == 0)[0])])
    spec = hill_spectrum(ps, FloquetSettings(method="hill"))
    assert spec.method == "hill" and np.all(spec.resolved)
    m1, m2 = (np.sort(floquet_spectrum(ps, FloquetSettings(method="magnus4", steps=s)).exponents) for s in (5760, 11520))
    got = np.sort(spec.exponents)
    assert np.all(np.abs(got - m2) <= spec.error.max() + np.abs(m2 - m1)), np.c_[got, m2, m2 - m1]
    assert np.all(np.abs(got - m2) < 2e-5)


def test_fe_nmode_spectrum_error_is_honest():
    """The 14-mode FE model of the five-bolt disc (the one whose K = 2..8 spectra were once 3e-3 1/s off with
    estimates of 5e-5): at three friction values the spectrum (small K, far harmonics bounded) lies within its
    error estimate of the K = 16 truncation, and its four least stable exponents within that of magnus4 at
    11520 steps (the deeply damped ones, multipliers e^-1500 below the largest, time stepping cannot resolve)."""
    from discsqueal.analysis.pipeline import fe_stage
    from discsqueal.floquet.hill import choose_frame
    from discsqueal.floquet.spectrum import hill_spectrum
    from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings
    from discsqueal.parameters import BrakeSystem, ModalDamping, seo_kang_disc
    from discsqueal.reduced.contact import default_n_time
    from discsqueal.reduced.fe_projection import fe_projection

    geometry = DiscGeometry(disc=seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=5, hole_radius=0.006,
                                                                                   pitch_radius=0.045),))
    fe = fe_stage(geometry, mesh_settings=MeshSettings(size=0.03, boundary_size=0.006), band_hz=(0.0, 10400.0))
    system = BrakeSystem(disc=geometry.disc, contact=SYSTEM.contact, operation=SYSTEM.operation)
    proj = fe_projection(fe.fe_modes, system, max_order=10, values=fe.tabulated(system.contact, default_n_time(10)))
    model = proj.model(list(range(14)))
    for mu in (0.2, 0.5, 0.8):
        ps = periodic_system(model, friction=mu, readings=DERIVED, damping=ModalDamping(ratio=2e-4))
        spec = hill_spectrum(ps, FloquetSettings(method="hill"))
        assert spec.method == "hill" and np.all(spec.resolved)
        pairs = choose_frame(ps, frame_pairs(ps.labels, ps.n_modes))
        ref = hill_exponents(ps, 16, frame=pairs, estimate=False).exponents.real
        got, err = spec.exponents, spec.error
        o, r = np.argsort(got), np.sort(ref)
        assert np.all(np.abs(got[o] - r) <= err[o] + 1e-9), (mu, np.c_[got[o], r, err[o]])
        if mu < 0.6:
            m1, m2 = (np.sort(floquet_spectrum(ps, FloquetSettings(method="magnus4", steps=s)).exponents)[-4:]
                      for s in (5760, 11520))
            assert np.all(np.abs(np.sort(got)[-4:] - m2) <= np.max(err) + np.abs(m2 - m1) + 1e-7), (mu, m2 - m1)


def test_time_samples_keep_the_mesh_symmetry():
    """The contact samples per revolution are a multiple of the mesh's symmetry (odd for an odd one): the
    five-bolt Mindlin model then carries only multiples of 5 Omega; with 4 max_order + 5 samples (not a
    multiple of 5) the mode fields' interpolation error put every order of Omega in it at 1e-7."""
    from discsqueal.analysis.pipeline import _max_order, fe_stage
    from discsqueal.floquet.hill import active_fourier, choose_frame
    from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings
    from discsqueal.parameters import BrakeSystem, ModalDamping, seo_kang_disc
    from discsqueal.reduced.contact import default_n_time
    from discsqueal.reduced.fe_projection import fe_projection

    assert [default_n_time(10, s) for s in (1, 5, 4, 36)] == [45, 45, 48, 72]
    assert default_n_time(26) == 109 and default_n_time(26, 5) == 115
    geometry = DiscGeometry(disc=seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=5, hole_radius=0.006,
                                                                                   pitch_radius=0.045),))
    fe = fe_stage(geometry, mesh_settings=MeshSettings(size=0.06, boundary_size=0.01, inner_boundary_size=0.003,
                                                        grading=1.5),
                  band_hz=(0.0, 6000.0), plate_theory="mindlin", element="argyris")
    assert fe.mesh.sectors == 5
    system = BrakeSystem(disc=geometry.disc, contact=SYSTEM.contact, operation=SYSTEM.operation)
    mo = _max_order(max(md.n for md in fe.table.modes))
    assert default_n_time(mo) % 5  # the case of the issue: 4 max_order + 5 samples, not a multiple of 5
    fundamentals = {}
    for sectors in (1, 5):
        nt = default_n_time(mo, sectors)
        proj = fe_projection(fe.fe_modes, system, max_order=mo, sectors=sectors, values=fe.tabulated(system.contact, nt))
        ps = periodic_system(proj.model(list(range(fe.fe_modes.n_modes))), friction=0.5, readings=DERIVED,
                             damping=ModalDamping(ratio=2e-4))
        Omega = 2 * math.pi / ps.revolution_period
        fundamentals[sectors] = active_fourier(ps, choose_frame(ps, frame_pairs(ps.labels, ps.n_modes)))[2] / Omega
    assert fundamentals[1] == pytest.approx(1.0) and fundamentals[5] == pytest.approx(5.0)


def test_single_point_stays_off_numba_until_it_is_loaded():
    """A single point does not load numba for the fast path (``discsqueal stability`` at one point, test_startup);
    a batch of FAST_MIN_BATCH entries does."""
    import subprocess
    import sys

    code = ("import sys, numpy as np\n"
            "from discsqueal import seo_kang_2025\n"
            "from discsqueal.floquet import FloquetSettings, floquet_analysis\n"
            "from discsqueal.floquet.hill import FAST_MIN_BATCH\n"
            "from discsqueal.reduced.doublet import doublet_system\n"
            "s = seo_kang_2025()\n"
            "floquet_analysis(doublet_system(s, 4, 0.5, friction=0.3), FloquetSettings(method='hill'))\n"
            "from discsqueal.floquet.hill import hill_exponents\n"
            "assert bool(hill_exponents(doublet_system(s, 4, 0.5, friction=0.3), 12).fast)  # the LU path\n"
            "one = 'numba' in sys.modules\n"
            "mu = np.linspace(0.1, 0.5, FAST_MIN_BATCH)\n"
            "floquet_analysis(doublet_system(s, 4, 0.5, friction=mu), FloquetSettings(method='hill'))\n"
            "print(one, 'numba' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert out.split() == ["False", "True"]


def test_hill_skips_2k_where_the_error_is_far_above_its_tolerance(monkeypatch):
    """An entry whose K = 12 error is more than HILL_JUMP times its tolerance goes straight to 4K (48); one just
    above its tolerance to 2K; the result is the one the plain doubling ladder gives wherever both end at the same K."""
    from discsqueal.floquet import result as result_module

    # 30 harmonics of one period: K = 12 cannot resolve the exponents (the coefficients reach further)
    far = random_system(seed=3, harmonics=tuple(range(30)), amp=0.05)
    calls = []
    real = hill_module.hill_exponents

    def spy(system, harmonics=hill_module.DEFAULT_HARMONICS, **kw):
        calls.append(int(harmonics))
        return real(system, harmonics, **kw)

    monkeypatch.setattr(hill_module, "hill_exponents", spy)
    st = FloquetSettings(method="hill", max_harmonics=48)
    first = real(far, 12)
    tol = max(1e-6 * abs(first.floquet_exponent), 1e-12)
    assert first.error > result_module.HILL_JUMP * tol  # the case of the rule
    jumped = _hill_analysis(far, st, True)
    assert calls == [12, 48] and int(jumped.harmonics_used) == 48
    calls.clear()
    monkeypatch.setattr(result_module, "HILL_JUMP", np.inf)  # the plain ladder 12 -> 24 -> 48
    ladder = _hill_analysis(far, st, True)
    assert calls[:2] == [12, 24]
    if int(ladder.harmonics_used) == 48:
        assert float(ladder.floquet_exponent) == float(jumped.floquet_exponent)
    assert abs(float(ladder.floquet_exponent) - float(jumped.floquet_exponent)) <= (
        float(ladder.error_estimate) + float(jumped.error_estimate))


@pytest.mark.parametrize("n", [1, 4, 6])
def test_lu_path_of_a_single_point_matches_the_banded_and_dense_paths(n, monkeypatch):
    """A single doublet point while numba is not loaded (the banded kernel refused): the LAPACK-LU iteration solves
    it, with the banded kernel's exponents (same iteration, to 1e-10 relative) and the dense path's (to 1e-9
    relative or its error estimate); with one solve allowed it falls back to the dense path, bit for bit."""
    from discsqueal.floquet.hill import _fast_mode

    ps = doublet_system(SYSTEM, n, 0.5, readings=PAPER, friction=0.3)
    banded = hill_exponents(ps, 12)
    dense = hill_exponents(ps, 12, fast=False)
    monkeypatch.setattr(hill_module, "fast_applicable", lambda k, ns, batch=8: False)
    assert _fast_mode(np.array([-1, 0, 1]), 4, 1, 12) == "lu"
    lu = hill_exponents(ps, 12)
    assert bool(lu.fast) and bool(banded.fast)
    assert np.allclose(lu.exponents.real, banded.exponents.real, rtol=1e-10, atol=1e-12)
    assert np.all(np.abs(lu.exponents.real - dense.exponents.real)
                  <= np.maximum(1e-9 * np.abs(dense.exponents.real), dense.errors))
    assert np.all(lu.errors <= 10 * np.maximum(dense.errors, 1e-12 * np.abs(dense.exponents)))
    monkeypatch.setattr(hill_module, "FAST_MAXIT", 1)
    assert not bool(_same_as_dense(ps, 12).fast)


def test_too_large_for_hill_skips_the_fourier_data(monkeypatch):
    """30 analytic modes (60 states): no truncation K >= 2 fits HILL_MAX_SIZE.  Axisymmetric (equal doublet
    frequencies) the rotating frame is constant and K = 0 is exact, and _varies says so; with one doublet split
    it certainly varies, and the spectrum goes to time stepping without computing the Fourier data (a 79-mode
    FE spectrum spent 0.4 s on them): the same exponents as the time-stepping path called directly."""
    from discsqueal.floquet.spectrum import HILL_SPECTRUM_FALLBACK, _varies, hill_spectrum

    model = nmode_model([(n, m) for n in range(8) for m in (0, 1)])
    assert model.n_modes == 30
    settings = FloquetSettings(method="hill")
    ps = periodic_system(model, friction=0.4, readings=DERIVED)
    pairs = hill_module.choose_frame(ps, frame_pairs(ps.labels, ps.n_modes))
    assert not _varies(ps, pairs)
    exact = hill_spectrum(ps, settings)
    assert exact.method == "hill" and exact.segments == 1  # K = 0
    om = model.omegas.copy()
    om[3] *= 1.002
    split = periodic_system(model, friction=0.4, omegas=om, readings=DERIVED)
    assert _varies(split, hill_module.choose_frame(split, frame_pairs(split.labels, split.n_modes)))

    def refuse(*a, **k):
        raise AssertionError("the Fourier data were computed")

    monkeypatch.setattr(hill_module, "active_fourier", refuse)
    spec = hill_spectrum(split, settings)
    monkeypatch.undo()
    direct = floquet_spectrum(split, settings.with_(method=HILL_SPECTRUM_FALLBACK))
    assert spec.method == direct.method == "shooting"
    assert np.array_equal(spec.exponents, direct.exponents)


def _two_modes(w2_offset: float, weak: float) -> PeriodicSystem:
    """Two modes under a strong harmonic 5 (symmetric coupling, 3.5e-7 of the mean) and a weak circulatory
    harmonic 1 (``weak`` times w1^2); the damped frequencies ``w2_offset`` Omega apart (1: harmonic 1 resonant)."""
    Omega = 2 * math.pi * 10.0
    w1 = 2 * math.pi * 1000.0
    c = 2e-3 * w1  # equal decay rates c / 2
    w2 = math.sqrt((math.sqrt(w1**2 - c**2 / 4) + w2_offset * Omega) ** 2 + c**2 / 4)
    off = np.array([[0.0, 1.0], [1.0, 0.0]])
    circ = np.array([[0.0, 1.0], [-1.0, 0.0]])  # circulatory (friction-like): moves the decay rates at resonance
    Kc = np.stack([np.diag([w1**2, w2**2]), weak * w1**2 * circ, 5e-7 * w1**2 * off])
    Cc = np.stack([c * np.eye(2), np.zeros((2, 2)), np.zeros((2, 2))])
    return PeriodicSystem(period=2 * math.pi / Omega, harmonics=np.array([0, 1, 5]), K_cos=Kc, K_sin=np.zeros_like(Kc),
                          C_cos=Cc, C_sin=np.zeros_like(Cc), frequency_scale=w1, reference_frequency=w1)


def test_weak_harmonics_off_the_fundamental_are_dropped_and_bounded(monkeypatch):
    """Harmonics between DROP_RTOL and FUNDAMENTAL_RTOL of the mean that are not multiples of the strong ones
    (an FE model's near-degenerate doublets carry them at 3e-12 to 2e-10, as the eigensolver's round-off falls)
    do not set the fundamental; their effect is inside the error estimate, first order where resonant.  Oracle:
    the same systems with nothing dropped (fundamental Omega, K = 24)."""
    from discsqueal.floquet.hill import active_fourier
    from discsqueal.floquet.spectrum import hill_spectrum

    def reference(ps):  # noqa: ANN001, ANN202
        with monkeypatch.context() as mp:
            mp.setattr(hill_module, "FUNDAMENTAL_RTOL", 0.0)
            assert active_fourier(ps, [])[2] == pytest.approx(2 * math.pi / ps.period)
            ref = hill_exponents(ps, 24, frame=[])
        assert np.all(ref.errors < 1e-9)
        return np.sort(ref.exponents.real)

    ps = _two_modes(1.5, 1.4e-9)  # not resonant: a second-order effect, Hill resolves at 5 Omega
    k, B, omega, (w, nrm) = active_fourier(ps, [])
    B0 = np.linalg.norm(B[int(np.flatnonzero(k == 0)[0])])
    assert omega == pytest.approx(5 * 2 * math.pi / ps.period)
    weak = np.isclose(np.abs(w) * ps.period / (2 * math.pi), 1.0)
    assert np.all(nrm[weak] > hill_module.DROP_RTOL * B0) and np.sum(nrm[weak]) <= hill_module.FUNDAMENTAL_RTOL * B0
    spec = hill_spectrum(ps, FloquetSettings(method="hill"))
    assert spec.method == "hill" and np.all(spec.resolved)
    assert np.all(np.abs(np.sort(spec.exponents) - reference(ps)) <= spec.error.max())

    ps = _two_modes(1.0, 1.4e-9)  # resonant: the weak harmonic moves the decay rates at first order
    h = hill_exponents(ps, 4, frame=[])
    got, r = np.sort(h.exponents.real), reference(ps)
    assert np.max(np.abs(got - r)) > 1e-7  # visibly
    assert np.all(np.abs(got - r) <= h.errors.max()), np.c_[got, r, h.errors]
    # above the spectrum's tolerance: not a Hill answer, time stepping instead
    assert hill_spectrum(ps, FloquetSettings(method="hill")).method == "shooting"
