"""Oracle tests of the exact Bessel modes of the annular Kirchhoff plate."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import integrate, optimize, special

from discsqueal.errors import ParameterError
from discsqueal.fem.analytic import AnalyticMode, analytic_mode, analytic_modes, frequency_roots
from discsqueal.parameters import EDGE_CONDITIONS, AnnularDisc, Material, seo_kang_disc

STEEL = Material(youngs_modulus=210e9, density=7855.0, poisson_ratio=0.3)
COMBOS = list(itertools.product(EDGE_CONDITIONS, EDGE_CONDITIONS))


def unit_disc(alpha: float, inner: str = "clamped", outer: str = "free", nu: float = 0.3) -> AnnularDisc:
    mat = Material(youngs_modulus=210e9, density=7855.0, poisson_ratio=nu)
    return AnnularDisc(alpha, 1.0, min(0.01, 0.5 * (1 - alpha)), mat, inner_edge=inner, outer_edge=outer)


def lam2(disc: AnnularDisc, omega: np.ndarray | float) -> np.ndarray:
    """Nondimensional frequency omega b^2 sqrt(rho h / D)."""
    return np.asarray(omega) * disc.outer_radius**2 * math.sqrt(disc.mass_per_area / disc.flexural_rigidity)


# --------------------------------------------------------------------------- literature


def test_seo_kang_table2_frequencies():
    """Seo & Kang, Lubricants 2025, 13, 69, Table 2: (n, m=0) for n = 1..7, in Hz."""
    disc = seo_kang_disc()
    got = [round(analytic_mode(disc, n, 0).frequency_hz) for n in range(1, 8)]
    assert got == [1012, 1366, 2673, 4629, 7089, 10022, 13418]


def test_clamped_free_annulus_vogel_skinner_b_over_a_half():
    """Clamped inside, free outside, inner/outer radius 0.5, nu = 0.3.

    Values of omega b^2 sqrt(rho h / D) (b outer radius) for n = 0, 1, 2 and no
    nodal circle: 13.0, 13.3, 14.7, from Vogel & Skinner, J. Appl. Mech. 32
    (1965) 926-931, as tabulated in R. D. Blevins, *Formulas for Natural
    Frequency and Mode Shape* (1979) and transcribed in the FeenoX test
    ``tests/annulus-modal.fee`` (seamplex/feenox).  Checked to the printed
    digits.  The same table prints 18.5 for n = 3; the exact root is 18.562
    (confirmed by an independent 18-term Rayleigh-Ritz solution), so that
    entry appears truncated and is not asserted here.
    """
    disc = unit_disc(0.5)
    got = [lam2(disc, frequency_roots(disc, n, 1)[0]) for n in range(3)]
    assert [round(float(x), 1) for x in got] == [13.0, 13.3, 14.7]


def test_full_clamped_plate_limit():
    """Tiny free hole in a plate clamped at r = b -> solid clamped circular plate.

    Leissa, *Vibration of Plates*, NASA SP-160 (1969), Table 2.1 (clamped
    circular plate): omega b^2 sqrt(rho h / D) = 10.2158, 21.26, 34.88 for
    n = 0, 1, 2 without nodal circle and 39.771 for n = 0 with one.  They are
    also checked against the closed-form characteristic equation
    ``J_n(x) I_{n+1}(x) + I_n(x) J_{n+1}(x) = 0`` with ``x^2`` the parameter.
    """
    disc = unit_disc(1e-4, inner="free", outer="clamped")
    r0 = lam2(disc, frequency_roots(disc, 0, 2))
    r1 = lam2(disc, frequency_roots(disc, 1, 1))[0]
    r2 = lam2(disc, frequency_roots(disc, 2, 1))[0]
    assert round(float(r0[0]), 4) == 10.2158
    assert round(float(r0[1]), 3) == 39.771
    assert round(float(r1), 2) == 21.26
    assert round(float(r2), 2) == 34.88

    def exact(n: int, k: int) -> float:
        f = lambda x: special.jv(n, x) * special.iv(n + 1, x) + special.iv(n, x) * special.jv(n + 1, x)
        xs = np.linspace(0.5, 15.0, 3001)
        v = f(xs)
        i = np.nonzero(v[:-1] * v[1:] < 0)[0][k]
        return optimize.brentq(f, xs[i], xs[i + 1], xtol=1e-14) ** 2

    np.testing.assert_allclose([r0[0], r0[1], r1, r2], [exact(0, 0), exact(0, 1), exact(1, 0), exact(2, 0)], rtol=2e-6)


def test_narrow_clamped_annulus_is_clamped_clamped_beam():
    """First principles: a -> b, n = 0 clamped-clamped -> beam of length b - a, (4.730041)^2."""
    alpha = 0.99
    disc = unit_disc(alpha, "clamped", "clamped")
    beam = (4.730040744862704 / (1 - alpha)) ** 2
    assert lam2(disc, frequency_roots(disc, 0, 1)[0]) == pytest.approx(beam, rel=1e-5)


# --------------------------------------------------------------------------- mode invariants


def _modes_for_checks():
    cases = []
    for inner, outer in COMBOS:
        disc = unit_disc(0.2, inner, outer, nu=0.285)
        for n, m in [(0, 0), (1, 1), (2, 0), (5, 2)]:
            cases.append(pytest.param(disc, n, m, id=f"{inner}-{outer}-n{n}-m{m}"))
    return cases


def _scale(mode: AnalyticMode, r: float, k: int) -> float:
    a, b = mode.disc.inner_radius, mode.disc.outer_radius
    rmax = np.max(np.abs(mode.radial(np.linspace(a, b, 400))))
    return float(rmax * (mode.beta + (mode.n + 1) / r) ** k)


def _edge_residuals(mode: AnalyticMode, r: float, edge: str) -> list[float]:
    n, nu = mode.n, mode.disc.material.poisson_ratio
    R, R1, R2, R3 = (float(mode.radial(r, k)) for k in range(4))
    moment = R2 + nu * (R1 / r - n**2 * R / r**2)
    shear = R3 + R2 / r - R1 / r**2 - (2 - nu) * n**2 * R1 / r**2 + (3 - nu) * n**2 * R / r**3
    values = {"clamped": ((R, 0), (R1, 1)), "simply_supported": ((R, 0), (moment, 2)), "free": ((moment, 2), (shear, 3))}
    return [abs(v) / _scale(mode, r, k) for v, k in values[edge]]


@pytest.mark.parametrize("disc, n, m", _modes_for_checks())
def test_mode_invariants(disc: AnnularDisc, n: int, m: int):
    mode = analytic_mode(disc, n, m)
    a, b = disc.inner_radius, disc.outer_radius
    assert mode.n == n and mode.m == m
    assert mode.beta**4 == pytest.approx(disc.mass_per_area * mode.omega**2 / disc.flexural_rigidity, rel=1e-12)
    assert mode.frequency_hz == pytest.approx(mode.omega / (2 * math.pi))

    # unit modal mass by independent adaptive quadrature
    integral, _ = integrate.quad(lambda r: float(mode.radial(r)) ** 2 * r, a, b, limit=200, epsabs=0, epsrel=1e-12)
    assert disc.mass_per_area * math.pi * (2 if n == 0 else 1) * integral == pytest.approx(1.0, rel=1e-9)

    # boundary conditions at both edges
    res = _edge_residuals(mode, a, disc.inner_edge) + _edge_residuals(mode, b, disc.outer_edge)
    assert max(res) < 1e-8, res

    # derivatives equal central finite differences
    r = np.linspace(a, b, 9)[1:-1]
    hstep = 1e-5 * (b - a)
    for k in range(1, 4):
        fd = (mode.radial(r + hstep, k - 1) - mode.radial(r - hstep, k - 1)) / (2 * hstep)
        np.testing.assert_allclose(mode.radial(r, k), fd, rtol=0, atol=1e-7 * _scale(mode, a, k))

    # biharmonic equation del^4 R = beta^4 R, with R'''' by a finite difference of R'''
    h4 = 1e-4 * (b - a)
    R0, R1, R2, R3 = (mode.radial(r, k) for k in range(4))
    R4 = (mode.radial(r + h4, 3) - mode.radial(r - h4, 3)) / (2 * h4)
    bih = R4 + 2 * R3 / r - (1 + 2 * n**2) * R2 / r**2 + (1 + 2 * n**2) * R1 / r**3 + (n**4 - 4 * n**2) * R0 / r**4
    np.testing.assert_allclose(bih, mode.beta**4 * R0, rtol=0, atol=1e-6 * _scale(mode, a, 4))

    # deterministic sign: R positive just inside the outer edge
    assert float(mode.radial(b - 1e-3 * (b - a))) > 0


@pytest.mark.parametrize("inner, outer", COMBOS)
def test_orthogonality_across_nodal_circles(inner: str, outer: str):
    disc = unit_disc(0.2, inner, outer)
    a, b = disc.inner_radius, disc.outer_radius
    n = 2
    modes = [analytic_mode(disc, n, m) for m in range(3)]
    pairs = list(itertools.combinations_with_replacement(range(3), 2))

    def products(r: float) -> np.ndarray:
        R = [float(md.radial(r)) for md in modes]
        return np.array([R[p] * R[q] * r for p, q in pairs])

    val = integrate.quad_vec(products, a, b, epsabs=1e-14, epsrel=1e-12, limit=400)[0] * disc.mass_per_area * math.pi
    np.testing.assert_allclose(val, [1.0 if p == q else 0.0 for p, q in pairs], rtol=0, atol=1e-9)


def test_clamped_free_sign_and_high_order_conditioning():
    """R(b) > 0 for clamped-free; boundary conditions hold well past beta b = 60."""
    disc = seo_kang_disc()
    assert all(float(analytic_mode(disc, n).radial(disc.outer_radius)) > 0 for n in range(4))
    mode = analytic_mode(disc, 3, 16)
    assert mode.beta * disc.outer_radius > 60
    res = _edge_residuals(mode, disc.inner_radius, "clamped") + _edge_residuals(mode, disc.outer_radius, "free")
    assert max(res) < 1e-8, res


def test_shape_angular_factor_and_broadcasting():
    disc = seo_kang_disc()
    mode = analytic_mode(disc, 3)
    r = np.linspace(disc.inner_radius, disc.outer_radius, 5)[:, None]
    phi = np.linspace(0, 2 * np.pi, 7)[None, :]
    assert mode.shape(r, phi).shape == (5, 7)
    np.testing.assert_allclose(mode.shape(r, phi), mode.radial(r) * np.cos(3 * phi))
    np.testing.assert_allclose(mode.shape(r, phi, "sin", dr=2), mode.radial(r, 2) * np.sin(3 * phi), atol=1e-12)
    np.testing.assert_allclose(mode.shape(r, phi, dphi=1), -3 * mode.radial(r) * np.sin(3 * phi), atol=1e-12)
    np.testing.assert_allclose(mode.shape(r, phi, "sin", dphi=2), -9 * mode.radial(r) * np.sin(3 * phi), atol=1e-12)
    np.testing.assert_allclose(mode.shape(r, phi, "sin", dr=1, dphi=3), -27 * mode.radial(r, 1) * np.cos(3 * phi), atol=1e-9)
    axisym = analytic_mode(disc, 0)
    np.testing.assert_allclose(axisym.shape(r, phi), np.broadcast_to(axisym.radial(r), (5, 7)))
    np.testing.assert_allclose(axisym.shape(r, phi, dphi=1), 0.0, atol=1e-12)


# --------------------------------------------------------------------------- roots


def _brute_force_brackets(disc: AnnularDisc, n: int, lam_max: float, step: float = 2e-2) -> np.ndarray:
    """Independent scan: sign changes of the determinant built from unscaled Bessel
    functions and the difference formula for their derivatives on a grid 5x finer than the
    module's; returns the ``(k, 2)`` brackets in lambda."""
    alpha, nu = disc.inner_radius / disc.outer_radius, disc.material.poisson_ratio

    def rows(lam: np.ndarray, s: float, edge: str) -> list[np.ndarray]:
        x = (lam * s)[:, None]
        v = np.arange(n - 3, n + 4)  # orders n-3..n+3; Z^(k) = 2^-k sum_j c_j C(k,j) Z_{n-k+2j}
        F = [special.jv(v, x), special.yv(v, x), special.iv(v, x), special.kv(v, x)]
        signs = [lambda j, k: (-1) ** j, lambda j, k: (-1) ** j, lambda j, k: 1, lambda j, k: (-1) ** k]
        R, R1, R2, R3 = (
            np.stack([sum(sg(j, k) * math.comb(k, j) * f[:, 3 - k + 2 * j] for j in range(k + 1)) for f, sg in zip(F, signs)], -1)
            * (lam[:, None] / 2) ** k
            for k in range(4)
        )
        M = R2 + nu * (R1 / s - n * n * R / s**2)
        V = R3 + R2 / s - R1 / s**2 - (2 - nu) * n * n * R1 / s**2 + (3 - nu) * n * n * R / s**3
        return {"clamped": [R, R1], "simply_supported": [R, M], "free": [M, V]}[edge]

    def det(lam: np.ndarray) -> np.ndarray:
        A = np.stack(rows(lam, alpha, disc.inner_edge) + rows(lam, 1.0, disc.outer_edge), axis=1)
        A = A / np.max(np.abs(A), axis=1, keepdims=True)
        return np.linalg.det(A)

    grid = np.arange(0.5, lam_max, step)
    f = det(grid)
    idx = np.nonzero(f[:-1] * f[1:] < 0)[0]
    return np.stack([grid[idx], grid[idx + 1]], axis=-1)


