"""Tests of lfckit.studies.executors and of studies run on each back end."""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import signal
import threading
import time

import numpy as np
import pandas as pd
import pytest

from lfckit.errors import ConfigError
from lfckit.studies import RunTask, StudySpec, run_study
from lfckit.studies.executors import (
    THREAD_ENV,
    DaskExecutor,
    ProcessPool,
    SerialExecutor,
    make_executor,
    open_executor,
)

STATS = ["optimizer", "runs", "min", "max", "mean", "std", "median", "best_run", "best_seed"]


def toy_run(task: RunTask) -> dict:
    """Random search on a sphere, from the task's seed only (CPU-light)."""
    rng = task.rng()
    scale = float(task.options.get("scale", 1.0))
    x = rng.uniform(-2.0, 2.0, 4)
    best, history = float(np.sum((x - 0.25) ** 2)), []
    for it in range(task.iters + 1):
        cand = x + scale * rng.standard_normal((task.pop, 4)) / (1.0 + it)
        f = np.sum((cand - 0.25) ** 2, axis=1)
        i = int(np.argmin(f))
        if f[i] < best:
            best, x = float(f[i]), cand[i]
        history.append(
            {
                "iteration": it,
                "best": best,
                "mean": float(f.mean()),
                "evaluations": 1 + (it + 1) * task.pop,
                "time": 0.0,
            }
        )
    return {"fun": best, "x": x, "history": history}


def worker_report() -> dict:
    """What a worker thread runs with."""
    import numba

    try:  # the environment the process was started with (before any import)
        with open("/proc/self/environ", "rb") as fh:
            start = dict(item.split(b"=", 1) for item in fh.read().split(b"\0") if b"=" in item)
        initial = {k: start.get(k.encode(), b"").decode() or None for k in THREAD_ENV}
    except OSError:  # pragma: no cover - not Linux
        initial = None
    return {
        "initial_env": initial,
        "env": {k: os.environ.get(k) for k in THREAD_ENV},
        "numba_threads": numba.get_num_threads(),
        "sigint_ignored": signal.getsignal(signal.SIGINT) == signal.SIG_IGN,
        "pid": os.getpid(),
    }


def spec() -> StudySpec:
    return StudySpec(
        name="executors",
        case="case.toml",
        optimizers=["ga", "pso", "wca"],
        runs=4,
        seed=5,
        pop=8,
        iters=12,
        options={"pso": {"scale": 0.5}},
    )


@pytest.fixture(scope="module")
def dask_executor():
    pytest.importorskip("distributed")
    ex = DaskExecutor.local(2)
    yield ex
    ex.shutdown()


# ---------------------------------------------------------------------------- serial


def test_serial_executor_runs_inline():
    ex = SerialExecutor()
    fut = ex.submit(threading.get_ident)
    assert fut.done() and fut.result() == threading.get_ident()
    bad = ex.submit(int, "x")
    assert isinstance(bad.exception(), ValueError)

    def interrupt():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ex.submit(interrupt)
    ex.shutdown()
    with pytest.raises(RuntimeError, match="after shutdown"):
        ex.submit(int, "1")


# ---------------------------------------------------------------------------- factory


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"workers": 2, "dask_local": 2}, "dask_local"),
        ({"workers": 2, "scheduler": "tcp://x:1"}, "scheduler"),
        ({"scheduler": "tcp://x:1", "dask_local": 1}, "dask_local"),
        ({"workers": 0}, "workers"),
        ({"workers": 1.5}, "workers"),
        ({"dask_local": 0}, "dask_local"),
        ({"scheduler": ""}, "scheduler"),
    ],
)
def test_make_executor_errors_name_the_option(kwargs, field):
    with pytest.raises(ConfigError) as info:
        make_executor(**kwargs)
    assert info.value.field == field


def test_make_executor_kinds():
    assert isinstance(make_executor(workers=1), SerialExecutor)
    with make_executor(workers=2) as pool:
        assert isinstance(pool, ProcessPool) and pool.n_workers == 2 and pool.max_pending == 3
    with pytest.raises(ConfigError, match="start method"):
        ProcessPool(2, start_method="thread")


