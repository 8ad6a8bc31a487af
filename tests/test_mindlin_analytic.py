"""Analytic Mindlin modes of the annular plate: literature value, thin limit, residuals, normalisation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from discsqueal.errors import ParameterError
from discsqueal.fem.analytic import analytic_mode
from discsqueal.fem.mindlin_analytic import (
    SHEAR_FACTOR,
    cutoff_frequency,
    mindlin_frequency_roots,
    mindlin_mode,
    mindlin_modes,
)
from discsqueal.parameters import Material, seo_kang_disc

DISC = seo_kang_disc()


def _lambda2(disc, omega):
    """Frequency parameter omega b^2 sqrt(rho h / D)."""
    return omega * disc.outer_radius**2 * math.sqrt(disc.mass_per_area / disc.flexural_rigidity)


def test_clamped_circular_plate_literature_value():
    """Clamped solid circular plate, h/R = 0.1, nu = 0.3, kappa = pi^2/12: lambda^2 = 9.941.

    Source: T. Irie, G. Yamada, S. Aomura, "Natural frequencies of Mindlin
    circular plates", J. Appl. Mech. 47 (1980) 652-655, table for clamped
    plates (also listed in Liew, Wang, Xiang & Kitipornchai, "Vibration of
    Mindlin Plates", Elsevier 1998).  The solid plate is the annulus with a
    tiny free hole (a/b = 1e-4; the hole changes lambda^2 by far less than
    1e-4, checked by the Kirchhoff value 10.2158 of Leissa, NASA SP-160).
    """
    disc = DISC.with_(inner_radius=1.5e-5, thickness=0.015, inner_edge="free", outer_edge="clamped",
                      material=Material(88.9e9, 7150.0, 0.3))
    lam = _lambda2(disc, mindlin_frequency_roots(disc, 0, 1)[0])
    assert lam == pytest.approx(9.941, abs=1.5e-3)  # measured 9.94079
    thin = disc.with_(thickness=1.5e-5)
    assert _lambda2(thin, mindlin_frequency_roots(thin, 0, 1)[0]) == pytest.approx(10.2158, abs=2e-4)


def _thin_gap(disc, n, hs):
    return np.array([1 - mindlin_frequency_roots(disc.with_(thickness=h), n, 1)[0]
                     / analytic_mode(disc.with_(thickness=h), n).omega for h in hs])


def test_thin_limit_clamped_clamped_is_second_order():
    """Without a free edge Mindlin -> Kirchhoff as (h/b)^2 (shear + rotary inertia)."""
    disc = DISC.with_(outer_edge="clamped")
    hs = np.array([3e-3, 1e-3, 3e-4])
    for n in (0, 2, 6):
        gap = _thin_gap(disc, n, hs)
        assert np.all(gap > 0)  # Mindlin below Kirchhoff
        slope = np.polyfit(np.log(hs / disc.outer_radius), np.log(gap), 1)[0]
        assert 1.95 < slope < 2.05, (n, slope)  # measured 1.98-2.0


def test_thin_limit_clamped_free():
    """Paper disc (clamped-free): n = 0 approaches Kirchhoff as (h/b)^2; n >= 1 as h/b.

    The first-order term is the free-edge boundary layer (Kelvin-Tait: the
    twisting moment M_r_phi, zero for n = 0, turns into edge shear over a
    width ~ h), so the Kirchhoff free-edge condition is met only to O(h).
    """
    hs = np.array([3e-3, 1e-3, 3e-4])
    t = np.log(hs / DISC.outer_radius)
    gap0 = _thin_gap(DISC, 0, hs)
    assert 1.9 < np.polyfit(t, np.log(gap0), 1)[0] < 2.05
    for n in (2, 8):
        gap = _thin_gap(DISC, n, hs)
        slope = np.polyfit(t, np.log(gap), 1)[0]
        assert 0.9 < slope < 1.6, (n, slope)  # measured 1.2-1.4, tending to 1
        assert gap[-1] < 5e-4


def _fields(mode, x, y, kind="cos"):
    return np.array(mode.cartesian(x, y, kind))


def _pde_residual(mode, x0, y0):
    """Finite-difference residuals of the Mindlin equations, relative to their largest term."""
    d = mode.disc
    mat, h = d.material, d.thickness
    E, nu, rho = mat.youngs_modulus, mat.poisson_ratio, mat.density
    D = d.flexural_rigidity
    kGh = mode.shear_factor * E / (2 * (1 + nu)) * h
    om2 = mode.omega**2
    e = 2e-4 * d.outer_radius
    F = {(i, j): _fields(mode, x0 + i * e, y0 + j * e) for i in (-1, 0, 1) for j in (-1, 0, 1)}
    f0 = F[0, 0]
    fx = (F[1, 0] - F[-1, 0]) / (2 * e)
    fy = (F[0, 1] - F[0, -1]) / (2 * e)
    fxx = (F[1, 0] - 2 * f0 + F[-1, 0]) / e**2
    fyy = (F[0, 1] - 2 * f0 + F[0, -1]) / e**2
    fxy = (F[1, 1] - F[1, -1] - F[-1, 1] + F[-1, -1]) / (4 * e * e)
    w, tx, ty = f0
    lap = fxx + fyy
    div_x = fxx[1] + fxy[2]  # d/dx div theta
    div_y = fxy[1] + fyy[2]
    terms_x = [D * (1 - nu) / 2 * lap[1], D * (1 + nu) / 2 * div_x, kGh * (fx[0] - tx), rho * h**3 / 12 * om2 * tx]
    terms_y = [D * (1 - nu) / 2 * lap[2], D * (1 + nu) / 2 * div_y, kGh * (fy[0] - ty), rho * h**3 / 12 * om2 * ty]
    terms_w = [kGh * (lap[0] - fx[1] - fy[2]), rho * h * om2 * w]
    rot_scale = max(abs(v) for v in terms_x + terms_y)  # a component may vanish at the point
    return [abs(sum(terms_x)) / rot_scale, abs(sum(terms_y)) / rot_scale,
            abs(sum(terms_w)) / max(abs(v) for v in terms_w)]


@pytest.mark.parametrize("n,m", [(0, 0), (3, 0), (6, 1)])
def test_modes_satisfy_mindlin_equations(n, m):
    mode = mindlin_mode(DISC, n, m)
    for x0, y0 in [(0.05, 0.02), (-0.09, 0.07), (0.03, -0.13)]:  # off the nodal lines
        assert max(_pde_residual(mode, x0, y0)) < 2e-5


def test_mode_above_the_cutoff_satisfies_equations():
    """Above omega_c the second family and the shear family propagate (J, Y)."""
    fc = cutoff_frequency(DISC) / (2 * math.pi)
    om = mindlin_frequency_roots(DISC, 2, 8)
    above = int(np.argmax(om / (2 * math.pi) > fc))
    assert om[above] / (2 * math.pi) > fc and np.all(np.diff(om) > 0)
    mode = mindlin_mode(DISC, 2, above)
    d1, d2, d3 = mode.wavenumbers_sq
    assert d1 > 0 and d2 > 0 and d3 > 0
    assert max(_pde_residual(mode, 0.07, 0.04)) < 2e-5


def test_high_orders_scan_without_overflow():
    """The rows of the boundary matrix are scaled to their largest entry before their norm: for n >= 34 the
    Bessel functions' squares overflowed (a RuntimeWarning in ``discsqueal analyse plain.toml``, and a zero
    row, a false zero of the determinant).  Each family's roots rise with n."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        roots = [mindlin_frequency_roots(DISC, n, 8) for n in (34, 35, 36)]
    for r in roots:
        assert r.size == 8 and np.all(np.isfinite(r)) and np.all(np.diff(r) > 0)
    assert np.all(roots[0][:4] < roots[1][:4]) and np.all(roots[1][:4] < roots[2][:4])


