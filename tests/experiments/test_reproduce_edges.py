"""A full disk in ``reproduce`` and ``simulate --csv`` (a clean one-line error, the folder left
resumable); the Case 1 order does not depend on which study finishes first; the piped progress
lines."""

from __future__ import annotations

import errno
import functools
import io
import os
import threading
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

import lfckit.experiments
from lfckit import _io
from lfckit.cli import main
from lfckit.experiments import case1 as C1
from lfckit.experiments.progress import Progress
from lfckit.experiments.reproduce import check_writable
from lfckit.studies.executors import SerialExecutor


class _Disk:
    """os.fsync that fails with ENOSPC once ``full`` is set (the atomic writers fsync)."""

    def __init__(self) -> None:
        self.full = False
        self.real = os.fsync

    def fsync(self, fd: int) -> None:
        if self.full:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        self.real(fd)


@pytest.fixture
def disk(monkeypatch) -> _Disk:
    d = _Disk()
    monkeypatch.setattr(_io.os, "fsync", d.fsync)
    return d


def test_atomic_writer_full_disk_is_an_output_error(tmp_path, disk):
    target = tmp_path / "a.txt"
    target.write_text("old", encoding="utf-8")
    disk.full = True
    with pytest.raises(_io.OutputError, match=r"cannot write .*a\.txt \(No space left") as info:
        _io.atomic_write_text(target, "new")
    assert isinstance(info.value, OSError) and info.value.errno == errno.ENOSPC
    assert target.read_text(encoding="utf-8") == "old"  # untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]  # no temporary left


def test_simulate_csv_full_disk_is_one_line(tmp_path, disk, capsys):
    disk.full = True
    csv = tmp_path / "out.csv"
    assert main(["simulate", "paper-case2-pid", "--csv", str(csv)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("lfckit: error: ") and "cannot write" in err[0]
    assert "No space left" in err[0] and "Traceback" not in err[0]
    assert not csv.exists() and list(tmp_path.iterdir()) == []


def test_reproduce_full_disk_mid_run_is_one_line_and_resumable(tmp_path, disk, monkeypatch, capsys):
    def hook(stage: str) -> None:
        if stage == "tables":  # the disk fills after the simulations, before any table
            disk.full = True

    monkeypatch.setattr(
        lfckit.experiments, "reproduce", functools.partial(lfckit.experiments.reproduce, hook=hook)
    )
    out = tmp_path / "r"
    assert main(["reproduce", "--case", "2", "--no-progress", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("lfckit: error: --out: cannot write") and "No space left" in err[0]
    assert err[0].endswith(f"lfckit reproduce --case 2 --out {out} --resume")
    assert (out / "INCOMPLETE").exists() and not (out / "COMPLETE").exists()
    assert not list(out.glob(".*.tmp"))
    disk.full = False
    check_writable(out, resume=True)  # a --resume run accepts the folder


def _fake_run_study(finish_after: dict[str, float]):
    """run_study that returns after a delay per study (so the threads finish in that order)."""

    def run_study(spec, run_fn, out_dir, **kw):
        time.sleep(finish_after[Path(out_dir).name])
        return SimpleNamespace(spec=spec, complete=True, records=(), total=1, failures={})

    return run_study


def test_case1_studies_in_a_fixed_order_whatever_finishes_first(tmp_path, monkeypatch):
    import lfckit.studies

    specs = C1.case1_specs(quick=True)
    assert list(specs) == ["cdm-opt", "pid", "fuzzy"]
    # cdm-opt finishes last, fuzzy first
    delays = {"cdm-opt": 0.6, "pid": 0.3, "fuzzy": 0.0}
    monkeypatch.setattr(lfckit.studies, "run_study", _fake_run_study(delays))
    monkeypatch.setattr(C1, "_paper_optimum_J", lambda specs: float("nan"))
    res = C1.run_case1(tmp_path, quick=True, executor=SerialExecutor())
    assert list(res.studies) == ["cdm-opt", "pid", "fuzzy"]


def test_tuned_controllers_in_a_fixed_order(monkeypatch):
    import lfckit
    import lfckit.tuning.problem as TP

    class Prob:
        def controller(self, x):
            return ("ctrl", x)

        def spec_of(self, x):
            return x

        def as_dict(self, x):
            return {"k": x}

    monkeypatch.setattr(lfckit, "load_case", lambda path: path)
    monkeypatch.setattr(TP.TuningProblem, "from_case", classmethod(lambda cls, case: Prob()))

    def study(x):
        best = SimpleNamespace(x=x, fun=x, task_id=f"wca/run_{x}")
        return SimpleNamespace(best=lambda opt: best, spec=SimpleNamespace(case_path=lambda: "c"))

    # studies recorded in the order they finished: fuzzy, then pid
    case1 = C1.Case1Result(studies={"fuzzy": study(2), "pid": study(1)}, quick=True)
    assert list(C1.tuned_controllers(case1)) == ["PID", "Fuzzy"]


def test_piped_progress_prints_a_line_per_stage():
    buf = io.StringIO()  # not a terminal
    with Progress(True, file=buf) as p:
        p.add("main", "Cases 2–6, tables, figures, report", 2)
        p.advance("main", "Case 2 simulated")
        p.add("case1", "Case 1 tuning runs", 3)
        for k in range(1, 4):
            p.set("case1", k, f"Case 1 best J: wca {0.1 / k:.4g} and a long label " + "x" * 90)
        p.advance("main", "report written")
    lines = buf.getvalue().splitlines()
    assert [ln.split("] ", 1)[1] for ln in lines] == [
        "Cases 2–6, tables, figures, report (0/2)",
        "Case 2 simulated (1/2)",
        "Case 1 tuning runs (0/3)",
        "Case 1 best J: wca 0.1 and a long label " + "x" * 90 + " (1/3)",  # (then ≤ 1 per 10 s)
        "Case 1 best J: wca 0.03333 and a long label " + "x" * 90 + " (3/3)",  # the last one
        "report written (2/2)",
    ]
    assert all(ln.startswith("[") and " s] " in ln for ln in lines)  # elapsed time
    silent = io.StringIO()
    with Progress(False, file=silent) as p:
        p.add("main", "x", 1)
        p.advance("main", "y")
    assert silent.getvalue() == ""


def test_terminal_progress_labels_are_not_cut():
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    buf = Tty()
    label = "Case 1 best J: cdm-opt/ga 0.04214, cdm-opt/pso 0.1098, fuzzy 0.01234, pid 0.03792"
    with Progress(True, file=buf) as p:
        p.add("case1", "Case 1 tuning runs", 4)
        p.set("case1", 1, label)
    text = buf.getvalue()
    assert "…" not in text
    assert "pid" in text and "0.03792" in text


def test_progress_is_thread_safe_in_line_mode():
    buf = io.StringIO()
    with Progress(True, file=buf) as p:
        p.add("main", "m", 200)
        ts = [
            threading.Thread(target=lambda: [p.advance("main", "s") for _ in range(50)])
            for _ in range(4)
        ]
        for t in ts:
            t.start()
        for t in ts:
            t.join()
    assert buf.getvalue().splitlines()[-1].endswith("s (200/200)")
