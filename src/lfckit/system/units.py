r"""Generating-unit types of a control area: governor and turbine variants as linear blocks.

An area may hold several units ``j`` with participation factors ``alpha_j`` (Σ alpha_j = 1).
The area's secondary control signal ΔPc is split by the factors, each unit has its own droop
``R_j`` (Hz/pu on the area base), its own generation rate constraint (GRC) and governor dead
band (GDB)::

    governor input   e_j   = alpha_j ΔPc − Δf / R_j          (GDB acts here)
    unit output      ΔPm_j = G_j(s) e_j
    area power       ΔPm   = Σ_j ΔPm_j

Every unit is a chain of first-order blocks, so no new kernel code is needed: each block
``(n1 s + n0)/(d1 s + d0)`` becomes one state (see :meth:`_Unit.blocks`). The static gain of
every chain is 1 (the gas unit: 1/c, with c = 1 in the literature), so in steady state with
primary control only a unit picks up ``−Δf/R_j``: its droop share of the load.

Transfer functions (each in its class's docstring) and sources:

* non-reheat thermal (the paper's unit): Kundur (1994), §11.1, Fig. 11.13/11.14;
* reheat thermal: Kundur (1994), §9.1.2 and §11.1; Bevrani (2009), Ch. 2;
* hydro with a mechanical-hydraulic governor: Kundur (1994), §9.2, Fig. 9.13 and eq. 9.46
  (transient droop compensation) and §9.1.1, eq. 9.34 (classic penstock);
* gas turbine: the LFC gas-unit model of Ramakrishna & Bhatti (2008) as used by Parmar,
  Majhi & Kothari (2012) and Saikia et al.; it derives from Rowen (1983).

References
----------
P. Kundur, *Power System Stability and Control*, McGraw-Hill, 1994.
H. Bevrani, *Robust Power System Frequency Control*, Springer, 2009.
K. P. S. Parmar, S. Majhi, D. P. Kothari, "Load frequency control of a realistic power system
with multi-source power generation", *Int. J. Electr. Power Energy Syst.* 42 (2012) 426–433.
K. S. S. Ramakrishna, T. S. Bhatti, "Automatic generation control of single area power system
with multi-source power generation", *Proc. IMechE Part A* 222 (2008) 1–11.
W. I. Rowen, "Simplified mathematical representations of heavy-duty gas turbines", *ASME J.
Eng. Power* 105 (1983) 865–869.
"""

from __future__ import annotations

import math
from typing import Annotated, ClassVar, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = ["GDB", "GRC", "Block", "GasUnit", "HydroUnit", "ReheatUnit", "ThermalUnit", "UnitSpec"]

_FROZEN = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True)
PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Fraction = Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)]
NonNegFloat = Annotated[float, Field(ge=0, allow_inf_nan=False)]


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

    model_config = _FROZEN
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

    model_config = _FROZEN
    model: Literal["deadzone", "backlash", "describing-function"] = "deadzone"
    width: NonNegFloat = 0.0

    @model_validator(mode="after")
    def _check(self) -> Self:
        if self.model in ("deadzone", "backlash") and self.width <= 0:
            raise ValueError(f"width must be > 0 for a {self.model} GDB, got {self.width}")
        return self


#: one first-order block (n1 s + n0)/(d1 s + d0) and its label
Block = tuple[str, float, float, float, float]