def test_edge_conditions():
    """Clamped hub: w = theta = 0; free rim: M_r = M_r_phi = Q_r = 0 (finite differences in r)."""
    mode = mindlin_mode(DISC, 4, 0)
    a, b, h = DISC.inner_radius, DISC.outer_radius, DISC.thickness
    W, Tr, Tp = mode.radial(np.array([a]))
    scale = np.max(np.abs(mode.W(np.linspace(a, b, 50))))
    assert abs(W[0]) < 1e-10 * scale and abs(Tr[0]) < 1e-9 * scale / b and abs(Tp[0]) < 1e-9 * scale / b
    nu, n = DISC.material.poisson_ratio, mode.n
    e = 1e-5 * b
    r = np.array([b - 2 * e, b - e, b])
    W, Tr, Tp = mode.radial(r)
    dTr = (3 * Tr[2] - 4 * Tr[1] + Tr[0]) / (2 * e)  # one-sided, O(e^2)
    dTp = (3 * Tp[2] - 4 * Tp[1] + Tp[0]) / (2 * e)
    dW = (3 * W[2] - 4 * W[1] + W[0]) / (2 * e)
    Mr = [dTr, nu * (Tr[2] + n * Tp[2]) / b]
    Mrp = [dTp, -(Tp[2] + n * Tr[2]) / b]
    Qr = [dW, -Tr[2]]
    for t in (Mr, Mrp, Qr):
        assert abs(sum(t)) < 1e-5 * max(abs(v) for v in t) + 1e-9 * scale / b


