"""Participation of coordinate groups in the Floquet modes of an N-mode model."""

import numpy as np
import pytest

from discsqueal.errors import ParameterError
from discsqueal.floquet import FloquetSettings, floquet_analysis
from discsqueal.floquet.participation import default_groups, participation
from discsqueal.parameters import seo_kang_2025
from discsqueal.reduced.doublet import doublet_system
from discsqueal.reduced.model import build_reduced_model, periodic_system
from discsqueal.reduced.modes import analytic_mode_set
from discsqueal.reduced.readings import DERIVED

SYSTEM = seo_kang_2025()
SHAPES = analytic_mode_set(SYSTEM.disc, [(4, 0), (5, 0), (0, 0)])
MODEL = build_reduced_model(SHAPES, SYSTEM.contact, SYSTEM.operation.speed, SYSTEM.disc.thickness)
GROUPS = {"n=4,m=0": [0, 1], "n=5,m=0": [2, 3], "n=0,m=0": [4]}


def block_diagonal(ps, groups):
    """The same system with every coupling between groups removed."""
    mask = np.zeros((ps.n_modes, ps.n_modes), bool)
    for g in groups.values():
        mask[np.ix_(g, g)] = True
    return ps.with_(K_cos=ps.K_cos * mask, K_sin=ps.K_sin * mask, C_cos=ps.C_cos * mask, C_sin=ps.C_sin * mask)


def sub_system(ps, idx):
    ix = np.ix_(range(ps.harmonics.size), idx, idx)
    return ps.with_(K_cos=ps.K_cos[ix], K_sin=ps.K_sin[ix], C_cos=ps.C_cos[ix], C_sin=ps.C_sin[ix],
                    labels=tuple(ps.labels[i] for i in idx))


def test_default_groups_from_labels():
    ps = periodic_system(MODEL, friction=0.3, readings=DERIVED)
    assert default_groups(ps) == GROUPS
    unlabeled = ps.with_(labels=())
    assert default_groups(unlabeled) == {f"q{i}": [i] for i in range(5)}


@pytest.mark.parametrize("mu", [0.25, 0.5])
def test_decoupled_groups_participate_fully(mu):
    ps = block_diagonal(periodic_system(MODEL, friction=mu, readings=DERIVED), GROUPS)
    p = participation(ps, settings=FloquetSettings(steps=720, method="magnus4", over="revolution"))
    assert np.allclose(p.matrix.sum(axis=1), 1.0)
    res = p.resolved
    assert res[:2].all()
    assert np.allclose(np.max(p.matrix[res], axis=1), 1.0, atol=1e-8)
    # the least stable mode is the least stable of the separate groups, in its group
    sub = {g: floquet_analysis(sub_system(ps, idx), FloquetSettings(steps=720, method="magnus4", over="revolution")).floquet_exponent for g, idx in GROUPS.items()}
    worst = max(sub, key=sub.get)
    assert p.dominant_group[0] == worst
    assert p.floquet_exponent == pytest.approx(float(sub[worst]), rel=1e-9)


def test_full_model_unstable_mode_is_the_unstable_doublet():
    """mu = 0.25 (derived readings): in its 2-mode model n = 5 is unstable at zero split, n = 4 is stable."""
    mu = 0.25
    d4 = floquet_analysis(doublet_system(SYSTEM, 4, 0.0, readings=DERIVED, friction=mu), FloquetSettings(steps=720, method="magnus4", over="minimal"))
    d5 = floquet_analysis(doublet_system(SYSTEM, 5, 0.0, readings=DERIVED, friction=mu), FloquetSettings(steps=720, method="magnus4", over="minimal"))
    assert d4.floquet_exponent < 0 < d5.floquet_exponent
    ps = periodic_system(MODEL, friction=mu, readings=DERIVED)
    p = participation(ps, settings=FloquetSettings(steps=720, method="magnus4", over="revolution"))
    assert p.floquet_exponent > 0
    assert p.dominant_group[0] == "n=5,m=0"
    assert p.of("n=5,m=0")[0] > 0.99
    ref = floquet_analysis(ps, FloquetSettings(steps=720, method="magnus4", over="revolution"))
    assert p.floquet_exponent == pytest.approx(float(ref.floquet_exponent), rel=1e-9)
    assert np.allclose(p.exponents[:2], ref.exponents[:2], rtol=1e-9)


def test_minimal_period_gives_the_same_modes():
    ps = doublet_system(SYSTEM, 4, 0.3, readings=DERIVED, friction=0.5)
    a = participation(ps, settings=FloquetSettings(steps=720, method="magnus4", over="revolution"))
    b = participation(ps, settings=FloquetSettings(steps=720, over="minimal", method="magnus4"))
    assert a.groups == ("n=4,m=0",)
    assert np.allclose(a.matrix, 1.0)
    assert b.exponents[0].real == pytest.approx(a.exponents[0].real, rel=1e-6)


def test_bad_arguments_raise_parameter_error():
    ps = periodic_system(MODEL, friction=0.3, readings=DERIVED)
    with pytest.raises(ParameterError, match="groups"):
        participation(ps, {"a": [0, 1], "b": [2, 3]})
    with pytest.raises(ParameterError, match="groups"):
        participation(ps, {"a": [0, 1, 2], "b": [2, 3, 4]})
    with pytest.raises(ParameterError, match="batch"):
        participation(periodic_system(MODEL, friction=np.array([0.1, 0.2]), readings=DERIVED))
    with pytest.raises(ParameterError, match="method"):
        participation(ps, settings=FloquetSettings(method="euler", steps=720, over="revolution"))
