r"""A first-order battery storage as a device plugin: one file, one registration line.

.. math:: \Delta P_d(s) = -\frac{K}{1 + s T}\, \Delta f(s)

The battery of area ``area`` measures the area's frequency deviation and injects ΔPd into the
area's power balance ``M Δf' = ΔPm + ΔPd − ΔPL − D Δf − ΔPtie`` (ΔPd > 0 delivers power to
the area): when Δf falls it discharges. ``K`` (pu/Hz) is its static droop gain, so in steady
state it adds ``K`` to the area's damping (with primary control only,
``Δf_ss = −ΔPL / (D + 1/R + K)`` for one area); ``T`` (s) lumps the converter and battery
response. This is the common first-order BESS model of the LFC literature (e.g. Bevrani 2009,
Ch. 9).

A case uses it with ``plugins = ["storage.py"]`` and ``[[system.devices]]`` tables with
``type = "storage"``, ``area``, ``K``, ``T``; it then simulates, linearises
(``lfckit analyze``), tunes (``K`` of area 1 is the address ``K[1]``, short ``K1``) and sweeps
like a built-in part: everything lfckit needs comes from :meth:`transfer_function`.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from lfckit.system.devices import Device, register_device


class StorageDevice(Device):
    """First-order battery storage ``ΔPd = −K/(1 + sT) Δf``.

    Parameters
    ----------
    area : int
        The area (from 1) whose Δf drives the battery.
    K : float, pu/Hz
        Static gain (the damping the battery adds), >= 0.
    T : float, s
        Time constant of the converter and battery, > 0.
    """

    type: Literal["storage"] = "storage"
    K: Annotated[float, Field(ge=0, allow_inf_nan=False)]
    T: Annotated[float, Field(gt=0, allow_inf_nan=False)]

    def transfer_function(self) -> tuple[list[float], list[float]]:
        """``G(s) = K/(T s + 1)`` as (num, den), descending powers of s."""
        return [self.K], [self.T, 1.0]


register_device(StorageDevice)
