"""The README's Python block and quick-start commands run, and print what the README says."""

import contextlib
import io
import re
import shlex
from pathlib import Path

from discsqueal.cli import main

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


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


def test_quick_start_commands_run(tmp_path, capsys):
    cmds = [l.split("#")[0].strip() for b in _blocks("") for l in b.splitlines() if l.startswith("discsqueal ")]
    assert any(c.startswith("discsqueal map") for c in cmds)
    for c in cmds:
        argv = shlex.split(c)[1:]
        if argv[0] == "reproduce":
            continue  # run (quick) by tests/test_cli.py::test_reproduce_quick
        if "--out" in argv:
            argv[argv.index("--out") + 1] = str(tmp_path / "out")
        if argv[0] == "map":
            argv = [a.replace(":41", ":5") for a in argv]  # same command, coarser grid
        assert main(argv) == 0, c
    capsys.readouterr()


def test_install_and_test_commands_match_ci():
    ci = (Path(__file__).resolve().parents[1] / ".ci" / "run").read_text()
    blocks = [b.strip() for b in _blocks("")]
    assert 'python -m pip install -e ".[test]"' in blocks
    assert "python -m pytest -q" in blocks
    assert "python -m pytest -q" in ci and '-e ".[test]"' in ci
