r"""Reheat steam unit: Kundur (1994), §9.1.2 and §11.1; Bevrani (2009), Ch. 2.

References
----------
P. Kundur, *Power System Stability and Control*, McGraw-Hill, 1994.
H. Bevrani, *Robust Power System Frequency Control*, Springer, 2009.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from lfckit.system.units.base import Block, Fraction, PositiveFloat, Unit, steam_governor

__all__ = ["ReheatUnit"]


class ReheatUnit(Unit):
    r"""Reheat steam unit.

    .. math:: G(s) = \frac{1}{T_g s + 1}\cdot\frac{1}{T_t s + 1}\cdot
              \frac{K_r T_r s + 1}{T_r s + 1}

    (governor, HP turbine/steam chest, reheater with HP fraction ``Kr``; Kundur 1994, §9.1.2
    Fig. 9.6 reduced to one reheater; Bevrani 2009, Ch. 2).

    Parameters
    ----------
    alpha, R, grc, gdb
        As for :class:`~lfckit.system.units.ThermalUnit`; the GRC ``on = "turbine"`` limits
        the HP turbine output (before the reheater, the usual placement), ``"governor"`` the
        governor output.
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
    governor_output: ClassVar[int] = 0
    steam_governor: ClassVar[bool] = True

    def blocks(self) -> list[Block]:
        return [
            steam_governor(self, self.Tg),
            ("turbine", 0.0, 1.0, self.Tt, 1.0),
            ("reheater", self.Kr * self.Tr, 1.0, self.Tr, 1.0),
        ]
