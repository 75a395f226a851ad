"""Tests of lfckit.studies.store: the study folder (refusals, corrupted and foreign run files,
the lock) through run_study and read_study."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from study_toys import counted, outcomes, small_spec, sphere_search

from lfckit.errors import ConfigError
from lfckit.studies import StudyWarning, read_study, run_study
from lfckit.studies.executors import SerialExecutor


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
