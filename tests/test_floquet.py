"""Oracle tests of the Floquet stage (monodromy, multipliers, exponents)."""

import json
import math

import numpy as np
import pytest
import scipy.linalg

from discsqueal.errors import ParameterError
from discsqueal.floquet import METHODS, FloquetSettings, floquet_analysis, monodromy
from discsqueal.floquet.expm import expm, expm_scaled
from discsqueal.reduced.periodic import PeriodicSystem, constant_system

ALL = [("piecewise", "left"), ("piecewise", "midpoint"), ("magnus4", "left"), ("magnus6", "left")]


def random_system(seed=0, m=2, harmonics=(0, 1, 2), amp=0.3, batch=(), period=2 * math.pi):
    """Smooth random periodic system with well-separated frequencies 2 and 3 rad/s."""
    rng = np.random.default_rng(seed)
    H = len(harmonics)
    shape = batch + (H, m, m)
    Kc, Ks, Cc, Cs = (amp * rng.standard_normal(shape) for _ in range(4))
    Kc[..., 0, :, :] += np.diag(np.arange(2.0, 2.0 + m) ** 2)
    return PeriodicSystem(period=period, harmonics=np.array(harmonics), K_cos=Kc, K_sin=Ks,
                          C_cos=Cc, C_sin=Cs, frequency_scale=2.0, reference_frequency=2.0)


def mathieu(a, q):
    r""":math:`x'' + (a - 2q\cos 2t)x = 0`, period pi."""
    return PeriodicSystem(period=math.pi, harmonics=np.array([0, 1]),
                          K_cos=np.array([[[a]], [[-2.0 * q]]]), K_sin=np.zeros((2, 1, 1)),
                          C_cos=np.zeros((2, 1, 1)), C_sin=np.zeros((2, 1, 1)))


# -- batched expm -------------------------------------------------------------
@pytest.mark.parametrize("n", [2, 4, 8, 20])
@pytest.mark.parametrize("scale", [1e-3, 0.5, 3.0, 80.0])
def test_expm_matches_scipy(n, scale):
    rng = np.random.default_rng(n)
    X = rng.standard_normal((5, n, n)) * scale / math.sqrt(n)
    ref = scipy.linalg.expm(X)
    err = np.abs(expm(X) - ref) / np.max(np.abs(ref), axis=(-2, -1), keepdims=True)
    assert np.max(err) < 1e-11


def test_expm_complex_and_scaled_overflow():
    rng = np.random.default_rng(1)
    X = rng.standard_normal((3, 3, 3)) + 1j * rng.standard_normal((3, 3, 3))
    assert np.allclose(expm(X), scipy.linalg.expm(X), rtol=1e-12, atol=1e-13)
    E, ls = expm_scaled(np.array([[2000.0, 1.0], [0.0, -5.0]]))
    assert np.isfinite(E).all() and 0.5 <= np.abs(E).max() < 1.0
    assert math.log(E[0, 0]) + ls == pytest.approx(2000.0, rel=1e-13)



# -- oracles ------------------------------------------------------------------
@pytest.mark.parametrize("method,sample", ALL)
@pytest.mark.parametrize("m", [1, 2])
def test_constant_coefficients_equal_expm(method, sample, m):
    rng = np.random.default_rng(10 + m)
    G = rng.standard_normal((6, m, m))
    K = G @ np.swapaxes(G, -1, -2) + 0.5 * np.eye(m) + 0.2 * rng.standard_normal((6, m, m))
    sign = np.array([1, -1, 1, -1, 1, 1.0])[:, None, None]  # a mix of stable and unstable points
    C = sign * 0.4 * np.eye(m) + 0.05 * rng.standard_normal((6, m, m))
    T = 1.7
    sys = constant_system(K, C, T)
    mono = monodromy(sys, FloquetSettings(steps=13, method=method, sample=sample, over="revolution"))
    ref = scipy.linalg.expm(sys.state_matrix(np.zeros(1))[:, 0] * T)
    assert np.allclose(mono.full(), ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())
    res = floquet_analysis(sys, FloquetSettings(steps=13, method=method, sample=sample, over="revolution"))
    rho = np.sort_complex(np.linalg.eigvals(ref))
    assert np.allclose(np.sort_complex(res.multipliers), rho, rtol=1e-10, atol=1e-12)
    stable = np.max(np.linalg.eigvals(sys.state_matrix(np.zeros(1))[:, 0]).real, axis=-1) <= 0
    assert (res.stable == stable).all() and 0 < stable.sum() < 6


