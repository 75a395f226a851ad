"""Integral control ``ΔPc = −Ki ∫ACE dt``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np

from lfckit.control.base import Controller, Gains, StateSpace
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
        na = len(ace)
        vals = [c.per_area_values(na) for c in members]
        out = []
        for i in range(na):
            ki = np.asarray([v["ki"][i] for v in vals], dtype=float)
            idx, xi = bld.state(f"ctrl{i + 1}.int")
            bld.deriv[idx] = ace[i]
            out.append(-(xi * ki))
        return out


register_controller(IController)
