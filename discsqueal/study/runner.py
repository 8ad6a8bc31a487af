"""Run a study: draw the samples, group them by geometry, execute, journal, report.

Sample ``i`` is replicate ``r = i % R`` at grid point ``g = i // R`` (``R`` =
``[study].samples``).  Its geometry depends on the replicate's draws only, so
the samples are grouped into tasks by
:func:`~discsqueal.analysis.fe.geometry_key`: a task is one geometry and the list
of its condition variants, solved by one worker which runs the FE stage once
(:func:`~discsqueal.analysis.pipeline.fe_stage`) and :func:`~discsqueal.analysis.pipeline.analyse`
once per variant.  Each worker process also keeps the last few FE stages in
memory (scikit-fem objects are not worth pickling).

Every finished sample goes into the journal (:mod:`~discsqueal.study.journal`)
as its task returns; a resumed run computes only the samples missing from it.
Results are ordered by sample index, so a study gives the same numbers bit for
bit on any executor with any number of workers.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..analysis.conditions import Conditions
from ..errors import DiscsquealError
from ..meshes.geometry import DiscGeometry
from ..meshes.gmsh_mesh import MeshSettings
from ..output import FolderLock, check_output_folder, remove_temporaries
from ..parameters import BrakeSystem
from ..threads import one_blas_thread
from .journal import open_journal
from .sampling import apply_geometry, draw, sample_conditions
from .design import FIGURES, Study

Progress = Callable[[int, int], None]

#: FE stages kept per worker process.
FE_CACHE_SIZE = 4

_FE_CACHE: "OrderedDict[str, Any]" = OrderedDict()
_FE_LOCK = threading.Lock()  # gmsh is not thread-safe: one FE stage at a time per process


class StudyIncompleteError(DiscsquealError):
    """Some tasks were lost (a worker died); the journal keeps the rest for ``--resume``."""


class StudyInputError(DiscsquealError):
    """A study in which no sample can succeed: every sample's input is invalid before any FE work."""


@dataclass(frozen=True)
class SampleCheck:
    """Every sample's complete input checked without FE work (:func:`check_samples`).

    ``invalid`` maps each distinct error message to the number of samples that give it.
    """

    n_samples: int
    n_valid: int
    invalid: tuple[tuple[str, int], ...]

    @property
    def n_invalid(self) -> int:
        return self.n_samples - self.n_valid

    def describe(self) -> str:
        """One line: how many samples are invalid and why (the most frequent reasons first)."""
        why = "; ".join(f"{n} x {e}" for e, n in self.invalid[:2])
        more = f"; and {len(self.invalid) - 2} other reasons" if len(self.invalid) > 2 else ""
        return f"{self.n_invalid} of {self.n_samples} samples invalid ({why}{more})"


def check_samples(study: Study) -> SampleCheck:
    """Draw every sample and check its complete input (geometry, conditions, contact on the disc), no FE work."""
    _, early, _ = plan(study)
    counts: dict[str, int] = {}
    for rec in early.values():
        counts[rec["error"]] = counts.get(rec["error"], 0) + 1
    invalid = tuple(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))
    return SampleCheck(n_samples=study.n_samples, n_valid=study.n_samples - len(early), invalid=invalid)


def require_feasible(study: Study) -> SampleCheck:
    """:func:`check_samples`, refusing (:class:`StudyInputError`) a study in which no sample can succeed."""
    chk = check_samples(study)
    if chk.n_valid == 0:
        raise StudyInputError(f"{study.source}: no sample can succeed: {chk.describe()}")
    return chk


@dataclass(frozen=True)
class Task:
    """One geometry and the samples (index, conditions) that use it."""

    key: str
    geometry: DiscGeometry
    mesh: MeshSettings | None
    variants: tuple[tuple[int, Conditions], ...]
    nominal: DiscGeometry | None = None  # morph the nominal disc's mesh onto this geometry (None: mesh anew)


