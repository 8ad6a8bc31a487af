"""Property-based tests (hypothesis): file round trips and fuzzing, FE symmetry invariants,
the analytic doublet model's invariants, and the periodic-system hand-over type.

The FE properties use a coarse mesh (``MeshSettings(size=0.03, boundary_size=0.006)``,
about 1700 triangles, 2.5 s per solve) and very few examples; what each one
may and may not assert is explained beside it.  The invariants are listed in
``docs/validation.md``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from decimal import Decimal
from functools import lru_cache

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

from discsqueal.floquet import FloquetSettings
from discsqueal.errors import DiscsquealError, ParameterError
from discsqueal.parameters import EDGE_CONDITIONS, AnnularDisc, Material, seo_kang_2025, seo_kang_disc

from discsqueal.files.disc import dumps_disc, loads_disc, parse_disc as _parse, reads_disc
from discsqueal.files.toml import decode as _decode
from discsqueal.meshes.geometry import BoltHolePattern, DiscGeometry, Hole, PointMass, ThicknessHarmonic
from discsqueal.meshes.gmsh_mesh import MeshSettings

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
FE = settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
COARSE = MeshSettings(size=0.03, boundary_size=0.006)

# =========================================================== disc-file round trip
finite = dict(allow_nan=False, allow_infinity=False)


def _try_add(geometry: DiscGeometry, **changes) -> DiscGeometry:
    """``geometry`` with ``changes`` if still valid, else unchanged (keeps the strategy free of rejections)."""
    try:
        return geometry.with_(**changes)
    except ParameterError:
        return geometry


@st.composite
def geometries(draw) -> DiscGeometry:
    a = draw(st.floats(0.01, 0.06, **finite))
    b = draw(st.floats(a + 0.08, 0.3, **finite))
    h = draw(st.floats(0.002, 0.05, **finite))
    mat = Material(youngs_modulus=draw(st.floats(1e9, 3e11, **finite)), density=draw(st.floats(1e3, 2e4, **finite)),
                   poisson_ratio=draw(st.floats(-0.9, 0.49, **finite)), name=draw(st.text(max_size=12)))
    disc = AnnularDisc(inner_radius=a, outer_radius=b, thickness=h, material=mat,
                       inner_edge=draw(st.sampled_from(EDGE_CONDITIONS)), outer_edge=draw(st.sampled_from(EDGE_CONDITIONS)))
    g = DiscGeometry(disc=disc, name=draw(st.text(max_size=20)))
    for _ in range(draw(st.integers(0, 2))):
        count = draw(st.integers(1, 12))
        R = draw(st.floats(0.5e-3, 8e-3, **finite))
        rp = draw(st.floats(a + R + 0.6e-3, b - R - 0.6e-3, **finite))
        dev = draw(st.booleans())
        pos = tuple((draw(st.floats(-1e-4, 1e-4, **finite)), draw(st.floats(-1e-3, 1e-3, **finite))) for _ in range(count)) if dev else ()
        rad = tuple(draw(st.floats(-1e-4, 1e-4, **finite)) for _ in range(count)) if dev else ()
        bp = BoltHolePattern(count=count, hole_radius=R, pitch_radius=rp, offset=draw(st.floats(-7, 7, **finite)),
                             position_deviations=pos, radius_deviations=rad)
        g = _try_add(g, bolt_patterns=g.bolt_patterns + (bp,))
    for _ in range(draw(st.integers(0, 3))):
        hole = Hole.polar(draw(st.floats(a, b, **finite)), draw(st.floats(-4, 4, **finite)), draw(st.floats(1e-4, 0.02, **finite)))
        g = _try_add(g, holes=g.holes + (hole,))
    for _ in range(draw(st.integers(0, 3))):
        pm = PointMass(x=draw(st.floats(-b, b, **finite)), y=draw(st.floats(-b, b, **finite)), mass=draw(st.floats(1e-6, 1.0, **finite)))
        g = _try_add(g, point_masses=g.point_masses + (pm,))
    for _ in range(draw(st.integers(0, 3))):
        th = ThicknessHarmonic(order=draw(st.integers(1, 40)), amplitude=draw(st.floats(-0.16, 0.16, **finite)),
                               phase=draw(st.floats(-7, 7, **finite)))
        g = _try_add(g, thickness_harmonics=g.thickness_harmonics + (th,))
    return g


@st.composite
def mesh_settings(draw) -> MeshSettings:
    size = draw(st.floats(1e-3, 0.05, **finite))
    bnd = lambda: draw(st.floats(1e-4, size, **finite))  # noqa: E731
    opt = lambda: draw(st.one_of(st.none(), st.floats(1e-4, size, **finite)))  # noqa: E731
    return MeshSettings(size=size, boundary_size=bnd(), inner_boundary_size=opt(), outer_boundary_size=opt(),
                        hole_boundary_size=opt(), grading=draw(st.floats(0.01, 2.0, **finite)),
                        sector_symmetric=draw(st.booleans()), axisymmetric_sectors=draw(st.integers(1, 720)),
                        order=draw(st.integers(1, 2)))


@FAST
@given(geometries())
def test_disc_file_round_trip_is_exact(g):
    text = dumps_disc(g)
    back = _plausible(loads_disc, text)
    assert back == g
    assert dumps_disc(back) == text  # and the text is a fixed point


#: Refusals of physically implausible discs (issue 14): masses above the disc's, harmonics the mesh cannot resolve
IMPLAUSIBLE = ("times the disc's", "is not resolved by the mesh")


def _plausible(read, text: str):  # noqa: ANN001, ANN202
    """``read(text)``; a generated disc the plausibility checks refuse is discarded (not a round-trip case)."""
    from discsqueal.errors import FileFormatError

    try:
        return read(text)
    except FileFormatError as exc:
        assume(not any(m in str(exc) for m in IMPLAUSIBLE))
        raise


def _reads_plausible(text: str):  # noqa: ANN202 - a DiscFile
    """``reads_disc(text)`` through :func:`_plausible`."""
    return _plausible(reads_disc, text)


@FAST
@given(geometries(), mesh_settings())
def test_disc_file_round_trip_with_mesh_settings(g, ms):
    df = _reads_plausible(dumps_disc(g, ms))
    assert df.geometry == g and df.mesh == ms


@FAST
@given(geometries(), st.sampled_from([None, "kirchhoff", "mindlin"]))
def test_disc_file_round_trip_with_plate_theory(g, theory):
    text = dumps_disc(g, None, theory)
    df = _reads_plausible(text)
    assert df.geometry == g and df.plate_theory == theory
    assert dumps_disc(df.geometry, df.mesh, df.plate_theory) == text


# ------------------------------------------------------------------- fuzzing
TEMPLATE_DISC = dumps_disc(DiscGeometry(
    disc=seo_kang_disc(), bolt_patterns=(BoltHolePattern(5, 0.006, 0.045, 0.1, ((1e-4, 0.0),) * 5, (0.0,) * 5),),
    holes=(Hole.polar(0.11, 0.4, 0.005),), point_masses=(PointMass.polar(0.14, 1.0, 0.02),),
    thickness_harmonics=(ThicknessHarmonic(2, 0.001, 0.5),)), COARSE)
TEMPLATE_CONDITIONS = """
[contact]
inner_radius_mm = 90
outer_radius_mm = 150
angle_deg = 40
center_deg = 0
stiffness_N_per_m3 = 0.35e11
pre_stress_Pa = 8e5
friction = 0.5

