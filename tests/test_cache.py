"""The on-disk FE cache: hits give the solved stage back bit for bit; corrupt, foreign and stale entries are recomputed."""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from discsqueal.analysis.cache import DeferredBasis, FECache, cache_key, default_cache_dir
from discsqueal.analysis.fe import geometry_key, solve_fe
from discsqueal.cli import main
from discsqueal.fem.evaluate import nodal_diameters
from discsqueal.meshes import BoltHolePattern, DiscGeometry, MeshSettings
from discsqueal.parameters import seo_kang_disc

COARSE = MeshSettings(size=0.04, boundary_size=0.008, grading=0.5)
BAND = (0.0, 5000.0)
GEOMETRY = DiscGeometry(seo_kang_disc(), bolt_patterns=(BoltHolePattern(count=4, hole_radius=0.008, pitch_radius=0.1),))
EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "discs"


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    d = tmp_path_factory.mktemp("fecache")
    store = FECache(d)
    first = solve_fe(GEOMETRY, mesh_settings=COARSE, band_hz=BAND, cache=store)
    return d, store, first


def _entry(store: FECache, first) -> Path:
    return store.path(cache_key(first.key, 3))


def test_hit_is_the_solved_stage(solved):
    d, store, first = solved
    assert "cache" not in first.timings and _entry(store, first).is_file()
    again = solve_fe(GEOMETRY, mesh_settings=COARSE, band_hz=BAND, cache=FECache(d))
    assert again.timings["cache"] == "hit"
    np.testing.assert_array_equal(again.fe_modes.omega, first.fe_modes.omega)
    np.testing.assert_array_equal(again.fe_modes.vectors, first.fe_modes.vectors)
    assert repr(again.table) == repr(first.table) and again.key == first.key  # (NaN orientations: compare the reprs)
    assert again.mesh.n_elements == first.mesh.n_elements and again.mesh.sectors == first.mesh.sectors
    # the basis is rebuilt from the stored mesh only when used, and evaluates the modes identically
    assert isinstance(again.fe_modes.basis, DeferredBasis) and not again.fe_modes.basis.built
    nd_new = nodal_diameters(again.fe_modes.basis, again.fe_modes.vectors, 0.13)
    nd_old = nodal_diameters(first.fe_modes.basis, first.fe_modes.vectors, 0.13)
    np.testing.assert_array_equal(nd_new, nd_old)
    assert again.fe_modes.basis.built


def test_key_covers_the_inputs(solved):
    _, _, first = solved
    k = cache_key(first.key, 3)
    mat = replace(GEOMETRY.disc.material, youngs_modulus=GEOMETRY.disc.material.youngs_modulus * 1.001)
    others = [
        geometry_key(replace(GEOMETRY, disc=replace(GEOMETRY.disc, material=mat)), COARSE, BAND, "argyris"),
        geometry_key(GEOMETRY, COARSE.with_(size=0.039), BAND, "argyris"),
        geometry_key(GEOMETRY, COARSE, (0.0, 5001.0), "argyris"),
        geometry_key(GEOMETRY, COARSE, BAND, "morley"),
    ]
    keys = {cache_key(g, 3) for g in others} | {cache_key(first.key, 4), k}
    assert len(keys) == len(others) + 2


def test_corrupt_entry_is_recomputed(solved, tmp_path):
    d, store, first = solved
    shutil.copy(_entry(store, first), tmp_path / _entry(store, first).name)
    local = FECache(tmp_path)
    path = local.path(cache_key(first.key, 3))
    raw = bytearray(path.read_bytes())
    i = raw.index(first.fe_modes.omega[3].tobytes())  # flip one bit of a stored frequency
    raw[i] ^= 1
    path.write_bytes(bytes(raw))
    st = solve_fe(GEOMETRY, mesh_settings=COARSE, band_hz=BAND, cache=local)
    assert local.rejected == 1 and "cache" not in st.timings  # detected, solved again ...
    np.testing.assert_allclose(st.fe_modes.omega, first.fe_modes.omega, rtol=1e-12)
    assert solve_fe(GEOMETRY, mesh_settings=COARSE, band_hz=BAND, cache=local).timings["cache"] == "hit"  # ... rewritten


def test_truncated_and_foreign_entries_are_not_used(solved, tmp_path):
    d, store, first = solved
    local = FECache(tmp_path)
    good = _entry(store, first)
    # a foreign entry: a valid file stored under another stage's name (e.g. copied between caches)
    other = geometry_key(GEOMETRY, COARSE, (0.0, 4000.0), "argyris")
    shutil.copy(good, local.path(cache_key(other, 3)))
    st = solve_fe(GEOMETRY, mesh_settings=COARSE, band_hz=(0.0, 4000.0), cache=local)
    assert local.rejected == 1 and "cache" not in st.timings
    assert st.fe_modes.frequency_hz.max() <= 4000.0 < first.fe_modes.frequency_hz.max()
    # a truncated file (a crash of some other writer)
    path = local.path(cache_key(first.key, 3))
    path.write_bytes(good.read_bytes()[:1000])
    st = solve_fe(GEOMETRY, mesh_settings=COARSE, band_hz=BAND, cache=local)
    assert local.rejected == 2 and "cache" not in st.timings


