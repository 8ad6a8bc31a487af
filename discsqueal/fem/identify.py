r"""Name FE modes by their nodal diameters n and nodal circles m; pair the doublets.

Each mode :math:`w` is sampled on a polar grid in the material: Gauss-Legendre
radii in :math:`(a, b)` times equally spaced angles; samples inside a hole get
weight zero.  With the area weights :math:`W_j = r_j\,\Delta r_j\,\Delta\theta`
(zero in holes):

- **n**, the dominant angular order: FFT in angle at each radius,
  :math:`c_k(r) = \frac{1}{N_\theta}\sum_j w(r, \theta_j) e^{-ik\theta_j}`,
  energy per order :math:`E_k = \sum_r r\,\Delta r\,(2 - \delta_{k0})|c_k(r)|^2`;
  ``purity`` is :math:`E_n / \sum_k E_k`.
- **m**: the analytic (Bessel) mode of the nominal disc ``geometry.disc`` with
  that n and the largest MAC over ``m = 0 .. m_max`` (Kirchhoff modes; the
  deflection of the Mindlin Bessel modes for FE modes with
  ``plate_theory == "mindlin"``).
- **MAC** against the best-rotated analytic mode
  :math:`\Phi_\psi = \cos(n\psi)\,\Phi_c + \sin(n\psi)\,\Phi_s`, maximised
  over :math:`\psi` in closed form (a 2x2 Rayleigh quotient):

  .. math::

      \mathrm{MAC} = \max_\psi \frac{\langle w, \Phi_\psi\rangle^2}
          {\langle w, w\rangle \langle\Phi_\psi, \Phi_\psi\rangle}
        = \frac{g^T G^{-1} g}{\langle w, w\rangle},
      \quad g = (\langle w, \Phi_c\rangle, \langle w, \Phi_s\rangle),\
      G_{ij} = \langle \Phi_i, \Phi_j\rangle,

  with :math:`\langle u, v\rangle = \sum_j W_j u_j v_j` (exact on a disc
  without holes, holes excluded otherwise).
- **orientation** of a doublet: :math:`x = G^{-1} g` of the *lower* mode gives
  :math:`w \approx A\, R(r) \cos(n(\theta - \psi))` with
  :math:`\psi = \operatorname{atan2}(x_s, x_c)/n`, reported in degrees modulo
  :math:`180/n` (a sign flip of the mode shifts :math:`\psi` by
  :math:`\pi/n`).  :math:`x` is the radially weighted n-th angular Fourier
  coefficient, so this is the phase of that coefficient.  Angles are counter-
  clockwise from the geometry's x axis.

Doublets: modes of equal ``(n, m)``, ``n >= 1``, paired two by two, closest
frequencies first.  When the split is below ``orientation_floor`` (percent),
the two FE vectors are an arbitrary basis of a numerically degenerate pair and
``orientation_deg`` is NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError, check_int, check_nonnegative
from .analytic import AnalyticMode, analytic_mode
from .evaluate import evaluation_matrix

#: Default split (percent) below which a doublet counts as unsplit and its
#: orientation is reported as NaN.  Spurious splits are about 1e-8 % on
#: sector-symmetric and 1e-6 % on unstructured Argyris meshes (fe-notes).
ORIENTATION_FLOOR_PERCENT = 1e-5


@dataclass(frozen=True)
class ModeId:
    """The identity of one FE mode.

    Attributes
    ----------
    index
        Column of ``FEModes.vectors`` (0-based, ascending frequency).
    n
        Nodal diameters (dominant angular order).
    m
        Nodal circles (best-matching analytic root index).
    frequency_hz
        FE natural frequency in Hz.
    purity
        Fraction (0..1) of the angular energy in order n.
    mac
        MAC (0..1) against the best-rotated analytic (n, m) mode.
    """

    index: int
    n: int
    m: int
    frequency_hz: float
    purity: float
    mac: float


@dataclass(frozen=True)
class Doublet:
    """A pair of FE modes with the same (n, m), n >= 1.

    Attributes
    ----------
    n, m
        Nodal diameters and circles.
    low, high
        Mode indices of the lower and the higher frequency.
    f_low_hz, f_high_hz
        Their frequencies in Hz.
    split_percent
        :math:`\\varepsilon = (f_{high} - f_{low}) / f_{low} \\cdot 100`.
    orientation_deg
        :math:`\\psi` in [0, 180/n): the lower mode is ~ ``cos(n (theta - psi))``;
        NaN below the orientation floor (degenerate pair, orientation arbitrary).
    """

    n: int
    m: int
    low: int
    high: int
    f_low_hz: float
    f_high_hz: float
    split_percent: float
    orientation_deg: float


@dataclass(frozen=True)
class ModeTable:
    """Identified modes, their doublets and the unpaired modes.

    Attributes
    ----------
    modes
        One :class:`ModeId` per FE mode, in index order.
    doublets
        Paired modes, sorted by ``(n, m)``.
    singlets
        Modes in no doublet: n = 0 modes and doublet halves whose partner is
        outside the computed band.
    """

    modes: tuple[ModeId, ...]
    doublets: tuple[Doublet, ...]
    singlets: tuple[ModeId, ...]

    def doublet(self, n: int, m: int = 0) -> Doublet | None:
        """The doublet (n, m), or None."""
        for d in self.doublets:
            if (d.n, d.m) == (n, m):
                return d
        return None

    def most_split(self) -> Doublet | None:
        """The doublet with the largest split, or None if there are none."""
        return max(self.doublets, key=lambda d: d.split_percent, default=None)


@dataclass(frozen=True, eq=False)
class PolarSamples:
    """A polar sampling grid on the disc material.

    Attributes
    ----------
    r, theta
        Radii (n_r,) in m and angles (n_theta,) in rad.
    weight
        Area weights (n_r, n_theta) in m^2, zero inside holes.
    E
        Evaluation matrix (n_r * n_theta, ndofs), row ``i * n_theta + j`` at ``(r_i, theta_j)``.
    """

    r: np.ndarray
    theta: np.ndarray
    weight: np.ndarray
    E: Any

    def values(self, vectors: np.ndarray) -> np.ndarray:
        """Sampled modes, shape (n_r, n_theta, n_modes)."""
        V = np.asarray(vectors)
        V = V[:, None] if V.ndim == 1 else V
        return (self.E @ V).reshape(self.r.size, self.theta.size, V.shape[1])


def polar_samples(basis: Any, geometry: Any, *, n_radii: int = 16, n_angles: int = 128,
                  hole_margin: float = 1e-3) -> PolarSamples:
    """Sample grid of :func:`identify_modes` (see the module docstring).

    Parameters
    ----------
    basis
        Plate basis (``FEModes.basis``).
    geometry
        :class:`~discsqueal.meshes.geometry.DiscGeometry` (or ``AnnularDisc``).
    n_radii, n_angles
        Gauss-Legendre radii and equally spaced angles; ``n_angles`` resolves
        angular orders below ``n_angles / 2``.
    hole_margin
        Samples within ``hole_margin`` m of a hole edge (or inside) get weight zero.
    """
    n_radii = check_int("n_radii", n_radii, 2)
    n_angles = check_int("n_angles", n_angles, 8)
    disc = getattr(geometry, "disc", geometry)
    a, b = disc.inner_radius, disc.outer_radius
    x, wx = np.polynomial.legendre.leggauss(n_radii)
    r = 0.5 * (b - a) * x + 0.5 * (b + a)
    dr = 0.5 * (b - a) * wx
    theta = 2.0 * math.pi * np.arange(n_angles) / n_angles
    R, T = np.meshgrid(r, theta, indexing="ij")
    X, Y = R * np.cos(T), R * np.sin(T)
    weight = (r * dr)[:, None] * np.full_like(R, 2.0 * math.pi / n_angles)
    holes = geometry.all_holes() if hasattr(geometry, "all_holes") else ()
    for h in holes:
        weight[np.hypot(X - h.x, Y - h.y) < h.radius + hole_margin] = 0.0
    inside = weight.ravel() > 0
    pts = np.vstack([X.ravel(), Y.ravel()])
    E = evaluation_matrix(basis, pts[:, inside], "value")
    # rows of hole samples are zero (the field is undefined there)
    import scipy.sparse as sp

    S = sp.csr_matrix((np.ones(int(inside.sum())), (np.nonzero(inside)[0], np.arange(int(inside.sum())))),
                      shape=(pts.shape[1], int(inside.sum())))
    return PolarSamples(r=r, theta=theta, weight=weight, E=(S @ E).tocsr())


def angular_energy(samples: PolarSamples, values: np.ndarray) -> np.ndarray:
    """Energy per angular order k = 0 .. n_angles // 2, shape (n_k, n_modes).

    Hole samples are zero; their leakage into other orders lowers the purity
    slightly but does not move the dominant order.
    """
    c = np.fft.rfft(values, axis=1) / samples.theta.size  # (n_r, n_k, n_modes)
    rw = samples.weight.sum(axis=1) / (2.0 * math.pi)  # ~ r dr (zero-weighted holes ignored)
    e = np.einsum("r,rkm->km", rw, np.abs(c) ** 2)
    e[1:] *= 2.0
    return e


class _AnalyticCache:
    """Analytic modes of the nominal disc sampled on the grid, computed once per (n, m)."""

    def __init__(self, disc: Any, samples: PolarSamples, shear_factor: float | None = None) -> None:
        self.disc = disc
        self.s = samples
        self.shear_factor = shear_factor  # set for Mindlin FE modes: match Mindlin Bessel shapes
        self.cache: dict[tuple[int, int], tuple[Any, np.ndarray]] = {}

    def get(self, n: int, m: int) -> tuple[AnalyticMode, np.ndarray]:
        """Mode and its samples, shape (n_r, n_theta, 1 or 2) (cos[, sin])."""
        if (n, m) not in self.cache:
            if self.shear_factor is None:
                mode = analytic_mode(self.disc, n, m)
                R = mode.radial(self.s.r)[:, None]
            else:
                from .mindlin_analytic import mindlin_mode

                mode = mindlin_mode(self.disc, n, m, shear_factor=self.shear_factor)
                R = mode.W(self.s.r)[:, None]
            parts = [R * np.cos(n * self.s.theta)[None, :]]
            if n > 0:
                parts.append(R * np.sin(n * self.s.theta)[None, :])
            self.cache[(n, m)] = (mode, np.stack(parts, axis=-1))
        return self.cache[(n, m)]


def best_rotated_mac(w: np.ndarray, phi: np.ndarray, weight: np.ndarray) -> tuple[float, np.ndarray]:
    """MAC of sampled ``w`` (n_r, n_theta) against the best combination of the columns of ``phi``.

    Parameters
    ----------
    w
        Sampled mode.
    phi
        Sampled analytic shapes (n_r, n_theta, k), k = 1 (n = 0) or 2 (cos, sin).
    weight
        Area weights (n_r, n_theta).

    Returns
    -------
    mac, x
        :math:`g^T G^{-1} g / \\langle w, w\\rangle` and the coefficients
        :math:`x = G^{-1} g` of the best approximation ``sum_i x_i phi_i``.
    """
    P = phi.reshape(-1, phi.shape[-1])
    wv = w.ravel()
    W = weight.ravel()
    G = P.T @ (W[:, None] * P)
    g = P.T @ (W * wv)
    ww = float(wv @ (W * wv))
    x = np.linalg.solve(G, g)
    return (float(g @ x) / ww if ww > 0 else 0.0), x


def identify_modes(fe_modes: Any, *, m_max: int = 3, orientation_floor: float = ORIENTATION_FLOOR_PERCENT,
                   samples: PolarSamples | None = None) -> ModeTable:
    """Identify (n, m) of every FE mode and pair the doublets.

    Parameters
    ----------
    fe_modes
        :class:`~discsqueal.fem.eigen.FEModes`.
    m_max
        Highest nodal-circle count tried when matching analytic modes.
    orientation_floor
        Split in percent below which ``orientation_deg`` is NaN.
    samples
        Sampling grid (default :func:`polar_samples` with ``n_angles`` large
        enough for the band).

    Returns
    -------
    ModeTable
    """
    m_max = check_int("m_max", m_max, 0)
    floor = check_nonnegative("orientation_floor", orientation_floor, "%")
    geometry = fe_modes.geometry
    disc = getattr(geometry, "disc", geometry)
    s = samples if samples is not None else polar_samples(fe_modes.basis, geometry)
    # Mindlin modes carry [w | shear] vectors; only the deflection is sampled
    vals = s.values(getattr(fe_modes, "deflection_vectors", fe_modes.vectors))
    energy = angular_energy(s, vals)
    mindlin = getattr(fe_modes, "plate_theory", "kirchhoff") == "mindlin"
    cache = _AnalyticCache(disc, s, fe_modes.shear_factor if mindlin else None)
    f = np.asarray(fe_modes.frequency_hz, dtype=float)
    ids: list[ModeId] = []
    coeffs: dict[int, np.ndarray] = {}
    for i in range(fe_modes.n_modes):
        e = energy[:, i]
        n = int(np.argmax(e))
        purity = float(e[n] / e.sum()) if e.sum() > 0 else 0.0
        best = (-1.0, 0, np.zeros(2))
        for m in range(m_max + 1):
            mac, x = best_rotated_mac(vals[:, :, i], cache.get(n, m)[1], s.weight)
            if mac > best[0]:
                best = (mac, m, x)
        ids.append(ModeId(index=i, n=n, m=best[1], frequency_hz=float(f[i]), purity=purity, mac=best[0]))
        coeffs[i] = best[2]
    doublets, paired = _pair(ids, coeffs, floor)
    singlets = tuple(md for md in ids if md.index not in paired)
    return ModeTable(modes=tuple(ids), doublets=tuple(doublets), singlets=singlets)


def orientation_deg(n: int, x: np.ndarray) -> float:
    """``psi`` in degrees, in [0, 180/n), of ``x_c cos(n theta) + x_s sin(n theta) ~ cos(n (theta - psi))``."""
    if n < 1:
        raise ParameterError("n", n, "", ">= 1", "an orientation needs nodal diameters")
    period = 180.0 / n
    psi = math.degrees(math.atan2(float(x[1]), float(x[0]))) / n
    psi = psi % period
    return 0.0 if period - psi < 1e-6 * period else psi  # wrap round-off below the period to 0


def _pair(ids: list[ModeId], coeffs: dict[int, np.ndarray], floor: float) -> tuple[list[Doublet], set[int]]:
    groups: dict[tuple[int, int], list[ModeId]] = {}
    for md in ids:
        if md.n >= 1:
            groups.setdefault((md.n, md.m), []).append(md)
    out: list[Doublet] = []
    paired: set[int] = set()
    for (n, m), members in sorted(groups.items()):
        left = sorted(members, key=lambda md: md.frequency_hz)
        while len(left) >= 2:
            gaps = [left[k + 1].frequency_hz - left[k].frequency_hz for k in range(len(left) - 1)]
            k = int(np.argmin(gaps))
            lo, hi = left[k], left[k + 1]
            split = (hi.frequency_hz - lo.frequency_hz) / lo.frequency_hz * 100.0
            psi = orientation_deg(n, coeffs[lo.index]) if split >= floor else math.nan
            out.append(Doublet(n=n, m=m, low=lo.index, high=hi.index, f_low_hz=lo.frequency_hz,
                               f_high_hz=hi.frequency_hz, split_percent=split, orientation_deg=psi))
            paired |= {lo.index, hi.index}
            del left[k : k + 2]
    return out, paired
