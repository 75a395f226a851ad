"""Tests of lfckit.studies.study: spec, seeds, the study folder, resume, Ctrl-C, statistics."""

from __future__ import annotations

import datetime
import json
import math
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

from lfckit.errors import ConfigError
from lfckit.studies.executors import SerialExecutor
from lfckit.studies.study import (
    RunTask,
    StudyProgress,
    StudySpec,
    StudyWarning,
    file_digest,
    load_study,
    make_tasks,
    plot_convergence,
    read_study,
    run_study,
    spec_hash,
)

SRC = str(Path(__file__).resolve().parents[2] / "src")
STAT_COLUMNS = ["optimizer", "runs", "min", "max", "mean", "std", "median", "best_run", "best_seed"]


# ---------------------------------------------------------------------------- toy run functions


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


# ---------------------------------------------------------------------------- spec


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"runs": 0}, "study.runs", "greater than or equal to 1"),
        ({"runs": "3"}, "study.runs", "valid integer"),
        ({"runs": 2.0}, "study.runs", "valid integer"),
        ({"pop": True}, "study.pop", "valid integer"),
        ({"seed": -1}, "study.seed", "greater than or equal to 0"),
        ({"iters": 0}, "study.iters", "greater than or equal to 1"),
        ({"optimizers": []}, "study.optimizers", "at least 1"),
        ({"optimizers": ["ga", "ga"]}, "study.optimizers[1]", "listed twice"),
        ({"optimizers": ["g a"]}, "study.optimizers[0]", "not a valid optimizer name"),
        ({"optimizers": "ga"}, "study.optimizers", "valid tuple"),
        ({"options": {"de": {}}}, "study.options.de", "not one of the optimizers"),
        ({"options": {"ga": {"x": math.inf}}}, "study.options.ga.x", "finite"),
        ({"grid": []}, "study.grid", "empty"),
        ({"grid": [{"when": datetime.date(2024, 1, 1)}]}, "study.grid[0].when", "JSON value"),
        ({"name": ""}, "study.name", "at least 1"),
        ({"bogus": 1}, "study.bogus", "unknown key 'bogus'"),
    ],
)
def test_spec_errors_name_the_field(change, field, words):
    with pytest.raises(ConfigError) as info:
        small_spec(**change)
    assert info.value.field == field
    assert words in str(info.value)


def test_spec_missing_key_named():
    with pytest.raises(ConfigError) as info:
        StudySpec(name="x", case="c", optimizers=["ga"], runs=1, seed=0, pop=1)
    assert info.value.field == "study.iters"
    assert "missing" in str(info.value)


def test_spec_is_frozen():
    spec = small_spec()
    with pytest.raises(Exception, match="frozen"):
        spec.runs = 5


def write_study_file(folder: Path, body: str, case: str = "cases/case1.toml") -> Path:
    (folder / "cases").mkdir(exist_ok=True)
    (folder / "cases" / "case1.toml").write_text("[tune]\n")
    path = folder / "study.toml"
    path.write_text(
        textwrap.dedent(f"""\
        [study]
        name = "case1"
        case = "{case}"
        optimizers = ["ga", "pso", "wca"]
        runs = 10
        seed = 2024
        pop = 50
        iters = 50
        """)
        + textwrap.dedent(body)
    )
    return path


def test_load_study_resolves_case_against_study_file(tmp_path, monkeypatch):
    path = write_study_file(
        tmp_path,
        """
        [study.options.wca]
        n_sr = 4

        [[study.grid]]
        load = 0.01

        [[study.grid]]
        load = 0.02
        """,
    )
    monkeypatch.chdir("/")
    spec = load_study(path)
    assert spec.case == "cases/case1.toml"  # kept as given
    assert spec.case_path() == (tmp_path / "cases" / "case1.toml").resolve()
    assert spec.options == {"wca": {"n_sr": 4}}
    assert spec.grid == ({"load": 0.01}, {"load": 0.02})
    assert spec.n_tasks() == 60
    assert spec.source == path.resolve()


