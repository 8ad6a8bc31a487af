"""How the pad's mass and mount, a friction-velocity slope, the speed and the pressure profile change the verdict.

The paper's plain disc (examples/discs/plain.toml) under the paper's pad
(examples/conditions/paper_pad.toml: derived readings, modal damping ratio
2e-4 of the disc) with analytic (Bessel) modes, which are the plain disc's own
modes (the FE solve adds nothing for an axisymmetric disc but time).  Two
models per case:

- the 2x2 doublet models of n = 4, 5, 6, 7 (the paper's; n = 4 coarse): the largest Floquet
  exponent at the operating friction mu = 0.5 and the critical friction;
- a small N-mode model, all (n, 0) modes with n <= N_MAX in one periodic
  system (N_MAX = 4: the issue's 9-mode rung): its largest exponent, the group that
  dominates that Floquet mode, and the model's critical friction (smallest mu
  at which any Floquet mode grows).

With a pad body the models carry its three coordinates too (a pad-dominated
Floquet mode shows as group "pad").  Module level: the coarse tables
(``TABLES``) and the headline numbers tested by tests/test_pad_mechanisms.py.
As a script it prints the tables as markdown (docs/pad_and_mechanisms.md)::

    python examples/pad_mechanisms.py          # coarse (a few minutes on a loaded machine)
    python examples/pad_mechanisms.py --full   # the tables of the docs
    python examples/pad_mechanisms.py --full --tables=pad,slope   # a subset (--tables=speed,profile the rest)
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from discsqueal.analysis.critical import critical_value
from discsqueal.files.conditions import read_conditions
from discsqueal.files.disc import read_disc
from discsqueal.floquet.participation import participation
from discsqueal.floquet.result import floquet_analysis, roundoff_threshold
from discsqueal.floquet.settings import FloquetSettings
from discsqueal.parameters import BrakeSystem, Pad
from discsqueal.reduced.model import ReducedModel, build_reduced_model, periodic_system
from discsqueal.reduced.modes import analytic_doublet, analytic_mode_set

HERE = Path(__file__).resolve().parent
GEOMETRY = read_disc(HERE / "discs" / "plain.toml").geometry
CONDITIONS = read_conditions(HERE / "conditions" / "paper_pad.toml")
BASE = BrakeSystem(disc=GEOMETRY.disc, contact=CONDITIONS.contact, operation=CONDITIONS.operation, name="plain")
READINGS = CONDITIONS.analysis.readings
DAMPING = CONDITIONS.damping


@dataclass(frozen=True)
class Settings:
    doublets: tuple[int, ...]
    n_max: int
    steps: int
    scan: int
    xtol: float
    full: bool


COARSE = Settings(doublets=(4,), n_max=4, steps=360, scan=5, xtol=1e-2, full=False)
FULL = Settings(doublets=(4, 5, 6, 7), n_max=4, steps=360, scan=5, xtol=5e-3, full=True)


@dataclass(frozen=True)
class Row:
    """One case: 2x2 exponents and critical frictions per doublet, the N-mode model's."""

    case: str
    exponent: dict
    critical: dict
    n_mode_exponent: float
    n_mode_group: str
    n_mode_critical: float


def _groups(labels: tuple[str, ...]) -> dict[str, list[int]]:
    out: dict[str, list[int]] = {}
    for i, lab in enumerate(labels):
        out.setdefault(lab.split(" ", 1)[0], []).append(i)
    return out


def _evaluate(model: ReducedModel, st: Settings, slope: float, with_group: bool) -> tuple[float, float, str]:
    fs = FloquetSettings(steps=st.steps)

    def make(mu: object) -> object:
        return periodic_system(model, friction=mu, readings=READINGS, damping=DAMPING, friction_velocity_slope=slope)

    mu = BASE.contact.friction
    ps = make(mu)
    expo = float(floquet_analysis(ps, fs).floquet_exponent)
    group = ""
    if with_group:
        part = participation(ps, _groups(model.labels), settings=fs.with_(over="revolution"))
        group = part.dominant_group[int(np.argmax(part.exponents.real))]
    thr = roundoff_threshold(make(0.0))
    crit = float(critical_value(lambda v: floquet_analysis(make(v), fs).floquet_exponent, upper=1.0, threshold=thr,
                                scan=st.scan, xtol=st.xtol)[0])
    return expo, crit, group


def case(name: str, st: Settings, *, pad: Pad | None = None, slope: float = 0.0, speed: float | None = None,
         profile: tuple[float, float] = (0.0, 0.0)) -> Row:
    """Both models of the plain disc with one change to the paper pad."""
    contact = BASE.contact.with_(pressure_tangential_slope=profile[0], pressure_radial_slope=profile[1])
    system = BASE.with_(contact=contact, pad=pad)
    expo, crit = {}, {}
    for n in st.doublets:
        model = build_reduced_model(analytic_doublet(system.disc, n), contact, system.operation.speed,
                                    system.disc.thickness, max_order=n, pad=pad, mechanisms=True)
        if speed is not None:
            model = model.with_speed(speed)
        expo[n], crit[n], _ = _evaluate(model, st, slope, with_group=False)
    shapes = analytic_mode_set(system.disc, [(n, 0) for n in range(st.n_max + 1)])
    nm = build_reduced_model(shapes, contact, system.operation.speed, system.disc.thickness, max_order=st.n_max,
                             pad=pad, mechanisms=True)
    if speed is not None:
        nm = nm.with_speed(speed)
    e, c, g = _evaluate(nm, st, slope, with_group=True)
    return Row(case=name, exponent=expo, critical=crit, n_mode_exponent=e, n_mode_group=g, n_mode_critical=c)


