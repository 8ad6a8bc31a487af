"""gmsh meshing of disc geometries and meshio I/O (coarse meshes, fast)."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial import cKDTree

from discsqueal.errors import DiscsquealError, FileFormatError, OptionalDependencyError, ParameterError
from discsqueal.meshes import (
    BoltHolePattern,
    DiscGeometry,
    DiscMesh,
    Hole,
    MeshSettings,
    PointMass,
    ThicknessHarmonic,
    load_mesh,
    mesh_disc,
    mesh_symmetry,
    save_mesh,
)
from discsqueal.meshes.gmsh_mesh import snap_factor
from discsqueal.parameters import seo_kang_disc

COARSE = MeshSettings(size=0.02, boundary_size=0.004)


@pytest.fixture(scope="module")
def plain():
    return DiscGeometry(seo_kang_disc(), name="plain")


@pytest.fixture(scope="module")
def five():
    return DiscGeometry(seo_kang_disc(), bolt_patterns=(BoltHolePattern(5, 0.006, 0.045),), name="five")


@pytest.fixture(scope="module")
def ring():
    # 8 holes straddling the x axis (offset 0): the sector cut must move to pi/8
    return DiscGeometry(seo_kang_disc(), bolt_patterns=(BoltHolePattern(8, 0.008, 0.115),))


@pytest.fixture(scope="module")
def tolerance():
    return DiscGeometry(
        seo_kang_disc(),
        bolt_patterns=(BoltHolePattern(5, 0.006, 0.045, position_deviations=((1e-4, 0.0),) + ((0.0, 0.0),) * 4),),
        holes=(Hole(0.0, -0.12, 0.005),),
        point_masses=(PointMass(0.14, 0.0, 0.02),),
        thickness_harmonics=(ThicknessHarmonic(2, 0.001),),
    )


@pytest.fixture(scope="module")
def meshes(plain, five, ring, tolerance):
    return {
        "plain": mesh_disc(plain, COARSE),
        "plain_unstructured": mesh_disc(plain, COARSE.with_(sector_symmetric=False)),
        "five": mesh_disc(five, COARSE),
        "five_unstructured": mesh_disc(five, COARSE.with_(sector_symmetric=False)),
        "ring": mesh_disc(ring, COARSE),
        "tolerance": mesh_disc(tolerance, COARSE),
    }


def circles(g):
    out = [("inner", 0.0, 0.0, g.disc.inner_radius), ("outer", 0.0, 0.0, g.disc.outer_radius)]
    return out + [(f"hole_{i}", h.x, h.y, h.radius) for i, h in enumerate(g.all_holes())]


def boundary_nodes(m, name):
    return np.unique(m.mesh.facets[:, m.mesh.boundaries[name]])


# ------------------------------------------------------------------ settings
@pytest.mark.parametrize(
    "kw, name",
    [
        ({"size": 0.0}, "mesh.size"),
        ({"boundary_size": -1e-3}, "mesh.boundary_size"),
        ({"boundary_size": 0.03}, "mesh.boundary_size"),
        ({"inner_boundary_size": 0.0}, "mesh.inner_boundary_size"),
        ({"hole_boundary_size": 0.03}, "mesh.hole_boundary_size"),
        ({"grading": 0.0}, "mesh.grading"),
        ({"order": 3}, "mesh.order"),
        ({"axisymmetric_sectors": 0}, "mesh.axisymmetric_sectors"),
        ({"sector_symmetric": "yes"}, "mesh.sector_symmetric"),
    ],
)
def test_settings_validation(kw, name):
    with pytest.raises(ParameterError, match="^" + name + " "):
        MeshSettings(**kw)


def test_settings_sizes():
    s = MeshSettings(boundary_size=0.002, inner_boundary_size=0.0005)
    assert (s.inner_size, s.outer_size, s.hole_size) == (0.0005, 0.002, 0.002)


# ------------------------------------------------------------------ structure
@pytest.mark.parametrize("key", ["plain", "plain_unstructured", "five", "five_unstructured", "ring", "tolerance"])
def test_named_boundaries_on_their_circles(meshes, key):
    m = meshes[key]
    g = m.geometry
    assert isinstance(m, DiscMesh)
    names = ["inner", "outer", "holes"] + [f"hole_{i}" for i in range(len(g.all_holes()))]
    assert list(m.mesh.boundaries) == names
    for name, xc, yc, r in circles(g):
        nodes = boundary_nodes(m, name)
        assert nodes.size >= 3
        # snapped (mesh.snap = "free"): free circles on the area radius, the clamped hub inscribed
        rs = r if name == "inner" else r * snap_factor(m.boundary_segments(name), "area")
        assert m.boundary_radii[name] == pytest.approx(rs, rel=1e-14)
        np.testing.assert_allclose(np.hypot(m.mesh.p[0, nodes] - xc, m.mesh.p[1, nodes] - yc), rs, rtol=0, atol=1e-12)
    # every boundary facet has exactly one circle; "holes" is the union of the hole_<i>
    parts = [m.mesh.boundaries[n] for n in names if n != "holes"]
    allf = np.concatenate(parts)
    assert np.array_equal(np.sort(allf), np.sort(m.mesh.boundary_facets()))
    holes = [m.mesh.boundaries[n] for n in names if n.startswith("hole_")]
    expect = np.sort(np.concatenate(holes)) if holes else np.zeros(0, dtype=np.int64)
    np.testing.assert_array_equal(m.mesh.boundaries["holes"], expect)
    r = np.hypot(*m.mesh.p)
    assert r.min() >= g.disc.inner_radius * (1 - 1e-14) and r.max() <= m.boundary_radii["outer"] * (1 + 1e-14)


def test_triangles_sorted_and_positive(meshes):
    for m in meshes.values():
        t, p = m.mesh.t, m.mesh.p
        assert np.all(np.diff(t, axis=0) > 0)  # skfem's default sorting is kept
        d1, d2 = p[:, t[1]] - p[:, t[0]], p[:, t[2]] - p[:, t[0]]
        assert np.all(np.abs(d1[0] * d2[1] - d1[1] * d2[0]) > 0)


def test_skfem_basis_finds_boundary_dofs(meshes):
    from skfem import Basis, ElementTriP1

    m = meshes["five"]
    basis = Basis(m.mesh, ElementTriP1())
    inner = basis.get_dofs("inner").all()
    np.testing.assert_allclose(np.hypot(*m.mesh.p[:, inner]), m.boundary_radii["inner"], atol=1e-12)
    assert basis.get_dofs("hole_3").all().size == boundary_nodes(m, "hole_3").size


def test_boundary_edge_length_control(meshes):
    s = COARSE
    for key, m in meshes.items():
        for name, _, _, r in circles(m.geometry):
            if m.mesh.boundaries[name].size == 0:
                continue
            L = m.boundary_edge_lengths(name)
            n = m.boundary_segments(name)
            target = s.hole_size if name.startswith("hole_") else s.boundary_size
            # chords are equal along each circle (transfinite); the arc of the true circle per edge
            # is never longer than the target and never subtends more than boundary_angle
            assert L.max() - L.min() <= 1e-6 * L.max(), (key, name)
            assert 2 * math.pi * r / n <= target * (1 + 1e-12), (key, name)
            assert 2 * math.pi / n <= s.boundary_angle * (1 + 1e-12), (key, name)
            assert n % 2 == 0 and n >= 16
            # counts are rounded up per arc (per sector arc for sector meshes) and then to an even number
            assert 2 * math.pi * r / n >= 0.5 * min(target, r * s.boundary_angle), (key, name)


def test_inner_boundary_size_separately(plain):
    m = mesh_disc(plain, COARSE.with_(inner_boundary_size=0.001, sector_symmetric=False))
    assert 2 * math.pi * 0.03 / m.boundary_segments("inner") <= 0.001 * (1 + 1e-12)
    assert m.boundary_edge_lengths("outer").min() >= 0.003


def test_interior_size_grades_to_size(meshes):
    m = meshes["plain_unstructured"]
    p, t = m.mesh.p, m.mesh.t
    edges = np.hypot(*(p[:, m.mesh.facets[1]] - p[:, m.mesh.facets[0]]))
    assert edges.max() <= 1.5 * COARSE.size
    mid = 0.5 * (p[:, m.mesh.facets[0]] + p[:, m.mesh.facets[1]])
    r = np.hypot(*mid)
    assert np.median(edges[(r > 0.08) & (r < 0.10)]) > 3 * COARSE.boundary_size


def polygon_area(radius, n):
    return 0.5 * n * radius**2 * math.sin(2 * math.pi / n)


@pytest.mark.parametrize("key", ["plain", "plain_unstructured", "five", "ring", "tolerance"])
def test_area_polygonal(meshes, key):
    m = meshes[key]
    g = m.geometry
    # exact: outer polygon minus inner and hole polygons (equal chords on every circle, on the snapped radii)
    expect = 0.0
    for name, _, _, r in circles(g):
        n = m.boundary_segments(name)
        sign = 1.0 if name == "outer" else -1.0
        expect += sign * polygon_area(m.boundary_radii[name], n)
    assert m.area == pytest.approx(expect, rel=1e-10)
    # free circles keep their area exactly; the inscribed clamped hub lacks pi a^2 (1 - sin(phi)/phi) ~ pi a^2 phi^2 / 6
    a, n_in = g.disc.inner_radius, m.boundary_segments("inner")
    phi = 2 * math.pi / n_in
    missing = math.pi * a**2 * (1 - math.sin(phi) / phi)
    assert m.area == pytest.approx(g.area + missing, rel=1e-12)
    assert missing == pytest.approx(math.pi * a**2 * phi**2 / 6, rel=phi**2 / 10)


# ------------------------------------------------------------------ determinism
@pytest.mark.parametrize("key", ["plain", "five_unstructured", "tolerance"])
def test_deterministic(meshes, key):
    m = meshes[key]
    again = mesh_disc(m.geometry, m.settings)
    assert again.mesh.p.tobytes() == m.mesh.p.tobytes()
    assert again.mesh.t.tobytes() == m.mesh.t.tobytes()
    for name in m.mesh.boundaries:
        np.testing.assert_array_equal(again.mesh.boundaries[name], m.mesh.boundaries[name])


# ------------------------------------------------------------------ sector symmetry
def rotation_permutation(m, n):
    a = 2 * math.pi / n
    c, s = math.cos(a), math.sin(a)
    p = m.mesh.p
    q = np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])
    dist, perm = cKDTree(p.T).query(q.T)
    return dist, perm


@pytest.mark.parametrize("key, n", [("plain", 36), ("five", 5), ("ring", 8)])
def test_sector_symmetry_exact(meshes, key, n):
    m = meshes[key]
    assert m.sectors == n
    dist, perm = rotation_permutation(m, n)
    assert dist.max() < 1e-12
    assert np.unique(perm).size == perm.size
    # triangles map onto triangles, boundaries onto boundaries
    tri = {tuple(x) for x in np.sort(m.mesh.t.T, axis=1)}
    rot = {tuple(x) for x in np.sort(perm[m.mesh.t].T, axis=1)}
    assert tri == rot
    f = m.mesh.facets[:, m.mesh.boundaries["inner"]]
    assert {tuple(x) for x in np.sort(f.T, axis=1)} == {tuple(x) for x in np.sort(perm[f].T, axis=1)}


def test_no_duplicate_nodes(meshes):
    for m in meshes.values():
        d, _ = cKDTree(m.mesh.p.T).query(m.mesh.p.T, k=2)
        assert d[:, 1].min() > 1e-5


def test_unstructured_is_not_symmetric(meshes):
    m = meshes["five_unstructured"]
    assert m.sectors == 1
    dist, _ = rotation_permutation(m, 5)
    assert dist.max() > 1e-6


def test_sector_cut_between_holes(ring):
    n, start = mesh_symmetry(ring, COARSE)
    assert n == 8
    assert start == pytest.approx(math.pi / 8)


def test_symmetry_choice(plain, five, tolerance):
    assert mesh_symmetry(plain, COARSE) == (36, 0.0)
    assert mesh_symmetry(plain, COARSE.with_(axisymmetric_sectors=8))[0] == 8
    assert mesh_symmetry(plain, COARSE.with_(axisymmetric_sectors=1)) == (1, 0.0)
    assert mesh_symmetry(five, COARSE.with_(sector_symmetric=False)) == (1, 0.0)
    assert mesh_symmetry(tolerance, COARSE) == (1, 0.0)
    # masses and thickness do not shape the mesh: still 5-fold
    assert mesh_symmetry(five.with_(point_masses=(PointMass(0.1, 0.0, 0.01),)), COARSE)[0] == 5


def test_no_clear_cut_falls_back_to_unstructured():
    g = DiscGeometry(
        seo_kang_disc(),
        bolt_patterns=(BoltHolePattern(6, 0.02, 0.06), BoltHolePattern(6, 0.025, 0.12, offset=math.pi / 6)),
    )
    assert g.hole_symmetry_order() == 6
    with pytest.warns(UserWarning, match="no radial cut line"):
        n, _ = mesh_symmetry(g, COARSE)
    assert n == 1


def test_order_two(five):
    from skfem import MeshTri2

    m = mesh_disc(five, COARSE.with_(order=2))
    assert isinstance(m.mesh, MeshTri2)
    nv = m.mesh.nvertices
    for name, xc, yc, r in circles(five):
        mids = m.mesh.doflocs[:, nv + m.mesh.boundaries[name]]
        np.testing.assert_allclose(np.hypot(mids[0] - xc, mids[1] - yc), r, atol=1e-12)
    assert m.n_nodes == mesh_disc(five, COARSE.with_(snap="none")).n_nodes  # order 2 is never snapped


def test_bad_arguments(five):
    with pytest.raises(ParameterError, match="geometry"):
        mesh_disc("disc.toml")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="settings"):
        mesh_disc(five, {"size": 0.01})  # type: ignore[arg-type]


# ------------------------------------------------------------------ optional gmsh
def test_import_does_not_load_gmsh_or_meshio():
    code = "import sys, discsqueal.meshes; print(sorted(k for k in ('gmsh', 'meshio') if k in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_missing_gmsh_raises(monkeypatch, plain):
    monkeypatch.setitem(sys.modules, "gmsh", None)
    with pytest.raises(OptionalDependencyError, match="pip install gmsh"):
        mesh_disc(plain, COARSE)


# ------------------------------------------------------------------ meshio I/O
@pytest.mark.parametrize("suffix", [".msh", ".vtu"])
@pytest.mark.parametrize("key", ["five", "plain"])
def test_mesh_round_trip(meshes, tmp_path, suffix, key):
    m = meshes[key]
    path = save_mesh(m, tmp_path / f"m{suffix}")
    back = load_mesh(path)
    assert back.settings is None and back.geometry is None
    np.testing.assert_array_equal(back.mesh.p, m.mesh.p)
    np.testing.assert_array_equal(back.mesh.t, m.mesh.t)
    assert list(back.mesh.boundaries) == list(m.mesh.boundaries)
    for name in m.mesh.boundaries:
        np.testing.assert_array_equal(back.mesh.boundaries[name], m.mesh.boundaries[name])


@pytest.mark.parametrize("suffix", [".msh", ".vtu"])
def test_mesh_round_trip_order_two(five, tmp_path, suffix):
    m = mesh_disc(five, COARSE.with_(order=2))
    back = load_mesh(save_mesh(m, tmp_path / f"m{suffix}"), five)
    assert type(back.mesh) is type(m.mesh)
    np.testing.assert_array_equal(back.mesh.doflocs, m.mesh.doflocs)
    np.testing.assert_array_equal(back.mesh.t, m.mesh.t)
    assert list(back.mesh.boundaries) == list(m.mesh.boundaries)


def test_load_names_boundaries_from_geometry(meshes, tmp_path):
    import meshio

    m = meshes["five"]
    path = tmp_path / "bare.vtu"
    meshio.write(path, meshio.Mesh(np.c_[m.mesh.p.T, np.zeros(m.n_nodes)], [("triangle", m.mesh.t.T)]))
    assert not load_mesh(path).mesh.boundaries
    back = load_mesh(path, m.geometry)
    assert back.geometry is m.geometry
    for name in m.mesh.boundaries:
        np.testing.assert_array_equal(back.mesh.boundaries[name], m.mesh.boundaries[name])


def test_load_gmsh_file_with_physical_names(tmp_path):
    import gmsh

    path = tmp_path / "user.msh"
    owner = not gmsh.isInitialized()
    if owner:
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("user")
    try:
        gmsh.model.occ.addDisk(0, 0, 0, 0.15, 0.15)
        gmsh.model.occ.addDisk(0, 0, 0, 0.03, 0.03)
        gmsh.model.occ.cut([(2, 1)], [(2, 2)])
        gmsh.model.occ.synchronize()
        curves = sorted(gmsh.model.getEntities(1))
        radius = {c[1]: abs(gmsh.model.occ.getMass(1, c[1])) / (2 * math.pi) for c in curves}
        gmsh.model.addPhysicalGroup(1, [c for c, r in radius.items() if r < 0.1], name="clamp")
        gmsh.model.addPhysicalGroup(1, [c for c, r in radius.items() if r > 0.1], name="rim")
        gmsh.model.addPhysicalGroup(2, [s[1] for s in gmsh.model.getEntities(2)], name="plate")
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.02)
        gmsh.model.mesh.generate(2)
        gmsh.write(str(path))
    finally:
        gmsh.model.remove()
        if owner:
            gmsh.finalize()
    m = load_mesh(path)
    assert set(m.mesh.boundaries) == {"clamp", "rim"}
    np.testing.assert_allclose(np.hypot(*m.mesh.p[:, np.unique(m.mesh.facets[:, m.mesh.boundaries["clamp"]])]), 0.03, atol=1e-9)
    g = DiscGeometry(seo_kang_disc())
    named = load_mesh(path, g)
    assert {"clamp", "rim", "inner", "outer", "holes"} <= set(named.mesh.boundaries)
    np.testing.assert_array_equal(np.sort(named.mesh.boundaries["inner"]), np.sort(named.mesh.boundaries["clamp"]))


def test_load_errors_name_the_path(tmp_path, meshes):
    with pytest.raises(FileFormatError, match=r"nope\.msh: no such mesh file"):
        load_mesh(tmp_path / "nope.msh")
    bad = tmp_path / "bad.msh"
    bad.write_text("this is not a mesh\n")
    with pytest.raises(FileFormatError, match=r"bad\.msh: cannot read mesh"):
        load_mesh(bad)
    odd = tmp_path / "odd.xyz123"
    odd.write_text("1 2 3\n")
    with pytest.raises(FileFormatError, match=r"odd\.xyz123: cannot read mesh"):
        load_mesh(odd)
    m = meshes["five"]
    path = save_mesh(m, tmp_path / "five.vtu")
    with pytest.raises(FileFormatError, match=r"five\.vtu: mesh extends to r = 150(\.\d+)? m .*scale=1e-3"):
        load_mesh(path, m.geometry, scale=1000.0)
    with pytest.raises(FileFormatError, match=r"five\.vtu: .*lies on none of the geometry's circles"):
        load_mesh(path, m.geometry.with_(bolt_patterns=()))


def test_load_mm_mesh_with_scale(tmp_path, meshes):
    import meshio

    m = meshes["five"]
    path = tmp_path / "mm.vtu"
    meshio.write(path, meshio.Mesh(np.c_[1000 * m.mesh.p.T, np.zeros(m.n_nodes)], [("triangle", m.mesh.t.T)]))
    back = load_mesh(path, m.geometry, scale=1e-3)
    np.testing.assert_allclose(back.mesh.p, m.mesh.p, atol=1e-15)
    assert set(back.mesh.boundaries) == set(m.mesh.boundaries)


def test_classify_rejects_mismatched_mesh(meshes):
    from discsqueal.meshes import classify_boundaries

    m = meshes["plain"]
    with pytest.raises(DiscsquealError, match="lies on none"):
        classify_boundaries(m.mesh, m.geometry.with_(disc=m.geometry.disc.with_(inner_radius=0.031)))
