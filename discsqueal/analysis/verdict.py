r"""One squeal verdict per disc, from a converged N-mode model.

The 2x2 model of a doublet leaves out the other modes, and with the contact
stiffness of a real pad that is not a small omission: the contact adds about
:math:`k_cR_A\theta_c/2 \approx 4\times10^7\ \mathrm{s^{-2}}` to every mode, of
the size of :math:`\omega^2` of the lowest modes, which changes the doublet's
contact anisotropy (docs/nmode.md).  So the verdict comes from the FE-backed
N-mode model, and the mode set is enlarged until the answer stops changing:

1. rung 0 is the 2x2 model of each doublet in the band (the paper's model);
2. rung k keeps every FE mode below a cutoff :math:`f_k` (default 1, 1.5, 2, 2.5
   and 3 times the top of the band), the lowest modes always included;
3. on each rung the critical friction of every doublet in the band (the
   smallest :math:`\mu` at which a Floquet mode dominated by that doublet
   grows) and the largest such exponent at the operating friction are found;
4. the ladder stops when the disc's critical friction (the smallest over the
   doublets; where none exists up to ``friction_max``, the exponent at the
   operating friction) has changed by less than the tolerance over the last
   *two* rungs: the ladder need not be monotone, so one small step is not
   enough.

At the operating friction of the final rung every unstable Floquet mode is
reported with its growth rate, damping ratio, the frequency a microphone
beside the stationary pad hears (fixed frame), the participation of each
doublet and the doublet that drives it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Sequence

import numpy as np

from ..errors import check_positive
from ..floquet.monodromy import state_trajectory
from ..floquet.participation import participation
from ..floquet.result import floquet_analysis, roundoff_threshold
from ..floquet.settings import HILL_FALLBACK, ROUNDOFF, FloquetSettings
from ..floquet.spectrum import floquet_spectrum, group_errors, group_exponents
from ..parameters import ModalDamping
from ..quantities import mode_label, mode_title
from ..reduced.fe_projection import FEProjection
from ..reduced.model import ReducedModel, periodic_system
from ..reduced.readings import ModelReadings
from .critical import ZeroCrossing, bisection_resolution, critical_value
from .truncation import HILL_ATOL, NOISE_FLOOR, continued_zero, judged_exponent, stability_floor

__all__ = ["CUTOFF_FACTORS", "DEFAULT_TOLERANCE", "NOISE_FLOOR", "LadderStep", "RungDoublet", "SquealVerdict",
           "UnstableMode", "fixed_frame_frequency", "ladder_change", "squeal_verdict"]

#: Relative change of the critical friction (or exponent) over the last two rungs that counts as converged.
DEFAULT_TOLERANCE = 0.01
#: Ladder cutoffs, in multiples of the top of the analysis band.
CUTOFF_FACTORS: tuple[float, ...] = (1.0, 1.5, 2.0, 2.5, 3.0)
#: Absolute floor (1/s) of the exponent-based convergence test (where no critical friction exists).
EXPONENT_FLOOR = 1.0

Progress = Callable[[str], None]


@dataclass(frozen=True)
class RungDoublet:
    """One doublet on one rung: critical friction (NaN: stable up to ``friction_max``) and exponent (1/s)."""

    n: int
    m: int
    critical_friction: float
    floquet_exponent: float
    #: Error bound (+-) of ``critical_friction`` on the final rung (:func:`_friction_errors`: the search's
    #: bracket and, on time-stepped spectra, the exponent left at the continued zero and the time
    #: discretisation); NaN where not estimated.
    critical_friction_error: float = float("nan")

    @property
    def label(self) -> str:
        return mode_label(self.n, self.m)


@dataclass(frozen=True)
class LadderStep:
    """One rung of the mode-count ladder.

    ``modes`` counts coordinates (a doublet is 2; the 2x2 rung is 2);
    ``cutoff_hz`` is NaN for the 2x2 rung; ``critical_friction`` and
    ``floquet_exponent`` are the disc's (smallest and largest over the doublets).
    """

    modes: int
    cutoff_hz: float
    critical_friction: float
    floquet_exponent: float
    doublets: tuple[RungDoublet, ...]

    def of(self, n: int, m: int) -> RungDoublet | None:
        return next((d for d in self.doublets if (d.n, d.m) == (n, m)), None)

    def to_dict(self) -> dict[str, Any]:
        return {"modes": self.modes, "cutoff_hz": _num(self.cutoff_hz), "critical_friction": _num(self.critical_friction),
                "floquet_exponent": _num(self.floquet_exponent),
                "doublets": {d.label: {"critical_friction": _num(d.critical_friction),
                                       "floquet_exponent": _num(d.floquet_exponent),
                                       **({"critical_friction_error": _num(d.critical_friction_error)}
                                          if not math.isnan(d.critical_friction_error) else {})}
                             for d in self.doublets}}


@dataclass(frozen=True)
class UnstableMode:
    """An unstable Floquet mode of the final rung at the operating friction."""

    n: int
    m: int
    frequency_hz: float
    growth_rate_per_s: float
    damping_ratio: float
    critical_friction: float
    participation: dict = field(default_factory=dict)

    @property
    def driver(self) -> str:
        return mode_label(self.n, self.m)

    def to_dict(self) -> dict[str, Any]:
        return {"n": self.n, "m": self.m, "frequency_hz": self.frequency_hz, "growth_rate_per_s": self.growth_rate_per_s,
                "damping_ratio": self.damping_ratio, "critical_friction": _num(self.critical_friction),
                "driver": self.driver, "participation": dict(self.participation)}


@dataclass(frozen=True)
class SquealVerdict:
    """The disc's verdict (see the module docstring); :meth:`statement` says it in words."""

    squeals: bool
    modes: int
    converged: bool
    tolerance: float
    change: float
    ladder: tuple[LadderStep, ...]
    unstable: tuple[UnstableMode, ...]
    friction: float
    friction_max: float
    model: str = "n-mode"
    band_hz: tuple[float, float] = (0.0, math.inf)
    outside: tuple[UnstableMode, ...] = ()
    #: Error bound of every critical friction from its bisection (absolute, +-); ``change`` is at
    #: least ``2 resolution / critical friction``: two values each within it may differ by that much.
    #: The final rung's doublets carry their whole error bound (``critical_friction_error``).
    resolution: float = 0.0

    @property
    def final(self) -> LadderStep:
        return self.ladder[-1]

    @property
    def critical_friction(self) -> float:
        return self.final.critical_friction

    @property
    def governing(self) -> RungDoublet | None:
        """The doublet with the smallest critical friction (or the largest exponent) on the final rung."""
        ds = self.final.doublets
        if not ds:
            return None
        finite = [d for d in ds if math.isfinite(d.critical_friction)]
        if finite:
            return min(finite, key=lambda d: d.critical_friction)
        return max(ds, key=lambda d: d.floquet_exponent)

    def _model_words(self) -> str:
        if self.converged:
            conv = f"converged to {100 * self.change:.1f} %"
        elif math.isfinite(self.change):
            conv = f"NOT converged: last change {100 * self.change:.1f} %"
        else:
            conv = "NOT converged: too few rungs to judge"
        return f"N-mode model, {self.modes} modes, {conv}"

    def _error_words(self, n: int, m: int) -> str:
        """`` +- 0.001`` where the final rung's error bound of the doublet's critical friction exceeds the
        rounding of its three printed decimals (time-stepped spectra: their discretisation), else nothing."""
        d = self.final.of(n, m)
        e = float("nan") if d is None else d.critical_friction_error
        return f" +- {e:.3f}" if math.isfinite(e) and e > 5e-4 else ""

    def statement(self) -> str:
        """One sentence an engineer can forward."""
        if not self.final.doublets:
            return "no doublet in the analysis band: no verdict"
        if self.squeals:
            u = self.unstable[0]
            crit = (f", critical friction {u.critical_friction:.3f}{self._error_words(u.n, u.m)}"
                    if math.isfinite(u.critical_friction) else "")
            return (f"squeals: {mode_title(u.n, u.m)} doublet, {u.frequency_hz / 1e3:.2f} kHz, growth "
                    f"{u.growth_rate_per_s:+.0f} 1/s{crit} ({self._model_words()})")
        g = self.governing
        if g is not None and math.isfinite(g.critical_friction):
            return (f"no squeal at friction {self.friction:g}; squeals from friction {g.critical_friction:.3f}"
                    f"{self._error_words(g.n, g.m)} ({mode_title(g.n, g.m)} doublet) ({self._model_words()})")
        return f"no squeal up to friction {self.friction_max:g} ({self._model_words()})"

    def to_dict(self) -> dict[str, Any]:
        """The machine-readable verdict (the ``"verdict"`` object of ``analyse --json``)."""
        g = self.governing
        return {"squeals": self.squeals, "statement": self.statement(), "model": self.model, "modes": self.modes,
                "converged": self.converged, "tolerance": self.tolerance, "change": _num(self.change),
                "resolution": self.resolution,
                "friction": self.friction, "friction_max": self.friction_max,
                "critical_friction": _num(self.critical_friction),
                "critical_friction_error": None if g is None else _num(g.critical_friction_error),
                "governing": None if g is None else g.label,
                "band_hz": list(self.band_hz),
                "ladder": [s.to_dict() for s in self.ladder], "unstable": [u.to_dict() for u in self.unstable],
                "unstable_outside_band": [u.to_dict() for u in self.outside]}