@pytest.mark.parametrize("method,sample", ALL)
def test_liouville(method, sample):
    sys = random_system(1, m=2)
    mono = monodromy(sys, FloquetSettings(steps=200, method=method, sample=sample, over="revolution"))
    sign, logdet = np.linalg.slogdet(mono.matrix)
    logdet = logdet + 4 * mono.log_scale
    expected = sys.mean_trace() * sys.revolution_period
    tol = 1e-9 if method == "piecewise" else 1e-7  # Gauss rule on tr A
    assert sign > 0 and abs(logdet - expected) < tol * max(1.0, abs(expected))


@pytest.mark.parametrize("method,sample", ALL)
def test_conservative_system_on_unit_circle(method, sample):
    # 2-dof Hill system, C = 0, K(t) symmetric positive definite, elliptic (stable)
    K0 = np.diag([1.7, 5.3])  # omega 1.30, 2.30 rad/s: no parametric resonance with 2, 4 rad/s
    K1 = np.array([[0.2, 0.1], [0.1, -0.15]])
    K2 = np.array([[0.05, -0.08], [-0.08, 0.1]])
    z = np.zeros((3, 2, 2))
    sys = PeriodicSystem(period=math.pi, harmonics=np.arange(3), K_cos=np.stack([K0, K1, z[0]]),
                         K_sin=np.stack([z[0], z[0], K2]), C_cos=z, C_sin=z)
    assert np.all(np.linalg.eigvalsh(sys.K(np.linspace(0, math.pi, 50))) > 0)
    res = floquet_analysis(sys, FloquetSettings(steps=150, method=method, sample=sample, over="revolution"))
    assert np.max(np.abs(np.abs(res.multipliers) - 1.0)) < 1e-9
    assert res.marginal  # neutrally stable: within the round-off level of zero


MATHIEU_Q1 = {"a0": -0.45513860, "b1": -0.11024882, "a1": 1.85910807,
              "b2": 3.91702477, "a2": 4.37130098}  # Abramowitz & Stegun Table 20.1, q = 1


@pytest.mark.parametrize("name", MATHIEU_Q1)
def test_mathieu_characteristic_values(name):
    mono = monodromy(mathieu(MATHIEU_Q1[name], 1.0), FloquetSettings(steps=400, method="magnus4", over="revolution"))
    assert abs(abs(np.trace(mono.full())) - 2.0) < 2e-6


@pytest.mark.parametrize("a,stable", [(-0.8, False), (-0.3, True), (0.0, False), (1.0, False),
                                      (3.0, True), (4.1, False), (5.5, True)])
def test_mathieu_stability_intervals(a, stable):
    # stable between a_r and b_{r+1}, unstable between b_r and a_r and below a_0
    res = floquet_analysis(mathieu(a, 1.0), FloquetSettings(steps=400, method="magnus4", over="revolution"))
    # the undamped Mathieu equation is conservative: "stable" intervals are neutral (marginal)
    assert bool(not res.unstable) is stable and bool(res.marginal) is stable
    mono = monodromy(mathieu(a, 1.0), FloquetSettings(steps=400, method="magnus4", over="revolution"))
    assert bool(abs(np.trace(mono.full())) < 2.0) is stable


def _matrix_errors(method, sample, ks, sys, ref):
    return [np.max(np.abs(monodromy(sys, FloquetSettings(steps=k, method=method, sample=sample, over="revolution")).full() - ref)) for k in ks]


@pytest.mark.parametrize("method,sample,order,ks", [
    ("piecewise", "left", 1, [64, 128, 256, 512]),
    ("piecewise", "midpoint", 2, [32, 64, 128, 256]),
    ("magnus4", "left", 4, [16, 32, 64, 128]),
    ("magnus6", "left", 6, [12, 16, 24, 32]),
])
def test_convergence_order(method, sample, order, ks):
    sys = random_system(2, m=2)
    ref = monodromy(sys, FloquetSettings(steps=600, method="magnus6", over="revolution")).full()
    err = _matrix_errors(method, sample, ks, sys, ref)
    h = sys.revolution_period / np.array(ks)
    rate = np.polyfit(np.log(h), np.log(err), 1)[0]
    assert abs(rate - order) < 0.3, (rate, err)


