"""Reading TOML input files (case and study files) with errors that name the file."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from lfckit.config import limits
from lfckit.config.limits import check_nesting, read_bounded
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
        The path is a folder, missing, not a regular file, unreadable, larger than
        :data:`lfckit.config.limits.MAX_TOML_BYTES`, empty, not UTF-8, not TOML, or nested
        deeper than :data:`lfckit.config.limits.MAX_NESTING` (``source`` is the path).
    """
    p = Path(path)
    raw = read_bounded(p, limit=limits.MAX_TOML_BYTES, what="TOML")
    if not raw.strip():
        raise ConfigError("file is empty", source=str(p))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"not UTF-8 text (byte {exc.start})", source=str(p)) from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"invalid TOML: {exc}", source=str(p)) from None
    except RecursionError:
        # the parser recurses once per nested array or inline table
        raise ConfigError(
            f"arrays or tables nested more than {limits.MAX_NESTING} levels deep "
            "(lfckit.config.limits.MAX_NESTING)",
            source=str(p),
        ) from None
    check_nesting(doc, source=str(p))
    return doc
