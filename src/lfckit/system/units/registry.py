"""The registry of unit types: tag → class, and the unit parameters derived from the models.

Every unit type registers once::

    register_unit(HydroUnit)

Case parsing (``[[system.areas.units]]`` tables), the tags known to the error translator, the
parameter names of scenario changes, sweeps and tuning (:func:`unit_params`) all come from
here; nothing else in lfckit lists unit types.
"""

from __future__ import annotations

from typing import Any

from lfckit.system._registry import TypeRegistry
from lfckit.system.units.base import Unit

__all__ = [
    "parse_unit",
    "register_unit",
    "unit_class",
    "unit_params",
    "unit_params_of",
    "unit_tags",
]

#: a unit's participation factor is a share of a distribution (Σ alpha = 1 per area), so it
#: is not a parameter that can change alone
_NOT_PARAMETERS = frozenset({"alpha"})

_UNITS = TypeRegistry("unit", Unit, _NOT_PARAMETERS, disjoint_from=("device",))


def register_unit(cls: type[Unit]) -> type[Unit]:
    """Register a unit type under its ``type`` tag; returns ``cls`` (usable as a decorator).

    Raises
    ------
    TypeError
        ``cls`` is not a :class:`~lfckit.system.units.Unit` subclass with a tag.
    ValueError
        The tag is taken by another class (the message names both), or a parameter name is
        already a device parameter (addresses must name one kind of parameter).
    """
    return _UNITS.register(cls)  # type: ignore[return-value]


def unit_tags() -> tuple[str, ...]:
    """The registered unit tags, in registration order."""
    return _UNITS.tags()


def unit_class(tag: str, *, field: str | None = None, source: str | None = None) -> type[Unit]:
    """The unit class of ``tag``; a ConfigError listing the valid tags when it is unknown."""
    return _UNITS.get(tag, field=field, source=source)  # type: ignore[return-value]


def unit_params() -> tuple[str, ...]:
    """Names of the numeric parameters of every registered unit type (not ``alpha``)."""
    return _UNITS.params()


def unit_params_of(cls: type[Unit]) -> tuple[str, ...]:
    """The numeric parameters of one unit type."""
    return _UNITS.params_of(cls)


def parse_unit(data: Any) -> Unit:
    """A unit from a table with a ``type`` key (pydantic ``BeforeValidator`` of ``units``)."""
    return _UNITS.validate(data)
