r"""Mode-shape sets the reduced models are built from.

A mode-shape set is any object with

``omegas``
    natural frequencies in rad/s, shape ``(m,)``;
``labels``
    one label per mode;
``evaluate(r, phi)``
    a :class:`ModeValues` with :math:`\Phi_i`, :math:`\partial_r\Phi_i`,
    :math:`\partial_\varphi\Phi_i`, :math:`\partial_r\partial_\varphi\Phi_i` at
    material points :math:`(r, \varphi)` (disc frame), arrays of shape
    ``(m,) + r.shape``;
``inertia_integrals()``
    :math:`W^{(1)}_{ij}=\rho h\int\Phi_i\,\partial_\varphi\Phi_j\,dA` and
    :math:`W^{(2)}_{ij}=\rho h\int\Phi_i\,\partial_\varphi^2\Phi_j\,dA` over the
    whole disc (for the fixed-frame gyroscopic and softening terms).

The modes are unit-modal-mass: :math:`\rho h\int\Phi_i\Phi_j\,dA=\delta_{ij}`
(Mindlin: :math:`\int\rho h\,\Phi_i\Phi_j+\tfrac{\rho h^3}{12}\theta_i\cdot\theta_j\,dA=\delta_{ij}`).
:class:`AnalyticModeShapes` wraps the Bessel modes of :mod:`discsqueal.fem.analytic`,
:class:`MindlinModeShapes` those of :mod:`discsqueal.fem.mindlin_analytic`;
the FE-backed sets live with the FE projection.

**Plate theory: the in-plane lever fields.**  The contact integrals need the
in-plane displacement of the faces, :math:`\mp\tfrac h2\theta` with the
rotation :math:`\theta`.  A Kirchhoff set has :math:`\theta=\nabla\Phi`
and leaves :attr:`ModeValues.rot_r` etc. ``None`` (they are then
:math:`\partial_r\Phi`, :math:`\partial_\varphi\Phi`,
:math:`\partial_r\partial_\varphi\Phi`); a Mindlin set fills them with
:math:`\theta_r`, :math:`r\,\theta_\varphi` and
:math:`\partial_\varphi\theta_r` (the same scaling, so that
:math:`\theta\to\nabla w` gives the Kirchhoff fields exactly).  The inertia
integrals :math:`W^{(1)}, W^{(2)}` keep the translational part
:math:`\rho h` only for both theories (the rotary-inertia part is of relative
size :math:`(kh)^2/12` of terms that are themselves of order
:math:`\Omega/\omega`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol, Sequence

import numpy as np

from ..errors import ParameterError, check_choice, check_int
from ..fem.analytic import AnalyticMode, analytic_mode
from ..fem.mindlin_analytic import SHEAR_FACTOR, MindlinMode, mindlin_mode
from ..parameters import PLATE_THEORIES, AnnularDisc
from ..quantities import mode_label


@dataclass(frozen=True, eq=False)
class ModeValues:
    """Mode shapes and derivatives at a set of points, each ``(m,) + points``."""

    w: np.ndarray
    dr: np.ndarray
    dphi: np.ndarray
    drdphi: np.ndarray
    rot_r: np.ndarray | None = None
    rot_phi: np.ndarray | None = None
    rot_r_dphi: np.ndarray | None = None

    def levers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""``(theta_r, r theta_phi, d theta_r / d phi)`` of the in-plane face displacement.

        Kirchhoff (no rotation fields): :math:`(\partial_r\Phi, \partial_\varphi\Phi,
        \partial_r\partial_\varphi\Phi)`.
        """
        if self.rot_r is None:
            return self.dr, self.dphi, self.drdphi
        return self.rot_r, self.rot_phi, self.rot_r_dphi  # type: ignore[return-value]


class ModeShapes(Protocol):
    omegas: np.ndarray
    labels: tuple[str, ...]

    def evaluate(self, r: np.ndarray, phi: np.ndarray) -> ModeValues: ...

    def inertia_integrals(self) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True, eq=False)
