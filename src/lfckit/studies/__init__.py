"""Studies: many independent tuning runs (grid point × optimizer × run), resumable, nothing lost.

The stages, one module each:

- :mod:`~lfckit.studies.spec`: :class:`StudySpec` (what a study runs) and :func:`load_study`
  (the ``[study]`` file);
- :mod:`~lfckit.studies.tasks`: :class:`RunTask`, :func:`make_tasks` (the runs and their
  seeds), :func:`spec_hash` and :func:`file_digest` (what identifies a study);
- :mod:`~lfckit.studies.store`: the study folder (run documents, atomic files, the lock,
  corrupted files, resume, the ``INCOMPLETE``/``COMPLETE`` markers), :func:`execute_task`;
- :mod:`~lfckit.studies.runner`: :func:`run_study` on any executor, Ctrl-C/SIGTERM policy,
  :class:`StudyProgress` and :func:`print_progress`;
- :mod:`~lfckit.studies.results`: :class:`RunRecord`, :class:`StudyResult` (per-group
  statistics, convergence data, ``to_pandas``) and :func:`read_study`;
- :mod:`~lfckit.studies.plots`: :func:`plot_convergence` (imports matplotlib when called);
- :mod:`~lfckit.studies.executors`: serial, process-pool and Dask executors.

Examples
--------
>>> from lfckit.studies import StudySpec, make_tasks
>>> spec = StudySpec(name="s", case="c.toml", optimizers=["ga", "wca"], runs=2, seed=1,
...                  pop=4, iters=3)
>>> [t.task_id for t in make_tasks(spec)]
['ga/run_0', 'ga/run_1', 'wca/run_0', 'wca/run_1']
"""

from lfckit.studies.plots import plot_convergence
from lfckit.studies.results import RunRecord, StudyResult, read_study
from lfckit.studies.runner import StudyProgress, print_progress, run_study
from lfckit.studies.spec import StudySpec, load_study
from lfckit.studies.store import StudyWarning, execute_task
from lfckit.studies.tasks import RunTask, file_digest, make_tasks, spec_hash

__all__ = [
    "RunRecord",
    "RunTask",
    "StudyProgress",
    "StudyResult",
    "StudySpec",
    "StudyWarning",
    "execute_task",
    "file_digest",
    "load_study",
    "make_tasks",
    "plot_convergence",
    "print_progress",
    "read_study",
    "run_study",
    "spec_hash",
]
