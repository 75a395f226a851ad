"""SIGKILL or Ctrl-C of `lfckit reproduce` mid-run, then --resume: finished runs kept, and the
tables and report byte-identical to an uninterrupted run (apart from timing text)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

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


@pytest.fixture(scope="module")
def ref(tmp_path_factory) -> Path:
    """An uninterrupted run, shared by the tests."""
    ref = tmp_path_factory.mktemp("kill") / "ref"
    subprocess.run(_cmd(ref), check=True, capture_output=True, timeout=600)
    assert (ref / "COMPLETE").exists()
    return ref


#: what may differ between two runs of the same reproduction: wall times in the report
_SECONDS = re.compile(r"\d+(\.\d+)? s\b")


def _outputs(folder: Path) -> dict[str, str]:
    """Every table and the report; wall times and the machine's load average masked."""
    out = {}
    for p in sorted(folder.glob("*.csv")) + sorted(folder.glob("*.md")):
        lines = []
        for ln in p.read_text(encoding="utf-8").splitlines():
            if "wall time" in ln.lower():
                ln = _SECONDS.sub("<t> s", ln)
            ln = re.sub(r"load average at start [\d., ]+\.$", "load average <l>.", ln)
            lines.append(ln)
        out[p.name] = "\n".join(lines)
    return out


def _wait_for_runs(out: Path, proc: subprocess.Popen, n: int) -> None:
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        runs = list((out / "case1").rglob("run_*.json")) if (out / "case1").exists() else []
        if len(runs) >= n:
            return
        time.sleep(0.05)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigkill_reproduce_then_resume(tmp_path, ref):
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


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_reproduce_stops_at_once_then_resume_gives_the_same_outputs(tmp_path, ref):
    out = tmp_path / "interrupted"
    # its own process group, as in a terminal: Ctrl-C reaches the workers too
    proc = subprocess.Popen(
        _cmd(out),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        _wait_for_runs(out, proc, 1)
        assert proc.poll() is None, "the run ended before it could be interrupted"
        t0 = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=120)
        waited = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    assert waited < 8.0, f"took {waited:.1f} s to stop"
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("lfckit: interrupted; ")
    assert "finished Case 1 run(s) kept" in lines[0]
    assert lines[0].endswith(f"--out {out} --resume")
    for bad in ("BrokenProcessPool", "Warning", "Traceback"):
        assert bad not in err
    assert (out / "INCOMPLETE").exists() and not (out / "COMPLETE").exists()
    subprocess.run([*_cmd(out), "--resume"], check=True, capture_output=True, timeout=600)
    assert (out / "COMPLETE").exists()
    got, want = _outputs(out), _outputs(ref)
    assert sorted(got) == sorted(want)
    for name in want:
        assert got[name] == want[name], name
