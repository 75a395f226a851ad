"""The progress display of ``lfckit reproduce``: rich bars on stderr, silent when disabled."""

from __future__ import annotations

import threading
from typing import Any

__all__ = ["Progress"]


class Progress:
    """A rich progress display on stderr (silent when disabled)."""

    def __init__(self, enabled: bool) -> None:
        self._p = None
        self._tasks: dict[str, Any] = {}
        self._lock = threading.Lock()
        if enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                TextColumn,
                TimeElapsedColumn,
            )
            from rich.progress import Progress as RichProgress

            self._p = RichProgress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                console=Console(stderr=True),
                transient=False,
            )

    def __enter__(self) -> Progress:
        if self._p is not None:
            self._p.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._p is not None:
            self._p.stop()

    def add(self, key: str, description: str, total: int) -> None:
        with self._lock:
            if self._p is not None:
                self._tasks[key] = self._p.add_task(description, total=total)

    def advance(self, key: str, description: str | None = None, n: int = 1) -> None:
        with self._lock:
            if self._p is not None and key in self._tasks:
                kw = {"description": description} if description else {}
                self._p.update(self._tasks[key], advance=n, **kw)

    def set(self, key: str, completed: int, description: str | None = None) -> None:
        with self._lock:
            if self._p is not None and key in self._tasks:
                kw = {"description": description} if description else {}
                self._p.update(self._tasks[key], completed=completed, **kw)
