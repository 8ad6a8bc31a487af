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
from dataclasses import asdict, dataclass, field
from typing import Any, Callable

import numpy as np

from .conditions import AnalysisSettings, Conditions
from .errors import ParameterError
from .parameters import BrakeSystem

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
    stable: bool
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


def classify(exponent: float, error: float, threshold: float) -> str:
    """``"unstable"``, ``"stable"`` or ``"marginal"`` (exponent within its error estimate of zero).

    ``threshold`` is the round-off level of the exponent (1/s); ``error`` the
    estimated discretisation error of the exponent (NaN: not estimated).
    """
    err = 0.0 if not np.isfinite(error) else float(error)
    tol = max(float(threshold), err)
    if exponent > tol:
        return "unstable"
    if exponent < -tol:
        return "stable"
    return "marginal"


def _mesh_errors(geometry: Any, mesh_settings: Any, fe: "FEStage", band_hz, element: str) -> dict[tuple[int, int], tuple[float, float]]:
    """(frequency error of the lower mode in Hz, split error in %) per doublet, from one coarser solve."""
    from .fem.accuracy import mesh_errors
    from .meshes.gmsh_mesh import MeshSettings

    lo, hi = band_hz
    me = mesh_errors(geometry, mesh_settings or MeshSettings(), fe.table, band_hz=(0.0, hi * 1.03), element=element)
    return {(d.n, d.m): (float(me.frequency_hz[d.low]), float(me.split_percent[(d.n, d.m)])) for d in fe.table.doublets}


def _max_order(n: int) -> int:
    """Angular harmonics resolved for doublet n: the products of perturbed modes carry n +- 8."""
    return 2 * n + 8


@dataclass(frozen=True, eq=False)
class FEStage:
    """FE modes of one geometry and their identification (reusable across contact conditions).

    ``cache`` holds what :func:`analyse` derives from the modes alone, so that
    a sweep over contact or operating conditions does it once per geometry:
    the mesh-error estimate (``"mesh_errors"``) and the modes tabulated on the
    polar grid of the contact radii (keyed by radii and time samples).
    """

    fe_modes: Any
    table: Any
    key: str
    timings: dict
    geometry: Any = None
    mesh_settings: Any = None
    band_hz: tuple = (0.0, 15000.0)
    element: str = "argyris"
    cache: dict = field(default_factory=dict)

    def mesh_errors(self) -> dict[tuple[int, int], tuple[float, float]]:
        """(frequency error of the lower mode in Hz, split error in %) per doublet (one coarser solve, cached)."""
        if "mesh_errors" not in self.cache:
            self.cache["mesh_errors"] = _mesh_errors(self.geometry, self.mesh_settings, self, self.band_hz, self.element)
        return self.cache["mesh_errors"]

    def tabulated(self, contact: Any, n_time: int):
        """All modes on the polar grid of ``contact``'s radii (cached per radii and ``n_time``)."""
        from .reduced.fe_projection import tabulate_fe
        from .reduced.polar import contact_polar_grid

        key = ("polar", contact.inner_radius, contact.outer_radius, int(n_time))
        if key not in self.cache:
            grid = contact_polar_grid(contact, n_time)
            labels = [f"({md.m},{md.n}) #{md.index}" for md in self.table.modes]
            self.cache[key] = tabulate_fe(self.fe_modes, list(range(self.fe_modes.n_modes)), grid, labels=labels,
                                          nodal_diameters=[md.n for md in self.table.modes])
        return self.cache[key]


def geometry_key(geometry: Any, mesh_settings: Any, band_hz: tuple[float, float], element: str) -> str:
    """SHA-256 of everything the FE stage depends on (geometry, mesh settings, band, element)."""
    import hashlib

    from .meshes.discfile import dumps_disc
    from .meshes.gmsh_mesh import MeshSettings

    text = dumps_disc(geometry, mesh_settings or MeshSettings()) + f"\nband={band_hz!r}\nelement={element}\n"
    return hashlib.sha256(text.encode()).hexdigest()


def fe_stage(geometry: Any, *, mesh_settings: Any = None, band_hz: tuple[float, float] = (0.0, 15000.0),
             element: str = "argyris", progress: Progress | None = None) -> FEStage:
    """Mesh, FE modes from 0 Hz to the top of the band (+3 %) and their identification.

    The solve always starts at 0 Hz, whatever the lower end of the analysis
    band: the N-mode model needs the lowest modes, whose squared frequencies
    are of the size of the contact stiffness and which change the verdict of
    the squeal-relevant doublets (docs/nmode.md).
    """
    from .fem.eigen import solve_modes
    from .fem.identify import identify_modes
    from .meshes.gmsh_mesh import MeshSettings, mesh_disc

    say = progress or (lambda msg: None)
    t0 = time.perf_counter()
    say("meshing")
    dm = mesh_disc(geometry, mesh_settings or MeshSettings())
    t1 = time.perf_counter()
    lo, hi = band_hz
    say(f"FE modes in {lo:g}..{hi:g} Hz")
    fm = solve_modes(dm, element=element, band_hz=(0.0, hi * 1.03))
    t2 = time.perf_counter()
    if fm.n_modes == 0:
        raise ParameterError("analysis.band_hz", [lo, hi], "Hz", "a band containing at least one mode")
    table = identify_modes(fm)
    t3 = time.perf_counter()
    return FEStage(fe_modes=fm, table=table, key=geometry_key(geometry, mesh_settings, band_hz, element),
                   timings={"mesh": round(t1 - t0, 3), "fe_modes": round(t2 - t1, 3), "identify": round(t3 - t2, 3)},
                   geometry=geometry, mesh_settings=mesh_settings, band_hz=tuple(band_hz), element=element)


