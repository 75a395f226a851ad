"""Atomic file output: a crash or Ctrl-C never leaves a half-written file that looks complete.

Every writer goes to a temporary file in the destination's folder, flushes and fsyncs it, then
renames it over the destination (``os.replace`` is atomic on POSIX and Windows).
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from lfckit.errors import LfcError

__all__ = [
    "OutputError",
    "atomic_open",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
    "check_output_file",
    "check_writable_dir",
    "image_formats",
    "output_errors",
]


class OutputError(LfcError, OSError):
    """An output file cannot be written (full disk, read-only folder …).

    Both an :class:`~lfckit.errors.LfcError` (the CLI prints one line, exit 2) and the
    :class:`OSError` it replaces (``errno`` and ``strerror`` kept), so ``except OSError`` code
    still catches it. Nothing half-written is left: the destination keeps its old content.
    """

    def __init__(self, path: str | os.PathLike[str], exc: OSError) -> None:
        self.path = Path(path)
        self.reason = exc.strerror or str(exc)
        super().__init__(exc.errno, self.reason)
        self.filename = str(self.path)

    def __str__(self) -> str:
        return f"cannot write {self.path} ({self.reason})"


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """Open a temporary file next to ``path``; rename it onto ``path`` only on success.

    Parameters
    ----------
    path : path-like
        Final destination.
    mode : {"w", "wb"}
        Text or binary.
    **kwargs
        Passed to :func:`open` (e.g. ``encoding``, ``newline``).
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open mode must be 'w' or 'wb', got {mode!r}")
    path = Path(path)
    if "b" not in mode:
        kwargs.setdefault("encoding", "utf-8")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(path, exc) from None
    try:
        # mkstemp creates 0600; give the file the permissions a plain open() would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise OutputError(path, exc) from None
        raise


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_open(path, "wb") as fh:
        fh.write(data)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_open(path, "w") as fh:
        fh.write(text)


def atomic_write_json(path: str | os.PathLike[str], obj: Any, *, indent: int | None = 2) -> None:
    """Serialise ``obj`` as JSON (NaN/inf rejected) and write it atomically."""
    text = json.dumps(obj, indent=indent, allow_nan=False, sort_keys=False)
    atomic_write_text(path, text + "\n")


def check_writable_dir(out: str | os.PathLike[str], *, field: str = "--out") -> Path:
    """Create ``out`` if needed and prove it is a writable folder, before a long computation.

    Raises
    ------
    lfckit.errors.ConfigError
        ``out`` is a file, or cannot be created or written (read-only, full disk …).
    """
    from lfckit.errors import ConfigError

    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{path} exists and is not a folder", field=field)
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".lfckit-write-test.", dir=path)
        try:
            os.write(fd, b"x" * 4096)  # a full disk fails here, not hours later
        finally:
            os.close(fd)
            os.unlink(probe)
    except OSError as exc:
        raise ConfigError(f"cannot write to {path} ({exc.strerror or exc})", field=field) from None
    return path


def image_formats() -> tuple[str, ...]:
    """The image file formats matplotlib can write here (``png``, ``pdf``, ``svg`` …)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple(sorted(FigureCanvasBase.get_supported_filetypes()))


def check_output_file(
    path: str | os.PathLike[str],
    *,
    kinds: tuple[str, ...] | None = None,
    field: str = "--out",
) -> Path:
    """Prove ``path`` can be written, before a long computation, without creating it.

    Parameters
    ----------
    path : path-like
        The output file. Its folder must exist; it is probed with a real write (read-only
        folder, full disk). An existing file is replaced later, atomically.
    kinds : tuple of str, optional
        Accepted suffixes without the dot (e.g. :func:`image_formats`); a file without suffix
        is accepted and written as ``kinds[0]``. Default: any suffix.
    field : str
        The option or key named in the error.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    lfckit.errors.ConfigError
        Unknown format, ``path`` is a folder, its folder is missing or is a file, or it cannot
        be written.
    """
    from lfckit.errors import ConfigError

    p = Path(path)
    if kinds is not None and p.suffix:
        fmt = p.suffix[1:].lower()
        if fmt not in kinds:
            raise ConfigError(
                f"{p}: unknown format {fmt!r}; supported: {', '.join(kinds)}", field=field
            )
    if p.is_dir():
        raise ConfigError(f"{p} is a folder; give a file name", field=field)
    parent = p.parent
    if not parent.exists():
        raise ConfigError(f"{p}: the folder {parent} does not exist", field=field)
    if not parent.is_dir():
        raise ConfigError(f"{p}: {parent} exists and is not a folder", field=field)
    try:
        fd, probe = tempfile.mkstemp(prefix=".lfckit-write-test.", dir=parent)
        try:
            os.write(fd, b"x" * 4096)  # a full disk fails here, not after the run
        finally:
            os.close(fd)
            os.unlink(probe)
    except OSError as exc:
        raise ConfigError(f"cannot write {p} ({exc.strerror or exc})", field=field) from None
    return p


@contextlib.contextmanager
def output_errors(path: str | os.PathLike[str], *, field: str = "--out") -> Iterator[None]:
    """Turn an ``OSError`` while writing ``path`` (full disk …) into a one-line ConfigError."""
    from lfckit.errors import ConfigError

    try:
        yield
    except OSError as exc:
        raise ConfigError(
            f"cannot write {path} ({exc.strerror or exc}); nothing was left behind", field=field
        ) from None
