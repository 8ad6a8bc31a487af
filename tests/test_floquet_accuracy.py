"""Oracle tests of the checked error estimate, the full (multiple-shooting) spectrum and piecewise systems."""

import json
import math

import numpy as np
import pytest
import scipy.linalg

from discsqueal import seo_kang_2025
from discsqueal.errors import ParameterError
from discsqueal.floquet import FloquetSettings, floquet_analysis
from discsqueal.floquet.reference import reference_monodromy
from discsqueal.floquet.result import log_multipliers
from discsqueal.floquet.shooting import product_eigen
from discsqueal.floquet.spectrum import floquet_spectrum, floquet_spectrum_qr
from discsqueal.reduced.doublet import doublet_reduced_model, doublet_system
from discsqueal.reduced.periodic import PeriodicSystem, piecewise_system, sampled_system
from discsqueal.reduced.readings import DERIVED, PAPER


# -- the error estimate on the paper's doublet ---------------------------------------------------
@pytest.fixture(scope="module")
def doublets():
    bs = seo_kang_2025()
    return {n: doublet_reduced_model(bs, n) for n in (1, 4, 7)}


# per method: points of the paper's doublet and step counts (n, readings, friction, steps)
CASES = {
    "piecewise": [(4, PAPER, 0.24, 2880), (4, DERIVED, 0.45, 1440), (7, DERIVED, 0.6, 720), (1, PAPER, 0.25, 720)],
    "magnus4": [(4, DERIVED, 0.45, 1440), (7, DERIVED, 0.6, 1440), (4, PAPER, 0.24, 2880), (1, PAPER, 0.25, 5760)],
    "magnus6": [(4, PAPER, 0.25, 11520), (7, DERIVED, 0.6, 23040), (1, PAPER, 0.25, 5760)],
}


@pytest.mark.parametrize("method", list(CASES))
def test_estimate_bounds_error_within_10x(doublets, method):
    bs = seo_kang_2025()
    resolved = 0
    for n, rd, mu, steps in CASES[method]:
        ps = doublet_system(bs, n, 0.2, readings=rd, friction=mu, model=doublets[n])
        # reference: 4th-order Magnus at 2^17 steps, itself checked against DOP853 at rtol 1e-12
        # in benchmarks/floquet_error_estimates.py (agreement 1e-9 1/s or better)
        ref = float(floquet_analysis(ps, FloquetSettings(steps=2**17, method="magnus4")).floquet_exponent)
        res = floquet_analysis(ps, FloquetSettings(steps=steps, method=method), error_estimate=True)
        act = abs(float(res.floquet_exponent) - ref)
        est = float(res.error_estimate)
        if np.isinf(est):
            assert res.verdict == "unresolved"
            continue
        resolved += 1
        assert act > 1e-9 and act <= est <= 10 * act, (n, steps, est, act)
    assert resolved >= 2


@pytest.mark.parametrize("harmonics", [2, 12])
@pytest.mark.parametrize("n, rd, mu", [(4, PAPER, 0.24), (4, DERIVED, 0.45), (7, DERIVED, 0.6), (1, PAPER, 0.25)])
def test_hill_estimate_bounds_error(doublets, n, rd, mu, harmonics):
    """Hill's K vs K + 4 estimate bounds the error against magnus4 at 2^17 steps (itself within 2e-9 1/s of
    DOP853) and is no more pessimistic than 10x, or than the 1e-6 relative it was refined to where the actual
    error is below the reference's accuracy (benchmarks/floquet_error_estimates.py --methods hill)."""
    bs = seo_kang_2025()
    ps = doublet_system(bs, n, 0.2, readings=rd, friction=mu, model=doublets[n])
    ref = float(floquet_analysis(ps, FloquetSettings(steps=2**17, method="magnus4")).floquet_exponent)
    res = floquet_analysis(ps, FloquetSettings(method="hill", harmonics=harmonics), error_estimate=True)
    x, est = float(res.floquet_exponent), float(res.error_estimate)
    act = abs(x - ref)
    assert math.isfinite(est) and act <= est + 2e-9, (act, est)
    assert est <= max(10 * act, 1e-6 * abs(x) + 1e-9), (act, est)


