"""Critical friction versus split of the N-mode model beside the 2x2 (issue 10 item 5)."""

import numpy as np
import pytest

from discsqueal import seo_kang_2025
from discsqueal.analysis.nmode_boundary import nmode_critical_boundary
from discsqueal.errors import ParameterError
from discsqueal.floquet import FloquetSettings
from discsqueal.reduced.readings import DERIVED, PAPER

HILL = FloquetSettings(method="hill")


def test_two_modes_is_the_2x2_curve():
    # the N-mode search at 2 modes is the 2x2 model: same split convention, same crossing
    b = nmode_critical_boundary(seo_kang_2025(), 4, [0.0, 0.5], modes=2, readings=PAPER, xtol=1e-4, settings=HILL,
                                threshold=1e-6)
    assert b.modes == 2 and b.orders == ((4, 0),)
    assert np.all(np.isfinite(b.critical_2x2))
    # (at 1 % the crossing is flat, 45 1/s per unit mu, and the two searches' error rules part by 2e-3)
    assert b.critical == pytest.approx(b.critical_2x2, abs=3e-4)
    # the split matters (paper readings: minimum near 0.675 %, Fig. 4)
    assert b.critical[1] < b.critical[0]


def test_low_modes_move_the_boundary():
    # 4 modes: the (4, 0) doublet and the lowest singlet and doublet; derived readings at zero split
    b = nmode_critical_boundary(seo_kang_2025(), 4, [0.0], modes=4, readings=DERIVED, xtol=1e-3, settings=HILL)
    assert b.orders[0] == (4, 0) and b.modes >= 4
    assert b.critical_2x2[0] == pytest.approx(0.300, abs=3e-3)  # the ladder, 2 modes
    assert b.critical[0] == pytest.approx(0.403, abs=5e-3)  # and 4 modes
    d = b.to_dict()
    assert d["minimum_n_mode"]["critical_friction"] == pytest.approx(b.critical[0])


@pytest.mark.parametrize("kw", [{"modes": 1}, {"upper": 0.0}, {"splits": []}, {"splits": [200.0]}])
def test_bad_input(kw):
    args = {"splits": [0.0], **kw}
    splits = args.pop("splits")
    with pytest.raises(ParameterError):
        nmode_critical_boundary(seo_kang_2025(), 4, splits, **args)
