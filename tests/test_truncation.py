"""N-mode critical friction and the truncation study (discsqueal.analysis.truncation)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from discsqueal import seo_kang_2025
from discsqueal.errors import ParameterError
from discsqueal.floquet import FloquetSettings, floquet_analysis
from discsqueal.analysis.maps import critical_boundary
from discsqueal.analysis.truncation import (TruncationStudy, candidate_orders, combine, critical_friction_n_mode,
                                      group_exponent, nested_mode_sets, truncation_study)
from discsqueal.floquet.spectrum import floquet_spectrum, group_exponents
from discsqueal.floquet.participation import default_groups
from discsqueal.floquet.timedomain import growth_rate
from discsqueal.reduced.doublet import doublet_reduced_model, doublet_system, split_omegas
from discsqueal.reduced.model import build_reduced_model, periodic_system
from discsqueal.reduced.modes import analytic_mode_set
from discsqueal.reduced.readings import DERIVED, PAPER

SYSTEM = seo_kang_2025()


def model_of(orders):
    shapes = analytic_mode_set(SYSTEM.disc, orders)
    return build_reduced_model(shapes, SYSTEM.contact, SYSTEM.operation.speed, SYSTEM.disc.thickness)


@pytest.mark.parametrize("readings, split", [(DERIVED, 0.0), (PAPER, 0.3)])
def test_one_doublet_matches_critical_boundary(readings, split):
    """On a 2x2 model the N-mode search (spectrum, groups) gives the 2x2 path's critical mu."""
    n = 4
    ref = critical_boundary(SYSTEM, n, [split], readings=readings, scan=11, xtol=1e-5).critical[0]
    model = doublet_reduced_model(SYSTEM, n)
    om = split_omegas(model.omegas[0], split, readings.split_on)
    crit = critical_friction_n_mode(model, "n=4,m=0", readings=readings, omegas=om, xtol=1e-4)
    assert crit == pytest.approx(ref, abs=1e-3)
    # the same by coordinate indices
    assert critical_friction_n_mode(model, [0, 1], readings=readings, omegas=om, xtol=1e-3) == pytest.approx(ref, abs=2e-3)


def test_time_stepped_critical_friction_is_the_zero_not_the_floor_crossing():
    """Time stepping counts a point as unstable above the noise floor (0.1 1/s); the n = 5 doublet of an
    analytic 5-mode model crosses at 75 1/s per unit mu, so the floor's crossing lies 1.3e-3 above the
    exponent's zero.  The default search continues its bracket to the zero: within the time discretisation
    (2e-5 here) of Hill's exact crossing (analytic modes: exact at K = 0).  An explicit threshold is that
    threshold's crossing."""
    from discsqueal.analysis.truncation import NOISE_FLOOR

    model = build_reduced_model(analytic_mode_set(SYSTEM.disc, [(4, 0), (5, 0), (0, 0), (1, 0), (2, 0)]),
                                SYSTEM.contact, SYSTEM.operation.speed, SYSTEM.disc.thickness)
    stepped = FloquetSettings(method="piecewise", steps=720)
    exact = critical_friction_n_mode(model, "n=5,m=0", readings=DERIVED, settings=FloquetSettings(method="hill"),
                                     xtol=1e-6)
    zero = critical_friction_n_mode(model, "n=5,m=0", readings=DERIVED, settings=stepped, xtol=2.5e-4)
    floor = critical_friction_n_mode(model, "n=5,m=0", readings=DERIVED, settings=stepped, xtol=2.5e-4,
                                     threshold=NOISE_FLOOR)
    assert abs(zero - exact) <= 1e-4
    assert floor - exact == pytest.approx(NOISE_FLOOR / 75.0, rel=0.2)