def _num(x: float) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


# ----------------------------------------------------------------------------- kernels of the search

def _groups(labels: Sequence[str]) -> dict[str, list[int]]:
    out: dict[str, list[int]] = {}
    for i, lab in enumerate(labels):
        out.setdefault(str(lab).split(" ", 1)[0], []).append(i)
    return out


def _disc_groups(groups: dict[str, list[int]]) -> list[str]:
    """The mode groups (``"n=4,m=0"``), not the pad's coordinates (``"pad"``)."""
    return [g for g in groups if g.startswith("n=")]


#: A rung's N-mode spectra run on the pool's workers (``squeal_verdict(pool=...)``) for models of at least this
#: many modes; a smaller model's spectrum (0.2 s at 14 modes) costs less than shipping it to a worker.
POOL_MIN_MODES = 30


def _group_spectrum(model: ReducedModel, readings: ModelReadings, settings: FloquetSettings,
                    damping: ModalDamping | None, mu: float) -> tuple[dict[str, float], dict[str, float], str]:
    """Per mode group at friction ``mu``: the largest exponent, its error bound, and the spectrum's method."""
    ps = periodic_system(model, friction=mu, readings=readings, damping=damping)
    spec = floquet_spectrum(ps, settings, atol=HILL_ATOL)
    groups = _groups(model.labels)
    return group_exponents(spec, groups), group_errors(spec, groups), spec.method


