"""Plugins: Python files a case lists to register its own controller or device types.

A case file may name plugin files, relative to the case file::

    plugins = ["leadlag.py"]

Each file is imported once per process (by its resolved path), before the rest of the case is
validated, so the types it registers (``register_controller(LeadLag)``, one line) are known
to the case's ``[controller]``, ``[system]`` and ``[scenario]`` tables. Worker processes of
``tune`` and ``study`` load the case themselves and so import the same plugins.
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

from lfckit.errors import ConfigError

__all__ = ["load_plugin", "load_plugins"]

_LOADED: dict[Path, ModuleType] = {}


def _module_name(path: Path) -> str:
    digest = hashlib.sha1(str(path).encode()).hexdigest()[:10]
    stem = "".join(c if c.isalnum() else "_" for c in path.stem)
    return f"lfckit_plugin_{stem}_{digest}"


def load_plugin(
    path: str | Path, *, field: str = "plugins", source: str | None = None
) -> ModuleType:
    """Import the Python file ``path`` once (later calls return the same module).

    Raises
    ------
    ConfigError
        The file does not exist, is not a ``.py`` file, or raises while it is imported (the
        message carries the exception).
    """
    p = Path(path).expanduser().resolve()
    hit = _LOADED.get(p)
    if hit is not None:
        return hit
    if p.suffix != ".py":
        raise ConfigError(f"{str(path)!r} is not a Python (.py) file", field=field, source=source)
    if not p.is_file():
        raise ConfigError(f"plugin file {str(p)!r} not found", field=field, source=source)
    name = _module_name(p)
    spec = importlib.util.spec_from_file_location(name, p)
    if spec is None or spec.loader is None:  # pragma: no cover - a .py file always has one
        raise ConfigError(f"cannot import {str(p)!r}", field=field, source=source)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # pickle finds the plugin's classes by module name
    try:
        spec.loader.exec_module(module)
    except Exception as exc:
        del sys.modules[name]
        raise ConfigError(
            f"plugin {p.name} failed to import: {type(exc).__name__}: {exc}",
            field=field,
            source=source,
        ) from exc
    _LOADED[p] = module
    return module


def load_plugins(
    entries: Any, *, base_dir: Path | None = None, source: str | None = None
) -> list[ModuleType]:
    """Import the plugin files a case lists (``plugins = [...]``), relative to ``base_dir``.

    Raises
    ------
    ConfigError
        ``entries`` is not a list of strings, or a plugin cannot be imported
        (:func:`load_plugin`); the field is ``plugins[k]``, k from 1.
    """
    if entries is None:
        return []
    if not isinstance(entries, list) or not all(isinstance(e, str) for e in entries):
        raise ConfigError(
            'must be a list of file names, e.g. plugins = ["leadlag.py"]',
            field="plugins",
            source=source,
        )
    base = base_dir if base_dir is not None else Path.cwd()
    out = []
    for k, entry in enumerate(entries):
        p = Path(entry).expanduser()
        out.append(
            load_plugin(
                p if p.is_absolute() else base / p, field=f"plugins[{k + 1}]", source=source
            )
        )
    return out
