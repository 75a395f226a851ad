"""The study folder: run documents, atomic files, the lock, markers, scanning for resume.

Study folder
------------
::

    out_dir/
      study.json                 spec, spec hash, seed scheme, versions, creation time
      .lock                      pid/host of the runner using the folder (while it runs)
      INCOMPLETE                 present from the start of a session until every run is done
      COMPLETE                   summary (replaces INCOMPLETE when all runs are done)
      runs/<optimizer>/run_<k>.json        one file per finished run (k from 0)
      runs/<optimizer>/run_<k>_g<j>.json   ... with grid point j (from 0)
      runs/.corrupt/...          unreadable run files moved aside on resume
      table3.csv, table3.md      per optimizer: runs, min, max, mean, std, median, best run
      convergence.csv            best-so-far J per iteration: best run, mean, std, min, max

The statistics files keep the name ``table3`` (after the paper's Table 3, the first study this
format stored) as part of the ``lfckit.study/1`` layout; their content is the generic table of
:meth:`lfckit.studies.StudyResult.statistics`.

Every file is written atomically (temporary file + rename), and run files are written by the
process that runs the study, never by workers, so Dask workers need no access to the folder
and a killed study leaves only whole files.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import platform
import socket
import sys
import time
import warnings
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from datetime import UTC, datetime
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lfckit._io import atomic_open, atomic_write_json, atomic_write_text
from lfckit.errors import ConfigError
from lfckit.studies.spec import StudySpec
from lfckit.studies.tasks import SEED_SCHEME, STUDY_FORMAT, RunTask, spec_hash

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = ["RUN_FORMAT", "STATS_NAME", "StudyWarning", "execute_task"]

RUN_FORMAT = "lfckit.study.run/1"
#: stem of the statistics files ``<STATS_NAME>.csv`` and ``.md`` (see the module notes)
STATS_NAME = "table3"


class StudyWarning(UserWarning):
    """Something in a study folder needed attention (a corrupted run file, a failed run)."""


def now() -> str:
    """The current UTC time, ISO 8601 to the second."""
    return datetime.now(UTC).isoformat(timespec="seconds")


@lru_cache(maxsize=1)
def versions() -> dict[str, str | None]:
    """Versions of Python, the platform and the packages that fix a run's numbers."""
    from importlib import metadata

    out: dict[str, str | None] = {
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
    for dist in ("lfckit", "numpy", "scipy", "numba", "pandas", "pydantic", "dask", "distributed"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    if out["lfckit"] is None:
        lfckit = sys.modules.get("lfckit")
        out["lfckit"] = getattr(lfckit, "__version__", None) or "unknown (not installed)"
    return out


# --------------------------------------------------------------------------------------------
# Run documents: what a run function returned, as plain JSON values
# --------------------------------------------------------------------------------------------


def _json_number(value: Any, what: str, *, finite: bool = True) -> float | int | None:
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(f):
        if finite:
            raise ValueError(f"{what} must be finite, got {f!r}")
        return None
    return f


def jsonable(value: Any, what: str) -> Any:
    """Plain JSON values from numpy scalars/arrays, mappings and sequences (NaN/inf -> None)."""
    if value is None or isinstance(value, str | bool):
        return value
    if isinstance(value, int | float | np.number | np.bool_):
        return _json_number(value, what, finite=False)
    if isinstance(value, np.ndarray):
        return [jsonable(v, what) for v in value.tolist()]
    if isinstance(value, Mapping):
        return {str(k): jsonable(v, f"{what}.{k}") for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v, what) for v in value]
    raise TypeError(f"{what}: {type(value).__name__} is not JSON-serialisable")


def _record_to_dict(rec: Any) -> dict[str, Any]:
    if isinstance(rec, Mapping):
        return dict(rec)
    if hasattr(rec, "_asdict"):
        return dict(rec._asdict())
    if dataclasses.is_dataclass(rec) and not isinstance(rec, type):
        return {f.name: getattr(rec, f.name) for f in dataclasses.fields(rec)}
    if hasattr(rec, "__dict__"):
        return {k: v for k, v in vars(rec).items() if not k.startswith("_")}
    raise TypeError(f"history record {rec!r} is not a mapping, dataclass or namedtuple")


def _history_columns(history: Any) -> dict[str, list[Any]]:
    """History as columns ``{name: [values per record]}`` from the forms optimizers return."""
    if history is None:
        return {}
    if hasattr(history, "to_dict") and hasattr(history, "columns"):  # pandas DataFrame
        return {str(c): jsonable(list(history[c]), f"history.{c}") for c in history.columns}
    if isinstance(history, np.ndarray) and history.dtype.names:
        return {n: jsonable(history[n], f"history.{n}") for n in history.dtype.names}
    if isinstance(history, Mapping):
        cols = {str(k): jsonable(list(v), f"history.{k}") for k, v in history.items()}
    else:
        rows = [_record_to_dict(r) for r in history]
        keys: list[str] = []
        for row in rows:
            keys.extend(k for k in row if k not in keys)
        cols = {k: jsonable([row.get(k) for row in rows], f"history.{k}") for k in keys}
    lengths = {len(v) for v in cols.values()}
    if len(lengths) > 1:
        raise ValueError(f"history columns have different lengths {sorted(lengths)}")
    return cols


def _get(out: Any, name: str, default: Any = None) -> Any:
    if isinstance(out, Mapping):
        return out.get(name, default)
    return getattr(out, name, default)


def _normalise_output(out: Any) -> dict[str, Any]:
    if not (isinstance(out, Mapping) or hasattr(out, "fun")) or _get(out, "fun") is None:
        raise TypeError(
            "run_fn must return an OptimizeResult-like object (attributes fun, x, ...) or a "
            f"mapping with keys 'fun' and 'x'; got {type(out).__name__}"
        )
    fun = _json_number(np.asarray(_get(out, "fun")).item(), "fun")
    x_raw = _get(out, "x")
    if x_raw is None:
        raise TypeError("run_fn result has no 'x' (the best parameter vector)")
    x = np.asarray(x_raw, dtype=float).ravel()
    if not np.all(np.isfinite(x)):
        raise ValueError(f"x must be finite, got {x.tolist()}")
    doc: dict[str, Any] = {"fun": float(fun), "x": x.tolist()}
    names = _get(out, "names")
    if names is not None:  # the parameter names of x, in order (e.g. from tune_run)
        names = [str(n) for n in names]
        if len(names) != x.size:
            raise ValueError(f"names has {len(names)} entries but x has {x.size}")
        doc["names"] = names
        doc["x_by_name"] = dict(zip(names, x.tolist(), strict=True))
    for name in ("nfev", "nit"):
        value = _get(out, name)
        doc[name] = None if value is None else int(value)
    success = _get(out, "success")
    doc["success"] = None if success is None else bool(success)
    message = _get(out, "message")
    doc["message"] = None if message is None else str(message)
    doc["history"] = _history_columns(_get(out, "history"))
    details = {}
    for name in ("algorithm", "options", "seed", "n_penalized", "stats"):
        value = _get(out, name)
        if value is not None:
            with contextlib.suppress(TypeError):
                details[name] = jsonable(value, name)
    if details:
        doc["details"] = details
    extra = _get(out, "extra")
    if extra is not None:
        doc["extra"] = jsonable(extra, "extra")
    return doc


def execute_task(run_fn: Callable[[RunTask], Any], task: RunTask) -> dict[str, Any]:
    """Run ``run_fn(task)`` and return its outcome as plain JSON values (runs in a worker).

    Parameters
    ----------
    run_fn : callable
        ``run_fn(task) -> OptimizeResult-like`` (see :func:`lfckit.studies.run_study`).
    task : RunTask

    Returns
    -------
    dict
        ``fun, x, nfev, nit, success, message, history`` (columns), ``runtime_s`` (wall time
        of ``run_fn`` in the worker), ``worker`` (host, pid) and ``versions`` (of the worker).
    """
    start = time.perf_counter()
    out = run_fn(task)
    runtime = time.perf_counter() - start
    doc = _normalise_output(out)
    doc["runtime_s"] = runtime
    doc["worker"] = {"host": socket.gethostname(), "pid": os.getpid()}
    doc["versions"] = versions()
    return doc


def save_run(out: Path, task: RunTask, payload: Mapping[str, Any]) -> dict[str, Any]:
    """Write the run file of ``task`` atomically; return its document as read back."""
    doc: dict[str, Any] = {
        "format": RUN_FORMAT,
        "study": task.study,
        "spec_hash": task.spec_hash,
        "task_id": task.task_id,
        "optimizer": task.optimizer,
        "run": task.run,
        "grid_index": task.grid_index,
        "overrides": dict(task.overrides),
        "seed": {
            "entropy": task.entropy,
            "spawn_key": list(task.spawn_key),
            "scheme": "numpy.random.SeedSequence(entropy, spawn_key=spawn_key)",
        },
        "pop": task.pop,
        "iters": task.iters,
        "options": dict(task.options),
    }
    doc.update(payload)
    doc["finished"] = now()
    atomic_write_json(out / task.relpath, doc)
    return json.loads(json.dumps(doc))


class CorruptRunFile(Exception):
    """A run file that cannot be used (not JSON, not a run file, missing or wrong keys)."""


_RUN_KEYS = {
    "spec_hash": str,
    "task_id": str,
    "optimizer": str,
    "run": int,
    "fun": float | int,
    "x": list,
    "history": dict,
    "runtime_s": float | int,
    "seed": dict,
}


def read_run(path: Path, task: RunTask, digest: str) -> dict[str, Any]:
    """The document of ``task``'s run file at ``path``, checked.

    Raises
    ------
    CorruptRunFile
        The file is damaged (a resume moves it aside and reruns the run).
    ConfigError
        The file is whole but belongs to another study or another task.
    """
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise CorruptRunFile(f"not valid JSON ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != RUN_FORMAT:
        raise CorruptRunFile("not an lfckit run file")
    for key, typ in _RUN_KEYS.items():
        if key not in doc:
            raise CorruptRunFile(f"missing key {key!r}")
        if not isinstance(doc[key], typ) or isinstance(doc[key], bool):
            raise CorruptRunFile(f"key {key!r} has the wrong type")
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in doc["x"]):
        raise CorruptRunFile("x is not a list of numbers")
    if not math.isfinite(doc["fun"]):
        raise CorruptRunFile("fun is not finite")
    if doc["spec_hash"] != digest:
        raise ConfigError(
            f"{path} belongs to a different study spec (hash {doc['spec_hash'][:12]}…, this "
            f"study {digest[:12]}…); it was not written by this study — remove it or use "
            "another --out",
            field="out",
        )
    seed = doc["seed"]
    mine = (
        task.task_id,
        task.optimizer,
        task.run,
        task.grid_index,
        task.entropy,
        list(task.spawn_key),
    )
    theirs = (
        doc["task_id"],
        doc["optimizer"],
        doc["run"],
        doc.get("grid_index"),
        seed.get("entropy"),
        seed.get("spawn_key"),
    )
    if mine != theirs:
        raise ConfigError(
            f"{path} holds run {doc['task_id']!r} (seed {seed.get('entropy')}:"
            f"{seed.get('spawn_key')}) but that file is the place of {task.task_id!r}; it was "
            "moved or copied there — remove it or use another --out",
            field="out",
        )
    return doc


# --------------------------------------------------------------------------------------------
# The folder: lock, study.json, scanning
# --------------------------------------------------------------------------------------------


@contextlib.contextmanager
def folder_lock(out: Path) -> Iterator[None]:
    """One runner per study folder (a stale lock of a dead process on this host is taken over)."""
    lock = out / ".lock"
    host = socket.gethostname()
    me = {"pid": os.getpid(), "host": host, "since": now()}
    for _ in range(3):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                other = json.loads(lock.read_text(encoding="utf-8"))
                pid, other_host = int(other["pid"]), str(other["host"])
            except (OSError, ValueError, KeyError, TypeError):
                other, pid, other_host = {}, -1, host  # unreadable: a crash while writing it
            alive = pid > 0 and other_host == host and _pid_alive(pid)
            if alive or other_host != host:
                raise ConfigError(
                    f"study folder {out} is in use by process {pid} on {other_host} (since "
                    f"{other.get('since', '?')}); wait for it, or delete {lock} if that "
                    "process is gone",
                    field="out",
                ) from None
            with contextlib.suppress(FileNotFoundError):
                lock.unlink()
            continue
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(me, fh)
        break
    else:  # pragma: no cover - a race with another runner
        raise ConfigError(f"cannot take the lock {lock}", field="out")
    try:
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            lock.unlink()


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def prepare_folder(
    out: Path, spec: StudySpec, digest: str, extra: Any, n_tasks: int, resume: bool
) -> None:
    """Write ``study.json`` in a new folder, or check that the folder holds this study.

    Raises
    ------
    ConfigError
        The folder holds another study, or this one without ``resume``, or run files without
        a ``study.json``.
    """
    study_json = out / "study.json"
    if study_json.exists():
        try:
            stored = json.loads(study_json.read_text(encoding="utf-8"))
            stored_hash = stored["spec_hash"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise ConfigError(
                f"{study_json} is unreadable ({exc}); this folder cannot be checked — use "
                "another --out or delete it",
                field="out",
            ) from None
        if stored_hash != digest:
            raise ConfigError(
                f"this folder holds runs of a different study spec: {out} has study "
                f"{stored.get('spec', {}).get('name')!r} with hash {stored_hash[:12]}…, this "
                f"spec has {digest[:12]}…; use another --out or delete it",
                field="out",
            )
        if not resume:
            raise ConfigError(
                f"{out} already holds this study; pass resume=True (--resume) to continue it "
                "or use another --out",
                field="out",
            )
        return
    runs_dir = out / "runs"
    if runs_dir.is_dir() and any(runs_dir.rglob("*.json")):
        raise ConfigError(
            f"{out} holds run files but no study.json, so they cannot be checked against this "
            "spec; use another --out or delete it",
            field="out",
        )
    atomic_write_json(
        study_json,
        {
            "format": STUDY_FORMAT,
            "spec": spec.to_json(),
            "spec_hash": digest,
            "extra": extra,
            "source": None if spec.source is None else str(spec.source),
            "case_resolved": str(spec.case_path()),
            "tasks": n_tasks,
            "seed_scheme": SEED_SCHEME,
            "created": now(),
            "host": socket.gethostname(),
            "versions": versions(),
        },
    )


def load_study_json(out: Path) -> tuple[StudySpec, str]:
    """The spec and hash stored in a study folder.

    Raises
    ------
    ConfigError
        ``study.json`` is missing, unreadable or inconsistent with its own hash.
    """
    path = out / "study.json"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        spec = StudySpec(**doc["spec"])
        digest, extra = doc["spec_hash"], doc.get("extra")
    except FileNotFoundError:
        raise ConfigError(f"{path} not found: not a study folder", field="out") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"{path} is unreadable: {exc}", field="out") from None
    if doc.get("source"):
        spec._base_dir = str(Path(doc["source"]).parent)
        spec._source = doc["source"]
    if spec_hash(spec, extra=extra) != digest:
        raise ConfigError(f"{path}: spec does not match its stored hash", field="out")
    return spec, digest


def scan_runs(
    out: Path, tasks: Sequence[RunTask], digest: str, notes: list[str], *, repair: bool
) -> dict[int, dict[str, Any]]:
    """Documents of the valid finished runs, by task index.

    With ``repair`` (a runner holding the lock), leftover temporary files are removed, files
    that are no run of this study are noted, and corrupted run files are moved to
    ``runs/.corrupt/`` (noted and warned as :class:`StudyWarning`) so their runs are redone.
    Without it (reading only), a corrupted file is noted and left out, nothing is touched.

    Raises
    ------
    ConfigError
        A run file of another study or task (see :func:`read_run`).
    """
    found: dict[int, dict[str, Any]] = {}
    runs_dir = out / "runs"
    if repair:
        stale = [*runs_dir.rglob(".*.tmp")] if runs_dir.is_dir() else []
        for path in [*stale, *out.glob(".*.tmp")]:  # a killed atomic write; we hold the lock
            with contextlib.suppress(OSError):
                path.unlink()
        expected = {t.relpath for t in tasks}
        for path in sorted(runs_dir.glob("*/*.json")) if runs_dir.is_dir() else []:
            rel = path.relative_to(out).as_posix()
            if rel not in expected:
                note = f"{rel}: not a run of this study (ignored)"
                notes.append(note)
                warnings.warn(note, StudyWarning, stacklevel=3)
    for task in tasks:
        path = out / task.relpath
        if not path.exists():
            continue
        try:
            found[task.index] = read_run(path, task, digest)
        except CorruptRunFile as exc:
            if not repair:
                notes.append(f"{task.relpath}: corrupted run file ({exc}); left out")
                continue
            stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%S%f")
            dest = out / "runs" / ".corrupt" / task.optimizer / f"{path.name}.{stamp}"
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.replace(path, dest)
            note = (
                f"{task.relpath}: corrupted run file ({exc}); moved to "
                f"{dest.relative_to(out).as_posix()} and the run is redone"
            )
            notes.append(note)
            warnings.warn(note, StudyWarning, stacklevel=3)
    return found


# --------------------------------------------------------------------------------------------
# Markers and tables
# --------------------------------------------------------------------------------------------


def mark_running(out: Path, done: int, total: int) -> None:
    """Write ``INCOMPLETE`` (state ``running``) and remove ``COMPLETE`` at a session's start."""
    with contextlib.suppress(FileNotFoundError):
        (out / "COMPLETE").unlink()
    if done < total:
        atomic_write_json(
            out / "INCOMPLETE",
            {
                "state": "running",
                "done": done,
                "total": total,
                "pid": os.getpid(),
                "host": socket.gethostname(),
                "updated": now(),
            },
        )


def mark_incomplete(
    out: Path,
    done: Collection[int],
    tasks: Sequence[RunTask],
    failures: Mapping[str, str],
    state: str,
    notes: Sequence[str],
) -> None:
    """Write ``INCOMPLETE`` with the missing and failed runs (``done``: finished task indices)."""
    missing = [t.task_id for t in tasks if t.index not in done]
    atomic_write_json(
        out / "INCOMPLETE",
        {
            "state": state,
            "done": len(done),
            "total": len(tasks),
            "missing": missing,
            "failures": dict(failures),
            "warnings": list(notes),
            "updated": now(),
            "hint": "rerun with resume=True (--resume) to finish the missing runs",
        },
    )


def mark_complete(out: Path, summary: Mapping[str, Any]) -> None:
    """Write ``COMPLETE`` (``summary`` after ``state``) and remove ``INCOMPLETE``."""
    atomic_write_json(out / "COMPLETE", {"state": "complete", **summary})
    with contextlib.suppress(FileNotFoundError):
        (out / "INCOMPLETE").unlink()


def _markdown_table(df: pd.DataFrame) -> str:
    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return "nan" if math.isnan(v) else f"{v:.6g}"
        return str(v)

    header = "| " + " | ".join(map(str, df.columns)) + " |"
    sep = "|" + "|".join(":---:" for _ in df.columns) + "|"
    body = ["| " + " | ".join(fmt(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([header, sep, *body]) + "\n"


def table_records(df: pd.DataFrame) -> list[dict[str, Any]]:
    """Rows as JSON values at full precision (NaN -> None)."""
    return [
        {k: jsonable(v, str(k)) if not isinstance(v, str) else v for k, v in row.items()}
        for row in df.to_dict(orient="records")
    ]


def write_tables(out: Path, name: str, stats: pd.DataFrame, convergence: pd.DataFrame) -> None:
    """Write the statistics (CSV and Markdown) and the convergence data (CSV) of study ``name``."""
    with atomic_open(out / f"{STATS_NAME}.csv", "w", newline="") as fh:
        stats.to_csv(fh, index=False)
    title = f"# {name}: final J over runs (std with ddof=1)\n\n"
    atomic_write_text(out / f"{STATS_NAME}.md", title + _markdown_table(stats))
    with atomic_open(out / "convergence.csv", "w", newline="") as fh:
        convergence.to_csv(fh, index=False)