def _group_spectrum_task(task: tuple[Any, ...]) -> tuple[dict[str, float], dict[str, float], str]:
    """:func:`_group_spectrum` of one ``(model, readings, settings, damping, mu)`` (a pool worker's task)."""
    return _group_spectrum(*task)


class _GroupExponents:
    """Largest exponent of the Floquet modes dominated by each group (and its error bound), memoised by friction.

    ``pool``: an executor (``workers``, and ``run(fn, items)`` yielding ``(index, result or exception)``, as
    :class:`discsqueal.study.executors.LocalExecutor`) on which :meth:`prefetch` computes several frictions at
    once; used for models of at least :data:`POOL_MIN_MODES` modes.  A spectrum is the same wherever it is
    computed (one BLAS thread everywhere), so the pool changes the time, not the numbers.
    """

    def __init__(self, model: ReducedModel, readings: ModelReadings, settings: FloquetSettings,
                 damping: ModalDamping | None, pool: Any = None) -> None:
        self.model, self.readings, self.settings, self.damping = model, readings, settings, damping
        self.groups = _groups(model.labels)
        self.cache: dict[float, dict[str, float]] = {}
        self.errors: dict[float, dict[str, float]] = {}
        self.methods: dict[float, str] = {}
        self.pool = pool if pool is not None and int(getattr(pool, "workers", 1)) > 1 \
            and model.n_modes >= POOL_MIN_MODES else None

    @property
    def workers(self) -> int:
        return int(self.pool.workers) if self.pool is not None else 1

    def _store(self, key: float, value: tuple[dict[str, float], dict[str, float], str]) -> None:
        self.cache[key], self.errors[key], self.methods[key] = value

    def at(self, mu: float) -> dict[str, float]:
        key = float(mu)
        if key not in self.cache:
            self._store(key, _group_spectrum(self.model, self.readings, self.settings, self.damping, key))
        return self.cache[key]

    def prefetch(self, mus: Any, spare: Sequence[float] = ()) -> None:
        """Compute the frictions ``mus`` not memoised yet, on the pool's workers at once (if there is a pool);
        ``spare``: frictions needed later, computed now where they fill a round that would leave a worker idle."""
        todo = sorted({float(m) for m in np.ravel(mus)} - set(self.cache))
        if self.pool is None or len(todo) < 2:
            return
        for m in spare:
            if len(todo) % self.workers and float(m) not in self.cache and float(m) not in todo:
                todo.append(float(m))
        for m, res in zip(todo, self.spectra(self.settings, todo)):
            self._store(m, res)

    def spectra(self, settings: FloquetSettings | Sequence[FloquetSettings],
                mus: Sequence[float]) -> list[tuple[dict[str, float], ...]]:
        """:func:`_group_spectrum` of the model at each friction ``mus`` with ``settings`` (one for all, or one
        per friction; not memoised), on the pool's workers at once where there is a pool and more than one,
        in order."""
        per = [settings] * len(mus) if isinstance(settings, FloquetSettings) else list(settings)
        tasks = [(self.model, self.readings, st, self.damping, float(m)) for st, m in zip(per, mus)]
        if self.pool is None or len(tasks) < 2:
            return [_group_spectrum_task(t) for t in tasks]
        out: list = [None] * len(tasks)
        for i, res in self.pool.run(_group_spectrum_task, tasks):
            if isinstance(res, BaseException):
                raise res
            out[i] = res
        return out

    def judged(self, mu: float, group: str, threshold: float) -> float:
        """The exponent as the search judges it (:func:`~discsqueal.analysis.truncation.judged_exponent`)."""
        e = self.at(mu)[group]
        return judged_exponent(e, self.errors[float(mu)][group], self.methods[float(mu)], self.settings, threshold)


