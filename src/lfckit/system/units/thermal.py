r"""Non-reheat steam unit (the paper's unit): Kundur (1994), §11.1, Fig. 11.13/11.14.

References
----------
P. Kundur, *Power System Stability and Control*, McGraw-Hill, 1994.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from lfckit.system.units.base import Block, PositiveFloat, Unit, steam_governor

__all__ = ["ThermalUnit"]


class ThermalUnit(Unit):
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
    governor_output: ClassVar[int] = 0
    steam_governor: ClassVar[bool] = True

    def blocks(self) -> list[Block]:
        return [steam_governor(self, self.Tg), ("turbine", 0.0, 1.0, self.Tt, 1.0)]
