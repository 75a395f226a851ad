"""Devices in an area (storage, frequency-responsive loads): linear blocks driven by Δf.

The model and its sign convention are in :mod:`lfckit.system.devices.base`. lfckit ships no
device type yet; a type is one module with a :class:`Device` subclass plus one line
``register_device(MyDevice)`` (the worked example is ``examples/extending/storage.py``).
"""

from lfckit.system.devices.base import Device, tf_state_space
from lfckit.system.devices.registry import (
    device_class,
    device_params,
    device_params_of,
    device_tags,
    parse_device,
    register_device,
)

__all__ = [
    "Device",
    "device_class",
    "device_params",
    "device_params_of",
    "device_tags",
    "parse_device",
    "register_device",
    "tf_state_space",
]
