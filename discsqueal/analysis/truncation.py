r"""Is the 2x2 doublet model enough?  Critical friction of N-mode models, and a truncation study.

The paper judges each doublet (n nodal diameters) alone.  The contact couples
every pair of modes: the normal stiffness :math:`k_c N(t)` adds about
:math:`k_cR_A\theta_c/2\approx 4\times10^7\ \mathrm{s^{-2}}` to the squared
frequencies, the size of :math:`\omega^2` of the lowest modes, and the
follower force :math:`\mu k_c F(t)` couples them non-symmetrically.  An N-mode
model keeps several doublets and singlets in one periodic system; its Floquet
modes are attributed to coordinate groups (a doublet is one group) by
:func:`~discsqueal.floquet.spectrum.group_exponents`, and the critical friction
of a doublet is the smallest :math:`\mu` at which a Floquet mode *dominated by
that doublet* becomes unstable:

.. math::

    \mu_{cr}(g) = \min\{\mu\in[0,\mu_{max}] :\ \max_{j\in g}\sigma_j(\mu) > \sigma_{thr}\},

found by a scan and bisection (each evaluation is one
:func:`~discsqueal.floquet.spectrum.floquet_spectrum`: the whole spectrum by
QR iteration, since one monodromy eigen-decomposition resolves only the
multipliers within 1e-10 of the largest).

:func:`truncation_study` adds analytic modes in order of frequency distance
from the doublet and reports the critical friction against the number of
modes, for both readings presets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from ..errors import ParameterError, check_choice, check_int, check_positive
from ..fem.analytic import analytic_mode
from ..floquet.settings import PAPER_METHOD, ROUNDOFF, FloquetSettings
from ..floquet.spectrum import floquet_spectrum, group_errors, group_exponents
from ..parameters import BrakeSystem, ModalDamping
from ..quantities import mode_label
from ..reduced.model import ReducedModel, build_reduced_model, periodic_system
from ..reduced.modes import analytic_mode_set
from ..reduced.readings import READINGS_PRESETS, ModelReadings
from .critical import ZeroCrossing, critical_value, zero_crossing

__all__ = [
    "NOISE_FLOOR",
    "ZERO_REACH",
    "stability_floor",
    "judged_exponent",
    "ContactAnisotropy",
    "contact_anisotropy",
    "TruncationStudy",
    "candidate_orders",
    "combine",
    "continued_zero",
    "critical_friction_n_mode",
    "group_exponent",
    "nested_mode_sets",
    "sets_of_size",
    "truncation_study",
]

Progress = Callable[[str], None]

#: Exponents (1/s) below which a group counts as stable in the N-mode search.
#: QR iteration does not converge on multipliers of (nearly) equal modulus:
#: a conservative (mu = 0) N-mode model returns exponents of up to about
#: 0.05-0.09 1/s (8 periods of one revolution, 6 groups), not 1e-13 as one
#: monodromy eigen-decomposition.  0.1 1/s is a growth by e in 10 s (about
#: 5 revolutions at 3 rad/s).  The floor decides whether a group crosses; the
#: critical friction is then the zero continued from the search's bracket
#: (:data:`ZERO_REACH`), not the floor's crossing floor / slope above it (1e-3
#: for the five-bolt disc's n = 5 doublet, 94 1/s per unit mu).
NOISE_FLOOR = 0.1
#: Absolute error (1/s) of a Hill spectrum that is good enough for the N-mode search (a tenth of the floor).
HILL_ATOL = 0.1 * NOISE_FLOOR
#: :func:`~discsqueal.analysis.critical.zero_crossing` continues a time-stepped crossing to the exponent's zero
#: over at most this fraction of the search's upper end below its final bracket (0.1 1/s over 0.02 in
#: friction: a slope of 5 1/s; the five-bolt disc's doublets cross at 75-650 1/s).
ZERO_REACH = 0.02


def stability_floor(settings: FloquetSettings) -> float:
    """Exponent (1/s) below which the N-mode search counts a group as stable, on top of round-off.

    Time stepping: :data:`NOISE_FLOOR`.  Hill's method: 0.  Hill separates
    multipliers of equal modulus and bounds each exponent's error, so the
    search counts a point as unstable above max(round-off, error) alone.  With
    the floor, every Hill critical friction was biased upwards by floor / slope:
    for the n = 5 doublet of the paper's disc the exponent crosses zero at about
    45 1/s per unit mu, so 53 modes gave 0.0814 instead of 0.0787 (3.4 %,
    ``tests/test_truncation.py::test_ladder_of_issue_10``).
    """
    return 0.0 if settings.method == "hill" else NOISE_FLOOR


def judged_exponent(exponent: float, error: float, spectrum_method: str, settings: FloquetSettings,
                    threshold: float) -> float:
    """The exponent a critical-friction search compares with ``threshold`` (unstable where it exceeds it).

    Time stepping (``settings.method`` not Hill): the exponent itself (the
    threshold holds :data:`NOISE_FLOOR`).  Hill, resolved (``spectrum_method ==
    "hill"``): lowered by its error bound where that exceeds the threshold, so
    the point is unstable above both.  Hill that fell back to time stepping
    for this spectrum (multiple shooting where no truncation resolves it):
    lowered so that it counts only above :data:`NOISE_FLOOR`, the time-stepping
    floor; without it, round-off-level exponents of nearly neutral modes read
    as crossings of the FE ladder's doublets.
    """
    if settings.method != "hill":
        return exponent
    if spectrum_method == "hill" and math.isfinite(error):
        return exponent - max(0.0, error - threshold)
    return exponent - max(0.0, NOISE_FLOOR - threshold)


def _group_of(model: ReducedModel, group: str | Sequence[int]) -> tuple[dict[str, list[int]], str]:
    """All groups of ``model`` (labels) and the name of the requested one."""
    m = model.n_modes
    labels = tuple(model.shapes.labels)
    groups: dict[str, list[int]] = {}
    for i, lab in enumerate(labels):
        groups.setdefault(str(lab).split(" ", 1)[0], []).append(i)
    if len(labels) != m:
        groups = {f"q{i}": [i] for i in range(m)}
    if isinstance(group, str):
        if group not in groups:
            raise ParameterError("group", group, "", f"one of {', '.join(groups)}")
        return groups, group
    idx = sorted(int(i) for i in group)
    if not idx or len(set(idx)) != len(idx) or idx[0] < 0 or idx[-1] >= m:
        raise ParameterError("group", list(group), "", f"distinct coordinate indices in 0..{m - 1}")
    out: dict[str, list[int]] = {"target": idx}
    for g, members in groups.items():  # the other coordinates keep their label groups
        rest = [i for i in members if i not in idx]
        if rest:
            out[g] = rest
    return out, "target"


def group_exponent(
    model: ReducedModel,
    group: str | Sequence[int],
    friction: float,
    *,
    readings: ModelReadings,
    settings: FloquetSettings = PAPER_METHOD,
    omegas: np.ndarray | None = None,
    periods: int = 8,
    damping: ModalDamping | None = None,
) -> float:
    """Largest Floquet exponent (1/s) of the Floquet modes dominated by ``group`` at ``friction``.

    Parameters
    ----------
    model
        Parameter-free reduced model (:func:`~discsqueal.reduced.model.build_reduced_model`).
    group
        Group name from the labels (``"n=4,m=0"``: the part before the first
        space, as :func:`~discsqueal.floquet.participation.default_groups`) or
        a list of coordinate indices (the other coordinates keep their label groups).
    friction
        Friction coefficient mu.
    readings, settings
        Model readings and Floquet settings (steps, method, sample).
    omegas
        Natural frequencies in rad/s, shape ``(m,)`` (e.g. a split imposed);
        default the mode set's.
    periods
        QR-iteration periods of :func:`~discsqueal.floquet.spectrum.floquet_spectrum`.
    damping
        Modal damping of the disc modes (None: none).
    """
    return _group_exponent_error(model, group, friction, readings=readings, settings=settings, omegas=omegas,
                                 periods=periods, damping=damping)[0]


def _group_exponent_error(model: ReducedModel, group: str | Sequence[int], friction: float, *,
                          readings: ModelReadings, settings: FloquetSettings, omegas: np.ndarray | None,
                          periods: int, damping: ModalDamping | None = None) -> tuple[float, float, str]:
    """:func:`group_exponent`, the error bound of that exponent (NaN where the spectrum has none) and the
    spectrum's method (``"hill"``, or the time stepping it fell back to)."""
    groups, name = _group_of(model, group)
    ps = periodic_system(model, friction=float(friction), omegas=omegas, readings=readings, damping=damping)
    spec = floquet_spectrum(ps, settings, periods=periods, atol=HILL_ATOL)
    return group_exponents(spec, groups)[name], group_errors(spec, groups)[name], spec.method


