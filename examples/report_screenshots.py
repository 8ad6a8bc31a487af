"""Screenshots of the HTML reports for the documentation (docs/figures/report_*.png), taken by headless Chromium.

    python examples/report_screenshots.py            # the README's commands: five_bolt + paper_pad, the tolerance study
    python examples/report_screenshots.py --quick --out /tmp/shots   # coarse and small (what the test runs)

Runs ``discsqueal analyse examples/discs/five_bolt.toml examples/conditions/paper_pad.toml --report ...`` and
``discsqueal study examples/studies/five_bolt_tolerance.toml --report ...`` (with ``--samples`` samples, default
8: the study file's 32 take long), opens each report in headless Chromium
(:func:`discsqueal.report.browser.render`), checks it (no console error, no request leaving the file) and
saves the top of the page as PNG.  ``--quick`` uses a coarse mesh, the band of n = 4 and 5 and no N-mode ladder (the full run takes tens of minutes).
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
QUICK_ANALYSIS = """
[analysis]
band_hz = [4000, 7130]
critical_friction = true
n_mode = false
mesh_error = false
"""


def _quick_inputs(work: Path) -> tuple[Path, Path, Path]:
    disc = re.sub(r"\n\[mesh\][^\[]*", "\n", (ROOT / "examples/discs/five_bolt.toml").read_text())
    (work / "five_bolt.toml").write_text(disc + "\n[mesh]\nsize_mm = 40\nboundary_size_mm = 8\n")
    cond = (ROOT / "examples/conditions/paper_pad.toml").read_text().split("[analysis]")[0]
    (work / "paper_pad.toml").write_text(cond + QUICK_ANALYSIS)
    return work / "five_bolt.toml", work / "paper_pad.toml", ROOT / "examples/studies/five_bolt_tolerance.toml"


def _small_study(study: Path, disc: Path, cond: Path, samples: int, work: Path, quick: bool) -> Path:
    text = study.read_text()
    text = re.sub(r'(?m)^disc = ".*?"', f'disc = "{disc.as_posix()}"', text)
    text = re.sub(r'(?m)^conditions = ".*?"', f'conditions = "{cond.as_posix()}"', text)
    text = re.sub(r"(?m)^samples = \d+", f"samples = {samples}", text)
    if quick:
        text = text.replace("size_mm = 30 ", "size_mm = 40 ").replace("boundary_size_mm = 6 ", "boundary_size_mm = 8 ")
    out = work / study.name
    out.write_text(text)
    return out


def shoot(html: Path, png: Path, height: int = 1500) -> None:
    from discsqueal.output import atomic_path
    from discsqueal.report.browser import render

    r = render(html, width=1200, height=height)
    if r.console_errors or r.external_requests:
        raise SystemExit(f"{html}: console errors {r.console_errors}, external requests {r.external_requests}")
    with atomic_path(png) as tmp:
        tmp.write_bytes(r.png)
    print(f"wrote {png} ({r.height_px} px page)")


def main(argv: list[str] | None = None) -> int:
    from discsqueal.cli import main as cli

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=str(ROOT / "docs" / "figures"), help="folder of the PNG screenshots")
    p.add_argument("--samples", type=int, default=8, help="study samples (the study file has 32)")
    p.add_argument("--quick", action="store_true", help="coarse mesh, short band (for the test)")
    args = p.parse_args(argv)
    out = Path(args.out)
    with tempfile.TemporaryDirectory(prefix="discsqueal-shots-") as tmp:
        work = Path(tmp)
        if args.quick:
            disc, cond, study = _quick_inputs(work)
        else:
            disc, cond = ROOT / "examples/discs/five_bolt.toml", ROOT / "examples/conditions/paper_pad.toml"
            study = ROOT / "examples/studies/five_bolt_tolerance.toml"
        html = work / "five_bolt.html"
        quiet = ["--quiet"] if args.quick else []
        if cli(["analyse", str(disc), str(cond), "--out", str(work / "results"), "--report", str(html), *quiet]) != 0:
            return 1
        shoot(html, out / "report_analyse.png")
        small = _small_study(study, disc if args.quick else ROOT / "examples/discs/five_bolt.toml",
                             cond if args.quick else ROOT / "examples/conditions/paper_pad.toml",
                             args.samples, work, args.quick)
        html = work / "five_bolt_tolerance.html"
        if cli(["study", str(small), "--out", str(work / "study"), "--report", str(html), *quiet]) != 0:
            return 1
        shoot(html, out / "report_study.png", height=1300)
    return 0


if __name__ == "__main__":
    sys.exit(main())