def test_unreachable_scheduler_is_a_config_error():
    pytest.importorskip("distributed")
    with pytest.raises(ConfigError, match="cannot connect") as info:
        DaskExecutor.connect("tcp://127.0.0.1:9", timeout=0.5)
    assert info.value.field == "scheduler"


# ---------------------------------------------------------------------------- threads


def test_pool_workers_are_pinned_and_ignore_sigint():
    saved = {k: os.environ.get(k) for k in THREAD_ENV}
    with open_executor(workers=2) as ex:
        reports = [f.result() for f in [ex.submit(worker_report) for _ in range(4)]]
    for report in reports:
        assert report["env"] == THREAD_ENV
        assert report["initial_env"] in (THREAD_ENV, None)  # set before the worker imported
        assert report["numba_threads"] == 1
        assert report["sigint_ignored"]
        assert report["pid"] != os.getpid()
    assert {k: os.environ.get(k) for k in THREAD_ENV} == saved  # parent left as it was


def test_dask_workers_are_pinned(dask_executor):
    reports = [f.result() for f in [dask_executor.submit(worker_report) for _ in range(4)]]
    for report in reports:
        assert report["env"] == THREAD_ENV
        assert report["numba_threads"] == 1
        assert report["pid"] != os.getpid()
    assert dask_executor.n_workers == 2 == dask_executor.max_pending


def test_dask_future_errors_come_back(dask_executor):
    fut = dask_executor.submit(int, "not a number")
    assert isinstance(fut.exception(timeout=30), ValueError)


def test_open_executor_terminates_on_error():
    start = time.perf_counter()
    with pytest.raises(RuntimeError, match="stop"), open_executor(workers=2) as ex:
        ex.submit(time.sleep, 0.2).result()  # workers are up
        ex.submit(time.sleep, 120)
        processes = list(ex._processes.values())
        raise RuntimeError("stop")
    assert time.perf_counter() - start < 60  # it did not wait for the 120 s task
    assert processes and all(not p.is_alive() for p in processes)


# ---------------------------------------------------------------------------- same numbers


def outcomes(result) -> list[tuple]:
    return [
        (r.task_id, r.fun, r.x, {k: v for k, v in r.history.items() if k != "time"})
        for r in result.records
    ]


def test_serial_pool_and_dask_give_identical_tables(tmp_path, dask_executor):
    serial = run_study(spec(), toy_run, tmp_path / "serial", executor=SerialExecutor())
    with open_executor(workers=2) as pool:
        pooled = run_study(spec(), toy_run, tmp_path / "pool", executor=pool)
    dasked = run_study(spec(), toy_run, tmp_path / "dask", executor=dask_executor)
    reference = serial.statistics()[STATS]
    for other in (pooled, dasked):
        assert other.complete
        table = other.statistics()[STATS]
        pd.testing.assert_frame_equal(table, reference, check_exact=True)
        for col in ("min", "max", "mean", "std", "median"):  # bitwise
            assert table[col].to_numpy().tobytes() == reference[col].to_numpy().tobytes()
        assert outcomes(other) == outcomes(serial)
    for other in (pooled, dasked):  # the runs really ran elsewhere
        pids = {
            json.loads((other.out_dir / r.path).read_text())["worker"]["pid"] for r in other.records
        }
        assert os.getpid() not in pids


def test_default_executor_is_a_local_pool(tmp_path):
    result = run_study(spec(), toy_run, tmp_path / "default")
    assert result.complete
    serial = run_study(spec(), toy_run, tmp_path / "serial", executor=SerialExecutor())
    assert outcomes(result) == outcomes(serial)


def test_plain_process_pool_executor_works(tmp_path):
    with cf.ProcessPoolExecutor(2) as ex:
        result = run_study(spec(), toy_run, tmp_path / "plain", executor=ex)
    assert result.complete