def test_resonant_ladder_is_unresolved_not_confident(doublets):
    # the issue: magnus4 at 5760 steps, n = 1 printed +-2.2e-7 with an error of 5.8e-4 (a step
    # resonance (w1 + w2) h = 2 pi biases k, k/2, k/4 alike)
    bs = seo_kang_2025()
    ps = doublet_system(bs, 1, 0.2, readings=PAPER, friction=0.25, model=doublets[1])
    res = floquet_analysis(ps, FloquetSettings(steps=5760, method="magnus4"), error_estimate=True)
    assert res.verdict == "unresolved" and np.isinf(res.error_estimate)
    # with room to raise the steps the estimate resolves it, and is right
    raised = floquet_analysis(ps, FloquetSettings(steps=5760, method="magnus4", max_steps=200000), error_estimate=True)
    ref = float(floquet_analysis(ps, FloquetSettings(steps=2**17, method="magnus4")).floquet_exponent)
    assert raised.verdict == "stable" and int(raised.steps_used) > 5760
    assert abs(float(raised.floquet_exponent) - ref) <= float(raised.error_estimate)


def test_magnus6_refused_or_raised(doublets):
    bs = seo_kang_2025()
    ps = doublet_system(bs, 4, 0.2, readings=PAPER, friction=0.25, model=doublets[4])
    with pytest.raises(ParameterError, match=r"magnus6.*\|A\| h <= 8"):
        floquet_analysis(ps, FloquetSettings(steps=720, method="magnus6"))
    res = floquet_analysis(ps, FloquetSettings(steps=720, method="magnus6", max_steps=20000), error_estimate=True)
    assert res.steps > 720 and res.verdict == "unstable"
    assert abs(float(res.floquet_exponent) - 0.8827729865) < 1e-5  # DOP853, rtol 1e-12


def test_verdict_unresolved_for_infinite_error():
    from discsqueal.floquet import verdict

    assert list(verdict(np.array([1.0, -1.0, 0.0]), np.array([np.inf, 0.1, np.nan]), 0.0)) == \
        ["unresolved", "stable", "marginal"]


def test_reference_monodromy_dop853_matches_magnus4():
    # Mathieu a = 3, q = 1 (stable, conservative): both integrators put the multipliers on |rho| = 1
    sys = PeriodicSystem(period=math.pi, harmonics=np.array([0, 1]), K_cos=np.array([[[3.0]], [[-2.0]]]),
                         K_sin=np.zeros((2, 1, 1)), C_cos=np.zeros((2, 1, 1)), C_sin=np.zeros((2, 1, 1)))
    m = reference_monodromy(sys, 1e-12)
    lm = log_multipliers(m)
    r = floquet_analysis(sys, FloquetSettings(steps=400, method="magnus4"))
    assert np.allclose(np.sort(np.abs(lm.imag)), np.sort(np.abs(r.log_multipliers.imag)), atol=1e-8)
    assert np.max(np.abs(lm.real)) < 1e-9


# -- the full spectrum ----------------------------------------------------------------------------
def stiff_second_order(seed=0, T=1.0):
    r"""q'' + C q' + K q = 0 with constant K, C under a random similarity: exact exponents from eig.

    Damping spread makes the multipliers span more than 60 orders of magnitude over T.
    """
    rng = np.random.default_rng(seed)
    m = 4
    zeta_w = np.array([-1.0, 2.0, 80.0, 180.0])  # 2 Re(lambda) = -c_i: growth 1, decay -1 ... -45
    w = np.array([3.0, 7.0, 11.0, 19.0])
    C0 = np.diag(zeta_w)
    K0 = np.diag(w**2 + (zeta_w / 2) ** 2)
    S = np.eye(m) + 0.3 * rng.standard_normal((m, m))
    Si = np.linalg.inv(S)
    K, C = S @ K0 @ Si, S @ C0 @ Si
    A = np.block([[np.zeros((m, m)), np.eye(m)], [-K, -C]])
    return K, C, np.sort(np.linalg.eigvals(A).real)[::-1]