@pytest.mark.parametrize(
    "inner, outer, ns",
    [("clamped", "free", range(9))] + [(i, o, (0, 1, 4)) for i, o in COMBOS if (i, o) != ("clamped", "free")],
)
def test_roots_match_brute_force_scan(inner: str, outer: str, ns):
    disc = unit_disc(0.2, inner, outer, nu=0.285)
    for n in ns:
        lam = np.sqrt(lam2(disc, frequency_roots(disc, n, 6)))
        assert np.all(np.diff(lam) > 1e-3), lam  # distinct, strictly increasing
        brackets = _brute_force_brackets(disc, n, lam[-1] + 0.5 * (lam[-1] - lam[-2]))
        assert len(brackets) == 6, (n, brackets, lam)  # none missed, none extra below the 7th
        assert np.all((brackets[:, 0] <= lam) & (lam <= brackets[:, 1])), (n, brackets, lam)


def test_analytic_modes_sorted_and_complete():
    disc = seo_kang_disc()
    modes = analytic_modes(disc, n_max=4, m_max=1)
    assert len(modes) == 10
    assert {(md.n, md.m) for md in modes} == {(n, m) for n in range(5) for m in range(2)}
    assert [md.omega for md in modes] == sorted(md.omega for md in modes)
    for n in range(5):
        om = [md.omega for md in modes if md.n == n]
        assert om[0] < om[1]
    ref = frequency_roots(disc, 2, 2)
    np.testing.assert_allclose([md.omega for md in modes if md.n == 2], ref, rtol=1e-12)


