"""Toy run functions and helpers shared by the study tests (and their subprocess drivers)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from lfckit.studies import RunTask, StudySpec

SRC = str(Path(__file__).resolve().parents[2] / "src")
STAT_COLUMNS = ["optimizer", "runs", "min", "max", "mean", "std", "median", "best_run", "best_seed"]


def sphere_search(task: RunTask) -> dict:
    """Random search on a shifted sphere: reproducible from the task's seed alone."""
    rng = task.rng()
    dim = int(task.options.get("dim", 3))
    scale = float(task.options.get("scale", 1.0))
    shift = float(task.overrides.get("shift", 0.5))
    x = rng.uniform(-2.0, 2.0, dim)
    best = float(np.sum((x - shift) ** 2))
    nfev, history = 1, []
    for it in range(task.iters + 1):
        cand = x + scale * rng.standard_normal((task.pop, dim)) / (1.0 + it)
        f = np.sum((cand - shift) ** 2, axis=1)
        nfev += task.pop
        i = int(np.argmin(f))
        if f[i] < best:
            best, x = float(f[i]), cand[i]
        history.append(
            {
                "iteration": it,
                "best": best,
                "mean": float(f.mean()),
                "evaluations": nfev,
                "time": 0.0,
            }
        )
    counter = os.environ.get("LFCKIT_TEST_COUNTER")
    if counter:
        with open(counter, "a", encoding="utf-8") as fh:
            fh.write(task.task_id + "\n")
    return {"fun": best, "x": x, "nfev": nfev, "nit": task.iters, "history": history}


def failing_on_run_1(task: RunTask) -> dict:
    if task.run == 1:
        raise RuntimeError("boom in run 1")
    return sphere_search(task)


def bad_return(task: RunTask) -> int:
    return 42


def small_spec(**changes) -> StudySpec:
    base = dict(
        name="toy",
        case="case.toml",
        optimizers=["ga", "pso", "wca"],
        runs=3,
        seed=11,
        pop=6,
        iters=8,
        options={"wca": {"scale": 0.3}},
    )
    base.update(changes)
    return StudySpec(**base)


def outcomes(result) -> list[tuple]:
    """What a run computed (everything but its timing)."""
    return [
        (
            r.task_id,
            r.fun,
            r.x,
            r.nfev,
            r.nit,
            r.entropy,
            r.spawn_key,
            {k: v for k, v in r.history.items() if k != "time"},
        )
        for r in result.records
    ]


def counted(path: Path) -> list[str]:
    return path.read_text().split() if path.exists() else []
