"""Parameter values -> one batched periodic system of the doublet model.

Values are named by the registry (:mod:`discsqueal.quantities`) and given in
the user's units (split in %, angles in deg, SI otherwise).  The doublet model
is affine in the friction coefficient, the contact stiffness, the pre-stress
and the squared frequencies, so those axes batch into one
:class:`~discsqueal.reduced.periodic.PeriodicSystem`; a change of the contact
geometry or the speed rebuilds the model (:data:`REBUILD`), once per value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

from ..errors import ParameterError
from ..floquet.result import VERDICTS, floquet_analysis
from ..floquet.settings import PAPER_METHOD, FloquetSettings
from ..parameters import BrakeSystem, ModalDamping, Operation
from ..quantities import QUANTITIES, VARIABLE
from ..reduced.doublet import doublet_reduced_model, split_omegas
from ..reduced.model import ReducedModel, periodic_system
from ..reduced.periodic import PeriodicSystem
from ..reduced.readings import DEFAULT, ModelReadings

__all__ = ["BATCHED", "REBUILD", "GridExponents", "apply", "by_rebuild", "check_axis", "doublet_grid",
           "exponents_on_grid"]

#: Axes the doublet model batches over (the model is affine in them).
BATCHED: tuple[str, ...] = ("split", "friction", "stiffness", "pre_stress")
#: Axes that change the model itself (quadrature, period): rebuilt per value.
REBUILD: tuple[str, ...] = ("angle", "center", "speed")


def check_axis(name: str, values: Any, which: str = "axis") -> np.ndarray:
    """``values`` of the registry quantity ``name`` (display units), checked: a non-empty 1-D float array.

    ``which`` names the axis in the error for an unknown ``name``
    (``"x axis"``); bad values are reported as ``"<name> values"``.
    """
    if name not in VARIABLE:
        raise ParameterError(which, name, "", "one of " + ", ".join(VARIABLE))
    q = QUANTITIES[name]
    v = np.asarray(values, float).reshape(-1)
    if v.size == 0:
        raise ParameterError(f"{name} values", [], q.unit, "a non-empty list of numbers")
    return q.check_all(v, f"{name} values")


def apply(system: BrakeSystem, values: Mapping[str, float]) -> BrakeSystem:
    """``system`` with the :data:`REBUILD` quantities of ``values`` (display units) set."""
    contact: dict[str, float] = {}
    out = system
    for name, v in values.items():
        q = QUANTITIES[name]
        section, attr = q.field.split(".")
        if section == "contact":
            contact[attr] = q.to_si(float(v))
        elif section == "operation":
            out = out.with_(operation=Operation(**{attr: q.to_si(float(v))}))
        else:  # pragma: no cover - guarded by REBUILD
            raise ParameterError("axis", name, "", "a contact or operation quantity")
    return out.with_contact(**contact) if contact else out


def doublet_grid(system: BrakeSystem, n: int, values: Mapping[str, Any], *, readings: ModelReadings = DEFAULT,
                 model: ReducedModel | None = None, m: int = 0, damping: ModalDamping | None = None) -> PeriodicSystem:
    """One batched doublet system for broadcastable arrays of :data:`BATCHED` quantities (display units).

    ``damping`` is the modal damping of the disc modes (None: the paper's undamped disc).
    """
    bad = [k for k in values if k not in BATCHED]
    if bad:
        raise ParameterError("axis", bad[0], "", "one of " + ", ".join(BATCHED))
    if model is None:
        model = doublet_reduced_model(system, n, m)
    split = QUANTITIES["split"].check_all(values.get("split", 0.0), "split")
    om = split_omegas(model.omegas[0], split, readings.split_on)
    kw = {k: QUANTITIES[k].to_si(np.asarray(values[k], float)) for k in ("friction", "stiffness", "pre_stress") if k in values}
    return periodic_system(model, omegas=om, readings=readings, damping=damping, **kw)


def by_rebuild(system: BrakeSystem, values: Mapping[str, np.ndarray],
               fn: Callable[[BrakeSystem, dict[str, np.ndarray]], tuple[np.ndarray, ...]]) -> tuple[np.ndarray, ...]:
    """Evaluate ``fn(system_with_rebuild_values, batched_values)`` once per distinct combination of :data:`REBUILD` values.

    ``values`` maps names to arrays of one common shape; ``fn`` returns arrays
    of the shape of its (selected, flattened) inputs; the outputs are
    scattered back into that common shape.
    """
    vals = {k: np.asarray(v, float) for k, v in values.items()}
    shape = np.broadcast_shapes(*(v.shape for v in vals.values())) if vals else ()
    vals = {k: np.broadcast_to(v, shape) for k, v in vals.items()}
    rebuild = [k for k in vals if k in REBUILD]
    batched = {k: v for k, v in vals.items() if k not in REBUILD}
    if not rebuild:
        return tuple(np.asarray(o).reshape(shape) for o in fn(system, batched))
    outs: list[np.ndarray] | None = None
    combos = sorted(set(zip(*(vals[k].ravel().tolist() for k in rebuild))))
    keys = np.stack([vals[k] for k in rebuild], axis=-1)
    for combo in combos:
        sel = np.all(keys == np.asarray(combo), axis=-1)
        res = fn(apply(system, dict(zip(rebuild, combo))), {k: v[sel] for k, v in batched.items()})
        if outs is None:
            outs = [np.full(shape, np.nan) for _ in res]
        for o, r in zip(outs, res):
            o[sel] = r
    assert outs is not None
    return tuple(outs)


@dataclass(frozen=True, eq=False)
class GridExponents:
    """Largest exponent, damping ratio, error estimate, round-off threshold and verdict on a grid."""

    exponent: np.ndarray
    damping_ratio: np.ndarray
    error: np.ndarray | None
    threshold: np.ndarray
    verdict: np.ndarray


def exponents_on_grid(system: BrakeSystem, n: int, values: Mapping[str, Any], *, readings: ModelReadings = DEFAULT,
                      settings: FloquetSettings = PAPER_METHOD, error_estimate: bool = False, chunk: int = 4096,
                      progress: Callable[[int, int], None] | None = None,
                      damping: ModalDamping | None = None) -> GridExponents:
    """Floquet verdicts of the doublet model for broadcastable arrays of quantities (display units).

    Batched quantities go into one periodic system per ``chunk`` points;
    :data:`REBUILD` quantities rebuild the model per distinct value.
    """
    arrays = {k: np.asarray(v, float) for k, v in values.items()}
    shape = np.broadcast_shapes(*(a.shape for a in arrays.values())) if arrays else ()
    total = int(np.prod(shape)) if shape else 1
    done = [0]

    def run(bs: BrakeSystem, vals: dict[str, np.ndarray]) -> tuple[np.ndarray, ...]:
        model = doublet_reduced_model(bs, n)
        size = int(np.prod(np.broadcast_shapes(*(v.shape for v in vals.values())))) if vals else 1
        flat = {k: np.broadcast_to(v, np.broadcast_shapes(*(u.shape for u in vals.values()))).reshape(-1)
                for k, v in vals.items()}
        out = [np.empty(size) for _ in range(4)]
        verd = np.empty(size, dtype=object)
        for start in range(0, size, chunk):
            sl = slice(start, min(size, start + chunk))
            ps = doublet_grid(bs, n, {k: v[sl] for k, v in flat.items()}, readings=readings, model=model, damping=damping)
            res = floquet_analysis(ps, settings, error_estimate=error_estimate)
            out[0][sl] = res.floquet_exponent
            out[1][sl] = res.damping_ratio
            out[2][sl] = res.error_estimate if error_estimate else np.nan
            out[3][sl] = res.threshold
            verd[sl] = res.verdict
            done[0] += sl.stop - sl.start
            if progress is not None:
                progress(done[0], total)
        codes = np.array([_CODES[str(v)] for v in verd], float)
        return (*out, codes)

    if progress is not None:  # the start: nothing done yet (a first report of done > 0 reads as resumed work)
        progress(0, total)
    e, z, err, thr, codes = by_rebuild(system, arrays, run)
    names = np.array(_NAMES, dtype=object)
    verdicts = names[np.asarray(codes, int)]
    return GridExponents(exponent=e, damping_ratio=z, error=err if error_estimate else None, threshold=thr,
                         verdict=verdicts)


_NAMES = VERDICTS
_CODES = {v: i for i, v in enumerate(VERDICTS)}