[operation]
speed_rad_s = 3

[analysis]
band_hz = [4000, 15000]
readings = "derived"
steps = 720
method = "piecewise"
critical_friction = true
friction_max = 1.0
n_mode = true
element = "argyris"
"""

scalars = st.one_of(
    st.text(max_size=8), st.booleans(), st.integers(-(2**70), 2**70), st.integers(-3, 3),
    # what tomllib can hand over: quiet NaN only (``nan`` in a file), never a signalling one
    st.decimals(allow_nan=True, allow_infinity=True).filter(lambda d: not d.is_snan()),
    st.sampled_from([Decimal("1e400"), Decimal("-0"), Decimal("1e-400"), Decimal("nan")]),
)
#: Key names without line breaks (a quoted TOML key may hold one; the CLI folds it into its one line).
keys = st.text(max_size=6).filter(lambda k: "\n" not in k and "\r" not in k)
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(keys, inner, max_size=3)), max_leaves=8)


def _mutate(draw, doc: dict) -> dict:
    """A copy of ``doc`` with a few values (or whole sections) replaced by random TOML-like values."""
    doc = {k: (dict(v) if isinstance(v, dict) else [dict(x) if isinstance(x, dict) else x for x in v] if isinstance(v, list) else v)
           for k, v in doc.items()}
    for _ in range(draw(st.integers(1, 3))):
        section = draw(st.sampled_from(sorted(doc) + ["extra"]))
        t = doc.get(section)
        if isinstance(t, list) and t and draw(st.booleans()):
            t = draw(st.sampled_from(t))
        if not isinstance(t, dict) or draw(st.integers(0, 5)) == 0:
            doc[section] = draw(values)
            continue
        key = draw(st.sampled_from(sorted(t) + ["unknown_key"]))
        if draw(st.integers(0, 4)) == 0:
            t.pop(key, None)
        else:
            t[key] = draw(values)
    return doc


@FAST
@given(st.text(max_size=200))
def test_garbage_text_raises_only_discsqueal_errors(text):
    from discsqueal.files.conditions import parse_conditions

    with pytest.raises(DiscsquealError):
        loads_disc(text)
    try:
        parse_conditions(_decode(text, "<fuzz>"), "<fuzz>")
    except DiscsquealError:
        pass


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_wrong_values_in_disc_files_raise_only_discsqueal_errors(data):
    doc = _mutate(data.draw, _decode(TEMPLATE_DISC, "<t>"))
    try:
        _parse(doc, "<fuzz>")
    except DiscsquealError as e:
        assert "\n" not in str(e)


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_wrong_values_in_conditions_raise_only_discsqueal_errors(data):
    from discsqueal.files.conditions import parse_conditions

    doc = _mutate(data.draw, _decode(TEMPLATE_CONDITIONS, "<t>"))
    try:
        parse_conditions(doc, "<fuzz>")
    except DiscsquealError as e:
        assert "\n" not in str(e)


# ============================================================= FE invariants
def _rotate_geometry(g: DiscGeometry, beta: float) -> DiscGeometry:
    """Every feature of ``g`` rotated by ``beta`` rad about the disc centre."""
    c, s = math.cos(beta), math.sin(beta)
    return g.with_(
        bolt_patterns=tuple(bp.with_(offset=bp.offset + beta) for bp in g.bolt_patterns),
        holes=tuple(h.with_(x=c * h.x - s * h.y, y=s * h.x + c * h.y) for h in g.holes),
        point_masses=tuple(p.with_(x=c * p.x - s * p.y, y=s * p.x + c * p.y) for p in g.point_masses),
        thickness_harmonics=tuple(t.with_(phase=t.phase + beta) for t in g.thickness_harmonics),
    )


def _mirror_geometry(g: DiscGeometry) -> DiscGeometry:
    """``g`` reflected y -> -y (theta -> -theta)."""
    return g.with_(
        bolt_patterns=tuple(bp.with_(offset=-bp.offset, position_deviations=tuple((dr, -dt) for dr, dt in bp.position_deviations))
                            for bp in g.bolt_patterns),
        holes=tuple(h.with_(y=-h.y) for h in g.holes),
        point_masses=tuple(p.with_(y=-p.y) for p in g.point_masses),
        thickness_harmonics=tuple(t.with_(phase=-t.phase) for t in g.thickness_harmonics),
    )


def _transformed_mesh(dm, geometry, matrix: np.ndarray, shift=(0.0, 0.0)):
    """The DiscMesh ``dm`` with coordinates ``matrix @ p + shift``, for ``geometry``.

    A reflection (det < 0) reverses the triangles' orientation: their vertex
    order is swapped back and the boundaries are classified again.
    """
    from skfem import MeshTri

    from discsqueal.meshes.gmsh_mesh import DiscMesh, classify_boundaries

    p = matrix @ dm.mesh.p + np.asarray(shift, float)[:, None]
    if np.linalg.det(matrix) > 0:
        mesh = MeshTri(np.ascontiguousarray(p), dm.mesh.t).with_boundaries(dm.mesh.boundaries)
    else:
        mesh = MeshTri(np.ascontiguousarray(p), np.ascontiguousarray(dm.mesh.t[[0, 2, 1]]))
        mesh = mesh.with_boundaries(classify_boundaries(mesh, geometry))
    return DiscMesh(mesh=mesh, geometry=geometry, settings=dm.settings, sectors=dm.sectors)


def _modes(dm, n_modes: int = 12):
    from discsqueal.fem.eigen import solve_modes
    from discsqueal.fem.identify import identify_modes

    fm = solve_modes(dm, n_modes=n_modes)
    return fm, identify_modes(fm)


#: Split (%) below which two solves may differ by round-off only: a degenerate pair
#: of the coarse mesh splits by about 1e-8 %.
SPLIT_FLOOR = 1e-6


def _assert_same_spectrum(fa, ta, fb, tb, *, rtol: float = 1e-6, split_rtol: float = 1e-3) -> None:
    np.testing.assert_allclose(fb.frequency_hz, fa.frequency_hz, rtol=rtol)
    da = {(d.n, d.m): d.split_percent for d in ta.doublets}
    db = {(d.n, d.m): d.split_percent for d in tb.doublets}
    assert da.keys() == db.keys()
    for k in da:
        assert abs(da[k] - db[k]) <= split_rtol * max(da[k], db[k]) + SPLIT_FLOOR, (k, da[k], db[k])


def _imperfect_disc(count: int, offset: float, pm_theta: float, order: int, phase: float) -> DiscGeometry:
    return DiscGeometry(
        disc=seo_kang_disc(),
        bolt_patterns=(BoltHolePattern(count=count, hole_radius=0.006, pitch_radius=0.045, offset=offset),),
        point_masses=(PointMass.polar(0.12, pm_theta, 0.05),),
        thickness_harmonics=(ThicknessHarmonic(order=order, amplitude=0.01, phase=phase),),
    )


@FE
@given(count=st.integers(3, 8), k=st.integers(1, 7), offset=st.floats(-1, 1), pm_theta=st.floats(-3, 3),
       order=st.integers(1, 4), phase=st.floats(-3, 3))
@example(count=5, k=2, offset=0.0, pm_theta=1.1, order=2, phase=0.4)  # congruent meshes (checked below)
def test_rotation_by_a_pattern_angle_through_gmsh(count, k, offset, pm_theta, order, phase):
    """Rotating every feature by 2 pi k / N (N the bolt count) through the whole chain.

    A rotation by a multiple of the pattern angle maps the hole set onto itself,
    so :func:`mesh_disc` meshes the same sector, and the point mass and the
    thickness variation move onto a rotated copy of it: the discrete problems are
    congruent and the spectrum agrees to round-off.  gmsh, however, is not
    bitwise stable: the rotated hole centres and the sector start angle differ in
    the last bit, and for some patterns (N = 6, k = 2; N = 8, k = 3) gmsh then
    returns a different triangulation (1044 against 1038 nodes).  The two
    discretisations agree to the discretisation error only (measured up to
    1.1e-5 relative, N = 8, k = 1: the 50 g point mass falls at another place in
    its element), so: round-off agreement when the meshes are
    congruent (as for the explicit example), 1e-4 on frequencies and 1e-2 on
    splits otherwise.  Exact invariance under any angle is the next test.
    """
    from scipy.spatial import cKDTree

    from discsqueal.meshes.gmsh_mesh import mesh_disc

    assume(k < count)
    g = _imperfect_disc(count, offset, pm_theta, order, phase)
    beta = 2 * math.pi * k / count
    ma, mb = mesh_disc(g, COARSE), mesh_disc(_rotate_geometry(g, beta), COARSE)
    congruent = ma.n_nodes == mb.n_nodes and cKDTree(ma.mesh.p.T).query(mb.mesh.p.T)[0].max() < 1e-12
    if (count, k, offset) == (5, 2, 0.0):
        assert congruent  # the explicit example keeps the round-off branch exercised
    fa, ta = _modes(ma)
    fb, tb = _modes(mb)
    if congruent:
        _assert_same_spectrum(fa, ta, fb, tb, rtol=1e-9)
    else:
        _assert_same_spectrum(fa, ta, fb, tb, rtol=1e-4, split_rtol=1e-2)


@lru_cache(maxsize=None)
def _base_mesh():
    """An unstructured mesh (the extra hole breaks the 5-fold symmetry) of a disc with every kind of imperfection."""
    from discsqueal.meshes.gmsh_mesh import mesh_disc

    g = _imperfect_disc(5, 0.1, 0.7, 3, 0.3).with_(holes=(Hole.polar(0.11, 0.4, 0.005),))
    return mesh_disc(g, COARSE)


@lru_cache(maxsize=None)
def _base_modes():
    return _modes(_base_mesh())


@settings(FE, max_examples=2)
@given(beta=st.floats(-math.pi, math.pi, allow_nan=False))
def test_rotation_of_mesh_and_geometry_leaves_frequencies_and_splits(beta):
    """Any rotation of the mesh coordinates together with every geometric feature:
    the element, the thickness function (evaluated at the rotated quadrature
    points), the point masses and the edge conditions all rotate along, so the
    spectrum is unchanged to round-off."""
    dm = _base_mesh()
    c, s = math.cos(beta), math.sin(beta)
    rot = _transformed_mesh(dm, _rotate_geometry(dm.geometry, beta), np.array([[c, -s], [s, c]]))
    fa, ta = _base_modes()
    fb, tb = _modes(rot)
    _assert_same_spectrum(fa, ta, fb, tb, rtol=1e-9)
    # the doublet orientations rotate with the disc: psi -> psi + beta (mod 180/n)
    for da, db in zip(ta.doublets, tb.doublets):
        if da.split_percent > 1e-3:
            period = 180.0 / da.n
            d = (db.orientation_deg - da.orientation_deg - math.degrees(beta)) % period
            assert min(d, period - d) < 1e-3 * period, (da.n, da.orientation_deg, db.orientation_deg)


@settings(max_examples=2, deadline=None)
@given(shift=st.tuples(st.floats(-2, 2), st.floats(-2, 2)))
def test_plate_element_is_shift_invariant(shift):
    """Translating the mesh leaves the assembled K, M eigenvalues unchanged.

    Only for a uniform-thickness disc without point masses: ``assemble_plate``
    evaluates ``geometry.thickness(x, y)`` and the point masses at absolute
    coordinates (theta = atan2(y, x) about the disc centre), so a translated
    mesh of a disc with a thickness variation or point masses is a different
    plate.  Holes and edge conditions go with the mesh and stay.
    """
    import scipy.sparse.linalg as sla

    from discsqueal.fem.plate import assemble_plate

    dm = _base_mesh()
    g = dm.geometry.with_(point_masses=(), thickness_harmonics=())
    dm = replace(dm, geometry=g)
    moved = _transformed_mesh(dm, g, np.eye(2), shift)

    def eig(d):
        K, M = assemble_plate(d).reduced()
        return np.sort(sla.eigsh(K.tocsc(), k=8, M=M.tocsc(), sigma=0.0, which="LM", return_eigenvectors=False))

    np.testing.assert_allclose(eig(moved), _plain_eigenvalues(), rtol=1e-8)


@lru_cache(maxsize=None)
def _plain_eigenvalues():
    import scipy.sparse.linalg as sla

    from discsqueal.fem.plate import assemble_plate

    dm = _base_mesh()
    dm = replace(dm, geometry=dm.geometry.with_(point_masses=(), thickness_harmonics=()))
    K, M = assemble_plate(dm).reduced()
    return np.sort(sla.eigsh(K.tocsc(), k=8, M=M.tocsc(), sigma=0.0, which="LM", return_eigenvectors=False))


def test_mirror_image_disc():
    """Reflecting the disc (y -> -y, mesh and every feature).

    Guaranteed: the reflected plate has the same frequencies and splits, and
    each doublet orientation is reflected (psi -> -psi mod 180/n).

    Not guaranteed: the Floquet exponents of the mirrored disc under the mirrored
    contact *rotating the same way*.  The mirror image of the rotating disc
    rotates the other way, and ``Operation`` has no negative speed, so the
    physically equivalent system (mirror + reversed rotation) cannot be posed.
    For a doublet of two pure cos/sin(n theta) shapes the mirror is a rotation
    (by -2 psi) and a sign change of one coordinate, and a rotation is a time
    shift, so the exponents would agree; FE doublets of an imperfect disc carry
    other angular harmonics, and the exponents then differ at second order in
    the imperfection (measured: n = 4, mu = 0.5: 35.30 vs 35.57 1/s).  What does
    hold: the sum of all exponents (Liouville), which is the mean trace of the
    damping over a revolution and sees the contact only through rotation
    averages, and conservativeness at mu = 0.
    """
    from discsqueal.floquet import floquet_analysis
    from discsqueal.floquet.spectrum import floquet_spectrum
    from discsqueal.reduced.fe_projection import fe_reduced_model
    from discsqueal.reduced.model import periodic_system
    from discsqueal.reduced.readings import DERIVED

    dm = _base_mesh()
    mir = _transformed_mesh(dm, _mirror_geometry(dm.geometry), np.diag([1.0, -1.0]))
    fa, ta = _base_modes()
    fb, tb = _modes(mir)
    _assert_same_spectrum(fa, ta, fb, tb, rtol=1e-9)
    for da, db in zip(ta.doublets, tb.doublets):
        period = 180.0 / da.n
        d = (da.orientation_deg + db.orientation_deg) % period
        assert min(d, period - d) < 1e-3 * period, (da.n, da.orientation_deg, db.orientation_deg)

    system = seo_kang_2025()
    sums = []
    for fm, tab, centre in ((fa, ta, 0.25), (fb, tb, -0.25)):
        d = tab.doublet(4)
        model = fe_reduced_model(fm, [d.low, d.high], system.with_contact(center=centre), max_order=16, doublet_n=4)
        ps = periodic_system(model, readings=DERIVED)
        spec = floquet_spectrum(ps, FloquetSettings(steps=720))
        sums.append(float(np.sum(spec.exponents)))
        # Liouville within the spectrum's own round-off bounds (1.4e-3 1/s on the damped pair, 2.5e-11 on the
        # growing one): the sum met 1e-9 relative (6e-10) on one draw of round-off and 1.7e-9 on the next
        assert abs(sums[-1] - float(ps.mean_trace())) <= float(np.sum(spec.error))
        res0 = floquet_analysis(periodic_system(model, readings=DERIVED, friction=0.0), FloquetSettings(steps=720, over="minimal"))
        assert abs(float(res0.floquet_exponent)) < 1e-9 * float(np.mean(model.omegas))
    assert math.isclose(sums[0], sums[1], rel_tol=1e-6)


def test_split_tends_to_zero_with_the_point_mass():
    """A point mass on a hole-free disc (36-fold sector mesh, so every doublet with
    n <= 17 is degenerate to round-off): the splits of n = 1..4 fall strictly as
    the mass falls, by the mass ratio to first order, and reach the numerical
    floor at zero mass."""
    from discsqueal.meshes.gmsh_mesh import mesh_disc

    plain = DiscGeometry(disc=seo_kang_disc())
    dm0 = mesh_disc(plain, COARSE)  # point masses do not shape the mesh: one mesh for all
    masses = [0.02, 0.002, 0.0002, 0.0]
    splits = []
    for m in masses:
        g = plain.with_(point_masses=(PointMass.polar(0.14, 0.3, m),)) if m else plain
        _, tab = _modes(replace(dm0, geometry=g), n_modes=9)
        splits.append({d.n: d.split_percent for d in tab.doublets if d.m == 0})
    for n in (1, 2, 3, 4):
        s = [sp[n] for sp in splits]
        assert s[0] > s[1] > s[2] > s[3], (n, s)
        assert s[3] < SPLIT_FLOOR, (n, s)
        assert 0.08 < s[2] / s[1] < 0.12 and 0.08 < s[1] / s[0] < 0.125, (n, s)  # first order in the mass


# ============================================================ analytic doublet
@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 7), split=st.floats(0.0, 1.0), mu=st.floats(0.0, 1.0), centre=st.floats(-math.pi, math.pi),
       readings=st.sampled_from(["derived", "paper"]))
def test_contact_centre_rotation_is_a_time_shift(n, split, mu, centre, readings):
    """Moving the pad round the disc shifts K(t), C(t) in time only: same multipliers."""
    from discsqueal.floquet import floquet_analysis
    from discsqueal.reduced.doublet import doublet_system
    from discsqueal.reduced.readings import READINGS_PRESETS

    rd = READINGS_PRESETS[readings]
    base = seo_kang_2025()
    x = [float(floquet_analysis(doublet_system(s, n, split, readings=rd, friction=mu), FloquetSettings(steps=720, over="minimal")).floquet_exponent) for s in (base, base.with_contact(center=centre))]
    omega = float(doublet_system(base, n, 0.0).reference_frequency)
    assert abs(x[1] - x[0]) <= 1e-9 * omega


@settings(max_examples=25, deadline=None)
@given(n=st.integers(1, 7), split=st.floats(0.0, 2.0), kc=st.floats(0.0, 1e11), po=st.floats(0.0, 2e6),
       readings=st.sampled_from(["derived", "paper"]))
# k = 720 piecewise steps put a spurious parametric resonance of the (symplectic) step map here: +1.5e-4 1/s
# at k = 720, +1.0e-2 at 2880, 5e-14 at 11520, Hill 3e-12; its estimate says so (inf: unresolved)
@example(n=1, split=1.28125, kc=35681447988.0, po=0.0, readings="paper")
def test_frictionless_doublet_is_conservative(n, split, kc, po, readings):
    """mu = 0: only the (symmetric) contact stiffness remains, no damping and no
    follower force, so the system is Hamiltonian and its multipliers lie on the
    unit circle: the converged (Hill) exponent is zero to round-off or within its
    error, and the paper's k = 720 stepping is either as close to zero or says it
    is not resolved (never a confident instability)."""
    from discsqueal.floquet import floquet_analysis
    from discsqueal.reduced.doublet import doublet_system
    from discsqueal.reduced.readings import READINGS_PRESETS

    rd = READINGS_PRESETS[readings]
    ps = doublet_system(seo_kang_2025(), n, split, readings=rd, friction=0.0, stiffness=kc, pre_stress=po)
    tol = 1e-9 * float(ps.reference_frequency)
    hill = floquet_analysis(ps, FloquetSettings(method="hill"), error_estimate=True)
    assert abs(float(hill.floquet_exponent)) < max(tol, float(hill.error_estimate))
    res = floquet_analysis(ps, FloquetSettings(steps=720, over="minimal"), error_estimate=True)
    e, err = float(res.floquet_exponent), float(res.error_estimate)
    assert abs(e) < tol or not abs(e) > err, (e, err)


@settings(max_examples=15, deadline=None)
@given(n=st.integers(1, 7), split=st.floats(0.0, 1.0), mu=st.lists(st.floats(0.0, 1.0), min_size=3, max_size=3, unique=True),
       readings=st.sampled_from(["derived", "paper"]))
def test_mean_exponent_falls_linearly_with_friction(n, split, mu, readings):
    """Liouville: the sum of all 2m Floquet exponents is the mean trace of A(t),
    -tr C_0 = -(mu p_o c_D / Omega) tr D_0 (tr W1 = 0): the average damping
    grows linearly with mu, so the mean exponent falls strictly and linearly.
    (The least stable exponent need not be monotone: that is the squeal.)"""
    from discsqueal.floquet.spectrum import floquet_spectrum
    from discsqueal.reduced.doublet import doublet_system
    from discsqueal.reduced.readings import READINGS_PRESETS

    rd = READINGS_PRESETS[readings]
    mu = sorted(mu)
    assume(mu[1] - mu[0] > 1e-3 and mu[2] - mu[1] > 1e-3)
    sums = []
    for m in mu:
        ps = doublet_system(seo_kang_2025(), n, split, readings=rd, friction=m)
        total = float(np.sum(floquet_spectrum(ps, FloquetSettings(steps=720)).exponents))
        assert math.isclose(total, float(ps.mean_trace()), rel_tol=1e-8, abs_tol=1e-9)
        sums.append(total)
    assert sums[0] > sums[1] > sums[2]
    slope = (sums[1] - sums[0]) / (mu[1] - mu[0])
    assert math.isclose(sums[2], sums[0] + slope * (mu[2] - mu[0]), rel_tol=1e-8, abs_tol=1e-8)


# ============================================================ periodic systems
@st.composite
def periodic_systems(draw):
    from discsqueal.reduced.periodic import PeriodicSystem

    m = draw(st.integers(1, 3))
    p = draw(st.integers(1, 6))
    base = draw(st.lists(st.integers(1, 6), min_size=1, max_size=4, unique=True))
    harmonics = np.array([0] + [p * h for h in base])
    H = harmonics.size
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    arr = lambda: rng.standard_normal((H, m, m))  # noqa: E731
    ps = PeriodicSystem(period=draw(st.floats(0.1, 10.0)), harmonics=harmonics, K_cos=arr(), K_sin=arr(),
                        C_cos=arr(), C_sin=arr())
    return ps, p * math.gcd(*base)


@FAST
@given(periodic_systems(), st.lists(st.floats(-20, 20), min_size=1, max_size=5))
def test_minimal_period_describes_the_same_system(sys_p, times):
    ps, divisor = sys_p
    mini = ps.with_minimal_period()
    assert ps.period_divisor() == divisor
    assert math.isclose(mini.period, ps.period / divisor, rel_tol=1e-15)
    t = np.array(times)
    scale = max(1.0, float(np.max(np.abs(ps.K_cos))))
    np.testing.assert_allclose(mini.K(t), ps.K(t), atol=1e-10 * scale * ps.harmonics.size)
    np.testing.assert_allclose(mini.C(t), ps.C(t), atol=1e-10 * scale * ps.harmonics.size)
    # and it is periodic with the shorter period
    np.testing.assert_allclose(ps.K(t + mini.period), ps.K(t), atol=1e-9 * scale * ps.harmonics.size)


@FAST
@given(N=st.integers(0, 20).map(lambda k: 2 * k + 1), m=st.integers(1, 3), T=st.floats(0.1, 10.0),
       seed=st.integers(0, 2**32 - 1))
def test_fourier_from_samples_interpolates_odd_sample_counts(N, m, T, seed):
    from discsqueal.reduced.periodic import PeriodicSystem, fourier_from_samples

    samples = np.random.default_rng(seed).standard_normal((N, m, m))
    h, cos, sin = fourier_from_samples(samples)
    ps = PeriodicSystem(period=T, harmonics=h, K_cos=cos, K_sin=sin, C_cos=np.zeros_like(cos), C_sin=np.zeros_like(sin))
    np.testing.assert_allclose(ps.K(np.arange(N) * T / N), samples, atol=1e-12 * N)
