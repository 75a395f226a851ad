"""lfckit — load frequency control of interconnected power systems.

A small public API over a compiled batch kernel:

- systems: :class:`System`, :class:`Area`, :class:`TieLine`, :class:`GRC`, :class:`GDB`,
  :func:`paper_two_area`;
- scenarios: :class:`Scenario`, :class:`LoadStep`, :class:`LoadSine`, :class:`LoadRandom`,
  :class:`LoadSeries`, :class:`ParameterChange`;
- cases: :func:`load_case`, :class:`Case`;
- simulation: :func:`simulate`, :func:`simulate_batch`, :class:`SimulationResult`.

Controllers live in :mod:`lfckit.control`, the coefficient diagram method in :mod:`lfckit.cdm`,
optimizers and studies in :mod:`lfckit.optim`, the paper reproduction in
:mod:`lfckit.experiments`. Importing lfckit never imports matplotlib, dask or the CLI.
"""

from lfckit.api import simulate, simulate_batch
from lfckit.config.case import Case, load_case
from lfckit.errors import ConfigError, DesignError, LfcError, SimulationError
from lfckit.sim import (
    LoadRandom,
    LoadSeries,
    LoadSine,
    LoadStep,
    ParameterChange,
    Scenario,
    SimulationResult,
)
from lfckit.system import GDB, GRC, Area, System, TieLine, paper_two_area

__version__ = "0.1.0"

__all__ = [
    "GDB",
    "GRC",
    "Area",
    "Case",
    "ConfigError",
    "DesignError",
    "LfcError",
    "LoadRandom",
    "LoadSeries",
    "LoadSine",
    "LoadStep",
    "ParameterChange",
    "Scenario",
    "SimulationError",
    "SimulationResult",
    "System",
    "TieLine",
    "__version__",
    "load_case",
    "paper_two_area",
    "simulate",
    "simulate_batch",
]