def critical_friction_n_mode(
    model: ReducedModel,
    group: str | Sequence[int],
    *,
    readings: ModelReadings,
    settings: FloquetSettings = PAPER_METHOD,
    upper: float = 1.0,
    scan: int = 11,
    xtol: float = 1e-4,
    omegas: np.ndarray | None = None,
    threshold: float | None = None,
    periods: int = 8,
    damping: ModalDamping | None = None,
) -> float:
    r"""Smallest mu in ``[0, upper]`` at which a Floquet mode dominated by ``group`` is unstable.

    A scan over ``scan`` equally spaced values brackets the first crossing of
    :func:`group_exponent` above ``threshold``; bisection refines it to
    ``xtol * upper``.  Where the final bracket holds a time-stepped spectrum the
    default threshold holds the noise floor, and the result is the zero of the
    line through the bracket's two exponents
    (:func:`~discsqueal.analysis.critical.zero_crossing`, as the verdict's
    ladder), not the floor's crossing; with an explicit ``threshold``, the
    crossing of that threshold.  Each evaluation is one full Floquet spectrum (not
    batched), so the cost is ``scan + log2((upper / (scan - 1)) / (xtol upper))``
    spectra.

    Parameters
    ----------
    model
        Parameter-free reduced model.
    group
        Group name (``"n=4,m=0"``) or coordinate indices, see :func:`group_exponent`.
    readings, settings
        Model readings and Floquet settings.
    upper
        Upper end of the search (mu), > 0.
    scan, xtol
        Scan points and bisection tolerance (relative to ``upper``).
    omegas
        Natural frequencies in rad/s (default the mode set's).
    threshold
        Exponent (1/s) above which the group counts as unstable; default the
        larger of :func:`stability_floor` (:data:`NOISE_FLOOR` for time
        stepping, 0 for Hill) and ``ROUNDOFF`` times the mean natural
        frequency of the group (the round-off level of every verdict,
        :data:`~discsqueal.floquet.settings.ROUNDOFF`).  With
        ``settings.method == "hill"`` a point counts as unstable only where
        the exponent exceeds the larger of the threshold and its Hill error
        estimate.
    periods
        QR-iteration periods per spectrum.
    damping
        Modal damping of the disc modes (None: none).

    Returns
    -------
    float
        The critical friction coefficient, 0 if unstable at mu = 0, NaN if
        stable on the whole range.
    """
    scan = check_int("scan", scan, 3, 10**4)
    upper = check_positive("upper", upper)
    xtol = check_positive("xtol", xtol)
    groups, name = _group_of(model, group)
    om = model.omegas if omegas is None else np.asarray(omegas, float)
    roundoff = ROUNDOFF * float(np.mean(om[groups[name]]))
    thr = max(stability_floor(settings), roundoff) if threshold is None else float(threshold)
    target = groups[name] if name == "target" else name

    raw: dict[float, float] = {}
    methods: dict[float, str] = {}

    def one(mu: float) -> float:
        e, err, method = _group_exponent_error(model, target, mu, readings=readings, settings=settings, omegas=om,
                                               periods=periods, damping=damping)
        raw[mu], methods[mu] = e, method
        return judged_exponent(e, err, method, settings, thr)

    def expo(vals: np.ndarray) -> np.ndarray:
        return np.array([[one(float(mu)) for mu in row] for row in vals])

    crit = float(critical_value(expo, upper=upper, threshold=thr, scan=scan, xtol=xtol, sequential=True)[0])
    zc = None if threshold is not None else continued_zero(raw, methods, crit, upper)
    return crit if zc is None else zc.zero  # time stepped: the floor's crossing continued to the exponent's zero