def test_free_free_skips_rigid_modes():
    disc = unit_disc(0.2, "free", "free")
    for n in (0, 1):
        lam = np.sqrt(lam2(disc, frequency_roots(disc, n, 2)))
        assert lam[0] > 1.0  # the zero-frequency rigid mode is not returned


# --------------------------------------------------------------------------- invalid input


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda d: analytic_mode(d, -1), "n"),
        (lambda d: analytic_mode(d, 1.5), "n"),
        (lambda d: analytic_mode(d, "2"), "n"),
        (lambda d: analytic_mode(d, 1, -1), "m"),
        (lambda d: frequency_roots(d, 1, 0), "count"),
        (lambda d: frequency_roots(d, -2, 3), "n"),
        (lambda d: analytic_modes(d, n_max=-1), "n_max"),
        (lambda d: analytic_modes(d, m_max=0.5), "m_max"),
        (lambda d: analytic_mode(d, 0).shape(0.1, 0.0, kind="sin"), "kind"),
        (lambda d: analytic_mode(d, 2).shape(0.1, 0.0, kind="tan"), "kind"),
        (lambda d: analytic_mode(d, 2).shape(0.1, 0.0, dr=4), "dr"),
        (lambda d: analytic_mode(d, 2).shape(0.1, 0.0, dphi=-1), "dphi"),
        (lambda d: analytic_mode(d, 2).radial(0.1, derivative=4), "derivative"),
        (lambda d: analytic_mode(d, 2).radial([0.1, 0.2]), "r"),
        (lambda d: analytic_mode(d, 2).radial(0.01), "r"),
    ],
)
def test_invalid_inputs(call, name: str):
    with pytest.raises(ParameterError) as err:
        call(seo_kang_disc())
    assert err.value.name == name
    assert str(err.value).startswith(name + " = ")


