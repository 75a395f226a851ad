"""Studies: many independent tuning runs (grid point × optimizer × run), resumable, nothing lost.

A study (the paper's Table 3 is 3 optimizers × 10 runs of Case 1) is described by a frozen
:class:`StudySpec`, enumerated into :class:`RunTask` objects by :func:`make_tasks`, and executed
by :func:`run_study` on any :class:`concurrent.futures.Executor` (see
:mod:`lfckit.studies.executors`). What one run does is injected: ``run_fn(task)`` is a picklable
module-level callable that tunes one controller and returns an ``OptimizeResult``-like object.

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

Every file is written atomically (temporary file + rename), and run files are written by the
process that calls :func:`run_study`, never by workers, so Dask workers need no access to the
folder and a killed study leaves only whole files.

Seeds
-----
One child of ``numpy.random.SeedSequence(spec.seed)`` per **run index**, shared by every
optimizer and grid point: run ``k`` of any optimizer uses
``SeedSequence(spec.seed, spawn_key=(k,))``, which is ``SeedSequence(spec.seed).spawn(n)[k]`` for
any ``n > k``. These are common random numbers: run ``k`` of GA, PSO and WCA starts from the same
random stream (the fair comparison), adding an optimizer or a grid point changes no other run,
and raising ``runs`` keeps the seeds of the existing runs. Each run file records ``entropy``
and ``spawn_key``, so one run is reproduced alone with :meth:`RunTask.seed_sequence`.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import dataclasses
import hashlib
import json
import math
import os
import platform
import signal
import socket
import sys
import threading
import time
import tomllib
import traceback
import warnings
from collections import deque
from collections.abc import Callable, Iterator, Mapping, Sequence
from datetime import UTC, datetime
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, Strict, ValidationError
from pydantic import model_validator as _model_validator

from lfckit._io import atomic_open, atomic_write_json, atomic_write_text
from lfckit.errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.figure import Figure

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

STUDY_FORMAT = "lfckit.study/1"
RUN_FORMAT = "lfckit.study.run/1"
SEED_SCHEME = (
    "run k of every optimizer and grid point uses "
    "numpy.random.SeedSequence(seed, spawn_key=(k,)) == SeedSequence(seed).spawn(n)[k]"
)
_NAME_CHARS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.+-")
_HISTORY_KEYS = ("iteration", "best", "mean", "evaluations", "time")


class StudyWarning(UserWarning):
    """Something in a study folder needed attention (a corrupted run file, a failed run)."""


# --------------------------------------------------------------------------------------------
# Spec
# --------------------------------------------------------------------------------------------

StrictStr = Annotated[str, Strict()]
StrictInt = Annotated[int, Strict()]


class StudySpec(BaseModel):
    """What a study runs: a case, optimizers, runs each, seeds, budget, options, a grid.

    Parameters
    ----------
    name : str
        Free-text name of the study.
    case : str
        Path of the case file, kept as written; relative paths are resolved against the study
        file's folder (:func:`load_study`) or the working directory (see :meth:`case_path`).
    optimizers : sequence of str
        Optimizer names as the run function understands them (``"wca"``, ``"ga"``, ...);
        unique, made of letters, digits and ``_.+-`` (they name folders).
    runs : int
        Independent runs per optimizer and grid point, >= 1.
    seed : int
        Root seed, >= 0 (see the module notes for the spawn scheme).
    pop, iters : int
        Population size and iterations of every run, >= 1.
    options : dict of str to dict, optional
        Options per optimizer (keys must be listed in ``optimizers``).
    grid : sequence of dict, optional
        Scenario/parameter overrides; every grid point × optimizer × run is a task. The run
        function interprets the keys.

    Raises
    ------
    ConfigError
        On an unknown key, a missing key, or a wrong type or value, naming the field.

    Notes
    -----
    Values in ``options`` and ``grid`` must be JSON values (strings, finite numbers, booleans,
    lists, tables): the spec is stored in ``study.json`` and hashed.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: StrictStr = Field(min_length=1)
    case: StrictStr = Field(min_length=1)
    optimizers: tuple[StrictStr, ...] = Field(min_length=1)
    runs: StrictInt = Field(ge=1, le=1_000_000)
    seed: StrictInt = Field(ge=0, le=2**128)
    pop: StrictInt = Field(ge=1, le=1_000_000)
    iters: StrictInt = Field(ge=1, le=10_000_000)
    options: dict[StrictStr, dict[StrictStr, Any]] = Field(default_factory=dict)
    grid: tuple[dict[StrictStr, Any], ...] | None = None

    _base_dir: str | None = PrivateAttr(default=None)
    _source: str | None = PrivateAttr(default=None)

    def __init__(self, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise _config_error(exc, prefix="study") from None

    @_model_validator(mode="after")
    def _check(self) -> StudySpec:
        seen: set[str] = set()
        for i, name in enumerate(self.optimizers):
            if not name or set(name) - _NAME_CHARS or name.startswith("."):
                raise ValueError(
                    f"optimizers[{i}]: {name!r} is not a valid optimizer name "
                    "(letters, digits and _.+- only; it names a folder)"
                )
            if name in seen:
                raise ValueError(f"optimizers[{i}]: {name!r} is listed twice")
            seen.add(name)
        for key, opts in self.options.items():
            if key not in seen:
                raise ValueError(
                    f"options.{key}: {key!r} is not one of the optimizers {list(self.optimizers)}"
                )
            _check_json_value(opts, f"options.{key}")
        if self.grid is not None:
            if len(self.grid) == 0:
                raise ValueError("grid: is empty; omit it for a study without a grid")
            for j, point in enumerate(self.grid):
                _check_json_value(point, f"grid[{j}]")
        return self

    @property
    def source(self) -> Path | None:
        """The study file this spec was loaded from, if any."""
        return None if self._source is None else Path(self._source)

    def case_path(self) -> Path:
        """Absolute path of the case file (relative to the study file, or to the cwd)."""
        path = Path(self.case).expanduser()
        if not path.is_absolute():
            path = Path(self._base_dir or os.getcwd()) / path
        return path.resolve()

    def n_tasks(self) -> int:
        """Number of runs in the study: grid points × optimizers × runs."""
        return len(self.grid or [None]) * len(self.optimizers) * self.runs

    def to_json(self) -> dict[str, Any]:
        """The spec as JSON values, without fields left at their defaults."""
        return self.model_dump(mode="json", exclude_defaults=True)


def _check_json_value(value: Any, where: str) -> None:
    if isinstance(value, bool) or value is None or isinstance(value, str | int):
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{where}: {value!r} is not a finite number")
        return
    if isinstance(value, Mapping):
        for key, item in value.items():
            if not isinstance(key, str):
                raise ValueError(f"{where}: key {key!r} is not a string")
            _check_json_value(item, f"{where}.{key}")
        return
    if isinstance(value, list | tuple):
        for i, item in enumerate(value):
            _check_json_value(item, f"{where}[{i}]")
        return
    raise ValueError(
        f"{where}: {value!r} ({type(value).__name__}) is not a JSON value "
        "(string, number, boolean, list or table)"
    )


def _loc_to_field(loc: Sequence[Any]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _config_error(exc: ValidationError, *, prefix: str, source: str | None = None) -> ConfigError:
    messages = []
    first_field: str | None = None
    for err in exc.errors():
        loc = list(err.get("loc", ()))
        kind = err.get("type", "")
        msg = str(err.get("msg", ""))
        if kind == "value_error":
            # our own model validator: "field: reason"
            text = msg.removeprefix("Value error, ")
            head, _, reason = text.partition(": ")
            field = f"{prefix}.{head}" if reason else prefix
            reason = reason or text
        else:
            field = ".".join(filter(None, [prefix, _loc_to_field(loc)]))
            if kind == "extra_forbidden":
                allowed = ", ".join(StudySpec.model_fields)
                reason = f"unknown key {loc[-1]!r}; allowed keys: {allowed}"
            elif kind == "missing":
                reason = "missing required key"
            else:
                got = err.get("input")
                reason = f"{msg} (got {got!r})"
        first_field = first_field or field
        messages.append(f"{field}: {reason}" if len(exc.errors()) > 1 else reason)
    return ConfigError("; ".join(messages), field=first_field, source=source)


def load_study(path: str | os.PathLike[str]) -> StudySpec:
    """Read a study file: one ``[study]`` table of :class:`StudySpec` fields.

    Parameters
    ----------
    path : path-like
        TOML file. ``case`` inside it is resolved against the file's folder.

    Returns
    -------
    StudySpec

    Raises
    ------
    ConfigError
        If the file is missing or not TOML, holds keys other than ``[study]``, a field is
        unknown, missing or invalid (the error names it), or the case file does not exist.

    Examples
    --------
    A study file::

        [study]
        name = "case1-table3"
        case = "case1.toml"
        optimizers = ["ga", "pso", "wca"]
        runs = 10
        seed = 2024
        pop = 50
        iters = 50

        [study.options.wca]
        n_sr = 4

        [[study.grid]]          # optional: each point x optimizer x run is a task
        load = 0.01
    """
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError("study file not found", source=source) from None
    except OSError as exc:
        raise ConfigError(f"cannot read study file: {exc}", source=source) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"not valid TOML: {exc}", source=source) from None
    for key in data:
        if key != "study":
            raise ConfigError(
                f"unknown key {key!r}; a study file holds one [study] table",
                field=key,
                source=source,
            )
    table = data.get("study")
    if not isinstance(table, dict):
        raise ConfigError("missing [study] table", field="study", source=source)
    try:
        spec = StudySpec(**table)
    except ConfigError as exc:
        raise ConfigError(exc.reason, field=exc.field, source=source) from None
    spec._base_dir = str(path.resolve().parent)
    spec._source = str(path.resolve())
    case = spec.case_path()
    if not case.is_file():
        raise ConfigError(
            f"case file {spec.case!r} not found (looked for {case})",
            field="study.case",
            source=source,
        )
    return spec


def _canonical_json(obj: Any) -> str:
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


def spec_hash(spec: StudySpec, extra: Any = None) -> str:
    """Stable SHA-256 of a study: its spec plus whatever ``extra`` identifies (JSON values).

    Parameters
    ----------
    spec : StudySpec
    extra : JSON value, optional
        What else fixes the results, e.g. the contents hash of the case file
        (:func:`file_digest`) and the problem's version.

    Returns
    -------
    str
        64 hex digits. Key order, tuples vs lists and fields left at their defaults do not
        change it; the case path is hashed as written, not as resolved.
    """
    payload = {"format": STUDY_FORMAT, "spec": spec.to_json(), "extra": extra}
    return hashlib.sha256(_canonical_json(payload).encode("utf-8")).hexdigest()


def file_digest(path: str | os.PathLike[str]) -> str:
    """SHA-256 of a file's bytes, as ``"sha256:<hex>"`` (for ``extra`` of :func:`spec_hash`)."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return f"sha256:{digest.hexdigest()}"


# --------------------------------------------------------------------------------------------
# Tasks
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class RunTask:
    """One tuning run: what ``run_fn`` receives.

    Attributes
    ----------
    index : int
        Position in the study's task order (grid point, optimizer, run).
    task_id : str
        ``"<optimizer>/run_<k>"`` or ``"<optimizer>/run_<k>_g<j>"``.
    optimizer : str
        Optimizer name.
    run : int
        Run index ``k`` (from 0).
    grid_index : int or None
        Grid point ``j`` (from 0), None without a grid.
    overrides : dict
        The grid point's overrides (empty without a grid).
    case : str
        Absolute path of the case file.
    pop, iters : int
        Population size and iterations.
    options : dict
        The optimizer's options from the spec.
    entropy : int
        Root seed.
    spawn_key : tuple of int
        ``(k,)``; the run's seed is ``SeedSequence(entropy, spawn_key=spawn_key)``.
    spec_hash : str
        Hash of the study the run belongs to.
    study : str
        Study name.
    """

    index: int
    task_id: str
    optimizer: str
    run: int
    grid_index: int | None
    overrides: Mapping[str, Any]
    case: str
    pop: int
    iters: int
    options: Mapping[str, Any]
    entropy: int
    spawn_key: tuple[int, ...]
    spec_hash: str = ""
    study: str = ""

    @property
    def relpath(self) -> str:
        """Path of the run file inside the study folder."""
        suffix = "" if self.grid_index is None else f"_g{self.grid_index}"
        return f"runs/{self.optimizer}/run_{self.run}{suffix}.json"

    def seed_sequence(self) -> np.random.SeedSequence:
        """A fresh ``SeedSequence`` of this run (pass it as ``rng=`` to an optimizer)."""
        return np.random.SeedSequence(self.entropy, spawn_key=self.spawn_key)

    def rng(self) -> np.random.Generator:
        """``numpy.random.default_rng(self.seed_sequence())``."""
        return np.random.default_rng(self.seed_sequence())


def make_tasks(spec: StudySpec, spec_hash: str = "") -> list[RunTask]:
    """Enumerate a study's runs: for each grid point, for each optimizer, for each run index.

    Parameters
    ----------
    spec : StudySpec
    spec_hash : str, optional
        Stored in each task (and so in each run file).

    Returns
    -------
    list of RunTask
        Deterministic order; seeds per the module notes (one child per run index).
    """
    points: list[tuple[int | None, Mapping[str, Any]]]
    points = [(None, {})] if spec.grid is None else list(enumerate(spec.grid))
    case = str(spec.case_path())
    tasks = []
    for j, overrides in points:
        for optimizer in spec.optimizers:
            for k in range(spec.runs):
                suffix = "" if j is None else f"_g{j}"
                tasks.append(
                    RunTask(
                        index=len(tasks),
                        task_id=f"{optimizer}/run_{k}{suffix}",
                        optimizer=optimizer,
                        run=k,
                        grid_index=j,
                        overrides=dict(overrides),
                        case=case,
                        pop=spec.pop,
                        iters=spec.iters,
                        options=dict(spec.options.get(optimizer, {})),
                        entropy=spec.seed,
                        spawn_key=(k,),
                        spec_hash=spec_hash,
                        study=spec.name,
                    )
                )
    return tasks


# --------------------------------------------------------------------------------------------
# Executing one task (runs in a worker)
# --------------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def _versions() -> dict[str, str | None]:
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


def _jsonable(value: Any, what: str) -> Any:
    """Plain JSON values from numpy scalars/arrays, mappings and sequences (NaN/inf -> None)."""
    if value is None or isinstance(value, str | bool):
        return value
    if isinstance(value, int | float | np.number | np.bool_):
        return _json_number(value, what, finite=False)
    if isinstance(value, np.ndarray):
        return [_jsonable(v, what) for v in value.tolist()]
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v, f"{what}.{k}") for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v, what) for v in value]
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
        return {str(c): _jsonable(list(history[c]), f"history.{c}") for c in history.columns}
    if isinstance(history, np.ndarray) and history.dtype.names:
        return {n: _jsonable(history[n], f"history.{n}") for n in history.dtype.names}
    if isinstance(history, Mapping):
        cols = {str(k): _jsonable(list(v), f"history.{k}") for k, v in history.items()}
    else:
        rows = [_record_to_dict(r) for r in history]
        keys: list[str] = []
        for row in rows:
            keys.extend(k for k in row if k not in keys)
        cols = {k: _jsonable([row.get(k) for row in rows], f"history.{k}") for k in keys}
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
                details[name] = _jsonable(value, name)
    if details:
        doc["details"] = details
    extra = _get(out, "extra")
    if extra is not None:
        doc["extra"] = _jsonable(extra, "extra")
    return doc


def execute_task(run_fn: Callable[[RunTask], Any], task: RunTask) -> dict[str, Any]:
    """Run ``run_fn(task)`` and return its outcome as plain JSON values (runs in a worker).

    Parameters
    ----------
    run_fn : callable
        ``run_fn(task) -> OptimizeResult-like`` (see :func:`run_study`).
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
    doc["versions"] = _versions()
    return doc


# --------------------------------------------------------------------------------------------
# Records and results
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class RunRecord:
    """One finished run as stored in its run file.

    Attributes
    ----------
    task_id, optimizer : str
    run : int
    grid_index : int or None
    fun : float
        Final (best) objective J.
    x : tuple of float
        Best parameter vector.
    nfev, nit : int or None
    runtime_s : float, s
        Wall time of the run in its worker.
    entropy : int
    spawn_key : tuple of int
    history : dict of str to list
        Columns per iteration, as the run function's history records named them
        (``iteration, best, mean, nfev, time`` from :func:`lfckit.optim.minimize`;
        ``evaluations`` is accepted for ``nfev``); non-finite values are stored as None.
    path : str
        The run file, relative to the study folder.
    """

    task_id: str
    optimizer: str
    run: int
    grid_index: int | None
    fun: float
    x: tuple[float, ...]
    nfev: int | None
    nit: int | None
    runtime_s: float
    entropy: int
    spawn_key: tuple[int, ...]
    history: Mapping[str, list[Any]]
    path: str

    @classmethod
    def from_doc(cls, doc: Mapping[str, Any], path: str) -> RunRecord:
        """Build from a run file's JSON (already validated)."""
        return cls(
            task_id=doc["task_id"],
            optimizer=doc["optimizer"],
            run=doc["run"],
            grid_index=doc["grid_index"],
            fun=float(doc["fun"]),
            x=tuple(float(v) for v in doc["x"]),
            nfev=doc.get("nfev"),
            nit=doc.get("nit"),
            runtime_s=float(doc["runtime_s"]),
            entropy=doc["seed"]["entropy"],
            spawn_key=tuple(doc["seed"]["spawn_key"]),
            history=doc.get("history") or {},
            path=path,
        )

    @property
    def seed(self) -> str:
        """``"<entropy>:<spawn key>"``, e.g. ``"2024:3"``."""
        return f"{self.entropy}:{'.'.join(map(str, self.spawn_key))}"

    def curve(
        self, x: Literal["iteration", "evaluations"] = "iteration"
    ) -> tuple[np.ndarray, np.ndarray]:
        """Best-so-far J against iterations or evaluations (empty arrays without history)."""
        h = self.history
        key = x if x in h or x != "evaluations" else "nfev"
        if "best" not in h or key not in h or not h["best"]:
            return np.empty(0), np.empty(0)
        xs = np.array([np.nan if v is None else v for v in h[key]], dtype=float)
        best = np.array([np.nan if v is None else v for v in h["best"]], dtype=float)
        ok = np.isfinite(xs) & np.isfinite(best)
        xs, best = xs[ok], best[ok]
        return xs, np.minimum.accumulate(best) if best.size else best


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


def _step_resample(xs: np.ndarray, ys: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Value of a right-continuous step curve at ``grid`` (NaN before its first point)."""
    idx = np.searchsorted(xs, grid, side="right") - 1
    out = np.full(grid.shape, np.nan)
    ok = idx >= 0
    out[ok] = ys[idx[ok]]
    return out


@dataclasses.dataclass(frozen=True)
class StudyResult:
    """The finished runs of a study and their statistics.

    Attributes
    ----------
    spec : StudySpec
    spec_hash : str
    out_dir : Path or None
    records : tuple of RunRecord
        Finished runs in task order (grid point, optimizer, run).
    total : int
        Runs in the study.
    failures : dict of str to str
        Task id to error message, for runs that raised in this session.
    warnings : tuple of str
        Problems met in the folder (corrupted files moved aside, ...).
    interrupted : bool
        The session was stopped by Ctrl-C (or SIGTERM) before all runs were done.
    elapsed_s : float, s
        Wall time of this session.
    """

    spec: StudySpec
    spec_hash: str
    out_dir: Path | None
    records: tuple[RunRecord, ...]
    total: int
    failures: Mapping[str, str] = dataclasses.field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    interrupted: bool = False
    elapsed_s: float = 0.0

    @property
    def complete(self) -> bool:
        """Every run of the study is finished."""
        return len(self.records) == self.total

    def _groups(self) -> Iterator[tuple[int | None, str, list[RunRecord]]]:
        points = [None] if self.spec.grid is None else list(range(len(self.spec.grid)))
        for j in points:
            for opt in self.spec.optimizers:
                recs = [r for r in self.records if r.optimizer == opt and r.grid_index == j]
                if recs:
                    yield j, opt, recs

    def to_pandas(self) -> pd.DataFrame:
        """One row per finished run: ids, seed, final J, nfev, nit, runtime and x."""
        import pandas as pd

        rows = []
        for r in self.records:
            row: dict[str, Any] = {
                "task_id": r.task_id,
                "optimizer": r.optimizer,
                "run": r.run,
                "grid": r.grid_index,
                "seed": r.seed,
                "fun": r.fun,
                "nfev": r.nfev,
                "nit": r.nit,
                "runtime_s": r.runtime_s,
            }
            row.update({f"x{i}": v for i, v in enumerate(r.x)})
            rows.append(row)
        df = pd.DataFrame(rows)
        if self.spec.grid is None and "grid" in df:
            df = df.drop(columns="grid")
        return df

    def table3(self) -> pd.DataFrame:
        """Statistics of the final J per optimizer, like the paper's Table 3.

        Returns
        -------
        pandas.DataFrame
            Columns ``optimizer, runs, min, max, mean, std, median, best_run, best_seed,
            mean_time_s`` (and ``grid`` first when the study has a grid). ``std`` uses
            ``ddof=1`` like MATLAB's ``std`` (NaN for a single run); ``best_seed`` is
            ``"<entropy>:<spawn key>"``; ``mean_time_s`` is the mean wall time of a run.

        Notes
        -----
        Values are computed over the runs in run order, so the table does not depend on the
        order in which runs finished or on the executor; only ``mean_time_s`` is a timing.
        """
        import pandas as pd

        rows = []
        for j, opt, recs in self._groups():
            fun = np.array([r.fun for r in recs])
            best = recs[int(np.argmin(fun))]
            row: dict[str, Any] = {} if self.spec.grid is None else {"grid": j}
            row.update(
                optimizer=opt,
                runs=len(recs),
                min=float(fun.min()),
                max=float(fun.max()),
                mean=float(fun.mean()),
                std=float(fun.std(ddof=1)) if len(recs) > 1 else math.nan,
                median=float(np.median(fun)),
                best_run=best.run,
                best_seed=best.seed,
                mean_time_s=float(np.mean([r.runtime_s for r in recs])),
            )
            rows.append(row)
        columns = ([] if self.spec.grid is None else ["grid"]) + [
            "optimizer",
            "runs",
            "min",
            "max",
            "mean",
            "std",
            "median",
            "best_run",
            "best_seed",
            "mean_time_s",
        ]
        return pd.DataFrame(rows, columns=columns)

    def best(self, optimizer: str, grid_index: int | None = None) -> RunRecord:
        """The run of ``optimizer`` with the lowest final J (lowest run index on ties)."""
        recs = [r for r in self.records if r.optimizer == optimizer and r.grid_index == grid_index]
        if not recs:
            raise KeyError(f"no finished run of optimizer {optimizer!r} (grid {grid_index})")
        return min(recs, key=lambda r: (r.fun, r.run))

    def convergence(self, x: Literal["iteration", "evaluations"] = "iteration") -> pd.DataFrame:
        """Convergence data per optimizer: best run's curve and the band over runs.

        Parameters
        ----------
        x : {"iteration", "evaluations"}
            Abscissa. Curves are best-so-far J, resampled as step functions on the union of
            the runs' abscissae (a run counts from its first point on).

        Returns
        -------
        pandas.DataFrame
            Long format: ``[grid,] optimizer, <x>, best_run, mean, std, min, max, n`` where
            ``best_run`` is the curve of the run with the lowest final J, ``std`` uses
            ``ddof=1`` and ``n`` is the number of runs defined at that point.
        """
        import pandas as pd

        if x not in ("iteration", "evaluations"):
            raise ConfigError(f"expected 'iteration' or 'evaluations', got {x!r}", field="x")
        frames = []
        for j, opt, recs in self._groups():
            curves = [(r, *r.curve(x)) for r in recs]
            curves = [c for c in curves if c[1].size]
            if not curves:
                continue
            grid = np.unique(np.concatenate([c[1] for c in curves]))
            ys = np.vstack([_step_resample(cx, cy, grid) for _, cx, cy in curves])
            n = np.sum(np.isfinite(ys), axis=0)
            with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
                warnings.simplefilter("ignore", RuntimeWarning)
                mean = np.nanmean(ys, axis=0)
                std = np.where(n > 1, np.nanstd(ys, axis=0, ddof=1), np.nan)
                lo, hi = np.nanmin(ys, axis=0), np.nanmax(ys, axis=0)
            best_run = self.best(opt, j).run
            best_i = next((i for i, c in enumerate(curves) if c[0].run == best_run), 0)
            frame = pd.DataFrame(
                {
                    "optimizer": opt,
                    x: grid,
                    "best_run": ys[best_i],
                    "mean": mean,
                    "std": std,
                    "min": lo,
                    "max": hi,
                    "n": n,
                }
            )
            if self.spec.grid is not None:
                frame.insert(0, "grid", j)
            frames.append(frame)
        if not frames:
            return pd.DataFrame(
                columns=["optimizer", x, "best_run", "mean", "std", "min", "max", "n"]
            )
        return pd.concat(frames, ignore_index=True)


def plot_convergence(
    result: StudyResult,
    *,
    x: Literal["iteration", "evaluations"] = "iteration",
    grid_index: int | None = None,
    logy: bool | None = None,
) -> Figure:
    """Convergence profiles like the paper's Fig. 4 (a)–(d).

    One panel per optimizer with every run thin and the best run bold, then a last panel with
    each optimizer's best run together.

    Parameters
    ----------
    result : StudyResult
    x : {"iteration", "evaluations"}
        Abscissa.
    grid_index : int, optional
        Grid point to plot (required meaning: None for a study without a grid, else 0 by
        default).
    logy : bool, optional
        Logarithmic J axis; by default when all J are positive and span more than a decade.

    Returns
    -------
    matplotlib.figure.Figure
        Built without pyplot (no global state); save it with ``fig.savefig(...)``.
    """
    from matplotlib.figure import Figure

    if x not in ("iteration", "evaluations"):
        raise ConfigError(f"expected 'iteration' or 'evaluations', got {x!r}", field="x")
    if result.spec.grid is not None and grid_index is None:
        grid_index = 0
    groups = [(opt, recs) for j, opt, recs in result._groups() if j == grid_index]
    n_panels = len(groups) + 1
    ncols = 2 if n_panels <= 4 else 3
    nrows = math.ceil(n_panels / ncols)
    fig = Figure(figsize=(5.0 * ncols, 3.6 * nrows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    values: list[np.ndarray] = []
    letters = "abcdefghijklmnopqrstuvwxyz"
    xlabel = "Iteration" if x == "iteration" else "Function evaluations"
    for i, (opt, recs) in enumerate(groups):
        ax = axes[i]
        color = f"C{i}"
        best = result.best(opt, grid_index)
        for r in recs:
            cx, cy = r.curve(x)
            if cy.size:
                values.append(cy)
                ax.plot(cx, cy, color=color, lw=0.7, alpha=0.45)
        bx, by = best.curve(x)
        if by.size:
            ax.plot(bx, by, color=color, lw=2.2, label=f"best (run {best.run}, J={best.fun:.5g})")
            ax.legend(loc="upper right", fontsize="small")
        ax.set_title(f"({letters[i % 26]}) {opt.upper()}")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("J (best so far)")
    ax = axes[len(groups)]
    for i, (opt, _recs) in enumerate(groups):
        bx, by = result.best(opt, grid_index).curve(x)
        if by.size:
            ax.plot(bx, by, color=f"C{i}", lw=2.0, label=opt.upper())
    ax.set_title(f"({letters[len(groups) % 26]}) Best minimum objective function")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("J (best so far)")
    if groups:
        ax.legend(loc="upper right", fontsize="small")
    for extra_ax in axes[n_panels:]:
        extra_ax.set_visible(False)
    if logy is None and values:
        allv = np.concatenate(values)
        logy = bool(np.all(allv > 0) and allv.max() > 10 * allv.min())
    if logy:
        for a in axes[:n_panels]:
            a.set_yscale("log")
    for a in axes[:n_panels]:
        a.grid(True, alpha=0.3)
    return fig


# --------------------------------------------------------------------------------------------
# The study folder
# --------------------------------------------------------------------------------------------


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


class _CorruptRunFile(Exception):
    pass


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise _CorruptRunFile(f"not valid JSON ({exc})") from None


def _check_run_doc(doc: Any, task: RunTask, digest: str, path: Path) -> None:
    """Raise _CorruptRunFile for a damaged file, ConfigError for a file of another study/task."""
    if not isinstance(doc, dict) or doc.get("format") != RUN_FORMAT:
        raise _CorruptRunFile("not an lfckit run file")
    types = {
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
    for key, typ in types.items():
        if key not in doc:
            raise _CorruptRunFile(f"missing key {key!r}")
        if not isinstance(doc[key], typ) or isinstance(doc[key], bool):
            raise _CorruptRunFile(f"key {key!r} has the wrong type")
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in doc["x"]):
        raise _CorruptRunFile("x is not a list of numbers")
    if not math.isfinite(doc["fun"]):
        raise _CorruptRunFile("fun is not finite")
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


@contextlib.contextmanager
def _folder_lock(out: Path) -> Iterator[None]:
    """One runner per study folder (a stale lock of a dead process on this host is taken over)."""
    lock = out / ".lock"
    host = socket.gethostname()
    me = {"pid": os.getpid(), "host": host, "since": _now()}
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


def _study_doc(spec: StudySpec, digest: str, extra: Any, n_tasks: int) -> dict[str, Any]:
    return {
        "format": STUDY_FORMAT,
        "spec": spec.to_json(),
        "spec_hash": digest,
        "extra": extra,
        "source": None if spec.source is None else str(spec.source),
        "case_resolved": str(spec.case_path()),
        "tasks": n_tasks,
        "seed_scheme": SEED_SCHEME,
        "created": _now(),
        "host": socket.gethostname(),
        "versions": _versions(),
    }


def _prepare_folder(
    out: Path, spec: StudySpec, digest: str, extra: Any, n_tasks: int, resume: bool
) -> None:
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
    atomic_write_json(study_json, _study_doc(spec, digest, extra, n_tasks))


def _scan_runs(
    out: Path, tasks: Sequence[RunTask], digest: str, notes: list[str]
) -> dict[int, RunRecord]:
    """Valid finished runs by task index; corrupted files moved aside (noted); foreign -> error."""
    found: dict[int, RunRecord] = {}
    expected = {t.relpath for t in tasks}
    runs_dir = out / "runs"
    if runs_dir.is_dir():
        for stale in runs_dir.rglob(".*.tmp"):  # a killed atomic write; we hold the lock
            with contextlib.suppress(OSError):
                stale.unlink()
    for stale in out.glob(".*.tmp"):
        with contextlib.suppress(OSError):
            stale.unlink()
    if runs_dir.is_dir():
        for path in sorted(runs_dir.glob("*/*.json")):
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
            doc = _read_json(path)
            _check_run_doc(doc, task, digest, path)
        except _CorruptRunFile as exc:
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
            continue
        found[task.index] = RunRecord.from_doc(doc, task.relpath)
    return found


def _run_doc(task: RunTask, payload: Mapping[str, Any]) -> dict[str, Any]:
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
    doc["finished"] = _now()
    return doc


def _markdown_table(df: pd.DataFrame) -> str:
    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return "nan" if math.isnan(v) else f"{v:.6g}"
        return str(v)

    header = "| " + " | ".join(map(str, df.columns)) + " |"
    sep = "|" + "|".join(":---:" for _ in df.columns) + "|"
    body = ["| " + " | ".join(fmt(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([header, sep, *body]) + "\n"


def _table_records(df: pd.DataFrame) -> list[dict[str, Any]]:
    """Rows as JSON values at full precision (NaN -> None)."""
    return [
        {k: _jsonable(v, str(k)) if not isinstance(v, str) else v for k, v in row.items()}
        for row in df.to_dict(orient="records")
    ]


def _write_tables(out: Path, result: StudyResult) -> None:
    table = result.table3()
    with atomic_open(out / "table3.csv", "w", newline="") as fh:
        table.to_csv(fh, index=False)
    title = f"# {result.spec.name}: final J over runs (std with ddof=1)\n\n"
    atomic_write_text(out / "table3.md", title + _markdown_table(table))
    conv = result.convergence("iteration")
    with atomic_open(out / "convergence.csv", "w", newline="") as fh:
        conv.to_csv(fh, index=False)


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
        Study folder (layout in the module notes).
    executor : concurrent.futures.Executor, optional
        Where runs execute; by default a :class:`~lfckit.studies.executors.ProcessPool` with one
        worker per core, created and shut down here. An executor passed in is not shut down.
    resume : bool
        Continue the study in ``out_dir``: finished runs are reused, missing ones run.
    progress : callable, optional
        Called with a :class:`StudyProgress` after every finished or failed run (in this
        process), e.g. :func:`print_progress`.
    extra_hash : JSON value, optional
        Joins the spec in :func:`spec_hash`, e.g. ``file_digest(spec.case_path())``.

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
    resume reruns it.
    """
    start = time.perf_counter()
    out = Path(out_dir)
    digest = spec_hash(spec, extra=extra_hash)
    tasks = make_tasks(spec, digest)
    total = len(tasks)
    out.mkdir(parents=True, exist_ok=True)
    notes: list[str] = []
    failures: dict[str, str] = {}
    with _folder_lock(out):
        _prepare_folder(out, spec, digest, extra_hash, total, resume)
        records = _scan_runs(out, tasks, digest, notes)
        reused = len(records)
        with contextlib.suppress(FileNotFoundError):
            (out / "COMPLETE").unlink()
        todo = deque(t for t in tasks if t.index not in records)
        if todo:
            atomic_write_json(
                out / "INCOMPLETE",
                {
                    "state": "running",
                    "done": reused,
                    "total": total,
                    "pid": os.getpid(),
                    "host": socket.gethostname(),
                    "updated": _now(),
                },
            )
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
                doc = _run_doc(task, fut.result())
                atomic_write_json(out / task.relpath, doc)
                record = RunRecord.from_doc(json.loads(json.dumps(doc)), task.relpath)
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
                    _mark_incomplete(out, records, tasks, failures, "abandoned", notes)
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
        _write_tables(out, result)
        if result.complete:
            atomic_write_json(
                out / "COMPLETE",
                {
                    "state": "complete",
                    "total": total,
                    "reused": reused,
                    "computed": computed,
                    "finished": _now(),
                    "elapsed_s": result.elapsed_s,
                    "spec_hash": digest,
                    "table3": _table_records(result.table3()),
                },
            )
            with contextlib.suppress(FileNotFoundError):
                (out / "INCOMPLETE").unlink()
        else:
            state = "interrupted" if interrupted else ("broken" if broken else "failed")
            _mark_incomplete(out, records, tasks, failures, state, notes)
        if failures:
            first = next(iter(failures.items()))
            warnings.warn(
                f"{len(failures)} of {total} runs failed (first: {first[0]}: {first[1]}); "
                "resume to rerun them",
                StudyWarning,
                stacklevel=2,
            )
        return result


def _mark_incomplete(
    out: Path,
    records: Mapping[int, RunRecord],
    tasks: Sequence[RunTask],
    failures: Mapping[str, str],
    state: str,
    notes: Sequence[str],
) -> None:
    missing = [t.task_id for t in tasks if t.index not in records]
    atomic_write_json(
        out / "INCOMPLETE",
        {
            "state": state,
            "done": len(records),
            "total": len(tasks),
            "missing": missing,
            "failures": dict(failures),
            "warnings": list(notes),
            "updated": _now(),
            "hint": "rerun with resume=True (--resume) to finish the missing runs",
        },
    )


def read_study(out_dir: str | os.PathLike[str]) -> StudyResult:
    """Read a study folder without running anything (e.g. for a report).

    Run files are checked as on resume, but nothing is moved: a corrupted file is listed in
    ``warnings`` and left out.

    Raises
    ------
    ConfigError
        If ``study.json`` is missing, unreadable or inconsistent with its own hash, or a run
        file belongs to another study or task.
    """
    out = Path(out_dir)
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
    tasks = make_tasks(spec, digest)
    notes: list[str] = []
    records: dict[int, RunRecord] = {}
    for task in tasks:
        p = out / task.relpath
        if not p.exists():
            continue
        try:
            run_doc = _read_json(p)
            _check_run_doc(run_doc, task, digest, p)
        except _CorruptRunFile as exc:
            notes.append(f"{task.relpath}: corrupted run file ({exc}); left out")
            continue
        records[task.index] = RunRecord.from_doc(run_doc, task.relpath)
    return StudyResult(
        spec=spec,
        spec_hash=digest,
        out_dir=out,
        records=tuple(records[i] for i in sorted(records)),
        total=len(tasks),
        warnings=tuple(notes),
    )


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