@pytest.mark.parametrize(
    ("body", "field", "words"),
    [
        ("bogus = 1\n", "study.bogus", "unknown key 'bogus'"),
        ("[other]\nx = 1\n", "other", "unknown key 'other'"),
        ("[study.options.ga]\nwhen = 2024-01-01\n", "study.options.ga.when", "JSON value"),
    ],
)
def test_load_study_errors(tmp_path, body, field, words):
    path = write_study_file(tmp_path, body)
    with pytest.raises(ConfigError) as info:
        load_study(path)
    assert info.value.field == field
    assert words in str(info.value)
    assert str(path) in str(info.value)


def test_load_study_missing_case_and_bad_toml(tmp_path):
    path = write_study_file(tmp_path, "", case="nowhere.toml")
    with pytest.raises(ConfigError) as info:
        load_study(path)
    assert info.value.field == "study.case"
    assert "nowhere.toml" in str(info.value)
    bad = tmp_path / "bad.toml"
    bad.write_text("[study\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_study(bad)
    with pytest.raises(ConfigError, match="not found"):
        load_study(tmp_path / "missing.toml")
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    with pytest.raises(ConfigError) as info:
        load_study(empty)
    assert info.value.field == "study"


def test_spec_hash_is_canonical_and_stable(tmp_path):
    a = small_spec()
    b = StudySpec(
        iters=8,
        pop=6,
        seed=11,
        runs=3,
        optimizers=("ga", "pso", "wca"),
        case="case.toml",
        name="toy",
        options={"wca": {"scale": 0.3}},
        grid=None,
    )
    assert spec_hash(a) == spec_hash(b)
    assert spec_hash(a) != spec_hash(small_spec(seed=12))
    assert spec_hash(a, extra="sha256:0") != spec_hash(a, extra="sha256:1")
    # Golden value: a change of the canonical form would orphan every existing study folder.
    golden = StudySpec(name="g", case="c.toml", optimizers=["wca"], runs=1, seed=0, pop=1, iters=1)
    assert spec_hash(golden) == GOLDEN_HASH
    case = tmp_path / "c.toml"
    case.write_bytes(b"abc")
    assert file_digest(case) == (
        "sha256:ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    )


GOLDEN_HASH = "853c445b9a2fb2f9908bf0c1bf263327ba33a00f8fcae4d6dad6ddb487cc5cb9"


# ---------------------------------------------------------------------------- tasks and seeds


def test_tasks_order_ids_and_seed_scheme():
    spec = small_spec(grid=[{"shift": 0.1}, {"shift": 0.2}])
    tasks = make_tasks(spec, "h")
    assert len(tasks) == spec.n_tasks() == 18
    assert [t.index for t in tasks] == list(range(18))
    assert tasks[0].task_id == "ga/run_0_g0"
    assert tasks[4].task_id == "pso/run_1_g0"
    assert tasks[9].task_id == "ga/run_0_g1"
    assert tasks[9].relpath == "runs/ga/run_0_g1.json"
    assert tasks[9].overrides == {"shift": 0.2}
    assert tasks[7].options == {"scale": 0.3}
    children = np.random.SeedSequence(11).spawn(3)
    for t in tasks:
        assert t.spawn_key == (t.run,)
        assert t.entropy == 11
        np.testing.assert_array_equal(
            t.seed_sequence().generate_state(4), children[t.run].generate_state(4)
        )
    # common random numbers: run k is the same stream for every optimizer and grid point
    draws = {(t.optimizer, t.grid_index): t.rng().random() for t in tasks if t.run == 2}
    assert len(set(draws.values())) == 1


def test_adding_an_optimizer_or_runs_keeps_other_seeds():
    before = {
        t.task_id: t.seed_sequence().generate_state(2).tolist()
        for t in make_tasks(small_spec(optimizers=["ga", "wca"], options={}))
    }
    after = {
        t.task_id: t.seed_sequence().generate_state(2).tolist()
        for t in make_tasks(small_spec(optimizers=["ga", "pso", "wca"], runs=5, options={}))
    }
    for task_id, state in before.items():
        assert after[task_id] == state


# ---------------------------------------------------------------------------- running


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
    table = result.table3()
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
    pd.testing.assert_frame_equal(again.table3(), table)


def test_rerun_without_resume_is_refused_and_resume_reruns_nothing(tmp_path, monkeypatch):
    out = tmp_path / "out"
    counter = tmp_path / "calls.txt"
    monkeypatch.setenv("LFCKIT_TEST_COUNTER", str(counter))
    first = run_study(small_spec(), sphere_search, out, executor=SerialExecutor())
    assert len(counted(counter)) == 9
    with pytest.raises(ConfigError, match="--resume") as info:
        run_study(small_spec(), sphere_search, out, executor=SerialExecutor())
    assert info.value.field == "out"
    again = run_study(small_spec(), sphere_search, out, executor=SerialExecutor(), resume=True)
    assert len(counted(counter)) == 9
    assert again.records == first.records and again.complete


def test_a_different_spec_is_refused(tmp_path):
    out = tmp_path / "out"
    run_study(small_spec(runs=1), sphere_search, out, executor=SerialExecutor())
    for other in (dict(spec=small_spec(runs=2)), dict(spec=small_spec(runs=1), extra="x")):
        with pytest.raises(ConfigError, match="different study spec") as info:
            run_study(
                other["spec"],
                sphere_search,
                out,
                executor=SerialExecutor(),
                resume=True,
                extra_hash=other.get("extra"),
            )
        assert "use another --out or delete it" in str(info.value)


def test_runs_without_study_json_are_refused(tmp_path):
    out = tmp_path / "out"
    (out / "runs" / "ga").mkdir(parents=True)
    (out / "runs" / "ga" / "run_0.json").write_text("{}")
    with pytest.raises(ConfigError, match=r"no study\.json"):
        run_study(small_spec(), sphere_search, out, executor=SerialExecutor(), resume=True)


def test_corrupted_run_file_is_moved_aside_and_rerun(tmp_path, monkeypatch):
    out = tmp_path / "out"
    reference = run_study(small_spec(), sphere_search, out, executor=SerialExecutor())
    target = out / "runs" / "pso" / "run_1.json"
    target.write_text(target.read_text()[:100])  # truncated
    (out / "runs" / "ga" / "run_2.json").write_text(json.dumps({"format": "other"}))
    (out / "runs" / "ga" / ".run_0.json.abc.tmp").write_text("half")  # a killed write
    counter = tmp_path / "calls.txt"
    monkeypatch.setenv("LFCKIT_TEST_COUNTER", str(counter))
    with pytest.warns(StudyWarning, match="corrupted run file") as record:
        result = run_study(small_spec(), sphere_search, out, executor=SerialExecutor(), resume=True)
    assert len(record) == 2
    assert sorted(counted(counter)) == ["ga/run_2", "pso/run_1"]
    assert len(result.warnings) == 2 and "runs/.corrupt/" in result.warnings[1]
    assert len(list((out / "runs" / ".corrupt").rglob("run_*"))) == 2
    assert not (out / "runs" / "ga" / ".run_0.json.abc.tmp").exists()
    assert outcomes(result) == outcomes(reference)
    assert (out / "COMPLETE").exists()


def test_foreign_run_files_are_errors(tmp_path):
    out = tmp_path / "out"
    run_study(small_spec(), sphere_search, out, executor=SerialExecutor())
    other = tmp_path / "other"
    run_study(small_spec(seed=99), sphere_search, other, executor=SerialExecutor())
    victim = out / "runs" / "ga" / "run_0.json"
    saved = victim.read_bytes()
    victim.write_bytes((other / "runs" / "ga" / "run_0.json").read_bytes())
    with pytest.raises(ConfigError, match="belongs to a different study spec") as info:
        run_study(small_spec(), sphere_search, out, executor=SerialExecutor(), resume=True)
    assert "runs/ga/run_0.json" in str(info.value)
    # a file of this study, but in the place of another run
    victim.write_bytes((out / "runs" / "ga" / "run_1.json").read_bytes())
    with pytest.raises(ConfigError, match=r"holds run 'ga/run_1'.*place of 'ga/run_0'"):
        run_study(small_spec(), sphere_search, out, executor=SerialExecutor(), resume=True)
    with pytest.raises(ConfigError, match="place of"):
        read_study(out)
    victim.write_bytes(saved)
    assert read_study(out).complete


def test_failed_runs_are_recorded_and_rerun_on_resume(tmp_path):
    out = tmp_path / "out"
    with pytest.warns(StudyWarning, match="3 of 9 runs failed"):
        result = run_study(small_spec(), failing_on_run_1, out, executor=SerialExecutor())
    assert not result.complete and len(result.records) == 6
    assert set(result.failures) == {"ga/run_1", "pso/run_1", "wca/run_1"}
    assert "RuntimeError: boom in run 1" in result.failures["ga/run_1"]
    marker = json.loads((out / "INCOMPLETE").read_text())
    assert marker["state"] == "failed" and marker["missing"] == sorted(result.failures)
    assert result.table3()["runs"].tolist() == [2, 2, 2]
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
    pd.testing.assert_frame_equal(resumed.table3()[STAT_COLUMNS], reference.table3()[STAT_COLUMNS])


def test_folder_in_use_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / ".lock").write_text(json.dumps({"pid": os.getpid(), "host": os.uname().nodename}))
    with pytest.raises(ConfigError, match="in use by process"):
        run_study(small_spec(), sphere_search, out, executor=SerialExecutor())
    # a lock left by a dead process is taken over
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / ".lock").write_text(json.dumps({"pid": dead.pid, "host": os.uname().nodename}))
    assert run_study(small_spec(), sphere_search, out, executor=SerialExecutor()).complete


