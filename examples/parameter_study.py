"""User story 3: a scripted parameter study with the FE-backed model.

How does the friction coefficient at which the split n = 4 doublet of the
ring-hole disc starts to squeal depend on the pad's span angle?  The FE modes
are solved once; only the contact changes, so each point costs a projection
and a Floquet analysis (no new FE solve).  (Where the pad sits relative to the
holes does not matter for a rotating disc: a pad rotated by delta is the same
periodic system shifted in time by delta / Omega, with the same multipliers.)

    python examples/parameter_study.py
"""

import math
from pathlib import Path

import numpy as np

from discsqueal.fem.eigen import solve_modes
from discsqueal.fem.identify import identify_modes
from discsqueal.floquet.maps import ROUNDOFF, FloquetSettings, critical_value
from discsqueal.meshes import MeshSettings, mesh_disc
from discsqueal.meshes.discfile import load_disc
from discsqueal.parameters import seo_kang_2025
from discsqueal.reduced.contact import default_n_time
from discsqueal.reduced.fe_projection import tabulate_fe
from discsqueal.reduced.model import build_reduced_model, periodic_system
from discsqueal.reduced.polar import contact_polar_grid, grid_sector_quadrature
from discsqueal.reduced.readings import DERIVED

HERE = Path(__file__).parent
geometry = load_disc(HERE / "discs" / "ring_holes.toml")
modes = solve_modes(mesh_disc(geometry, MeshSettings(size=0.015, boundary_size=0.003)), n_modes=12)
pair = identify_modes(modes).doublet(4, 0)

#: pad span angles in deg (Table 1: 40)
ANGLES_DEG = np.linspace(30.0, 60.0, 7)
base = seo_kang_2025()
# the modes are tabulated once on a polar grid over the contact radii; each pad angle
# only changes the quadrature weights over that grid
n_time = default_n_time(16)
grid = contact_polar_grid(base.contact, n_time)
shapes = tabulate_fe(modes, [pair.low, pair.high], grid)
critical = []
for c in ANGLES_DEG:
    system = base.with_contact(angle=math.radians(c))
    model = build_reduced_model(shapes, system.contact, system.operation.speed, system.disc.thickness,
                                n_time=n_time, quadrature=grid_sector_quadrature(system.contact, grid), doublet_n=4)
    crit = critical_value(lambda mu: periodic_system(model, friction=mu, readings=DERIVED), upper=1.0,
                          threshold=ROUNDOFF * model.omegas[0], scan=11, xtol=1e-4, settings=FloquetSettings())
    critical.append(float(crit[0]))
critical = np.array(critical)

#: headline: the critical friction coefficient at the paper's 40 deg pad
HEADLINE = float(critical[np.argmin(np.abs(ANGLES_DEG - 40.0))])

if __name__ == "__main__":
    print(f"n = 4 doublet: split {pair.split_percent:.4f} %, orientation {pair.orientation_deg:.2f} deg")
    for c, mu in zip(ANGLES_DEG, critical):
        print(f"pad angle {c:5.1f} deg: critical mu {mu:.4f}")
