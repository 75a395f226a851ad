"""A study's finished runs and their statistics: :class:`RunRecord`, :class:`StudyResult`.

:meth:`StudyResult.statistics` is the per-group table of the final J (min, max, mean, std,
median, best run) that every study writes; :meth:`StudyResult.convergence` the best-so-far
curves over the runs of a group. A group is one optimizer at one grid point. Paper-specific
layouts of these numbers (the paper's Table 3) live in :mod:`lfckit.experiments.table3`.
"""

from __future__ import annotations

import dataclasses
import math
import os
import warnings
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from lfckit.errors import ConfigError
from lfckit.studies.spec import StudySpec
from lfckit.studies.store import load_study_json, scan_runs
from lfckit.studies.tasks import make_tasks

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = ["STAT_COLUMNS", "RunRecord", "StudyResult", "read_study"]

#: columns of :meth:`StudyResult.statistics` (after ``grid`` in a study with a grid)
STAT_COLUMNS = (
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
)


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


def _step_resample(xs: np.ndarray, ys: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Value of a right-continuous step curve at ``grid`` (NaN before its first point)."""
    idx = np.searchsorted(xs, grid, side="right") - 1
    out = np.full(grid.shape, np.nan)
    ok = idx >= 0
    out[ok] = ys[idx[ok]]
    return out


def check_abscissa(x: str) -> None:
    """Raise ConfigError unless ``x`` is ``"iteration"`` or ``"evaluations"``."""
    if x not in ("iteration", "evaluations"):
        raise ConfigError(f"expected 'iteration' or 'evaluations', got {x!r}", field="x")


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

    def groups(self) -> Iterator[tuple[int | None, str, list[RunRecord]]]:
        """``(grid_index, optimizer, records)`` of every group with finished runs, in spec order.

        ``grid_index`` is None in a study without a grid; records are in run order.
        """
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

    def statistics(self) -> pd.DataFrame:
        """Statistics of the final J per group (optimizer, and grid point with a grid).

        Returns
        -------
        pandas.DataFrame
            Columns :data:`STAT_COLUMNS` (``optimizer, runs, min, max, mean, std, median,
            best_run, best_seed, mean_time_s``), and ``grid`` first when the study has a grid.
            ``std`` uses ``ddof=1`` like MATLAB's ``std`` (NaN for a single run);
            ``best_seed`` is ``"<entropy>:<spawn key>"``; ``mean_time_s`` is the mean wall
            time of a run, s.

        Notes
        -----
        Values are computed over the runs in run order, so the table does not depend on the
        order in which runs finished or on the executor; only ``mean_time_s`` is a timing.
        """
        import pandas as pd

        rows = []
        for j, opt, recs in self.groups():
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
        columns = ([] if self.spec.grid is None else ["grid"]) + list(STAT_COLUMNS)
        return pd.DataFrame(rows, columns=columns)

    def best(self, optimizer: str, grid_index: int | None = None) -> RunRecord:
        """The run of ``optimizer`` with the lowest final J (lowest run index on ties)."""
        recs = [r for r in self.records if r.optimizer == optimizer and r.grid_index == grid_index]
        if not recs:
            raise KeyError(f"no finished run of optimizer {optimizer!r} (grid {grid_index})")
        return min(recs, key=lambda r: (r.fun, r.run))

    def convergence(self, x: Literal["iteration", "evaluations"] = "iteration") -> pd.DataFrame:
        """Convergence data per group: best run's curve and the band over runs.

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

        check_abscissa(x)
        frames = []
        for j, opt, recs in self.groups():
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
    spec, digest = load_study_json(out)
    tasks = make_tasks(spec, digest)
    notes: list[str] = []
    docs = scan_runs(out, tasks, digest, notes, repair=False)
    return StudyResult(
        spec=spec,
        spec_hash=digest,
        out_dir=out,
        records=tuple(RunRecord.from_doc(docs[i], tasks[i].relpath) for i in sorted(docs)),
        total=len(tasks),
        warnings=tuple(notes),
    )