class AnalyticModeShapes:
    """Bessel modes :math:`R_{mn}(r)\\cos n\\varphi` / :math:`R_{mn}(r)\\sin n\\varphi`.

    Parameters
    ----------
    modes
        The analytic modes, one per coordinate.
    kinds
        ``"cos"`` or ``"sin"`` per coordinate (``"cos"`` for n = 0).
    """

    modes: tuple[AnalyticMode, ...]
    kinds: tuple[str, ...]
    plate_theory = "kirchhoff"

    def __post_init__(self) -> None:
        if len(self.modes) == 0 or len(self.modes) != len(self.kinds):
            raise ParameterError("kinds", self.kinds, "", "one 'cos'/'sin' per mode")
        for i, (md, k) in enumerate(zip(self.modes, self.kinds)):
            check_choice(f"kinds[{i}]", k, ("cos", "sin"))
            if md.n == 0 and k == "sin":
                raise ParameterError(f"kinds[{i}]", k, "", "'cos' for n = 0", "an axisymmetric mode has no sine partner")

    @property
    def disc(self) -> AnnularDisc:
        return self.modes[0].disc

    @property
    def omegas(self) -> np.ndarray:
        return np.array([md.omega for md in self.modes])

    @property
    def nodal_diameters(self) -> np.ndarray:
        return np.array([md.n for md in self.modes])

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(f"{mode_label(md.n, md.m)} {k}" for md, k in zip(self.modes, self.kinds))

    def evaluate(self, r: np.ndarray, phi: np.ndarray) -> ModeValues:
        r, phi = np.broadcast_arrays(np.asarray(r, float), np.asarray(phi, float))
        # The radial functions are evaluated once per distinct radius (quadrature
        # grids are tensor grids), the angular factors in closed form.
        ru, inv = np.unique(r, return_inverse=True)
        inv = inv.reshape(r.shape)
        out = {key: np.empty((len(self.modes),) + r.shape) for key in ("w", "dr", "dphi", "drdphi")}
        cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        for i, (md, k) in enumerate(zip(self.modes, self.kinds)):
            key = id(md)
            if key not in cache:
                cache[key] = (md.radial(ru)[inv], md.radial(ru, 1)[inv])
            R, dR = cache[key]
            n = md.n
            c, s = np.cos(n * phi), np.sin(n * phi)
            f, df = (c, -n * s) if k == "cos" else (s, n * c)
            out["w"][i] = R * f
            out["dr"][i] = dR * f
            out["dphi"][i] = R * df
            out["drdphi"][i] = dR * df
        return ModeValues(**out)

    def _disc_quadrature(self, n_r: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Full-disc rule: Gauss in r, uniform in phi (exact for the trig factors)."""
        disc = self.disc
        n_phi = 4 * int(self.nodal_diameters.max()) + 4
        x, wx = np.polynomial.legendre.leggauss(n_r)
        a, b = disc.inner_radius, disc.outer_radius
        r = 0.5 * (b - a) * x + 0.5 * (b + a)
        wr = 0.5 * (b - a) * wx * r
        phi = 2 * np.pi * np.arange(n_phi) / n_phi
        R, P = np.meshgrid(r, phi, indexing="ij")
        wts = disc.mass_per_area * wr[:, None] * (2 * np.pi / n_phi) * np.ones_like(P)
        return R, P, wts

    def inertia_integrals(self, n_r: int = 64) -> tuple[np.ndarray, np.ndarray]:
        """:math:`W^{(1)}`, :math:`W^{(2)}` by full-disc quadrature (:math:`\\partial_\\varphi^2\\Phi=-n^2\\Phi`)."""
        R, P, wts = self._disc_quadrature(n_r)
        v = self.evaluate(R, P)
        d2 = -(self.nodal_diameters.astype(float) ** 2)[:, None, None] * v.w
        W1 = np.einsum("ixy,jxy,xy->ij", v.w, v.dphi, wts)
        W2 = np.einsum("ixy,jxy,xy->ij", v.w, d2, wts)
        return W1, W2

    def mass_matrix(self, n_r: int = 64) -> np.ndarray:
        """:math:`\\rho h\\int\\Phi_i\\Phi_j dA` by quadrature (identity for unit-mass modes)."""
        R, P, wts = self._disc_quadrature(n_r)
        w = self.evaluate(R, P).w
        return np.einsum("ixy,jxy,xy->ij", w, w, wts)


@lru_cache(maxsize=256)
def _cached_mode(disc: AnnularDisc, n: int, m: int) -> AnalyticMode:
    return analytic_mode(disc, n, m)


def analytic_doublet(disc: AnnularDisc, n: int, m: int = 0) -> AnalyticModeShapes:
    """The (m, n) doublet ``[R cos n phi, R sin n phi]`` of the axisymmetric disc (n >= 1)."""
    n = check_int("n", n, 1)
    md = _cached_mode(disc, n, int(m))
    return AnalyticModeShapes(modes=(md, md), kinds=("cos", "sin"))


def analytic_mode_set(disc: AnnularDisc, orders: Sequence[tuple[int, int]]) -> AnalyticModeShapes:
    """Several analytic modes: each ``(n, m)`` gives a doublet (n >= 1) or a singlet (n = 0)."""
    modes: list[AnalyticMode] = []
    kinds: list[str] = []
    for n, m in orders:
        md = _cached_mode(disc, int(n), int(m))
        if md.n == 0:
            modes.append(md)
            kinds.append("cos")
        else:
            modes += [md, md]
            kinds += ["cos", "sin"]
    return AnalyticModeShapes(modes=tuple(modes), kinds=tuple(kinds))


@dataclass(frozen=True, eq=False)
class MindlinModeShapes(AnalyticModeShapes):
    r"""Bessel-Mindlin modes: :math:`w = W\cos n\varphi`, :math:`\theta_r = \Theta_r\cos n\varphi`,
    :math:`\theta_\varphi = \Theta_\varphi\sin n\varphi` (``"sin"``: :math:`W\sin n\varphi`,
    :math:`\Theta_r\sin n\varphi`, :math:`-\Theta_\varphi\cos n\varphi`), with the rotation fields
    of :class:`ModeValues` filled.

    Parameters
    ----------
    modes
        :class:`~discsqueal.fem.mindlin_analytic.MindlinMode`, one per coordinate.
    kinds
        ``"cos"`` or ``"sin"`` per coordinate.
    """

    modes: tuple[MindlinMode, ...]  # type: ignore[assignment]
    plate_theory = "mindlin"

    def evaluate(self, r: np.ndarray, phi: np.ndarray) -> ModeValues:
        r, phi = np.broadcast_arrays(np.asarray(r, float), np.asarray(phi, float))
        ru, inv = np.unique(r, return_inverse=True)
        inv = inv.reshape(r.shape)
        keys = ("w", "dr", "dphi", "drdphi", "rot_r", "rot_phi", "rot_r_dphi")
        out = {key: np.empty((len(self.modes),) + r.shape) for key in keys}
        cache: dict[int, tuple[np.ndarray, ...]] = {}
        for i, (md, k) in enumerate(zip(self.modes, self.kinds)):
            if id(md) not in cache:
                W, Tr, Tp = md.radial(ru)
                cache[id(md)] = (W[inv], md.dW(ru)[inv], Tr[inv], Tp[inv])
            W, dW, Tr, Tp = cache[id(md)]
            n = md.n
            c, s = np.cos(n * phi), np.sin(n * phi)
            # f: angular factor of w and theta_r, g: of theta_phi; df = d f / d phi
            f, df, g = (c, -n * s, s) if k == "cos" else (s, n * c, -c)
            out["w"][i] = W * f
            out["dr"][i] = dW * f
            out["dphi"][i] = W * df
            out["drdphi"][i] = dW * df
            out["rot_r"][i] = Tr * f
            out["rot_phi"][i] = r * Tp * g
            out["rot_r_dphi"][i] = Tr * df
        return ModeValues(**out)


@lru_cache(maxsize=256)
def _cached_mindlin(disc: AnnularDisc, n: int, m: int, shear_factor: float) -> MindlinMode:
    return mindlin_mode(disc, n, m, shear_factor=shear_factor)


def mode_set(disc: AnnularDisc, orders: Sequence[tuple[int, int]], plate_theory: str = "kirchhoff", *,
             shear_factor: float = SHEAR_FACTOR) -> AnalyticModeShapes:
    r"""Analytic modes of either theory: each ``(n, m)`` gives a doublet (n >= 1) or a singlet (n = 0).

    ``plate_theory="kirchhoff"`` is :func:`analytic_mode_set`; ``"mindlin"`` gives
    :class:`MindlinModeShapes` (``shear_factor`` :math:`\kappa`).
    """
    check_choice("plate_theory", plate_theory, PLATE_THEORIES)
    if plate_theory == "kirchhoff":
        return analytic_mode_set(disc, orders)
    modes: list[MindlinMode] = []
    kinds: list[str] = []
    for n, m in orders:
        md = _cached_mindlin(disc, int(n), int(m), float(shear_factor))
        modes += [md] if md.n == 0 else [md, md]
        kinds += ["cos"] if md.n == 0 else ["cos", "sin"]
    return MindlinModeShapes(modes=tuple(modes), kinds=tuple(kinds))


def doublet(disc: AnnularDisc, n: int, m: int = 0, plate_theory: str = "kirchhoff", *,
            shear_factor: float = SHEAR_FACTOR) -> AnalyticModeShapes:
    """The (m, n) doublet (n >= 1) of the axisymmetric disc under either plate theory (:func:`mode_set`)."""
    n = check_int("n", n, 1)
    return mode_set(disc, [(n, m)], plate_theory, shear_factor=shear_factor)