def continued_zero(exponents: Mapping[float, float], methods: Mapping[float, str], crossing: float,
                   upper: float) -> ZeroCrossing | None:
    """The exponent's zero continued from the final bracket of a search's ``crossing``
    (:func:`~discsqueal.analysis.critical.zero_crossing`, within :data:`ZERO_REACH` times ``upper``), where
    both ends of the bracket were time stepped (``methods``: the spectrum method per evaluated friction).
    None where the continuation refuses, for a Hill-resolved bracket (its threshold is round-off, no floor)
    and for a mixed one (the time-stepped end is off by its discretisation, ~0.1 1/s at k = 720, which a
    line across 1e-4 in friction would read as slope)."""
    zc = zero_crossing(exponents, crossing, reach=ZERO_REACH * upper)
    if zc is None or methods[zc.low] == "hill" or methods[zc.high] == "hill":
        return None
    return zc


def candidate_orders(system: BrakeSystem, *, n_max: int = 8, m_max: int = 1, f_max_hz: float = 20000.0
                     ) -> list[tuple[int, int]]:
    """All analytic ``(n, m)`` with ``n <= n_max``, ``m <= m_max`` below ``f_max_hz``, by frequency."""
    out = []
    for m in range(m_max + 1):
        for n in range(n_max + 1):
            f = analytic_mode(system.disc, n, m).frequency_hz
            if f < f_max_hz:
                out.append((f, n, m))
    return [(n, m) for _, n, m in sorted(out)]


