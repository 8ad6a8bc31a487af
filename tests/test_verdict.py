"""The disc's squeal verdict: ladder convergence, statements, the JSON contract, the heard frequency, the ladder."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from discsqueal import Operation, seo_kang_2025
from discsqueal.analysis.truncation import candidate_orders, sets_of_size, truncation_study
from discsqueal.analysis.verdict import (LadderStep, RungDoublet, SquealVerdict, UnstableMode, fixed_frame_frequency,
                                         ladder_change)
from discsqueal.floquet import FloquetSettings
from discsqueal.floquet.participation import participation
from discsqueal.floquet.timedomain import simulate
from discsqueal.reduced.doublet import doublet_reduced_model, split_omegas
from discsqueal.reduced.model import periodic_system
from discsqueal.reduced.readings import DERIVED

SYSTEM = seo_kang_2025()


def rung(modes: int, crit: float, expo: float = -1.0, cutoff: float = 1e4) -> LadderStep:
    return LadderStep(modes=modes, cutoff_hz=cutoff, critical_friction=crit, floquet_exponent=expo,
                      doublets=(RungDoublet(4, 0, crit, expo),))


def test_convergence_needs_two_small_steps_in_a_row():
    two = rung(2, 0.30, cutoff=math.nan)  # the 2x2 rung never counts
    # the issue's non-monotone n = 5 ladder: 9 -> 16 modes moves by +33 %, then back
    assert ladder_change([two, rung(9, 0.089), rung(16, 0.118)]) == math.inf  # one step is not enough
    assert ladder_change([two, rung(9, 0.089), rung(16, 0.118), rung(26, 0.083)]) == pytest.approx(0.35 / 0.83, rel=1e-9)
    ladder = [two, rung(26, 0.666), rung(39, 0.669), rung(53, 0.670)]
    assert ladder_change(ladder) == pytest.approx(0.003 / 0.669, rel=1e-9)
    # no critical friction on any rung: the exponent at the operating friction decides (floor 1 1/s)
    flat = [two, rung(9, math.nan, -46.0), rung(16, math.nan, -46.2), rung(26, math.nan, -46.1)]
    assert ladder_change(flat) == pytest.approx(0.2 / 46.2, rel=1e-9)
    # a critical friction that appears between rungs is not converged
    assert ladder_change([two, rung(9, math.nan), rung(16, 0.9), rung(26, 0.9)]) == math.inf


def test_bisection_resolution_bounds_the_critical_value_and_floors_the_change():
    """A ladder whose critical frictions fall in one bisection cell once read "converged to 0.0 %": the
    change is now at least what the bisection can resolve, and every returned value is within the bound."""
    from discsqueal.analysis.critical import bisection_resolution, critical_value
    from discsqueal.analysis.verdict import _resolved

    for xtol in (1e-3, 2.5e-4):
        res = bisection_resolution(1.0, 11, xtol)
        assert 0.25 * xtol <= res <= 0.5 * xtol
        exact = np.array([0.0839, 0.08411, 0.2605, 0.6662])
        crit = critical_value(lambda mu: 100.0 * (mu - exact[:, None]), upper=1.0, threshold=0.0, scan=11, xtol=xtol,
                              batch=exact.size)
        assert np.all(np.abs(crit - exact) <= res) and np.max(np.abs(crit - exact)) > 0.3 * res  # a bound, and tight
    res = bisection_resolution(1.0, 11, 1e-3)  # the old default: 3.9e-4, 0.47 % of 0.084
    last = rung(79, 0.083984375)
    assert _resolved(0.0, last, res) == pytest.approx(2 * res / 0.083984375) and _resolved(0.0, last, res) > 0.009
    assert _resolved(0.05, last, res) == 0.05 and _resolved(math.inf, last, res) == math.inf
    assert _resolved(0.0, rung(79, math.nan, -40.0), res) == 0.0  # exponent-based change: no bisection
    assert json.loads(json.dumps(_verdict(resolution=res).to_dict()))["resolution"] == res


def _verdict(**kw) -> SquealVerdict:
    base = dict(squeals=False, modes=39, converged=True, tolerance=0.01, change=0.004,
                ladder=(rung(2, 0.207, 12.0, math.nan), rung(26, 0.083, 60.0), rung(39, 0.080, 65.0)),
                unstable=(), friction=0.5, friction_max=1.0)
    base.update(kw)
    return SquealVerdict(**base)


def test_statements_say_it_in_words():
    u = UnstableMode(n=5, m=0, frequency_hz=7160.0, growth_rate_per_s=65.2, damping_ratio=-1.4e-3, critical_friction=0.08,
                     participation={"n=5,m=0": 0.97, "n=1,m=1": 0.03})
    s = _verdict(squeals=True, unstable=(u,)).statement()
    assert s == "squeals: n = 5, m = 0 doublet, 7.16 kHz, growth +65 1/s, critical friction 0.080 (N-mode model, 39 modes, converged to 0.4 %)"
    # an error bound above the rounding of the three decimals is said (time-stepped spectra), one below is not
    for err, words in ((1.2e-3, "critical friction 0.080 +- 0.001 (N-mode"), (1e-4, "critical friction 0.080 (N-mode")):
        final = LadderStep(modes=39, cutoff_hz=1e4, critical_friction=0.08, floquet_exponent=65.0,
                           doublets=(RungDoublet(5, 0, 0.08, 65.0, critical_friction_error=err),))
        v = _verdict(squeals=True, unstable=(u,), ladder=(rung(2, 0.207, 12.0, math.nan), rung(26, 0.083, 60.0), final))
        assert words in v.statement()
        d = json.loads(json.dumps(v.to_dict()))
        assert d["critical_friction_error"] == err and d["ladder"][-1]["doublets"]["n=5,m=0"]["critical_friction_error"] == err
    quiet = _verdict(ladder=(rung(2, 0.3, cutoff=math.nan), rung(26, 0.62, -40.0), rung(39, 0.622, -41.0)))
    assert quiet.statement().startswith("no squeal at friction 0.5; squeals from friction 0.622 (n = 4, m = 0 doublet)")
    none = _verdict(ladder=(rung(2, math.nan, -3.0, math.nan), rung(26, math.nan, -9.0), rung(39, math.nan, -9.0)),
                    converged=False, change=0.02)
    assert none.statement() == "no squeal up to friction 1 (N-mode model, 39 modes, NOT converged: last change 2.0 %)"


def test_json_contract():
    u = UnstableMode(n=5, m=0, frequency_hz=7160.0, growth_rate_per_s=65.2, damping_ratio=-1.4e-3, critical_friction=0.08,
                     participation={"n=5,m=0": 0.97})
    d = json.loads(json.dumps(_verdict(squeals=True, unstable=(u,)).to_dict()))
    assert d["squeals"] is True and d["model"] == "n-mode" and d["modes"] == 39 and d["converged"] is True
    assert d["tolerance"] == 0.01
    for step in d["ladder"]:
        assert {"modes", "critical_friction", "floquet_exponent"} <= set(step)
        assert isinstance(step["modes"], int)
    assert d["ladder"][0]["critical_friction"] == pytest.approx(0.207)
    (x,) = d["unstable"]
    assert {"n", "m", "frequency_hz", "growth_rate_per_s", "damping_ratio", "critical_friction", "participation"} <= set(x)
    assert x["participation"] == {"n=5,m=0": 0.97}
    nan = json.loads(json.dumps(_verdict(ladder=(rung(2, math.nan, -3.0, math.nan),)).to_dict()))
    assert nan["ladder"][0]["critical_friction"] is None  # null, not NaN, in JSON


def test_heard_frequency_matches_a_time_domain_signal_beside_the_pad():
    """Oracle: simulate the free response of the doublet (DOP853) and take the spectral peak of the
    displacement at a fixed point beside the pad.  A fast disc (300 rad/s) separates the
    forward and backward travelling waves by 2 n Omega / 2 pi = 382 Hz."""
    sysm = SYSTEM.with_(operation=Operation(speed=300.0))
    n = 4
    model = doublet_reduced_model(sysm, n)
    ps = periodic_system(model, omegas=split_omegas(model.omegas[0], 0.2, DERIVED.split_on), readings=DERIVED,
                         friction=0.6)
    st = FloquetSettings(steps=720, method="magnus4", over="revolution")
    part = participation(ps, settings=st)
    lam, vec = part.exponents[0], part.vectors[:, 0]
    if lam.imag < 0:
        lam, vec = np.conj(lam), np.conj(vec)
    r0, th0 = 0.12, 0.0
    K0 = ps.K_cos[0]
    f = fixed_frame_frequency(ps, model, st, vec, lam, r0, th0, frozen_frequency=float(np.sqrt(np.mean(np.diag(K0)))))
    # time domain: 40 revolutions from the real part of the Floquet mode, sampled densely
    x0 = np.real(vec)
    resp = simulate(ps, x0[:2], x0[2:] * ps.frequency_scale, 40, samples_per_period=500)
    t = resp.t
    q = resp.states[:, :2] * np.exp(resp.log_scale)[:, None]
    phi = th0 - 300.0 * t
    w = np.einsum("ji,ij->j", q, model.shapes.evaluate(np.full(t.shape, r0), phi).w) * np.exp(-lam.real * t)
    spec = np.abs(np.fft.rfft(w * np.hanning(t.size)))
    freqs = np.fft.rfftfreq(t.size, t[1] - t[0])
    peak = freqs[np.argmax(spec)]
    assert abs(peak - f) < 1.5 * (freqs[1] - freqs[0])  # within the FFT resolution (1.2 Hz)
    # and it is the travelling wave's frequency, not the material one
    assert abs(f - lam.imag / (2 * math.pi)) > 100.0


@pytest.mark.slow
def test_mode_count_ladder_of_the_issue_coarse():
    """The first rungs of the ladder in issue 10 (analytic modes, derived readings, lowest modes first):
    n = 4: 0.300, 0.403, 0.606; n = 5: 0.207, 0.173, 0.089 (2, 4, 9 modes)."""
    cand = candidate_orders(SYSTEM, n_max=12, m_max=2, f_max_hz=40000.0)
    sets = {n: sets_of_size(SYSTEM, n, cand, (2, 4, 9)) for n in (4, 5)}
    st = truncation_study(SYSTEM, doublets=(4, 5), mode_sets=sets, presets=("derived",), settings=FloquetSettings(steps=720),
                          xtol=1e-3)
    assert st.series("derived", 4)[1] == pytest.approx([0.300, 0.403, 0.606], abs=3e-3)
    assert st.series("derived", 5)[1] == pytest.approx([0.207, 0.173, 0.089], abs=3e-3)


def test_critical_friction_error_bounds_time_stepping_against_the_exact_crossing():
    """On time-stepped spectra the search brackets the noise floor's crossing (0.1 1/s), 1.4e-3 above n = 5's
    zero, more than its bracket (7.8e-4); the critical friction is the zero continued from the bracket, and its
    error bound covers what is left: piecewise k = 720 against Hill's exact zero crossing (analytic modes,
    exact at K = 0).  Without a continued zero the bound covers the floor's crossing instead."""
    from discsqueal.analysis import verdict as verdict_module
    from discsqueal.analysis.critical import bisection_resolution
    from discsqueal.reduced.model import build_reduced_model
    from discsqueal.reduced.modes import analytic_mode_set

    model = build_reduced_model(analytic_mode_set(SYSTEM.disc, [(4, 0), (5, 0), (0, 0), (1, 0), (2, 0)]),
                                SYSTEM.contact, SYSTEM.operation.speed, SYSTEM.disc.thickness)
    labels = ["n=4,m=0", "n=5,m=0"]
    res = bisection_resolution(1.0, 11, 2.5e-3)
    ds, search, thr, zeros = verdict_module._rung_search(model, labels, DERIVED,
                                                         FloquetSettings(method="piecewise", steps=720),
                                                         None, 0.5, 1.0, 2.5e-3, 11)
    assert all(z is not None for z in zeros)
    exact = [e.critical_friction for e in
             verdict_module._rung(model, labels, DERIVED, FloquetSettings(method="hill"), None, 0.5, 1.0, 1e-6, 11)]
    floor_crossing = [0.5 * (z.low + z.high) for z in zeros]
    assert floor_crossing[1] - exact[1] > 1.5 * res  # the floor's shift: the bracket alone understates it
    bounded = verdict_module._friction_errors(search, labels, thr, ds, res, zeros)
    for d, e in zip(bounded, exact):
        off = abs(d.critical_friction - e)
        assert off <= 1.5e-4  # the continued zero: the time discretisation's 9e-5 (n = 4) and 2e-5 (n = 5) left
        assert res <= d.critical_friction_error and off <= d.critical_friction_error <= res + 5e-4
    # no continued zero (e.g. a flat exponent): the floor's crossing, and a bound that covers its shift
    floored = [replace(d, critical_friction=c) for d, c in zip(ds, floor_crossing)]
    for d, e in zip(verdict_module._friction_errors(search, labels, thr, floored, res, [None, None]), exact):
        off = abs(d.critical_friction - e)
        assert res <= d.critical_friction_error and off <= d.critical_friction_error <= 3 * (off + res)
    # Hill-resolved spectra: the midpoint, and the bracket is the bound (Hill's own errors are in the judged exponent)
    hill, search, thr, zeros = verdict_module._rung_search(model, labels, DERIVED, FloquetSettings(method="hill"),
                                                           None, 0.5, 1.0, 2.5e-3, 11)
    assert zeros == (None, None)
    assert [d.critical_friction_error for d in verdict_module._friction_errors(search, labels, thr, hill, res, zeros)] \
        == [res, res]


