r"""Devices in an area: linear blocks driven by the area's frequency deviation.

A device (storage, a frequency-responsive load, a converter's fast frequency response) of
area *i* sees the area's Δf_i and injects ΔPd into the area's power balance::

    M_i Δf_i' = ΔPm_i + ΔPd_i − ΔPL_i − D_i Δf_i − ΔPtie_i,     ΔPd_i = Σ_k ΔPd_k
    ΔPd_k(s)  = −G_k(s) Δf_i(s)

Sign: ΔPd > 0 is power delivered *into* the area (like generation). A device that supports
the frequency has G(0) > 0: when Δf falls it delivers power, so G(0) acts like extra load
damping; with primary control only the steady state is
``Δf_ss = −ΔPL / (D + Σ 1/R + Σ_k G_k(0))``.

A device type is a frozen pydantic model that subclasses :class:`Device` (a
``type: Literal["tag"]`` field, its parameters as fields of the strict numeric types of
:mod:`lfckit.config.types` such as ``PositiveReal`` and ``NonNegReal`` (a quoted number or a
boolean is then an error naming the field), :meth:`Device.transfer_function`)
and is registered with :func:`lfckit.system.devices.register_device`; case files
(``[[system.devices]]``), the assembler, linear analysis, scenario changes, sweeps and tuning
then know it. Devices are listed with the system and numbered from 1 within their area in the
order given (the parameter address ``K[1.2]`` is parameter ``K`` of area 1's second device).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, model_validator

from lfckit.config.types import AreaIndex, refuse_text_numbers

if TYPE_CHECKING:
    from lfckit.sim.assemble import Expr, _Builder

__all__ = ["Device", "StateSpace", "tf_state_space"]

#: ``(A (n, n), B (n,), C (n,), D)`` of a SISO block
StateSpace = tuple[np.ndarray, np.ndarray, np.ndarray, float]


def tf_state_space(num: Sequence[float], den: Sequence[float]) -> StateSpace:
    """A controllable-canonical realisation ``(A, B, C, D)`` of a proper ``num/den``.

    Coefficients in descending powers of s; ``den[0] != 0`` and ``len(num) <= len(den)``.

    Raises
    ------
    ValueError
        An improper transfer function or a zero leading denominator coefficient.
    """
    n_ = np.trim_zeros(np.asarray(num, float), "f")
    d_ = np.trim_zeros(np.asarray(den, float), "f")
    if d_.size == 0:
        raise ValueError("the denominator is zero")
    if n_.size > d_.size:
        raise ValueError(
            f"improper transfer function: deg num {n_.size - 1} > deg den {d_.size - 1}"
        )
    n = d_.size - 1
    a0 = d_[0]
    d_ = d_ / a0
    n_ = np.concatenate([np.zeros(d_.size - n_.size), n_]) / a0 if n_.size else np.zeros(d_.size)
    feed = float(n_[0])
    rem = n_[1:] - feed * d_[1:]  # strictly proper part, descending, length n
    a = np.zeros((n, n))
    if n:
        a[0, :] = -d_[1:]
        a[1:, :-1] = np.eye(n - 1)
    b = np.zeros(n)
    if n:
        b[0] = 1.0
    return a, b, rem.copy(), feed


class Device(BaseModel):
    """Base class of every device type (see the module docstring).

    Parameters
    ----------
    area : int
        The area (from 1) whose Δf drives the device and whose power balance it feeds.
    name : str, optional
        Label.
    """

    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True
    )
    type: str
    area: AreaIndex
    name: str | None = None

    @model_validator(mode="before")
    @classmethod
    def _strict_numbers(cls, data: object) -> object:
        # a subclass's plain float/int fields refuse strings and booleans too
        return refuse_text_numbers(cls, data)

    def transfer_function(self) -> tuple[list[float], list[float]]:
        """``G(s)`` (num, den), descending powers of s: ``ΔPd(s) = −G(s) Δf(s)``, pu/Hz."""
        raise NotImplementedError(f"device type {self.type!r} defines no transfer function")

    def state_space(self) -> StateSpace:
        """``(A, B, C, D)`` from Δf to ΔPd, the sign included: ``C (sI − A)⁻¹ B + D = −G(s)``.

        Default: the controllable canonical form of :meth:`transfer_function`, negated.
        """
        a, b, c, d = tf_state_space(*self.transfer_function())
        return a, b, -c, -d

    @property
    def static_gain(self) -> float:
        """``G(0)``, pu/Hz: the damping the device adds in steady state."""
        num, den = self.transfer_function()
        return float(num[-1]) / float(den[-1])

    def structure_key(self) -> tuple:
        """Members whose device keys are equal share one compiled batch (same states)."""
        return (type(self).__name__, self.state_space()[0].shape[0])

    @classmethod
    def build(cls, bld: _Builder, members: Sequence[Device], df: Expr, tag: str) -> Expr:
        """Add one device of every batch member to the assembly; return its ΔPd.

        Parameters
        ----------
        bld : lfckit.sim.assemble._Builder
            The batch builder (``state``, ``channel``, ``ss_block``).
        members : sequence of Device, length M
            The device of each member, all with the same :meth:`structure_key`.
        df : Expr
            The area's Δf (coefficients of shape ``(M,)``).
        tag : str
            Name prefix of the states, ``dev<area>.<k>``.

        Default: the batched :meth:`state_space` as one block.
        """
        blocks: list[Any] = [m.state_space() for m in members]
        n = np.asarray(blocks[0][0]).shape[0]
        a, b, c, d = (
            np.stack([np.asarray(blk[q], float).reshape(s) for blk in blocks])
            for q, s in enumerate(((n, n), (n,), (n,), ()))
        )
        return bld.ss_block(tag, a, b, c, d, df)
