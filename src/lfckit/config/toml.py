"""Reading TOML input files (case and study files) with errors that name the file."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from lfckit.errors import ConfigError

__all__ = ["read_toml"]


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file with clear errors for missing, unreadable or malformed files.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    ConfigError
        The path is a folder, missing, unreadable, empty, not UTF-8 or not TOML (``source``
        is the path).
    """
    p = Path(path)
    if p.is_dir():
        raise ConfigError("is a directory, not a TOML file", source=str(p))
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ConfigError("file not found", source=str(p)) from None
    except OSError as exc:
        raise ConfigError(f"cannot read file ({exc.strerror})", source=str(p)) from None
    if not raw.strip():
        raise ConfigError("file is empty", source=str(p))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"not UTF-8 text (byte {exc.start})", source=str(p)) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"invalid TOML: {exc}", source=str(p)) from None