def nested_mode_sets(system: BrakeSystem, n: int, candidates: Sequence[tuple[int, int]],
                     sizes: Sequence[int], *, order: str = "distance") -> list[list[tuple[int, int]]]:
    """Nested mode sets: the (n, 0) doublet first, then the other candidates in ``order``.

    ``order="distance"``: nearest in frequency to the doublet first;
    ``order="frequency"``: lowest frequency first (the modes whose squared
    frequencies are of the size of the contact stiffness come in first, as in
    the FE verdict's ladder of :mod:`discsqueal.analysis.verdict`).
    ``sizes`` counts groups (doublets and singlets); 1 is the 2x2 model.
    Sizes beyond the candidate count are clipped (and duplicates dropped).
    """
    check_choice("order", order, ("distance", "frequency"))
    f0 = analytic_mode(system.disc, n, 0).frequency_hz
    rest = [c for c in candidates if tuple(c) != (n, 0)]

    def f(c: tuple[int, int]) -> float:
        return analytic_mode(system.disc, c[0], c[1]).frequency_hz

    rest.sort(key=(lambda c: abs(f(c) - f0)) if order == "distance" else f)
    seq = [(n, 0)] + rest
    clipped = sorted({min(check_int("sizes", s, 1), len(seq)) for s in sizes})
    return [seq[:s] for s in clipped]


def sets_of_size(system: BrakeSystem, n: int, candidates: Sequence[tuple[int, int]], modes: Sequence[int], *,
                 order: str = "frequency") -> list[list[tuple[int, int]]]:
    """Nested sets of :func:`nested_mode_sets` holding at least ``modes`` coordinates each (a doublet counts 2)."""
    full = nested_mode_sets(system, n, candidates, [len(candidates) + 1], order=order)[-1]
    out = []
    for k in modes:
        j = next((i for i in range(1, len(full) + 1) if _n_coords(full[:i]) >= int(k)), len(full))
        out.append(full[:j])
    return out


def _n_coords(orders: Sequence[tuple[int, int]]) -> int:
    return sum(1 if n == 0 else 2 for n, _ in orders)


