"""Command line: ``discsqueal <command> ...``, thin commands over the library (one module per command).

Every command that reports numbers takes ``--json`` and then prints exactly one
JSON object on stdout.  Bad input exits with status 2 and one line on stderr.
"""

from __future__ import annotations

import sys
from typing import Sequence

from ..errors import DiscsquealError
from . import analyse, compare, modes, reproduce, stability, study
from .common import Parser

__all__ = ["build_parser", "main"]


def build_parser() -> Parser:
    from .. import __version__

    p = Parser(prog="discsqueal", description="Brake squeal of slightly asymmetric rotating discs.")
    p.add_argument("--version", action="version", version=f"discsqueal {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=Parser, required=True)
    modes.add_parser(sub)
    stability.add_parsers(sub)
    analyse.add_parser(sub)
    compare.add_parser(sub)
    reproduce.add_parser(sub)
    study.add_parser(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage errors (2) and --help (0), as return codes for main([...])
        return int(exc.code or 0)
    args.argv = list(sys.argv[1:] if argv is None else argv)  # the command line, for reports
    import warnings

    from ..files.limits import allowing_large
    from ..files.plausibility import PlausibilityWarning

    def one_line(message, category, *rest, **kw):  # noqa: ANN001 - warnings.showwarning's signature
        if issubclass(category, PlausibilityWarning):
            print(f"discsqueal {args.command}: warning: {message}", file=sys.stderr, flush=True)
        else:
            previous(message, category, *rest, **kw)

    previous = warnings.showwarning
    try:
        with allowing_large(bool(getattr(args, "allow_large", False))), warnings.catch_warnings():
            warnings.showwarning = one_line
            warnings.simplefilter("always", PlausibilityWarning)
            return int(args.func(args) or 0)
    except DiscsquealError as exc:
        msg = str(exc).replace("\n", " ")
        print(f"discsqueal {args.command}: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"discsqueal {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
