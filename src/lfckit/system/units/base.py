r"""What every generating-unit type shares: the GRC and GDB specs, the block chain, the base class.

An area may hold several units ``j`` with participation factors ``alpha_j`` (Σ alpha_j = 1).
The area's secondary control signal ΔPc is split by the factors, each unit has its own droop
``R_j`` (Hz/pu on the area base), its own generation rate constraint (GRC) and governor dead
band (GDB)::

    governor input   e_j   = alpha_j ΔPc − Δf / R_j          (GDB acts here)
    unit output      ΔPm_j = G_j(s) e_j
    area power       ΔPm   = Σ_j ΔPm_j

Every unit is a chain of first-order blocks, so no new kernel code is needed: each block
``(n1 s + n0)/(d1 s + d0)`` becomes one state (see :meth:`Unit.blocks`). The static gain of
every built-in chain is 1 (the gas unit: 1/c, with c = 1 in the literature), so in steady state
with primary control only a unit picks up ``−Δf/R_j``: its droop share of the load.

A new unit type is one module with a :class:`Unit` subclass (a ``type: Literal["tag"]`` field,
its parameters as fields of the strict types of :mod:`lfckit.config.types` (``PositiveReal``,
``Fraction``, …, so a quoted number is an error), :meth:`Unit.blocks`, the class attributes
``grc_blocks`` and ``governor_output``) and one line ``register_unit(MyUnit)``
(:func:`lfckit.system.units.register_unit`); case files, scenario changes, sweeps, tuning and
the assembler then know it.
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal, Self

from pydantic import BaseModel, ConfigDict, model_validator

from lfckit.config.types import Fraction, NonNegReal, PositiveReal, refuse_text_numbers

__all__ = [
    "FROZEN",
    "GDB",
    "GRC",
    "Block",
    "Fraction",
    "NonNegFloat",
    "PositiveFloat",
    "Unit",
    "steam_governor",
]

FROZEN = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True)
#: the strict numeric types of :mod:`lfckit.config.types` (no string, no boolean) under the
#: names unit modules use
PositiveFloat = PositiveReal
NonNegFloat = NonNegReal


class GRC(BaseModel):
    """Generation rate constraint: a symmetric rate limit.

    Parameters
    ----------
    rate : float, pu/s
        Largest |d/dt| of the limited signal. The paper's "10 % per minute" is ``0.1/60``.
    on : {"turbine", "governor"}
        Which rate is clipped: the turbine output dΔPm/dt (default, the usual Simulink
        placement) or the governor output dΔPg/dt.
    """

    model_config = FROZEN
    rate: PositiveFloat
    on: Literal["turbine", "governor"] = "turbine"


class GDB(BaseModel):
    """Governor dead band.

    Parameters
    ----------
    model : {"deadzone", "backlash", "describing-function"}
        ``deadzone``: memoryless dead zone on the governor input, zero inside ±width/2 and
        shifted by width/2 outside. ``backlash``: the play operator (hysteresis with memory) of
        total width ``width``. ``describing-function``: the linearised governor
        ``(0.8 − (0.2/π) s)/(Tg s + 1)`` of many LFC papers (``width`` unused).
    width : float, pu
        Total width of the band (the band is ±width/2).
    """

    model_config = FROZEN
    model: Literal["deadzone", "backlash", "describing-function"] = "deadzone"
    width: NonNegFloat = 0.0

    @model_validator(mode="after")
    def _check(self) -> Self:
        if self.model in ("deadzone", "backlash") and self.width <= 0:
            raise ValueError(f"width must be > 0 for a {self.model} GDB, got {self.width}")
        return self


#: one first-order block (n1 s + n0)/(d1 s + d0) and its label: (label, n1, n0, d1, d0)
Block = tuple[str, float, float, float, float]


class Unit(BaseModel):
    """Base class of every unit type (see the module docstring).

    Parameters
    ----------
    alpha : float
        Participation factor (share of the area's ΔPc), 0 … 1.
    R : float, Hz/pu
        Droop on the area base.
    grc : GRC, optional
        Generation rate constraint; a bare number is the rate in pu/s.
    gdb : GDB, optional
        Governor dead band on the governor input.
    name : str, optional
        Label.
    """

    model_config = FROZEN
    type: str
    alpha: Fraction = 1.0
    R: PositiveFloat
    grc: GRC | None = None
    gdb: GDB | None = None
    name: str | None = None

    #: block index whose output rate the GRC limits, for ``grc.on`` = governor / turbine
    grc_blocks: ClassVar[dict[str, int]] = {}
    #: why a ``grc.on`` outside ``grc_blocks`` is refused (default: the places it may be)
    grc_hint: ClassVar[str] = ""
    #: block index whose output is reported as the unit's governor output (signal ``pg``)
    governor_output: ClassVar[int] = 0
    #: True when the first block is a steam governor 1/(Tg s + 1) that the
    #: describing-function GDB model may replace
    steam_governor: ClassVar[bool] = False

    @model_validator(mode="before")
    @classmethod
    def _strict_numbers(cls, data: object) -> object:
        # a subclass's plain float/int fields refuse strings and booleans too
        return refuse_text_numbers(cls, data)

    @model_validator(mode="before")
    @classmethod
    def _grc_number(cls, data: object) -> object:
        if isinstance(data, dict):
            g = data.get("grc")
            if isinstance(g, (int, float)) and not isinstance(g, bool):
                data = {**data, "grc": {"rate": g}}
        return data

    @model_validator(mode="after")
    def _check_gdb(self) -> Self:
        if (
            self.gdb is not None
            and self.gdb.model == "describing-function"
            and not self.steam_governor
        ):
            raise ValueError(
                f"the describing-function GDB model replaces a steam governor 1/(Tg s + 1); a "
                f"{self.type} unit needs model = 'deadzone' or 'backlash'"
            )
        if (
            self.gdb is not None
            and self.gdb.model == "describing-function"
            and self.grc is not None
            and self.grc.on == "governor"
        ):
            raise ValueError(
                "a GRC on the governor output needs the standard governor, not the "
                "describing-function GDB model; put the GRC on the turbine"
            )
        if self.grc is not None and self.grc.on not in self.grc_blocks:
            raise ValueError(
                self.grc_hint
                or (
                    f"a {self.type} unit has no GRC on the {self.grc.on}; set grc.on = "
                    f"{' or '.join(repr(k) for k in self.grc_blocks)}"
                )
            )
        return self

    def blocks(self) -> list[Block]:
        """The chain of first-order blocks ``(label, n1, n0, d1, d0)``, governor input to ΔPm."""
        raise NotImplementedError

    def transfer_function(self) -> tuple[list[float], list[float]]:
        """``G_j(s)`` = ΔPm_j/e_j as (num, den), descending powers (GDB and GRC removed)."""
        num, den = [1.0], [1.0]
        for _, n1, n0, d1, d0 in self.blocks():
            num = _polymul(num, [n1, n0])
            den = _polymul(den, [d1, d0])
        return num, den

    @property
    def static_gain(self) -> float:
        """G_j(0)."""
        g = 1.0
        for _, _, n0, _, d0 in self.blocks():
            g *= n0 / d0
        return g

    def grc_block(self) -> int | None:
        """Index of the block whose output rate the GRC limits (None without GRC)."""
        return None if self.grc is None else self.grc_blocks[self.grc.on]


def _polymul(a: list[float], b: list[float]) -> list[float]:
    out = [0.0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def steam_governor(u: Unit, tg: float) -> Block:
    """The governor block ``1/(Tg s + 1)``, or ``(0.8 − (0.2/π) s)/(Tg s + 1)`` under the
    describing-function GDB model."""
    if u.gdb is not None and u.gdb.model == "describing-function":
        return ("governor", -0.2 / math.pi, 0.8, tg, 1.0)
    return ("governor", 0.0, 1.0, tg, 1.0)