def test_rung_on_worker_processes_gives_the_same_verdict(monkeypatch):
    """A rung's N-mode spectra computed on two local worker processes (``analyse --workers``): the scan two
    frictions per call and each search step's rows at once, the same critical frictions and exponents bit for
    bit as in this process (one BLAS thread everywhere); the workers did the spectra."""
    from discsqueal.analysis import verdict as verdict_module
    from discsqueal.reduced.model import build_reduced_model
    from discsqueal.reduced.modes import analytic_mode_set
    from discsqueal.study.executors import LocalExecutor

    model = build_reduced_model(analytic_mode_set(SYSTEM.disc, [(4, 0), (5, 0), (0, 0), (1, 0), (2, 0)]),
                                SYSTEM.contact, SYSTEM.operation.speed, SYSTEM.disc.thickness)
    labels = ["n=4,m=0", "n=5,m=0"]
    settings = FloquetSettings(method="hill")
    args = (model, labels, DERIVED, settings, None, 0.5, 1.0, 2.5e-3, 11)
    here = verdict_module._rung(*args)
    monkeypatch.setattr(verdict_module, "POOL_MIN_MODES", 2)
    tasks = []
    with LocalExecutor(2) as pool:
        real_run = pool.run

        def counting(fn, items):
            tasks.extend(items)
            return real_run(fn, items)

        pool.run = counting
        there = verdict_module._rung(*args, pool=pool)
    assert there == here
    assert all(np.isfinite(d.critical_friction) for d in here)
    assert len(tasks) >= 4 and all(t[-1] <= 1.0 for t in tasks)


