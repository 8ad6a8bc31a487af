r"""Exact (Bessel) flexural modes of an annular Reissner-Mindlin plate.

Deflection :math:`w` and rotations :math:`\theta` with the in-plane
displacement :math:`u = -z\,\theta` (so :math:`\theta \to \nabla w` in the
Kirchhoff limit) obey, at angular frequency :math:`\omega`,

.. math::

    D\Big[\tfrac{1-\nu}{2}\nabla^2\theta + \tfrac{1+\nu}{2}\nabla(\nabla\!\cdot\theta)\Big]
        + \kappa G h\,(\nabla w - \theta) + \rho I \omega^2 \theta = 0,
    \qquad
    \kappa G h\,\nabla\!\cdot(\nabla w - \theta) + \rho h \omega^2 w = 0,

with :math:`D = E h^3/(12(1-\nu^2))`, :math:`G = E/(2(1+\nu))`,
:math:`I = h^3/12` and the shear correction factor :math:`\kappa`
(:data:`SHEAR_FACTOR` :math:`= \pi^2/12`, Mindlin's value from the lowest
thickness-shear frequency; 5/6 is Reissner's).  With
:math:`k^4 = \rho h\omega^2/D`, :math:`R = h^2/12`, :math:`S = D/(\kappa G h)`
the solution (Mindlin & Deresiewicz 1954; Irie, Yamada & Aomura, J. Appl. Mech.
47, 1980) is :math:`w = w_1 + w_2`,
:math:`\theta = g_1\nabla w_1 + g_2\nabla w_2 - \operatorname{curl}(H\,e_z)`, where

.. math::

    (\nabla^2 + \delta_i^2)\, w_i = 0, \quad (\nabla^2 + \delta_3^2) H = 0, \quad
    g_i = 1 - \frac{k^4 S}{\delta_i^2},

    \delta_{1,2}^2 = \frac{k^4}{2}\Big[R + S \pm \sqrt{(R - S)^2 + 4/k^4}\Big], \qquad
    \delta_3^2 = \frac{2 (k^4 R - 1/S)}{1 - \nu}.

:math:`\delta_1^2 > 0` always (J, Y); :math:`\delta_2^2` and :math:`\delta_3^2`
are negative (I, K of :math:`|\delta| r`) below the thickness-shear cut-off
:math:`\omega_c^2 = \kappa G h / (\rho I)` (:func:`cutoff_frequency`) and
positive (J, Y) above it.  For :math:`w = W(r)\cos n\varphi`:
:math:`\theta_r = \Theta_r(r)\cos n\varphi`,
:math:`\theta_\varphi = \Theta_\varphi(r)\sin n\varphi`,

.. math::

    W = \sum_i W_i, \quad
    \Theta_r = \sum_i g_i W_i' + \frac{n}{r} h, \quad
    \Theta_\varphi = -\frac{n}{r}\sum_i g_i W_i - h'.

Edges: clamped :math:`W = \Theta_r = \Theta_\varphi = 0`; free
:math:`M_r = M_{r\varphi} = Q_r = 0`; (hard) simply supported
:math:`W = M_r = \Theta_\varphi = 0`, with

.. math::

    M_r \propto \Theta_r' + \nu\frac{\Theta_r + n\Theta_\varphi}{r}, \quad
    M_{r\varphi} \propto \Theta_\varphi' - \frac{\Theta_\varphi + n\Theta_r}{r}, \quad
    Q_r \propto W' - \Theta_r.

Six conditions on six coefficients give a 6x6 determinant; for ``n = 0`` the
shear family decouples (pure twist, :math:`\theta_\varphi` only, above the
cut-off) and the flexural 4x4 system of ``w, theta_r`` is solved.  The matrix
uses exponentially scaled I, K (as :mod:`discsqueal.fem.analytic`) and unit
rows and columns; roots are bracketed on a grid in :math:`\delta_1 b`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_choice, check_int, check_range
from ..parameters import AnnularDisc
from .analytic import bessel_basis, gauss_legendre, memoised_roots, refine_roots

__all__ = ["SHEAR_FACTOR", "MindlinMode", "cutoff_frequency", "mindlin_frequency_roots", "mindlin_mode", "mindlin_modes"]

#: Mindlin's shear correction factor pi^2/12 = 0.8225 (matches the exact first
#: thickness-shear frequency); Reissner's 5/6 is the other common choice.
SHEAR_FACTOR = math.pi**2 / 12.0


@dataclass(frozen=True)
class _Params:
    """Dimensionless plate parameters (lengths in units of b)."""

    alpha: float  # a / b
    R: float  # h^2 / (12 b^2)
    S: float  # D / (kappa G h b^2)
    nu: float
    omega_scale: float  # omega = sqrt(K4) * omega_scale, K4 = k^4 b^4


def _params(disc: AnnularDisc, kappa: float) -> _Params:
    kappa = check_range("shear_factor", kappa, 0.0, 1.0, lo_open=True)
    mat, b, h = disc.material, disc.outer_radius, disc.thickness
    G = mat.youngs_modulus / (2.0 * (1.0 + mat.poisson_ratio))
    D = disc.flexural_rigidity
    return _Params(disc.inner_radius / b, h * h / (12 * b * b), D / (kappa * G * h * b * b), mat.poisson_ratio,
                   math.sqrt(D / disc.mass_per_area) / b**2)


def _k4_from_lam1(p: _Params, lam1: np.ndarray) -> np.ndarray:
    """K4 = (k b)^4 at which delta_1 b = lam1 (flexural branch, stable root)."""
    x = np.asarray(lam1, dtype=float) ** 2
    q = x * (p.R + p.S) + 1.0
    return 2.0 * x * x / (q + np.sqrt(x * x * (p.R - p.S) ** 2 + 2.0 * x * (p.R + p.S) + 1.0))


def _deltas(p: _Params, K4: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dimensionless (delta_i b)^2, i = 1, 2, 3 (negative: evanescent)."""
    d1 = 0.5 * K4 * (p.R + p.S + np.sqrt((p.R - p.S) ** 2 + 4.0 / K4))
    d2 = (K4 * K4 * p.R * p.S - K4) / d1  # product of the roots / d1: no cancellation
    d3 = 2.0 * (K4 * p.R - 1.0 / p.S) / (1.0 - p.nu)
    return d1, d2, d3


