"""SIGKILL of `lfckit tune` mid-run leaves no file that looks complete; a rerun is identical."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

CASE = """
name = "k"
[system]
preset = "paper-two-area"
[controller]
type = "pid"
kp = [1.0, 1.0]
ki = [1.0, 1.0]
kd = [0.5, 0.5]
[scenario]
t_end = 10.0
dt = 0.01
[[scenario.loads]]
area = 1
type = "step"
size = 0.01
at = 1.0
[tune]
parameters = ["kp", "ki", "kd"]
lower = [0.0, 0.0, 0.0]
upper = [5.0, 10.0, 3.0]
"""


def _tune(case, out, iters):
    return [
        sys.executable,
        "-m",
        "lfckit.cli",
        "tune",
        str(case),
        "--optimizer",
        "wca",
        "--seed",
        "3",
        "--pop",
        "12",
        "--iters",
        str(iters),
        "--out",
        str(out),
        "--no-progress",
    ]


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigkill_tune_then_rerun(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(CASE, encoding="utf-8")
    ref = tmp_path / "ref"
    t0 = time.perf_counter()
    subprocess.run(_tune(case, ref, 60), check=True, capture_output=True, timeout=300)
    t_ref = time.perf_counter() - t0
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        _tune(case, out, 60), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.monotonic() + 2 * t_ref + 60
    while not (out / "state.pkl").exists() and time.monotonic() < deadline:
        time.sleep(0.01)  # inside the optimisation: at least one iteration saved
    time.sleep(0.1 * t_ref)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    # nothing half-written: result.json (written last) is absent, nothing else looks complete
    assert not (out / "result.json").exists()
    leftovers = [p.name for p in out.glob("*")] if out.exists() else []
    assert all(
        n.startswith(".")
        or n in {"history.csv", "history.json", "best.toml", "convergence.png", "state.pkl"}
        for n in leftovers
    ), leftovers
    assert (out / "state.pkl").is_file()  # the last complete iteration, saved atomically
    resumed = tmp_path / "resumed"
    import shutil

    shutil.copytree(out, resumed)
    subprocess.run(_tune(case, out, 60), check=True, capture_output=True, timeout=300)
    # --resume continues the killed run from its last iteration: the same run exactly
    subprocess.run(
        [*_tune(case, resumed, 60), "--resume"], check=True, capture_output=True, timeout=300
    )
    c = json.loads((resumed / "result.json").read_text(encoding="utf-8"))
    assert not (resumed / "state.pkl").exists()
    a = json.loads((ref / "result.json").read_text(encoding="utf-8"))
    b = json.loads((out / "result.json").read_text(encoding="utf-8"))
    assert a["J"] == b["J"] and a["x"] == b["x"]
    assert a["J"] == c["J"] and a["x"] == c["x"] and a["nfev"] == c["nfev"]
    assert (ref / "best.toml").read_text() == (out / "best.toml").read_text()