def _rung(model: ReducedModel, labels: Sequence[str], readings: ModelReadings, settings: FloquetSettings,
          damping: ModalDamping | None, friction: float, upper: float, xtol: float, scan: int,
          pool: Any = None) -> tuple[RungDoublet, ...]:
    """Critical friction and operating exponent of every doublet ``labels`` in one N-mode model (the scan
    ``workers`` values at a time and each search step's rows at once on the ``pool``, if one is used)."""
    return _rung_search(model, labels, readings, settings, damping, friction, upper, xtol, scan, pool)[0]


def _time_stepped(ge: _GroupExponents, mu: float) -> bool:
    """Whether the spectrum at ``mu`` was time stepped (not resolved by Hill's method)."""
    return ge.methods[float(mu)] != "hill"


def _rung_search(model: ReducedModel, labels: Sequence[str], readings: ModelReadings, settings: FloquetSettings,
                 damping: ModalDamping | None, friction: float, upper: float, xtol: float, scan: int,
                 pool: Any = None) -> tuple[tuple[RungDoublet, ...], _GroupExponents, np.ndarray,
                                            tuple[ZeroCrossing | None, ...]]:
    """:func:`_rung`, with the memoised exponents of its search, the thresholds it compared them with and
    each doublet's zero crossing (for :func:`_friction_errors`).

    Where the final bracket of a crossing holds a time-stepped spectrum, the search counted a point as
    unstable only above the noise floor (:data:`~discsqueal.analysis.truncation.NOISE_FLOOR`, 0.1 1/s), so
    its bracket lies floor / slope above the exponent's zero (1e-3 in friction on the five-bolt disc); the
    doublet's critical friction is then the zero of the line through the bracket's two exponents
    (:func:`~discsqueal.analysis.truncation.continued_zero`), the floor serving only to decide that the
    doublet crosses.  Hill-resolved and mixed brackets keep the midpoint.
    """
    ge = _GroupExponents(model, readings, settings, damping, pool)
    om = model.omegas
    # time stepping: the noise floor; Hill: round-off only, and its own error estimate in ``judged``
    floor = stability_floor(settings)
    thr = np.array([max(floor, ROUNDOFF * float(np.mean(om[ge.groups[g]]))) for g in labels])

    def expo(vals: np.ndarray) -> np.ndarray:
        ge.prefetch(vals, spare=(friction,))  # the operating point, where a worker would idle
        return np.array([[ge.judged(v, g, t) for v in row] for g, t, row in zip(labels, thr, vals)])

    crit = critical_value(expo, upper=upper, threshold=thr, scan=scan, xtol=xtol, batch=len(labels),
                          sequential=ge.workers)
    op = ge.at(friction)
    out, zeros = [], []
    for g, c in zip(labels, crit):
        n, m = (int(x.split("=")[1]) for x in g.split(","))
        zc = continued_zero({mu: ex[g] for mu, ex in ge.cache.items()}, ge.methods, float(c), upper)
        zeros.append(zc)
        out.append(RungDoublet(n=n, m=m, critical_friction=float(c) if zc is None else zc.zero,
                               floquet_exponent=float(op[g])))
    return tuple(out), ge, thr, tuple(zeros)


