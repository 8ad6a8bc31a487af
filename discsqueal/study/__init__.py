"""Studies past one machine: tolerance (Monte Carlo) and parameter studies from a study file.

``read_study`` parses and validates a TOML study file (:mod:`.studyfile`);
:mod:`.sampling` draws the tolerances from per-sample random streams;
``run_study`` (:mod:`.runner`) groups the samples by geometry, runs them on an
executor (:mod:`.executors`: local processes or Dask), journals every finished
sample (:mod:`.journal`) and writes the statistics, the netCDF results file and
the figures (:mod:`.report`).  See ``docs/studies.md``.
"""

from .executors import DaskExecutor, LocalExecutor, SerialExecutor, make_executor
from .report import StudyReport, clopper_pearson_interval, wilson_interval
from .runner import StudyIncompleteError, StudyResult, run_study
from .studyfile import Study, loads_study, read_study

__all__ = [
    "DaskExecutor",
    "LocalExecutor",
    "SerialExecutor",
    "Study",
    "StudyIncompleteError",
    "StudyReport",
    "StudyResult",
    "clopper_pearson_interval",
    "loads_study",
    "make_executor",
    "read_study",
    "run_study",
    "wilson_interval",
]
