"""The README's Python block and quick-start commands run, and print what the README says."""

import contextlib
import io
import re
import shlex
from pathlib import Path

from discsqueal.cli import main

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def _blocks(lang: str) -> list[str]:
    """Fenced code blocks of the README with the given info string ("" for plain fences)."""
    blocks, current, info = [], None, None
    for line in README.splitlines():
        if line.startswith("```"):
            if current is None:
                current, info = [], line[3:].strip()
            else:
                if info == lang:
                    blocks.append("\n".join(current) + "\n")
                current = None
        elif current is not None:
            current.append(line)
    return blocks


def test_python_block_prints_what_its_comments_say():
    (code,) = _blocks("python")
    expected = []
    for line in code.splitlines():
        m = re.match(r"\s*print\(.*\)\s*#\s*(\(.*?\)|\S+)", line)
        if m:
            expected.append(m.group(1).rstrip(":"))
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        exec(compile(code, "README.md", "exec"), {})
    assert buf.getvalue().split("\n")[: len(expected)] == expected
    assert len(expected) == 3


ROOT = Path(__file__).resolve().parents[1]
COARSE = "\n[mesh]\nsize_mm = 30\nboundary_size_mm = 6\n"


def _coarse_copy(path: str, tmp_path: Path) -> str:
    """The same disc file with a coarse [mesh] section (the command is unchanged, only faster)."""
    text = (ROOT / path).read_text()
    text = re.sub(r"\n\[mesh\][^\[]*", "\n", text)
    out = tmp_path / Path(path).name
    out.write_text(text + COARSE)
    return str(out)


def test_readme_commands_run(tmp_path, capsys):
    cmds = [l.split("#")[0].strip() for b in _blocks("") for l in b.splitlines() if l.startswith("discsqueal ")]
    assert {c.split()[1] for c in cmds} >= {"modes", "stability", "map", "analyse", "reproduce", "study"}
    for c in cmds:
        argv = shlex.split(c)[1:]
        if argv[0] == "reproduce":
            continue  # run (quick) by tests/test_cli.py::test_reproduce_quick
        if argv[0] == "study":
            # the full example study takes minutes: here the file is validated (--check);
            # tests/test_study_run.py runs studies, on local processes and a Dask LocalCluster
            if "--scheduler" in argv or "--resume" in argv:
                continue
            argv = argv + ["--check"]
        if "--out" in argv:
            argv[argv.index("--out") + 1] = str(tmp_path / "out")
        for flag in ("--figure", "--vtu"):
            if flag in argv:
                argv[argv.index(flag) + 1] = str(tmp_path / argv[argv.index(flag) + 1])
        if argv[0] == "map":
            argv = [a.replace(":41", ":5") for a in argv]  # same command, coarser grid
        argv = [_coarse_copy(a, tmp_path) if a.startswith("examples/discs/") else a for a in argv]
        assert main(argv) == 0, c
    assert (tmp_path / "out" / "five_bolt.nc").exists()
    assert (tmp_path / "doublets.png").exists() and (tmp_path / "modes.vtu").exists()
    capsys.readouterr()


def test_install_and_test_commands_match_ci():
    ci = (Path(__file__).resolve().parents[1] / ".ci" / "run").read_text()
    blocks = [b.strip() for b in _blocks("")]
    assert 'python -m pip install -e ".[test]"' in blocks
    assert "python -m pytest -q" in blocks
    assert "python -m pytest -q" in ci and '-e ".[test]"' in ci