#: Steps per revolution of the second spectrum of :func:`_friction_errors`, as a multiple of ``settings.steps``.
TIME_CHECK_FACTOR = 2


def _friction_errors(ge: _GroupExponents, labels: Sequence[str], thr: np.ndarray, doublets: Sequence[RungDoublet],
                     resolution: float, zeros: Sequence[ZeroCrossing | None]) -> tuple[RungDoublet, ...]:
    r"""The doublets of a rung with the error bound of each critical friction (``critical_friction_error``).

    A crossing judged on Hill-resolved spectra (their error bounds already lower the judged exponent) is
    bounded by the search's bracket, ``resolution``.  On time-stepped spectra (the large FE rungs, where Hill
    falls back to multiple shooting) the critical friction is the zero :math:`z` continued from the final
    bracket (``zeros``, :func:`_rung_search`), and two spectra at :math:`z` bound it, each term over the
    slope :math:`s` of the group exponent:

    * the line: the exponent at :math:`z` itself, :math:`|x_k(z)| / s` (the exponent is not exactly linear
      between the floor's crossing and its zero), with :math:`s` here the secant from :math:`z` to the
      bracket's upper end (a baseline of floor / slope, wide enough that the exponents' noise does not
      enter as it would over the narrow bracket);
    * the time discretisation: the exponent at :math:`z` from ``TIME_CHECK_FACTOR`` times the steps,
      :math:`x_{2k}`, against :math:`x_k`; :math:`2|x_{2k} - x_k| / s` (the sampled piecewise-constant
      system converges at second order here: its k error is about :math:`\tfrac43|x_{2k} - x_k|`).

    Where no zero could be continued (a flat or non-linear exponent, :func:`~discsqueal.analysis.critical.zero_crossing`)
    the critical friction is the floor's crossing, and the floor's shift floor / s enters instead of the line
    term, with the discretisation term at the bracket's upper end (s across the bracket).

    On the five-bolt disc's 35-mode rung (paper pad, k = 720) the floor's crossing of n = 5 lay 1.06e-3 above
    the zero at 2880 steps, ten times the bracket (``benchmarks/bench_friction_error.py``, ``docs/nmode.md``).
    Two spectra per crossing (one at twice the steps), on the pool's workers where there is one.
    """
    evaluated = np.array(sorted(ge.cache))
    fine = ge.settings.with_(steps=TIME_CHECK_FACTOR * ge.settings.steps)
    plan = []  # (doublet index, group, where, slope, floor or None for a continued zero)
    errs = [float("nan")] * len(doublets)
    for i, (g, t, d, zc) in enumerate(zip(labels, thr, doublets, zeros)):
        c = d.critical_friction
        if not math.isfinite(c):
            continue
        if zc is not None:
            plan.append((i, g, zc.zero, math.nan, None))  # its slope: the secant to z, below
            continue
        lo, hi = evaluated[evaluated < c], evaluated[evaluated > c]
        if lo.size == 0 or hi.size == 0:
            errs[i] = math.inf
            continue
        a, b = float(lo[-1]), float(hi[0])
        if not (_time_stepped(ge, a) or _time_stepped(ge, b)):
            errs[i] = float(resolution)
            continue
        slope = (ge.cache[b][g] - ge.cache[a][g]) / (b - a)
        if not slope > 0.0:
            errs[i] = math.inf
            continue
        floor = max(float(t), NOISE_FLOOR) if ge.settings.method == "hill" else float(t)
        plan.append((i, g, b, slope, floor))
    points = [(ge.settings, x) for _, _, x, _, f in plan if f is None] + [(fine, x) for _, _, x, _, _ in plan]
    spectra = iter(ge.spectra([st for st, _ in points], [x for _, x in points]))
    here = {i: next(spectra)[0][g] for i, g, _, _, f in plan if f is None}
    for i, g, x, slope, floor in plan:
        x_k = here[i] if floor is None else ge.cache[x][g]
        drift = abs(next(spectra)[0][g] - x_k)
        if floor is None:  # the secant from z to the bracket's upper end: a baseline of floor / slope
            b = zeros[i].high
            slope = (ge.cache[b][g] - x_k) / (b - x) if b > x else math.nan
        if not slope > 0.0:
            errs[i] = math.inf
            continue
        errs[i] = float(resolution) + ((abs(x_k) if floor is None else floor) + 2.0 * drift) / slope
    return tuple(replace(d, critical_friction_error=e) for d, e in zip(doublets, errs))


