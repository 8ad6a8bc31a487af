"""Studies past one machine: tolerance (Monte Carlo) and parameter studies.

:mod:`.design` holds what a study is (frozen dataclasses; study files are read
into them by :mod:`discsqueal.files.study`); :mod:`.sampling` draws the
tolerances from per-sample random streams; ``run_study`` (:mod:`.runner`)
groups the samples by geometry, runs them on an executor (:mod:`.executors`:
local processes or Dask), journals every finished sample (:mod:`.journal`) and
writes the statistics, the netCDF results file and the figures
(:mod:`.report`).  See ``docs/studies.md``.
"""

from .design import Study
from .executors import DaskExecutor, LocalExecutor, SerialExecutor, make_executor
from .report import StudyReport, clopper_pearson_interval, wilson_interval
from .runner import SampleCheck, StudyIncompleteError, StudyInputError, StudyResult, check_samples, require_feasible, run_study

__all__ = ["SampleCheck", "StudyInputError", "check_samples", "require_feasible",
    "DaskExecutor",
    "LocalExecutor",
    "SerialExecutor",
    "Study",
    "StudyIncompleteError",
    "StudyReport",
    "StudyResult",
    "clopper_pearson_interval",
    "make_executor",
    "run_study",
    "wilson_interval",
]
