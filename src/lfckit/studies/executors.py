"""Executors for studies: one :class:`concurrent.futures.Executor` seam, three back ends.

A study hands each tuning run to an executor as one task (never one task per individual), so
the choice of back end changes where runs execute, never what they compute:

* :class:`SerialExecutor` runs each task inline when it is submitted (tests, debugging,
  ``workers=1``).
* :class:`ProcessPool` is a :class:`~concurrent.futures.ProcessPoolExecutor` on this machine,
  one worker per core by default.
* :class:`DaskExecutor` submits to a ``dask.distributed`` cluster: an existing scheduler
  (``--scheduler tcp://host:8786``) or a :class:`distributed.LocalCluster` it starts itself
  (``--dask-local N``).

:func:`make_executor` picks one from the command-line style options; :func:`open_executor` is the
same as a context manager that always shuts the executor down (and, when leaving on an
exception such as a second Ctrl-C, stops its workers at once).

Threads
-------
Runs are parallel across processes, so each worker must use one thread: numba's parallel
layer, OpenMP, OpenBLAS and MKL would otherwise start one thread per core in every worker and
oversubscribe the machine. The variables of :data:`THREAD_ENV` are set in every worker before
the run function's modules are imported, and ``numba.set_num_threads(1)`` is applied in the
thread that executes runs when numba is loaded (the numba setting is per thread).

Start method
------------
The process pool uses ``spawn`` by default. ``fork`` starts workers in milliseconds but copies
a parent that may already run threads (numba's threading layer, BLAS pools, Dask's event
loop), which can deadlock the child; ``spawn`` costs about 0.3 s per worker once (measured with
numpy and numba loaded: 0.6 s for a 2-worker pool against 0.4 s for ``forkserver``), which is
negligible against tuning runs of seconds, and behaves the same on Linux, macOS and Windows.
``start_method="forkserver"`` is accepted too.

Because a spawned worker imports packages (the parent's ``__main__``, ``lfckit.optim``) before
any initializer runs, the pool sets :data:`THREAD_ENV` in the environment the workers start
with (scoped to the moment they are started); the initializer then ignores SIGINT and pins
numba in the thread that executes runs.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import functools
import os
import signal
import sys
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from typing import Any

from lfckit.errors import ConfigError

__all__ = [
    "THREAD_ENV",
    "DaskExecutor",
    "ProcessPool",
    "SerialExecutor",
    "available_cores",
    "make_executor",
    "open_executor",
    "pin_threads",
]

#: Environment of every worker: one thread for each library that would start a pool.
THREAD_ENV: dict[str, str] = {
    "NUMBA_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
}

_START_METHODS = ("spawn", "forkserver", "fork")


def available_cores() -> int:
    """Number of cores this process may run on (CPU affinity respected), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def pin_threads(env: dict[str, str] | None = None) -> dict[str, Any]:
    """Make the calling process and thread compute on one thread.

    Sets the variables of ``env`` (default :data:`THREAD_ENV`) in ``os.environ``, which rules
    every library imported afterwards, and calls ``numba.set_num_threads(1)`` for the calling
    thread if numba is already imported. Idempotent and cheap.

    Parameters
    ----------
    env : dict, optional
        Variables to set; :data:`THREAD_ENV` by default.

    Returns
    -------
    dict
        ``{"pid": ..., "numba_threads": n or None}`` — what the calling thread now uses.
    """
    os.environ.update(THREAD_ENV if env is None else env)
    numba_threads = None
    numba = sys.modules.get("numba")
    if numba is not None:
        with contextlib.suppress(Exception):  # an exotic numba build without a thread layer
            numba.set_num_threads(1)
            numba_threads = int(numba.get_num_threads())
    return {"pid": os.getpid(), "numba_threads": numba_threads}


def _init_worker(env: dict[str, str], ignore_sigint: bool) -> None:
    """Initializer of :class:`ProcessPool` workers (runs before any task is unpickled)."""
    if ignore_sigint:
        # A terminal Ctrl-C goes to the whole process group. The parent decides what happens
        # (stop submitting, let running runs finish); a worker must not die mid-run.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):  # blocked while the worker started (_sigint_blocked)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    pin_threads(env)


@contextlib.contextmanager
def _sigint_blocked() -> Iterator[None]:
    """Block SIGINT in this thread while a block runs (POSIX; elsewhere a no-op).

    A worker spawned in the block inherits the mask, so a Ctrl-C that reaches it while it is
    still importing (before :func:`_init_worker` ignores SIGINT) stays pending and is then
    discarded, instead of printing a ``KeyboardInterrupt`` traceback from the worker. A Ctrl-C
    meant for this process is delivered when the block ends.
    """
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


_ENV_LOCK = threading.Lock()