@dataclass(frozen=True, eq=False)
class TruncationStudy:
    """Critical friction of each doublet against the size of the mode set.

    Attributes
    ----------
    doublets
        Nodal diameters n of the doublets studied.
    presets
        Readings preset names (``"paper"``, ``"derived"``).
    mode_sets
        Per doublet, the nested mode sets (lists of ``(n, m)``), smallest first;
        the first is the doublet alone (the 2x2 model).
    critical
        Critical friction, shape ``(len(presets), len(doublets), max sets)``;
        NaN where stable up to ``upper`` or where a doublet has fewer sets.
    upper
        Upper end of the friction search.
    tolerance
        Relative agreement asked of :meth:`modes_needed` (0.01 = 1 %).
    """

    doublets: tuple[int, ...]
    presets: tuple[str, ...]
    mode_sets: tuple[tuple[tuple[tuple[int, int], ...], ...], ...]
    critical: np.ndarray
    upper: float
    tolerance: float = 0.01

    def n_modes(self, n: int) -> np.ndarray:
        """Number of coordinates (modes; a doublet counts 2) of each set of doublet n."""
        return np.array([_n_coords(s) for s in self.mode_sets[self.doublets.index(n)]])

    def series(self, preset: str, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``(n_modes, critical)`` of doublet n under ``preset``."""
        j = self.doublets.index(n)
        k = len(self.mode_sets[j])
        return self.n_modes(n), self.critical[self.presets.index(preset), j, :k]

    def modes_needed(self, preset: str, n: int) -> int | None:
        """Fewest modes from which every larger set agrees with the largest to ``tolerance``.

        Agreement is ``|mu - mu_largest| <= tolerance * mu_largest`` (both NaN
        agree: stable on the range).  None if only the largest set agrees
        (not converged within the sets).
        """
        nm, c = self.series(preset, n)
        ref = c[-1]

        def ok(x: float) -> bool:
            if math.isnan(ref) or math.isnan(x):
                return math.isnan(ref) and math.isnan(x)
            return abs(x - ref) <= self.tolerance * max(abs(ref), 1e-12)

        good = [ok(float(x)) for x in c]
        k = len(c) - 1
        while k > 0 and good[k - 1]:
            k -= 1
        return None if k == len(c) - 1 and len(c) > 1 else int(nm[k])

    def to_xarray(self):  # noqa: ANN201 - xarray imported lazily
        """Dataset with ``critical_friction(readings, n, set)`` and ``n_modes(n, set)``."""
        import xarray as xr

        k = self.critical.shape[-1]
        nm = np.full((len(self.doublets), k), -1, dtype=int)
        for j, n in enumerate(self.doublets):
            v = self.n_modes(n)
            nm[j, : v.size] = v
        needed = np.array([[self.modes_needed(p, n) or -1 for n in self.doublets] for p in self.presets])
        return xr.Dataset(
            {
                "critical_friction": (("readings", "n", "set"), self.critical, {"units": "1", "long_name": "critical friction coefficient"}),
                "n_modes": (("n", "set"), nm, {"long_name": "modes in the set (doublet = 2; -1 = no set)"}),
                "modes_needed": (("readings", "n"), needed, {"long_name": f"modes for {100 * self.tolerance:g} % agreement (-1: not converged)"}),
            },
            coords={"readings": list(self.presets), "n": list(self.doublets), "set": np.arange(k)},
            attrs={"upper": self.upper, "tolerance": self.tolerance,
                   "mode_sets": "; ".join(f"n={n}: " + " ".join(f"{a},{b}" for a, b in self.mode_sets[j][-1])
                                          for j, n in enumerate(self.doublets))},
        )

    @classmethod
    def from_xarray(cls, ds) -> "TruncationStudy":  # noqa: ANN001 - xarray Dataset
        """Inverse of :meth:`to_xarray` for nested sets (each set a prefix of the largest)."""
        largest = {}
        for part in str(ds.attrs["mode_sets"]).split("; "):
            key, orders = part.split(": ")
            largest[int(key[2:])] = [tuple(int(x) for x in o.split(",")) for o in orders.split()]
        doublets = tuple(int(n) for n in ds["n"].values)
        sets = []
        for j, n in enumerate(doublets):
            full, out = largest[n], []
            for nm in ds["n_modes"].values[j]:
                if nm < 0:
                    continue
                k = next(i for i in range(1, len(full) + 1) if _n_coords(full[:i]) == nm)
                out.append(tuple(full[:k]))
            sets.append(tuple(out))
        return cls(doublets=doublets, presets=tuple(str(p) for p in ds["readings"].values), mode_sets=tuple(sets),
                   critical=np.asarray(ds["critical_friction"].values, float), upper=float(ds.attrs["upper"]),
                   tolerance=float(ds.attrs["tolerance"]))

    def table(self) -> str:
        """Markdown table: critical mu per preset and doublet against the size of the set.

        Columns are the sets in order (the k-th nested set of every doublet);
        each cell gives mu_cr and, in brackets, the number of modes of that set.
        """
        k = self.critical.shape[-1]
        head = "| readings | n | " + " | ".join(f"set {i + 1}" for i in range(k)) + " | modes for 1 % |"
        lines = [head, "|" + "---|" * (k + 3)]
        for p in self.presets:
            for n in self.doublets:
                nm, c = self.series(p, n)
                cells = [("stable" if math.isnan(b) else f"{b:.4f}") + f" ({int(a)})" for a, b in zip(nm, c)]
                cells += [""] * (k - len(cells))
                need = self.modes_needed(p, n)
                lines.append(f"| {p} | {n} | " + " | ".join(cells)
                             + f" | {'not converged' if need is None else need} |")
        return "\n".join(lines)


def truncation_study(
    system: BrakeSystem,
    doublets: Sequence[int] = (4, 5, 6, 7),
    mode_sets: Mapping[int, Sequence[Sequence[tuple[int, int]]]] | None = None,
    *,
    sizes: Sequence[int] = (1, 2, 3, 4, 6, 8, 11, 14),
    candidates: Sequence[tuple[int, int]] | None = None,
    presets: Sequence[str] = ("paper", "derived"),
    settings: FloquetSettings = PAPER_METHOD,
    upper: float = 1.0,
    scan: int = 11,
    xtol: float = 1e-3,
    tolerance: float = 0.01,
    progress: Progress | None = None,
) -> TruncationStudy:
    r"""Critical friction of each doublet from the 2x2 model and from nested N-mode models.

    Parameters
    ----------
    system
        Disc, contact and operation (the contact's friction is not used).
    doublets
        Nodal diameters n of the (n, 0) doublets studied.
    mode_sets
        Explicit nested mode sets per doublet (lists of analytic ``(n, m)``,
        the doublet first); default :func:`nested_mode_sets` of ``candidates``
        and ``sizes``.
    sizes
        Group counts of the default sets (1 = the doublet alone).
    candidates
        Modes that may be added; default :func:`candidate_orders` (n <= 8,
        m <= 1, below 20 kHz: 14 groups, 26 modes for the paper's disc).
    presets
        Readings presets.
    settings, upper, scan, xtol
        As :func:`critical_friction_n_mode` (``xtol`` relative to ``upper``).
    tolerance
        Relative agreement for :meth:`TruncationStudy.modes_needed`.
    progress
        Called with a message per critical value.
    """
    doublets = tuple(check_int("doublets", n, 1, 60) for n in doublets)
    for p in presets:
        if p not in READINGS_PRESETS:
            raise ParameterError("presets", p, "", f"names from {', '.join(READINGS_PRESETS)}")
    if mode_sets is None:
        cand = candidate_orders(system) if candidates is None else list(candidates)
        sets = {n: nested_mode_sets(system, n, cand, sizes) for n in doublets}
    else:
        sets = {n: [list(map(tuple, s)) for s in mode_sets[n]] for n in doublets}
    kmax = max(len(v) for v in sets.values())
    crit = np.full((len(presets), len(doublets), kmax), np.nan)
    for j, n in enumerate(doublets):
        for k, orders in enumerate(sets[n]):
            if tuple(orders[0]) != (n, 0):
                raise ParameterError(f"mode_sets[{n}][{k}][0]", orders[0], "", f"({n}, 0): the doublet first")
            shapes = analytic_mode_set(system.disc, orders)
            model = build_reduced_model(shapes, system.contact, system.operation.speed, system.disc.thickness)
            grp = mode_label(n, 0)
            for i, p in enumerate(presets):
                crit[i, j, k] = critical_friction_n_mode(model, grp, readings=READINGS_PRESETS[p], settings=settings,
                                                         upper=upper, scan=scan, xtol=xtol)
                if progress is not None:
                    progress(f"n={n} {p} {_n_coords(orders)} modes: mu_cr = {crit[i, j, k]:.4f}")
    return TruncationStudy(
        doublets=doublets,
        presets=tuple(presets),
        mode_sets=tuple(tuple(tuple(tuple(o) for o in s) for s in sets[n]) for n in doublets),
        critical=crit,
        upper=float(upper),
        tolerance=float(tolerance),
    )


def combine(studies: Sequence[TruncationStudy]) -> TruncationStudy:
    """One study from several with the same presets, upper and tolerance (e.g. one per doublet, run in parallel)."""
    if not studies:
        raise ParameterError("studies", [], "", "at least one TruncationStudy")
    first = studies[0]
    for st in studies[1:]:
        if (st.presets, st.upper, st.tolerance) != (first.presets, first.upper, first.tolerance):
            raise ParameterError("studies", "mixed settings", "", "the same presets, upper and tolerance")
    doublets = tuple(n for st in studies for n in st.doublets)
    if len(set(doublets)) != len(doublets):
        raise ParameterError("studies", list(doublets), "", "distinct doublets")
    sets = tuple(s for st in studies for s in st.mode_sets)
    kmax = max(len(s) for s in sets)
    crit = np.full((len(first.presets), len(doublets), kmax), np.nan)
    j = 0
    for st in studies:
        k = st.critical.shape[-1]
        crit[:, j : j + len(st.doublets), :k] = st.critical
        j += len(st.doublets)
    return TruncationStudy(doublets=doublets, presets=first.presets, mode_sets=sets, critical=crit,
                           upper=first.upper, tolerance=first.tolerance)


@dataclass(frozen=True)
class ContactAnisotropy:
    """How the other modes change a doublet's contact stiffness (quasi-static condensation at its frequency).

    ``added`` is the mean contact stiffness added to the doublet's own
    :math:`\\omega^2` (s^-2); ``anisotropy`` the period mean of half the
    eigenvalue difference of the condensed 2x2 normal-contact stiffness
    (s^-2): with the doublet alone it is :math:`k_cR_A|\\sin n\\theta_c|/(2n)`
    per unit modal mass; the lowest modes, whose :math:`\\omega^2` is of the
    size of the added stiffness, change it.
    """

    n: int
    modes: int
    added: float
    anisotropy: float


def contact_anisotropy(system: BrakeSystem, orders: Sequence[tuple[int, int]], *, n_time: int = 256) -> ContactAnisotropy:
    r"""The doublet ``orders[0]``'s normal-contact stiffness with the other modes of ``orders`` condensed out.

    .. math::

        K_{eff}(t) = K_{dd}(t) - K_{do}(t)\,\big(K_{oo}(t) - \omega_n^2 I\big)^{-1}K_{od}(t)

    for the frictionless model (normal contact stiffness only), d the doublet's
    coordinates and o the others: the static part of their influence at the
    doublet's frequency.
    """
    from ..reduced.readings import DERIVED

    shapes = analytic_mode_set(system.disc, orders)
    model = build_reduced_model(shapes, system.contact, system.operation.speed, system.disc.thickness)
    ps = periodic_system(model, readings=DERIVED, friction=0.0)
    om = shapes.omegas
    t = np.linspace(0.0, ps.period, int(n_time), endpoint=False)
    K = ps.K(t)
    d, o = [0, 1], list(range(2, om.size))
    w2 = om[0] ** 2
    half = []
    for Kt in K:
        A = Kt[np.ix_(d, d)]
        if o:
            A = A - Kt[np.ix_(d, o)] @ np.linalg.solve(Kt[np.ix_(o, o)] - w2 * np.eye(len(o)), Kt[np.ix_(o, d)])
        ev = np.linalg.eigvalsh(0.5 * (A + A.T))
        half.append(0.5 * (ev[1] - ev[0]))
    h0 = int(np.flatnonzero(ps.harmonics == 0)[0])
    added = float(np.mean(np.diag(ps.K_cos[h0])[:2] - om[:2] ** 2))
    return ContactAnisotropy(n=int(orders[0][0]), modes=int(om.size), added=added, anisotropy=float(np.mean(half)))