def test_continued_zero_only_across_two_time_stepped_ends():
    """The floor's crossing is continued to the zero only where both ends of the bracket were time stepped: a
    Hill-resolved bracket keeps its midpoint (round-off threshold), a mixed one too (the time-stepped end is off
    by its discretisation, which a line across the narrow bracket would read as slope)."""
    from discsqueal.analysis.truncation import continued_zero

    points = {0.0: -5.0, 0.1: 0.099, 0.1002: 0.119, 0.2: 10.0}

    def methods(*m):
        return dict(zip(sorted(points), m))

    zc = continued_zero(points, methods("shooting", "shooting", "shooting", "hill"), 0.1001, 1.0)
    assert zc.zero == pytest.approx(0.1 - 0.099 / 100.0) and (zc.low, zc.high) == (0.1, 0.1002)
    assert continued_zero(points, methods("hill", "hill", "hill", "hill"), 0.1001, 1.0) is None
    assert continued_zero(points, methods("shooting", "hill", "shooting", "shooting"), 0.1001, 1.0) is None
    assert continued_zero(points, methods("shooting", "shooting", "hill", "shooting"), 0.1001, 1.0) is None


def test_fe_backed_rung_continued_zero_against_hill():
    """The same on an FE-backed 14-mode model (coarse five-bolt disc, modes below 7 kHz): piecewise k = 720 with
    the continued zero and its bound against Hill's crossing (resolved here, the reference).  The n = 5
    floor's crossing is 2.3e-3 off, the continued zero 8e-6; n = 4's is 1.1e-4 off (its discretisation),
    inside its bound."""
    from discsqueal.analysis import verdict as verdict_module
    from discsqueal.analysis.critical import bisection_resolution
    from discsqueal.analysis.pipeline import fe_stage
    from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings
    from discsqueal.parameters import BrakeSystem, seo_kang_disc
    from discsqueal.reduced.contact import default_n_time
    from discsqueal.reduced.fe_projection import fe_projection

    geometry = DiscGeometry(disc=seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=5, hole_radius=0.006,
                                                                                   pitch_radius=0.045),))
    fe = fe_stage(geometry, mesh_settings=MeshSettings(size=0.03, boundary_size=0.006), band_hz=(0.0, 7000.0))
    system = BrakeSystem(disc=geometry.disc, contact=SYSTEM.contact, operation=SYSTEM.operation)
    proj = fe_projection(fe.fe_modes, system, max_order=10, sectors=5,
                         values=fe.tabulated(system.contact, default_n_time(10, 5)))
    model = proj.model(list(range(fe.fe_modes.n_modes)))
    labels = ["n=4,m=0", "n=5,m=0"]
    res = bisection_resolution(1.0, 11, 1e-3)
    ds, search, thr, zeros = verdict_module._rung_search(model, labels, DERIVED,
                                                         FloquetSettings(method="piecewise", steps=720),
                                                         None, 0.5, 1.0, 1e-3, 11)
    bounded = verdict_module._friction_errors(search, labels, thr, ds, res, zeros)
    exact = [d.critical_friction for d in
             verdict_module._rung(model, labels, DERIVED, FloquetSettings(method="hill"), None, 0.5, 1.0, 1e-6, 11)]
    assert all(z is not None for z in zeros) and set(search.methods.values()) == {"shooting"}
    assert 0.5 * (zeros[1].low + zeros[1].high) - exact[1] > 1e-3  # the floor's crossing of n = 5
    for d, e in zip(bounded, exact):
        off = abs(d.critical_friction - e)
        assert off <= 2e-4 and off <= d.critical_friction_error <= res + 5e-4
