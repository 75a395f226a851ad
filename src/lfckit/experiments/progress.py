"""The progress display of ``lfckit reproduce`` on stderr: rich bars on a terminal, one line per
stage with the elapsed time when stderr is piped or redirected, nothing when disabled."""

from __future__ import annotations

import sys
import threading
import time
from typing import IO, Any

__all__ = ["Progress"]

#: seconds between two piped lines of the same bar's intermediate updates (:meth:`Progress.set`)
LINE_EVERY_S = 10.0


class Progress:
    """Progress on stderr (silent when disabled).

    Parameters
    ----------
    enabled : bool
        Show anything at all.
    file : file object, optional
        Where to write (default ``sys.stderr``). On a terminal: rich progress bars whose labels
        wrap instead of being cut; otherwise (a pipe, a log file) plain lines
        ``[  12.3 s] label (done/total)``, one per finished stage, and for a bar updated
        continuously (Case 1 runs) at most one every :data:`LINE_EVERY_S` s and its last one.
    """

    def __init__(self, enabled: bool, file: IO[str] | None = None) -> None:
        self._p = None
        self._file = file if file is not None else sys.stderr
        self._lines = False
        self._tasks: dict[str, Any] = {}
        self._lock = threading.Lock()
        self._t0 = time.perf_counter()
        if not enabled:
            return
        isatty = getattr(self._file, "isatty", None)
        if not (callable(isatty) and isatty()):
            self._lines = True
            return
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            TextColumn,
            TimeElapsedColumn,
        )
        from rich.progress import Progress as RichProgress
        from rich.table import Column

        self._p = RichProgress(
            # the label column folds long labels onto more lines instead of cutting them "…"
            TextColumn("{task.description}", table_column=Column(ratio=3, overflow="fold")),
            BarColumn(table_column=Column(ratio=1)),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=Console(file=self._file),
            transient=False,
            expand=True,
        )

    def __enter__(self) -> Progress:
        self._t0 = time.perf_counter()
        if self._p is not None:
            self._p.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._p is not None:
            self._p.stop()

    def add(self, key: str, description: str, total: int) -> None:
        """Add a bar ``key`` of ``total`` steps."""
        with self._lock:
            if self._p is not None:
                self._tasks[key] = self._p.add_task(description, total=total)
            elif self._lines:
                self._tasks[key] = {"done": 0, "total": total, "last": -LINE_EVERY_S}
                self._line(f"{description} (0/{total})")

    def advance(self, key: str, description: str | None = None, n: int = 1) -> None:
        """Advance bar ``key`` by ``n`` steps (a stage finished), optionally relabelled."""
        with self._lock:
            if self._p is not None and key in self._tasks:
                kw = {"description": description} if description else {}
                self._p.update(self._tasks[key], advance=n, **kw)
            elif self._lines and key in self._tasks:
                task = self._tasks[key]
                task["done"] += n
                self._line(f"{description or key} ({task['done']}/{task['total']})")

    def set(self, key: str, completed: int, description: str | None = None) -> None:
        """Set bar ``key`` to ``completed`` steps, optionally relabelled."""
        with self._lock:
            if self._p is not None and key in self._tasks:
                kw = {"description": description} if description else {}
                self._p.update(self._tasks[key], completed=completed, **kw)
            elif self._lines and key in self._tasks:
                task = self._tasks[key]
                task["done"] = completed
                now = time.perf_counter()
                if completed >= task["total"] or now - task["last"] >= LINE_EVERY_S:
                    task["last"] = now
                    self._line(f"{description or key} ({completed}/{task['total']})")

    def _line(self, text: str) -> None:
        elapsed = time.perf_counter() - self._t0
        try:
            print(f"[{elapsed:7.1f} s] {text}", file=self._file, flush=True)
        except (OSError, ValueError):  # a closed pipe never stops the computation
            pass
