"""The README's Python block and quick-start commands run, and print what the README says."""

import contextlib
import io
import re
import shlex
from pathlib import Path

import pytest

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


QUICK_ANALYSIS = "\n[analysis]\nband_hz = [4000, 7130]\nsteps = 180\ncritical_friction = false\nn_mode = false\nmesh_error = false\n"


#: analyse's [analysis] in the test: the doublets n = 4, 5 and a two-rung N-mode ladder (the full band and the
#: ladder up to 3x its top take tens of minutes with the default Mindlin plate)
LADDER_ANALYSIS = ("\n[analysis]\nband_hz = [3500, 7500]\nsteps = 720\ncritical_friction = true\nn_mode = true\n"
                   "ladder = [1.0, 1.15]\nmesh_error = false\n")


def _quick_conditions(path: str, tmp_path: Path, analysis: str = QUICK_ANALYSIS) -> str:
    """The same contact and operation with a short [analysis] (default: two doublets, no ladder, for compare)."""
    text = (ROOT / path).read_text().split("[analysis]")[0]
    out = tmp_path / ("quick_" + Path(path).name)
    out.write_text(text + analysis)
    return str(out)


def _small_study(path: str, tmp_path: Path, samples: int = 2) -> str:
    """The same study with 2 samples and absolute file names (the command is unchanged, only shorter)."""
    src = ROOT / path
    text = src.read_text()
    for key in ("disc", "conditions"):
        m = re.search(rf'(?m)^{key} = "(.*?)"', text)
        text = text.replace(m.group(0), f'{key} = "{(src.parent / m.group(1)).resolve().as_posix()}"')
    text = re.sub(r"(?m)^samples = \d+", f"samples = {samples}", text)
    out = tmp_path / src.name
    out.write_text(text)
    return str(out)


def _commands(prefix: str = "discsqueal ") -> list[str]:
    return [l.split("#")[0].strip() for b in _blocks("") for l in b.splitlines() if l.startswith(prefix)]


def _redirect(argv: list[str], tmp_path: Path) -> list[str]:
    """Output files and folders into tmp_path (same names)."""
    argv = list(argv)
    for flag in ("--out", "--figure", "--vtu", "--report"):
        if flag in argv:
            argv[argv.index(flag) + 1] = str(tmp_path / argv[argv.index(flag) + 1])
    return argv


def test_readme_commands_run(tmp_path, capsys):
    cmds = _commands()
    assert {c.split()[1] for c in cmds} >= {"modes", "stability", "map", "analyse", "compare", "reproduce", "study"}
    for c in cmds:
        argv = shlex.split(c)[1:]
        if argv[0] in ("reproduce", "study"):
            continue  # reproduce (quick): tests/test_cli.py::test_reproduce_quick; study: the tests below
        argv = _redirect(argv, tmp_path)
        if argv[0] == "map":
            argv = [a.replace(":41", ":5") for a in argv]  # same command, coarser grid
        if argv[0] in ("compare", "analyse"):
            analysis = QUICK_ANALYSIS if argv[0] == "compare" else LADDER_ANALYSIS
            argv = [_quick_conditions(a, tmp_path, analysis) if a.startswith("examples/conditions/") else a for a in argv]
        argv = [_coarse_copy(a, tmp_path) if a.startswith("examples/discs/") else a for a in argv]
        assert main(argv) == 0, c
    assert (tmp_path / "results" / "five_bolt.nc").exists()
    assert (tmp_path / "five_bolt.html").read_text().startswith("<!DOCTYPE html>")
    assert (tmp_path / "doublets.png").exists() and (tmp_path / "modes.vtu").exists()
    capsys.readouterr()


def _study_commands() -> list[list[str]]:
    return [shlex.split(c)[1:] for c in _commands() if c.split()[1] == "study"]


def test_readme_study_then_resume_with_the_same_out(tmp_path, capsys):
    """The README's first study command, then its --resume: the second computes nothing (same --out folder)."""
    first, resume = [a for a in _study_commands() if "--scheduler" not in a]
    assert "--resume" in resume and first[first.index("--out") + 1] == resume[resume.index("--out") + 1]
    study = _small_study(first[1], tmp_path)
    assert main(_redirect([first[0], study, *first[2:]], tmp_path)) == 0
    out = capsys.readouterr().out
    assert "(0 from the journal, 2 computed" in out
    assert (tmp_path / "five_bolt_tolerance.html").read_text().count("P(unstable)") >= 2
    assert main(_redirect([resume[0], study, *resume[2:]], tmp_path)) == 0
    assert "(2 from the journal, 0 computed" in capsys.readouterr().out


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_readme_dask_example(tmp_path, capsys):
    """The README's Dask lines as written (a free port instead of 8786): scheduler, worker, then the study on it."""
    import subprocess
    import sys
    import time

    dask_lines = _commands("dask ")
    assert [l.split()[1] for l in dask_lines] == ["scheduler", "worker"]
    port = str(_free_port())
    (study_cmd,) = [a for a in _study_commands() if "--scheduler" in a]
    procs = []
    try:
        for line in dask_lines:
            argv = [a.replace("8786", port) for a in shlex.split(line.rstrip("&").strip())]
            exe = str(Path(sys.executable).with_name("dask"))
            procs.append(subprocess.Popen([exe if Path(exe).exists() else "dask", *argv[1:]], cwd=tmp_path,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            time.sleep(1)
        from distributed import Client

        with Client(f"tcp://127.0.0.1:{port}", timeout="60s") as c:  # the README starts them first: wait as a user would
            c.wait_for_workers(2, timeout=120)
        argv = _redirect([study_cmd[0], _small_study(study_cmd[1], tmp_path), *study_cmd[2:]], tmp_path)
        argv = [a.replace("8786", port) for a in argv]
        assert main(argv) == 0
        assert "on dask x 2" in capsys.readouterr().out
    finally:
        for p in procs[::-1]:
            p.terminate()
            p.wait(timeout=30)


def test_study_without_a_scheduler_says_what_to_start(tmp_path, capsys, monkeypatch):
    (study_cmd,) = [a for a in _study_commands() if "--scheduler" in a]
    argv = _redirect([study_cmd[0], _small_study(study_cmd[1], tmp_path), *study_cmd[2:], "--connect-timeout", "2"], tmp_path)
    argv = [a.replace("8786", str(_free_port())) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "dask scheduler" in err and "dask worker" in err


def test_install_and_test_commands_match_ci():
    ci = (Path(__file__).resolve().parents[1] / ".ci" / "run").read_text()
    blocks = [b.strip() for b in _blocks("")]
    assert 'python -m pip install -e ".[test]"' in blocks
    assert "python -m pytest -q" in blocks
    assert "python -m pytest -q" in ci and '-e ".[test]"' in ci
