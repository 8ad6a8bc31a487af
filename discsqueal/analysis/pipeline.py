"""Geometry to squeal verdict: mesh -> FE modes -> doublets and splits -> reduced models -> Floquet.

:func:`analyse` runs the whole chain for one disc geometry and one set of
contact and operating conditions and returns an :class:`AnalysisResult`
(frozen, plain data).  For every doublet whose two frequencies lie in the
analysis band it reports

- the FE split and its orientation, and the first-order perturbation estimate
  of the split from the analytic modes;
- the verdict of the FE-backed 2x2 model (the real, perturbed FE pair with
  its real split): largest Floquet exponent at the operating point, equivalent
  damping ratio, stable or not, and the critical friction coefficient;
- the verdict of the paper's analytic model with the FE split imposed;
- with the N-mode model (all FE modes in the band in one periodic system):
  the exponent of the least stable Floquet mode dominated by that doublet.

The same inputs give the same numbers (deterministic meshing and start vectors).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Callable

import numpy as np

from ..errors import ParameterError
from ..fem.perturbation import estimate_split
from ..floquet.result import floquet_analysis, roundoff_threshold
from ..floquet.spectrum import floquet_spectrum
from ..parameters import BrakeSystem
from ..quantities import mode_label
from ..reduced.contact import default_n_time
from ..reduced.doublet import doublet_reduced_model, split_omegas
from ..reduced.fe_projection import fe_projection
from ..reduced.model import periodic_system
from .conditions import AnalysisSettings, Conditions
from .critical import critical_value
from .fe import FEStage, solve_fe

__all__ = ["AnalysisResult", "DoubletVerdict", "analyse", "fe_stage"]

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


@dataclass(frozen=True, eq=False)
class AnalysisResult:
    """Result of :func:`analyse`."""

    name: str
    system: BrakeSystem
    settings: AnalysisSettings
    frequencies_hz: np.ndarray
    mode_n: np.ndarray
    mode_m: np.ndarray
    verdicts: tuple[DoubletVerdict, ...]
    n_mode_exponent: float
    n_mode_dominant: str
    dofs: int
    timings: dict = field(default_factory=dict)
    n_mode_participation: dict = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "disc": self.name,
            "dofs": self.dofs,
            "friction": self.system.contact.friction,
            "readings": self.settings.readings.name,
            "modes": [
                {"n": int(n), "m": int(m), "frequency_hz": float(f)}
                for f, n, m in zip(self.frequencies_hz, self.mode_n, self.mode_m)
            ],
            "doublets": [asdict(v) for v in self.verdicts],
            "n_mode": {"floquet_exponent": self.n_mode_exponent, "dominant": self.n_mode_dominant,
                       "participation": self.n_mode_participation},
            "timings_s": self.timings,
        }

    def to_xarray(self):  # noqa: ANN201
        import xarray as xr

        vs = self.verdicts
        dv = {k: ("doublet", np.array([getattr(v, k) for v in vs])) for k in DoubletVerdict.__dataclass_fields__}
        units = {"f_low_hz": "Hz", "f_high_hz": "Hz", "split_percent": "%", "orientation_deg": "deg",
                 "split_estimate_percent": "%", "floquet_exponent": "1/s", "analytic_floquet_exponent": "1/s",
                 "n_mode_floquet_exponent": "1/s", "exponent_error": "1/s", "frequency_error_hz": "Hz",
                 "split_error_percent": "%", "verdict": ""}
        ds = xr.Dataset(
            {k: (d, np.asarray(v, dtype="i1") if v.dtype == bool else (v.astype(str) if v.dtype.kind in "OU" else v),
                 {"units": units.get(k, "1")}) for k, (d, v) in dv.items()},
        )
        ds["frequency_hz"] = ("mode", self.frequencies_hz, {"units": "Hz"})
        ds["mode_n"] = ("mode", self.mode_n)
        ds["mode_m"] = ("mode", self.mode_m)
        c = self.system.contact
        ds.attrs.update({
            "disc": self.name, "dofs": self.dofs, "readings": self.settings.readings.name,
            "friction": c.friction, "contact_angle_deg": c.angle_deg, "contact_stiffness_N_m3": c.stiffness,
            "pre_stress_Pa": c.pre_stress, "contact_inner_radius_m": c.inner_radius, "contact_outer_radius_m": c.outer_radius,
            "contact_center_deg": math.degrees(c.center), "speed_rad_s": self.system.operation.speed,
            "steps": self.settings.floquet.steps, "method": self.settings.floquet.method,
            "n_mode_floquet_exponent": self.n_mode_exponent, "n_mode_dominant": self.n_mode_dominant,
            **{f"n_mode_participation_{k.replace('=', '').replace(',', '_')}": v for k, v in self.n_mode_participation.items()},
            "band_low_hz": self.settings.band_hz[0], "band_high_hz": self.settings.band_hz[1],
        })
        return ds


def _max_order(n: int) -> int:
    """Angular harmonics resolved for doublet n: the products of perturbed modes carry n +- 8."""
    return 2 * n + 8


def fe_stage(geometry: Any, *, mesh_settings: Any = None, band_hz: tuple[float, float] = (0.0, 15000.0),
             element: str = "argyris", progress: Progress | None = None) -> FEStage:
    """FE modes from 0 Hz to the top of the band (+3 %), identified (:func:`~discsqueal.analysis.fe.solve_fe`).

    The solve always starts at 0 Hz, whatever the lower end of the analysis
    band: the N-mode model needs the lowest modes, whose squared frequencies
    are of the size of the contact stiffness and which change the verdict of
    the squeal-relevant doublets (docs/nmode.md).
    """
    lo, hi = (float(x) for x in band_hz)
    try:
        return solve_fe(geometry, mesh_settings=mesh_settings, band_hz=(0.0, hi * 1.03), element=element,
                        progress=progress)
    except ParameterError as exc:
        if exc.name != "band_hz":
            raise
        raise ParameterError("analysis.band_hz", [lo, hi], "Hz",
                             "a band whose top lies above the lowest mode (modes are solved from 0 Hz to 1.03 x the top)") from None


def analyse(geometry: Any, conditions: Conditions, *, mesh_settings: Any = None, progress: Progress | None = None,
            fe: FEStage | None = None) -> AnalysisResult:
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
    """
    say = progress or (lambda msg: None)
    st = conditions.analysis
    system = BrakeSystem(disc=geometry.disc, contact=conditions.contact, operation=conditions.operation, name=geometry.name)
    rd = st.readings
    fs = st.floquet
    timings: dict[str, float] = {}
    t0 = time.perf_counter()

    if fe is None:
        fe = fe_stage(geometry, mesh_settings=mesh_settings, band_hz=st.band_hz, element=st.element, progress=say)
    timings.update(fe.timings)
    fm, table = fe.fe_modes, fe.table
    lo, hi = st.band_hz
    doublets = [d for d in table.doublets if lo <= d.f_low_hz and d.f_high_hz <= hi]

    say(f"projecting {fm.n_modes} modes onto the contact")
    t1 = time.perf_counter()
    max_order = _max_order(max([md.n for md in table.modes] + [1]))
    proj = fe_projection(fm, system, max_order=max_order, values=fe.tabulated(system.contact, default_n_time(max_order)))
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
        res = floquet_analysis(periodic_system(model, readings=rd), fs, error_estimate=True)
        err = float(np.asarray(res.error_estimate))
        crit = float("nan")
        if st.critical_friction:
            crit = crit_of(lambda v: periodic_system(model, friction=v, readings=rd))
        # the paper's analytic model with the FE split imposed (one quadrature for both uses)
        amodel = doublet_reduced_model(system, d.n, d.m)
        om = split_omegas(amodel.omegas[0], d.split_percent, rd.split_on)
        ares = floquet_analysis(periodic_system(amodel, omegas=om, readings=rd), fs)
        acrit = float("nan")
        if st.critical_friction:
            acrit = crit_of(lambda v: periodic_system(amodel, friction=v, omegas=om, readings=rd))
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
        ))
    timings["doublets"] = time.perf_counter() - t1

    n_mode_exp, dominant, share = float("nan"), "", {}
    if st.n_mode and fm.n_modes >= 2:
        say(f"N-mode model ({fm.n_modes} modes)")
        t1 = time.perf_counter()
        nm = proj.model()
        expo, groups, per_group = _n_mode(nm, rd, fs, table)
        n_mode_exp = float(expo[0])
        dominant = groups[int(np.argmax(per_group[0]))] if per_group.size else ""
        # participation of each doublet / singlet in the least stable Floquet mode
        share = {g: round(float(p), 6) for g, p in zip(groups, per_group[0]) if p >= 1e-4} if per_group.size else {}
        best = _doublet_exponents(expo, per_group, groups)
        verdicts = [_with(v, n_mode_floquet_exponent=best.get((v.n, v.m), float("nan"))) for v in verdicts]
        timings["n_mode"] = time.perf_counter() - t1
    timings["total"] = time.perf_counter() - t0
    return AnalysisResult(
        name=geometry.name or "disc", system=system, settings=st, frequencies_hz=fm.frequency_hz,
        mode_n=np.array([md.n for md in table.modes]), mode_m=np.array([md.m for md in table.modes]),
        verdicts=tuple(verdicts), n_mode_exponent=n_mode_exp, n_mode_dominant=dominant, dofs=int(fm.ndofs),
        n_mode_participation=share,
        timings={k: round(v, 3) for k, v in timings.items()},
    )