def test_overflow_guard():
    # q'' - 1400 q' + 4.8e5 q = 0: roots 800 and 600 1/s; rho = e^1680 overflows
    sys = constant_system(np.array([[4.8e5]]), np.array([[-1400.0]]), 2.1, frequency_scale=700.0)
    res = floquet_analysis(sys, FloquetSettings(steps=720, over="revolution"))
    assert np.isfinite(res.log_multipliers).all()
    assert res.log_spectral_radius == pytest.approx(800 * 2.1, rel=1e-10)
    assert res.floquet_exponent == pytest.approx(800.0, rel=1e-10)
    assert np.isinf(res.spectral_radius) and np.isinf(res.multipliers[0])
    assert res.exponents[0].real == pytest.approx(800.0, rel=1e-10)
    # (the 600 1/s partner lies 1e-182 below: not resolvable from one product)
    assert not res.stable
    json.dumps(res.to_dict())


@pytest.mark.parametrize("method", ["piecewise", "magnus4"])
def test_batch_equals_loop(method):
    sys = random_system(3, m=2, batch=(3, 4))
    res = floquet_analysis(sys, FloquetSettings(steps=40, method=method, over="revolution"))
    assert res.floquet_exponent.shape == (3, 4) and res.multipliers.shape == (3, 4, 4)
    for i in range(3):
        for j in range(4):
            r = floquet_analysis(sys[i, j], FloquetSettings(steps=40, method=method, over="revolution"))
            assert np.allclose(r.log_multipliers, res.log_multipliers[i, j], rtol=1e-11, atol=1e-11)
            assert r.floquet_exponent == pytest.approx(res.floquet_exponent[i, j], rel=1e-11, abs=1e-12)


@pytest.mark.parametrize("method,sample", ALL)
def test_minimal_period_power(method, sample):
    sys = random_system(4, m=2, harmonics=(0, 3, 6), period=3.0)
    rev = monodromy(sys, FloquetSettings(steps=120, method=method, sample=sample, over="revolution"))
    mn = monodromy(sys, FloquetSettings(steps=120, method=method, sample=sample, over="minimal"))
    assert mn.power == 3 and mn.steps == 40 and mn.period == pytest.approx(1.0)
    P = np.linalg.matrix_power(mn.matrix, 3) * np.exp(3 * mn.log_scale - rev.log_scale)
    assert np.max(np.abs(P - rev.matrix)) < 1e-10 * np.max(np.abs(rev.matrix))
    r1 = floquet_analysis(sys, FloquetSettings(steps=120, method=method, sample=sample, over="revolution"))
    r2 = floquet_analysis(sys, FloquetSettings(steps=120, method=method, sample=sample, over="minimal"))
    assert np.allclose(np.sort_complex(r1.exponents), np.sort_complex(r2.exponents), atol=1e-9)
    assert r2.steps == 120 and r2.period == pytest.approx(3.0)


def test_minimal_period_rounds_steps_up():
    sys = random_system(4, m=1, harmonics=(0, 4), period=2.0)
    assert monodromy(sys, FloquetSettings(steps=10, over="minimal")).steps == 3


@pytest.mark.parametrize("method,sample", [("piecewise", "left"), ("piecewise", "midpoint"),
                                           ("magnus4", "left")])
def test_error_estimate_bounds_true_error(method, sample):
    sys = random_system(5, m=2)
    ref = floquet_analysis(sys, FloquetSettings(steps=600, method="magnus6", over="revolution")).floquet_exponent
    res = floquet_analysis(sys, FloquetSettings(steps=64, method=method, sample=sample, over="revolution"), error_estimate=True)
    true = abs(res.floquet_exponent - ref)
    # Richardson: asymptotically equal to the true error (x 3 conservative for piecewise-left,
    # whose multipliers converge at order 2, see FloquetResult.error_estimate)
    assert true > 0 and true <= 1.25 * res.error_estimate and res.error_estimate <= 20 * true
    assert floquet_analysis(sys, FloquetSettings(steps=64, method=method, over="revolution")).error_estimate is None


def test_result_attributes_and_dict():
    sys = random_system(6, m=2, batch=(2,))
    res = floquet_analysis(sys, FloquetSettings(steps=50, method="magnus4", over="revolution"))
    lam = res.exponents
    assert np.allclose(np.exp(lam * res.period), res.multipliers, rtol=1e-10)
    assert np.all(np.abs(lam.imag - 2.0) <= math.pi / res.period + 1e-12)  # near reference 2 rad/s
    assert np.allclose(res.floquet_exponent, lam.real.max(axis=-1))
    top = lam[..., 0]
    assert np.allclose(res.damping_ratio, -top.real / np.abs(top))
    d = json.loads(json.dumps(res.to_dict()))
    assert np.allclose(np.array(d["multipliers"])[..., 0], res.multipliers.real)
    assert d["method"] == "magnus4" and d["steps"] == 50


