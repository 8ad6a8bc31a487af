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

from discsqueal.analysis.critical import critical_value
from discsqueal.files.disc import load_disc
from discsqueal.fem.eigen import solve_modes
from discsqueal.fem.identify import identify_modes
from discsqueal.floquet import FloquetSettings, floquet_analysis, roundoff_threshold
from discsqueal.meshes import MeshSettings, mesh_disc
from discsqueal.parameters import seo_kang_2025
from discsqueal.reduced.fe_projection import fe_projection
from discsqueal.reduced.model import periodic_system
from discsqueal.reduced.readings import DERIVED

HERE = Path(__file__).parent
geometry = load_disc(HERE / "discs" / "ring_holes.toml")
modes = solve_modes(mesh_disc(geometry, MeshSettings(size=0.015, boundary_size=0.003)), n_modes=12)
pair = identify_modes(modes).doublet(4, 0)

#: pad span angles in deg (Table 1: 40)
ANGLES_DEG = np.linspace(30.0, 60.0, 7)
SETTINGS = FloquetSettings()
base = seo_kang_2025()
# the modes are tabulated once on a polar grid over the contact radii (fe_projection);
# each pad angle only changes the quadrature weights over that grid
values = fe_projection(modes, base, max_order=16, indices=[pair.low, pair.high]).values
critical = []
for c in ANGLES_DEG:
    system = base.with_contact(angle=math.radians(c))
    model = fe_projection(modes, system, max_order=16, values=values).model(doublet_n=4)

    def exponent(mu, model=model):
        return floquet_analysis(periodic_system(model, friction=mu, readings=DERIVED), SETTINGS).floquet_exponent

    thr = roundoff_threshold(periodic_system(model, readings=DERIVED))
    critical.append(float(critical_value(exponent, upper=1.0, threshold=thr, scan=11, xtol=1e-4)[0]))
critical = np.array(critical)

#: headline: the critical friction coefficient at the paper's 40 deg pad
HEADLINE = float(critical[np.argmin(np.abs(ANGLES_DEG - 40.0))])

if __name__ == "__main__":
    print(f"n = 4 doublet: split {pair.split_percent:.4f} %, orientation {pair.orientation_deg:.2f} deg")
    for c, mu in zip(ANGLES_DEG, critical):
        print(f"pad angle {c:5.1f} deg: critical mu {mu:.4f}")
