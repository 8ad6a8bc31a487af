"""Frozen-time CEA: oracles (constant coefficients, symmetry of the doublet) and the CEA/Floquet map."""

import math

import numpy as np
import pytest

from discsqueal.errors import ParameterError
from discsqueal.floquet import floquet_analysis
from discsqueal.analysis.cea import AGREEMENT, cea_floquet_map
from discsqueal.floquet.frozen import frozen_eigenvalues
from discsqueal.analysis.maps import stability_map
from discsqueal.floquet import FloquetSettings
from discsqueal.parameters import seo_kang_2025
from discsqueal.reduced.doublet import doublet_system
from discsqueal.reduced.periodic import constant_system
from discsqueal.reduced.readings import DERIVED, PAPER

SYSTEM = seo_kang_2025()
FAST = FloquetSettings(steps=360)


def test_constant_system_frozen_eigenvalues_are_the_eigenvalues():
    rng = np.random.default_rng(3)
    K = np.diag([4.0, 9.0]) + 0.3 * rng.standard_normal((3, 2, 2))
    C = 0.2 * rng.standard_normal((3, 2, 2))
    sys = constant_system(K, C, 1.3, frequency_scale=2.5)
    fr = frozen_eigenvalues(sys, 5)
    for b in range(3):
        A = np.block([[np.zeros((2, 2)), np.eye(2)], [-K[b], -C[b]]])
        ref = np.sort_complex(np.linalg.eigvals(A))
        for j in range(5):
            assert np.allclose(np.sort_complex(fr.eigenvalues[b, j]), ref, atol=1e-12)
    assert np.allclose(fr.max_real, fr.mean_real, atol=1e-13)
    # constant coefficients: the Floquet exponent is the frozen max real part
    fl = floquet_analysis(sys, FloquetSettings(steps=8, method="magnus4", over="revolution")).floquet_exponent
    assert np.allclose(fl, fr.max_real, atol=1e-9)


def test_doublet_frozen_matrices_repeat_every_pi_over_n():
    n = 5
    ps = doublet_system(SYSTEM, n, 0.3, readings=PAPER, friction=0.4)
    short = frozen_eigenvalues(ps, 16)
    full = frozen_eigenvalues(ps, 16 * 2 * n, over="revolution")
    assert short.angle_deg[-1] < 180.0 / n
    assert full.max_real == pytest.approx(short.max_real, rel=1e-10)
    assert full.mean_real == pytest.approx(short.mean_real, rel=1e-10)
    assert np.allclose(full.max_real_vs_angle[: 16], short.max_real_vs_angle, rtol=1e-10)


def test_batched_equals_pointwise_and_shapes():
    sp = np.array([0.0, 0.5, 1.0])
    mu = np.array([[0.1], [0.6]])
    ps = doublet_system(SYSTEM, 4, sp, readings=DERIVED, friction=mu)
    fr = frozen_eigenvalues(ps, 12)
    assert fr.eigenvalues.shape == (2, 3, 12, 4)
    assert fr.max_real.shape == fr.damping_ratio.shape == fr.unstable_any.shape == (2, 3)
    one = frozen_eigenvalues(doublet_system(SYSTEM, 4, 0.5, readings=DERIVED, friction=0.6), 12)
    assert fr.max_real[1, 1] == pytest.approx(float(one.max_real), rel=1e-12)
    lam = fr.worst_eigenvalue
    assert np.allclose(lam.real, fr.max_real)
    assert np.all(fr.mean_real <= fr.max_real + 1e-12)


def test_conservative_point_is_not_a_cea_alarm():
    """mu = 0: frozen eigenvalues lie on the imaginary axis up to round-off."""
    for rd in (PAPER, DERIVED):
        fr = frozen_eigenvalues(doublet_system(SYSTEM, 6, 0.4, readings=rd, friction=0.0), 32)
        assert abs(float(fr.max_real)) < 1e-6
        assert not fr.unstable_any and not fr.unstable_mean


def test_isotropic_contact_cea_equals_floquet():
    """At theta_c = 45 deg, sin(n theta_c) = 0 for n = 4: the doublet is time invariant, CEA is exact."""
    iso = SYSTEM.with_contact(angle=math.radians(45.0))
    m = cea_floquet_map(iso, 4, ("split", [0.0, 0.4, 0.9]), ("friction", [0.1, 0.5, 0.9]), readings=DERIVED,
                        settings=FAST, n_angles=8)
    assert np.allclose(m.cea_max_real, m.floquet_exponent, rtol=1e-6, atol=1e-4)
    assert np.allclose(m.cea_mean_real, m.cea_max_real, rtol=1e-9, atol=1e-7)
    assert set(np.unique(m.agreement)) <= {0, 1}


