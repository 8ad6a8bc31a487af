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
        code = main(["modes", str(disc_file), "--n-max", "5", "--json", "--vtu", str(vtu), "--figure", str(fig),
                     "--plate-theory", "kirchhoff"])  # the pinned Kirchhoff facts below
    return code, buf_out.getvalue(), buf_err.getvalue(), vtu, fig


def test_json_keys(json_run):
    code, out, err, _, _ = json_run
    assert code == 0, err
    data = json.loads(out)  # exactly one JSON object
    assert {"modes", "doublets", "disc", "dofs", "element"} <= set(data)
    assert data["element"] == "argyris" and data["dofs"] > 1000 and data["plate_theory"] == "kirchhoff"
    # a 28 mm disc under Kirchhoff: the one-line warning (Mindlin correction of the band well above 2 %)
    assert len(data["notes"]) == 1 and "mindlin" in data["notes"][0] and "%" in data["notes"][0]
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
    code = main(["modes", str(disc_file), "--n-max", "2", "--quiet", "--plate-theory", "kirchhoff"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    assert "split [%]" in cap.out and "frequency [Hz]" in cap.out
    assert cap.err == ""


def test_progress_on_stderr(disc_file, capsys):
    code = main(["modes", str(disc_file), "--n-max", "1", "--plate-theory", "kirchhoff"])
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


def _json(argv):
    import contextlib
    import io

    buf_out, buf_err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf_out), contextlib.redirect_stderr(buf_err):
        code = main(argv)
    assert code == 0, buf_err.getvalue()
    return json.loads(buf_out.getvalue())


#: A coarse Mindlin mesh (the P2 shear field tolerates a coarse interior; fem.mindlin.DEFAULT_MESH is 60 mm).
MINDLIN_MESH = """
[mesh]
size_mm = 60
boundary_size_mm = 8
inner_boundary_size_mm = 3
hole_boundary_size_mm = 3
grading = 1.5
"""


def test_mindlin_modes_json(json_run, tmp_path):
    """``modes DISC.toml`` defaults to Mindlin; [disc] plate_theory and --plate-theory choose; JSON as for Kirchhoff."""
    disc_file = tmp_path / "ring_holes_mindlin.toml"
    disc_file.write_text((EXAMPLES / "ring_holes.toml").read_text(encoding="utf-8") + MINDLIN_MESH, encoding="utf-8")
    data = _json(["modes", str(disc_file), "--n-max", "5", "--json", "--no-mesh-error"])
    assert data["plate_theory"] == "mindlin" and data["element"] == "argyris+P2" and data["notes"] == []
    for md in data["modes"]:
        assert {"n", "m", "frequency_hz"} <= set(md)
    split = {d["n"]: d for d in data["doublets"] if d["m"] == 0}
    assert {1, 2, 3, 4, 5} <= set(split) and split[4]["split_percent"] > 1e-2  # the 8-fold selection rule holds
    assert all({"split_percent", "orientation_deg", "f_low_hz", "f_high_hz"} <= set(d) for d in data["doublets"])
    kir = {(md["n"], md["m"]): md["frequency_hz"] for md in json.loads(json_run[1])["modes"]}
    mind = {(md["n"], md["m"]): md["frequency_hz"] for md in data["modes"]}
    # Mindlin below Kirchhoff, by 9-18 % for n = 1..5 (m = 0) of the 28 mm disc (docs/thick_plates.md)
    for n in range(1, 6):
        assert 0.80 < mind[(n, 0)] / kir[(n, 0)] < 0.93, n
    # the file's key and the flag
    text = disc_file.read_text(encoding="utf-8").replace("[disc]\n", '[disc]\nplate_theory = "kirchhoff"\n', 1)
    p = tmp_path / "kirchhoff.toml"
    p.write_text(text, encoding="utf-8")
    assert _json(["modes", str(p), "--n-max", "1", "--json", "--no-mesh-error"])["plate_theory"] == "kirchhoff"
    from argparse import Namespace

    from discsqueal.cli.common import plate_theory_from

    assert plate_theory_from(Namespace(plate_theory="mindlin"), "kirchhoff", "kirchhoff") == "mindlin"  # flag first
    assert plate_theory_from(Namespace(plate_theory=None), None, "mindlin") == "mindlin"


def test_plate_theory_bad_values(tmp_path, capsys, disc_file):
    assert main(["modes", str(disc_file), "--plate-theory", "timoshenko", "--json"]) == 2
    err = capsys.readouterr().err
    assert "--plate-theory" in err and len(err.strip().splitlines()) == 1
    p = tmp_path / "bad.toml"
    p.write_text(disc_file.read_text(encoding="utf-8").replace("[disc]\n", '[disc]\nplate_theory = "thick"\n', 1),
                 encoding="utf-8")
    assert main(["modes", str(p), "--json"]) == 2
    err = capsys.readouterr().err
    assert "[disc].plate_theory" in err and "'thick'" in err and len(err.strip().splitlines()) == 1
    assert main(["modes", str(disc_file), "--element", "morley", "--plate-theory", "mindlin", "--json"]) == 2
    assert "element" in capsys.readouterr().err


def test_analytic_modes_of_the_preset_both_theories():
    k = _json(["modes", "--json", "--n-max", "4"])
    m = _json(["modes", "--json", "--n-max", "4", "--plate-theory", "mindlin"])
    assert k["plate_theory"] == "kirchhoff" and m["plate_theory"] == "mindlin"
    fk = {(r["n"], r["m"]): r["frequency_hz"] for r in k["modes"]}
    fm = {(r["n"], r["m"]): r["frequency_hz"] for r in m["modes"]}
    assert fm[(4, 0)] == pytest.approx(4052.4, abs=0.1) and fk[(4, 0)] == pytest.approx(4628.7, abs=0.1)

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
