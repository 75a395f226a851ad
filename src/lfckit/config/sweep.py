"""Parameter sweeps: run many variants of one case as one batch (``lfckit simulate --sweep``)."""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from lfckit.config.case import Case, controller_from_dict, pydantic_error
from lfckit.errors import ConfigError
from lfckit.sim.scenario import AREA_PARAMS, UNIT_PARAMS, ParameterChange, Scenario
from lfckit.sim.simulate import apply_changes

__all__ = ["apply_parameters", "read_sweep", "run_sweep"]

_COL = re.compile(r"^([A-Za-z_]+?)(\d+)(?:\.(\d+))?$")


def apply_parameters(case: Case, values: dict[str, float], *, source: str | None = None) -> Case:
    """A copy of ``case`` with per-area parameters set, e.g. ``{"kp1": 3.9, "Tg2": 0.07}``.

    Controller parameters are the controller's per-area lists (``kp``, ``ki``, ``kd``, ``ke``,
    ``kde``, ``kpi``, ``kpd``, ``kb0`` …); system parameters are ``D, M, R, B, Tg, Tt``, and in
    an area with several units any unit parameter (``Tw1`` = Tw of every unit of area 1 that
    has it, ``Tw1.2`` = of its unit 2; see :class:`lfckit.sim.scenario.ParameterChange`).
    """
    n = case.system.n_areas
    ctrl = case.controller
    cdata = ctrl.model_dump()
    per_area = set(getattr(ctrl, "per_area", ())) | (
        {"kb0"} if cdata.get("kb0") is not None else set()
    )
    system = case.system
    changed_ctrl = False
    for name, value in values.items():
        m = _COL.match(name)
        if not m:
            raise ConfigError(
                f"column {name!r} must be a parameter name followed by an area number, e.g. "
                f"kp1 (a unit parameter may add the unit: Tw1.2)",
                source=source,
            )
        par, area = m.group(1), int(m.group(2))
        unit = int(m.group(3)) if m.group(3) else None
        if not 1 <= area <= n:
            raise ConfigError(
                f"column {name!r} refers to area {area}, but the system has {n}", source=source
            )
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError(
                f"column {name!r}: value {value!r} is not a finite number", source=source
            )
        if unit is not None and par in per_area:
            raise ConfigError(
                f"column {name!r}: {par} is a controller parameter, per area only (no unit number)",
                source=source,
            )
        if unit is not None and par not in UNIT_PARAMS:
            raise ConfigError(
                f"column {name!r}: {par} is not a unit parameter; unit "
                f"parameters are {', '.join(UNIT_PARAMS)}",
                source=source,
            )
        if par in UNIT_PARAMS and (unit is not None or system.areas[area - 1].units is not None):
            try:
                change = ParameterChange(param=par, area=area, unit=unit, set=float(value))
            except ValidationError as exc:
                err = pydantic_error(exc)
                raise ConfigError(f"column {name!r}: {err.reason}", source=source) from None
            try:
                system = apply_changes(system, Scenario(changes=[change]))
            except ConfigError as exc:
                raise ConfigError(f"column {name!r}: {exc.reason}", source=source) from None
            continue
        if par in per_area:
            cur = cdata[par]
            lst = [cur] * n if isinstance(cur, (int, float)) else list(cur)
            lst[area - 1] = float(value)
            cdata[par] = lst
            changed_ctrl = True
        elif par in AREA_PARAMS:
            try:
                system = system.with_area(area, **{par: float(value)})
            except ValidationError as exc:
                err = pydantic_error(exc)
                raise ConfigError(f"column {name!r}: {err.reason}", source=source) from None
        else:
            valid = (
                sorted(per_area)
                + list(AREA_PARAMS)
                + [p for p in UNIT_PARAMS if p not in AREA_PARAMS]
            )
            raise ConfigError(
                f"column {name!r} names no parameter of this case; valid names (with an area "
                f"number): {', '.join(valid)}",
                source=source,
            )
    from dataclasses import replace

    new_ctrl = controller_from_dict(cdata, source=source) if changed_ctrl else ctrl
    return replace(case, system=system, controller=new_ctrl)


def read_sweep(path: str | Path) -> list[dict[str, float]]:
    """Read a sweep CSV (header of parameter names, one row per variant)."""
    p = Path(path)
    if p.is_dir():
        raise ConfigError("is a directory, not a CSV file", source=str(p))
    try:
        with open(p, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise ConfigError("file not found", source=str(p)) from None
    except UnicodeDecodeError:
        raise ConfigError("not UTF-8 text", source=str(p)) from None
    rows = [r for r in rows if any(c.strip() for c in r)]
    if len(rows) < 2:
        raise ConfigError("needs a header row and at least one data row", source=str(p))
    head = [h.strip() for h in rows[0]]
    if len(set(head)) != len(head):
        raise ConfigError("duplicate column names in the header", source=str(p))
    out = []
    for k, r in enumerate(rows[1:], start=2):
        if len(r) != len(head):
            raise ConfigError(
                f"line {k} has {len(r)} values, the header has {len(head)}", source=str(p)
            )
        try:
            vals = [float(c) for c in r]
        except ValueError:
            raise ConfigError(f"line {k}: every value must be a number", source=str(p)) from None
        out.append(dict(zip(head, vals, strict=True)))
    return out


def run_sweep(case: Case, path: str | Path) -> list[dict[str, Any]]:
    """Simulate every row of a sweep CSV as one batch; one ``--json`` object per row."""
    from lfckit.api import simulate_batch

    rows = read_sweep(path)
    cases = [apply_parameters(case, r, source=str(path)) for r in rows]
    results = simulate_batch(cases)
    out = []
    for row, res in zip(rows, results, strict=True):
        d = res.to_dict()
        d["parameters"] = row
        out.append(d)
    return out
