r"""A lead-lag controller with integral action, as a plugin: one file, one registration line.

.. math:: \Delta P_c(s) = -K \, \frac{T_{lead} s + 1}{s\,(T_{lag} s + 1)}\; ACE(s)

Integral action (the 1/s) returns Δf and ΔPtie to zero; the lead-lag factor shapes the phase
around the crossover. Realised with two states per area, the integral ``x1`` of the ACE and
the lag ``x2`` (``T_lag x2' = ACE − x2``), from the partial fractions
``K (T_lead s + 1)/(s (T_lag s + 1)) = K/s + K (T_lead − T_lag)/(T_lag s + 1)``:

.. math::
    A = \begin{bmatrix} 0 & 0 \\ 0 & -1/T_{lag} \end{bmatrix},\quad
    B = \begin{bmatrix} 1 \\ 1/T_{lag} \end{bmatrix},\quad
    C = \begin{bmatrix} -K & -K (T_{lead} - T_{lag}) \end{bmatrix},\quad D = 0.

A case uses it with ``plugins = ["leadlag.py"]`` and ``[controller] type = "lead-lag"``; it
then simulates, linearises (``lfckit analyze``), tunes and sweeps like a built-in controller:
everything lfckit needs comes from :meth:`state_space` and the class attributes.
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field

from lfckit.control import Controller, register_controller
from lfckit.control.base import Gains, StateSpace
from lfckit.system.spec import System

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]


class LeadLagController(Controller):
    """Integral lead-lag control ``ΔPc = −K (T_lead s + 1)/(s (T_lag s + 1)) ACE``.

    Parameters
    ----------
    k : float or list of float, pu/(pu·s)
        Gain per area.
    t_lead : float or list of float, s
        Lead time constant per area.
    t_lag : float or list of float, s
        Lag time constant per area (> 0).
    """

    type: Literal["lead-lag"] = "lead-lag"
    k: Gains
    t_lead: Gains
    t_lag: list[Positive] | Positive
    per_area: ClassVar[tuple[str, ...]] = ("k", "t_lead", "t_lag")

    def state_space(self, system: System | None, area: int) -> StateSpace:
        """``(A, B, C, D)`` of the module docstring for ``area`` (from 1), sign included."""
        v = self.area_values(system, area)
        k, t1, t2 = v["k"], v["t_lead"], v["t_lag"]
        a = np.array([[0.0, 0.0], [0.0, -1.0 / t2]])
        return a, np.array([1.0, 1.0 / t2]), np.array([-k, -k * (t1 - t2)]), 0.0


register_controller(LeadLagController)