def _two_by_two(projection: FEProjection, doublets: Sequence[Any], readings: ModelReadings,
                settings: FloquetSettings, damping: ModalDamping | None, friction: float, upper: float, xtol: float,
                scan: int) -> tuple[RungDoublet, ...]:
    out = []
    for d in doublets:
        model = projection.model([d.low, d.high], doublet_n=d.n)

        def make(mu: Any, model: ReducedModel = model) -> Any:
            return periodic_system(model, friction=mu, readings=readings, damping=damping)

        thr = roundoff_threshold(make(0.0))

        def expo(v: Any, make: Any = make, thr: Any = thr) -> np.ndarray:
            if settings.method != "hill":
                return floquet_analysis(make(v), settings).floquet_exponent
            r = floquet_analysis(make(v), settings, error_estimate=True)  # unstable above max(round-off, error)
            return r.floquet_exponent - np.maximum(0.0, r.error_estimate - thr)

        crit = critical_value(expo, upper=upper, threshold=thr, scan=scan, xtol=xtol)[0]
        e = float(floquet_analysis(make(friction), settings).floquet_exponent)
        out.append(RungDoublet(n=d.n, m=d.m, critical_friction=float(crit), floquet_exponent=e))
    return tuple(out)


def _step(modes: int, cutoff: float, ds: tuple[RungDoublet, ...]) -> LadderStep:
    crits = [d.critical_friction for d in ds if math.isfinite(d.critical_friction)]
    return LadderStep(modes=modes, cutoff_hz=cutoff, critical_friction=min(crits) if crits else float("nan"),
                      floquet_exponent=max((d.floquet_exponent for d in ds), default=float("nan")), doublets=ds)


def ladder_change(ladder: Sequence[LadderStep]) -> float:
    """The larger relative change over the last two N-mode rungs (inf with fewer than three N-mode rungs).

    The disc quantity is its critical friction, or its exponent at the
    operating friction (with a floor of :data:`EXPONENT_FLOOR` 1/s) where no
    rung has a critical friction; a critical friction that appears or
    vanishes between rungs is an infinite change.
    """
    ch = _changes(ladder)
    return max(ch[-2:]) if len(ch) >= 2 else math.inf


def _resolved(change: float, last: LadderStep, resolution: float) -> float:
    """``change``, at least the relative change two critical frictions within +-``resolution`` can hide."""
    if math.isfinite(change) and math.isfinite(last.critical_friction) and last.critical_friction > 0:
        return max(change, 2.0 * resolution / last.critical_friction)
    return change


def _changes(ladder: Sequence[LadderStep]) -> list[float]:
    """Relative change of the disc quantity between consecutive N-mode rungs (the 2x2 rung excluded)."""
    nm = [s for s in ladder if math.isfinite(s.cutoff_hz)]
    out = []
    for a, b in zip(nm, nm[1:]):
        if math.isfinite(a.critical_friction) and math.isfinite(b.critical_friction):
            out.append(abs(b.critical_friction - a.critical_friction) / max(abs(b.critical_friction), 1e-12))
        elif math.isfinite(a.critical_friction) != math.isfinite(b.critical_friction):
            out.append(math.inf)
        else:
            out.append(abs(b.floquet_exponent - a.floquet_exponent) / max(abs(b.floquet_exponent), EXPONENT_FLOOR))
    return out


