"""What a study is: frozen dataclasses for the nominal disc and conditions, sweeps, tolerances, outputs.

A study names a nominal disc and its conditions, the parameters to sweep
(a grid, the Cartesian product of all sweeps), the tolerances to sample, the
number of Monte Carlo samples per grid point, the seed and the outputs
wanted.  Study files are read into these classes by
:mod:`discsqueal.files.study`; values are in file units (mm, deg, g, SI
otherwise), and the condition parameters are the registry's file keys
(:mod:`discsqueal.quantities`).
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass, field, replace
from typing import Any

from ..analysis.conditions import Conditions
from ..meshes.geometry import DiscGeometry
from ..meshes.gmsh_mesh import MeshSettings
from ..quantities import QUANTITIES

#: Distribution kinds and their parameters (``mean`` may default, see :class:`Distribution`).
DISTRIBUTIONS = {"normal": ("mean", "sd"), "uniform": ("low", "high")}

#: Contact and operating parameters that can be swept or sampled: the registry's file keys (file units).
CONDITION_PARAMETERS = tuple(QUANTITIES[q].key for q in ("friction", "stiffness", "pre_stress", "angle", "center", "speed"))

#: Tolerance kinds and the fields each one draws (file units).
TOLERANCE_FIELDS: dict[str, tuple[str, ...]] = {
    "hole_position": ("dr_mm", "dtheta_deg"),
    "hole_radius": ("dR_mm",),
    "thickness_harmonic": ("relative_amplitude", "phase_deg"),
    "point_mass": ("mass_g", "r_mm", "theta_deg"),
    "conditions": CONDITION_PARAMETERS,
}

#: Figures a study can draw.
FIGURES = ("histograms", "probability", "sensitivity", "heatmaps")



@dataclass(frozen=True)
class Distribution:
    """A scalar distribution in file units.

    Parameters
    ----------
    kind
        ``"normal"`` (``a`` = mean, ``b`` = standard deviation >= 0),
        ``"uniform"`` (``a`` = low, ``b`` = high > low) or ``"fixed"`` (the value ``a``).
    a, b
        The parameters, as above.
    """

    kind: str
    a: float
    b: float = 0.0

    def draw(self, rng: Any) -> float:
        """One value from ``rng`` (a :class:`numpy.random.Generator`); ``fixed`` draws nothing."""
        if self.kind == "normal":
            return float(rng.normal(self.a, self.b))
        if self.kind == "uniform":
            return float(rng.uniform(self.a, self.b))
        return float(self.a)

    @property
    def random(self) -> bool:
        """True unless the value is fixed."""
        return self.kind != "fixed"


@dataclass(frozen=True)
class Tolerance:
    """One ``[[tolerance]]`` entry: a kind and a distribution per field.

    ``pattern`` is the bolt pattern index (hole kinds), ``order`` the
    circumferential order (``thickness_harmonic``).
    """

    kind: str
    fields: tuple[tuple[str, Distribution], ...]
    pattern: int = 0
    order: int = 0


@dataclass(frozen=True)
class Sweep:
    """One ``[[sweep]]``: a condition parameter (file units) and its values."""

    parameter: str
    values: tuple[float, ...]


@dataclass(frozen=True)
class Outputs:
    """What a study writes besides the journal.

    Parameters
    ----------
    netcdf
        All samples with their inputs in ``samples.nc``.
    summary
        Statistics in ``summary.json``.
    figures
        Subset of :data:`FIGURES`, each a PNG.
    confidence
        Level of the confidence interval of the probability of instability, in (0, 1).
    interval
        ``"wilson"`` or ``"clopper-pearson"``.
    """

    netcdf: bool = True
    summary: bool = True
    figures: tuple[str, ...] = FIGURES
    confidence: float = 0.95
    interval: str = "wilson"


@dataclass(frozen=True)
class Study:
    """A parsed study file.

    ``samples`` is the number of Monte Carlo replicates per grid point; sample
    ``i`` is replicate ``i % samples`` at grid point ``i // samples``.  All grid
    points of one replicate share its tolerance draws (common random numbers),
    so a sweep of condition parameters reuses each drawn geometry.
    """

    name: str
    source: str
    geometry: DiscGeometry
    mesh: MeshSettings | None
    conditions: Conditions
    sweeps: tuple[Sweep, ...] = ()
    tolerances: tuple[Tolerance, ...] = ()
    samples: int = 1
    seed: int = 0
    outputs: Outputs = field(default_factory=Outputs)
    out: str | None = None

    @property
    def grid(self) -> tuple[dict[str, float], ...]:
        """Grid points in order (the last sweep varies fastest)."""
        names = [s.parameter for s in self.sweeps]
        return tuple(dict(zip(names, combo)) for combo in itertools.product(*(s.values for s in self.sweeps)))

    @property
    def n_samples(self) -> int:
        """Total number of samples: grid points x replicates."""
        return len(self.grid) * self.samples

    def fingerprint(self) -> str:
        """SHA-256 of everything the numbers depend on (not the outputs or the folder)."""
        text = repr((self.geometry, self.mesh, self.conditions.contact, self.conditions.operation,
                     self.conditions.analysis, self.sweeps, self.tolerances, self.samples, self.seed))
        return hashlib.sha256(text.encode()).hexdigest()

    def with_(self, **changes: Any) -> "Study":
        return replace(self, **changes)




def nominal_condition(conditions: Conditions, parameter: str) -> float:
    """Nominal value of a condition parameter (registry file key) in file units."""
    from ..quantities import by_key

    q = by_key(parameter)
    section, attr = q.field.split(".")
    return float(q.from_si(getattr(getattr(conditions, section), attr)))
