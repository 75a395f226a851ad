"""`lfckit study` end to end: serial = pool, SIGKILL + --resume = uninterrupted, bad input."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from lfckit.cli import main

STUDY = """
[study]
name = "t"
case = "{case}"
optimizers = ["wca", "pso"]
runs = 3
seed = 5
pop = 8
iters = 3
"""
CASE = """
[system]
preset = "paper-two-area"
[controller]
type = "i"
ki = [0.3, 0.2]
[scenario]
t_end = 10.0
dt = 0.01
[[scenario.loads]]
area = 1
type = "step"
size = 0.01
at = 1.0
[tune]
parameters = ["ki"]
lower = [0.05]
upper = [1.0]
"""

COLS = ["optimizer", "runs", "min", "max", "mean", "std", "median"]


def _write(tmp: Path) -> Path:
    (tmp / "case.toml").write_text(CASE, encoding="utf-8")
    p = tmp / "study.toml"
    p.write_text(STUDY.format(case="case.toml"), encoding="utf-8")
    return p


def _table(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / "table3.csv")[COLS]


def test_serial_equals_pool(tmp_path, capsys):
    study = _write(tmp_path)
    assert main(["study", str(study), "--out", str(tmp_path / "a"), "--workers", "1"]) == 0
    assert main(["study", str(study), "--out", str(tmp_path / "b"), "--workers", "2"]) == 0
    capsys.readouterr()
    pd.testing.assert_frame_equal(_table(tmp_path / "a"), _table(tmp_path / "b"))
    assert (tmp_path / "a" / "COMPLETE").exists() and (tmp_path / "a" / "convergence.png").exists()


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigkill_then_resume_equals_uninterrupted(tmp_path, capsys):
    study = _write(tmp_path)
    ref = tmp_path / "ref"
    assert main(["study", str(study), "--out", str(ref), "--workers", "1"]) == 0
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "lfckit.cli",
            "study",
            str(study),
            "--out",
            str(out),
            "--workers",
            "1",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 120
    while time.time() < deadline:
        done = list((out / "runs").rglob("run_*.json")) if (out / "runs").exists() else []
        if len(done) >= 2:
            break
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = {p: p.stat().st_mtime_ns for p in (out / "runs").rglob("run_*.json")}
    assert 2 <= len(finished) < 6
    assert not (out / "COMPLETE").exists()
    assert main(["study", str(study), "--out", str(out), "--resume", "--workers", "1"]) == 0
    capsys.readouterr()
    for p, mtime in finished.items():  # no finished run was redone
        assert p.stat().st_mtime_ns == mtime
    pd.testing.assert_frame_equal(_table(out), _table(ref))


def test_bad_optimizer_settings_refused_up_front(tmp_path, capsys):
    study = _write(tmp_path)
    study.write_text(STUDY.format(case="case.toml").replace("pop = 8", "pop = 4"), encoding="utf-8")
    assert main(["study", str(study), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "pop_size" in err and not (tmp_path / "x").exists()


def test_bad_study_file(tmp_path, capsys):
    study = _write(tmp_path)
    study.write_text(
        STUDY.format(case="case.toml").replace("runs = 3", "runs = 0"), encoding="utf-8"
    )
    assert main(["study", str(study), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "study.runs" in err and len(err.strip().splitlines()) == 1


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX processes")
def test_study_on_an_external_dask_scheduler_equals_serial(tmp_path, capsys):
    """A scheduler and a worker started as separate processes with Dask's own CLI (as on a
    cluster), `lfckit study --scheduler ADDRESS`, half the runs killed and resumed on the
    same cluster: the table equals the serial one bit for bit."""
    pytest.importorskip("distributed")
    import json as _json

    study = _write(tmp_path)
    assert main(["study", str(study), "--out", str(tmp_path / "serial"), "--workers", "1"]) == 0
    sched_file = tmp_path / "scheduler.json"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    procs = [
        subprocess.Popen(
            [
                *dask,
                "--scheduler-file",
                str(sched_file),
                "--port",
                "0",
                "--dashboard-address",
                ":0",
                "--no-show",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
        )
    ]
    try:
        t0 = time.monotonic()
        while not sched_file.exists() and time.monotonic() - t0 < 60:
            time.sleep(0.2)
        assert sched_file.exists(), "the Dask scheduler did not start"
        address = _json.loads(sched_file.read_text())["address"]
        procs.append(
            subprocess.Popen(
                [
                    sys.executable,
                    "-m",
                    "distributed.cli.dask_worker",
                    address,
                    "--nworkers",
                    "2",
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--local-directory",
                    str(tmp_path / "w"),
                ],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                env=env,
            )
        )
        out = tmp_path / "dask"
        assert main(["study", str(study), "--out", str(out), "--scheduler", address]) == 0
        # drop half of the run files, resume on the cluster: only those are recomputed
        runs = sorted((out / "runs").glob("*/*.json"))
        assert len(runs) == 6
        for p in runs[::2]:
            p.unlink()
        (out / "COMPLETE").unlink()
        assert (
            main(["study", str(study), "--out", str(out), "--scheduler", address, "--resume"]) == 0
        )
    finally:
        for p in procs[::-1]:
            p.terminate()
        for p in procs[::-1]:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
    capsys.readouterr()
    pd.testing.assert_frame_equal(_table(tmp_path / "serial"), _table(out), check_exact=True)
    assert (out / "COMPLETE").exists()
    pids = {_json.loads(p.read_text())["worker"]["pid"] for p in (out / "runs").glob("*/*.json")}
    assert os.getpid() not in pids and len(pids) >= 1


# ---------------------------------------------------------------- issue 15: strict, usable


@pytest.mark.parametrize(
    ("entry", "words"),
    [
        ("bogus = 1", "'bogus' names no parameter"),
        ("kp9 = 1.0", "'kp9' names no parameter"),  # an I controller has no kp
        ("ki9 = 1.0", "refers to area 9"),
        ("Tg1 = -0.1", "must be greater than 0"),
        ("dt = 1e-7", "MAX_STEPS"),
    ],
)
def test_bad_grid_entries_refused_by_the_dry_run(tmp_path, capsys, entry, words):
    # before: the dry run said "ok" and every run of the point failed
    study = _write(tmp_path)
    study.write_text(
        STUDY.format(case="case.toml") + f"[[study.grid]]\nki1 = 0.5\n[[study.grid]]\n{entry}\n",
        encoding="utf-8",
    )
    assert main(["study", str(study), "--dry-run"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert f"{study}: study.grid[2]:" in err and words in err


@pytest.mark.parametrize(
    "flags",
    [["--workers", "0"], ["--workers", "-2"], ["--dask-local", "0"], ["--scheduler", ""]],
)
def test_bad_executor_flags_refused_before_anything(tmp_path, capsys, flags):
    study = _write(tmp_path)
    for more in (["--dry-run"], ["--out", str(tmp_path / "x")]):
        assert main(["study", str(study), *more, *flags]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"lfckit: error: {flags[0]}:"), err
    assert not (tmp_path / "x").exists()


def test_builtin_case_name_and_default_name(tmp_path, capsys):
    study = tmp_path / "my-study.toml"
    body = STUDY.format(case="paper-tune-pid").replace('name = "t"\n', "")
    study.write_text(body.replace("runs = 3", "runs = 1"), encoding="utf-8")
    assert main(["study", str(study), "--dry-run"]) == 0
    assert capsys.readouterr().out.startswith("study my-study:")


def test_small_study_example_works_from_any_folder(tmp_path, capsys, monkeypatch):
    # before: its case was "../src/lfckit/examples/…", found only inside a checkout
    example = Path(__file__).resolve().parents[2] / "examples" / "small-study.toml"
    copy = tmp_path / "elsewhere" / "small-study.toml"
    copy.parent.mkdir()
    copy.write_text(example.read_text(encoding="utf-8"), encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    assert main(["study", str(copy), "--dry-run"]) == 0
    assert "study small:" in capsys.readouterr().out


def test_study_folder_has_best_toml_and_named_x(tmp_path, capsys):
    import json
    import tomllib

    import lfckit

    study = _write(tmp_path)
    study.write_text(
        STUDY.format(case="case.toml").replace("runs = 3", "runs = 1"), encoding="utf-8"
    )
    out = tmp_path / "out"
    assert main(["study", str(study), "--out", str(out), "--workers", "1"]) == 0
    docs = [json.loads(p.read_text()) for p in sorted(out.glob("runs/*/*.json"))]
    assert docs and all(d["names"] == ["ki1", "ki2"] for d in docs)
    assert all(d["x_by_name"] == dict(zip(d["names"], d["x"], strict=True)) for d in docs)
    best = min(docs, key=lambda d: d["fun"])
    data = tomllib.loads((out / "best.toml").read_text())
    assert data["controller"]["ki"] == best["x"] and "tune" not in data
    case = lfckit.load_case(out / "best.toml")
    assert list(case.controller.ki) == best["x"]


def test_full_disk_leaves_the_study_resumable(tmp_path, capsys, monkeypatch):
    import errno

    from lfckit.studies import store

    def full(path, obj, **kw):
        if "runs" in Path(path).parts:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(path, obj, **kw)

    real = store.atomic_write_json
    study = _write(tmp_path)
    out = tmp_path / "out"
    with monkeypatch.context() as m:
        m.setattr(store, "atomic_write_json", full)
        assert main(["study", str(study), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("lfckit: error:") and "No space left" in last and "--resume" in last
    assert (out / "INCOMPLETE").is_file()
    assert main(["study", str(study), "--out", str(out), "--workers", "1", "--resume"]) == 0
    assert (out / "COMPLETE").is_file()
