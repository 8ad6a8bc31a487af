"""What every command shares: the one-line-error parser, progress output, options built from the registry."""

from __future__ import annotations

import argparse
import sys
from typing import Any, Callable

from ..floquet.settings import METHOD_HELP, METHODS, SAMPLES, FloquetSettings
from ..errors import InputError
from ..parameters import BrakeSystem, ModalDamping, preset
from ..quantities import QUANTITIES
from ..reduced.readings import READINGS_PRESETS

__all__ = ["Parser", "SYSTEM_QUANTITIES", "add_allow_large", "add_floquet_options", "add_report_option", "command_line", "report_path", "add_system_options", "damping_from_args", "flag_of",
           "floquet_settings", "progress_bar", "say", "system_from_args"]


class Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line (exit 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_report_option(p: argparse.ArgumentParser) -> None:
    """``--report FILE.html``: the self-contained HTML report (:mod:`discsqueal.report`)."""
    p.add_argument("--report", metavar="FILE.html",
                   help="also write a self-contained HTML report (verdict, inputs, figures, evidence) to this file")


def report_path(args: argparse.Namespace) -> str | None:
    """The ``--report`` file, checked before any computing (an ``.html`` or ``.htm`` name)."""
    path = getattr(args, "report", None)
    if path is None:
        return None
    if not str(path).lower().endswith((".html", ".htm")):
        raise InputError(f"--report = {path!r} is invalid: give a file name ending in .html")
    return str(path)


def command_line(args: argparse.Namespace) -> str:
    """The command line as typed, for reports."""
    import shlex

    return shlex.join(["discsqueal", *getattr(args, "argv", sys.argv[1:])])
def add_allow_large(p: argparse.ArgumentParser) -> None:
    """``--allow-large``: lift the resource limits of :mod:`discsqueal.files.limits`."""
    p.add_argument("--allow-large", action="store_true",
                   help="run even beyond the resource limits (memory, DOFs, modes, samples, workers; see docs/validation.md)")


def say(command: str, quiet: bool) -> Callable[[str], None] | None:
    """A progress callback printing ``discsqueal COMMAND: message ...`` on stderr, or None."""
    if quiet:
        return None

    import time

    t0 = time.perf_counter()

    def emit(msg: str) -> None:
        print(f"discsqueal {command}: [{time.perf_counter() - t0:5.0f} s] {msg} ...", file=sys.stderr, flush=True)

    return emit


def progress_bar(label: str, quiet: bool, command: str = "study", stream: Any = None) -> Callable[[int, int], None] | None:
    """A ``(done, total)`` progress callback on stderr, or nothing when ``quiet``.

    On a terminal: a tqdm bar.  Otherwise (output to a log or a pipe): one line
    per finished item, ``discsqueal study: samples 5/32 done, 12 s elapsed,
    about 64 s left``, the time left extrapolated from the items finished in
    this run.
    """
    if quiet:
        return None
    out = sys.stderr if stream is None else stream
    isatty = getattr(out, "isatty", None)
    if isatty is not None and isatty():
        try:
            from tqdm import tqdm
        except ImportError:  # pragma: no cover
            tqdm = None
        if tqdm is not None:
            return _tqdm_callback(tqdm, label, out)
    state: dict[str, Any] = {"t0": None, "first": 0, "last": -1}

    def lines(done: int, total: int) -> None:
        import time

        if total <= 0 or done == state["last"]:
            return
        now = time.perf_counter()
        if state["t0"] is None:  # first call: items already done (resumed) do not count for the rate
            state.update(t0=now, first=done)
            state["last"] = done
            if done:
                print(f"discsqueal {command}: {label} {done}/{total} already done (journal)", file=out, flush=True)
            return
        state["last"] = done
        elapsed = now - state["t0"]
        fresh = done - state["first"]
        left = elapsed / fresh * (total - done) if fresh > 0 else float("nan")
        tail = "finished" if done >= total else (f"about {left:.0f} s left" if left == left else "")
        print(f"discsqueal {command}: {label} {done}/{total} done, {elapsed:.0f} s elapsed, {tail}", file=out, flush=True)

    return lines


def _tqdm_callback(tqdm: Any, label: str, out: Any) -> Callable[[int, int], None]:
    bar: dict[str, Any] = {"b": None}

    def cb(done: int, total: int) -> None:
        if total <= 0:
            return
        if bar["b"] is None:
            bar["b"] = tqdm(total=total, desc=label, file=out, leave=False)
        bar["b"].n = done
        bar["b"].refresh()
        if done >= total:
            bar["b"].close()
            bar["b"] = None

    return cb


#: Registry quantities a command can set on the preset (contact and operation).
SYSTEM_QUANTITIES = ("friction", "angle", "center", "stiffness", "pre_stress", "speed", "contact_inner_radius",
                     "contact_outer_radius", "speed_rpm", "pad_stiffness", "braking_pressure", "piston_area_ratio",
                     "damping_ratio")
#: Pairs of flags that set the same quantity (at most one of each pair).
_ALTERNATIVES = (("stiffness", "pad_stiffness"), ("pre_stress", "braking_pressure"), ("speed", "speed_rpm"))


class _Given(argparse.Action):
    """Store the value and remember the flag as the user wrote it (aliases: ``--mu`` for ``--friction``)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        setattr(namespace, self.dest, values)
        given = dict(getattr(namespace, "given_flags", None) or {})
        given[self.dest] = option_string
        namespace.given_flags = given


def flag_of(args: argparse.Namespace, name: str) -> str:
    """The flag the user wrote for the registry quantity ``name``."""
    return (getattr(args, "given_flags", None) or {}).get(name) or QUANTITIES[name].flag


def add_system_options(p: argparse.ArgumentParser) -> None:
    """``--preset``, ``--readings`` and one flag per :data:`SYSTEM_QUANTITIES` entry (from the registry)."""
    g = p.add_argument_group("system (defaults: the preset)")
    g.add_argument("--preset", default="seo-kang-2025", help="named parameter set (default: seo-kang-2025, the paper's Table 1)")
    for name in SYSTEM_QUANTITIES:
        q = QUANTITIES[name]
        unit = f" in {q.unit}" if q.unit else ""
        g.add_argument(*q.flags, dest=name, type=float, metavar="X", action=_Given,
                       help=f"{q.description} {q.symbol.strip(chr(92))}{unit}, {q.valid}")
    g.add_argument("--readings", default="derived", choices=tuple(READINGS_PRESETS),
                   help="model readings preset: derived (default, the physical model) or paper (reproduces the figures)")


def _given(args: argparse.Namespace) -> dict[str, float]:
    """The system flags the user gave, checked in their units; a bad value names the flag as written."""
    out = {}
    for name in SYSTEM_QUANTITIES:
        value = getattr(args, name, None)
        if value is not None:
            out[name] = QUANTITIES[name].check(value, flag_of(args, name))
    for a, b in _ALTERNATIVES:
        if a in out and b in out:
            raise InputError(f"{flag_of(args, a)} and {flag_of(args, b)} set the same quantity: give one of them")
    if "piston_area_ratio" in out and "braking_pressure" not in out:
        raise InputError(f"{flag_of(args, 'piston_area_ratio')} needs {QUANTITIES['braking_pressure'].flag} beside it")
    return out


def system_from_args(args: argparse.Namespace) -> BrakeSystem:
    """The preset with every given flag applied; a bad value names the flag, in its unit."""
    from ..parameters import Operation

    sysm = preset(args.preset)
    given = _given(args)
    for name, value in given.items():  # valid but implausible values: one warning line each
        QUANTITIES[name].warn_implausible(value, flag_of(args, name))
    contact: dict[str, float] = {}
    for name in ("friction", "angle", "center", "stiffness", "pre_stress", "contact_inner_radius", "contact_outer_radius"):
        if name in given:
            contact[QUANTITIES[name].field.split(".")[1]] = QUANTITIES[name].to_si(given[name])
    if contact:
        sysm = sysm.with_contact(**contact)
    if "pad_stiffness" in given:
        sysm = sysm.with_contact(stiffness=given["pad_stiffness"] / sysm.contact.area)
    if "braking_pressure" in given:
        sysm = sysm.with_contact(pre_stress=given["braking_pressure"] * given.get("piston_area_ratio", 1.0))
    for name in ("speed", "speed_rpm"):
        if name in given:
            sysm = sysm.with_(operation=Operation(speed=QUANTITIES[name].to_si(given[name])))
    return sysm


def damping_from_args(args: argparse.Namespace) -> ModalDamping | None:
    """``--damping-ratio`` as :class:`~discsqueal.parameters.ModalDamping` (None: the paper's undamped disc)."""
    given = _given(args)
    return ModalDamping(ratio=given["damping_ratio"]) if "damping_ratio" in given else None


def add_floquet_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("Floquet integration")
    g.add_argument("--steps", type=int, default=720,
                   help="time steps per revolution of the time-stepping methods (default 720, as the paper)")
    g.add_argument("--method", default="hill", choices=METHODS,
                   help="default hill (converged: its error estimate is checked to 1e-6 relative, the harmonics "
                        "raised or the point recomputed by time stepping where needed; the paper's method is "
                        "piecewise at --steps 720); " + "; ".join(f"{m}: {METHOD_HELP[m]}" for m in METHODS))
    g.add_argument("--sample", default="left", choices=SAMPLES, help="piecewise sampling: left (paper) or midpoint")


def floquet_settings(args: argparse.Namespace) -> FloquetSettings:
    # the checked error estimate may raise the steps (x32 at most) where they do not resolve the exponent
    return FloquetSettings(steps=args.steps, method=args.method, sample=args.sample, max_steps=32 * args.steps)


# -- plate theory (issue 11) ---------------------------------------------------------------

def add_plate_theory_option(p: Any, default: str, where: str) -> None:
    """``--plate-theory kirchhoff|mindlin``; without it the disc file's ``[disc] plate_theory``, else ``default``."""
    from ..parameters import PLATE_THEORIES

    p.add_argument("--plate-theory", choices=PLATE_THEORIES, default=None,
                   help=f"plate theory of the disc modes (default: [disc] plate_theory of the file, else {default}{where})")


def plate_theory_from(args: argparse.Namespace, file_value: str | None, default: str) -> str:
    """The flag, else the file's value, else the command's default."""
    return args.plate_theory or file_value or default
