"""No secondary control: primary (droop) control only, ``ΔPc = 0``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np

from lfckit.control.base import Controller, StateSpace
from lfckit.control.registry import register_controller

if TYPE_CHECKING:
    from lfckit.sim.assemble import Expr, _Builder
    from lfckit.system.spec import System

__all__ = ["NoController"]


class NoController(Controller):
    """Primary (droop) control only: ``ΔPc = 0``, the transfer function ``C(s) = 0``."""

    type: Literal["none"] = "none"

    def check_tunable(self) -> None:
        raise ValueError("controller type 'none' has no tunable parameters")

    def state_space(self, system: System | None, area: int) -> StateSpace:
        return np.zeros((0, 0)), np.zeros(0), np.zeros(0), 0.0

    @classmethod
    def build(
        cls,
        bld: _Builder,
        members: Sequence[Controller],
        systems: Sequence[System],
        ace: list[Expr],
    ) -> list[Expr]:
        from lfckit.sim.assemble import Expr

        return [Expr() for _ in ace]


register_controller(NoController)
