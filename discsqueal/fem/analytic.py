"""Exact (Bessel) transverse modes of an annular Kirchhoff plate.

The plate ``a <= r <= b`` of flexural rigidity D and mass per area rho h obeys

.. math::

    D \\nabla^4 w + \\rho h \\ddot w = 0, \\qquad
    w = R_n(r) \\cos n\\varphi \\;\\text{or}\\; R_n(r) \\sin n\\varphi,

    R_n = C_1 J_n(\\beta r) + C_2 Y_n(\\beta r) + C_3 I_n(\\beta r) + C_4 K_n(\\beta r),
    \\qquad \\beta^4 = \\rho h \\omega^2 / D.

Each edge carries two of the conditions

.. math::

    \\text{clamped: } R = R' = 0, \\qquad
    \\text{simply supported: } R = M_r = 0, \\qquad
    \\text{free: } M_r = V_r = 0,

    M_r = -D\\left[R'' + \\nu\\left(\\frac{R'}{r} - \\frac{n^2 R}{r^2}\\right)\\right],

    V_r = Q_r + \\frac{1}{r}\\frac{\\partial M_{r\\varphi}}{\\partial \\varphi}
        = -D\\left[R''' + \\frac{R''}{r} - \\frac{R'}{r^2}
          - (2-\\nu)\\frac{n^2 R'}{r^2} + (3-\\nu)\\frac{n^2 R}{r^3}\\right]

(Leissa, *Vibration of Plates*, NASA SP-160, 1969, ch. 2).  The four conditions
give a 4x4 matrix whose determinant vanishes at the natural frequencies.  It is
built in the dimensionless ``lambda = beta b`` with exponentially scaled
functions ``I_n(beta r) e^{-beta b}`` and ``K_n(beta r) e^{beta a}`` (both O(1)
on ``[a, b]``) and unit-norm rows and columns, so it stays well conditioned far
beyond ``lambda = 60``.  Kirchhoff theory itself loses accuracy once the
wavelength approaches the thickness; that is not checked here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable

import numpy as np
from scipy import optimize, special

from ..errors import ParameterError, check_choice, check_int
from ..parameters import AnnularDisc

__all__ = ["AnalyticMode", "analytic_mode", "analytic_modes", "frequency_roots"]


_C1 = np.array([-1.0, -1.0, 1.0, -1.0])  # Z_n' = (n/x) Z_n + c1 Z_{n+1}
_EPS = np.array([-1.0, -1.0, 1.0, 1.0])  # Z_n'' = -Z_n'/x + (n^2/x^2 + eps) Z_n


def bessel_basis(n: int, lam: np.ndarray | float, s: np.ndarray | float, alpha: float, kmax: int) -> np.ndarray:
    """Derivatives 0..kmax (<= 3) in ``s = r/b`` of the scaled basis.

    ``lam`` and ``s`` broadcast to a shape S; the result has shape
    ``(kmax + 1,) + S + (4,)``.  Columns: ``J_n(lam s)``, ``Y_n(lam s)``,
    ``I_n(lam s) e^{-lam}``, ``K_n(lam s) e^{lam alpha}``; the scale factors
    are constant in ``s``, so the Bessel relations hold for them unchanged.
    With ``x = lam s``:

    .. math::

        Z_n' = \\frac{n}{x} Z_n + c Z_{n+1}, \\qquad
        Z_n'' = -\\frac{Z_n'}{x} + \\Big(\\frac{n^2}{x^2} + \\epsilon\\Big) Z_n,

        Z_n''' = -\\frac{Z_n''}{x} + \\frac{Z_n'}{x^2} - \\frac{2 n^2}{x^3} Z_n
                 + \\Big(\\frac{n^2}{x^2} + \\epsilon\\Big) Z_n',

    with ``c = +1`` for I and ``-1`` otherwise, ``epsilon = -1`` for J, Y and
    ``+1`` for I, K (Bessel's equation and its derivative).
    """
    lam, s = np.broadcast_arrays(np.asarray(lam, dtype=float), np.asarray(s, dtype=float))
    x = (lam * s)[..., None]
    grow = np.exp((lam * (s - 1.0))[..., None])  # ive -> I e^{-lam}
    decay = np.exp((-lam * (s - alpha))[..., None])  # kve -> K e^{lam alpha}

    def z(v: int) -> np.ndarray:
        return np.concatenate(
            [special.jv(v, x), special.yn(v, x), special.ive(v, x) * grow, special.kve(v, x) * decay], axis=-1
        )

    Z0, Z1 = z(n), z(n + 1)
    q = n * n / x**2 + _EPS
    d1 = n / x * Z0 + _C1 * Z1
    d2 = -d1 / x + q * Z0
    d3 = -d2 / x + d1 / x**2 - 2.0 * n * n / x**3 * Z0 + q * d1
    ls = lam[..., None]
    return np.stack([Z0, d1 * ls, d2 * ls**2, d3 * ls**3][: kmax + 1])


def _edge_rows(n: int, lam: np.ndarray, s: float, alpha: float, edge: str, nu: float) -> np.ndarray:
    """The two boundary-condition rows at ``s = r/b`` (D dropped), shape ``lam.shape + (2, 4)``."""
    R, R1, R2, R3 = bessel_basis(n, lam, s, alpha, 3)
    n2 = n * n
    moment = R2 + nu * (R1 / s - n2 * R / s**2)
    shear = R3 + R2 / s - R1 / s**2 - (2 - nu) * n2 * R1 / s**2 + (3 - nu) * n2 * R / s**3
    rows = {"clamped": (R, R1), "simply_supported": (R, moment), "free": (moment, shear)}[edge]
    return np.stack(rows, axis=-2)


def _bc_matrix(disc: AnnularDisc, n: int, lam: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Row- then column-normalised boundary matrices ``lam.shape + (4, 4)`` and the column norms."""
    alpha = disc.inner_radius / disc.outer_radius
    nu = disc.material.poisson_ratio
    lam = np.asarray(lam, dtype=float)
    A = np.concatenate(
        [
            _edge_rows(n, lam, alpha, alpha, disc.inner_edge, nu),
            _edge_rows(n, lam, 1.0, alpha, disc.outer_edge, nu),
        ],
        axis=-2,
    )
    # each row to its largest entry first: the squares in its norm overflow for Bessel functions of large
    # order and argument, which made the row 0 (and the determinant a false zero); a degenerate grid point
    # (a basis function that underflows to 0 at both edges: large n at small lam) gives NaN, which the root
    # scan skips (comparisons are False)
    with np.errstate(divide="ignore", invalid="ignore"):
        A = A / np.max(np.abs(A), axis=-1, keepdims=True)
        A = A / np.linalg.norm(A, axis=-1, keepdims=True)
        cols = np.linalg.norm(A, axis=-2, keepdims=True)
        return A / cols, cols[..., 0, :]


def _det(disc: AnnularDisc, n: int, lam: np.ndarray | float) -> np.ndarray:
    with np.errstate(invalid="ignore"):  # NaN at degenerate points (see _bc_matrix)
        return np.linalg.det(_bc_matrix(disc, n, lam)[0])


def _sigma_ratio(disc: AnnularDisc, n: int, lam: np.ndarray | float) -> np.ndarray:
    sv = np.linalg.svd(_bc_matrix(disc, n, lam)[0], compute_uv=False)
    return sv[..., -1] / sv[..., 0]


def _is_root(disc: AnnularDisc, n: int, lam: float, step: float, rtol: float) -> bool:
    """Singular at ``lam`` and clearly less so half a grid step away.

    The second test rejects sign changes of round-off noise where the matrix
    is nearly singular everywhere (tiny holes at very small ``lambda``).
    """
    s0, right, left = _sigma_ratio(disc, n, np.array([lam, lam + step / 2, max(lam - step / 2, lam / 2)]))
    return bool(s0 <= rtol and s0 <= 1e-3 * min(left, right))


#: Roots already found, per (disc, n, per_spacing, rtol): the root scan is deterministic and
#: its first roots do not depend on how many are asked for, so a longer list answers shorter requests.
_ROOTS: dict = {}
#: Entries a root memo holds before it is emptied.
MEMO_SIZE = 512


def memoised_roots(store: dict, key: Any, count: int, scan: Callable[[int, Any], tuple[np.ndarray, Any]]) -> np.ndarray:
    """The first ``count`` roots from ``store[key]``, scanned (``scan(count, state)`` -> ``(roots, state)``,
    ``state`` the previous scan's or None) where the memo holds fewer; the memo keeps them read-only and
    a copy is returned.  Used by the Kirchhoff and the Mindlin frequency equations."""
    have = store.get(key)
    if have is None or have[0].size < count:
        roots, state = scan(count, None if have is None else have[1])
        roots.setflags(write=False)
        if len(store) > MEMO_SIZE:
            store.clear()
        have = store[key] = (roots, state)
    return have[0][:count].copy()


def refine_roots(f: Callable[[np.ndarray], np.ndarray], cells: list[tuple[float, float]]) -> np.ndarray:
    """The roots of the elementwise function ``f`` in the sign-change cells ``[(x0, x1), ...]``, all cells at once
    (Chandrupatla's method, :func:`scipy.optimize.elementwise.find_root`, to full precision), in the cells' order.

    An end where ``f`` is exactly zero is its cell's root; a cell the vectorised iteration does not converge in
    (a non-finite value inside it) is refined alone by Brent's method.  One evaluation of ``f`` per iteration
    for every cell: the frequency determinants' Bessel bases cost about as much for one point as for ten (the
    five-bolt disc's Mindlin roots n = 0..8, four each: 0.22 s against 0.32 s with Brent per cell, under
    cProfile; n = 0..40, eight each: 1.8 against 2.5-2.7 s).
    """
    if not cells:
        return np.zeros(0)
    from scipy.optimize import elementwise

    x0, x1 = (np.array(c, dtype=float) for c in zip(*cells))
    f01 = f(np.concatenate([x0, x1]))
    f0, f1 = f01[:x0.size], f01[x0.size:]
    inner = (f0 != 0.0) & (f1 != 0.0)
    x = np.where(f0 == 0.0, x0, x1)
    if np.any(inner):
        res = elementwise.find_root(f, (x0[inner], x1[inner]))
        xi = np.where(res.success, res.x, np.nan)
        for j in np.flatnonzero(~res.success):  # pragma: no cover - a NaN inside a cell
            a, b = x0[inner][j], x1[inner][j]
            xi[j] = optimize.brentq(lambda t: float(f(np.array([t]))[0]), a, b, xtol=1e-14 * b, rtol=1e-15)
        x[inner] = xi
    return x


def _lambda_roots(disc: AnnularDisc, n: int, count: int, *, per_spacing: int = 40, rtol: float = 1e-7) -> np.ndarray:
    """First ``count`` positive roots ``lambda = beta b`` of the frequency determinant (memoised)."""
    try:
        key = (disc, int(n), int(per_spacing), float(rtol))
        hash(key)
    except TypeError:  # pragma: no cover - an unhashable disc-like object
        return _scan_roots(disc, n, count, per_spacing=per_spacing, rtol=rtol)
    return memoised_roots(_ROOTS, key, count,
                          lambda c, _: (_scan_roots(disc, n, c, per_spacing=per_spacing, rtol=rtol), None))


def _scan_roots(disc: AnnularDisc, n: int, count: int, *, per_spacing: int = 40, rtol: float = 1e-7) -> np.ndarray:
    """First ``count`` positive roots ``lambda = beta b`` of the frequency determinant."""
    alpha = disc.inner_radius / disc.outer_radius
    spacing = math.pi / (1.0 - alpha)  # asymptotic root spacing in lambda
    step = spacing / per_spacing
    lam_limit = (count + n + 10) * 10 * spacing  # far above any of the wanted roots
    roots: list[float] = []
    lo = 1e-3 * spacing  # lambda = 0 (free-free rigid modes) is skipped
    while len(roots) < count:
        if lo > lam_limit:  # pragma: no cover - would mean a broken determinant
            raise RuntimeError(f"found only {len(roots)} of {count} roots for n = {n} below lambda = {lo:.4g}")
        grid = lo + step * np.arange(4 * per_spacing + 1)
        f = _det(disc, n, grid)
        cells = [(grid[i], grid[i + 1]) for i in np.nonzero(f[:-1] * f[1:] <= 0.0)[0]]
        # two roots inside one cell give no sign change but a dip of |det|: resample it
        g = np.abs(f)
        dips = (g[1:-1] < g[:-2]) & (g[1:-1] < g[2:]) & (f[:-2] * f[1:-1] > 0) & (f[1:-1] * f[2:] > 0)
        for i in np.nonzero(dips)[0] + 1:
            fine = np.linspace(grid[i - 1], grid[i + 1], 201)
            ff = _det(disc, n, fine)
            cells += [(fine[j], fine[j + 1]) for j in np.nonzero(ff[:-1] * ff[1:] < 0.0)[0]]
        for x in refine_roots(lambda t: _det(disc, n, t), sorted(cells)):
            if _is_root(disc, n, x, step, rtol) and (not roots or x > roots[-1] * (1 + 1e-9)):
                roots.append(x)
        lo = grid[-1]
    return np.array(roots[:count])


def _omega(disc: AnnularDisc, lam: float | np.ndarray) -> float | np.ndarray:
    b = disc.outer_radius
    return lam**2 / b**2 * math.sqrt(disc.flexural_rigidity / disc.mass_per_area)


def frequency_roots(disc: AnnularDisc, n: int, count: int) -> np.ndarray:
    """First ``count`` natural angular frequencies for ``n`` nodal diameters.

    Parameters
    ----------
    disc
        The plate; its edge conditions select the boundary matrix.
    n
        Nodal diameters, >= 0.
    count
        Number of roots, >= 1 (nodal circles ``m = 0 .. count - 1``).

    Returns
    -------
    numpy.ndarray
        Strictly increasing omegas in rad/s.  Zero-frequency rigid modes of a
        free-free disc are not included.

    Notes
    -----
    The determinant of the normalised boundary matrix is sampled on a grid of
    40 points per asymptotic root spacing ``pi / (1 - a/b)`` in ``lambda``;
    every sign change is refined (:func:`refine_roots`, all of a scan at once) and kept
    only if the matrix is singular there (smallest over largest singular value
    below 1e-7, and 1000 times below its value half a grid step away, which
    rejects round-off sign flips).  Grid dips of ``|det|`` without a sign change
    are resampled finely so that two close roots are not missed.  Very small
    holes (``a/b`` below about 1e-6) make the boundary matrix ill conditioned.

    Raises
    ------
    ParameterError
        If ``n`` or ``count`` is not an integer in range.
    """
    n = check_int("n", n, 0)
    count = check_int("count", count, 1)
    return np.asarray(_omega(disc, _lambda_roots(disc, n, count)))


@dataclass(frozen=True, eq=False)
class AnalyticMode:
    """One exact mode ``R_n(r) cos(n phi)`` (or ``sin``) at unit modal mass.

    Attributes
    ----------
    disc
        The plate.
    n, m
        Nodal diameters and root index for that ``n`` (``m = 0`` lowest); ``m``
        is the number of nodal circles for the usual edge conditions.  The
        zero-frequency rigid modes of a free-free disc are not counted.
    omega
        Natural angular frequency in rad/s.
    beta
        Wavenumber in 1/m, ``beta^4 = rho h omega^2 / D``.
    coefficients
        ``C1..C4`` of ``J_n, Y_n, I_n, K_n`` (unscaled Bessel functions of
        ``beta r``) in kg^-1/2, such that

        .. math:: \\rho h \\int_0^{2\\pi}\\!\\int_a^b w^2 \\, r\\,dr\\,d\\varphi = 1.

        The sign makes ``R`` positive just inside the outer edge.  Evaluation
        uses them rescaled by ``e^{beta b}`` and ``e^{-beta a}``, which is
        representable for ``beta b`` below about 700.

    Notes
    -----
    ``eq=False``: modes compare and hash by identity (the coefficient array
    has no scalar truth value).
    """

    disc: AnnularDisc
    n: int
    m: int
    omega: float
    beta: float
    coefficients: np.ndarray

    @property
    def frequency_hz(self) -> float:
        """Natural frequency in Hz, ``omega / (2 pi)``."""
        return self.omega / (2.0 * math.pi)

    @property
    def _scaled(self) -> np.ndarray:
        # coefficients of the scaled basis of bessel_basis (J, Y, I e^{-beta b}, K e^{beta a})
        a, b = self.disc.inner_radius, self.disc.outer_radius
        return np.asarray(self.coefficients) * np.array([1.0, 1.0, math.exp(self.beta * b), math.exp(-self.beta * a)])

    def radial(self, r: np.ndarray | float, derivative: int = 0) -> np.ndarray:
        """``d^k R_n / dr^k`` at radii ``r`` in m, ``k = derivative`` in 0..3.

        Units kg^-1/2 m^-k.  ``r`` must lie in ``[a, b]``.
        """
        k = check_int("derivative", derivative, 0, 3)
        return _radial(self.disc, self.n, self.beta, self._scaled, r, k)

    def radial_derivatives(self, r: np.ndarray | float, up_to: int = 2) -> tuple[np.ndarray, ...]:
        """``(R_n, dR_n/dr, ..., d^k R_n/dr^k)`` at radii ``r`` for ``k = up_to`` (one Bessel evaluation for all)."""
        k = check_int("up_to", up_to, 0, 3)
        a, b = self.disc.inner_radius, self.disc.outer_radius
        rr = np.asarray(r, dtype=float)
        outside = (rr < a - 1e-12 * b) | (rr > b + 1e-12 * b)
        if np.any(outside):
            raise ParameterError("r", float(rr[outside].flat[0]), "m", f"[{a:.6g}, {b:.6g}]", "radius on the disc")
        s = np.clip(rr, a, b) / b
        basis = bessel_basis(self.n, self.beta * b, s, a / b, k)
        return tuple(basis[j] @ self._scaled / b**j for j in range(k + 1))

    def shape(
        self,
        r: np.ndarray | float,
        phi: np.ndarray | float,
        kind: str = "cos",
        dr: int = 0,
        dphi: int = 0,
    ) -> np.ndarray:
        """Derivative ``d^dr/dr^dr d^dphi/dphi^dphi`` of ``R_n(r) cos(n phi)`` or ``sin``.

        ``r`` (m) and ``phi`` (rad) broadcast against each other.  ``kind="sin"``
        is invalid for ``n = 0``.
        """
        check_choice("kind", kind, ("cos", "sin"))
        if kind == "sin" and self.n == 0:
            raise ParameterError("kind", kind, "", "'cos'", "an axisymmetric (n = 0) mode has no sine partner")
        dr = check_int("dr", dr, 0, 3)
        dphi = check_int("dphi", dphi, 0)
        arg = self.n * np.asarray(phi, dtype=float) + (dphi + (3 if kind == "sin" else 0)) * math.pi / 2
        # d^k/dphi^k cos(n phi) = n^k cos(n phi + k pi/2);  sin(x) = cos(x + 3 pi/2)
        return self.radial(r, dr) * (float(self.n) ** dphi) * np.cos(arg)


def _radial(disc: AnnularDisc, n: int, beta: float, scaled: np.ndarray, r: np.ndarray | float, k: int) -> np.ndarray:
    a, b = disc.inner_radius, disc.outer_radius
    r = np.asarray(r, dtype=float)
    tol = 1e-12 * b
    outside = (r < a - tol) | (r > b + tol)
    if np.any(outside):
        raise ParameterError("r", float(r[outside].flat[0]), "m", f"[{a:.6g}, {b:.6g}]", "radius on the disc")
    s = np.clip(r, a, b) / b
    return bessel_basis(n, beta * b, s, a / b, k)[k] @ scaled / b**k


@lru_cache(maxsize=16)
def gauss_legendre(n_points: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(n_points)


def _mode(disc: AnnularDisc, n: int, m: int, lam: float) -> AnalyticMode:
    """Unit-mass, sign-fixed mode at the root ``lam`` of the frequency determinant."""
    a, b = disc.inner_radius, disc.outer_radius
    beta = lam / b
    A, cols = _bc_matrix(disc, n, lam)
    v = np.linalg.svd(A)[2][-1] / cols  # null vector in the scaled basis

    x, w = gauss_legendre(max(64, 8 * (int(lam) // 2)))
    r = 0.5 * (b - a) * x + 0.5 * (b + a)
    R = _radial(disc, n, beta, v, r, 0)
    mass = disc.mass_per_area * (2.0 if n == 0 else 1.0) * math.pi * 0.5 * (b - a) * np.sum(w * R**2 * r)
    v = v / math.sqrt(mass)
    # sign: R > 0 just inside r = b, i.e. the first non-vanishing of R(b), -R'(b), R''(b)
    scale = np.max(np.abs(R)) / math.sqrt(mass)
    for k in range(3):
        val = float(_radial(disc, n, beta, v, b, k)) * (a - b) ** k
        if abs(val) > 1e-6 * scale:
            v = v * math.copysign(1.0, val)
            break
    coeffs = v * np.array([1.0, 1.0, math.exp(-beta * b), math.exp(beta * a)])
    coeffs.setflags(write=False)
    return AnalyticMode(disc, n, m, float(_omega(disc, lam)), beta, coeffs)


def analytic_mode(disc: AnnularDisc, n: int, m: int = 0) -> AnalyticMode:
    """The exact mode with ``n`` nodal diameters and ``m`` nodal circles.

    Parameters
    ----------
    disc
        The plate.
    n
        Nodal diameters, >= 0.
    m
        Index of the root for this ``n`` (0 is the lowest), >= 0.  Rigid
        (zero-frequency) modes of a free-free disc are skipped.

    Returns
    -------
    AnalyticMode
        Scaled to unit modal mass,

        .. math::

            \\rho h \\, \\pi \\int_a^b R_n^2 \\, r\\,dr = 1 \\; (n \\ge 1), \\qquad
            \\rho h \\, 2\\pi \\int_a^b R_0^2 \\, r\\,dr = 1.

    Raises
    ------
    ParameterError
        If ``n`` or ``m`` is not a non-negative integer.
    """
    n = check_int("n", n, 0)
    m = check_int("m", m, 0)
    return _mode(disc, n, m, float(_lambda_roots(disc, n, m + 1)[m]))


def analytic_modes(disc: AnnularDisc, n_max: int = 8, m_max: int = 0) -> list[AnalyticMode]:
    """All modes with ``n <= n_max`` and ``m <= m_max``, sorted by frequency.

    Each ``n >= 1`` stands for a degenerate cos/sin pair; it is listed once.
    """
    n_max = check_int("n_max", n_max, 0)
    m_max = check_int("m_max", m_max, 0)
    modes = [
        _mode(disc, n, m, lam)
        for n in range(n_max + 1)
        for m, lam in enumerate(_lambda_roots(disc, n, m_max + 1))
    ]
    return sorted(modes, key=lambda md: md.omega)