class _Unit(BaseModel):
    model_config = _FROZEN
    alpha: Fraction = 1.0
    R: PositiveFloat
    grc: GRC | None = None
    gdb: GDB | None = None
    name: str | None = None

    #: block index whose output rate the GRC limits, for ``grc.on`` = governor / turbine
    grc_blocks: ClassVar[dict[str, int]] = {}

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
            and not isinstance(self, (ThermalUnit, ReheatUnit))
        ):
            raise ValueError(
                f"the describing-function GDB model replaces a steam governor 1/(Tg s + 1); a "
                f"{self.type} unit needs model = 'deadzone' or 'backlash'"  # type: ignore[attr-defined]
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


def _governor(u: _Unit, tg: float) -> Block:
    if u.gdb is not None and u.gdb.model == "describing-function":
        return ("governor", -0.2 / math.pi, 0.8, tg, 1.0)
    return ("governor", 0.0, 1.0, tg, 1.0)


class ThermalUnit(_Unit):
    r"""Non-reheat steam unit (the paper's unit).

    .. math:: G(s) = \frac{1}{T_g s + 1}\cdot\frac{1}{T_t s + 1}

    (governor, turbine; Kundur 1994, §11.1). With the describing-function GDB the governor is
    ``(0.8 − (0.2/π) s)/(Tg s + 1)``.

    Parameters
    ----------
    alpha : float
        Participation factor (share of the area's ΔPc), 0 … 1.
    R : float, Hz/pu
        Droop on the area base.
    Tg, Tt : float, s
        Governor and turbine time constants.
    grc : GRC, optional
        ``on = "turbine"``: dΔPm/dt; ``"governor"``: d(governor output)/dt. pu/s, area base.
    gdb : GDB, optional
        On the governor input.
    """

    type: Literal["thermal"] = "thermal"
    Tg: PositiveFloat
    Tt: PositiveFloat
    grc_blocks: ClassVar[dict[str, int]] = {"governor": 0, "turbine": 1}

    def blocks(self) -> list[Block]:
        return [_governor(self, self.Tg), ("turbine", 0.0, 1.0, self.Tt, 1.0)]


class ReheatUnit(_Unit):
    r"""Reheat steam unit.

    .. math:: G(s) = \frac{1}{T_g s + 1}\cdot\frac{1}{T_t s + 1}\cdot
              \frac{K_r T_r s + 1}{T_r s + 1}

    (governor, HP turbine/steam chest, reheater with HP fraction ``Kr``; Kundur 1994, §9.1.2
    Fig. 9.6 reduced to one reheater; Bevrani 2009, Ch. 2).

    Parameters
    ----------
    alpha, R, grc, gdb
        As for :class:`ThermalUnit`; the GRC ``on = "turbine"`` limits the HP turbine output
        (before the reheater, the usual placement), ``"governor"`` the governor output.
    Tg, Tt : float, s
        Governor and steam-chest (HP turbine) time constants.
    Kr : float
        Fraction of power from the HP stage, 0 … 1.
    Tr : float, s
        Reheater time constant.
    """

    type: Literal["reheat"] = "reheat"
    Tg: PositiveFloat
    Tt: PositiveFloat
    Kr: Fraction
    Tr: PositiveFloat
    grc_blocks: ClassVar[dict[str, int]] = {"governor": 0, "turbine": 1}

    def blocks(self) -> list[Block]:
        return [
            _governor(self, self.Tg),
            ("turbine", 0.0, 1.0, self.Tt, 1.0),
            ("reheater", self.Kr * self.Tr, 1.0, self.Tr, 1.0),
        ]


class HydroUnit(_Unit):
    r"""Hydro unit with a mechanical-hydraulic governor and the classic penstock.

    .. math:: G(s) = \frac{T_r s + 1}{(R_t/R)\,T_r s + 1}\cdot\frac{1}{T_g s + 1}\cdot
              \frac{1 - T_w s}{1 + 0.5\,T_w s}

    (transient droop compensation with reset time ``Tr`` and transient droop ``Rt``, pilot
    valve and servomotor ``Tg``, ideal lossless penstock and turbine with water starting time
    ``Tw``; Kundur 1994, §9.2 Fig. 9.13/eq. 9.46 and §9.1.1 eq. 9.34. Kundur's typical values:
    Tg = 0.2 s, Tr = 5 s, Rt/R = 0.38/0.05 = 7.6, Tw = 1 s). The compensation block comes
    first so that the servomotor state is the gate opening.

    Parameters
    ----------
    alpha, R, gdb
        As for :class:`ThermalUnit`.
    Rt : float, Hz/pu
        Transient droop (same unit as ``R``; ``Rt > R``).
    Tr : float, s
        Reset time of the transient droop.
    Tg : float, s
        Pilot valve and servomotor time constant.
    Tw : float, s
        Water starting time.
    grc : GRC, optional
        Rate limit of the gate opening (servomotor output). The penstock has a direct
        feedthrough, so ΔPm has no state of its own to limit: ``on`` must be ``"governor"``
        (a bare number or a table without ``on`` means that).
    """

    type: Literal["hydro"] = "hydro"
    Rt: PositiveFloat
    Tr: PositiveFloat
    Tg: PositiveFloat
    Tw: PositiveFloat
    grc_blocks: ClassVar[dict[str, int]] = {"governor": 1}

    @model_validator(mode="before")
    @classmethod
    def _grc_gate(cls, data: object) -> object:
        if isinstance(data, dict):
            g = data.get("grc")
            if isinstance(g, (int, float)) and not isinstance(g, bool):
                g = {"rate": g}
            if isinstance(g, dict) and "on" not in g:
                data = {**data, "grc": {**g, "on": "governor"}}
        return data

    @model_validator(mode="after")
    def _check(self) -> Self:
        if self.grc is not None and self.grc.on != "governor":
            raise ValueError(
                "a hydro unit's GRC limits the gate opening (the penstock has a direct "
                "feedthrough, so ΔPm has no state to limit); set grc.on = 'governor'"
            )
        return self

    def blocks(self) -> list[Block]:
        return [
            ("droop compensation", self.Tr, 1.0, self.Rt / self.R * self.Tr, 1.0),
            ("servomotor", 0.0, 1.0, self.Tg, 1.0),
            ("penstock", -self.Tw, 1.0, 0.5 * self.Tw, 1.0),
        ]


class GasUnit(_Unit):
    r"""Gas-turbine unit, the standard LFC model.

    .. math:: G(s) = \frac{X s + 1}{Y s + 1}\cdot\frac{1}{c + b s}\cdot
              \frac{1 - T_{CR} s}{1 + T_F s}\cdot\frac{1}{1 + T_{CD} s}

    (speed governor lead–lag, valve positioner, fuel system and combustor with combustion
    reaction delay ``T_CR`` (first-order Padé of e^{−T_CR s} folded into the fuel lag),
    compressor discharge volume; Ramakrishna & Bhatti 2008, Parmar et al. 2012, from Rowen
    1983. Their values: X = 0.6 s, Y = 1.0 s, b = 0.05 s, c = 1, T_F = 0.23 s,
    T_CR = 0.01 s, T_CD = 0.2 s). Static gain 1/c.

    Parameters
    ----------
    alpha, R, gdb
        As for :class:`ThermalUnit`.
    X, Y : float, s
        Lead and lag time constants of the speed governor.
    b : float, s
        Valve positioner time constant.
    c : float
        Valve positioner gain constant (1 in the literature).
    T_F, T_CR, T_CD : float, s
        Fuel time constant, combustion reaction time delay, compressor discharge time constant.
    grc : GRC, optional
        ``on = "turbine"``: dΔPm/dt (compressor discharge output); ``"governor"``: the rate of
        the valve positioner output.
    """

    type: Literal["gas"] = "gas"
    X: PositiveFloat
    Y: PositiveFloat
    b: PositiveFloat
    c: PositiveFloat = 1.0
    T_F: PositiveFloat
    T_CR: Annotated[float, Field(ge=0, allow_inf_nan=False)]
    T_CD: PositiveFloat
    grc_blocks: ClassVar[dict[str, int]] = {"governor": 1, "turbine": 3}

    def blocks(self) -> list[Block]:
        return [
            ("speed governor", self.X, 1.0, self.Y, 1.0),
            ("valve positioner", 0.0, 1.0, self.b, self.c),
            ("fuel and combustor", -self.T_CR, 1.0, self.T_F, 1.0),
            ("compressor discharge", 0.0, 1.0, self.T_CD, 1.0),
        ]


UnitSpec = Annotated[ThermalUnit | ReheatUnit | HydroUnit | GasUnit, Field(discriminator="type")]

#: block index of each unit type whose output is reported as the unit's governor output
GOVERNOR_OUTPUT = {"thermal": 0, "reheat": 0, "hydro": 1, "gas": 1}
