"""Study files: validation (one line per problem, naming file and key), draws, confidence intervals."""

import math
from pathlib import Path

import numpy as np
import pytest

from discsqueal.cli import main
from discsqueal.errors import FileFormatError
from discsqueal.files.study import loads_study, read_study
from discsqueal.study import clopper_pearson_interval, wilson_interval
from discsqueal.study.sampling import apply_geometry, draw, sample_conditions, variables

ROOT = Path(__file__).resolve().parents[1]
DISC = ROOT / "examples/discs/five_bolt.toml"
COND = ROOT / "examples/conditions/paper_pad.toml"

BASE = f"""
[study]
disc = "{DISC}"
conditions = "{COND}"
samples = 4
seed = 7

[[sweep]]
parameter = "friction"
values = [0.3, 0.5]

[[tolerance]]
kind = "hole_position"
dr_mm = {{ distribution = "normal", sd = 0.1 }}
dtheta_deg = {{ distribution = "uniform", low = -0.2, high = 0.2 }}

[[tolerance]]
kind = "thickness_harmonic"
order = 2
relative_amplitude = {{ distribution = "normal", sd = 0.001 }}
phase_deg = {{ distribution = "uniform", low = 0, high = 360 }}

[[tolerance]]
kind = "point_mass"
r_mm = 140
theta_deg = {{ distribution = "uniform", low = 0, high = 360 }}
mass_g = {{ distribution = "uniform", low = 1, high = 20 }}

[[tolerance]]
kind = "conditions"
pre_stress_Pa = {{ distribution = "normal", sd = 5e4 }}
"""


def test_base_study_parses():
    st = loads_study(BASE, "base.toml")
    assert st.n_samples == 8 and st.grid == ({"friction": 0.3}, {"friction": 0.5})
    names = [v.name for v in variables(st)]
    assert len(names) == 5 * 2 + 2 + 2 + 1
    assert names[:2] == ["pattern0.hole0.dr_mm", "pattern0.hole0.dtheta_deg"] and names[-1] == "pre_stress_Pa"
    pre = dict(st.tolerances[3].fields)["pre_stress_Pa"]
    assert pre.kind == "normal" and pre.a == 8e5  # mean defaults to the nominal value


def test_examples_validate(capsys):
    for p in sorted((ROOT / "examples/studies").glob("*.toml")):
        assert main(["study", str(p), "--check"]) == 0, p
        assert "valid" in capsys.readouterr().out


def test_draws_are_per_replicate_streams():
    st = loads_study(BASE, "base.toml")
    d = draw(st, 2)
    rng = np.random.default_rng(np.random.SeedSequence(7).spawn(4)[2])
    assert d["pattern0.hole0.dr_mm"] == rng.normal(0.0, 0.1)
    more = loads_study(BASE.replace("samples = 4", "samples = 9"), "base.toml")
    assert draw(more, 2) == d  # a replicate's draws do not depend on how many there are
    assert draw(st, 1) != d


def test_draws_applied_to_geometry_and_conditions():
    st = loads_study(BASE, "base.toml")
    d = draw(st, 0)
    g = apply_geometry(st, d)
    assert g.bolt_patterns[0].position_deviations[3] == pytest.approx(
        (d["pattern0.hole3.dr_mm"] * 1e-3, math.radians(d["pattern0.hole3.dtheta_deg"])))
    assert g.thickness_harmonics[-1].order == 2 and len(g.point_masses) == 1
    assert g.point_masses[0].mass == pytest.approx(d["point_mass2.mass_g"] * 1e-3)
    c = sample_conditions(st, d, st.grid[1])
    assert c.contact.friction == 0.5 and c.contact.pre_stress == d["pre_stress_Pa"]
    assert st.geometry.bolt_patterns[0].position_deviations == ()  # nominal unchanged