def test_cea_floquet_map_categories():
    sp, mu = np.linspace(0.0, 1.0, 5), np.linspace(0.0, 0.3, 4)
    m = cea_floquet_map(SYSTEM, 4, ("split", sp), ("friction", mu), readings=PAPER, settings=FAST, n_angles=16)
    ref = stability_map(SYSTEM, 4, ("split", sp), ("friction", mu), readings=PAPER, settings=FAST)
    assert np.array_equal(m.floquet_exponent, ref.exponent)
    assert np.array_equal(m.threshold, ref.threshold)
    ps = doublet_system(SYSTEM, 4, sp[None, :], readings=PAPER, friction=mu[:, None])
    fr = frozen_eigenvalues(ps, 16)
    assert np.allclose(m.cea_max_real, fr.max_real) and np.allclose(m.cea_mean_real, fr.mean_real)
    fl, ce = m.floquet_unstable, m.cea_unstable
    expect = np.select([fl & ce, ~fl & ~ce, ce], [1, 0, 2], 3)
    assert np.array_equal(m.agreement, expect)
    assert sum(m.fractions().values()) == pytest.approx(1.0)
    assert tuple(m.fractions()) == AGREEMENT
    # the frozen CEA alarms where Floquet clears somewhere on this grid (the headline effect)
    assert np.any(m.agreement == 2)
    ds = m.to_xarray()
    assert ds["agreement"].shape == (4, 5) and ds.attrs["nodal_diameters"] == 4


def test_angle_axis_map_matches_pointwise():
    m = cea_floquet_map(SYSTEM, 5, ("split", [0.2, 0.6]), ("angle", [30.0, 50.0]), readings=DERIVED,
                        settings=FAST, n_angles=8)
    ps = doublet_system(SYSTEM.with_contact(angle=math.radians(50.0)), 5, 0.6, readings=DERIVED)
    assert m.cea_max_real[1, 1] == pytest.approx(float(frozen_eigenvalues(ps, 8).max_real), rel=1e-12)


def test_bad_arguments_raise_parameter_error():
    ps = doublet_system(SYSTEM, 4, 0.3)
    with pytest.raises(ParameterError, match="n_angles"):
        frozen_eigenvalues(ps, 0)
    with pytest.raises(ParameterError, match="over"):
        frozen_eigenvalues(ps, 4, over="half")
    with pytest.raises(ParameterError, match="system"):
        frozen_eigenvalues("not a system", 4)
    with pytest.raises(ParameterError, match="n_angles"):
        cea_floquet_map(SYSTEM, 4, ("split", [0.1]), ("friction", [0.5]), n_angles=-1)
    with pytest.raises(ParameterError):
        cea_floquet_map(SYSTEM, 4, ("split", [0.1]), ("split", [0.5]))


def test_example_headline():
    """examples/cea_vs_floquet.py: n = 4, paper readings, 15 x 15 grid: CEA alarms where Floquet clears on 14 %."""
    import runpy
    from pathlib import Path

    ns = runpy.run_path(str(Path(__file__).resolve().parents[1] / "examples" / "cea_vs_floquet.py"))
    assert ns["HEADLINE"] == pytest.approx(32 / 225, abs=1e-12)
    assert all(f["Floquet unstable, CEA stable"] == 0.0 for f in ns["FRACTIONS"].values())


@pytest.mark.parametrize("readings", [PAPER, DERIVED], ids=["paper", "derived"])
@pytest.mark.parametrize("n", [4, 5])
def test_zero_split_floquet_is_cea_of_the_rotating_frame(readings, n):
    r"""At eps = 0 the doublet is a constant system seen in a basis rotating at n Omega.

    With :math:`q = Q(t)p`, :math:`Q` the rotation by :math:`-n\Omega t`, the system becomes
    :math:`\ddot p + (C_0 + 2wJ)\dot p + (K_0 - w^2 I + wC_0J)p = 0`, :math:`w = -n\Omega`:
    its eigenvalues' real parts are the Floquet exponents, while the frozen CEA (all angles
    equivalent at zero split) misses the :math:`2wJ` coupling.
    """
    ps = doublet_system(SYSTEM, n, 0.0, readings=readings, friction=0.2).with_(form="exact")  # the exact first-order form
    fl = float(floquet_analysis(ps, FloquetSettings(steps=5760, method="magnus4", over="minimal")).floquet_exponent)
    K0, C0 = ps.K(np.zeros(1))[0], ps.C(np.zeros(1))[0]
    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    w = -n * SYSTEM.operation.speed
    rot = constant_system(K0 - w * w * np.eye(2) + w * C0 @ J, C0 + 2 * w * J, ps.period)
    assert float(frozen_eigenvalues(rot, 1).max_real) == pytest.approx(fl, abs=1e-6)
    cea = frozen_eigenvalues(ps, 16)
    assert np.ptp(cea.max_real_vs_angle) < 1e-8 * abs(float(cea.max_real))  # all angles alike
    assert abs(float(cea.max_real) - fl) > 1.0  # ... and CEA is off by more than 1 1/s