def test_size_limit_evicts_least_recently_used(solved, tmp_path):
    _, store, first = solved
    size = _entry(store, first).stat().st_size
    local = FECache(tmp_path, max_mb=2.5 * size / 1e6)  # room for two entries
    keys = [f"{i:064x}" for i in range(3)]
    for j, k in enumerate(keys[:2]):
        local.store(k, first)
        os.utime(local.path(k), (1e9 + j, 1e9 + j))
    os.utime(local.path(keys[0]), (2e9, 2e9))  # keys[0] used most recently
    local.store(keys[2], first)  # over the limit: the least recently used (keys[1]) goes
    assert {p.name for p in local.entries()} == {local.path(keys[0]).name, local.path(keys[2]).name}
    assert local.size_bytes() <= local.max_bytes


def test_default_directory(monkeypatch, tmp_path):
    monkeypatch.delenv("DISCSQUEAL_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert default_cache_dir() == tmp_path / "discsqueal"
    monkeypatch.setenv("DISCSQUEAL_CACHE_DIR", str(tmp_path / "x"))
    assert default_cache_dir() == tmp_path / "x"


def test_tests_never_touch_the_user_cache():
    assert Path(os.environ["DISCSQUEAL_CACHE_DIR"]).name.startswith("discsqueal-test-cache-")


def _modes(args: list[str]) -> tuple[int, dict, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["modes", *args])
    return code, json.loads(out.getvalue()), err.getvalue()


@pytest.mark.parametrize("theory", ["kirchhoff", "mindlin"])
def test_cli_second_run_reads_the_cache(tmp_path, monkeypatch, theory):
    monkeypatch.setenv("DISCSQUEAL_CACHE_DIR", str(tmp_path / "cache"))
    disc = tmp_path / "disc.toml"
    disc.write_text((EXAMPLES / "ring_holes.toml").read_text(encoding="utf-8")
                    + "\n[mesh]\nsize_mm = 40\nboundary_size_mm = 8\nhole_boundary_size_mm = 4\ngrading = 0.5\n",
                    encoding="utf-8")
    args = [str(disc), "--n-max", "4", "--plate-theory", theory]
    code, first, _ = _modes(args + ["--json"])
    assert code == 0 and len(list((tmp_path / "cache").glob("fe-*.npz"))) == 2  # the stage and its coarser solve
    code, again, _ = _modes(args + ["--json"])
    code2, fresh, _ = _modes(args + ["--json", "--no-cache"])
    assert code == code2 == 0
    for rep in (again, fresh):
        rep.pop("elapsed_s")
    first.pop("elapsed_s")
    assert again == first  # the same report, mesh errors included
    assert [m["frequency_hz"] for m in fresh["modes"]] == pytest.approx([m["frequency_hz"] for m in first["modes"]],
                                                                        rel=1e-9)
    code, _, err = _modes(args + ["--json", "--no-mesh-error"])  # progress goes to stderr; --json silences it
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()) as e:
        main(["modes", *args, "--no-mesh-error"])
    assert "from the cache" in e.getvalue()


def test_mindlin_stage_round_trip(tmp_path):
    """A Mindlin stage is cached too: the hit has the same modes, and its rebuilt Argyris and shear bases
    evaluate w and the rotations identically (the reduced models of ``analyse`` use both)."""
    from discsqueal.fem.mindlin import MindlinModes, mindlin_evaluation

    store = FECache(tmp_path)
    first = solve_fe(GEOMETRY, mesh_settings=COARSE, band_hz=BAND, plate_theory="mindlin", cache=store)
    assert isinstance(first.fe_modes, MindlinModes) and "cache" not in first.timings
    kirchhoff_key = cache_key(geometry_key(GEOMETRY, COARSE, BAND, "argyris"), 3)
    assert not store.path(kirchhoff_key).exists()  # a Mindlin entry is not a Kirchhoff one
    again = solve_fe(GEOMETRY, mesh_settings=COARSE, band_hz=BAND, plate_theory="mindlin", cache=FECache(tmp_path))
    assert again.timings["cache"] == "hit" and again.plate_theory == "mindlin"
    fm, fm0 = again.fe_modes, first.fe_modes
    assert isinstance(fm, MindlinModes) and not fm.basis.built and not fm.shear_basis.built
    np.testing.assert_array_equal(fm.omega, fm0.omega)
    np.testing.assert_array_equal(fm.vectors, fm0.vectors)
    assert (fm.element, fm.shear_factor, fm.ndofs, fm.n_free) == (fm0.element, fm0.shear_factor, fm0.ndofs, fm0.n_free)
    assert repr(again.table) == repr(first.table)
    pts = np.array([[0.1, -0.12, 0.0, 0.13], [0.02, 0.05, -0.14, 0.0]])
    for name in ("W", "THETA_X", "THETA_Y", "THETA_X_DY"):
        np.testing.assert_allclose(getattr(mindlin_evaluation(fm, pts), name) @ fm.vectors,
                                   getattr(mindlin_evaluation(fm0, pts), name) @ fm0.vectors, rtol=0, atol=1e-12)
    # a stage of the other theory on the same inputs is solved, not read from the Mindlin entry
    k = solve_fe(GEOMETRY, mesh_settings=COARSE, band_hz=BAND, plate_theory="kirchhoff", cache=FECache(tmp_path))
    assert "cache" not in k.timings and not isinstance(k.fe_modes, MindlinModes)