def _with(v: DoubletVerdict, **kw: Any) -> DoubletVerdict:
    return replace(v, **kw)


def _n_mode(model: Any, rd: Any, fs: Any, table: Any) -> tuple[np.ndarray, list[str], np.ndarray]:
    """All Floquet exponents of the N-mode model and the (n, m) group owning each.

    Returns ``(exponents, groups, per_group)``: exponents (1/s) of all Floquet
    modes, least stable first (:func:`~discsqueal.floquet.spectrum.floquet_spectrum`,
    which resolves the whole spectrum, not only the least stable multipliers);
    group names ``"n=4,m=0"``; ``per_group[j, g]`` the share of group g in
    Floquet mode j (rows sum to 1).
    """
    ps = periodic_system(model, readings=rd)
    spec = floquet_spectrum(ps, fs)
    keys = [(md.n, md.m) for md in table.modes]
    groups = {mode_label(*g): [i for i, k in enumerate(keys) if k == g] for g in sorted(set(keys))}
    names, per_group = spec.participation(groups)
    return spec.exponents, list(names), per_group


def _doublet_exponents(expo, per_group, groups) -> dict[tuple[int, int], float]:
    """Largest exponent among the Floquet modes dominated by each group (pairs averaged)."""
    out: dict[tuple[int, int], float] = {}
    owner = np.argmax(per_group, axis=1)
    for gi, g in enumerate(groups):
        e = expo[owner == gi]
        if e.size == 0:
            continue
        n, m = (int(x.split("=")[1]) for x in g.split(","))
        out[(n, m)] = float(max(e[j:j + 2].mean() for j in range(0, e.size, 2)))
    return out
