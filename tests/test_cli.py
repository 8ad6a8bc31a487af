"""The command line, called as ``main([...])`` (meshio's habit)."""

import json

import pytest

from discsqueal.cli import main

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"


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
        (["analyse", str(EXAMPLES / "discs/five_bolt.toml"), str(EXAMPLES / "conditions/paper_pad.toml"), "--workers",
          "0"], "--workers = 0"),
        (["analyse", str(EXAMPLES / "discs/five_bolt.toml"), str(EXAMPLES / "conditions/paper_pad.toml"), "--workers",
          "999"], "--workers = 999 exceeds"),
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
    # the progress lines of a fresh map: done and finished, never "already done (journal)" (there is no journal)
    code, out, err = run(capsys, "map", "--n", "4", "--x", "split:0:1:3", "--y", "friction:0.1:0.9:3",
                         "--out", str(tmp_path / "again"))
    assert code == 0 and "already done" not in err and "9/9 done" in err and "finished" in err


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


def test_implausible_friction_warns_in_one_line(capsys, tmp_path):
    """A friction coefficient inside the valid range [0, 10] but above 2 (brake pads run at 0.3-0.6): computed,
    with one warning line naming the flag, the value and the bound; 0.7 gives none.  The same from a map axis
    and from a conditions file."""
    code, out, err = run(capsys, "stability", "--n", "5", "--split", "0.2", "--friction", "7", "--json")
    assert code == 0 and json.loads(out)["floquet_exponent"] > 0
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "warning: --friction = 7 is above 2" in lines[0]
    code, out, err = run(capsys, "stability", "--n", "5", "--split", "0.2", "--friction", "0.7", "--json")
    assert code == 0 and "warning" not in err
    code, out, err = run(capsys, "map", "--n", "5", "--x", "split:0:1:2", "--y", "friction:0:3:2",
                         "--out", str(tmp_path / "m"))
    assert code == 0 and err.count("warning:") == 1 and "friction = 3 is above 2" in err
    from pathlib import Path

    from discsqueal.errors import PlausibilityWarning
    from discsqueal.files.conditions import read_conditions

    text = (Path(__file__).resolve().parents[1] / "examples/conditions/paper_pad.toml").read_text()
    lines = [("friction = 7" if ln.startswith("friction =") else ln) for ln in text.splitlines()]
    f = tmp_path / "c.toml"
    f.write_text("\n".join(lines) + "\n")
    with pytest.warns(PlausibilityWarning, match=r"c\.toml: \[contact\]\.friction = 7 is above 2"):
        cond = read_conditions(str(f))
    assert cond.contact.friction == 7.0