def _family(n: int, dsq: np.ndarray, s: float | np.ndarray, alpha: float, kmax: int = 2) -> np.ndarray:
    """Derivatives 0..kmax in s of the two solutions of (lap + dsq) Z = 0: shape (kmax+1,) + S + (2,)."""
    lam = np.sqrt(np.abs(dsq))
    B = bessel_basis(n, lam, s, alpha, kmax)
    prop = np.asarray(dsq > 0)[..., None]
    return np.where(prop, B[..., 0:2], B[..., 2:4])


def _columns(p: _Params, n: int, K4: np.ndarray, s: float | np.ndarray) -> dict[str, np.ndarray]:
    """W, W_s, Th_r, Th_r_s, Th_p, Th_p_s (Theta times b) of the 6 (n = 0: 4) basis solutions.

    Each entry has shape ``K4.shape + (6,)``; columns: family 1 (J, Y),
    family 2, shear family (J, Y or scaled I, K).
    """
    K4 = np.asarray(K4, dtype=float)
    d1, d2, d3 = _deltas(p, K4)
    s = np.asarray(s, dtype=float)
    out = {k: [] for k in ("W", "Ws", "Tr", "Trs", "Tp", "Tps")}
    for dsq in (d1, d2):
        Z, Zs, Zss = _family(n, dsq, s, p.alpha)
        g = (1.0 - K4 * p.S / dsq)[..., None]
        out["W"].append(Z)
        out["Ws"].append(Zs)
        out["Tr"].append(g * Zs)
        out["Trs"].append(g * Zss)
        out["Tp"].append(-g * n * Z / s[..., None])
        out["Tps"].append(-g * n * (Zs / s[..., None] - Z / s[..., None] ** 2))
    if n > 0:
        H, Hs, Hss = _family(n, d3, s, p.alpha)
        zero = np.zeros_like(H)
        out["W"].append(zero)
        out["Ws"].append(zero)
        out["Tr"].append(n * H / s[..., None])
        out["Trs"].append(n * (Hs / s[..., None] - H / s[..., None] ** 2))
        out["Tp"].append(-Hs)
        out["Tps"].append(-Hss)
    return {k: np.concatenate(v, axis=-1) for k, v in out.items()}