@contextlib.contextmanager
def _environ_patched(env: dict[str, str]) -> Iterator[None]:
    """Set ``env`` in this process while a block runs (child processes started in it inherit it).

    :class:`~concurrent.futures.ProcessPoolExecutor` starts workers lazily inside ``submit``;
    a spawned worker imports packages (numpy, numba, ...) before its initializer runs, so the
    thread variables must already be in the environment it starts with. Dask's nanny does the
    same with ``distributed.nanny.pre-spawn-environ``.
    """
    with _ENV_LOCK:
        saved = {k: os.environ.get(k) for k in env}
        os.environ.update(env)
        try:
            yield
        finally:
            for key, value in saved.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value


def _call_pinned(fn: Callable[..., Any], *args: Any) -> Any:
    """Run ``fn(*args)`` after pinning the executing thread (Dask runs tasks in a thread pool)."""
    pin_threads()
    return fn(*args)


class SerialExecutor(cf.Executor):
    """Run each task inline, in the calling thread, when it is submitted.

    Exceptions of the task are stored in the returned future as in any executor;
    ``KeyboardInterrupt`` and ``SystemExit`` propagate out of :meth:`submit`.

    Examples
    --------
    >>> with SerialExecutor() as ex:
    ...     ex.submit(pow, 2, 10).result()
    1024
    """

    #: Runs at once.
    n_workers = 1
    #: Futures a runner should keep submitted ahead (one: run, record, run, record, ...).
    max_pending = 1

    def __init__(self) -> None:
        self._shutdown = False

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        """Run ``fn(*args, **kwargs)`` now and return a finished future."""
        if self._shutdown:
            raise RuntimeError("cannot schedule new futures after shutdown")
        future: cf.Future[Any] = cf.Future()
        future.set_running_or_notify_cancel()
        try:
            result = fn(*args, **kwargs)
        except Exception as exc:
            future.set_exception(exc)
        else:
            future.set_result(result)
        return future

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Refuse further tasks (nothing else to release)."""
        self._shutdown = True


def _reaped(processes: list[Any], timeout: float) -> bool:
    """Wait until every process is reaped (``is_alive()`` false), at most ``timeout`` s.

    ``join`` alone is not enough: it returns when the worker's sentinel pipe closes, which on a
    loaded machine can be a moment before the kernel reports the process as exited, so
    ``is_alive()`` right after it may still be true (seen in CI).
    """
    deadline = time.monotonic() + timeout
    for proc in processes:
        with contextlib.suppress(Exception):
            proc.join(timeout=max(0.0, deadline - time.monotonic()))
        while True:
            try:
                if not proc.is_alive():
                    break
            except Exception:
                break
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.005)
    return True


class ProcessPool(cf.ProcessPoolExecutor):
    """A local process pool whose workers are pinned to one thread and ignore Ctrl-C.

    Parameters
    ----------
    max_workers : int, optional
        Worker processes; the number of available cores by default.
    start_method : {"spawn", "forkserver", "fork"}
        How workers start; see the module notes for why ``spawn`` is the default.
    ignore_sigint : bool
        Workers ignore SIGINT, so a terminal Ctrl-C (sent to the whole process group) lets the
        parent decide: runs already handed to a worker finish and are saved.
    """

    def __init__(
        self,
        max_workers: int | None = None,
        *,
        start_method: str = "spawn",
        ignore_sigint: bool = True,
    ) -> None:
        import multiprocessing

        if start_method not in _START_METHODS:
            raise ConfigError(
                f"start method must be one of {list(_START_METHODS)}, got {start_method!r}",
                field="start_method",
            )
        n = available_cores() if max_workers is None else _check_count(max_workers, "workers")
        super().__init__(
            max_workers=n,
            mp_context=multiprocessing.get_context(start_method),
            initializer=_init_worker,
            initargs=(dict(THREAD_ENV), ignore_sigint),
        )
        self.start_method = start_method

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        """Submit ``fn(*args, **kwargs)``; workers started by this call get :data:`THREAD_ENV`."""
        with _environ_patched(THREAD_ENV), _sigint_blocked():
            return super().submit(fn, *args, **kwargs)

    @property
    def n_workers(self) -> int:
        """Worker processes."""
        return int(self._max_workers)

    @property
    def max_pending(self) -> int:
        """Futures to keep submitted: one per worker plus one queued (all of them "running")."""
        return self.n_workers + 1

    def terminate(self) -> None:
        """Stop now: cancel queued tasks and terminate the worker processes."""
        # shutdown() forgets the processes and work items, so take them first
        processes = list((getattr(self, "_processes", None) or {}).values())
        items = list((getattr(self, "_pending_work_items", None) or {}).values())
        manager = getattr(self, "_executor_manager_thread", None)
        self.shutdown(wait=False, cancel_futures=True)
        for proc in processes:
            with contextlib.suppress(Exception):
                proc.terminate()
        if not _reaped(processes, 5.0):  # a worker that outlived SIGTERM: SIGKILL
            for proc in processes:
                with contextlib.suppress(Exception):
                    if proc.is_alive():
                        proc.kill()
            _reaped(processes, 5.0)
        # A future cancelled by shutdown(cancel_futures=True) wakes no cf.wait() until the
        # pool's manager thread notifies it, which after shutdown(wait=False) it may never do;
        # a runner waiting on it then hangs (seen as a 30-s freeze on Ctrl-C of `lfckit
        # reproduce`). Notify every cancelled future and fail every one still open.
        from concurrent.futures.process import BrokenProcessPool

        if manager is not None:  # first let it fail what it will (no double set_exception)
            with contextlib.suppress(Exception):
                manager.join(2.0)
            if manager.is_alive():
                return
        for item in items:
            fut = getattr(item, "future", None)
            if fut is None:
                continue
            if fut.cancelled():
                with contextlib.suppress(RuntimeError):
                    fut.set_running_or_notify_cancel()
            elif not fut.done():
                with contextlib.suppress(cf.InvalidStateError):
                    fut.set_exception(BrokenProcessPool("the pool was terminated"))


class DaskExecutor(cf.Executor):
    """Submit tasks to a ``dask.distributed`` cluster through a :class:`distributed.Client`.

    Each :meth:`submit` is one Dask task (``pure=False``, so equal arguments never share a
    result); the returned :class:`concurrent.futures.Future` is marked running at once, because
    the futures API cannot tell a queued Dask task from a running one. A runner therefore keeps
    only :attr:`max_pending` (= the cluster's threads) tasks submitted, so what is submitted is
    what runs. Tasks execute after :func:`pin_threads` in the worker thread.

    Parameters
    ----------
    client : distributed.Client
        A connected client.
    cluster : object, optional
        A cluster this executor owns (closed on shutdown).
    owns_client : bool
        Close ``client`` on shutdown.

    See Also
    --------
    DaskExecutor.connect, DaskExecutor.local
    """

    def __init__(self, client: Any, *, cluster: Any = None, owns_client: bool = False) -> None:
        self.client = client
        self.cluster = cluster
        self._owns_client = owns_client
        self._outstanding: set[Any] = set()
        self._lock = threading.Lock()
        self._shutdown = False
        self._threads_cache: tuple[float, int] = (-1.0, 1)
        with contextlib.suppress(Exception):
            # Later imports on the workers (numba reads NUMBA_NUM_THREADS once, at import).
            client.run(pin_threads)

    @classmethod
    def connect(cls, address: str, *, timeout: float = 30.0) -> DaskExecutor:
        """Connect to a running scheduler, e.g. ``"tcp://10.0.0.5:8786"``.

        Raises
        ------
        ConfigError
            If the address is empty or no scheduler answers there within ``timeout`` seconds.
        """
        from distributed import Client

        if not isinstance(address, str) or not address.strip():
            raise ConfigError(
                f"expected a scheduler address like 'tcp://host:8786', got {address!r}",
                field="scheduler",
            )
        try:
            client = Client(address, timeout=timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ConfigError(
                f"cannot connect to a Dask scheduler at {address!r}: {exc}", field="scheduler"
            ) from None
        return cls(client, owns_client=True)

    @classmethod
    def local(cls, n_workers: int) -> DaskExecutor:
        """Start a :class:`distributed.LocalCluster` of ``n_workers`` one-thread processes.

        The workers get :data:`THREAD_ENV` in their environment (Dask's own
        ``distributed.nanny.pre-spawn-environ`` already sets OMP/MKL/OpenBLAS to one thread
        before spawning); the dashboard is not started.
        """
        from distributed import Client, LocalCluster

        n = _check_count(n_workers, "dask_local")
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            env=dict(THREAD_ENV),
        )
        try:
            client = Client(cluster)
        except BaseException:
            cluster.close()
            raise
        return cls(client, cluster=cluster, owns_client=True)

    @property
    def n_workers(self) -> int:
        """Threads the cluster offers now (re-read from the scheduler at most every 5 s)."""
        stamp, value = self._threads_cache
        now = time.monotonic()
        if now - stamp > 5.0:
            with contextlib.suppress(Exception):
                value = max(1, int(sum(self.client.nthreads().values())))
            self._threads_cache = (now, value)
        return value

    @property
    def max_pending(self) -> int:
        """Futures to keep submitted: one per cluster thread."""
        return self.n_workers

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        """Submit ``fn(*args, **kwargs)`` as one Dask task."""
        if self._shutdown:
            raise RuntimeError("cannot schedule new futures after shutdown")
        call = functools.partial(fn, **kwargs) if kwargs else fn
        name = getattr(fn, "__name__", "task")
        dask_future = self.client.submit(
            _call_pinned, call, *args, pure=False, key=f"lfckit-{name}-{uuid.uuid4().hex}"
        )
        future: cf.Future[Any] = cf.Future()
        future.set_running_or_notify_cancel()
        with self._lock:
            self._outstanding.add(dask_future)
        dask_future.add_done_callback(functools.partial(self._transfer, future))
        return future

    def _transfer(self, future: cf.Future[Any], dask_future: Any) -> None:
        with self._lock:
            self._outstanding.discard(dask_future)
        try:
            status = dask_future.status
            if status == "finished":
                future.set_result(dask_future.result())
            elif status == "cancelled":
                future.set_exception(cf.CancelledError("the Dask task was cancelled"))
            else:
                future.set_exception(dask_future.exception())
        except BaseException as exc:
            if not future.done():
                future.set_exception(exc)

    def terminate(self) -> None:
        """Cancel every outstanding task and close what this executor owns."""
        self.shutdown(wait=False, cancel_futures=True)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Optionally cancel or wait for outstanding tasks, then close the owned client/cluster."""
        if self._shutdown:
            return
        self._shutdown = True
        with self._lock:
            outstanding = list(self._outstanding)
        try:
            if cancel_futures and outstanding:
                with contextlib.suppress(Exception):
                    self.client.cancel(outstanding)
            elif wait and outstanding:
                from distributed import wait as dask_wait

                with contextlib.suppress(Exception):
                    dask_wait(outstanding)
        finally:
            if self._owns_client:
                with contextlib.suppress(Exception):
                    self.client.close()
            if self.cluster is not None:
                with contextlib.suppress(Exception):
                    self.cluster.close()


def _check_count(value: Any, field: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(f"expected an integer >= 1, got {value!r}", field=field)
    return value


def make_executor(
    workers: int | None = None,
    scheduler: str | None = None,
    dask_local: int | None = None,
    *,
    start_method: str = "spawn",
) -> cf.Executor:
    """Build the executor the command-line options ask for.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (``--workers``); the available cores by default. ``1`` gives a
        :class:`SerialExecutor` (runs in this process).
    scheduler : str, optional
        Address of a running Dask scheduler (``--scheduler tcp://host:8786``).
    dask_local : int, optional
        Start a Dask ``LocalCluster`` with this many one-thread worker processes
        (``--dask-local N``).
    start_method : {"spawn", "forkserver", "fork"}
        Start method of the local process pool.

    Returns
    -------
    concurrent.futures.Executor
        :class:`SerialExecutor`, :class:`ProcessPool` or :class:`DaskExecutor`.

    Raises
    ------
    ConfigError
        If more than one of ``workers``, ``scheduler``, ``dask_local`` is given, or a count is
        not a positive integer, or the scheduler cannot be reached.
    """
    options = (("workers", workers), ("scheduler", scheduler), ("dask_local", dask_local))
    given = [name for name, value in options if value is not None]
    if len(given) > 1:
        raise ConfigError(
            f"give at most one of workers, scheduler, dask_local; got {', '.join(given)}",
            field=given[1],
        )
    if scheduler is not None:
        return DaskExecutor.connect(scheduler)
    if dask_local is not None:
        return DaskExecutor.local(dask_local)
    if workers is not None and _check_count(workers, "workers") == 1:
        return SerialExecutor()
    return ProcessPool(workers, start_method=start_method)


def terminate_executor(executor: cf.Executor) -> None:
    """Stop ``executor`` without waiting for running tasks (workers are terminated if possible)."""
    terminate = getattr(executor, "terminate", None)
    if callable(terminate):
        terminate()
    else:
        executor.shutdown(wait=False, cancel_futures=True)


@contextlib.contextmanager
def open_executor(
    workers: int | None = None,
    scheduler: str | None = None,
    dask_local: int | None = None,
    *,
    start_method: str = "spawn",
) -> Iterator[cf.Executor]:
    """:func:`make_executor` as a context manager that always releases the executor.

    On a normal exit the executor is shut down after its tasks finish; when the block is left
    by an exception (a second Ctrl-C, an error) queued tasks are cancelled and worker processes
    terminated, so the program exits at once.

    Examples
    --------
    >>> with open_executor(workers=1) as ex:
    ...     ex.submit(sum, [1, 2, 3]).result()
    6
    """
    executor = make_executor(workers, scheduler, dask_local, start_method=start_method)
    try:
        yield executor
    except BaseException:
        terminate_executor(executor)
        raise
    else:
        executor.shutdown(wait=True)
