"""Running a study: :func:`run_study`, its Ctrl-C/SIGTERM policy and progress reports.

A study (the paper's Table 3 is 3 optimizers × 10 runs of Case 1) is described by a frozen
:class:`~lfckit.studies.spec.StudySpec`, enumerated into
:class:`~lfckit.studies.tasks.RunTask` objects and executed by :func:`run_study` on any
:class:`concurrent.futures.Executor` (see :mod:`lfckit.studies.executors`). What one run does
is injected: ``run_fn(task)`` is a picklable module-level callable that tunes one controller
and returns an ``OptimizeResult``-like object. The folder the runs are written to is described
in :mod:`lfckit.studies.store`, the seeds in :mod:`lfckit.studies.tasks`.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import dataclasses
import math
import os
import signal
import sys
import threading
import time
import traceback
import warnings
from collections import deque
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

from lfckit.studies import store
from lfckit.studies.results import RunRecord, StudyResult
from lfckit.studies.spec import StudySpec
from lfckit.studies.store import StudyWarning, execute_task
from lfckit.studies.tasks import RunTask, make_tasks, spec_hash

__all__ = ["StudyProgress", "print_progress", "run_study"]


@dataclasses.dataclass(frozen=True)
class StudyProgress:
    """What the progress callback receives after each finished (or failed) run.

    Attributes
    ----------
    done : int
        Runs finished, counting those reused from an earlier session.
    total : int
    reused : int
        Runs found finished on resume.
    failed : int
        Runs that raised in this session.
    record : RunRecord or None
        The run just finished (None for a failure).
    task_id : str
    best : dict of str to float
        Best J so far per optimizer (per ``"<optimizer>/g<j>"`` with a grid).
    elapsed_s : float, s
        Wall time of this session.
    eta_s : float or None, s
        Estimated wall time left (from this session's throughput).
    """

    done: int
    total: int
    reused: int
    failed: int
    record: RunRecord | None
    task_id: str
    best: Mapping[str, float]
    elapsed_s: float
    eta_s: float | None


def _group_key(optimizer: str, grid_index: int | None) -> str:
    return optimizer if grid_index is None else f"{optimizer}/g{grid_index}"


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """In the main thread, treat SIGTERM (batch schedulers) like Ctrl-C while the study runs."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _max_pending(executor: cf.Executor, n_todo: int) -> int:
    value = getattr(executor, "max_pending", None)
    if value is None:
        workers = getattr(executor, "_max_workers", None)
        value = 2 * workers if workers else n_todo
    return max(1, int(value))


def run_study(
    spec: StudySpec,
    run_fn: Callable[[RunTask], Any],
    out_dir: str | os.PathLike[str],
    *,
    executor: cf.Executor | None = None,
    resume: bool = False,
    progress: Callable[[StudyProgress], None] | None = None,
    extra_hash: Any = None,
) -> StudyResult:
    """Run every task of a study, writing each finished run to the study folder.

    Parameters
    ----------
    spec : StudySpec
    run_fn : callable
        ``run_fn(task: RunTask) -> result``, a picklable module-level callable (or a
        ``functools.partial`` of one) that performs one tuning run with the task's seed
        (``rng=task.seed_sequence()``) and returns an ``OptimizeResult``-like object or a
        mapping with ``fun`` (final J, finite) and ``x`` (best parameters), optionally
        ``nfev, nit, success, message, history`` (records or columns with ``iteration, best``
        (best so far), ``mean, nfev`` (or ``evaluations``, cumulative) ``, time``),
        ``algorithm, options, seed, n_penalized, stats`` (kept under ``details``) and
        ``extra`` (JSON values kept in the run file).
    out_dir : path-like
        Study folder (layout in :mod:`lfckit.studies.store`).
    executor : concurrent.futures.Executor, optional
        Where runs execute; by default a :class:`~lfckit.studies.executors.ProcessPool` with one
        worker per core, created and shut down here. An executor passed in is not shut down.
    resume : bool
        Continue the study in ``out_dir``: finished runs are reused, missing ones run.
    progress : callable, optional
        Called with a :class:`StudyProgress` after every finished or failed run (in this
        process), e.g. :func:`print_progress`.
    extra_hash : JSON value, optional
        Joins the spec in :func:`~lfckit.studies.tasks.spec_hash`, e.g.
        ``file_digest(spec.case_path())``.

    Returns
    -------
    StudyResult
        All finished runs (this session's and reused ones). ``complete`` is False after an
        interruption or failed runs; ``failures`` names the runs that raised.

    Raises
    ------
    ConfigError
        ``out_dir`` holds another study (other hash), or holds this study and ``resume`` is
        False, or holds a run file of another study or task, or is in use by another runner.
    KeyboardInterrupt
        On a second Ctrl-C (after the folder is marked INCOMPLETE).

    Notes
    -----
    Ctrl-C (or SIGTERM) policy: the first interrupt stops submitting, cancels runs not yet
    handed to a worker and waits for the runs in flight, saving each as it finishes; the
    function then writes ``INCOMPLETE`` and returns a result with ``interrupted=True``. A
    second interrupt abandons the runs in flight and re-raises ``KeyboardInterrupt``. With the
    :class:`~lfckit.studies.executors.SerialExecutor` the run in progress is itself interrupted
    and lost. Finished run files are never touched; resume with ``resume=True``.

    A run that raises is recorded in ``failures`` (and ``INCOMPLETE``), the others go on; a
    resume reruns it. A write that fails (full disk, read-only folder) ends the study with a
    :class:`~lfckit.errors.ConfigError`; the folder keeps ``INCOMPLETE`` and its finished
    run files, so it can be resumed.
    """
    try:
        return _run_study(spec, run_fn, out_dir, executor, resume, progress, extra_hash)
    except OSError as exc:
        from lfckit.errors import ConfigError

        out = Path(out_dir)
        kept = " (left resumable: INCOMPLETE)" if (out / "INCOMPLETE").exists() else ""
        raise ConfigError(
            f"cannot write to the study folder {out} ({exc.strerror or exc}){kept}; free space "
            "or fix the folder and rerun with --resume",
            field="out_dir",
        ) from None


def _run_study(
    spec: StudySpec,
    run_fn: Callable[[RunTask], Any],
    out_dir: str | os.PathLike[str],
    executor: cf.Executor | None,
    resume: bool,
    progress: Callable[[StudyProgress], None] | None,
    extra_hash: Any,
) -> StudyResult:
    start = time.perf_counter()
    out = Path(out_dir)
    digest = spec_hash(spec, extra=extra_hash)
    tasks = make_tasks(spec, digest)
    total = len(tasks)
    out.mkdir(parents=True, exist_ok=True)
    notes: list[str] = []
    failures: dict[str, str] = {}
    with store.folder_lock(out):
        store.prepare_folder(out, spec, digest, extra_hash, total, resume)
        docs = store.scan_runs(out, tasks, digest, notes, repair=True)
        records = {i: RunRecord.from_doc(doc, tasks[i].relpath) for i, doc in docs.items()}
        reused = len(records)
        store.mark_running(out, reused, total)
        todo = deque(t for t in tasks if t.index not in records)
        best: dict[str, float] = {}
        for rec in records.values():
            key = _group_key(rec.optimizer, rec.grid_index)
            best[key] = min(best.get(key, math.inf), rec.fun)
        computed = 0

        def finish(task: RunTask, fut: cf.Future[Any]) -> None:
            nonlocal computed
            if fut.cancelled() or task.index in records or task.task_id in failures:
                return  # (finished again after an interrupt hit the first attempt)
            exc = fut.exception()
            record = None
            if exc is None:
                doc = store.save_run(out, task, fut.result())
                record = RunRecord.from_doc(doc, task.relpath)
                records[task.index] = record
                key = _group_key(task.optimizer, task.grid_index)
                best[key] = min(best.get(key, math.inf), record.fun)
                computed += 1
            else:
                if isinstance(exc, cf.CancelledError):
                    return
                failures[task.task_id] = "".join(
                    traceback.format_exception_only(type(exc), exc)
                ).strip()
            if progress is not None:
                elapsed = time.perf_counter() - start
                left = total - len(records) - len(failures)
                eta = elapsed / computed * left if computed else None
                progress(
                    StudyProgress(
                        done=len(records),
                        total=total,
                        reused=reused,
                        failed=len(failures),
                        record=record,
                        task_id=task.task_id,
                        best=dict(best),
                        elapsed_s=elapsed,
                        eta_s=eta,
                    )
                )

        interrupted = False
        broken: str | None = None
        with contextlib.ExitStack() as stack:
            stack.enter_context(_sigterm_as_interrupt())
            if todo and executor is None:
                from lfckit.studies.executors import open_executor

                executor = stack.enter_context(open_executor())
            in_flight: dict[cf.Future[Any], RunTask] = {}
            try:
                while todo or in_flight:
                    limit = _max_pending(executor, len(todo)) if todo else 0
                    while todo and len(in_flight) < limit:
                        try:
                            fut = executor.submit(execute_task, run_fn, todo[0])
                        except cf.BrokenExecutor as exc:
                            broken = f"executor broke: {exc}"
                            todo.clear()
                            break
                        in_flight[fut] = todo.popleft()
                    if not in_flight:
                        break
                    done, _ = cf.wait(list(in_flight), return_when=cf.FIRST_COMPLETED)
                    for fut in sorted(done, key=lambda f: in_flight[f].index):
                        finish(in_flight[fut], fut)
                        del in_flight[fut]  # only now: an interrupt in finish() retries it
            except KeyboardInterrupt:
                interrupted = True
                todo.clear()
                for fut in in_flight:
                    fut.cancel()
                running = {f: t for f, t in in_flight.items() if not f.cancelled()}
                if running:
                    print(
                        f"lfckit: interrupted; waiting for {len(running)} run(s) in flight "
                        "(Ctrl-C again to abandon them)",
                        file=sys.stderr,
                    )
                try:
                    for fut in cf.as_completed(list(running)):
                        finish(running.pop(fut), fut)
                except KeyboardInterrupt:
                    store.mark_incomplete(out, records, tasks, failures, "abandoned", notes)
                    raise
        result = StudyResult(
            spec=spec,
            spec_hash=digest,
            out_dir=out,
            records=tuple(records[i] for i in sorted(records)),
            total=total,
            failures=dict(failures),
            warnings=tuple(notes),
            interrupted=interrupted,
            elapsed_s=time.perf_counter() - start,
        )
        if broken:
            notes.append(broken)
            result = dataclasses.replace(result, warnings=tuple(notes))
        stats = result.statistics()
        store.write_tables(out, spec.name, stats, result.convergence("iteration"))
        if result.complete:
            store.mark_complete(
                out,
                {
                    "total": total,
                    "reused": reused,
                    "computed": computed,
                    "finished": store.now(),
                    "elapsed_s": result.elapsed_s,
                    "spec_hash": digest,
                    store.STATS_NAME: store.table_records(stats),
                },
            )
        else:
            state = "interrupted" if interrupted else ("broken" if broken else "failed")
            store.mark_incomplete(out, records, tasks, failures, state, notes)
        if failures:
            first = next(iter(failures.items()))
            warnings.warn(
                f"{len(failures)} of {total} runs failed (first: {first[0]}: {first[1]}); "
                "resume to rerun them",
                StudyWarning,
                stacklevel=2,
            )
        return result


def print_progress(file: Any = None) -> Callable[[StudyProgress], None]:
    """A progress callback printing one line per finished run, e.g. for the CLI.

    Examples
    --------
    >>> cb = print_progress()  # doctest: +SKIP
    >>> run_study(spec, run_fn, "out", progress=cb)  # doctest: +SKIP
    [ 4/30] wca/run_3  J=0.03121  best: ga 0.03323  pso 0.03184  wca 0.03121  ETA 2m05s
    """

    def fmt_time(s: float | None) -> str:
        if s is None:
            return "?"
        s = round(s)
        return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"

    def callback(p: StudyProgress) -> None:
        width = len(str(p.total))
        what = f"J={p.record.fun:.5g}" if p.record is not None else "FAILED"
        bests = "  ".join(f"{k} {v:.5g}" for k, v in p.best.items())
        print(
            f"[{p.done:>{width}}/{p.total}] {p.task_id}  {what}  best: {bests}  "
            f"ETA {fmt_time(p.eta_s)}",
            file=file or sys.stderr,
            flush=True,
        )

    return callback