@pytest.mark.parametrize("old, new, where", [
    ("seed = 7", "seed = -1", "[study].seed"),
    ("seed = 7\n", "", "[study].seed: missing key"),
    ("samples = 4", "samples = 0", "[study].samples"),
    ("samples = 4", "samples = 4\nsamlpes = 3", "[study].samlpes: unknown key"),
    ('kind = "hole_position"', 'kind = "hole_positon"', "[[tolerance]][0].kind"),
    ('kind = "hole_position"', 'kind = "hole_position"\npattern = 2', "[[tolerance]][0].pattern"),
    ('distribution = "normal", sd = 0.1', 'distribution = "normal", sd = -0.1', "[[tolerance]][0].dr_mm.sd"),
    ('distribution = "normal", sd = 0.1', 'distribution = "gauss", sd = 0.1', "[[tolerance]][0].dr_mm.distribution"),
    ("low = -0.2, high = 0.2", "low = 0.2, high = -0.2", "[[tolerance]][0].dtheta_deg: needs low < high"),
    ('r_mm = 140\n', "", "[[tolerance]][2].r_mm: missing key"),
    ('mass_g = { distribution = "uniform", low = 1, high = 20 }', 'mass_g = { distribution = "normal", sd = 2 }',
     "[[tolerance]][2].mass_g.mean"),
    ('parameter = "friction"', 'parameter = "fiction"', "[[sweep]][0].parameter"),
    ("values = [0.3, 0.5]", "values = [0.3, -0.5]", "[[sweep]][0].values: friction = -0.5"),
    ("values = [0.3, 0.5]", "values = [0.3, 0.5]\nstart = 0", "[[sweep]][0]: give either values"),
    ("pre_stress_Pa = {", "friction = 0.4\npre_stress_Pa = {", "[[tolerance]][3].friction: is already set by [[sweep]][0]"),
    ("[study]", "[outputs]\nfigures = [\"pie\"]\n\n[study]", "[outputs].figures: unknown figure 'pie'"),
    ("[study]", "[outputs]\ninterval = \"exact\"\n\n[study]", "[outputs].interval"),
    ("[study]", "[analysis]\nband_hz = [5000, 4000]\n\n[study]", "[analysis].band_hz"),
    ("[study]", "[mesh]\nsize_mm = -3\n\n[study]", "mesh.size"),
    ("[study]", "[grid]\n\n[study]", "grid: unknown section"),
])
def test_each_problem_is_one_line_naming_file_and_key(old, new, where):
    assert old in BASE
    with pytest.raises(FileFormatError) as e:
        loads_study(BASE.replace(old, new, 1), "bad.toml")
    msg = str(e.value)
    assert msg.startswith("bad.toml: ") and where in msg and "\n" not in msg, msg


def test_missing_disc_file_and_cli_exit_2(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text(BASE.replace(str(DISC), "nowhere.toml"), encoding="utf-8")
    with pytest.raises(FileFormatError, match="nowhere.toml: cannot read disc file"):
        read_study(p)
    assert main(["study", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("discsqueal study: error: ") and err.count("\n") == 1


def test_missing_dask_gives_one_line(monkeypatch, capsys, tmp_path):
    import sys

    p = tmp_path / "s.toml"
    p.write_text(BASE, encoding="utf-8")
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    assert main(["study", str(p), "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "dask[distributed]" in err and err.count("\n") == 1


def test_intervals_literature_values():
    # Wilson: 0/10 -> [0, 0.2775]; 5/10 -> [0.2366, 0.7634] (Brown, Cai & DasGupta 2001, Table style values)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.27753), abs=1e-5)
    assert wilson_interval(5, 10) == pytest.approx((0.23659, 0.76341), abs=1e-5)
    # Clopper-Pearson 0/10: upper = 1 - 0.025**(1/10); 10/10 symmetric
    assert clopper_pearson_interval(0, 10) == pytest.approx((0.0, 1 - 0.025 ** 0.1))
    assert clopper_pearson_interval(10, 10) == pytest.approx((0.025 ** 0.1, 1.0))
    lo, hi = clopper_pearson_interval(3, 20, 0.9)
    wl, wh = wilson_interval(3, 20, 0.9)
    assert lo < wl < 0.15 < wh < hi  # the exact interval is the wider one here
    assert all(math.isnan(x) for x in wilson_interval(0, 0))
