r"""Generating-unit types of a control area: governor and turbine variants as linear blocks.

The model shared by every unit (participation factor, droop, GRC, GDB, the chain of
first-order blocks) is in :mod:`lfckit.system.units.base`; each type is one module:

* :class:`ThermalUnit` (``thermal``) — non-reheat steam, the paper's unit: Kundur (1994),
  §11.1, Fig. 11.13/11.14;
* :class:`ReheatUnit` (``reheat``) — Kundur (1994), §9.1.2 and §11.1; Bevrani (2009), Ch. 2;
* :class:`HydroUnit` (``hydro``) — mechanical-hydraulic governor: Kundur (1994), §9.2,
  Fig. 9.13 and eq. 9.46 (transient droop compensation) and §9.1.1, eq. 9.34 (penstock);
* :class:`GasUnit` (``gas``) — the LFC gas-unit model of Ramakrishna & Bhatti (2008) as used by
  Parmar, Majhi & Kothari (2012); it derives from Rowen (1983).

Each type is registered below with :func:`register_unit` (one line per type); a new type is
one module plus one such line.
"""

from lfckit.system.units.base import GDB, GRC, Block, Unit
from lfckit.system.units.gas import GasUnit
from lfckit.system.units.hydro import HydroUnit
from lfckit.system.units.registry import (
    parse_unit,
    register_unit,
    unit_class,
    unit_params,
    unit_params_of,
    unit_tags,
)
from lfckit.system.units.reheat import ReheatUnit
from lfckit.system.units.thermal import ThermalUnit

register_unit(ThermalUnit)
register_unit(ReheatUnit)
register_unit(HydroUnit)
register_unit(GasUnit)

__all__ = [
    "GDB",
    "GRC",
    "Block",
    "GasUnit",
    "HydroUnit",
    "ReheatUnit",
    "ThermalUnit",
    "Unit",
    "parse_unit",
    "register_unit",
    "unit_class",
    "unit_params",
    "unit_params_of",
    "unit_tags",
]