def test_high_orders_scan_without_floating_point_warnings():
    """Rows of the boundary matrix scaled to their largest entry before their norm (the squares overflowed for
    Bessel functions of large order), degenerate points (a basis function underflowing at both edges) NaN
    and skipped: no RuntimeWarning for n up to 60 (260 of them before), roots rising with n in each family."""
    import warnings

    from discsqueal.fem import analytic

    disc = seo_kang_disc()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        roots = []
        for n in (40, 50, 60):
            analytic._ROOTS.clear()  # noqa: SLF001 - scan anew, not from the memo
            roots.append(frequency_roots(disc, n, 6))
    for r in roots:
        assert r.size == 6 and np.all(np.isfinite(r)) and np.all(np.diff(r) > 0)
    assert np.all(roots[0] < roots[1]) and np.all(roots[1] < roots[2])


def test_refine_roots_all_cells_at_once_against_known_zeros():
    """refine_roots against the tabulated zeros of J0 (one call for many cells), an exact zero at a cell end,
    and an empty list."""
    from scipy import special

    from discsqueal.fem.analytic import refine_roots

    grid = np.linspace(0.5, 40.0, 200)
    f = special.j0(grid)
    cells = [(grid[i], grid[i + 1]) for i in np.flatnonzero(f[:-1] * f[1:] < 0)]
    x = refine_roots(special.j0, cells)
    np.testing.assert_allclose(x, special.jn_zeros(0, len(cells)), rtol=4e-15)
    assert len(cells) == 12
    np.testing.assert_array_equal(refine_roots(lambda t: (t - 2.0) * (t - 7.5), [(2.0, 3.0), (7.0, 7.5), (4.0, 9.0)]),
                                  [2.0, 7.5, 7.5])
    assert refine_roots(special.j0, []).size == 0
