"""Tests of lfckit.studies.runner: running a study, failures, Ctrl-C, kill and resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from study_toys import (
    SRC,
    STAT_COLUMNS,
    bad_return,
    counted,
    failing_on_run_1,
    outcomes,
    small_spec,
    sphere_search,
)

from lfckit.studies import (
    RunTask,
    StudyProgress,
    StudyWarning,
    read_study,
    run_study,
    spec_hash,
)
from lfckit.studies.executors import SerialExecutor


def test_serial_study_writes_folder_and_table(tmp_path):
    out = tmp_path / "out"
    seen: list[StudyProgress] = []
    result = run_study(
        small_spec(),
        sphere_search,
        out,
        executor=SerialExecutor(),
        progress=seen.append,
        extra_hash="sha256:case",
    )
    assert result.complete and not result.interrupted and not result.failures
    assert [r.task_id for r in result.records][:4] == [
        "ga/run_0",
        "ga/run_1",
        "ga/run_2",
        "pso/run_0",
    ]
    assert (out / "COMPLETE").exists() and not (out / "INCOMPLETE").exists()
    assert not (out / ".lock").exists()
    study = json.loads((out / "study.json").read_text())
    assert study["spec_hash"] == spec_hash(small_spec(), extra="sha256:case")
    assert study["spec"]["case"] == "case.toml"
    assert {"numpy", "scipy", "numba", "python", "lfckit"} <= set(study["versions"])
    run = json.loads((out / "runs" / "wca" / "run_2.json").read_text())
    assert run["seed"] == {
        "entropy": 11,
        "spawn_key": [2],
        "scheme": "numpy.random.SeedSequence(entropy, spawn_key=spawn_key)",
    }
    assert run["spec_hash"] == study["spec_hash"]
    assert set(run["history"]) == {"iteration", "best", "mean", "evaluations", "time"}
    assert len(run["history"]["best"]) == 9
    assert run["runtime_s"] >= 0 and "numpy" in run["versions"]
    # one run reproduced alone from its file
    task = RunTask(
        index=0,
        task_id="wca/run_2",
        optimizer="wca",
        run=2,
        grid_index=None,
        overrides={},
        case="",
        pop=6,
        iters=8,
        options={"scale": 0.3},
        entropy=run["seed"]["entropy"],
        spawn_key=tuple(run["seed"]["spawn_key"]),
    )
    assert sphere_search(task)["fun"] == run["fun"]
    # progress
    assert [p.done for p in seen] == list(range(1, 10))
    assert seen[-1].total == 9 and seen[-1].eta_s == 0.0
    assert set(seen[-1].best) == {"ga", "pso", "wca"}
    assert seen[-1].best["wca"] == min(r.fun for r in result.records if r.optimizer == "wca")
    # statistics
    table = result.statistics()
    assert list(table.columns) == [*STAT_COLUMNS, "mean_time_s"]
    wca = np.array([r.fun for r in result.records if r.optimizer == "wca"])
    row = table.set_index("optimizer").loc["wca"]
    assert row["runs"] == 3 and row["min"] == wca.min() and row["max"] == wca.max()
    assert row["mean"] == wca.mean() and row["std"] == np.std(wca, ddof=1)
    assert row["median"] == np.median(wca)
    assert row["best_seed"] == f"11:{row['best_run']}"
    csv = pd.read_csv(out / "table3.csv")
    pd.testing.assert_frame_equal(csv[STAT_COLUMNS], table[STAT_COLUMNS], check_dtype=False)
    assert "| wca | 3 |" in (out / "table3.md").read_text()
    # reading the folder back gives the same result
    again = read_study(out)
    assert again.records == result.records
    pd.testing.assert_frame_equal(again.statistics(), table)


def test_failed_runs_are_recorded_and_rerun_on_resume(tmp_path):
    out = tmp_path / "out"
    with pytest.warns(StudyWarning, match="3 of 9 runs failed"):
        result = run_study(small_spec(), failing_on_run_1, out, executor=SerialExecutor())
    assert not result.complete and len(result.records) == 6
    assert set(result.failures) == {"ga/run_1", "pso/run_1", "wca/run_1"}
    assert "RuntimeError: boom in run 1" in result.failures["ga/run_1"]
    marker = json.loads((out / "INCOMPLETE").read_text())
    assert marker["state"] == "failed" and marker["missing"] == sorted(result.failures)
    assert result.statistics()["runs"].tolist() == [2, 2, 2]
    done = run_study(small_spec(), sphere_search, out, executor=SerialExecutor(), resume=True)
    assert done.complete and not (out / "INCOMPLETE").exists()


def test_bad_run_function_output_is_a_clear_failure(tmp_path):
    with pytest.warns(StudyWarning):
        result = run_study(
            small_spec(runs=1), bad_return, tmp_path / "o", executor=SerialExecutor()
        )
    assert "OptimizeResult-like" in result.failures["ga/run_0"]


def test_keyboard_interrupt_keeps_finished_runs(tmp_path, monkeypatch):
    out = tmp_path / "out"
    counter = tmp_path / "calls.txt"
    monkeypatch.setenv("LFCKIT_TEST_COUNTER", str(counter))

    def stop_after_four(p: StudyProgress) -> None:
        if p.done == 4:
            raise KeyboardInterrupt

    result = run_study(
        small_spec(), sphere_search, out, executor=SerialExecutor(), progress=stop_after_four
    )
    assert result.interrupted and not result.complete and len(result.records) == 4
    marker = json.loads((out / "INCOMPLETE").read_text())
    assert marker["state"] == "interrupted" and marker["done"] == 4 and len(marker["missing"]) == 5
    assert not (out / "COMPLETE").exists() and not (out / ".lock").exists()
    resumed = run_study(small_spec(), sphere_search, out, executor=SerialExecutor(), resume=True)
    assert len(counted(counter)) == 9
    assert resumed.complete and (out / "COMPLETE").exists() and not (out / "INCOMPLETE").exists()
    reference = run_study(small_spec(), sphere_search, tmp_path / "ref", executor=SerialExecutor())
    pd.testing.assert_frame_equal(
        resumed.statistics()[STAT_COLUMNS], reference.statistics()[STAT_COLUMNS]
    )


# ---------------------------------------------------------------------------- kill and resume

DRIVER = textwrap.dedent("""\
    import os, sys, time
    sys.path.insert(0, {src!r})
    sys.path.insert(0, {here!r})
    from study_toys import small_spec, sphere_search
    from lfckit.studies.executors import open_executor
    from lfckit.studies import run_study

    def slow_run(task):
        time.sleep(float(os.environ.get("LFCKIT_TEST_SLEEP", "0.3")))
        return sphere_search(task)

    if __name__ == "__main__":
        workers = int(sys.argv[2])
        with open_executor(workers=workers) as ex:
            r = run_study(small_spec(runs=4), slow_run, sys.argv[1], executor=ex)
        print("INTERRUPTED" if r.interrupted else "DONE", len(r.records), flush=True)
    """)


def start_driver(
    tmp_path: Path, out: Path, counter: Path, workers: int, sleep: float = 0.3
) -> subprocess.Popen:
    driver = tmp_path / "driver.py"
    driver.write_text(DRIVER.format(src=SRC, here=str(Path(__file__).parent)))
    env = dict(
        os.environ, LFCKIT_TEST_COUNTER=str(counter), PYTHONPATH=SRC, LFCKIT_TEST_SLEEP=str(sleep)
    )
    return subprocess.Popen(
        [sys.executable, str(driver), str(out), str(workers)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def wait_for_runs(out: Path, n: int, proc: subprocess.Popen, timeout: float = 30) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if len(list((out / "runs").glob("*/run_*.json"))) >= n:
            return
        if proc.poll() is not None:
            raise AssertionError(f"driver ended early: {proc.communicate()}")
        time.sleep(0.02)
    raise AssertionError("runs did not appear in time")


def snapshot(out: Path) -> dict[str, tuple[int, bytes]]:
    return {
        p.relative_to(out).as_posix(): (p.stat().st_mtime_ns, p.read_bytes())
        for p in (out / "runs").glob("*/run_*.json")
    }


def test_sigkill_then_resume_gives_the_uninterrupted_table(tmp_path, monkeypatch):
    out = tmp_path / "out"
    counter = tmp_path / "calls.txt"
    proc = start_driver(tmp_path, out, counter, workers=1)
    try:
        wait_for_runs(out, 4, proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the driver's own session: it and its children
        proc.communicate()
    before = snapshot(out)
    assert 4 <= len(before) < 12
    assert (out / "INCOMPLETE").exists() and (out / ".lock").exists()
    counter.unlink()
    monkeypatch.setenv("LFCKIT_TEST_COUNTER", str(counter))
    resumed = run_study(
        small_spec(runs=4), sphere_search, out, executor=SerialExecutor(), resume=True
    )
    assert resumed.complete and (out / "COMPLETE").exists() and not (out / "INCOMPLETE").exists()
    rerun = counted(counter)
    assert len(rerun) == 12 - len(before)
    after = snapshot(out)
    for rel, stamp in before.items():  # finished runs untouched, none rerun
        assert after[rel] == stamp
        assert rel.removeprefix("runs/").removesuffix(".json") not in rerun
    reference = run_study(
        small_spec(runs=4), sphere_search, tmp_path / "ref", executor=SerialExecutor()
    )
    pd.testing.assert_frame_equal(
        resumed.statistics()[STAT_COLUMNS], reference.statistics()[STAT_COLUMNS]
    )
    assert outcomes(resumed) == outcomes(reference)


def test_sigint_lets_runs_in_flight_finish(tmp_path):
    out = tmp_path / "out"
    counter = tmp_path / "calls.txt"
    proc = start_driver(tmp_path, out, counter, workers=2)
    try:
        wait_for_runs(out, 2, proc)
        os.kill(proc.pid, signal.SIGINT)  # the driver only, as a terminal would (workers ignore)
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 0, stderr
    assert stdout.startswith("INTERRUPTED"), (stdout, stderr)
    marker = json.loads((out / "INCOMPLETE").read_text())
    assert marker["state"] == "interrupted"
    finished = len(list((out / "runs").glob("*/run_*.json")))
    assert marker["done"] == finished == int(stdout.split()[1]) < 12
    # every run a worker started was finished and saved
    assert sorted(counted(counter)) == sorted(
        p.parent.name + "/" + p.stem for p in (out / "runs").glob("*/run_*.json")
    )


def test_second_sigint_abandons_runs_in_flight(tmp_path):
    out = tmp_path / "out"
    counter = tmp_path / "calls.txt"
    proc = start_driver(tmp_path, out, counter, workers=2, sleep=20.0)
    try:
        deadline = time.monotonic() + 30
        while not (out / "INCOMPLETE").exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(1.0)  # runs handed to the pool
        os.kill(proc.pid, signal.SIGINT)
        time.sleep(0.5)
        first = time.monotonic()
        os.kill(proc.pid, signal.SIGINT)
        _, stderr = proc.communicate(timeout=15)
        took = time.monotonic() - first
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode != 0 and "KeyboardInterrupt" in stderr
    assert "waiting for" in stderr and took < 10  # did not wait for the 20-s runs
    marker = json.loads((out / "INCOMPLETE").read_text())
    assert marker["state"] == "abandoned" and marker["done"] == 0
    assert not counted(counter)


# ---------------------------------------------------------------------------- through minimize


def minimize_run(task: RunTask):
    from lfckit.optim import minimize

    def sphere(x):
        return np.sum((x - 0.3) ** 2, axis=1)

    return minimize(
        sphere,
        [-1.0] * 3,
        [1.0] * 3,
        algorithm=task.optimizer,
        pop_size=task.pop,
        max_iter=task.iters,
        rng=task.seed_sequence(),
        options=task.options,
    )


def test_study_through_minimize(tmp_path):
    pytest.importorskip("lfckit.optim.minimize")
    try:
        from lfckit.optim import minimize  # noqa: F401
    except ImportError as exc:  # pragma: no cover - optimizers not there yet
        pytest.skip(f"lfckit.optim.minimize unavailable: {exc}")
    spec = small_spec(optimizers=["wca", "pso"], runs=2, options={}, pop=10, iters=5)
    with warnings.catch_warnings():
        warnings.simplefilter("error", StudyWarning)
        first = run_study(spec, minimize_run, tmp_path / "a", executor=SerialExecutor())
    second = run_study(spec, minimize_run, tmp_path / "b", executor=SerialExecutor())
    assert first.complete
    assert [r.fun for r in first.records] == [r.fun for r in second.records]
    rec = first.records[0]
    assert len(rec.history["best"]) == 6 and "nfev" in rec.history
    assert rec.curve("evaluations")[0][-1] == rec.nfev
    doc = json.loads((tmp_path / "a" / rec.path).read_text())
    assert doc["details"]["algorithm"] == "wca"
