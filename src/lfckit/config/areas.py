"""The one check that an area number exists (areas are numbered from 1 in everything a user sees).

Kept apart from :mod:`lfckit.config.address` so that the system specs, which the address
grammar reads, can use it without an import cycle.
"""

from __future__ import annotations

from lfckit.errors import ConfigError

__all__ = ["check_area"]


def check_area(
    area: int, n_areas: int, *, field: str | None = None, source: str | None = None
) -> None:
    """Raise a ConfigError unless ``1 <= area <= n_areas`` (areas are numbered from 1).

    Raises
    ------
    ConfigError
        ``refers to area N, but the system has K area(s)`` (a ``ValueError``, so pydantic
        validators may call it too).
    """
    if not 1 <= area <= n_areas:
        raise ConfigError(
            f"refers to area {area}, but the system has {n_areas} area(s)"
            + (" (areas are numbered from 1)" if area < 1 else ""),
            field=field,
            source=source,
        )
