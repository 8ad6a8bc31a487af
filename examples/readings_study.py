"""How much each reading of the paper's garbled Eq. (27) matters.

Starting from the ``paper`` preset, change one reading at a time and report the
minimum critical friction coefficient (and the split where it occurs) for the
doublets n = 4..7; the last row is the ``derived`` preset.  Computes at module
level (so the test suite can assert a headline number); ``python
examples/readings_study.py`` prints the table and writes a figure.
"""

import numpy as np

from discsqueal import seo_kang_2025
from discsqueal.analysis.maps import critical_boundary
from discsqueal.floquet import FloquetSettings
from discsqueal.reduced.readings import DERIVED, PAPER

SYSTEM = seo_kang_2025()
SPLITS = np.linspace(0.0, 1.0, 41)
SETTINGS = FloquetSettings(steps=720)

VARIANTS = {
    "paper": PAPER,
    "two_faces damping": PAPER.with_(friction_damping="two_faces"),
    "material kinematics": PAPER.with_(kinematics="material"),
    "p_o term nRR+nRC": PAPER.with_(po_stiffness="nRR+nRC"),
    "p_o term unit": PAPER.with_(po_stiffness="unit"),
    "S2 transposed": PAPER.with_(s2_orientation="transposed"),
    "exact state form": PAPER.with_(state_form="exact"),
    "derived": DERIVED,
}

RESULTS = {}
for name, rd in VARIANTS.items():
    row = {}
    for n in (4, 5, 6, 7):
        b = critical_boundary(SYSTEM, n, SPLITS, readings=rd, settings=SETTINGS, scan=21, xtol=1e-4)
        row[n] = b.minimum()
    RESULTS[name] = row

#: headline: split (%) of the n = 4 minimum under the paper readings (paper: near 0.7 %)
HEADLINE = RESULTS["paper"][4][0]

if __name__ == "__main__":
    print(f"{'variant':22s}" + "".join(f"   n={n}: min mu @ split" for n in (4, 5, 6, 7)))
    for name, row in RESULTS.items():
        print(f"{name:22s}" + "".join(f"   {mu:6.3f} @ {s:5.3f} %    " for s, mu in (row[n] for n in (4, 5, 6, 7))))