def fixed_frame_frequency(system: Any, model: ReducedModel, settings: FloquetSettings, vector: np.ndarray,
                          exponent: complex, radius: float, angle: float, frozen_frequency: float | None = None) -> float:
    r"""Frequency (Hz) of a Floquet mode heard at a fixed point beside the pad.

    The displacement at the fixed point :math:`(r_0, \theta_0)`,
    :math:`w(t) = \sum_i \Phi_i(r_0, \theta_0 - \Omega t)\,q_i(t) = e^{\lambda t}P(t)`,
    has a revolution-periodic :math:`P`; its strongest harmonic :math:`k^*`
    gives the heard frequency :math:`|\operatorname{Im}\lambda + k^*\Omega|/2\pi`.
    The ``settings.steps`` samples per revolution resolve :math:`|k^*| <`
    ``steps / 2``: pass the mode's frozen frequency (rad/s, e.g.
    :math:`\sqrt{K_{ii}}` averaged over its dominant coordinates, contact
    stiffness included) as ``frozen_frequency`` so the search starts at the
    right branch of :math:`\operatorname{Im}\lambda`.
    """
    k = settings.steps
    T = float(system.revolution_period)
    # the exponent's imaginary part is known only modulo 2 pi / T; the k samples resolve harmonics
    # |j| < k/2 around it, so start from the branch nearest the mode's frozen frequency
    lam_im = float(np.imag(exponent))
    if frozen_frequency is not None:
        lam_im += 2.0 * math.pi / T * round((frozen_frequency - lam_im) * T / (2.0 * math.pi))
    t, X = state_trajectory(system, settings.with_(over="revolution"), vector, growth=float(np.real(exponent)))
    m = model.n_modes  # the disc modes (a pad's coordinates follow them)
    q = X[:, :m]
    Om = model.speed
    phi = angle - Om * t
    shapes = model.shapes
    grid = getattr(shapes, "grid", None)
    if grid is not None:  # tabulated FE modes: the nearest grid radius and grid angles
        r0 = float(grid.r[int(np.argmin(np.abs(grid.r - radius)))])
        phi = grid.phi0 + np.rint((phi - grid.phi0) / grid.dphi) * grid.dphi
    else:
        r0 = float(radius)
    vals = shapes.evaluate(np.full(phi.shape, r0), phi).w  # (m, k)
    w = np.einsum("ji,ij->j", q, vals)
    P = w * np.exp(-1j * lam_im * t)
    spec = np.abs(np.fft.fft(P))
    harm = np.fft.fftfreq(k, d=1.0 / k)  # integer harmonics of the revolution
    kstar = float(harm[int(np.argmax(spec))])
    return abs(lam_im + kstar * 2.0 * math.pi / T) / (2.0 * math.pi)


def squeal_verdict(
    projection: FEProjection,
    table: Any,
    doublets: Sequence[Any],
    *,
    readings: ModelReadings,
    settings: FloquetSettings,
    damping: ModalDamping | None = None,
    friction_max: float = 1.0,
    band_top_hz: float,
    band_low_hz: float = 0.0,
    tolerance: float = DEFAULT_TOLERANCE,
    cutoff_factors: Sequence[float] = CUTOFF_FACTORS,
    xtol: float = 2.5e-4,
    scan: int = 11,
    progress: Progress | None = None,
    pool: Any = None,
) -> SquealVerdict:
    """The disc's squeal verdict from the mode-count ladder of the FE-backed N-mode model.

    Parameters
    ----------
    projection
        FE modes tabulated on the contact (:func:`~discsqueal.reduced.fe_projection.fe_projection`),
        every FE mode the ladder may use.
    table
        Their identification (:class:`~discsqueal.fem.identify.ModeTable`), in the same order.
    doublets
        The doublets in the analysis band (:class:`~discsqueal.fem.identify.Doublet`).
    readings, settings
        Model readings and Floquet settings.
    damping
        Modal damping of the disc modes (:class:`~discsqueal.parameters.ModalDamping`).
    friction_max
        Upper end of the critical-friction searches.
    band_top_hz, band_low_hz
        The analysis band: the ladder cutoffs are ``cutoff_factors`` times its top;
        an unstable Floquet mode heard outside it is reported apart
        (:attr:`SquealVerdict.outside`), not as the disc's squeal.
    tolerance
        Relative change over the last two rungs that counts as converged.
    xtol, scan
        Critical-friction bisection tolerance (relative to ``friction_max``) and scan points.
        The resulting error bound of each critical friction
        (:func:`~discsqueal.analysis.critical.bisection_resolution`, 1e-4 at the defaults) is
        :attr:`SquealVerdict.resolution`; a ladder change below what it can resolve is reported
        as that floor, never as 0.
    progress
        Called with a message per rung.
    pool
        An executor for the rungs' N-mode spectra (:class:`_GroupExponents`; e.g.
        :class:`discsqueal.study.executors.LocalExecutor`, which ``discsqueal analyse`` starts with
        ``--workers``); None: in this process.  The verdict is the same either way.
    """
    tolerance = check_positive("tolerance", tolerance)
    res = bisection_resolution(friction_max, scan, xtol)
    say = progress or (lambda msg: None)
    friction = float(projection.system.contact.friction)
    freqs = np.array([md.frequency_hz for md in table.modes])
    labels = [mode_label(d.n, d.m) for d in doublets]
    say("mode-count ladder: 2x2 models")
    ladder = [_step(2, float("nan"), _two_by_two(projection, doublets, readings, settings, damping, friction,
                                                  friction_max, xtol, scan))]
    need = {i for d in doublets for i in (d.low, d.high)}
    converged, change, last_model = False, math.inf, None
    prev = -1
    for f in cutoff_factors:
        cutoff = float(f) * band_top_hz
        idx = sorted(set(np.flatnonzero(freqs <= cutoff * (1 + 1e-9)).tolist()) | need)
        if len(idx) == prev or not doublets:
            continue
        prev = len(idx)
        say(f"mode-count ladder: {len(idx)} modes below {cutoff:.0f} Hz")
        model = projection.model(idx)
        ds, search, thr, zeros = _rung_search(model, labels, readings, settings, damping, friction, friction_max,
                                              xtol, scan, pool)
        ladder.append(_step(len(idx), cutoff, ds))
        last_model, last_search = model, (search, thr, zeros)
        change = _resolved(ladder_change(ladder), ladder[-1], res)
        if change <= tolerance:
            converged = True
            break
    if not math.isfinite(change):
        ch = _changes(ladder)
        change = _resolved(ch[-1], ladder[-1], res) if ch else math.inf
    found: tuple[UnstableMode, ...] = ()
    if last_model is not None:
        say("error bounds of the final rung's critical frictions")
        final = ladder[-1]
        ladder[-1] = replace(final, doublets=_friction_errors(last_search[0], labels, last_search[1],
                                                              final.doublets, res, last_search[2]))
        found = _unstable_modes(last_model, ladder[-1], readings, settings, damping, projection)
    inside = tuple(u for u in found if band_low_hz <= u.frequency_hz <= band_top_hz)
    outside = tuple(u for u in found if u not in inside)
    return SquealVerdict(squeals=bool(inside), modes=ladder[-1].modes, converged=converged, tolerance=tolerance,
                         change=change, ladder=tuple(ladder), unstable=inside, friction=friction,
                         friction_max=float(friction_max), band_hz=(float(band_low_hz), float(band_top_hz)),
                         outside=outside, resolution=float(res))