TITLES = {"pad": "Pad mass and mount stiffness (damping ratio 0.05)", "slope": "Friction-velocity slope",
          "speed": "Rotation speed", "profile": "Pressure profile (s_t: leading -1 .. trailing +1)"}


def tables(st: Settings, done: object = None, which: tuple[str, ...] = tuple(TITLES)) -> dict[str, list[Row]]:
    """The tables ``which`` of: pad, friction-velocity slope, speed, pressure profile (the paper pad's row computed once).

    ``done(key, rows)`` is called as each table is complete.
    """
    base = case("", st)
    speed0 = BASE.operation.speed

    def named(name: str) -> Row:
        return Row(case=name, exponent=base.exponent, critical=base.critical, n_mode_exponent=base.n_mode_exponent,
                   n_mode_group=base.n_mode_group, n_mode_critical=base.n_mode_critical)

    masses = (0.2, 1.0) if st.full else ()
    mounts = (1e7, 1e8, 1e9) if st.full else (1e8,)
    slopes = (0.02, -0.02, -0.05) if st.full else (-0.02,)
    speeds = (1.0, 10.0, 30.0) if st.full else (30.0,)
    profiles = ((0.5, 0.0), (-0.5, 0.0), (0.0, 0.5), (0.0, -0.5)) if st.full else ((0.5, 0.0),)
    spec = {
        "pad": [("grounded massless (today)", None)]
        + [(f"m = 0.5 kg, k_m = {k:.0e} N/m", dict(pad=Pad(mass=0.5, stiffness=k))) for k in mounts]
        + [(f"m = {m:g} kg, k_m = 1e+08 N/m", dict(pad=Pad(mass=m, stiffness=1e8))) for m in masses],
        "slope": [("dmu/dv = 0 (Coulomb)", None)] + [(f"dmu/dv = {s:+g} s/m", dict(slope=s)) for s in slopes],
        "speed": [(f"Omega = {speed0:g} rad/s ({speed0 * 30 / math.pi:.0f} rpm)", None)]
        + [(f"Omega = {w:g} rad/s ({w * 30 / math.pi:.0f} rpm)", dict(speed=w)) for w in speeds],
        "profile": [("uniform", None)] + [(f"s_t = {a:+g}, s_r = {b:+g}", dict(profile=(a, b))) for a, b in profiles],
    }
    out = {}
    for key, rows in spec.items():
        if key not in which:
            continue
        out[key] = [named(name) if kw is None else case(name, st, **kw) for name, kw in rows]
        if key == "speed":
            out[key].sort(key=lambda r: float(r.case.split("=")[1].split()[0]))
        if done is not None:
            done(key, out[key])
    return out


def markdown(rows: list[Row], st: Settings) -> str:
    head = ["case"] + [f"n = {n}: sigma [1/s] / mu_cr" for n in st.doublets] + [
        f"N-mode (n <= {st.n_max}): sigma [1/s], group / mu_cr"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def mu(c: float) -> str:
        return "> 1" if not math.isfinite(c) else f"{c:.3f}"

    for r in rows:
        cells = [r.case] + [f"{r.exponent[n]:+.1f} / {mu(r.critical[n])}" for n in st.doublets]
        cells.append(f"{r.n_mode_exponent:+.1f}, {r.n_mode_group} / {mu(r.n_mode_critical)}")
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


ST = FULL if __name__ == "__main__" and "--full" in sys.argv[1:] else COARSE
WHICH = tuple(a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("--tables=")) if __name__ == "__main__" else ()
WHICH = tuple(WHICH[0].split(",")) if WHICH else tuple(TITLES)


def _print(key: str, rows: list[Row]) -> None:
    if __name__ == "__main__":
        print(f"\n### {TITLES[key]}\n\n{markdown(rows, ST)}", flush=True)


t0 = time.perf_counter()
TABLES = tables(ST, _print, WHICH)
ELAPSED = time.perf_counter() - t0
if "pad" in TABLES:
    GROUNDED = TABLES["pad"][0]
    #: headlines: n = 4 critical friction of the 2x2 model, grounded pad and with the 0.5 kg pad on a 1e8 N/m mount
    HEADLINE_GROUNDED = GROUNDED.critical[4]
    HEADLINE_PAD = next(r for r in TABLES["pad"] if r.case == "m = 0.5 kg, k_m = 1e+08 N/m").critical[4]

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--full", action="store_true", help="the full tables of docs/pad_and_mechanisms.md")
    ap.add_argument("--tables", default="", help="comma-separated subset of " + ",".join(TITLES))
    ap.parse_args()
    print(f"\n({'full' if ST.full else 'coarse'}: {ST.steps} steps per revolution, {ELAPSED:.0f} s)")