# -- validation ----------------------------------------------------------------
@pytest.mark.parametrize("steps", [0, -3, 2.5, "10", True, None])
def test_steps_validation(steps):
    with pytest.raises(ParameterError, match="steps"):
        monodromy(random_system(), FloquetSettings(steps=steps, over="revolution"))


@pytest.mark.parametrize("kw", [{"method": "rk4"}, {"sample": "right"}, {"form": "weird"},
                                {"over": "half"}])
def test_choice_validation(kw):
    (name, value), = kw.items()
    with pytest.raises(ParameterError, match=rf"{name} = '{value}'.*one of"):
        if name == "form":
            random_system().with_(form=value)
        else:
            FloquetSettings(steps=10, **kw)


def test_settings_handed_over_whole():
    with pytest.raises(ParameterError, match="settings"):
        floquet_analysis(random_system(), 10)


def test_methods_listed():
    assert set(METHODS) == {"piecewise", "magnus4", "magnus6", "hill"}
    with pytest.raises(ParameterError, match="method = 'interaction'.*one of"):
        FloquetSettings(method="interaction")  # retired: it converged to a biased limit (docs/model.md)


def test_damping_ratio_does_not_depend_on_which_conjugate_exponent_sorts_first():
    """A conjugate pair of multipliers gives two exponents with one real part whose imaginary parts, each
    resolved towards the reference frequency modulo 2 pi / T, differ: the damping ratio takes the one whose
    multiplier has the positive phase, whichever order (and round-off of 1e-12 in the real parts) they come in."""
    from discsqueal.floquet.result import FloquetResult

    T = 2 * np.pi / 3.0
    ref = 28738.5
    theta = 2.56496701
    pair = np.array([-9.91720629 + 1j * theta, -9.91720629 - 1j * theta, -128.48 + 2.18j, -128.48 - 2.18j])
    res = [FloquetResult(log_multipliers=lm, period=T, steps=0, method="hill", reference_frequency=ref)
           for lm in (pair, pair[[1, 0, 2, 3]], pair + np.array([0, 1e-11, 0, 0]), pair[[1, 0, 2, 3]] + 1e-11)]
    z = [float(r.damping_ratio) for r in res]
    up = res[0].exponents[0]  # the positive-phase member, resolved near ref
    assert z == [pytest.approx(-up.real / abs(up), rel=1e-14)] * 4
    lo = res[1].exponents[0]  # the other member sorts first here: its |lambda| differs by 0.55 rad/s
    assert abs(abs(lo) - abs(up)) > 0.5 and -lo.real / abs(lo) != pytest.approx(z[0], rel=1e-6)
    # a clear leader is taken as it is
    lead = FloquetResult(log_multipliers=np.array([-1.0 - 2.0j, -9.9 + 2.5j]), period=T, steps=0, method="hill",
                         reference_frequency=ref)
    e = lead.exponents[0]
    assert float(lead.damping_ratio) == pytest.approx(-e.real / abs(e), rel=1e-14)


def test_fourier_series_evaluation_against_einsum():
    """K(t), C(t) of a batched PeriodicSystem (one matrix product over the harmonics) equal the direct sum
    over the harmonics to round-off, for batched, broadcast and single systems."""
    from discsqueal.reduced.periodic import PeriodicSystem

    rng = np.random.default_rng(3)
    for batch, H, m in (((), 1, 2), ((4,), 3, 4), ((2, 3), 5, 3)):
        Kc, Ks = rng.standard_normal(batch + (H, m, m)), rng.standard_normal(batch + (H, m, m))
        Cc = rng.standard_normal((H, m, m))  # broadcast against the batch
        ps = PeriodicSystem(period=0.7, harmonics=np.arange(0, 2 * H, 2), K_cos=Kc, K_sin=Ks, C_cos=Cc,
                            C_sin=np.zeros((H, m, m)))
        t = np.linspace(-0.3, 1.1, 17)
        w = ps.harmonics * ps.omega0
        ref = sum(np.cos(w[h] * t)[:, None, None] * Kc[..., h:h + 1, :, :]
                  + np.sin(w[h] * t)[:, None, None] * Ks[..., h:h + 1, :, :] for h in range(H))
        assert ps.K(t).shape == batch + (t.size, m, m)
        assert np.allclose(ps.K(t), ref, rtol=0, atol=1e-13)
        refc = sum(np.cos(w[h] * t)[:, None, None] * Cc[h] for h in range(H))
        assert np.allclose(ps.C(t), np.broadcast_to(refc, batch + refc.shape), rtol=0, atol=1e-13)
