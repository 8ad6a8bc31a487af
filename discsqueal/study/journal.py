"""The study journal: one JSON line per finished sample, fsync'ed as it is written.

The first line is a header naming the study's fingerprint
(:meth:`~discsqueal.study.design.Study.fingerprint`) and its number of
samples; every further line is one sample record (``{"i": index, ...}``).
A run killed mid-write leaves at most one torn last line, which
:func:`open_journal` drops on resume.  Floats are written with ``repr``
precision (Python's ``json``), so a resumed study reads back exactly the
numbers an uninterrupted one holds in memory.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from ..errors import DiscsquealError

FORMAT = "discsqueal-study-journal"
VERSION = 1


class JournalError(DiscsquealError):
    """A journal that does not belong to the study, or a study folder already in use."""


class Journal:
    """An open, append-only journal (use :func:`open_journal`)."""

    def __init__(self, path: Path, fh: Any) -> None:
        self.path = path
        self._fh = fh

    def append(self, record: dict[str, Any]) -> None:
        """Write one record durably (flush + fsync) before returning."""
        self._fh.write(json.dumps(record, separators=(",", ":")) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        self._fh.close()

    def __enter__(self) -> "Journal":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _header(fingerprint: str, n_samples: int) -> dict[str, Any]:
    return {"format": FORMAT, "version": VERSION, "fingerprint": fingerprint, "samples": n_samples}


def read_journal(path: str | os.PathLike) -> tuple[dict[str, Any], dict[int, dict[str, Any]], int]:
    """Header, records by sample index (first record of an index wins) and the byte length of the intact part."""
    data = Path(path).read_bytes()
    end = data.rfind(b"\n") + 1  # a torn last line (no newline) is dropped
    lines = data[:end].decode("utf-8").splitlines()
    if not lines:
        return {}, {}, 0
    try:
        header = json.loads(lines[0])
    except json.JSONDecodeError:
        raise JournalError(f"{path}: not a study journal (unreadable header)") from None
    if header.get("format") != FORMAT:
        raise JournalError(f"{path}: not a study journal")
    records: dict[int, dict[str, Any]] = {}
    for k, line in enumerate(lines[1:], start=2):
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            raise JournalError(f"{path}: line {k} is corrupt") from None
        records.setdefault(int(rec["i"]), rec)
    return header, records, end


def open_journal(path: str | os.PathLike, fingerprint: str, n_samples: int, *, resume: bool = False,
                 restart: bool = False) -> tuple[Journal, dict[int, dict[str, Any]]]:
    """Open the journal for appending and return it with the records already in it.

    Parameters
    ----------
    path
        Journal file (``<out>/journal.jsonl``).
    fingerprint, n_samples
        Of the study; a resumed journal must match both.
    resume
        Continue an existing journal.  Without it an existing journal is an
        error (unless ``restart``), so that no finished work is overwritten by accident.
    restart
        Discard an existing journal and start afresh.

    Raises
    ------
    JournalError
        Existing journal without ``resume``/``restart``, or one from a different study.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    records: dict[int, dict[str, Any]] = {}
    if p.exists() and p.stat().st_size > 0 and not restart:
        if not resume:
            raise JournalError(f"{p}: a journal of an earlier run exists; continue it with --resume or discard it with --restart")
        header, records, end = read_journal(p)
        if header and header.get("fingerprint") != fingerprint:
            raise JournalError(f"{p}: the journal belongs to a different study (the study file, disc or conditions changed); "
                               "use --restart or another --out folder")
        if header:
            with open(p, "r+b") as fh:  # drop a torn last line before appending
                fh.truncate(end)
                fh.flush()
                os.fsync(fh.fileno())
            fh = open(p, "a", encoding="utf-8")
            return Journal(p, fh), records
    fh = open(p, "w", encoding="utf-8")
    j = Journal(p, fh)
    j.append(_header(fingerprint, n_samples))
    return j, records
