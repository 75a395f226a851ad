"""Case files (TOML): what to simulate, with which controller, on which scenario.

A case file has the tables ``[system]``, ``[controller]``, ``[scenario]``, ``[metrics]`` and,
for tuning, ``[tune]``; a top-level ``plugins = ["file.py", ...]`` names Python files that
register their own controller or device types (:mod:`lfckit.config.plugins`). Unknown keys,
wrong types and non-physical values are errors that name the file, the field and the reason.
Areas and list entries are numbered from 1 in messages.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated, Any, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from lfckit.config.areas import check_area
from lfckit.config.errors import pydantic_error, register_union_tags
from lfckit.config.plugins import load_plugins
from lfckit.config.toml import read_toml
from lfckit.control import ControllerSpec, NoController, parse_controller
from lfckit.errors import ConfigError
from lfckit.sim.scenario import Scenario
from lfckit.system.devices import parse_device
from lfckit.system.presets import PRESETS, get_preset
from lfckit.system.spec import GDB, GRC, Area, System, TieLine

__all__ = ["Case", "MetricsSpec", "case_from_dict", "load_case"]

_FROZEN = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
# controller, unit and device tables are validated by the class their tag names in their
# registry (lfckit.control.registry, lfckit.system.units.registry,
# lfckit.system.devices.registry): their tags never appear in error locations
_TAGS = {
    "step",
    "sine",
    "random",
    "series",
    "wind",
    "pv",
}


class MetricsSpec(BaseModel):
    """How indices are computed.

    Parameters
    ----------
    window : (float, float), s
        Index window [t0, t1] (default: the whole horizon).
    windows : list of (float, float), optional
        Further windows (reported too, e.g. the paper's 0–30 s and 0–50 s).
    settling_band : float
        Absolute band for the settling time (default 1e-5, in the signal's unit).
    """

    model_config = _FROZEN
    window: tuple[float, float] | None = None
    windows: list[tuple[float, float]] = Field(default_factory=list)
    settling_band: Annotated[float, Field(gt=0, allow_inf_nan=False)] = 1e-5

    @model_validator(mode="after")
    def _check(self) -> Self:
        for w in ([self.window] if self.window else []) + list(self.windows):
            if not (math.isfinite(w[0]) and math.isfinite(w[1]) and 0 <= w[0] < w[1]):
                raise ValueError(f"a window must satisfy 0 <= t0 < t1, got {list(w)}")
        return self


class _SystemSection(BaseModel):
    model_config = _FROZEN
    preset: str | None = None
    grc: GRC | float | None = None
    gdb: GDB | Literal["none"] | None = None
    areas: list[dict[str, Any]] | None = None
    tie_lines: list[dict[str, Any]] | None = None
    devices: list[dict[str, Any]] | None = None

    @model_validator(mode="after")
    def _check(self) -> Self:
        if self.preset is None and self.areas is None:
            raise ValueError("give 'preset' or a list of [[system.areas]]")
        if self.preset is not None and (self.areas is not None or self.tie_lines is not None):
            raise ValueError("give either 'preset' or 'areas'/'tie_lines', not both")
        if self.preset is not None and self.preset not in PRESETS:
            raise ValueError(f"unknown preset {self.preset!r}; valid: {', '.join(sorted(PRESETS))}")
        return self

    def build(self) -> System:
        devs = self._devices()
        if self.preset is not None:
            sysm = get_preset(self.preset)
            if self.grc is not None or self.gdb is not None:
                grc = self.grc
                if isinstance(grc, (int, float)):
                    grc = GRC(rate=grc)
                gdb = None if self.gdb == "none" else self.gdb
                areas = []
                for a in sysm.areas:
                    d = a.model_dump()
                    if grc is not None:
                        d["grc"] = grc
                    if self.gdb is not None:
                        d["gdb"] = gdb
                    areas.append(Area.model_validate(d))
                sysm = System(areas=areas, tie_lines=list(sysm.tie_lines))
            if devs:
                try:
                    sysm = System(areas=sysm.areas, tie_lines=sysm.tie_lines, devices=devs)
                except ValidationError as exc:
                    raise pydantic_error(exc, prefix="system") from None
            return sysm
        areas, tls = [], []
        for k, a in enumerate(self.areas or []):
            try:
                areas.append(Area.model_validate(a))
            except ValidationError as exc:
                raise pydantic_error(exc, prefix=f"system.areas[{k + 1}]") from None
        for k, t in enumerate(self.tie_lines or []):
            try:
                tls.append(TieLine.model_validate(t))
            except ValidationError as exc:
                raise pydantic_error(exc, prefix=f"system.tie_lines[{k + 1}]") from None
        try:
            return System(areas=areas, tie_lines=tls, devices=devs)
        except ValidationError as exc:
            raise pydantic_error(exc, prefix="system") from None

    def _devices(self) -> list[Any]:
        """The ``[[system.devices]]`` tables, each validated by its registered type."""
        out = []
        for k, d in enumerate(self.devices or []):
            try:
                out.append(parse_device(d))
            except ValidationError as exc:
                raise pydantic_error(exc, prefix=f"system.devices[{k + 1}]") from None
            except ValueError as exc:  # a missing or unknown type tag
                raise ConfigError(str(exc), field=f"system.devices[{k + 1}].type") from None
        return out


class _CaseModel(BaseModel):
    model_config = _FROZEN
    name: str | None = None
    description: str | None = None
    system: _SystemSection
    plugins: list[str] = Field(default_factory=list)
    controller: ControllerSpec = Field(default_factory=NoController)
    scenario: Scenario = Field(default_factory=Scenario)
    metrics: MetricsSpec = Field(default_factory=MetricsSpec)
    tune: dict[str, Any] | None = None


@dataclass(frozen=True)
class Case:
    """A loaded case: system, controller, scenario, metrics and the raw ``[tune]`` table."""

    system: System
    controller: Any
    scenario: Scenario
    metrics: MetricsSpec
    tune: dict[str, Any] | None = None
    name: str = ""
    source: str | None = None
    base_dir: Path | None = None

    @property
    def windows(self) -> list[tuple[float, float]]:
        """The index windows, primary first."""
        first = self.metrics.window or (0.0, self.scenario.t_end)
        return [tuple(first)] + [tuple(w) for w in self.metrics.windows]  # type: ignore[misc]

    def with_controller(self, controller: Any) -> Case:
        """A copy with another controller."""
        return replace(self, controller=controller)


# pydantic reports errors inside a tagged-union member with its tag in the location
register_union_tags(_TAGS)


def case_from_dict(
    data: dict[str, Any], *, source: str | None = None, base_dir: Path | None = None
) -> Case:
    """Validate a case given as a dict (the parsed TOML).

    The files in ``plugins`` (relative to ``base_dir``) are imported first
    (:mod:`lfckit.config.plugins`), so the types they register are valid in the case.
    """
    load_plugins(data.get("plugins"), base_dir=base_dir, source=source)
    try:
        model = _CaseModel.model_validate(data)
        system = model.system.build()
    except ValidationError as exc:
        raise pydantic_error(exc, source=source) from None
    except ConfigError as exc:
        raise ConfigError(exc.reason, field=exc.field, source=source) from None
    n = system.n_areas
    try:
        model.controller.check_areas(n)
    except ValueError as exc:
        raise ConfigError(str(exc), field="controller", source=source) from None
    for k, ld in enumerate(model.scenario.loads):
        check_area(ld.area, n, field=f"scenario.loads[{k + 1}].area", source=source)
    for k, ch in enumerate(model.scenario.changes):
        if ch.area is not None:
            check_area(ch.area, n, field=f"scenario.changes[{k + 1}].area", source=source)
    for w in ([model.metrics.window] if model.metrics.window else []) + model.metrics.windows:
        if w[1] > model.scenario.t_end + 1e-9:
            raise ConfigError(
                f"window {list(w)} ends after t_end = {model.scenario.t_end} s",
                field="metrics.window",
                source=source,
            )
    return Case(
        system=system,
        controller=model.controller,
        scenario=model.scenario,
        metrics=model.metrics,
        tune=model.tune,
        name=model.name or "",
        source=source,
        base_dir=base_dir,
    )


def load_case(path: str | Path) -> Case:
    """Load and validate a case file.

    Parameters
    ----------
    path : path-like
        A TOML case file, or the name of a built-in example (see ``lfckit examples``).
    """
    p = Path(path)
    if not p.exists() and not p.suffix:
        from lfckit.examples import example_path

        p = example_path(str(path))
    data = read_toml(p)
    return case_from_dict(data, source=str(p), base_dir=p.parent)


def controller_from_dict(data: dict[str, Any], *, source: str | None = None) -> Any:
    """Validate a controller table (:func:`lfckit.control.parse_controller`)."""
    return parse_controller(data, field="controller", source=source)
