"""The registry of device types: tag → class, and the device parameters derived from the models.

A device type registers once::

    register_device(StorageDevice)

``[[system.devices]]`` tables, the tags known to the error translator and the parameter names
of scenario changes, sweeps and tuning (:func:`device_params`) come from here.
"""

from __future__ import annotations

from typing import Any

from lfckit.system._registry import TypeRegistry
from lfckit.system.devices.base import Device

__all__ = [
    "device_class",
    "device_params",
    "device_params_of",
    "device_tags",
    "parse_device",
    "register_device",
]

_DEVICES = TypeRegistry("device", Device, disjoint_from=("area", "unit"))


def register_device(cls: type[Device]) -> type[Device]:
    """Register a device type under its ``type`` tag; returns ``cls`` (usable as a decorator).

    Raises
    ------
    TypeError
        ``cls`` is not a :class:`~lfckit.system.devices.Device` subclass with a tag.
    ValueError
        The tag is taken by another class (the message names both), or a parameter name is
        already an area or unit parameter (addresses must name one kind of parameter).
    """
    return _DEVICES.register(cls)  # type: ignore[return-value]


def device_tags() -> tuple[str, ...]:
    """The registered device tags, in registration order."""
    return _DEVICES.tags()


def device_class(tag: str, *, field: str | None = None, source: str | None = None) -> type[Device]:
    """The device class of ``tag``; a ConfigError listing the valid tags when it is unknown."""
    return _DEVICES.get(tag, field=field, source=source)  # type: ignore[return-value]


def device_params() -> tuple[str, ...]:
    """Names of the numeric parameters of every registered device type."""
    return _DEVICES.params()


def device_params_of(cls: type[Device]) -> tuple[str, ...]:
    """The numeric parameters of one device type."""
    return _DEVICES.params_of(cls)


def parse_device(data: Any) -> Device:
    """A device from a table with a ``type`` key (pydantic ``BeforeValidator`` of ``devices``)."""
    return _DEVICES.validate(data)
