"""Controller specifications (what the controller is; its realisation lives in the sim stage).

Every controller acts on the area control error ``ACE_i = B_i Δf_i + ΔPtie_i`` of its own area
and produces the control signal ``ΔPc_i`` (pu) that enters the governor. The sign convention is
negative feedback: for the PID family ``ΔPc_i = −(Kp ACE + Ki ∫ACE dt + Kd dACE/dt)``.

Per-area parameters are lists, area 1 first; a scalar is broadcast to every area.
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = [
    "CDMController",
    "ControllerSpec",
    "FuzzyPIPDController",
    "IController",
    "NoController",
    "PIController",
    "PIDController",
]

_FROZEN = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True)

FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
Gains = list[FiniteFloat] | FiniteFloat


def _per_area(value: float | list[float] | None, n: int, name: str) -> list[float] | None:
    if value is None:
        return None
    if isinstance(value, (int, float)):
        return [float(value)] * n
    if len(value) != n:
        raise ValueError(f"'{name}' has {len(value)} value(s) but the system has {n} area(s)")
    return [float(v) for v in value]


class _Base(BaseModel):
    model_config = _FROZEN
    u_min: Gains | None = None
    u_max: Gains | None = None

    #: names of the per-area parameter lists (used by sweeps and tuning)
    per_area: ClassVar[tuple[str, ...]] = ()

    def per_area_values(self, n_areas: int) -> dict[str, list[float]]:
        """Each per-area parameter broadcast to a list of length ``n_areas``."""
        out: dict[str, list[float]] = {}
        for name in self.per_area:
            out[name] = _per_area(getattr(self, name), n_areas, name)  # type: ignore[assignment]
        return out

    def limits(self, n_areas: int) -> tuple[list[float], list[float]] | None:
        """Output limits per area, or ``None`` when the output is not limited."""
        if self.u_min is None and self.u_max is None:
            return None
        lo = _per_area(self.u_min, n_areas, "u_min") or [-float("inf")] * n_areas
        hi = _per_area(self.u_max, n_areas, "u_max") or [float("inf")] * n_areas
        for i, (a, b) in enumerate(zip(lo, hi, strict=True)):
            if not a < b:
                raise ValueError(f"area {i + 1}: u_min ({a}) must be below u_max ({b})")
        return lo, hi

    def check_areas(self, n_areas: int) -> None:
        """Raise ``ValueError`` when a per-area list does not match the number of areas."""
        self.per_area_values(n_areas)
        self.limits(n_areas)


class NoController(_Base):
    """Primary (droop) control only: ``ΔPc = 0``."""

    type: Literal["none"] = "none"


class IController(_Base):
    """Integral control ``ΔPc = −Ki ∫ACE dt``.

    Parameters
    ----------
    ki : float or list of float, pu/(pu·s)
        Integral gain per area (the paper's Table B.1: 0.3 and 0.2).
    """

    type: Literal["i"] = "i"
    ki: Gains
    per_area: ClassVar[tuple[str, ...]] = ("ki",)


class PIController(_Base):
    """PI control ``ΔPc = −(Kp ACE + Ki ∫ACE dt)``."""

    type: Literal["pi"] = "pi"
    kp: Gains
    ki: Gains
    per_area: ClassVar[tuple[str, ...]] = ("kp", "ki")


class PIDController(_Base):
    """PID control with a first-order derivative filter.

    ``ΔPc(s) = −(Kp + Ki/s + Kd n s/(s + n)) ACE(s)``

    Parameters
    ----------
    kp, ki, kd : float or list of float
        Gains per area.
    n : float, rad/s
        Derivative filter coefficient (pole at −n); default 100 as in Simulink's PID block.
    """

    type: Literal["pid"] = "pid"
    kp: Gains
    ki: Gains
    kd: Gains
    n: Annotated[float, Field(gt=0, allow_inf_nan=False)] = 100.0
    per_area: ClassVar[tuple[str, ...]] = ("kp", "ki", "kd")


class CDMController(_Base):
    """Coefficient-diagram-method two-parameter controller with r = 0.

    ``ΔPc(s) = −Bc(s)/Ac(s) · ACE(s)``, realised as a proper state space (no signal is
    differentiated).

    Parameters
    ----------
    ac, bc : list of list of float
        Per area, the coefficients of Ac(s) and Bc(s) in descending powers of s (area 1 of the
        paper's Table 2: ``ac = [0.0014, 2.0318, 0.0]``, ``bc = [6.9261, 12.4314, 20.5126]``).
        Alternatively give ``tau``, ``gamma`` and ``kb0`` to design the controller on the fly.
    tau : float, s
        Equivalent time constant (shared by all areas).
    gamma : list of float
        Stability indices γ1 … γ_{n−1} (shared by all areas).
    kb0 : float or list of float
        Bc(0) per area.
    design : {"paper", "exact"}
        How (τ, γ, K_B0) become Ac, Bc on each area's plant (:func:`lfckit.cdm.area_plant`):
        ``paper`` solves the rows s⁰, s¹, s³, s⁵, s⁶ of Ac·D + Bc·N = P_target (the reading
        that recovers the paper's Table 2; one non-reheat unit per area, 5 γ); ``exact``
        places every coefficient with deg Ac = deg Bc = m, the smallest square structure
        (m = 4 and 7 γ for the paper's plant). See
        :func:`lfckit.sim._cdm_bridge.design_cdm_controller`.
    """

    type: Literal["cdm"] = "cdm"
    ac: list[list[FiniteFloat]] | None = None
    bc: list[list[FiniteFloat]] | None = None
    tau: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = None
    gamma: list[Annotated[float, Field(gt=0, allow_inf_nan=False)]] | None = None
    kb0: Gains | None = None
    design: Literal["paper", "exact"] = "paper"

    @model_validator(mode="after")
    def _check(self) -> Self:
        direct = self.ac is not None or self.bc is not None
        designed = self.tau is not None or self.gamma is not None or self.kb0 is not None
        if direct and designed:
            raise ValueError("give either 'ac' and 'bc', or 'tau', 'gamma' and 'kb0', not both")
        if direct and (self.ac is None or self.bc is None):
            raise ValueError("'ac' and 'bc' must be given together")
        if designed and (self.tau is None or self.gamma is None or self.kb0 is None):
            raise ValueError("'tau', 'gamma' and 'kb0' must be given together")
        if not direct and not designed:
            raise ValueError("a cdm controller needs 'ac' and 'bc', or 'tau', 'gamma' and 'kb0'")
        return self

    def check_areas(self, n_areas: int) -> None:
        super().check_areas(n_areas)
        if self.ac is not None and (len(self.ac) != n_areas or len(self.bc or []) != n_areas):
            raise ValueError(
                f"'ac' and 'bc' need one coefficient list per area ({n_areas}), got "
                f"{len(self.ac)} and {len(self.bc or [])}"
            )
        if self.kb0 is not None:
            _per_area(self.kb0, n_areas, "kb0")


class FuzzyPIPDController(_Base):
    """Fuzzy PI-PD controller of the paper's Appendix A.1.

    ``e = Ke·(−ACE)``, ``ė = Kde·(−dACE/dt)``, each saturated to [−1, 1];
    ``u_f = FLC(e, ė)`` (Mamdani, rule base of Table A.1); ``ΔPc = K_PI ∫u_f dt + K_PD u_f``.

    Parameters
    ----------
    ke, kde, kpi, kpd : float or list of float
        Gains per area (Table A.2).
    derivative : {"ideal", "filtered"}
        ``ideal``: dACE/dt computed exactly from the model (what a Simulink ``du/dt`` block
        approximates); ``filtered``: ``n s/(s + n)`` applied to ACE.
    n : float, rad/s
        Filter coefficient of the filtered derivative.
    n_mf : int
        Number of triangular membership functions per variable (odd).
    rule_table : list of list of int, optional
        Output MF index (0-based) for [e index][ė index]; default the paper's table.
    and_op, implication, aggregation, defuzz : str
        Inference operators (default Mamdani min/min/max/centroid).
    """

    type: Literal["fuzzy-pi-pd"] = "fuzzy-pi-pd"
    ke: Gains
    kde: Gains
    kpi: Gains
    kpd: Gains
    derivative: Literal["ideal", "filtered"] = "ideal"
    n: Annotated[float, Field(gt=0, allow_inf_nan=False)] = 100.0
    n_mf: Annotated[int, Field(ge=3, le=51)] = 7
    rule_table: list[list[int]] | None = None
    and_op: Literal["min", "prod"] = "min"
    implication: Literal["min", "prod"] = "min"
    aggregation: Literal["max", "sum", "bounded-sum"] = "max"
    defuzz: Literal["centroid", "centre-average"] = "centroid"
    per_area: ClassVar[tuple[str, ...]] = ("ke", "kde", "kpi", "kpd")


ControllerSpec = Annotated[
    NoController | IController | PIController | PIDController | CDMController | FuzzyPIPDController,
    Field(discriminator="type"),
]
