"""The command line, called as ``main([...])`` (meshio's habit)."""

import json

import pytest

from discsqueal.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def test_modes_json_table2(capsys):
    code, out, err = run(capsys, "modes", "--json")
    assert code == 0
    data = json.loads(out)
    modes = {(m["n"], m["m"]): m["frequency_hz"] for m in data["modes"]}
    assert set(n for n, _ in modes) == set(range(9))
    assert [round(modes[(n, 0)]) for n in range(1, 8)] == [1012, 1366, 2673, 4629, 7089, 10022, 13418]


def test_modes_table(capsys):
    code, out, _ = run(capsys, "modes", "--n-max", "3")
    assert code == 0 and "frequency [Hz]" in out and "1365.62" in out


def test_stability_json(capsys):
    code, out, err = run(capsys, "stability", "--n", "4", "--mu", "0.3", "--split", "0.2", "--json", "--readings", "paper")
    assert code == 0, err
    d = json.loads(out)
    assert set(["spectral_radius", "floquet_exponent", "multipliers", "verdict"]) <= set(d)
    assert "stable" not in d  # one verdict, not two
    assert len(d["multipliers"]) == 4 and len(d["multipliers"][0]) == 2
    assert d["floquet_exponent"] > 0 and d["verdict"] == "unstable"  # n = 4, mu = 0.3 is unstable (paper readings)
    code, out, _ = run(capsys, "stability", "--n", "2", "--mu", "0.5", "--json")
    assert json.loads(out)["verdict"] == "stable"  # n = 1..3 are stable at mu = 0.5


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["stability", "--n", "4", "--mu", "-0.1"], "--mu = -0.1"),
        (["stability", "--n", "4", "--friction", "-0.1"], "--friction = -0.1"),
        (["stability", "--n", "0"], "n = 0"),
        (["stability", "--n", "4", "--split", "150"], "--split"),
        (["stability", "--n", "4", "--angle-deg", "400"], "--angle-deg"),
        (["stability", "--n", "4", "--steps", "0"], "steps"),
        (["stability", "--n", "4", "--method", "euler"], "method"),
        (["stability", "--n", "4", "--readings", "tuned"], "readings"),
        (["stability", "--n", "4", "--contact-inner-mm", "10"], "contact.inner_radius"),
        (["stability", "--n", "4", "--speed", "0"], "--speed = 0 rad/s"),
        (["stability", "--n", "four"], "invalid int"),
        (["stability"], "--n"),
        (["map", "--n", "4", "--x", "split:0:1"], "--x"),
        (["map", "--n", "4", "--y", "speed:0:1:3"], "--y"),
        (["frobnicate"], "invalid choice"),
        (["modes", "--preset", "nope"], "preset"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(capsys, argv, needle, tmp_path):
    code, out, err = run(capsys, *argv, *(["--out", str(tmp_path / "o")] if argv[0] == "map" else []))
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert needle in lines[0]
    assert "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_map_writes_netcdf_and_png(capsys, tmp_path):
    code, out, err = run(capsys, "map", "--n", "5", "--x", "split:0:1:3", "--y", "friction:0.1:0.9:3",
                         "--steps", "180", "--out", str(tmp_path), "--json")
    assert code == 0, err
    d = json.loads(out)
    assert (tmp_path / "map_n5_split_friction.nc").exists()
    assert (tmp_path / "map_n5_split_friction.png").stat().st_size > 1000
    assert 0.0 <= d["unstable_fraction"] <= 1.0
    assert not list(tmp_path.glob(".*"))  # no temporary files left


@pytest.mark.slow
def test_reproduce_quick(capsys, tmp_path):
    code, out, err = run(capsys, "reproduce", "--quick", "--out", str(tmp_path), "--json", "--quiet",
                         "--report", str(tmp_path / "reproduction.html"))
    assert code == 0, err
    html = (tmp_path / "reproduction.html").read_text()
    assert "Table 2" in html and html.count('src="data:image/png;base64,') >= 10 and "http" not in html.split("<body>")[1]
    s = json.loads(out)
    assert all(r["rounded_equal"] for r in s["table2"])
    for name in ("table2.csv", "fig3_convergence.png", "fig4_n4.png", "fig4_boundaries.png", "fig5_n7.png", "fig6_n6.png", "maps.nc", "summary.json"):
        assert (tmp_path / name).exists(), name
    mins = {r["n"]: r["split_at_min"] for r in s["fig4"]["paper"]}
    assert 0.5 <= mins[4] <= 0.8  # paper: near 0.7 %
    assert all(x < 0 for x in s["n1_3_max_exponent_mu05"]["paper"])


def test_every_command_help_renders(capsys):
    """``--help`` of every command prints (a ``%`` in a help text once crashed ``map --help``)."""
    from discsqueal.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(getattr(a, "choices", None), dict))
    for name in sub.choices:
        try:
            code = main([name, "--help"])
        except SystemExit as ex:
            code = ex.code
        assert code == 0, name
        assert "usage: discsqueal " + name in capsys.readouterr().out