def test_unit_modal_mass_by_cartesian_quadrature():
    """rho h w^2 + rho h^3/12 |theta|^2 integrates to 1 (independent polar-grid quadrature)."""
    a, b, h, rho = DISC.inner_radius, DISC.outer_radius, DISC.thickness, DISC.material.density
    x, wq = np.polynomial.legendre.leggauss(60)
    r = 0.5 * (b - a) * x + 0.5 * (b + a)
    phi = 2 * math.pi * np.arange(64) / 64
    R, P = np.meshgrid(r, phi, indexing="ij")
    for n, kind in [(0, "cos"), (5, "sin")]:
        w, tx, ty = mindlin_mode(DISC, n).cartesian(R * np.cos(P), R * np.sin(P), kind)
        dens = rho * h * w**2 + rho * h**3 / 12 * (tx**2 + ty**2)
        total = np.sum(0.5 * (b - a) * wq[:, None] * R * dens) * 2 * math.pi / phi.size
        assert total == pytest.approx(1.0, rel=1e-10)


def test_paper_disc_ratios_and_api():
    """Mindlin below Kirchhoff, increasingly so with n; sorted list; 5/6 stiffer than pi^2/12."""
    modes = mindlin_modes(DISC, n_max=8)
    assert [md.omega for md in modes] == sorted(md.omega for md in modes)
    ratio = {md.n: md.omega / analytic_mode(DISC, md.n).omega for md in modes}
    assert all(0.65 < ratio[n] < 0.95 for n in range(9))
    assert all(ratio[n + 1] < ratio[n] for n in range(3, 8))
    assert mindlin_mode(DISC, 6, shear_factor=5 / 6).omega > mindlin_mode(DISC, 6).omega
    assert SHEAR_FACTOR == pytest.approx(math.pi**2 / 12)
    assert mindlin_mode(DISC, 2).frequency_hz == pytest.approx(mindlin_mode(DISC, 2).omega / (2 * math.pi))


def test_bad_input():
    with pytest.raises(ParameterError):
        mindlin_mode(DISC, 1, shear_factor=0.0)
    with pytest.raises(ParameterError):
        mindlin_mode(DISC, -1)
    with pytest.raises(ParameterError):
        mindlin_mode(DISC, 1).radial(0.01)
    with pytest.raises(ParameterError):
        mindlin_mode(DISC, 0).cartesian(0.1, 0.0, "sin")


def test_root_scan_is_silent_at_degenerate_points():
    """n = 22, 8 roots on the five-bolt disc's 28 mm plate hits a grid point with a zero boundary-matrix
    column: it is skipped (NaN) without the RuntimeWarnings that once reached the CLI's stderr."""
    import warnings

    from discsqueal.files.disc import load_disc
    from pathlib import Path

    from discsqueal.fem import mindlin_analytic

    disc = load_disc(Path(__file__).resolve().parents[1] / "examples" / "discs" / "five_bolt.toml").disc
    mindlin_analytic._ROOTS.clear()  # noqa: SLF001 - the scan itself, not the memo, is under test
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        roots = mindlin_frequency_roots(disc, 22, 8)
    assert roots.size == 8 and np.all(np.diff(roots) > 0)


def test_root_memo_answers_shorter_and_longer_requests_as_the_scan(monkeypatch):
    """The memoised roots equal a fresh scan bit for bit, a shorter request is a prefix of a longer one, a longer
    one resumes the scan, and a request the memo covers does not scan again (identification asks for every
    (n, m) on two meshes)."""
    from discsqueal.fem import mindlin_analytic as ma

    ma._ROOTS.clear()  # noqa: SLF001
    p = ma._params(DISC, SHEAR_FACTOR)  # noqa: SLF001
    edges = (DISC.inner_edge, DISC.outer_edge)
    scans = []
    real = ma._scan_lam_roots  # noqa: SLF001

    def spy(*a, **kw):
        scans.append((a[3], kw.get("state") is not None))
        return real(*a, **kw)

    monkeypatch.setattr(ma, "_scan_lam_roots", spy)
    two = ma._lam_roots(p, edges, 5, 2)  # noqa: SLF001
    four = ma._lam_roots(p, edges, 5, 4)  # noqa: SLF001 - resumes the scan of the first two
    again = ma._lam_roots(p, edges, 5, 3)  # noqa: SLF001
    assert scans == [(2, False), (4, True)]
    fresh = real(p, edges, 5, 4)[0][:4]
    assert np.array_equal(four, fresh) and np.array_equal(two, fresh[:2]) and np.array_equal(again, fresh[:3])
    again[0] = -1.0  # a copy: the memo is not changed through a result
    assert ma._lam_roots(p, edges, 5, 1)[0] == fresh[0]  # noqa: SLF001
    assert mindlin_mode(DISC, 5, 1).omega == pytest.approx(mindlin_frequency_roots(DISC, 5, 2)[1], rel=1e-15)
