r"""The controller protocol: what every controller type tells the rest of lfckit.

A controller acts on the area control error ``ACE_i = B_i Δf_i + ΔPtie_i`` of its own area
and produces the control signal ``ΔPc_i`` (pu) that enters the governor; the sign convention is
negative feedback, ``ΔPc_i(s) = −C_i(s) ACE_i(s)``, and the realisation returned by
:meth:`Controller.state_space` includes that sign.

A controller type is a frozen pydantic model that subclasses :class:`Controller`, has a
``type: Literal["tag"]`` field and is registered with
:func:`lfckit.control.register_controller`. The assembler, the linear analysis, tuning and
case parsing use only the methods and class attributes below, never the concrete class:

========================  ==================================================================
``per_area``              fields with one value per area (a list, or a scalar broadcast);
                          tunable per area or shared
``shared``                scalar fields tunable as one value for all areas (CDM: ``tau``)
``vectors``               shared vector fields and their default length (CDM: ``gamma``: 5)
``linear``                False when the controller has no state space (fuzzy)
``state_space``           per area, ``(A, B, C, D)`` from ACE to ΔPc, sign included
``build``                 the batched assembly hook (default: the state space as a block)
``for_simulation``        what the simulator runs (CDM: design (τ, γ, K_B0) into Ac, Bc)
``check_realisable``      DesignError when the realisation cannot exist
``check_tunable``         ValueError when this instance cannot be tuned
``hf_gain``               high-frequency gain ``max_i |C_i(j∞)|``
``structure_key``         members with equal keys share one compiled batch
``transfer_function``     per area, ``(num, den)`` of ACE → ΔPc (default: from the state space)
``kernel_args``           the fuzzy kernel's rule table and operator flags (default: none)
========================  ==================================================================

Per-area parameters are lists, area 1 first; a scalar is broadcast to every area.

Numeric fields use the strict types of :mod:`lfckit.config.types` (``Real``,
``PositiveReal``, ``NonNegReal``, ``Int``, …; :data:`Gains` for a per-area value), so a
string or a boolean in a case file is an error naming the field, not a silently converted
number; a plugin's controller type should use them too.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Annotated, Any, ClassVar

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, model_validator

from lfckit.config.types import Real, refuse_text_numbers, reject_text_and_bool

if TYPE_CHECKING:
    from lfckit.sim.assemble import Expr, _Builder
    from lfckit.system.spec import System

__all__ = ["Controller", "FiniteFloat", "Gains", "StateSpace", "per_area_list"]

#: a finite number, no string or boolean (:data:`lfckit.config.types.Real`)
FiniteFloat = Real
#: a per-area parameter: one value per area, or a scalar for every area (a string or a
#: boolean is refused at the field itself, not reported as "not a valid list")
Gains = Annotated[list[FiniteFloat] | FiniteFloat, BeforeValidator(reject_text_and_bool)]
#: ``(A (n, n), B (n,), C (n,), D)`` of a SISO block
StateSpace = tuple[np.ndarray, np.ndarray, np.ndarray, float]


def per_area_list(value: float | list[float] | None, n: int, name: str) -> list[float] | None:
    """A per-area value as a list of ``n`` floats (a scalar is broadcast); ``None`` stays.

    Raises
    ------
    ValueError
        A list whose length is not ``n``.
    """
    if value is None:
        return None
    if isinstance(value, (int, float)):
        return [float(value)] * n
    if len(value) != n:
        raise ValueError(f"'{name}' has {len(value)} value(s) but the system has {n} area(s)")
    return [float(v) for v in value]


class Controller(BaseModel):
    """Base class of every controller spec (see the module docstring for the protocol).

    Parameters
    ----------
    u_min, u_max : float or list of float, optional, pu
        Limits of the control signal ΔPc per area (a saturation after the controller).
    """

    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True
    )

    type: str
    u_min: Gains | None = None
    u_max: Gains | None = None

    @model_validator(mode="before")
    @classmethod
    def _strict_numbers(cls, data: object) -> object:
        # a subclass's plain float/int fields refuse strings and booleans too
        return refuse_text_numbers(cls, data)

    #: per-area fields (a list, or a scalar broadcast), tunable per area or shared
    per_area: ClassVar[tuple[str, ...]] = ()
    #: scalar fields tunable as ONE value for all areas
    shared: ClassVar[tuple[str, ...]] = ()
    #: shared vector fields and their default length
    vectors: ClassVar[dict[str, int]] = {}
    #: False for controllers without a state space (no hf gain, no ``state_space``)
    linear: ClassVar[bool] = True
    #: tunable fields that must stay > 0 (tuning bounds are checked against it)
    positive: ClassVar[tuple[str, ...]] = ()

    # ------------------------------------------------------------------ parameters
    def per_area_values(self, n_areas: int) -> dict[str, list[float]]:
        """Each per-area parameter broadcast to a list of length ``n_areas``.

        Optional per-area fields that are unset (``None``, e.g. ``kb0`` of a CDM controller
        given as Ac, Bc) are left out.
        """
        out: dict[str, list[float]] = {}
        for name in self.per_area:
            value = per_area_list(getattr(self, name), n_areas, name)
            if value is not None:
                out[name] = value
        return out

    def limits(self, n_areas: int) -> tuple[list[float], list[float]] | None:
        """Output limits per area, or ``None`` when the output is not limited."""
        if self.u_min is None and self.u_max is None:
            return None
        lo = per_area_list(self.u_min, n_areas, "u_min") or [-float("inf")] * n_areas
        hi = per_area_list(self.u_max, n_areas, "u_max") or [float("inf")] * n_areas
        for i, (a, b) in enumerate(zip(lo, hi, strict=True)):
            if not a < b:
                raise ValueError(f"area {i + 1}: u_min ({a}) must be below u_max ({b})")
        return lo, hi

    def check_areas(self, n_areas: int) -> None:
        """Raise ``ValueError`` when a per-area list does not match the number of areas."""
        self.per_area_values(n_areas)
        self.limits(n_areas)

    def vector_length(self, name: str) -> int:
        """Length of the shared vector field ``name`` (its default length when unset)."""
        value = getattr(self, name)
        return len(value) if value is not None else self.vectors[name]

    def area_values(self, system: System | None, area: int) -> dict[str, float]:
        """The per-area parameters of ``area`` (from 1); areas counted from ``system``.

        Without a system the number of areas is the length of the per-area lists.
        """
        n = system.n_areas if system is not None else self.n_areas_given()
        return {k: v[area - 1] for k, v in self.per_area_values(n).items()}

    def n_areas_given(self) -> int:
        """Number of areas the per-area lists imply (1 when every one is a scalar)."""
        for name in self.per_area:
            v = getattr(self, name)
            if isinstance(v, list):
                return len(v)
        return 1

    # ------------------------------------------------------------------ checks
    def check_tunable(self) -> None:
        """Raise ``ValueError`` (with the reason) when this instance cannot be tuned."""
        if not (self.per_area or self.shared or self.vectors):
            raise ValueError(f"controller type {self.type!r} has no tunable parameters")

    def for_simulation(self, system: System) -> Controller:
        """The controller the simulator runs on ``system`` (default: itself).

        Raises
        ------
        DesignError
            A controller designed from the system cannot be designed.
        """
        return self

    def check_realisable(self) -> None:
        """Raise :class:`~lfckit.errors.DesignError` when the realisation cannot exist."""

    # ------------------------------------------------------------------ linear realisation
    def state_space(self, system: System | None, area: int) -> StateSpace:
        """The controller of ``area`` (from 1) as ``(A, B, C, D)`` from ACE to ΔPc.

        ``x' = A x + B ACE``, ``ΔPc = C x + D ACE``: the sign of the negative feedback is
        included, ``C (sI − A)⁻¹ B + D = −C_area(s)``. Shapes ``(n, n)``, ``(n,)``, ``(n,)``
        and a float; ``n = 0`` for a static gain.
        """
        raise NotImplementedError(f"controller type {self.type!r} has no state space")

    def transfer_function(self, system: System | None, area: int) -> tuple[np.ndarray, np.ndarray]:
        """``(num, den)`` of ACE → ΔPc of ``area`` (from 1), descending powers of s.

        Default: from :meth:`state_space`, ``num = det(sI − A + B C) + (D − 1) det(sI − A)``,
        ``den = det(sI − A)``.
        """
        a, b, c, d = self.state_space(system, area)
        a = np.asarray(a, float)
        den = np.poly(a) if a.size else np.ones(1)
        if not a.size:
            return np.array([float(d)]), den
        bc = np.outer(np.asarray(b, float), np.asarray(c, float))
        num = np.poly(a - bc) + (float(d) - 1.0) * den
        return num, den

    def hf_gain(self, system: System | None = None) -> float | None:
        """Largest high-frequency gain ``|C(j∞)| = |D|`` over the areas; ``None`` if nonlinear."""
        if not self.linear:
            return None
        n = system.n_areas if system is not None else self.n_areas_given()
        return max(abs(float(self.state_space(system, i + 1)[3])) for i in range(n))

    # ------------------------------------------------------------------ assembly
    def structure_key(self) -> tuple:
        """Members whose keys are equal share one compiled batch (same states and channels).

        The assembler adds whether the output is limited.
        """
        return (type(self).__name__,)

    def kernel_args(self) -> tuple[np.ndarray, int]:
        """``(rule_table, mode)`` of the fuzzy kernel (default: no fuzzy channel)."""
        return np.zeros((1, 1), dtype=np.int64), 0

    @classmethod
    def build(
        cls,
        bld: _Builder,
        members: Sequence[Controller],
        systems: Sequence[System],
        ace: list[Expr],
    ) -> list[Expr]:
        """Add the controllers of a batch to the assembly; return ΔPc per area.

        Parameters
        ----------
        bld : lfckit.sim.assemble._Builder
            The batch builder (``state``, ``channel``, ``ss_block``).
        members : sequence of Controller, length M
            One controller per batch member, all with the same :meth:`structure_key`.
        systems : sequence of System, length M
        ace : list of Expr
            Per area, the ACE as an expression (coefficients of shape ``(M,)``).

        Default: the batched :meth:`state_space` of each area as one block ``ctrl<i>``.
        """
        out = []
        for i in range(len(ace)):
            blocks = [
                _as_block(c.state_space(s, i + 1)) for c, s in zip(members, systems, strict=True)
            ]
            n = blocks[0][0].shape[0]
            if any(b[0].shape[0] != n for b in blocks):
                from lfckit.errors import DesignError

                raise DesignError(f"area {i + 1}: every member needs a controller of order {n}")
            a, b, c, d = (np.stack([blk[q] for blk in blocks]) for q in range(4))
            out.append(bld.ss_block(f"ctrl{i + 1}", a, b, c, d, ace[i]))
        return out


def _as_block(ss: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    a, b, c, d = ss
    a = np.asarray(a, float)
    n = a.shape[0] if a.ndim == 2 else 0
    return (
        a.reshape(n, n),
        np.asarray(b, float).reshape(n),
        np.asarray(c, float).reshape(n),
        np.asarray(d, float).reshape(()),
    )