def test_stiff_constant_spectrum_every_exponent():
    K, C, exact = stiff_second_order()
    T = 1.6
    from discsqueal.reduced.periodic import constant_system

    sys = constant_system(K, C, T, frequency_scale=10.0, reference_frequency=10.0)
    spread = (exact[0] - exact[-1]) * T / math.log(10.0)
    assert spread > 60  # multipliers over more than 60 orders of magnitude
    spec = floquet_spectrum(sys, FloquetSettings(steps=64, method="magnus4"))
    assert np.all(spec.resolved)
    assert np.allclose(spec.exponents, exact, rtol=1e-6, atol=1e-9)
    assert np.all(np.abs(spec.exponents - exact) <= spec.error + 1e-12)
    # one product: the small ones are flagged, not silently wrong
    one = floquet_analysis(sys, FloquetSettings(steps=64, method="magnus4"))
    assert one.resolved[0] and not np.all(one.resolved)
    wrong = np.abs(one.exponents.real - exact) > 1e-6 * np.abs(exact)
    assert not np.any(wrong & one.resolved)
    full = floquet_analysis(sys, FloquetSettings(steps=64, method="magnus4", spectrum="full"))
    assert np.all(full.resolved) and np.allclose(full.exponents.real, exact, rtol=1e-6)
    assert full.floquet_exponent == pytest.approx(exact[0], rel=1e-10)


def lyapunov_transformed(T=2.0, seed=3):
    r"""x = L(t) y, y' = B y (B constant, stiff): A(t) = L' L^{-1} + L B L^{-1}, exponents = eig(B).

    With :math:`L(t) = \exp(S\sin\omega t)`, L is periodic and invertible (a Lyapunov transformation),
    so the Floquet exponents of A are exactly the eigenvalues of B.
    """
    rng = np.random.default_rng(seed)
    S = 0.3 * rng.standard_normal((4, 4))
    lam = np.array([0.8, -4.0, -35.0, -80.0])
    V = np.eye(4) + 0.3 * rng.standard_normal((4, 4))
    B = V @ np.diag(lam) @ np.linalg.inv(V)
    return S, B, lam


def test_stiff_periodic_spectrum_liouville_and_lyapunov():
    # first-order x' = A(t) x with A = L' L^-1 + L B L^-1 for the periodic Lyapunov transformation
    # L(t) = I + N sin(wt), N = u v^T with v.u = 0 (so N^2 = 0 and L^-1 = I - N sin wt): the Floquet
    # exponents are exactly eig(B); step propagators by 4th-order Magnus, eigenvalues by shooting
    from discsqueal.floquet.integrators import batched_expm_scaled
    from discsqueal.floquet.shooting import group_factors

    rng = np.random.default_rng(3)
    lam = np.array([0.8, -4.0, -35.0, -80.0])
    V = np.eye(4) + 0.3 * rng.standard_normal((4, 4))
    B = V @ np.diag(lam) @ np.linalg.inv(V)
    u = rng.standard_normal(4)
    v = rng.standard_normal(4)
    v -= (v @ u) / (u @ u) * u
    Nm = 0.8 * np.outer(u, v) / np.linalg.norm(u) / np.linalg.norm(v)
    T, k = 2.0, 1600
    w, h = 2 * math.pi / T, T / k

    def A(t):
        s, c = np.sin(w * t)[:, None, None], np.cos(w * t)[:, None, None]
        L, Li = np.eye(4) + Nm * s, np.eye(4) - Nm * s
        return (Nm * w * c) @ Li + L @ B @ Li

    t0 = h * np.arange(k)
    A1, A2 = A(t0 + (0.5 - math.sqrt(3) / 6) * h), A(t0 + (0.5 + math.sqrt(3) / 6) * h)
    E, ls = batched_expm_scaled(0.5 * h * (A1 + A2) + math.sqrt(3) / 12 * h * h * (A2 @ A1 - A1 @ A2))
    F, lF, _ = group_factors(E, ls)
    pe = product_eigen(F, lF)
    expo = pe.log_values.real / T
    assert (lam[0] - lam[-1]) * T / math.log(10) > 60  # multipliers over 70 orders of magnitude
    assert np.allclose(expo, np.sort(lam)[::-1], rtol=1e-6)
    # Liouville: the sum of the exponents is the mean trace of A (= trace B)
    assert np.sum(expo) == pytest.approx(np.trace(B), rel=1e-8)