def _unstable_modes(model: ReducedModel, rung: LadderStep, readings: ModelReadings, settings: FloquetSettings,
                    damping: ModalDamping | None, projection: FEProjection) -> tuple[UnstableMode, ...]:
    """Unstable Floquet modes of ``model`` at the operating friction, least stable first."""
    ps = periodic_system(model, readings=readings, damping=damping)
    groups = _groups(model.labels)
    floor = NOISE_FLOOR  # these exponents come from time stepping (the participation), Hill or not
    if settings.method == "hill":  # the Floquet modes over time (heard frequency) come from time stepping
        settings = settings.with_(method=HILL_FALLBACK)
    part = participation(ps, groups, settings=settings.with_(over="revolution"))
    K0 = ps.K_cos[int(np.flatnonzero(ps.harmonics == 0)[0])]  # mean stiffness, contact included
    c = projection.system.contact
    out = []
    for j in np.flatnonzero(part.resolved):
        lam, vec = part.exponents[j], part.vectors[:, j]
        if lam.imag < 0:  # the conjugate of a pair: the same physical mode, taken with positive frequency
            lam, vec = np.conj(lam), np.conj(vec)
        g = part.dominant_group[j]
        if g not in _disc_groups(groups):  # a pad-dominated mode: named after the doublet it moves most
            g = max(_disc_groups(groups), key=lambda name: part.matrix[j][part.groups.index(name)])
        members = groups[g]
        thr = max(floor, ROUNDOFF * float(np.mean(model.omegas[members])))
        if not lam.real > thr:
            continue
        n, m = (int(x.split("=")[1]) for x in g.split(","))
        f = fixed_frame_frequency(ps, model, settings, vec, lam,
                                  0.5 * (c.inner_radius + c.outer_radius), c.center,
                                  frozen_frequency=float(np.sqrt(np.mean(K0[members, members]))))
        w = 2.0 * math.pi * f
        d = rung.of(n, m)
        share = {name: round(float(p), 6) for name, p in zip(part.groups, part.matrix[j]) if p >= 1e-4}
        out.append(UnstableMode(n=n, m=m, frequency_hz=f, growth_rate_per_s=float(lam.real),
                                damping_ratio=float(-lam.real / math.hypot(lam.real, w)),
                                critical_friction=d.critical_friction if d is not None else float("nan"),
                                participation=share))
    # a conjugate pair is one physical mode: keep one of each (same growth, same driver)
    seen, unique = set(), []
    for u in out:
        key = (u.n, u.m, round(u.growth_rate_per_s, 6))
        if key not in seen:
            seen.add(key)
            unique.append(u)
    return tuple(unique)
