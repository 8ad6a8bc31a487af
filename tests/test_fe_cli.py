"""``discsqueal modes DISC.toml``: JSON, table, VTU round trip, figure, errors (called as ``main([...])``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from discsqueal.cli import main

#: examples/discs/ring_holes.toml with a coarse [mesh] section (seconds, 8-fold sector mesh).
COARSE_MESH = """
[mesh]
size_mm = 25
boundary_size_mm = 5
hole_boundary_size_mm = 2
grading = 0.5
"""
EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "discs"


@pytest.fixture(scope="module")
def disc_file(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("disc") / "ring_holes_coarse.toml"
    p.write_text((EXAMPLES / "ring_holes.toml").read_text(encoding="utf-8") + COARSE_MESH, encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def json_run(disc_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    vtu, fig = out / "modes.vtu", out / "splits.png"
    import contextlib
    import io

    buf_out, buf_err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf_out), contextlib.redirect_stderr(buf_err):
        code = main(["modes", str(disc_file), "--n-max", "5", "--json", "--vtu", str(vtu), "--figure", str(fig)])
    return code, buf_out.getvalue(), buf_err.getvalue(), vtu, fig


def test_json_keys(json_run):
    code, out, err, _, _ = json_run
    assert code == 0, err
    data = json.loads(out)  # exactly one JSON object
    assert {"modes", "doublets", "disc", "dofs", "element"} <= set(data)
    assert data["element"] == "argyris" and data["dofs"] > 1000
    for md in data["modes"]:
        assert {"n", "m", "frequency_hz"} <= set(md)
    for d in data["doublets"]:
        assert {"n", "m", "split_percent", "orientation_deg"} <= set(d)
    freqs = [md["frequency_hz"] for md in data["modes"]]
    assert freqs == sorted(freqs)
    ns = {md["n"] for md in data["modes"] if md["m"] == 0}
    assert set(range(6)) <= ns
    # 8 ring holes: n = 4 split (2n multiple of 8), n = 1, 2, 3, 5 at the floor with orientation null
    split = {d["n"]: d for d in data["doublets"] if d["m"] == 0}
    assert split[4]["split_percent"] > 1e-2 and split[4]["orientation_deg"] is not None
    for n in (1, 2, 3, 5):
        assert split[n]["split_percent"] < 1e-6 and split[n]["orientation_deg"] is None
    assert 0.0 <= split[4]["orientation_deg"] < 45.0


def test_json_quiet_stderr(json_run):
    _, _, err, _, _ = json_run
    assert "discsqueal modes:" not in err  # no progress with --json


def test_vtu_round_trip(json_run):
    import meshio

    _, out, _, vtu, _ = json_run
    data = json.loads(out)
    m = meshio.read(vtu)
    names = sorted(k for k in m.point_data if k.startswith("mode_"))
    assert len(names) == len(data["modes"])
    md = data["modes"][3]
    assert f"mode_003_n{md['n']}_m{md['m']}" in names
    w = np.asarray(m.point_data[f"mode_003_n{md['n']}_m{md['m']}"])
    assert w.shape == (m.points.shape[0],) and np.all(np.isfinite(w)) and np.abs(w).max() > 0
    assert m.cells[0].type == "triangle"
    r = np.hypot(m.points[:, 0], m.points[:, 1])
    # the free rim is snapped to the area-preserving radius of its N-gon (meshes.gmsh_mesh.snap_factor)
    assert 0.15 < r.max() < 0.15 * (1 + 1e-4)
    assert not list(vtu.parent.glob(".*"))  # no temporary files left


def test_figure_written(json_run):
    *_, fig = json_run
    assert fig.exists() and fig.stat().st_size > 10_000
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_table_output(disc_file, capsys):
    code = main(["modes", str(disc_file), "--n-max", "2", "--quiet"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    assert "split [%]" in cap.out and "frequency [Hz]" in cap.out
    assert cap.err == ""


def test_progress_on_stderr(disc_file, capsys):
    code = main(["modes", str(disc_file), "--n-max", "1"])
    cap = capsys.readouterr()
    assert code == 0 and "discsqueal modes:" in cap.err


@pytest.mark.parametrize("content", [
    "[disc]\ninner_radius_mm = 30\n",  # missing keys
    "this is not toml = = =",
    None,  # hole cutting the outer edge
])
def test_bad_disc_file(tmp_path, capsys, content):
    p = tmp_path / "bad.toml"
    if content is None:
        text = (EXAMPLES / "ring_holes.toml").read_text(encoding="utf-8").replace("pitch_radius_mm = 115",
                                                                                  "pitch_radius_mm = 145")
        p.write_text(text, encoding="utf-8")
    else:
        p.write_text(content, encoding="utf-8")
    vtu, fig = tmp_path / "m.vtu", tmp_path / "f.png"
    code = main(["modes", str(p), "--json", "--vtu", str(vtu), "--figure", str(fig)])
    cap = capsys.readouterr()
    assert code == 2
    assert cap.out == ""
    assert len(cap.err.strip().splitlines()) == 1 and "error" in cap.err
    assert not vtu.exists() and not fig.exists()


def test_missing_file_and_bad_band(tmp_path, capsys, disc_file):
    assert main(["modes", str(tmp_path / "nope.toml"), "--json"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert main(["modes", str(disc_file), "--band-hz", "500", "100", "--json"]) == 2
    err = capsys.readouterr().err
    assert "--band-hz" in err and len(err.strip().splitlines()) == 1
    assert main(["modes", str(disc_file), "--element", "hermite", "--json"]) == 2
    assert "element" in capsys.readouterr().err


def test_export_formats(tmp_path, disc_file):
    from discsqueal.errors import FileFormatError, OptionalDependencyError
    from discsqueal.fem.eigen import solve_modes
    from discsqueal.fem.export import vertex_values, write_modes
    from discsqueal.files.disc import read_disc
    from discsqueal.meshes import mesh_disc

    df = read_disc(disc_file)
    fm = solve_modes(mesh_disc(df.geometry, df.mesh), n_modes=4)
    with pytest.raises(FileFormatError):
        write_modes(tmp_path / "modes.txt", fm)
    try:
        import h5py  # noqa: F401
    except ImportError:
        with pytest.raises(OptionalDependencyError):
            write_modes(tmp_path / "modes.xdmf", fm)
        assert not list(tmp_path.iterdir())
    import meshio

    write_modes(tmp_path / "modes.vtu", fm)
    m = meshio.read(tmp_path / "modes.vtu")
    np.testing.assert_array_equal(m.point_data["mode_002"], vertex_values(fm)[:, 2])  # exact round trip
    np.testing.assert_array_equal(m.points[:, :2], fm.basis.mesh.p.T)


def test_figure_of_chosen_doublet(disc_file, json_run, tmp_path, capsys):
    """``--doublet 4,0`` draws that doublet's two shapes (one row); the default draws the doublets of 1-16 kHz."""
    import matplotlib.image as mpimg

    fig = tmp_path / "n4.png"
    code = main(["modes", str(disc_file), "--n-max", "5", "--no-mesh-error", "--quiet", "--figure", str(fig),
                 "--doublet", "4,0"])
    assert code == 0, capsys.readouterr().err
    one_row = mpimg.imread(fig).shape[0]
    default = mpimg.imread(json_run[-1]).shape[0]
    assert default > 2.5 * one_row  # several doublets of the squeal band against one
    assert main(["modes", str(disc_file), "--n-max", "5", "--no-mesh-error", "--quiet", "--figure", str(fig),
                 "--doublet", "9,3"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--doublet 9,3" in err and "4,0" in err
    assert main(["modes", str(disc_file), "--doublet", "4,0"]) == 2
    assert "--figure" in capsys.readouterr().err
    assert main(["modes", str(disc_file), "--figure", str(fig), "--doublet", "four"]) == 2


def test_table_names_purity_and_mac_in_words(disc_file, capsys):
    assert main(["modes", str(disc_file), "--n-max", "1", "--no-mesh-error", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "where: purity = " in out and "MAC = modal assurance criterion" in out
