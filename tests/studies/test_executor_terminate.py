"""ProcessPool.terminate() wakes every waiter: the running task fails, the queued one is
cancelled, and ``concurrent.futures.wait`` returns (it hung before, freezing Ctrl-C of
``lfckit reproduce`` for 30 s)."""

from __future__ import annotations

import concurrent.futures as cf
import time

from lfckit.studies.executors import ProcessPool


def test_terminate_wakes_waiters_of_running_and_queued_tasks():
    pool = ProcessPool(1)
    running = pool.submit(time.sleep, 60)
    queued = [pool.submit(time.sleep, 60) for _ in range(3)]
    deadline = time.monotonic() + 30
    while not running.running() and time.monotonic() < deadline:
        time.sleep(0.02)
    assert running.running()
    t0 = time.monotonic()
    pool.terminate()
    _, not_done = cf.wait([running, *queued], timeout=5.0)
    assert not not_done, f"{len(not_done)} future(s) never completed"
    assert time.monotonic() - t0 < 8.0
    assert isinstance(running.exception(timeout=0), cf.BrokenExecutor)
    assert all(f.cancelled() or isinstance(f.exception(0), cf.BrokenExecutor) for f in queued)