def test_equal_moduli_separated_conservative_nmode():
    # conservative 3-mode Hill system: every exponent is 0; the QR iteration could not separate
    # equal moduli (read up to 0.09 1/s on the N-mode models), shooting separates them by phase
    K0 = np.diag([1.7, 5.3, 9.1])
    K1 = 0.1 * np.array([[1.0, 0.5, 0.2], [0.5, -1.0, 0.3], [0.2, 0.3, 0.4]])
    z = np.zeros((2, 3, 3))
    sys = PeriodicSystem(period=math.pi, harmonics=np.arange(2), K_cos=np.stack([K0, K1]), K_sin=z, C_cos=z,
                         C_sin=z, reference_frequency=2.0)
    st = FloquetSettings(steps=400, method="magnus4")
    spec = floquet_spectrum(sys, st)
    assert np.max(np.abs(spec.exponents)) < 1e-9 and np.all(spec.resolved)
    qr = floquet_spectrum_qr(sys, st)
    assert np.max(np.abs(qr.exponents)) > 100 * np.max(np.abs(spec.exponents))  # the baseline's defect
    d = json.loads(json.dumps(spec.to_dict()))
    assert d["method"] == "shooting" and len(d["exponents"]) == 6


def test_full_spectrum_netcdf_ready(tmp_path):
    K, C, exact = stiff_second_order()
    from discsqueal.reduced.periodic import constant_system

    sys = constant_system(K[None], C[None], 1.6, frequency_scale=10.0, reference_frequency=10.0)
    res = floquet_analysis(sys, FloquetSettings(steps=64, method="magnus4", spectrum="full"), error_estimate=True)
    ds = res.to_xarray(dims=("point",))
    ds.to_netcdf(tmp_path / "r.nc", engine="netcdf4")
    import xarray as xr

    back = xr.open_dataset(tmp_path / "r.nc")
    assert np.allclose(back["exponent_real"].values[0], exact, rtol=1e-6)
    assert back["resolved"].values.all()
    json.dumps(res.to_dict())


# -- piecewise and sampled coefficients ---------------------------------------------------------------
def meissner_monodromy(a, b, T=2 * math.pi):
    r"""Closed form for x'' + (a + b sgn cos t) x = 0: product of the exact 2x2 segment propagators."""
    def P(k2, d):
        if k2 > 0:
            k = math.sqrt(k2)
            return np.array([[math.cos(k * d), math.sin(k * d) / k], [-k * math.sin(k * d), math.cos(k * d)]])
        k = math.sqrt(-k2)
        return np.array([[math.cosh(k * d), math.sinh(k * d) / k], [k * math.sinh(k * d), math.cosh(k * d)]])

    q = T / 4
    return P(a + b, q) @ P(a - b, 2 * q) @ P(a + b, q)


@pytest.mark.parametrize("a,b", [(1.0, 0.5), (0.3, 1.2), (2.5, 2.0), (0.25, 0.05)])
def test_meissner_exact(a, b):
    T = 2 * math.pi
    sys = piecewise_system([T / 4, T / 2, T / 4], [[[a + b]], [[a - b]], [[a + b]]], np.zeros((3, 1, 1)))
    M = meissner_monodromy(a, b)
    res = floquet_analysis(sys, FloquetSettings(), error_estimate=True)
    rho = np.linalg.eigvals(M)
    assert np.allclose(np.sort(np.log(np.abs(rho))) / T, np.sort(res.exponents.real), atol=1e-12)
    assert res.method == "segments" and res.steps == 3
    stable = bool(abs(np.trace(M)) < 2)
    assert (res.verdict in ("stable", "marginal")) is stable
    assert float(res.error_estimate) < 1e-10
    # the step methods on the same coefficients converge to it only at order 1 (jumps)
    ss = sampled_system(T, sys.K(np.arange(255) * T / 255), np.zeros((255, 1, 1)))
    approx = floquet_analysis(ss, FloquetSettings(steps=2000, method="magnus4"))
    assert abs(approx.floquet_exponent - res.floquet_exponent) > 1e-8


