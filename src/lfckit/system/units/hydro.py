r"""Hydro unit with a mechanical-hydraulic governor: Kundur (1994), §9.2, Fig. 9.13 and eq. 9.46
(transient droop compensation) and §9.1.1, eq. 9.34 (classic penstock).

References
----------
P. Kundur, *Power System Stability and Control*, McGraw-Hill, 1994.
"""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import model_validator

from lfckit.system.units.base import Block, PositiveFloat, Unit

__all__ = ["HydroUnit"]


class HydroUnit(Unit):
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
        As for :class:`~lfckit.system.units.ThermalUnit`.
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
    governor_output: ClassVar[int] = 1
    grc_hint: ClassVar[str] = (
        "a hydro unit's GRC limits the gate opening (the penstock has a direct "
        "feedthrough, so ΔPm has no state to limit); set grc.on = 'governor'"
    )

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

    def blocks(self) -> list[Block]:
        return [
            ("droop compensation", self.Tr, 1.0, self.Rt / self.R * self.Tr, 1.0),
            ("servomotor", 0.0, 1.0, self.Tg, 1.0),
            ("penstock", -self.Tw, 1.0, 0.5 * self.Tw, 1.0),
        ]