# ---------------------------------------------------------------------------- kill and resume

DRIVER = textwrap.dedent("""\
    import os, sys, time
    sys.path.insert(0, {src!r})
    sys.path.insert(0, {here!r})
    from test_study import sphere_search, small_spec
    from lfckit.studies.executors import open_executor
    from lfckit.studies.study import run_study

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
    pd.testing.assert_frame_equal(resumed.table3()[STAT_COLUMNS], reference.table3()[STAT_COLUMNS])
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


# ---------------------------------------------------------------------------- statistics, plots


def test_grid_study_tables_and_convergence(tmp_path):
    spec = small_spec(optimizers=["ga", "wca"], grid=[{"shift": 0.0}, {"shift": 1.0}])
    result = run_study(spec, sphere_search, tmp_path / "out", executor=SerialExecutor())
    assert (tmp_path / "out" / "runs" / "wca" / "run_2_g1.json").exists()
    table = result.table3()
    assert list(table.columns[:2]) == ["grid", "optimizer"]
    assert table[["grid", "optimizer"]].values.tolist() == [
        [0, "ga"],
        [0, "wca"],
        [1, "ga"],
        [1, "wca"],
    ]
    conv = result.convergence("iteration")
    part = conv[(conv.grid == 1) & (conv.optimizer == "wca")]
    assert part["iteration"].tolist() == list(range(9))
    best = result.best("wca", 1)
    np.testing.assert_array_equal(part["best_run"], np.minimum.accumulate(best.history["best"]))
    curves = np.array(
        [r.history["best"] for r in result.records if r.optimizer == "wca" and r.grid_index == 1]
    )
    np.testing.assert_allclose(part["mean"], curves.mean(axis=0), rtol=1e-14)
    np.testing.assert_allclose(part["std"], curves.std(axis=0, ddof=1), rtol=1e-12)
    ev = result.convergence("evaluations")
    assert ev["evaluations"].iloc[0] == 7 and (ev["n"] == 3).all()


def test_plot_convergence_like_fig4(tmp_path):
    result = run_study(small_spec(), sphere_search, tmp_path / "out", executor=SerialExecutor())
    fig = plot_convergence(result)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 4
    assert [ax.get_title()[:3] for ax in axes] == ["(a)", "(b)", "(c)", "(d)"]
    assert len(axes[0].lines) == 4  # 3 runs thin + best bold
    assert max(line.get_linewidth() for line in axes[0].lines) > 2
    assert len(axes[3].lines) == 3 and axes[3].get_yscale() == "log"
    fig.savefig(tmp_path / "fig4.png", dpi=50)
    fig_ev = plot_convergence(result, x="evaluations", logy=False)
    assert fig_ev.axes[0].get_xlabel() == "Function evaluations"
    with pytest.raises(ConfigError):
        plot_convergence(result, x="time")


def test_single_run_std_is_nan(tmp_path):
    result = run_study(small_spec(runs=1), sphere_search, tmp_path / "o", executor=SerialExecutor())
    assert result.table3()["std"].isna().all()
    assert "nan" in (tmp_path / "o" / "table3.md").read_text()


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