def _error(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"


_NOMINAL: dict[str, Any] = {}  # the nominal FE stage of each study, solved once per worker process


def _nominal(task: Task, st: Any) -> Any:
    from ..analysis.fe import geometry_key
    from ..analysis.pipeline import fe_stage

    key = geometry_key(task.nominal, task.mesh, st.band_hz, st.element)
    if key not in _NOMINAL:
        _NOMINAL.clear()
        _NOMINAL[key] = fe_stage(task.nominal, mesh_settings=task.mesh, band_hz=st.band_hz, element=st.element)
    return _NOMINAL[key]


def _fe(task: Task) -> tuple[Any, int]:
    """The FE stage of ``task`` from this process's cache, or solved (returns the stage and 0 or 1 solves).

    With ``task.nominal`` the nominal disc is solved once per process and its
    mesh morphed onto the task's geometry, its modes starting the eigensolver
    (:func:`~discsqueal.analysis.fe.solve_fe` ``nominal=``).
    """
    from ..analysis.pipeline import fe_stage

    # a morphed stage differs from one meshed anew (within the mesh error): never one for the other
    ckey = task.key if task.nominal is None else f"{task.key}|morphed"
    with _FE_LOCK:
        if ckey in _FE_CACHE:
            _FE_CACHE.move_to_end(ckey)
            return _FE_CACHE[ckey], 0
        st = task.variants[0][1].analysis
        nominal = _nominal(task, st) if task.nominal is not None else None
        stage = fe_stage(task.geometry, mesh_settings=task.mesh, band_hz=st.band_hz, element=st.element,
                         nominal=nominal)
        _FE_CACHE[ckey] = stage
        while len(_FE_CACHE) > FE_CACHE_SIZE:
            _FE_CACHE.popitem(last=False)
        return stage, 1


def run_task(task: Task) -> dict[str, Any]:
    """Worker side: all samples of one geometry.  A failing sample becomes a record with its error.

    BLAS runs single-threaded inside the task (:func:`discsqueal.threads.one_blas_thread`), whatever the
    process it runs in, so that every executor gives the same bits.
    """
    with one_blas_thread():
        return _run_task(task)


def _run_task(task: Task) -> dict[str, Any]:
    from ..analysis.pipeline import analyse

    records = []
    try:
        stage, solves = _fe(task)
    except Exception as exc:  # noqa: BLE001 - a mesh that cannot be built: every variant fails with it
        err = _error(exc)
        return {"fe_solves": 0, "records": [{"i": i, "key": task.key, "ok": False, "error": err, "verdicts": []}
                                            for i, _ in task.variants]}
    for i, cond in task.variants:
        t0 = time.perf_counter()
        try:
            res = analyse(task.geometry, cond, mesh_settings=task.mesh, fe=stage)
        except Exception as exc:  # noqa: BLE001
            records.append({"i": i, "key": task.key, "ok": False, "error": _error(exc), "verdicts": []})
            continue
        records.append({"i": i, "key": task.key, "ok": True, "error": "", "dofs": res.dofs,
                        "verdicts": [asdict(v) for v in res.verdicts], "seconds": round(time.perf_counter() - t0, 3)})
    return {"fe_solves": solves, "records": records}


@dataclass(frozen=True, eq=False)
class StudyResult:
    """Result of :func:`run_study`.

    Attributes
    ----------
    study
        The :class:`~discsqueal.study.design.Study`.
    records
        One record per sample, ordered by sample index (``ok``, ``error``, ``verdicts``).
    draws
        The drawn inputs of each replicate (file units), by variable name.
    report
        The :class:`~discsqueal.study.report.StudyReport` (statistics).
    fe_solves
        FE solves made in this run (cached or journaled geometries are not solved again).
    computed, resumed
        Samples computed in this run / read back from the journal.
    out
        The output folder; ``files`` the files written, by kind.
    """

    study: Study
    records: tuple[dict[str, Any], ...]
    draws: tuple[dict[str, float], ...]
    report: Any
    fe_solves: int
    computed: int
    resumed: int
    out: Path
    files: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0
    executor: str = ""
    workers: int = 1


def default_out(study: Study) -> Path:
    """``[study].out`` or ``<study file stem>_study`` in the current folder."""
    return Path(study.out) if study.out else Path(f"{Path(study.source).stem}_study")


def plan(study: Study, morph: bool = False) -> tuple[list[dict[str, float]], dict[int, dict[str, Any]], list[Task]]:
    """Draws per replicate, records of samples that fail before any FE work, and the tasks of the others.

    With ``morph`` every geometry other than the nominal one is solved on the nominal mesh morphed onto it.
    """
    from ..analysis.fe import geometry_key

    R = study.samples
    draws = [draw(study, r) for r in range(R)]
    early: dict[int, dict[str, Any]] = {}
    geoms: list[tuple[DiscGeometry | None, str]] = []
    for r in range(R):
        try:
            geoms.append((apply_geometry(study, draws[r]), ""))
        except DiscsquealError as exc:
            geoms.append((None, _error(exc)))
    groups: "OrderedDict[str, list[tuple[int, Conditions]]]" = OrderedDict()
    geo_of: dict[str, DiscGeometry] = {}
    key_of: dict[int, str] = {}
    st = study.conditions.analysis
    for g, point in enumerate(study.grid):
        for r in range(R):
            i = g * R + r
            geom, err = geoms[r]
            if geom is None:
                early[i] = {"i": i, "key": None, "ok": False, "error": err, "verdicts": []}
                continue
            try:
                cond = sample_conditions(study, draws[r], point)
                # the complete input of the sample, as analyse() checks it first (pad on the disc, ...)
                BrakeSystem(disc=geom.disc, contact=cond.contact, operation=cond.operation, name=geom.name)
            except DiscsquealError as exc:
                early[i] = {"i": i, "key": None, "ok": False, "error": _error(exc), "verdicts": []}
                continue
            if r not in key_of:  # the geometry depends on the replicate only
                key_of[r] = geometry_key(geom, study.mesh, st.band_hz, st.element)
            key = key_of[r]
            geo_of[key] = geom
            groups.setdefault(key, []).append((i, cond))
    tasks = [Task(key=k, geometry=geo_of[k], mesh=study.mesh, variants=tuple(v),
                  nominal=study.geometry if morph and geo_of[k] != study.geometry else None)
             for k, v in groups.items()]
    return draws, early, tasks


def run_study(study: Study, executor: Any = None, *, resume: bool = False, restart: bool = False,
              out: str | Path | None = None, progress: Progress | None = None, write: bool = True,
              figures: Any = None, morph: bool = False) -> StudyResult:
    """Run (or resume) a study and write its results.

    Parameters
    ----------
    study
        A parsed :class:`~discsqueal.study.design.Study`.
    executor
        From :mod:`~discsqueal.study.executors` (default: local processes, one per CPU).
    resume
        Continue the journal in ``out``: finished samples are not recomputed.
    restart
        Discard an existing journal.
    out
        Output folder (default :func:`default_out`): ``journal.jsonl``,
        ``samples.nc``, ``summary.json`` and the figures.
    progress
        Called as ``progress(done, total)`` after each task.
    write
        Write the results files (the journal is always written).
    figures
        Writer of the figures (the CLI passes
        :func:`discsqueal.plotting.write_study_figures`); None: no figures.
    morph
        Solve perturbed geometries on the nominal disc's mesh morphed onto
        them, the nominal modes starting the eigensolver (default; the nominal
        disc is solved once per worker process and not counted in
        ``fe_solves``); False meshes every geometry anew.  The two agree
        within the FE (mesh) error.

    Raises
    ------
    StudyIncompleteError
        Tasks were lost; the finished samples are journaled, rerun with ``resume=True``.
    """
    t0 = time.perf_counter()
    require_feasible(study)  # before the journal or any folder is created
    folder = check_output_folder(Path(out) if out is not None else default_out(study))
    with FolderLock(folder):  # two runs on one folder would interleave their journals
        return _run_locked(study, executor, folder, resume=resume, restart=restart, progress=progress, write=write,
                           figures=figures, t0=t0, morph=morph)


#: The files a study writes into its folder besides the journal.
RESULT_FILES = ("samples.nc", "summary.json") + tuple(f"{f}.png" for f in FIGURES)


def _run_locked(study: Study, executor: Any, folder: Path, *, resume: bool, restart: bool, progress: Progress | None,
                write: bool, figures: Any, t0: float, morph: bool = False) -> StudyResult:
    from .executors import LocalExecutor
    from .report import summarize, write_outputs

    journal_path = folder / "journal.jsonl"
    journal, done = open_journal(journal_path, study.fingerprint(), study.n_samples, resume=resume, restart=restart)
    # what a killed run left: the atomic writers' temporary files; and on restart the results the new run replaces
    remove_temporaries(folder, RESULT_FILES + ("journal.jsonl",))
    if restart:
        for name in RESULT_FILES:
            (folder / name).unlink(missing_ok=True)
    resumed = len(done)
    fe_solves = computed = 0
    own = executor is None
    ex = LocalExecutor() if own else executor
    try:
        draws, early, tasks = plan(study, morph=morph)
        for i, rec in early.items():
            if i not in done:
                journal.append(rec)
                done[i] = rec
                computed += 1
        tasks = [t for t in (Task(t.key, t.geometry, t.mesh, tuple(v for v in t.variants if v[0] not in done), t.nominal)
                             for t in tasks) if t.variants]
        total = study.n_samples
        lost: list[str] = []
        if progress:
            progress(len(done), total)
        for k, res in ex.run(run_task, tasks):
            if isinstance(res, BaseException):
                lost.append(f"{len(tasks[k].variants)} samples ({_error(res)})")
                continue
            fe_solves += res["fe_solves"]
            for rec in res["records"]:
                if rec["i"] not in done:
                    journal.append(rec)
                    done[rec["i"]] = rec
                    computed += 1
            if progress:
                progress(len(done), total)
    except KeyboardInterrupt:
        if own:
            ex.terminate()
        raise
    finally:
        journal.close()
        if own:
            ex.close()
    if lost:
        raise StudyIncompleteError(f"{sum(int(x.split()[0]) for x in lost)} samples lost ({'; '.join(lost)}); "
                                   f"the {len(done)} finished ones are in {journal.path}: rerun with --resume")
    records = tuple(done[i] for i in range(study.n_samples))
    report = summarize(study, records, draws)
    result = StudyResult(study=study, records=records, draws=tuple(draws), report=report, fe_solves=fe_solves,
                         computed=computed, resumed=resumed, out=folder, seconds=round(time.perf_counter() - t0, 3),
                         executor=getattr(ex, "name", type(ex).__name__), workers=getattr(ex, "workers", 1))
    if write:
        result.files.update(write_outputs(result, figures))
    return result