def test_block_decoupled_doublets_keep_their_own_exponents():
    """Two doublets with all coupling terms zeroed: each group's exponent is its own 2x2 exponent."""
    model = model_of([(4, 0), (5, 0)])
    ps = periodic_system(model, friction=0.5, readings=DERIVED)
    blocks = [[0, 1], [2, 3]]
    mask = np.zeros((4, 4), bool)
    for b in blocks:
        mask[np.ix_(b, b)] = True
    dec = replace(ps, **{k: np.where(mask, getattr(ps, k), 0.0) for k in ("K_cos", "K_sin", "C_cos", "C_sin")})
    spec = floquet_spectrum(dec, FloquetSettings(steps=720))
    got = group_exponents(spec, default_groups(dec))
    for n, name in ((4, "n=4,m=0"), (5, "n=5,m=0")):
        own = floquet_analysis(doublet_system(SYSTEM, n, readings=DERIVED, friction=0.5), FloquetSettings(steps=720, over="minimal"))
        assert got[name] == pytest.approx(float(own.floquet_exponent), abs=0.02)
    # and the coupled model differs (the test is not vacuous)
    coupled = group_exponents(floquet_spectrum(ps, FloquetSettings(steps=720)), default_groups(ps))
    assert abs(coupled["n=4,m=0"] - got["n=4,m=0"]) > 0.05 or abs(coupled["n=5,m=0"] - got["n=5,m=0"]) > 0.05


def test_time_domain_growth_matches_spectrum():
    """An N-mode configuration (the (0,4) and (1,4) doublets, period T/8): simulation vs QR spectrum."""
    model = model_of([(4, 0), (4, 1)])
    ps = periodic_system(model, friction=0.5, readings=DERIVED)
    top = float(floquet_spectrum(ps, FloquetSettings(steps=720)).exponents[:2].mean())
    gr = growth_rate(ps, periods=3, discard=1, n_initial=1, rtol=1e-8)
    assert top > 10.0
    assert float(gr.rate) == pytest.approx(top, rel=0.03, abs=0.5)


def test_nested_sets_and_candidates():
    cand = candidate_orders(SYSTEM)
    assert len(cand) == 14 and (4, 1) in cand and (5, 1) not in cand  # (5,1) is at 20.4 kHz
    sets = nested_mode_sets(SYSTEM, 4, cand, (1, 2, 14, 99))
    assert [len(s) for s in sets] == [1, 2, 14]
    assert sets[0] == [(4, 0)] and sets[1] == [(4, 0), (3, 0)]  # 2673 Hz is the nearest to 4629 Hz
    assert all(a == b[: len(a)] for a, b in zip(sets, sets[1:]))


def test_group_validation():
    model = doublet_reduced_model(SYSTEM, 4)
    with pytest.raises(ParameterError, match="group"):
        group_exponent(model, "n=5,m=0", 0.5, readings=DERIVED)
    with pytest.raises(ParameterError, match="group"):
        group_exponent(model, [0, 7], 0.5, readings=DERIVED)


def test_study_object_and_modes_needed():
    crit = np.array([[[0.30, 0.35, 0.352, 0.350], [0.2, 0.3, 0.4, 0.5]]])
    sets = (tuple(((4, 0),) + ((3, 0),) * k for k in range(4)), tuple(((5, 0),) + ((0, 0),) * k for k in range(4)))
    st = TruncationStudy(doublets=(4, 5), presets=("derived",), mode_sets=sets, critical=crit, upper=1.0)
    assert st.n_modes(4).tolist() == [2, 4, 6, 8]
    assert st.n_modes(5).tolist() == [2, 3, 4, 5]
    assert st.modes_needed("derived", 4) == 4  # 0.35, 0.352 within 1 % of 0.350
    assert st.modes_needed("derived", 5) is None
    ds = st.to_xarray()
    assert ds["critical_friction"].shape == (1, 2, 4)
    assert int(ds["modes_needed"].sel(readings="derived", n=5)) == -1
    assert "not converged" in st.table()
    back = TruncationStudy.from_xarray(ds)
    np.testing.assert_array_equal(back.critical, crit)
    assert back.mode_sets == sets and back.presets == ("derived",)
    both = combine([replace(st, doublets=(4,), mode_sets=sets[:1], critical=crit[:, :1]),
                    replace(st, doublets=(5,), mode_sets=sets[1:], critical=crit[:, 1:])])
    np.testing.assert_array_equal(both.critical, crit)


def test_small_study_runs():
    st = truncation_study(SYSTEM, doublets=(5,), sizes=(1, 2), presets=("derived",), scan=5, xtol=5e-3)
    nm, c = st.series("derived", 5)
    assert nm.tolist() == [2, 4]
    assert c[0] == pytest.approx(0.207, abs=4e-3)  # the 2x2 value (docs/model.md)
    assert math.isfinite(c[1])


