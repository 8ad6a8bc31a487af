"""Writing results: atomically (temporary file in the same folder, then rename).

An interrupted run never leaves a half-written file: the target either keeps
its old content or gets the complete new one.  netCDF goes through xarray (the
ecosystem's convention for labelled sweep results), imported here only.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Iterator

import numpy as np


#: Figure formats :func:`save_figure` writes (matplotlib's, by file suffix).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")


def _umask() -> int:
    old = os.umask(0o022)
    os.umask(old)
    return old


def check_output_folder(path: str | os.PathLike, flag: str = "--out") -> Path:
    """Refuse, before any work, an output folder that is a file or cannot be created or written.

    Creates nothing: the nearest existing ancestor must be a writable folder.
    """
    from .errors import InputError

    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{flag} {p}: is a file, not a folder")
    missing = []
    q = p
    while not q.exists() and q.parent != q:
        missing.append(q)
        q = q.parent
    if not q.is_dir():
        raise InputError(f"{flag} {p}: cannot be created ({q} is a file, not a folder)")
    made: list[Path] = []
    try:  # try it (os.access says yes to root everywhere), then take back what was made
        for m in reversed(missing):
            m.mkdir()
            made.append(m)
        fd, probe = tempfile.mkstemp(prefix=".discsqueal-probe.", dir=p)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise InputError(f"{flag} {p}: cannot be written ({e.strerror or e})") from None
    finally:
        for m in reversed(made):
            with contextlib.suppress(OSError):
                m.rmdir()
    return p


def check_output_file(path: str | os.PathLike, flag: str, suffixes: tuple[str, ...]) -> Path:
    """Refuse, before any work, an output file of an unknown kind or in a folder that cannot be written."""
    from .errors import InputError

    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise InputError(f"{flag} {p}: unknown file type {p.suffix or '(no suffix)'!r} (known: {', '.join(suffixes)})")
    if p.is_dir():
        raise InputError(f"{flag} {p}: is a folder, not a file")
    check_output_folder(p.parent if str(p.parent) else Path("."), flag=f"{flag} {p}: folder")
    return p


class FolderLock:
    """An exclusive lock on an output folder (``.discsqueal.lock``, :func:`fcntl.flock`) for the life of a run.

    A second run on the same folder is refused at once; the lock goes with the
    process (a killed run leaves no stale lock: the kernel releases it), and a
    clean exit removes the lock file.
    """

    NAME = ".discsqueal.lock"

    def __init__(self, folder: str | os.PathLike) -> None:
        self.path = Path(folder) / self.NAME
        self._fh: Any = None

    def acquire(self) -> "FolderLock":
        import fcntl

        from .errors import InputError

        self.path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(self.path, "a+", encoding="utf-8")
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            who = fh.read().strip() or "?"
            fh.close()
            raise InputError(f"{self.path.parent}: in use by another run (pid {who}); wait for it or use another --out") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        self._fh = fh
        return self

    def release(self) -> None:
        if self._fh is not None:
            with contextlib.suppress(FileNotFoundError):
                self.path.unlink()
            self._fh.close()
            self._fh = None

    def __enter__(self) -> "FolderLock":
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def remove_temporaries(folder: str | os.PathLike, names: tuple[str, ...]) -> list[Path]:
    """Remove the temporary files :func:`atomic_path` leaves when killed (``.NAME.XXXXXXXX...``) of ``names``."""
    removed = []
    f = Path(folder)
    if not f.is_dir():
        return removed
    for p in f.iterdir():
        if p.is_file() and any(p.name.startswith(f".{n}.") for n in names):
            p.unlink()
            removed.append(p)
    return removed


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success.

    On any exception the temporary file is removed and ``path`` is untouched.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix or target.suffix or ".tmp", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp makes 0600: give the file the mode the umask says
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write text atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
    return Path(path)


def to_jsonable(obj: Any) -> Any:
    """numpy scalars/arrays and complex numbers to plain JSON types."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (complex, np.complexfloating)):
        return [float(obj.real), float(obj.imag)]
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if np.isfinite(x) else (None if np.isnan(x) else ("inf" if x > 0 else "-inf"))
    return obj


def dumps_json(obj: Any) -> str:
    return json.dumps(to_jsonable(obj), indent=2, sort_keys=False)


def write_json(path: str | os.PathLike, obj: Any) -> Path:
    return write_text(path, dumps_json(obj) + "\n")


def write_netcdf(path: str | os.PathLike, dataset: Any) -> Path:
    """Write an ``xarray.Dataset`` atomically (netCDF4 engine)."""
    with atomic_path(path, suffix=".nc") as tmp:
        dataset.to_netcdf(tmp, engine="netcdf4")
    return Path(path)


def save_figure(path: str | os.PathLike, fig: Any, dpi: int = 150) -> Path:
    """Save a matplotlib figure atomically."""
    target = Path(path)
    with atomic_path(target, suffix=target.suffix) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format=target.suffix.lstrip(".") or "png")
    return target