def analyse(geometry: Any, conditions: Conditions, *, mesh_settings: Any = None, progress: Progress | None = None,
            fe: FEStage | None = None) -> AnalysisResult:
    """Run the pipeline for ``geometry`` under ``conditions``.

    Parameters
    ----------
    geometry
        :class:`~discsqueal.meshes.geometry.DiscGeometry`.
    conditions
        Contact, operation and analysis settings (:mod:`discsqueal.conditions`).
    mesh_settings
        :class:`~discsqueal.meshes.gmsh_mesh.MeshSettings` (default: the
        package default).
    progress
        Called with a short message at each stage (e.g. print to stderr).
    fe
        A precomputed :class:`FEStage` of this geometry (e.g. from a cache keyed
        by :func:`geometry_key`): the FE solve is skipped.
    """
    from .fem.perturbation import estimate_split
    from .floquet import floquet_analysis
    from .floquet.maps import ROUNDOFF, critical_value
    from .reduced.contact import default_n_time
    from .reduced.doublet import doublet_reduced_model, split_omegas
    from .reduced.model import build_reduced_model, periodic_system
    from .reduced.polar import grid_sector_quadrature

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
    n_max = max([md.n for md in table.modes] + [1])
    n_time = default_n_time(_max_order(n_max))
    allv = fe.tabulated(system.contact, n_time)
    quad = grid_sector_quadrature(system.contact, allv.grid)
    timings["projection"] = time.perf_counter() - t1

    def model_of(idx: list[int], doublet_n: int | None = None):
        return build_reduced_model(allv.subset(idx), system.contact, system.operation.speed, system.disc.thickness,
                                   n_time=n_time, quadrature=quad, doublet_n=doublet_n)

    def run(ps, error_estimate: bool = False):
        return floquet_analysis(ps, fs.steps, method=fs.method, sample=fs.sample, form=rd.state_form, over="minimal",
                                error_estimate=error_estimate)

    mesh_err: dict = {}
    if st.mesh_error:
        say("mesh-error estimate (one coarser FE solve, once per geometry)")
        t1 = time.perf_counter()
        mesh_err = fe.mesh_errors()
        timings["mesh_error"] = time.perf_counter() - t1

    t1 = time.perf_counter()
    verdicts = []
    for d in doublets:
        say(f"doublet n={d.n}, m={d.m}: Floquet")
        idx = [d.low, d.high]
        model = model_of(idx, doublet_n=d.n)
        res = run(periodic_system(model, readings=rd), error_estimate=True)
        thr = ROUNDOFF * float(np.mean(model.omegas))
        err = float(np.asarray(res.error_estimate))
        crit = float("nan")
        if st.critical_friction:
            crit = float(critical_value(lambda v: periodic_system(model, friction=v, readings=rd), upper=st.friction_max,
                                        threshold=thr, scan=21, xtol=1e-4, settings=fs, form=rd.state_form)[0])
        # the paper's analytic model with the FE split imposed (one quadrature for both uses)
        amodel = doublet_reduced_model(system, d.n, d.m)
        om = split_omegas(amodel.omegas[0], d.split_percent, rd.split_on)
        ares = run(periodic_system(amodel, omegas=om, readings=rd))
        acrit = float("nan")
        if st.critical_friction:
            acrit = float(critical_value(lambda v: periodic_system(amodel, friction=v, omegas=om, readings=rd),
                                         upper=st.friction_max, threshold=ROUNDOFF * amodel.omegas[0], scan=21,
                                         xtol=1e-4, settings=fs, form=rd.state_form)[0])
        est = estimate_split(geometry, d.n, d.m, hole_model="polarized").split_percent
        verdicts.append(DoubletVerdict(
            n=d.n, m=d.m, f_low_hz=d.f_low_hz, f_high_hz=d.f_high_hz, split_percent=d.split_percent,
            orientation_deg=d.orientation_deg, split_estimate_percent=float(est),
            floquet_exponent=float(res.floquet_exponent), damping_ratio=float(res.damping_ratio),
            stable=bool(res.floquet_exponent <= thr), critical_friction=crit,
            analytic_floquet_exponent=float(ares.floquet_exponent), analytic_critical_friction=acrit,
            exponent_error=err, verdict=classify(float(res.floquet_exponent), err, thr),
            frequency_error_hz=mesh_err.get((d.n, d.m), (float("nan"),) * 2)[0],
            split_error_percent=mesh_err.get((d.n, d.m), (float("nan"),) * 2)[1],
        ))
    timings["doublets"] = time.perf_counter() - t1

    n_mode_exp, dominant, share = float("nan"), "", {}
    if st.n_mode and fm.n_modes >= 2:
        say(f"N-mode model ({fm.n_modes} modes)")
        t1 = time.perf_counter()
        nm = model_of(list(range(fm.n_modes)))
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
    from dataclasses import replace

    return replace(v, **kw)


def _n_mode(model, rd, fs, table):
    """All Floquet exponents of the N-mode model and the (n, m) group owning each.

    Returns ``(exponents, groups, per_group)``: exponents (1/s) of all Floquet
    modes, least stable first (:func:`~discsqueal.floquet.spectrum.floquet_spectrum`,
    which resolves the whole spectrum, not only the least stable multipliers);
    group names ``"n=4,m=0"``; ``per_group[j, g]`` the share of group g in
    Floquet mode j (rows sum to 1).
    """
    from .floquet.spectrum import floquet_spectrum
    from .reduced.model import periodic_system

    ps = periodic_system(model, readings=rd)
    spec = floquet_spectrum(ps, fs.steps, method=fs.method, sample=fs.sample, form=rd.state_form)
    keys = [(md.n, md.m) for md in table.modes]
    groups = {f"n={g[0]},m={g[1]}": [i for i, k in enumerate(keys) if k == g] for g in sorted(set(keys))}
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
