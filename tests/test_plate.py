"""FE plate modes against the Bessel solution, and the invariants of the solver.

Coarse meshes only (the whole file runs in well under a minute).  Numbers quoted
in comments were measured on this machine with scikit-fem 12.0.2 / gmsh 4.15.2.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp
from skfem import MeshTri

from discsqueal.fem.analytic import analytic_mode
from discsqueal.fem.eigen import FEModes, shift_invert_modes, solve_modes
from discsqueal.fem.elements import ElementTriArgyrisLocal, make_element
from discsqueal.fem.evaluate import evaluation_matrices, evaluation_matrix, locate_points, nodal_diameters
from discsqueal.fem.plate import assemble_plate
from discsqueal.meshes import DiscGeometry, MeshSettings, PointMass, ThicknessHarmonic, mesh_disc
from discsqueal.parameters import seo_kang_disc

DISC = seo_kang_disc()
N_MAX = 8
N_MODES = 26  # n = 0..8 (m = 0) and the m = 1 modes in between, up to 17.3 kHz
COARSE = MeshSettings(size=0.03, boundary_size=0.006)  # 9.8k DOFs, sector mesh


def _ref(disc=DISC, n_max=N_MAX) -> np.ndarray:
    return np.array([analytic_mode(disc, n).frequency_hz for n in range(n_max + 1)])


def per_diameter(modes: FEModes, n_max: int = N_MAX) -> tuple[np.ndarray, np.ndarray]:
    """Mean frequency (Hz) and relative split of the lowest mode(s) of each n."""
    nd = nodal_diameters(modes.basis, modes.vectors, 0.13)
    f = modes.frequency_hz
    mean, split = np.zeros(n_max + 1), np.zeros(n_max + 1)
    for n in range(n_max + 1):
        i = np.flatnonzero(nd == n)
        if n == 0:
            mean[n] = f[i[0]]
        else:
            assert i.size >= 2, f"n = {n}: doublet not found in {modes.n_modes} modes"
            mean[n] = 0.5 * (f[i[0]] + f[i[1]])
            split[n] = (f[i[1]] - f[i[0]]) / mean[n]
    return mean, split


@pytest.fixture(scope="module")
def coarse():
    dm = mesh_disc(DiscGeometry(DISC), COARSE)
    return dm, solve_modes(dm, n_modes=N_MODES)


# ---------------------------------------------------------------- accuracy


def test_argyris_matches_bessel_on_coarse_mesh(coarse):
    _, modes = coarse
    mean, _ = per_diameter(modes)
    err = mean / _ref() - 1
    # measured: max 2.2e-4 (n = 1); polygonal boundary dominates
    assert np.max(np.abs(err)) < 1e-3


def test_argyris_converges_with_boundary_edge_length(coarse):
    """Error O(h_b^2), h_b the boundary edge length (the polygon, not the element, limits).

    ``boundary_refinement`` -1, 0, 1 double the edge count of both circles
    exactly (36 sectors: 36/108, 72/216, 144/432 edges on the clamped hub and
    the free rim); the interior size (0.03 m) is irrelevant.  The hub is
    inscribed and the rim area-preserving (``snap = "free"``): every frequency
    converges from below, which the mesh-error estimate relies on.
    """
    errs, hb = [], []
    for lev in (-1, 0, 1):
        dm = coarse[0] if lev == 0 else mesh_disc(DiscGeometry(DISC), COARSE.with_(boundary_refinement=lev))
        modes = coarse[1] if lev == 0 else solve_modes(dm, n_modes=N_MODES)
        e = per_diameter(modes)[0] / _ref() - 1
        assert np.all(e < 0), (lev, e)
        hb.append(max(dm.boundary_edge_lengths("inner").max(), dm.boundary_edge_lengths("outer").max()))
        errs.append(np.max(np.abs(e)))
    rate = np.polyfit(np.log(hb), np.log(errs), 1)[0]
    # measured: 7.9e-4, 2.2e-4, 5.6e-5 (n = 1; 5k, 10k, 20k DOFs): rate 1.91
    assert 1.7 < rate < 2.5, (hb, errs, rate)
    assert errs[-1] < 1e-4


def test_supported_snap_cancels_the_clamp_polygon_error(coarse):
    """``snap="supported"``: the clamped hub on the perimeter radius, half-way between too soft and too stiff.

    Oracle: the Bessel frequencies; the inscribed hub (default) is low at every
    n, the perimeter-snapped one within a tenth of that error for n = 0..2
    (the clamp-dominated modes).  Measured at COARSE: n = 1 -2.2e-4 (default),
    -2.0e-5 (supported).
    """
    dm = mesh_disc(DiscGeometry(DISC), COARSE.with_(snap="supported"))
    e_sup = per_diameter(solve_modes(dm, n_modes=N_MODES))[0] / _ref() - 1
    e_def = per_diameter(coarse[1])[0] / _ref() - 1
    assert np.all(np.abs(e_sup[:3]) < 0.15 * np.abs(e_def[:3])), (e_sup, e_def)
    assert np.max(np.abs(e_sup)) < 3e-5


def test_morley_gives_lower_bounds_and_converges():
    ref = _ref()
    errs = []
    for s in (MeshSettings(size=0.02, boundary_size=0.006), MeshSettings(size=0.01, boundary_size=0.004)):
        modes = solve_modes(mesh_disc(DiscGeometry(DISC), s), element="morley", n_modes=N_MODES)
        e = per_diameter(modes)[0] / ref - 1
        assert np.all(e < 0), e  # lower bounds
        errs.append(np.max(np.abs(e)))
    assert errs[1] < 0.7 * errs[0], errs  # measured 2.7e-2 -> 1.5e-2 (4k -> 7k DOFs)


def test_simply_supported_inner_edge():
    disc = DISC.with_(inner_edge="simply_supported")
    modes = solve_modes(mesh_disc(DiscGeometry(disc), COARSE), n_modes=N_MODES)
    e = per_diameter(modes, 6)[0] / _ref(disc, 6) - 1
    # measured 2.8e-3 max (n = 1), O(h_b^2): 7e-4 at 3 mm, 1.8e-4 at 1.5 mm
    assert np.max(np.abs(e)) < 5e-3


def test_free_free_plate_has_three_rigid_modes():
    disc = DISC.with_(inner_edge="free")
    modes = solve_modes(mesh_disc(DiscGeometry(disc), MeshSettings(size=0.04, boundary_size=0.01)), n_modes=6)
    f = modes.frequency_hz
    assert np.all(f[:3] < 1.0)  # measured <= 4e-3 Hz
    ref = analytic_mode(disc, 2).frequency_hz  # lowest elastic doublet
    assert np.max(np.abs(f[3:5] / ref - 1)) < 2e-3  # measured 7.4e-4
    assert abs(f[4] / f[3] - 1) < 1e-9


# ----------------------------------------------------- pitfalls of fe-notes


def test_spurious_split_at_floor_on_unstructured_mesh():
    dm = mesh_disc(DiscGeometry(DISC), COARSE.with_(sector_symmetric=False))
    _, split = per_diameter(solve_modes(dm, n_modes=N_MODES))
    # measured max 6.5e-6 (6.5e-4 %) on this coarse unstructured mesh
    assert np.max(np.abs(split[1:])) < 3e-5


def test_spurious_split_is_round_off_on_sector_mesh(coarse):
    _, split = per_diameter(coarse[1])
    assert np.max(np.abs(split[1:])) < 1e-9  # measured 8e-12


def test_shift_invariance(coarse):
    """Pitfall 1: a mesh moved by (0.5 m, 0.3 m) gives the same frequencies."""
    dm, modes = coarse
    m = dm.mesh
    moved = MeshTri(m.p + np.array([[0.5], [0.3]]), m.t).with_boundaries(dict(m.boundaries))
    assert np.array_equal(moved.t, m.t)
    shifted = solve_modes(replace(dm, mesh=moved), n_modes=N_MODES)
    # measured 9e-12; scikit-fem's global ElementTriArgyris: 4.8e-6 and fake splits
    assert np.max(np.abs(shifted.omega / modes.omega - 1)) < 1e-9
    # local Vandermonde matrices stay well conditioned wherever the mesh sits
    cond = ElementTriArgyrisLocal().condition_numbers(moved)
    assert cond.max() < 1e6  # measured 1.5e4, the same at the origin


def test_clamp_recipe_neither_locks_nor_leaks(coarse):
    """Pitfall 2: fixing all six vertex DOFs locks the plate; leaving u_n free leaks."""
    dm, _ = coarse
    ps = assemble_plate(dm)
    b, mesh = ps.basis, dm.mesh
    f = mesh.boundaries["inner"]
    v = np.unique(mesh.facets[:, f])
    ref = analytic_mode(DISC, 1).frequency_hz

    def lowest(fixed):
        P = sp.eye(b.N, format="csr")[:, np.setdiff1d(np.arange(b.N), fixed)]
        return shift_invert_modes(P.T @ ps.K @ P, P.T @ ps.M @ P, n_modes=1).omega[0] / (2 * math.pi) / ref - 1

    recipe = lowest(np.r_[b.nodal_dofs[:3, v].ravel(), b.facet_dofs[0, f]])
    locked = lowest(np.r_[b.nodal_dofs[:, v].ravel(), b.facet_dofs[0, f]])
    leaky = lowest(b.nodal_dofs[:3, v].ravel())
    # measured (72 hub edges): recipe -2.1e-4, all six fixed +2.7e-3 (36 edges: +6.5e-3, O(h)), u_n free -9.4e-3
    assert abs(recipe) < 1e-3
    assert locked > 2e-3 and locked > 10 * abs(recipe) and leaky < -5e-3, (recipe, locked, leaky)
    # the library's prolongation is the recipe
    P = ps.P
    assert P.shape[1] == b.N - v.size * 3 - f.size


def test_element_instances_are_per_mesh(coarse):
    e1, e2 = make_element("argyris"), make_element("argyris")
    assert e1 is not e2


# ------------------------------------------------------------ invariants


def test_unit_modal_mass_sorted_deterministic():
    dm = mesh_disc(DiscGeometry(DISC), MeshSettings(size=0.04, boundary_size=0.01))
    a = solve_modes(dm, n_modes=8)
    b = solve_modes(dm, n_modes=8)
    assert np.array_equal(a.omega, b.omega) and np.array_equal(a.vectors, b.vectors)
    ps = assemble_plate(dm)
    G = a.vectors.T @ (ps.M @ a.vectors)
    assert np.max(np.abs(G - np.eye(8))) < 1e-10
    assert np.all(np.diff(a.omega) >= 0)
    Kq = a.vectors.T @ (ps.K @ a.vectors)
    assert np.max(np.abs(Kq - np.diag(a.omega**2))) < 1e-8 * a.omega[-1] ** 2


def test_band_selects_modes_in_band(coarse):
    dm, modes = coarse
    f = modes.frequency_hz
    band = solve_modes(dm, band_hz=(2000.0, 8000.0))
    inside = f[(f >= 2000.0) & (f <= 8000.0)]
    assert band.n_modes == inside.size
    assert np.allclose(band.frequency_hz, inside, rtol=1e-10)


def test_progress_callback_sees_stages():
    dm = mesh_disc(DiscGeometry(DISC), MeshSettings(size=0.04, boundary_size=0.01))
    seen = []
    solve_modes(dm, n_modes=2, progress=lambda stage, t: seen.append(stage))
    assert seen == ["assembly", "factorisation", "eigensolve", "done"]


def test_point_mass_lowers_singlet_by_rayleigh_amount(coarse):
    dm, modes = coarse
    n0 = int(np.flatnonzero(nodal_diameters(modes.basis, modes.vectors, 0.13) == 0)[0])
    x0 = np.array([[0.1], [0.05]])
    w0 = (evaluation_matrix(modes.basis, x0) @ modes.vectors[:, n0])[0]
    mass = 2e-3  # kg, against 13.6 kg of disc
    geo = DiscGeometry(DISC, point_masses=(PointMass(x=0.1, y=0.05, mass=mass),))
    loaded = solve_modes(replace(dm, geometry=geo), n_modes=N_MODES)
    j = int(np.flatnonzero(nodal_diameters(loaded.basis, loaded.vectors, 0.13) == 0)[0])
    shift = (loaded.omega[j] / modes.omega[n0]) ** 2 - 1
    predicted = -mass * w0**2
    assert predicted < -1e-5
    assert abs(shift / predicted - 1) < 1e-2  # measured 1.8e-3 (second-order terms)


def test_uniform_thickness_scales_frequencies(coarse):
    dm, modes = coarse
    a = 0.07
    thick = replace(dm, geometry=DiscGeometry(DISC.with_(thickness=DISC.thickness * (1 + a))))
    scaled = solve_modes(thick, n_modes=N_MODES)
    assert np.max(np.abs(scaled.omega / modes.omega / (1 + a) - 1)) < 1e-9


def test_thickness_harmonic_splits_only_matching_doublets(coarse):
    """h(theta) with cos(6 theta) splits n = 3 and 6; the others stay degenerate."""
    dm, _ = coarse
    geo = DiscGeometry(DISC, thickness_harmonics=(ThicknessHarmonic(order=6, amplitude=0.02),))
    _, split = per_diameter(solve_modes(replace(dm, geometry=geo), n_modes=N_MODES))
    assert split[3] > 1e-4 and split[6] > 1e-5  # measured 4.2e-3 and 3.0e-4
    others = split[[1, 2, 4, 5, 7, 8]]
    assert np.max(np.abs(others)) < 1e-9  # measured <= 1.4e-11


# ------------------------------------------------------------ evaluation


def test_evaluation_matches_bessel_mode_and_gradient(coarse):
    dm, modes = coarse
    n0 = int(np.flatnonzero(nodal_diameters(modes.basis, modes.vectors, 0.13) == 0)[0])
    exact = analytic_mode(DISC, 0)
    r = np.linspace(0.035, 0.15, 40)  # r = 0.15: on/just outside the chords
    phi = np.linspace(0, 2 * np.pi, 40, endpoint=False) + 0.1
    pts = np.array([r * np.cos(phi), r * np.sin(phi)])
    E = evaluation_matrices(modes.basis, pts, ("value", "dx", "dy"))
    w = E["value"] @ modes.vectors[:, n0]
    w_exact = exact.radial(r)
    sign = np.sign(w @ w_exact)
    scale = np.max(np.abs(w_exact))
    assert np.max(np.abs(sign * w - w_exact)) < 2e-3 * scale  # measured 3e-4; unit modal mass both sides
    dwdr = (E["dx"] @ modes.vectors[:, n0]) * np.cos(phi) + (E["dy"] @ modes.vectors[:, n0]) * np.sin(phi)
    assert np.max(np.abs(sign * dwdr - exact.radial(r, 1))) < 1e-2 * np.max(np.abs(exact.radial(r, 1)))  # 1.5e-3
    H = evaluation_matrix(modes.basis, pts, "hess")
    assert H.shape == (3 * pts.shape[1], modes.ndofs)


def test_points_outside_chords_are_extrapolated(coarse):
    dm, _ = coarse
    b = DISC.outer_radius
    phi = np.linspace(0, 2 * np.pi, 400, endpoint=False) + 1e-3
    loc = locate_points(dm.mesh, b * np.array([np.cos(phi), np.sin(phi)]))
    assert loc.extrapolated.any()  # most points on the circle lie outside the polygon
    inner = locate_points(dm.mesh, 0.1 * np.array([np.cos(phi), np.sin(phi)]))
    assert not inner.extrapolated.any()


def test_scatter_pattern_equals_coo_assembly(coarse):
    """Element matrices summed into the CSR pattern of the DOF map equal SciPy's COO -> CSR to round-off, with the
    same sorted structure, for two matrices at once; from the cached pattern the same bits as when it was built."""
    import scipy.sparse as sp

    from discsqueal.fem import plate

    dm, _ = coarse
    basis = plate.plate_basis(dm.mesh, "argyris", None)
    rng = np.random.default_rng(2)
    Ke = rng.standard_normal((dm.mesh.t.shape[1], basis.Nbfun, basis.Nbfun))
    Me = rng.standard_normal(Ke.shape)
    plate._PATTERNS.clear()
    first = plate._scatter(basis, Ke, Me)
    assert len(plate._PATTERNS) == 1
    second = plate._scatter(basis, Ke, Me)
    dofs = basis.element_dofs
    rows = np.broadcast_to(dofs.T[:, :, None], Ke.shape).ravel()
    cols = np.broadcast_to(dofs.T[:, None, :], Ke.shape).ravel()
    for A, B, E in zip(first, second, (Ke, Me)):
        ref = sp.coo_matrix((E.ravel(), (rows, cols)), shape=(basis.N, basis.N)).tocsr()
        ref.sort_indices()
        assert B.has_canonical_format
        assert np.array_equal(B.indptr, ref.indptr) and np.array_equal(B.indices, ref.indices)
        assert np.allclose(B.data, ref.data, rtol=0, atol=1e-13 * np.abs(ref.data).max())
        assert np.array_equal(A.data, B.data)


@pytest.mark.parametrize("element", ["argyris", "morley"])
def test_entity_pattern_equals_the_sorted_pattern(coarse, element):
    """The pattern through the DOF map's entities is the one the sort of all DOF pairs gives, array for array
    (so the assembled bits are the same); maps without entities of several DOFs, or whose runs do not partition
    the DOFs into contiguous ranges, take the sort."""
    from discsqueal.fem import plate

    dm, _ = coarse
    basis = plate.plate_basis(dm.mesh, element, None)
    dofs = np.asarray(basis.element_dofs, dtype=np.int64)
    ref = plate._sorted_pattern(dofs, basis.N)
    got = plate._entity_pattern(dofs, basis.N)
    if element == "morley":  # one DOF per vertex and edge: nothing to group
        assert got is None
        return
    assert got is not None and len(got) == 3
    for a, b in zip(got, ref):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    # a vertex's six DOFs renumbered out of order: no contiguous entities, the caller sorts
    perm = np.arange(basis.N)
    perm[[0, 3]] = perm[[3, 0]]
    assert plate._entity_pattern(perm[dofs], basis.N) is None
    plate._PATTERNS.clear()
    for a, b in zip(plate._pattern(perm[dofs], basis.N), plate._sorted_pattern(perm[dofs], basis.N)):
        assert np.array_equal(a, b)


def test_located_cells_carry_over_to_a_morphed_mesh(coarse, monkeypatch):
    """On a mesh with the same triangles and moved nodes, locating from the remembered cells gives what a fresh
    search gives (cells and extrapolation flags, points on the outer circle included), and only the points
    that left their remembered triangle, or sit on its edges, are searched again."""
    import skfem

    from discsqueal.fem import evaluate

    dm, _ = coarse
    rng = np.random.default_rng(11)
    r = np.sqrt(rng.uniform(DISC.inner_radius ** 2, DISC.outer_radius ** 2, 3000))
    phi = rng.uniform(0, 2 * np.pi, 3000)
    pts = np.concatenate([r * [np.cos(phi), np.sin(phi)], dm.mesh.p[:, :200]], axis=1)  # nodes: on edges
    pts = np.concatenate([pts, DISC.outer_radius * np.array([np.cos(phi[:100]), np.sin(phi[:100])])], axis=1)
    evaluate._LOCATIONS.clear()
    first = locate_points(dm.mesh, pts)
    h = np.min(np.linalg.norm(dm.mesh.p[:, dm.mesh.facets[0]] - dm.mesh.p[:, dm.mesh.facets[1]], axis=0))
    moved = skfem.MeshTri(dm.mesh.p + 0.05 * h * rng.standard_normal(dm.mesh.p.shape), dm.mesh.t)
    searched = []
    real = evaluate._search
    monkeypatch.setattr(evaluate, "_search", lambda mesh, x, todo, *a: searched.append(todo.size) or real(mesh, x, todo, *a))
    again = locate_points(moved, pts)
    assert searched and 200 <= searched[0] < 0.5 * pts.shape[1]  # the nodes at least, far from all points
    evaluate._LOCATIONS.clear()
    fresh = locate_points(moved, pts)
    assert np.array_equal(again.cells, fresh.cells) and np.array_equal(again.extrapolated, fresh.extrapolated)
    assert not np.array_equal(first.cells, fresh.cells)  # the nodes moved enough to change some cells
    assert again.extrapolated[-100:].any()


def test_point_values_equal_the_mapped_basis_and_the_nodal_dofs(coarse, monkeypatch):
    """Evaluation matrices from the grouped point_values equal scikit-fem's mapped basis (gbasis at the inverse-
    mapped points, the earlier path) to round-off, inside triangles and extrapolated outside the chords, and give
    a vertex's own DOFs there; the CSR rows hold each triangle's 21 DOFs in sorted order."""
    from discsqueal.fem import elements

    dm, modes = coarse
    rng = np.random.default_rng(7)
    r = np.r_[rng.uniform(DISC.inner_radius, DISC.outer_radius, 300), np.full(20, DISC.outer_radius)]
    phi = rng.uniform(0.0, 2 * np.pi, r.size)
    pts = np.array([r * np.cos(phi), r * np.sin(phi)])
    comps = ("value", "dx", "dy", "dxx", "dxy", "dyy")
    new = evaluation_matrices(modes.basis, pts, comps)
    monkeypatch.delattr(elements._LocalPowerElement, "point_values")  # noqa: SLF001 - the mapped path
    old = evaluation_matrices(modes.basis, pts, comps)
    monkeypatch.undo()
    V = modes.vectors
    for c in comps:
        a, b = new[c] @ V, old[c] @ V
        assert np.max(np.abs(a - b)) <= 1e-11 * np.max(np.abs(b)), c
        assert new[c].has_sorted_indices and new[c].nnz == 21 * pts.shape[1]
    vid = np.arange(0, dm.mesh.p.shape[1], 5)
    at = evaluation_matrices(modes.basis, dm.mesh.p[:, vid], ("value", "dxx"))
    dofs = modes.basis.nodal_dofs
    assert np.max(np.abs(at["value"] @ V - V[dofs[0, vid]])) <= 1e-13 * np.max(np.abs(V[dofs[0]]))
    assert np.max(np.abs(at["dxx"] @ V - V[dofs[3, vid]])) <= 1e-11 * np.max(np.abs(V[dofs[3]]))


def test_array_memo_keys_on_contents_and_drops_the_least_recent():
    """The FE path's in-process memo: equal contents give the key, another shape or dtype of the same bytes does
    not; beyond its size the least recently used entry goes."""
    from discsqueal.fem.memo import ArrayMemo

    a = np.arange(6, dtype=np.int64)
    assert ArrayMemo.key(a) == ArrayMemo.key(a.copy())
    assert ArrayMemo.key(a) != ArrayMemo.key(a.reshape(2, 3)) != ArrayMemo.key(a.view(np.float64))
    memo = ArrayMemo(2)
    memo.put(b"1", 1)
    memo.put(b"2", 2)
    assert memo.get(b"1") == 1  # now the most recent
    memo.put(b"3", 3)
    assert memo.get(b"2") is None and memo.get(b"1") == 1 and memo.get(b"3") == 3 and len(memo) == 2
