"""PI control ``ΔPc = −(Kp ACE + Ki ∫ACE dt)``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np

from lfckit.control.base import Controller, Gains, StateSpace
from lfckit.control.registry import register_controller

if TYPE_CHECKING:
    from lfckit.sim.assemble import Expr, _Builder
    from lfckit.system.spec import System

__all__ = ["PIController"]


class PIController(Controller):
    """PI control ``ΔPc(s) = −(Kp + Ki/s) ACE(s)``.

    Realised with one state per area, the integral of the ACE:
    ``x' = ACE``, ``ΔPc = −Ki x − Kp ACE`` (``A = [0]``, ``B = [1]``, ``C = [−Ki]``,
    ``D = −Kp``).

    Parameters
    ----------
    kp : float or list of float, pu/pu
        Proportional gain per area.
    ki : float or list of float, pu/(pu·s)
        Integral gain per area.
    """

    type: Literal["pi"] = "pi"
    kp: Gains
    ki: Gains
    per_area: ClassVar[tuple[str, ...]] = ("kp", "ki")

    def state_space(self, system: System | None, area: int) -> StateSpace:
        v = self.area_values(system, area)
        return np.zeros((1, 1)), np.ones(1), np.array([-v["ki"]]), -v["kp"]

    @classmethod
    def build(
        cls,
        bld: _Builder,
        members: Sequence[Controller],
        systems: Sequence[System],
        ace: list[Expr],
    ) -> list[Expr]:
        na = len(ace)
        vals = [c.per_area_values(na) for c in members]
        out = []
        for i in range(na):
            ki = np.asarray([v["ki"][i] for v in vals], dtype=float)
            kp = np.asarray([v["kp"][i] for v in vals], dtype=float)
            idx, xi = bld.state(f"ctrl{i + 1}.int")
            bld.deriv[idx] = ace[i]
            out.append(-(ace[i] * kp + xi * ki))
        return out


register_controller(PIController)
