"""Wall time of a CPU-bound toy study: serial, a 2-worker process pool, a 2-worker Dask cluster.

Each run is a random search on the 8-D Rastrigin function, calibrated to take about
``--seconds`` of CPU; the study has ``--runs`` runs (default 12 runs of ~1 s). The wall times
include starting the workers, writing every run file and the tables, i.e. what a user waits
for. The target is a speedup >= 1.8 with 2 workers on 2 idle cores.

Usage::

    PYTHONPATH=src python benchmarks/bench_study.py [--runs 12] [--seconds 1.0] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from lfckit.studies import RunTask, StudySpec, run_study
from lfckit.studies.executors import SerialExecutor, open_executor

DIM = 8


def cpu_run(task: RunTask) -> dict:
    """Random search on Rastrigin: ``task.iters`` recorded iterations of ``steps`` steps each."""
    rng = task.rng()
    steps = int(task.options["steps"])
    x = rng.uniform(-5.12, 5.12, DIM)
    best = float(10 * DIM + np.sum(x**2 - 10 * np.cos(2 * np.pi * x)))
    history, nfev = [], 1
    t0 = time.perf_counter()
    for it in range(task.iters + 1):
        for _ in range(steps):
            cand = x + 0.3 * rng.standard_normal((task.pop, DIM))
            f = 10 * DIM + np.sum(cand**2 - 10 * np.cos(2 * np.pi * cand), axis=1)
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
                "time": time.perf_counter() - t0,
            }
        )
    return {"fun": best, "x": x, "nfev": nfev, "nit": task.iters, "history": history}


def make_spec(runs: int, steps: int) -> StudySpec:
    return StudySpec(
        name="bench",
        case="none",
        optimizers=["ga", "pso", "wca"],
        runs=max(1, runs // 3),
        seed=1,
        pop=32,
        iters=20,
        options={name: {"steps": steps} for name in ("ga", "pso", "wca")},
    )


def calibrate(seconds: float) -> int:
    """Steps per iteration so that one run takes about ``seconds``."""
    probe = make_spec(3, 20)
    task = RunTask(
        index=0,
        task_id="probe",
        optimizer="ga",
        run=0,
        grid_index=None,
        overrides={},
        case="",
        pop=probe.pop,
        iters=probe.iters,
        options={"steps": 20},
        entropy=0,
        spawn_key=(0,),
    )
    cpu_run(task)  # warm-up
    start = time.perf_counter()
    cpu_run(task)
    per_step = (time.perf_counter() - start) / (20 * (probe.iters + 1))
    return max(1, round(seconds / per_step / (probe.iters + 1)))


def _noop() -> int:
    return os.getpid()


def timed(
    label: str, spec: StudySpec, root: Path, **executor: int
) -> tuple[float, float, list[float]]:
    """Wall time of the whole study and of its run phase (workers already started)."""
    start = time.perf_counter()
    if executor:
        with open_executor(**executor) as ex:
            n = executor.get("workers") or executor.get("dask_local") or 1
            for f in [ex.submit(_noop) for _ in range(n)]:
                f.result()
            ready = time.perf_counter()
            result = run_study(spec, cpu_run, root / label, executor=ex)
            done = time.perf_counter()
    else:
        ready = start
        result = run_study(spec, cpu_run, root / label, executor=SerialExecutor())
        done = time.perf_counter()
    wall = time.perf_counter() - start
    assert result.complete, result.failures
    mean_run = float(np.mean([r.runtime_s for r in result.records]))
    print(
        f"{label:>12}: wall {wall:6.2f} s, of which start-up {ready - start:5.2f} s, runs "
        f"{done - ready:6.2f} s  ({len(result.records)} runs, mean run {mean_run:.2f} s)",
        flush=True,
    )
    return wall, done - ready, [r.fun for r in result.records]


def bare_pool(spec: StudySpec, workers: int) -> float:
    """Run phase of the same runs through a bare multiprocessing pool: the machine's ceiling."""
    import multiprocessing

    from lfckit.studies import make_tasks

    tasks = make_tasks(spec)
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        pool.map(_noop_arg, range(workers))
        start = time.perf_counter()
        pool.map(cpu_run, tasks, chunksize=1)
        wall = time.perf_counter() - start
    print(
        f"{'bare pool':>12}: runs {wall:6.2f} s  (multiprocessing.Pool.map, no study "
        "machinery: the ceiling on this machine now)",
        flush=True,
    )
    return wall


def _noop_arg(_: int) -> int:
    return os.getpid()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=12, help="runs in the study (multiple of 3)")
    parser.add_argument("--seconds", type=float, default=1.0, help="CPU time of one run")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-dask", action="store_true")
    args = parser.parse_args()
    steps = calibrate(args.seconds)
    spec = make_spec(args.runs, steps)
    print(
        f"{spec.n_tasks()} runs of ~{args.seconds:g} s ({steps} steps x {spec.iters + 1} "
        f"iterations), {args.workers} workers, {os.cpu_count()} cores, load average "
        f"{os.getloadavg()[0]:.2f}"
    )
    with tempfile.TemporaryDirectory(prefix="lfckit-bench-") as tmp:
        root = Path(tmp)
        serial, _, ref = timed("serial", spec, root)
        ceiling = bare_pool(spec, args.workers)
        print(f"{'':>12}  speedup {serial / ceiling:.2f}x (other load on the cores lowers it)")
        backends = [("process pool", {"workers": args.workers})]
        if not args.no_dask:
            backends.append(("dask local", {"dask_local": args.workers}))
        for label, kwargs in backends:
            wall, runs, funs = timed(label, spec, root, **kwargs)
            assert funs == ref, f"{label} changed the numbers"
            print(
                f"{'':>12}  speedup {serial / wall:.2f}x overall, {serial / runs:.2f}x "
                "once the workers are up"
            )


if __name__ == "__main__":
    main()
