"""Geometry to squeal verdict: mesh -> FE modes -> doublets and splits -> reduced models -> Floquet.

:func:`analyse` runs the whole chain for one disc geometry and one set of
contact and operating conditions and returns an :class:`AnalysisResult`
(frozen, plain data).  Its :attr:`AnalysisResult.verdict` is the disc's one
answer (:mod:`discsqueal.analysis.verdict`): the converged FE-backed N-mode
model, its mode-count ladder and every unstable Floquet mode.  Beside it, for
every doublet whose two frequencies lie in the analysis band, the explanation
columns:

- the FE split and its orientation, and the first-order perturbation estimate
  of the split from the analytic modes;
- the FE-backed 2x2 model (the real, perturbed FE pair with its real split):
  largest Floquet exponent at the operating point, equivalent damping ratio,
  verdict and critical friction coefficient;
- the paper's analytic model with the FE split imposed;
- the frozen complex-eigenvalue analysis (CEA) of the 2x2 model: the largest
  real part over 64 rotor angles;
- the N-mode model's critical friction and exponent of the Floquet modes
  dominated by that doublet, and in words where these disagree.

The same inputs give the same numbers (deterministic meshing and start vectors).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Callable, Sequence

import numpy as np

from ..errors import ParameterError, check_choice
from ..fem.perturbation import estimate_split
from ..floquet.result import floquet_analysis, roundoff_threshold
from ..floquet.frozen import frozen_eigenvalues
from ..parameters import PLATE_THEORIES, BrakeSystem
from ..quantities import mode_label, mode_title
from ..reduced.contact import default_n_time
from ..reduced.doublet import doublet_reduced_model, split_omegas
from ..reduced.fe_projection import fe_projection
from ..reduced.model import periodic_system
from .conditions import AnalysisSettings, Conditions
from .critical import critical_value
from .fe import FEStage, plate_theory_note, solve_fe
from .verdict import SquealVerdict, squeal_verdict

__all__ = ["ANALYSE_PLATE_THEORY", "AnalysisResult", "DoubletVerdict", "analyse", "fe_stage"]

#: Plate theory of :func:`analyse` (and ``discsqueal analyse``) when none is given: Mindlin, since
#: Kirchhoff overestimates the paper's 28 mm disc by 6-29 % for n = 0..8 (docs/thick_plates.md).
ANALYSE_PLATE_THEORY = "mindlin"

Progress = Callable[[str], None]


@dataclass(frozen=True)
class DoubletVerdict:
    """Everything discsqueal says about one doublet (SI units, split in %)."""

    n: int
    m: int
    f_low_hz: float
    f_high_hz: float
    split_percent: float
    orientation_deg: float
    split_estimate_percent: float
    floquet_exponent: float
    damping_ratio: float
    critical_friction: float
    analytic_floquet_exponent: float
    analytic_critical_friction: float
    n_mode_floquet_exponent: float = float("nan")
    exponent_error: float = float("nan")
    verdict: str = ""
    frequency_error_hz: float = float("nan")
    split_error_percent: float = float("nan")
    n_mode_critical_friction: float = float("nan")
    cea_max_real: float = float("nan")
    #: Error bound (+-) of ``n_mode_critical_friction`` (the final rung's ``critical_friction_error``).
    n_mode_critical_friction_error: float = float("nan")

    @property
    def label(self) -> str:
        return mode_label(self.n, self.m)


@dataclass(frozen=True, eq=False)
class AnalysisResult:
    """Result of :func:`analyse`: the disc's :attr:`verdict`, the per-doublet explanation columns, the modes."""

    name: str
    system: BrakeSystem
    settings: AnalysisSettings
    frequencies_hz: np.ndarray
    mode_n: np.ndarray
    mode_m: np.ndarray
    verdicts: tuple[DoubletVerdict, ...]
    verdict: SquealVerdict | None
    dofs: int
    timings: dict = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    plate_theory: str = "kirchhoff"

    @property
    def statement(self) -> str:
        """The verdict in words (one sentence)."""
        if self.verdict is None:
            return "no N-mode verdict (n_mode = false): see the per-doublet 2x2 columns"
        return self.verdict.statement()

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary: ``"verdict"`` first (the contract of ``analyse --json``), then the details."""
        return {
            "verdict": None if self.verdict is None else self.verdict.to_dict(),
            "notes": list(self.notes),
            "disc": self.name,
            "plate_theory": self.plate_theory,
            "dofs": self.dofs,
            "friction": self.system.contact.friction,
            "readings": self.settings.readings.name,
            "pad": None if self.system.pad is None else asdict(self.system.pad),
            "friction_velocity_slope_s_per_m": self.system.contact.friction_velocity_slope,
            "pressure_slopes": [self.system.contact.pressure_tangential_slope, self.system.contact.pressure_radial_slope],
            "modes": [
                {"n": int(n), "m": int(m), "frequency_hz": float(f)}
                for f, n, m in zip(self.frequencies_hz, self.mode_n, self.mode_m)
            ],
            "doublets": [asdict(v) for v in self.verdicts],
            "timings_s": self.timings,
        }

    def to_xarray(self) -> Any:
        import xarray as xr

        vs = self.verdicts
        dv = {k: ("doublet", np.array([getattr(v, k) for v in vs])) for k in DoubletVerdict.__dataclass_fields__}
        units = {"f_low_hz": "Hz", "f_high_hz": "Hz", "split_percent": "%", "orientation_deg": "deg",
                 "split_estimate_percent": "%", "floquet_exponent": "1/s", "analytic_floquet_exponent": "1/s",
                 "n_mode_floquet_exponent": "1/s", "exponent_error": "1/s", "frequency_error_hz": "Hz",
                 "split_error_percent": "%", "verdict": "", "cea_max_real": "1/s"}
        ds = xr.Dataset(
            {k: (d, np.asarray(v, dtype="i1") if v.dtype == bool else (v.astype(str) if v.dtype.kind in "OU" else v),
                 {"units": units.get(k, "1")}) for k, (d, v) in dv.items()},
        )
        ds["frequency_hz"] = ("mode", self.frequencies_hz, {"units": "Hz"})
        ds["mode_n"] = ("mode", self.mode_n)
        ds["mode_m"] = ("mode", self.mode_m)
        c = self.system.contact
        attrs = {
            "disc": self.name, "plate_theory": self.plate_theory, "dofs": self.dofs, "readings": self.settings.readings.name,
            "friction": c.friction, "contact_angle_deg": c.angle_deg, "contact_stiffness_N_m3": c.stiffness,
            "pre_stress_Pa": c.pre_stress, "contact_inner_radius_m": c.inner_radius, "contact_outer_radius_m": c.outer_radius,
            "contact_center_deg": math.degrees(c.center), "speed_rad_s": self.system.operation.speed,
            **self.settings.floquet.describe(),
            "band_low_hz": self.settings.band_hz[0], "band_high_hz": self.settings.band_hz[1],
            "statement": self.statement,
        }
        v = self.verdict
        if v is not None:
            attrs.update({"squeals": int(v.squeals), "verdict_modes": v.modes, "verdict_converged": int(v.converged),
                          "verdict_tolerance": v.tolerance})
            ds["ladder_modes"] = ("rung", np.array([s.modes for s in v.ladder]))
            ds["ladder_critical_friction"] = ("rung", np.array([s.critical_friction for s in v.ladder]), {"units": "1"})
            ds["ladder_floquet_exponent"] = ("rung", np.array([s.floquet_exponent for s in v.ladder]), {"units": "1/s"})
        ds.attrs.update(attrs)
        return ds


def _max_order(n: int) -> int:
    """Angular harmonics resolved for doublet n: the products of perturbed modes carry n +- 8."""
    return 2 * n + 8


def fe_stage(geometry: Any, *, mesh_settings: Any = None, band_hz: tuple[float, float] = (0.0, 15000.0),
             element: str = "argyris", progress: Progress | None = None, top_hz: float | None = None,
             plate_theory: str = "kirchhoff", cache: Any = None, nominal: FEStage | None = None) -> FEStage:
    """FE modes from 0 Hz to ``top_hz`` (default the top of the band +3 %), identified (:func:`~discsqueal.analysis.fe.solve_fe`).

    The solve always starts at 0 Hz, whatever the lower end of the analysis
    band: the N-mode model needs the lowest modes, whose squared frequencies
    are of the size of the contact stiffness and which change the verdict of
    the squeal-relevant doublets (docs/nmode.md).  ``analyse`` solves up to
    the largest cutoff of the mode-count ladder
    (:attr:`~discsqueal.analysis.conditions.AnalysisSettings.solve_top_hz`).
    ``cache`` and ``nominal`` as in :func:`~discsqueal.analysis.fe.solve_fe`.
    """
    lo, hi = (float(x) for x in band_hz)
    top = hi * 1.03 if top_hz is None else float(top_hz)
    try:
        return solve_fe(geometry, mesh_settings=mesh_settings, band_hz=(0.0, top), element=element,
                        progress=progress, plate_theory=plate_theory, cache=cache, nominal=nominal)
    except ParameterError as exc:
        if exc.name != "band_hz":
            raise
        raise ParameterError("analysis.band_hz", [lo, hi], "Hz",
                             "a band whose top lies above the lowest mode (modes are solved from 0 Hz to 1.03 x the top)") from None


def analyse(geometry: Any, conditions: Conditions, *, mesh_settings: Any = None, progress: Progress | None = None,
            fe: FEStage | None = None, plate_theory: str | None = None, cache: Any = None,
            pool: Any = None) -> AnalysisResult:
    """Run the pipeline for ``geometry`` under ``conditions``.

    Parameters
    ----------
    geometry
        :class:`~discsqueal.meshes.geometry.DiscGeometry`.
    conditions
        Contact, operation and analysis settings (:class:`~discsqueal.analysis.conditions.Conditions`).
    mesh_settings
        :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings` (default: the
        package default).
    progress
        Called with a short message at each stage (e.g. print to stderr).
    fe
        A precomputed :class:`~discsqueal.analysis.fe.FEStage` of this geometry
        (e.g. from a cache keyed by :func:`~discsqueal.analysis.fe.geometry_key`):
        the FE solve is skipped.
    plate_theory
        ``"kirchhoff"`` or ``"mindlin"`` (FE modes and the analytic column's
        Bessel modes); default: that of ``fe`` when given, else
        :data:`ANALYSE_PLATE_THEORY` (Mindlin).  A Kirchhoff run on a disc whose
        Mindlin correction in the band exceeds 2 % says so in :attr:`AnalysisResult.notes`.
    cache
        On-disk FE cache for the FE stage and its mesh-error estimate
        (:func:`~discsqueal.analysis.fe.solve_fe`; default None: none).
    pool
        Executor for the N-mode ladder's spectra (:func:`~discsqueal.analysis.verdict.squeal_verdict`;
        ``discsqueal analyse --workers``); default None: in this process.  Same verdict either way.
    """
    say = progress or (lambda msg: None)
    st = conditions.analysis
    system = BrakeSystem(disc=geometry.disc, contact=conditions.contact, operation=conditions.operation, name=geometry.name,
                         pad=conditions.pad)
    rd = st.readings
    fs = st.floquet
    dmp = conditions.damping
    timings: dict[str, float] = {}
    t0 = time.perf_counter()

    if plate_theory is None:
        plate_theory = fe.plate_theory if fe is not None else ANALYSE_PLATE_THEORY
    check_choice("plate_theory", plate_theory, PLATE_THEORIES)
    if fe is not None and fe.plate_theory != plate_theory:
        raise ParameterError("plate_theory", plate_theory, "", repr(fe.plate_theory), "the theory of the given FE stage")
    if fe is None:
        fe = fe_stage(geometry, mesh_settings=mesh_settings, band_hz=st.band_hz, element=st.element, progress=say,
                      top_hz=st.solve_top_hz if st.n_mode else None, plate_theory=plate_theory, cache=cache)
    # seconds only: a cached stage also says "cache": "hit" (the progress line says so)
    timings.update({k: v for k, v in fe.timings.items() if isinstance(v, (int, float)) and not isinstance(v, bool)})
    fm, table = fe.fe_modes, fe.table
    lo, hi = st.band_hz
    doublets = [d for d in table.doublets if lo <= d.f_low_hz and d.f_high_hz <= hi]

    say(f"projecting {fm.n_modes} modes onto the contact")
    t1 = time.perf_counter()
    max_order = _max_order(max([md.n for md in table.modes] + [1]))
    sectors = fe.mesh.sectors if fe.mesh is not None else 1
    proj = fe_projection(fm, system, max_order=max_order, sectors=sectors,
                         values=fe.tabulated(system.contact, default_n_time(max_order, sectors)))
    timings["projection"] = time.perf_counter() - t1

    mesh_err = None
    if st.mesh_error:
        say("mesh-error estimate (one coarser FE solve, once per geometry)")
        t1 = time.perf_counter()
        mesh_err = fe.mesh_errors()
        timings["mesh_error"] = time.perf_counter() - t1

    def crit_of(make) -> float:  # noqa: ANN001 - friction -> PeriodicSystem
        thr = roundoff_threshold(make(0.0))
        return float(critical_value(lambda v: floquet_analysis(make(v), fs).floquet_exponent, upper=st.friction_max,
                                    threshold=thr, scan=21, xtol=1e-4)[0])

    t1 = time.perf_counter()
    verdicts = []
    for d in doublets:
        say(f"doublet n={d.n}, m={d.m}: Floquet")
        model = proj.model([d.low, d.high], doublet_n=d.n)
        ps = periodic_system(model, readings=rd, damping=dmp)
        res = floquet_analysis(ps, fs, error_estimate=True)
        err = float(np.asarray(res.error_estimate))
        crit = float("nan")
        if st.critical_friction:
            crit = crit_of(lambda v: periodic_system(model, friction=v, readings=rd, damping=dmp))
        # the paper's analytic model with the FE split imposed (one quadrature for both uses)
        amodel = doublet_reduced_model(system, d.n, d.m, plate_theory=plate_theory)
        om = split_omegas(amodel.omegas[0], d.split_percent, rd.split_on)
        ares = floquet_analysis(periodic_system(amodel, omegas=om, readings=rd, damping=dmp), fs)
        acrit = float("nan")
        if st.critical_friction:
            acrit = crit_of(lambda v: periodic_system(amodel, friction=v, omegas=om, readings=rd, damping=dmp))
        est = estimate_split(geometry, d.n, d.m, hole_model="polarized").split_percent
        f_err, s_err = mesh_err.of_doublet(table, d.n, d.m) if mesh_err is not None else (float("nan"),) * 2
        verdicts.append(DoubletVerdict(
            n=d.n, m=d.m, f_low_hz=d.f_low_hz, f_high_hz=d.f_high_hz, split_percent=d.split_percent,
            orientation_deg=d.orientation_deg, split_estimate_percent=float(est),
            floquet_exponent=float(res.floquet_exponent), damping_ratio=float(res.damping_ratio),
            critical_friction=crit,
            analytic_floquet_exponent=float(ares.floquet_exponent), analytic_critical_friction=acrit,
            exponent_error=err, verdict=str(res.verdict),
            frequency_error_hz=f_err, split_error_percent=s_err,
            cea_max_real=float(frozen_eigenvalues(ps, 64).max_real),
        ))
    timings["doublets"] = time.perf_counter() - t1

    squeal = None
    if st.n_mode and doublets:
        t1 = time.perf_counter()
        squeal = squeal_verdict(proj, table, doublets, readings=rd, settings=fs, damping=dmp, friction_max=st.friction_max,
                                band_top_hz=hi, band_low_hz=lo, tolerance=st.tolerance, cutoff_factors=st.ladder,
                                progress=say, pool=pool)
        fin = squeal.final
        verdicts = [_with(v, n_mode_floquet_exponent=fin.of(v.n, v.m).floquet_exponent,
                          n_mode_critical_friction=fin.of(v.n, v.m).critical_friction,
                          n_mode_critical_friction_error=fin.of(v.n, v.m).critical_friction_error) for v in verdicts]
        timings["verdict"] = time.perf_counter() - t1
    timings["total"] = time.perf_counter() - t0
    in_band = fm.frequency_hz <= hi * 1.03
    return AnalysisResult(
        name=geometry.name or "disc", system=system, settings=st, frequencies_hz=fm.frequency_hz[in_band],
        mode_n=np.array([md.n for md in table.modes])[in_band], mode_m=np.array([md.m for md in table.modes])[in_band],
        verdicts=tuple(verdicts), verdict=squeal, dofs=int(fm.ndofs),
        timings={k: round(v, 3) for k, v in timings.items()},
        notes=tuple(([note] if (note := plate_theory_note(geometry.disc, st.band_hz, plate_theory)) else [])
                    + explain(verdicts, squeal)),
        plate_theory=plate_theory,
    )


def explain(verdicts: Sequence[DoubletVerdict], squeal: SquealVerdict | None) -> list[str]:
    """Sentences where the explanation columns disagree with the N-mode verdict."""
    out = []
    if squeal is None:
        return out
    for u in squeal.outside:
        out.append(f"a Floquet mode driven by {mode_title(u.n, u.m)} is unstable ({u.growth_rate_per_s:+.1f} 1/s) but "
                   f"heard at {u.frequency_hz:.0f} Hz, outside the band {squeal.band_hz[0]:g}..{squeal.band_hz[1]:g} Hz: "
                   "widen the band to analyse it (modes near the top cutoff are the least converged)")
    if not squeal.converged:
        out.append(f"the mode-count ladder did not converge to {100 * squeal.tolerance:g} % within its cutoffs "
                   f"(last change {100 * squeal.change:.1f} %): raise the ladder cutoffs ([analysis] ladder) for a firmer verdict")
    for v in verdicts:
        nm = squeal.final.of(v.n, v.m)
        if nm is None:
            continue
        nm_unstable = nm.floquet_exponent > 0.1
        two_unstable = v.verdict == "unstable"
        who = f"{mode_title(v.n, v.m)} ({v.f_low_hz:.0f} Hz)"
        if two_unstable != nm_unstable:
            out.append(f"{who}: the 2x2 model says {'unstable' if two_unstable else 'stable'} "
                       f"({v.floquet_exponent:+.1f} 1/s), the converged N-mode model "
                       f"{'unstable' if nm_unstable else 'stable'} ({nm.floquet_exponent:+.1f} 1/s): the other modes, "
                       "the lowest ones above all, change the doublet's contact anisotropy (docs/nmode.md)")
        if (v.cea_max_real > 0.1) != nm_unstable:
            out.append(f"{who}: the frozen CEA (worst of 64 rotor angles, 2x2 model) says "
                       f"{'unstable' if v.cea_max_real > 0.1 else 'stable'} ({v.cea_max_real:+.1f} 1/s); "
                       "the rotating disc's verdict is Floquet's (docs/cea_vs_floquet.md)")
        a, b = v.critical_friction, nm.critical_friction
        if math.isfinite(a) and math.isfinite(b) and abs(a - b) > 0.1 * b:
            out.append(f"{who}: critical friction {a:.3f} from the 2x2 model against {b:.3f} from the N-mode model")
    return out


def _with(v: DoubletVerdict, **kw: Any) -> DoubletVerdict:
    return replace(v, **kw)