def test_low_modes_change_the_contact_anisotropy():
    """docs/nmode.md: the contact adds ~3.8e7 s^-2 to every mode; condensing the lowest modes onto the doublet
    grows n = 4's contact anisotropy ~2.7x and shrinks n = 5's to ~0.6x."""
    from discsqueal.analysis.truncation import candidate_orders, contact_anisotropy, sets_of_size

    cand = candidate_orders(SYSTEM, n_max=12, m_max=2, f_max_hz=40000.0)
    out = {}
    for n in (4, 5):
        alone, low = (contact_anisotropy(SYSTEM, s) for s in sets_of_size(SYSTEM, n, cand, (2, 9)))
        assert 3.7e7 < alone.added < 3.9e7 and low.added == pytest.approx(alone.added, rel=1e-9)
        # with the doublet alone the anisotropy is k_c R_A |sin n theta_c| / (2 n): check against the closed form
        from discsqueal.reduced.doublet import radial_integrals
        from discsqueal.reduced.modes import analytic_doublet

        ri = radial_integrals(analytic_doublet(SYSTEM.disc, n).modes[0], SYSTEM.contact)
        c = SYSTEM.contact
        assert alone.anisotropy == pytest.approx(c.stiffness * ri.RA * abs(math.sin(n * c.angle)) / (2 * n), rel=1e-3)
        out[n] = low.anisotropy / alone.anisotropy
    assert 2.3 < out[4] < 3.0 and 0.5 < out[5] < 0.75


#: Issue 10's ladder (derived readings, analytic modes by frequency from n <= 12, m <= 2 below 40 kHz),
#: reproduced there by an independent frequency-domain implementation: critical mu per number of modes.
ISSUE_10_LADDER = {4: {2: 0.300, 4: 0.403, 9: 0.606, 16: 0.633, 26: 0.666, 53: 0.670},
                   5: {2: 0.207, 4: 0.173, 9: 0.089, 16: 0.118, 26: 0.083, 53: 0.079}}


@pytest.mark.parametrize("n", [4, 5])
def test_ladder_of_issue_10(n):
    """Hill's N-mode critical friction reproduces the independent ladder to its 3 digits.

    The time-stepping noise floor (0.1 1/s) is not applied to Hill's exact exponents: with it, n = 5 at 26
    modes reads 0.0852 and at 53 modes 0.0814 (the floor over a slope of 45 1/s per unit mu), which this
    test rejects.  39 modes (10-30 s) is left to ``examples/truncation_study.py --ladder``.
    """
    from discsqueal.analysis.truncation import sets_of_size, stability_floor

    assert stability_floor(FloquetSettings(method="hill")) == 0.0
    assert stability_floor(FloquetSettings(steps=720)) == 0.1
    cand = candidate_orders(SYSTEM, n_max=12, m_max=2, f_max_hz=40000.0)
    ref = ISSUE_10_LADDER[n]
    for orders, (size, want) in zip(sets_of_size(SYSTEM, n, cand, tuple(ref)), ref.items()):
        model = model_of(orders)
        assert model.n_modes == size
        mu = critical_friction_n_mode(model, f"n={n},m=0", readings=DERIVED, settings=FloquetSettings(method="hill"),
                                      xtol=2e-4)
        assert mu == pytest.approx(want, abs=5e-4 + 2e-4), (size, mu)


def test_judged_exponent_keeps_the_floor_where_hill_fell_back():
    """Hill's own exponents count above max(round-off, error); a Hill search whose spectrum fell back to time
    stepping counts them only above the time-stepping floor (round-off-level exponents of nearly neutral
    modes once read as crossings on the FE ladder); time stepping is judged against its threshold as it is."""
    from discsqueal.analysis.truncation import NOISE_FLOOR, judged_exponent

    hill, steps = FloquetSettings(method="hill"), FloquetSettings(steps=720)
    thr = 4e-5
    assert judged_exponent(0.01, 1e-9, "hill", hill, thr) == 0.01  # resolved, error below the threshold
    assert judged_exponent(0.01, 0.02, "hill", hill, thr) == pytest.approx(0.01 - (0.02 - thr))  # not above its error
    fell = judged_exponent(0.05, 1e-12, "shooting", hill, thr)
    assert fell < thr and judged_exponent(NOISE_FLOOR + 0.01, 1e-12, "shooting", hill, thr) > thr
    assert judged_exponent(0.05, math.nan, "hill", hill, thr) < thr  # no error bound: the floor applies
    assert judged_exponent(0.05, 1e-12, "shooting", steps, NOISE_FLOOR) == 0.05