def _edge_rows(p: _Params, n: int, K4: np.ndarray, s: float, edge: str) -> list[np.ndarray]:
    c = _columns(p, n, K4, s)
    Mr = c["Trs"] + p.nu * (c["Tr"] + n * c["Tp"]) / s
    Mrp = c["Tps"] - (c["Tp"] + n * c["Tr"]) / s
    Qr = c["Ws"] - c["Tr"]
    rows = {"clamped": [c["W"], c["Tr"], c["Tp"]], "free": [Mr, Mrp, Qr], "simply_supported": [c["W"], Mr, c["Tp"]]}[edge]
    return rows if n > 0 else rows[:2] if edge != "free" else [Mr, Qr]


def _bc_matrix(p: _Params, edges: tuple[str, str], n: int, K4: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Row- then column-normalised boundary matrices ``K4.shape + (N, N)`` (N = 6, or 4 for n = 0)."""
    rows = _edge_rows(p, n, K4, p.alpha, edges[0]) + _edge_rows(p, n, K4, 1.0, edges[1])
    A = np.stack(rows, axis=-2)
    # a degenerate grid point (a zero row or column) gives NaN, which the root scan skips (comparisons are False)
    with np.errstate(divide="ignore", invalid="ignore"):
        # each row to its largest entry first: the squares in its norm overflow for Bessel functions of large
        # order and argument (n >= 34 on the paper's disc), which made the row 0 and its determinant a false zero
        A = A / np.max(np.abs(A), axis=-1, keepdims=True)
        A = A / np.linalg.norm(A, axis=-1, keepdims=True)
        cols = np.linalg.norm(A, axis=-2, keepdims=True)
        return A / cols, cols[..., 0, :]


def _sigma_ratio(p: _Params, edges: tuple[str, str], n: int, K4: np.ndarray) -> np.ndarray:
    sv = np.linalg.svd(_bc_matrix(p, edges, n, K4)[0], compute_uv=False)
    return sv[..., -1] / sv[..., 0]


def _grid(p: _Params, lo: float, step: float, count: int) -> np.ndarray:
    """Grid in lam1 = delta_1 b, refined so that no propagating wavenumber moves by more than ``step``."""
    g = lo + step * np.arange(count + 1)
    _, d2, d3 = _deltas(p, _k4_from_lam1(p, g))
    var = np.abs(np.diff(g)) + np.abs(np.diff(np.sqrt(np.clip(d2, 0, None)))) + np.abs(np.diff(np.sqrt(np.clip(d3, 0, None))))
    pieces = [np.linspace(g[i], g[i + 1], int(math.ceil(var[i] / step)) + 1)[:-1] for i in range(count)]
    cut = math.sqrt((p.R + p.S) / (p.R * p.S))  # lam1 at the cut-off (delta_2 = delta_3 = 0)
    out = np.concatenate(pieces + [g[-1:]])
    if g[0] < cut < g[-1]:
        out = np.sort(np.concatenate([out[np.abs(out / cut - 1) > 2e-6], [cut * (1 - 1e-6), cut * (1 + 1e-6)]]))
    return out


#: Roots already found, per (parameters, edges, n, per_spacing, rtol), with where the scan stopped
#: (as :data:`discsqueal.fem.analytic._ROOTS`): the scan is deterministic and proceeds in fixed chunks, so
#: a longer request resumes it and gets the roots a fresh scan would.  Without it identifying the 26 modes
#: of ``discsqueal modes five_bolt.toml`` rescanned every (n, m) from zero for the fine and the coarse
#: mesh: half of the command's CPU time.
_ROOTS: dict = {}


def _lam_roots(p: _Params, edges: tuple[str, str], n: int, count: int, per_spacing: int = 40,
               rtol: float = 1e-7) -> np.ndarray:
    """First ``count`` roots in lam1 = delta_1 b of the frequency determinant (memoised, resumable)."""
    key = (p, tuple(edges), int(n), int(per_spacing), float(rtol))

    def scan(c: int, state: tuple[np.ndarray, float] | None) -> tuple[np.ndarray, tuple[np.ndarray, float]]:
        roots, lo = _scan_lam_roots(p, edges, n, c, per_spacing, rtol, state=state)
        return roots, (roots, lo)  # the state to resume from: the roots so far and where the scan stopped

    return memoised_roots(_ROOTS, key, count, scan)


def _scan_lam_roots(p: _Params, edges: tuple[str, str], n: int, count: int, per_spacing: int = 40,
                    rtol: float = 1e-7, state: tuple[np.ndarray, float] | None = None) -> tuple[np.ndarray, float]:
    """At least ``count`` roots in lam1 = delta_1 b of the frequency determinant (the scan), ascending, and the
    lam1 where the scan stopped; ``state``: the result of an earlier scan to resume from."""
    spacing = math.pi / (1.0 - p.alpha)
    step = spacing / per_spacing
    cut = math.sqrt((p.R + p.S) / (p.R * p.S))

    def det(x: np.ndarray | float) -> np.ndarray:
        with np.errstate(invalid="ignore"):  # NaN at degenerate points (see _bc_matrix)
            return np.linalg.det(_bc_matrix(p, edges, n, _k4_from_lam1(p, x))[0])

    def is_root(x: float) -> bool:
        s0, right, left = _sigma_ratio(p, edges, n, _k4_from_lam1(p, np.array([x, x + step / 2, max(x - step / 2, x / 2)])))
        return bool(s0 <= rtol and s0 <= 1e-3 * min(left, right))

    roots: list[float] = [] if state is None else [float(x) for x in state[0]]
    lo = 1e-3 * spacing if state is None else float(state[1])
    while len(roots) < count:
        if lo > (count + n + 10) * 20 * spacing:  # pragma: no cover - a broken determinant
            raise RuntimeError(f"found only {len(roots)} of {count} Mindlin roots for n = {n}")
        grid = _grid(p, lo, step, 4 * per_spacing)
        f = det(grid)
        cells = [(grid[i], grid[i + 1]) for i in np.nonzero(f[:-1] * f[1:] <= 0.0)[0]]
        g = np.abs(f)
        dips = (g[1:-1] < g[:-2]) & (g[1:-1] < g[2:]) & (f[:-2] * f[1:-1] > 0) & (f[1:-1] * f[2:] > 0)
        for i in np.nonzero(dips)[0] + 1:
            fine = np.linspace(grid[i - 1], grid[i + 1], 201)
            ff = det(fine)
            cells += [(fine[j], fine[j + 1]) for j in np.nonzero(ff[:-1] * ff[1:] < 0.0)[0]]
        # a cell across the cut-off: the basis switches between J/Y and I/K, a sign flip without a root
        for x in refine_roots(det, sorted(c for c in cells if not c[0] < cut < c[1])):
            if is_root(x) and (not roots or x > roots[-1] * (1 + 1e-9)):
                roots.append(x)
        lo = float(grid[-1])
    return np.array(roots), lo


def cutoff_frequency(disc: AnnularDisc, shear_factor: float = SHEAR_FACTOR) -> float:
    r"""Thickness-shear cut-off :math:`\omega_c = \sqrt{12 \kappa G / (\rho h^2)}` in rad/s.

    Above it the second flexural family and the shear family propagate.
    """
    p = _params(disc, shear_factor)
    return float(p.omega_scale / math.sqrt(p.R * p.S))


def mindlin_frequency_roots(disc: AnnularDisc, n: int, count: int, *, shear_factor: float = SHEAR_FACTOR) -> np.ndarray:
    """First ``count`` Mindlin natural angular frequencies (rad/s) with ``n`` nodal diameters.

    Parameters
    ----------
    disc
        The plate (radii, thickness, material, edge conditions).
    n
        Nodal diameters, >= 0.
    count
        Number of roots, >= 1.
    shear_factor
        :math:`\\kappa` in (0, 1].

    Notes
    -----
    Bracketing as :func:`discsqueal.fem.analytic.frequency_roots`: 40 grid
    points per root spacing ``pi / (1 - a/b)`` in ``delta_1 b``, refined where
    a propagating second or shear wavenumber grows faster; every sign change
    refined by Brent's method and kept only if the normalised matrix is
    singular there.  The cell across the cut-off (basis switch) is skipped.
    """
    n = check_int("n", n, 0)
    count = check_int("count", count, 1)
    p = _params(disc, shear_factor)
    lam = _lam_roots(p, (disc.inner_edge, disc.outer_edge), n, count)
    return np.sqrt(_k4_from_lam1(p, lam)) * p.omega_scale


@dataclass(frozen=True, eq=False)
class MindlinMode:
    r"""One exact Mindlin mode at unit modal mass.

    ``w = W(r) cos(n phi)``, ``theta_r = Theta_r(r) cos(n phi)``,
    ``theta_phi = Theta_phi(r) sin(n phi)`` (or the ``sin``/``-cos`` partner,
    ``kind="sin"``: phi shifted by ``-pi/(2n)``), with

    .. math::

        \int_0^{2\pi}\!\!\int_a^b \Big[\rho h\, w^2 + \frac{\rho h^3}{12}
            (\theta_r^2 + \theta_\varphi^2)\Big] r\,dr\,d\varphi = 1.

    Attributes
    ----------
    disc, n, m, omega
        Plate, nodal diameters, root index (0 lowest), angular frequency in rad/s.
    shear_factor
        :math:`\kappa` used.
    coefficients
        Coefficients of the exponentially scaled basis (J, Y | I e^{-|d| b},
        K e^{|d| a} per family) of families 1, 2 and the shear family (6 entries,
        4 for n = 0), in kg^-1/2.  Sign: W > 0 at the outer edge (or W' < 0).
    """

    disc: AnnularDisc
    n: int
    m: int
    omega: float
    shear_factor: float
    coefficients: np.ndarray

    @property
    def frequency_hz(self) -> float:
        """Natural frequency in Hz."""
        return self.omega / (2.0 * math.pi)

    @property
    def wavenumbers_sq(self) -> tuple[float, float, float]:
        """:math:`(\\delta_1^2, \\delta_2^2, \\delta_3^2)` in 1/m^2 (negative: evanescent)."""
        p = _params(self.disc, self.shear_factor)
        K4 = (self.omega / p.omega_scale) ** 2
        b2 = self.disc.outer_radius ** 2
        return tuple(float(d) / b2 for d in _deltas(p, np.asarray(K4)))  # type: ignore[return-value]

    def _fields(self, r: np.ndarray | float) -> dict[str, np.ndarray]:
        a, b = self.disc.inner_radius, self.disc.outer_radius
        r = np.asarray(r, dtype=float)
        if np.any((r < a * (1 - 1e-12)) | (r > b * (1 + 1e-12))):
            raise ParameterError("r", float(np.min(r)) if np.any(r < a) else float(np.max(r)), "m",
                                 f"[{a:.6g}, {b:.6g}]", "radius on the disc")
        p = _params(self.disc, self.shear_factor)
        K4 = np.full(r.shape, (self.omega / p.omega_scale) ** 2)
        c = _columns(p, self.n, K4, np.clip(r, a, b) / b)
        return {k: v @ self.coefficients for k, v in c.items()}

    def W(self, r: np.ndarray | float) -> np.ndarray:
        """Deflection W(r) in m kg^-1/2."""
        return self._fields(r)["W"]

    def dW(self, r: np.ndarray | float) -> np.ndarray:
        """dW/dr(r) in kg^-1/2 (the slope; Theta_r is the rotation)."""
        return self._fields(r)["Ws"] / self.disc.outer_radius

    def Theta_r(self, r: np.ndarray | float) -> np.ndarray:
        """Radial rotation Theta_r(r) (-> dW/dr for thin plates), kg^-1/2."""
        return self._fields(r)["Tr"] / self.disc.outer_radius

    def Theta_phi(self, r: np.ndarray | float) -> np.ndarray:
        """Tangential rotation Theta_phi(r) (-> -n W / r for thin plates), kg^-1/2."""
        return self._fields(r)["Tp"] / self.disc.outer_radius

    def radial(self, r: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(W, Theta_r, Theta_phi)`` at radii ``r`` in [a, b]."""
        f = self._fields(r)
        b = self.disc.outer_radius
        return f["W"], f["Tr"] / b, f["Tp"] / b

    def cartesian(self, x: np.ndarray, y: np.ndarray, kind: str = "cos") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(w, theta_x, theta_y)`` at points ``(x, y)`` (m) on the disc."""
        check_choice("kind", kind, ("cos", "sin"))
        if kind == "sin" and self.n == 0:
            raise ParameterError("kind", kind, "", "'cos'", "an axisymmetric (n = 0) mode has no sine partner")
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        r, phi = np.hypot(x, y), np.arctan2(y, x)
        W, Tr, Tp = self.radial(r)
        arg = self.n * phi - (math.pi / 2 if kind == "sin" else 0.0)
        c, s = np.cos(arg), np.sin(arg)
        tr, tp = Tr * c, Tp * s
        return W * c, tr * np.cos(phi) - tp * np.sin(phi), tr * np.sin(phi) + tp * np.cos(phi)


def _mode(disc: AnnularDisc, n: int, m: int, lam: float, kappa: float) -> MindlinMode:
    p = _params(disc, kappa)
    A, cols = _bc_matrix(p, (disc.inner_edge, disc.outer_edge), n, np.asarray(_k4_from_lam1(p, lam)))
    v = np.linalg.svd(A)[2][-1] / cols
    omega = float(np.sqrt(_k4_from_lam1(p, lam)) * p.omega_scale)
    mode = MindlinMode(disc, n, m, omega, kappa, v)
    a, b, h = disc.inner_radius, disc.outer_radius, disc.thickness
    x, wq = gauss_legendre(max(96, 8 * (int(lam) // 2)))
    r = 0.5 * (b - a) * x + 0.5 * (b + a)
    W, Tr, Tp = mode.radial(r)
    rho = disc.material.density
    mass = (2.0 if n == 0 else 1.0) * math.pi * 0.5 * (b - a) * np.sum(
        wq * r * (rho * h * W**2 + rho * h**3 / 12.0 * (Tr**2 + Tp**2)))
    v = v / math.sqrt(mass)
    Wb = float(MindlinMode(disc, n, m, omega, kappa, v).W(b))
    sign = math.copysign(1.0, Wb) if abs(Wb) > 1e-6 * np.max(np.abs(W)) / math.sqrt(mass) else \
        -math.copysign(1.0, float(MindlinMode(disc, n, m, omega, kappa, v).Theta_r(b)))
    v = v * sign
    v.setflags(write=False)
    return MindlinMode(disc, n, m, omega, float(kappa), v)


def mindlin_mode(disc: AnnularDisc, n: int, m: int = 0, *, shear_factor: float = SHEAR_FACTOR) -> MindlinMode:
    """The exact Mindlin mode with ``n`` nodal diameters, root index ``m`` (0 lowest).

    See :class:`MindlinMode` for the normalisation.  For the paper's disc the
    roots below the cut-off are the flexural modes, ``m`` = nodal circles.
    """
    n = check_int("n", n, 0)
    m = check_int("m", m, 0)
    p = _params(disc, shear_factor)
    lam = _lam_roots(p, (disc.inner_edge, disc.outer_edge), n, m + 1)[m]
    return _mode(disc, n, m, float(lam), shear_factor)


def mindlin_modes(disc: AnnularDisc, n_max: int = 8, m_max: int = 0, *, shear_factor: float = SHEAR_FACTOR) -> list[MindlinMode]:
    """All modes with ``n <= n_max`` and ``m <= m_max``, sorted by frequency."""
    n_max = check_int("n_max", n_max, 0)
    m_max = check_int("m_max", m_max, 0)
    p = _params(disc, shear_factor)
    edges = (disc.inner_edge, disc.outer_edge)
    modes = [_mode(disc, n, m, float(lam), shear_factor)
             for n in range(n_max + 1) for m, lam in enumerate(_lam_roots(p, edges, n, m_max + 1))]
    return sorted(modes, key=lambda md: md.omega)
