"""SIGKILL of `lfckit reproduce` mid-run, then --resume: same tables, finished runs kept."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest


def _cmd(out):
    return [
        sys.executable,
        "-m",
        "lfckit.cli",
        "reproduce",
        "--quick",
        "--case",
        "1,2",
        "--workers",
        "1",
        "--no-progress",
        "--out",
        str(out),
    ]


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigkill_reproduce_then_resume(tmp_path):
    ref = tmp_path / "ref"
    subprocess.run(_cmd(ref), check=True, capture_output=True, timeout=600)
    assert (ref / "COMPLETE").exists()
    out = tmp_path / "killed"
    proc = subprocess.Popen(_cmd(out), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    runs: list = []
    while time.time() < deadline and proc.poll() is None:
        runs = list((out / "case1").rglob("run_*.json")) if (out / "case1").exists() else []
        if len(runs) >= 2:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert (out / "INCOMPLETE").exists() and not (out / "COMPLETE").exists()
    finished = {p: p.stat().st_mtime_ns for p in (out / "case1").rglob("run_*.json")}
    subprocess.run([*_cmd(out), "--resume"], check=True, capture_output=True, timeout=600)
    assert (out / "COMPLETE").exists() and not (out / "INCOMPLETE").exists()
    for p, mtime in finished.items():  # no finished Case 1 run was redone
        assert p.stat().st_mtime_ns == mtime
    for name in ("table3.csv", "table4.csv", "table5.csv"):
        assert (out / name).read_text(encoding="utf-8") == (ref / name).read_text(
            encoding="utf-8"
        ), name