def test_piecewise_damped_liouville_and_reference():
    rng = np.random.default_rng(2)
    S = 5
    d = rng.uniform(0.1, 0.5, S)
    G = rng.standard_normal((S, 2, 2))
    K = G @ np.swapaxes(G, -1, -2) + np.eye(2)
    C = 0.3 * rng.standard_normal((S, 2, 2)) + 0.2 * np.eye(2)
    sys = piecewise_system(d, K, C)
    res = floquet_analysis(sys, FloquetSettings(spectrum="full"))
    # Liouville: sum of exponents = mean trace of A = -sum d_i tr C_i / T
    assert np.sum(res.exponents.real) == pytest.approx(float(sys.mean_trace()), rel=1e-10)
    ref = log_multipliers(reference_monodromy(sys, 1e-12))
    assert np.allclose(np.sort(ref.real), np.sort(res.log_multipliers.real), atol=1e-9)


def test_sampled_system_interpolates_smooth_coefficients():
    # samples of a Mathieu-type K(t) reproduce the Fourier system exactly
    T = math.pi
    t = np.arange(9) * T / 9
    K = (3.0 - 2.0 * np.cos(2 * t))[:, None, None]
    ss = sampled_system(T, K, np.zeros_like(K))
    ref = PeriodicSystem(period=T, harmonics=np.array([0, 1]), K_cos=np.array([[[3.0]], [[-2.0]]]),
                         K_sin=np.zeros((2, 1, 1)), C_cos=np.zeros((2, 1, 1)), C_sin=np.zeros((2, 1, 1)))
    st = FloquetSettings(steps=300, method="magnus4")
    a = floquet_analysis(ss, st)
    b = floquet_analysis(ref, st)
    assert np.allclose(a.log_multipliers, b.log_multipliers, atol=1e-10)


@pytest.mark.parametrize("kw", [dict(durations=[1.0, -1.0]), dict(durations=[]), dict(K=np.ones((3, 2, 2)))])
def test_piecewise_bad_input(kw):
    args = dict(durations=[1.0, 1.0], K=np.ones((2, 1, 1)), C=np.zeros((2, 1, 1)))
    args.update(kw)
    with pytest.raises(ParameterError):
        piecewise_system(args["durations"], args["K"], args["C"])


def test_spectrum_runs_with_blas_pinned(monkeypatch):
    """The N-mode spectra run with BLAS on one thread (discsqueal.threads): with two threads the five-bolt
    verdict's 35- to 79-mode spectra were slower on an idle 2-core machine and far slower on a busy one."""
    from threadpoolctl import threadpool_info

    from discsqueal.floquet import shooting, spectrum

    seen = []
    real = shooting.product_eigen

    def spy(*a, **k):
        seen.append({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})
        return real(*a, **k)

    monkeypatch.setattr(spectrum, "product_eigen", spy)
    K0 = np.diag([1.7, 5.3, 9.1])
    K1 = 0.1 * np.array([[1.0, 0.5, 0.2], [0.5, -1.0, 0.3], [0.2, 0.3, 0.4]])
    z = np.zeros((2, 3, 3))
    sys = PeriodicSystem(period=math.pi, harmonics=np.arange(2), K_cos=np.stack([K0, K1]), K_sin=z, C_cos=z,
                         C_sin=z, reference_frequency=2.0)
    floquet_spectrum(sys, FloquetSettings(steps=64, method="magnus4"))
    assert seen == [{1}]
