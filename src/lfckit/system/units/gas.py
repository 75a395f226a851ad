r"""Gas-turbine unit: the LFC gas-unit model of Ramakrishna & Bhatti (2008) as used by Parmar,
Majhi & Kothari (2012) and Saikia et al.; it derives from Rowen (1983).

References
----------
K. P. S. Parmar, S. Majhi, D. P. Kothari, "Load frequency control of a realistic power system
with multi-source power generation", *Int. J. Electr. Power Energy Syst.* 42 (2012) 426–433.
K. S. S. Ramakrishna, T. S. Bhatti, "Automatic generation control of single area power system
with multi-source power generation", *Proc. IMechE Part A* 222 (2008) 1–11.
W. I. Rowen, "Simplified mathematical representations of heavy-duty gas turbines", *ASME J.
Eng. Power* 105 (1983) 865–869.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from lfckit.system.units.base import Block, NonNegFloat, PositiveFloat, Unit

__all__ = ["GasUnit"]


class GasUnit(Unit):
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
        As for :class:`~lfckit.system.units.ThermalUnit`.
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
    T_CR: NonNegFloat
    T_CD: PositiveFloat
    grc_blocks: ClassVar[dict[str, int]] = {"governor": 1, "turbine": 3}
    governor_output: ClassVar[int] = 1

    def blocks(self) -> list[Block]:
        return [
            ("speed governor", self.X, 1.0, self.Y, 1.0),
            ("valve positioner", 0.0, 1.0, self.b, self.c),
            ("fuel and combustor", -self.T_CR, 1.0, self.T_F, 1.0),
            ("compressor discharge", 0.0, 1.0, self.T_CD, 1.0),
        ]
