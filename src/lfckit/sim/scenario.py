"""Scenarios: load disturbances, parameter changes and the simulation horizon.

A load ``ΔPL_i(t)`` (pu) enters area *i*'s power balance with a minus sign (a positive step is
a load increase and makes Δf fall). Several loads on one area add up.

Renewable generation enters as a power injection, i.e. a negative load: :class:`WindPower`
(mean + filtered turbulence + gusts) and :class:`SolarPower` (clear-sky level with cloud
transients) are seeded stochastic profiles, reproducible from ``seed``; a recorded series of
either is a :class:`LoadSeries` with negated values.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal, Self

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    field_validator,
    model_validator,
)

from lfckit.config import limits
from lfckit.config.address import (
    Address,
    check_area,
    controller_param_names,
    split_address,
    system_names,
)
from lfckit.config.errors import FieldError
from lfckit.config.types import (
    AreaIndex,
    Fraction,
    NonNegInt,
    NonNegReal,
    PositiveReal,
    Real,
    reject_text_and_bool,
)
from lfckit.errors import ConfigError
from lfckit.sim.series_csv import read_series_csv

__all__ = [
    "LoadRandom",
    "LoadSeries",
    "LoadSine",
    "LoadSpec",
    "LoadStep",
    "ParameterChange",
    "Scenario",
    "SolarPower",
    "WindPower",
    "load_grid",
    "renewable_profile",
]

_FROZEN = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, validate_default=True)
# the strict numeric types of lfckit.config.types: no string, no boolean
Finite = Real
NonNeg = NonNegReal
Positive = PositiveReal
AreaNo = AreaIndex


class LoadStep(BaseModel):
    """A step ``ΔPL = size`` for ``t ≥ at``.

    Parameters
    ----------
    area : int
        Area number (from 1).
    size : float, pu
        Step size (0.01 is the paper's 1 % step).
    at : float, s
        Step time.
    """

    model_config = _FROZEN
    type: Literal["step"] = "step"
    area: AreaNo
    size: Finite
    at: NonNeg = 0.0


class _Window(BaseModel):
    """A load active for ``at <= t < until``: ``until``, when given, must come after ``at``."""

    @model_validator(mode="after")
    def _check_until(self) -> Self:
        at, until = getattr(self, "at", 0.0), getattr(self, "until", None)
        if until is not None and until <= at:
            raise FieldError(
                "until",
                f"until = {until:g} s is not after at = {at:g} s, so the load would never act; "
                "omit 'until' to keep it on to the end of the run",
            )
        return self


class LoadSine(_Window):
    """A sinusoidal load ``offset + amplitude·sin(2π f (t − at) + phase)`` for at ≤ t < until.

    Parameters
    ----------
    amplitude : float, pu
    frequency : float, Hz
    phase : float, rad
    offset : float, pu
    at, until : float, s
        Active window (``until`` default: the horizon; when given, after ``at``).
    """

    model_config = _FROZEN
    type: Literal["sine"] = "sine"
    area: AreaNo
    amplitude: Finite
    frequency: Positive
    phase: Finite = 0.0
    offset: Finite = 0.0
    at: NonNeg = 0.0
    until: Positive | None = None


class LoadRandom(_Window):
    """Uniformly distributed random load, piecewise constant.

    Every ``hold`` seconds from ``at`` a new value is drawn from U(low, high) with a generator
    seeded by ``seed`` (numpy ``default_rng``), so the profile is reproducible.

    Parameters
    ----------
    low, high : float, pu
    hold : float, s
        Hold time of each value.
    seed : int
    at, until : float, s
        Active window ``[at, until)`` (``until`` default: the horizon; when given, after
        ``at``).
    """

    model_config = _FROZEN
    type: Literal["random"] = "random"
    area: AreaNo
    low: Finite
    high: Finite
    hold: Positive
    seed: NonNegInt = 0
    at: NonNeg = 0.0
    until: Positive | None = None

    @model_validator(mode="after")
    def _check(self) -> Self:
        if not self.low <= self.high:
            raise ValueError(f"low ({self.low}) must not exceed high ({self.high})")
        return self


class LoadSeries(BaseModel):
    """A recorded load series, linearly interpolated (held at its ends).

    Give either ``file`` (a CSV file with a header and two columns: time in s, load in pu;
    relative paths are relative to the case file) or inline ``t`` and ``values``.
    """

    model_config = _FROZEN
    type: Literal["series"] = "series"
    area: AreaNo
    file: str | None = None
    t: list[Finite] | None = None
    values: list[Finite] | None = None
    interpolation: Literal["linear", "previous"] = "linear"

    @model_validator(mode="after")
    def _check(self) -> Self:
        if (self.file is None) == (self.t is None):
            raise ValueError("a series load needs either 'file' or inline 't' and 'values'")
        if self.t is not None:
            if self.values is None or len(self.values) != len(self.t):
                raise ValueError("'t' and 'values' must have the same length")
            if len(self.t) < 1:
                raise ValueError("'t' must not be empty")
            if any(b < a for a, b in zip(self.t, self.t[1:])):
                raise ValueError("'t' must be non-decreasing")
        return self

    def data(
        self, base_dir: Path | None, *, field: str | None = None, source: str | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The (t, value) arrays of the series.

        ``field`` and ``source`` (the load's address and the case file) go into the errors of
        :func:`read_series_csv`.
        """
        if self.t is not None:
            return np.asarray(self.t, float), np.asarray(self.values, float)
        path = Path(self.file)  # type: ignore[arg-type]
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        return read_series_csv(path, field=field, source=source)


class WindPower(_Window):
    r"""Wind-farm power injection (a negative load), seeded and reproducible.

    .. math::
        P_w(t) = \bar P + \sigma\, n(t) + \sum_k A_k\, g\!\left(\frac{t - t_k}{T_g}\right),
        \qquad g(\theta) = \tfrac12\,(1 - \cos 2\pi\theta)\ \text{for } 0 \le \theta \le 1

    for ``at ≤ t < until`` (zero outside), clipped to ``[0, p_max]`` when ``p_max`` is given
    (``mean`` is then an absolute level), and entering the area as ``ΔPL = −P_w``.

    * turbulence ``n(t)``: unit-variance Ornstein–Uhlenbeck noise (white noise through the
      filter ``1/(T s + 1)``, normalised), sampled exactly on a grid of ``sample`` seconds,
      ``n_{k+1} = a n_k + \sqrt{1 − a^2}\, ξ_k``, ``a = e^{−sample/T}``, ξ ~ N(0, 1), n_0 ~
      N(0, 1), and linearly interpolated in between (the turbulence filter of wind models
      such as the Kaimal/first-order approximations in Bevrani 2009, Ch. 10);
    * gusts: arrival times ``t_k`` of a Poisson process of rate ``gust_rate`` (1/s) from
      ``at``, amplitudes ``A_k`` ~ U(0, gust_amplitude), the IEC 61400-style "1 − cos" shape
      of duration ``gust_duration``.

    The random numbers come from ``numpy.random.default_rng(seed)`` on the profile's own
    grid, so the profile does not depend on the simulation step ``dt``.

    Parameters
    ----------
    area : int
    mean : float, pu
        Mean injection (deviation from the schedule; 0 by default).
    turbulence : float, pu
        Standard deviation σ of the turbulence.
    T : float, s
        Turbulence filter time constant.
    gust_rate : float, 1/s
    gust_amplitude : float, pu
    gust_duration : float, s
    sample : float, s
        Grid of the noise samples.
    p_max : float, pu, optional
        Clip the injection to [0, p_max].
    seed : int
    at, until : float, s
        Active window ``[at, until)`` (``until`` default: the horizon; when given, after
        ``at``).
    """

    model_config = _FROZEN
    type: Literal["wind"] = "wind"
    area: AreaNo
    mean: Finite = 0.0
    turbulence: NonNeg = 0.002
    T: Positive = 10.0
    gust_rate: NonNeg = 0.0
    gust_amplitude: NonNeg = 0.0
    gust_duration: Positive = 10.0
    sample: Positive = 0.1
    p_max: Positive | None = None
    seed: NonNegInt = 0
    at: NonNeg = 0.0
    until: Positive | None = None


class SolarPower(_Window):
    r"""Photovoltaic power injection (a negative load) with cloud transients, seeded.

    .. math::
        P_{pv}(t) = P_{cs}\,\Bigl(1 - \min\bigl(1, \sum_k d_k\, c(t - t_k; \tau_k)\bigr)\Bigr)

    for ``at ≤ t < until``, entering the area as ``ΔPL = −(P_pv − P_cs·offset)`` with
    ``offset`` = 0 (the full PV output is the injection) or 1 (only the deviation from the
    clear-sky level: the transients). ``P_cs = level`` is the clear-sky output (constant over
    the short LFC horizon). Clouds arrive as a Poisson process of rate ``cloud_rate`` (1/s);
    cloud *k* has depth ``d_k`` ~ U(depth_min, depth_max) (fraction of P_cs shaded), duration
    ``τ_k`` ~ U(duration_min, duration_max), and a trapezoid shading ``c`` rising linearly
    over ``edge`` seconds (the cloud edge crossing the plant), full for τ_k − 2·edge, and
    falling over ``edge``: the ramp-and-dip events of measured PV series.

    Parameters
    ----------
    area : int
    level : float, pu
        Clear-sky output P_cs.
    cloud_rate : float, 1/s
    depth_min, depth_max : float
        Range of the shaded fraction (0 … 1).
    duration_min, duration_max : float, s
    edge : float, s
        Ramp time at each cloud edge.
    offset : {0, 1}
        1: inject only the deviation from clear sky (no initial step).
    seed : int
    at, until : float, s
        Active window ``[at, until)`` (``until`` default: the horizon; when given, after
        ``at``).
    """

    model_config = _FROZEN
    type: Literal["pv"] = "pv"
    area: AreaNo
    level: NonNeg
    cloud_rate: NonNeg = 0.05
    depth_min: Fraction = 0.3
    depth_max: Fraction = 0.8
    duration_min: Positive = 5.0
    duration_max: Positive = 30.0
    edge: Positive = 2.0
    offset: Annotated[Literal[0, 1], BeforeValidator(reject_text_and_bool)] = 1
    seed: NonNegInt = 0
    at: NonNeg = 0.0
    until: Positive | None = None

    @model_validator(mode="after")
    def _check(self) -> Self:
        if self.depth_min > self.depth_max:
            raise ValueError(
                f"depth_min ({self.depth_min}) must not exceed depth_max ({self.depth_max})"
            )
        if self.duration_min > self.duration_max:
            raise ValueError(
                f"duration_min ({self.duration_min}) must not exceed duration_max "
                f"({self.duration_max})"
            )
        return self


def renewable_profile(spec: WindPower | SolarPower, t: np.ndarray, t_end: float) -> np.ndarray:
    """The injected power ``P(t)`` (pu, ≥ 0 means generation) of a wind or PV profile.

    ``t`` is any array of times; values outside ``[at, until)`` are 0. Reproducible from the
    spec's ``seed`` and independent of how ``t`` is sampled.
    """
    t = np.asarray(t, dtype=float)
    end = spec.until if spec.until is not None else t_end
    span = max(end - spec.at, 0.0)
    rng = np.random.default_rng(spec.seed)
    tau = t - spec.at
    if isinstance(spec, WindPower):
        if span / spec.sample > limits.MAX_PROFILE_SAMPLES:
            raise ConfigError(
                f"sample = {spec.sample:g} s gives more than {limits.MAX_PROFILE_SAMPLES:.0e} "
                f"noise samples over {span:g} s (lfckit.config.limits.MAX_PROFILE_SAMPLES); "
                "use a larger sample time",
                field="scenario.loads.sample",
            )
        if spec.gust_rate * span > limits.MAX_PROFILE_EVENTS:
            raise ConfigError(
                f"gust_rate = {spec.gust_rate:g} /s gives more than "
                f"{limits.MAX_PROFILE_EVENTS:,} gusts over {span:g} s "
                "(lfckit.config.limits.MAX_PROFILE_EVENTS)",
                field="scenario.loads.gust_rate",
            )
        n_s = math.ceil(span / spec.sample) + 2
        a = math.exp(-spec.sample / spec.T)
        xi = rng.standard_normal(n_s)
        noise = np.empty(n_s)
        noise[0] = xi[0]
        for k in range(1, n_s):
            noise[k] = a * noise[k - 1] + math.sqrt(1.0 - a * a) * xi[k]
        p = spec.mean + spec.turbulence * np.interp(tau, np.arange(n_s) * spec.sample, noise)
        n_g = int(rng.poisson(spec.gust_rate * span)) if spec.gust_rate > 0 else 0
        t_g = np.sort(rng.uniform(0.0, span, n_g))
        amp = rng.uniform(0.0, spec.gust_amplitude, n_g)
        for tk, ak in zip(t_g, amp, strict=True):
            th = (tau - tk) / spec.gust_duration
            p = p + np.where((th >= 0) & (th <= 1), 0.5 * ak * (1 - np.cos(2 * np.pi * th)), 0.0)
        if spec.p_max is not None:
            p = np.clip(p, 0.0, spec.p_max)
    else:
        if spec.cloud_rate * span > limits.MAX_PROFILE_EVENTS:
            raise ConfigError(
                f"cloud_rate = {spec.cloud_rate:g} /s gives more than "
                f"{limits.MAX_PROFILE_EVENTS:,} clouds over {span:g} s "
                "(lfckit.config.limits.MAX_PROFILE_EVENTS)",
                field="scenario.loads.cloud_rate",
            )
        n_c = int(rng.poisson(spec.cloud_rate * span)) if spec.cloud_rate > 0 else 0
        t_c = np.sort(rng.uniform(0.0, span, n_c))
        depth = rng.uniform(spec.depth_min, spec.depth_max, n_c)
        dur = rng.uniform(spec.duration_min, spec.duration_max, n_c)
        shade = np.zeros_like(tau)
        for tk, dk, wk in zip(t_c, depth, dur, strict=True):
            e = min(spec.edge, wk / 2)
            x = tau - tk
            c = np.clip(np.minimum(x / e, (wk - x) / e), 0.0, 1.0)
            shade = shade + dk * c
        p = spec.level * (1.0 - np.minimum(1.0, shade)) - spec.level * spec.offset
    return np.where((tau >= 0) & (t < end), p, 0.0)


LoadSpec = Annotated[
    LoadStep | LoadSine | LoadRandom | LoadSeries | WindPower | SolarPower,
    Field(discriminator="type"),
]


class ParameterChange(BaseModel):
    """Change a system parameter for the whole run (Cases 5 and 6 of the paper).

    Parameters
    ----------
    param : str
        A parameter of the area (``D``, ``M``, ``B``, ``delay``; ``R``, ``Tg``, ``Tt`` of its
        implicit unit), of a unit type (``R``, ``Tg``, ``Tt``, ``Kr``, ``Tr``, ``Rt``, ``Tw``,
        ``X``, ``Y``, ``b``, ``c``, ``T_F``, ``T_CR``, ``T_CD`` for the built-in types; units as
        in :mod:`lfckit.system.units`) or of a device type: the names come from the models
        (:func:`lfckit.config.address.system_names`). It may be a full parameter address
        (:mod:`lfckit.config.address`), ``param = "Tw[1.2]"`` (or ``"Tw1.2"``) being
        ``param = "Tw", area = 1, unit = 2``.
    area : int, optional
        Area number; omitted = every area.
    unit : int, optional
        For a unit parameter of an area with several ``units``: the unit, numbered from 1
        in the area's list. Omitted = every unit of the area that has the parameter.
    device : int, optional
        For a device parameter: the device, numbered from 1 among the area's devices.
        Omitted = every device of the area that has the parameter.
    scale : float, optional
        Multiply the parameter.
    set : float, optional
        Replace the parameter.
    """

    model_config = _FROZEN
    param: str
    area: AreaNo | None = None
    unit: AreaNo | None = None
    device: AreaNo | None = None
    scale: Positive | None = None
    set: Positive | None = None

    @model_validator(mode="before")
    @classmethod
    def _address(cls, data: object) -> object:
        if not isinstance(data, dict) or not isinstance(data.get("param"), str):
            return data
        names = system_names()
        text = data["param"]
        if text in names:
            return data
        try:
            name, index = split_address(text, names)
        except ValueError:
            return data  # the field validator names the valid parameters
        if not index:
            return data
        given = [k for k in ("area", "unit", "device") if data.get(k) is not None]
        if given:
            raise ValueError(
                f"param {text!r} already holds the area (and unit); remove {', '.join(given)}"
            )
        out = {**data, "param": name, "area": index[0]}
        if len(index) > 1:
            out["device" if names.get(name) == "device" else "unit"] = index[1]
        return out

    @field_validator("param")
    @classmethod
    def _known(cls, value: str) -> str:
        names = system_names()
        if value not in names:
            raise ValueError(
                f"unknown parameter {value!r}; system parameters are {', '.join(names)}"
                + _controller_hint(value)
            )
        return value

    @model_validator(mode="after")
    def _check(self) -> Self:
        if (self.scale is None) == (self.set is None):
            raise ValueError("a parameter change needs exactly one of 'scale' or 'set'")
        kind = system_names()[self.param]
        if self.unit is not None and kind != "unit":
            raise ValueError(
                f"'{self.param}' is a parameter of the {kind}, not of a unit; remove 'unit'"
            )
        if self.device is not None and kind != "device":
            raise ValueError(
                f"'{self.param}' is a parameter of the {kind}, not of a device; remove 'device'"
            )
        if self.unit is not None and self.device is not None:
            raise ValueError("give 'unit' or 'device', not both")
        return self

    def addresses(self, n_areas: int) -> list[Address]:
        """The parameter addresses this change sets (:mod:`lfckit.config.address`): one, or
        one per area for a unit or device number without an area (that unit of every area)."""
        sub = self.unit if self.unit is not None else self.device
        if self.area is None:
            if sub is None:
                return [Address(self.param, (), "system")]
            return [Address(self.param, (a, sub), "system") for a in range(1, n_areas + 1)]
        index = (self.area,) + (() if sub is None else (sub,))
        return [Address(self.param, index, "system")]


def _controller_hint(name: str) -> str:
    if name in controller_param_names():
        return " (a controller parameter: scenario changes alter the system, not the controller)"
    return ""


class Scenario(BaseModel):
    """Loads, parameter changes and horizon of one simulation.

    Parameters
    ----------
    t_end : float, s
        Horizon.
    dt : float, s
        Fixed integration step (default 2 ms; ``t_end/dt`` must be a whole number).
    loads : list
        Load profiles (step, sine, random, series, wind, pv); a load with a start time ``at``
        must start before ``t_end`` (else it could never act: an error).
    changes : list of ParameterChange
        Parameter changes applied to the system for this scenario.
    """

    model_config = _FROZEN
    t_end: Positive = 50.0
    dt: Positive = 0.002
    loads: list[LoadSpec] = Field(default_factory=list)
    changes: list[ParameterChange] = Field(default_factory=list)

    @model_validator(mode="after")
    def _check(self) -> Self:
        n = self.t_end / self.dt
        if not math.isfinite(n) or n > 1e12:
            raise ValueError(f"t_end/dt = {n:.3g} steps is not a sane horizon; use a larger dt")
        if n < 1 - 1e-6:
            raise FieldError(
                "t_end",
                f"t_end = {self.t_end:g} s is shorter than one step dt = {self.dt:g} s; "
                "use a longer t_end or a smaller dt",
            )
        if abs(n - round(n)) > 1e-6 * max(1.0, n):
            raise ValueError(
                f"t_end ({self.t_end}) must be a whole multiple of dt ({self.dt}); "
                f"t_end/dt = {n:.6g}"
            )
        if self.dt > 0.05:
            raise ValueError(f"dt = {self.dt} s is too large for LFC dynamics; use dt <= 0.05 s")
        for k, ld in enumerate(self.loads):
            at = getattr(ld, "at", None)
            if at is not None and at >= self.t_end:
                raise FieldError(
                    ("loads", k, "at"),
                    f"the load starts at {at:g} s, not before t_end = {self.t_end:g} s, so it "
                    "would never act; move 'at' or lengthen t_end",
                )
        return self

    @property
    def n_steps(self) -> int:
        """Number of integration steps."""
        return round(self.t_end / self.dt)

    @property
    def disturbance_time(self) -> float:
        """Time of the first load event (0 when there is none)."""
        times = [ld.at for ld in self.loads if hasattr(ld, "at")]
        return min(times) if times else 0.0


def load_grid(
    scenario: Scenario, n_areas: int, base_dir: Path | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Sample the loads on the time grid ``t_k = k·dt``.

    Returns
    -------
    w_plus, w_minus : ndarray, shape (n_steps + 1, n_areas), pu
        Right and left limits ``ΔPL(t_k⁺)`` and ``ΔPL(t_k⁻)``; they differ only at jumps, so the
        integrator sees each step edge exactly when it falls on the grid.
    """
    n = scenario.n_steps
    t = np.arange(n + 1) * scenario.dt
    wp = np.zeros((n + 1, n_areas))
    wm = np.zeros((n + 1, n_areas))
    eps = 1e-9 * scenario.dt
    for k, ld in enumerate(scenario.loads):
        check_area(ld.area, n_areas, field=f"scenario.loads[{k + 1}].area")
        col = ld.area - 1
        if isinstance(ld, LoadStep):
            wp[:, col] += np.where(t >= ld.at - eps, ld.size, 0.0)
            wm[:, col] += np.where(t > ld.at + eps, ld.size, 0.0)
        elif isinstance(ld, LoadSine):
            end = ld.until if ld.until is not None else math.inf
            arg = 2 * np.pi * ld.frequency * (t - ld.at) + ld.phase
            val = ld.offset + ld.amplitude * np.sin(arg)
            wp[:, col] += np.where((t >= ld.at - eps) & (t < end - eps), val, 0.0)
            wm[:, col] += np.where((t > ld.at + eps) & (t <= end + eps), val, 0.0)
        elif isinstance(ld, LoadRandom):
            if ld.hold < scenario.dt * (1 - 1e-9):
                raise ConfigError(
                    f"hold = {ld.hold:g} s is shorter than the time step dt = {scenario.dt:g} s; "
                    "the load would change between grid points unseen",
                    field=f"scenario.loads[{k + 1}].hold",
                )
            end = ld.until if ld.until is not None else scenario.t_end + ld.hold
            n_hold = max(1, math.ceil((end - ld.at) / ld.hold - 1e-9))
            vals = np.random.default_rng(ld.seed).uniform(ld.low, ld.high, n_hold)
            for side, arr in ((+1, wp), (-1, wm)):
                tt = t + side * eps
                idx = np.floor((tt - ld.at) / ld.hold).astype(np.int64)
                on = (tt >= ld.at) & (tt < end) & (idx >= 0) & (idx < n_hold)
                arr[:, col] += np.where(on, vals[np.clip(idx, 0, n_hold - 1)], 0.0)
        elif isinstance(ld, (WindPower, SolarPower)):
            # continuous inside [at, until); the jumps at the window ends are sampled from
            # their sides, as for a step
            wp[:, col] -= renewable_profile(ld, t + eps, scenario.t_end)
            wm[:, col] -= renewable_profile(ld, t - eps, scenario.t_end)
        elif isinstance(ld, LoadSeries):
            ts, vs = ld.data(base_dir, field=f"scenario.loads[{k + 1}].file")
            if ld.interpolation == "linear":
                val = np.interp(t, ts, vs)
                wp[:, col] += val
                wm[:, col] += val
            else:
                ip = np.searchsorted(ts, t + eps, side="right") - 1
                im = np.searchsorted(ts, t - eps, side="right") - 1
                wp[:, col] += np.where(ip >= 0, vs[np.clip(ip, 0, None)], vs[0])
                wm[:, col] += np.where(im >= 0, vs[np.clip(im, 0, None)], vs[0])
    wm[0] = wp[0]
    return wp, wm
