"""Integral control ``ΔPc = −Ki ∫ACE dt``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np

from lfckit.control.base import Controller, Gains, StateSpace
from lfckit.control.pi import pi_area
from lfckit.control.registry import register_controller

if TYPE_CHECKING:
    from lfckit.sim.assemble import Expr, _Builder
    from lfckit.system.spec import System

__all__ = ["IController"]


class IController(Controller):
    """Integral control ``ΔPc = −Ki ∫ACE dt``, i.e. ``ΔPc(s) = −(Ki/s) ACE(s)``.

    Realised with one state per area, the integral of the ACE:
    ``x' = ACE``, ``ΔPc = −Ki x`` (``A = [0]``, ``B = [1]``, ``C = [−Ki]``, ``D = 0``).

    Parameters
    ----------
    ki : float or list of float, pu/(pu·s)
        Integral gain per area (the paper's Table B.1: 0.3 and 0.2).
    """

    type: Literal["i"] = "i"
    ki: Gains
    per_area: ClassVar[tuple[str, ...]] = ("ki",)

    def state_space(self, system: System | None, area: int) -> StateSpace:
        ki = self.area_values(system, area)["ki"]
        return np.zeros((1, 1)), np.ones(1), np.array([-ki]), 0.0

    @classmethod
    def build(
        cls,
        bld: _Builder,
        members: Sequence[Controller],
        systems: Sequence[System],
        ace: list[Expr],
    ) -> list[Expr]:
        vals = [c.per_area_values(len(ace)) for c in members]
        return [pi_area(bld, vals, ace[i], i, proportional=False) for i in range(len(ace))]


register_controller(IController)
