"""Scenario parameter changes: area parameters, and unit parameters of multi-unit areas."""

from __future__ import annotations

import numpy as np
import pytest

from lfckit.control import PIController
from lfckit.errors import ConfigError
from lfckit.sim import LoadStep, Scenario
from lfckit.sim.scenario import ParameterChange
from lfckit.sim.simulate import Member, apply_changes, simulate_members
from lfckit.system import System
from lfckit.system.presets import paper_two_area, thermal_hydro_gas_two_area


def _with_unit(system: System, area: int, unit: int, **kw: float) -> System:
    units = list(system.areas[area - 1].units)
    u = units[unit - 1]
    units[unit - 1] = type(u).model_validate({**u.model_dump(), **kw})
    return system.with_area(area, units=units)


def test_unit_change_equals_the_system_built_with_the_new_value():
    base = thermal_hydro_gas_two_area(nonlinear=True)
    sc = Scenario(
        t_end=20.0,
        dt=0.005,
        loads=[LoadStep(area=1, size=0.01, at=1.0)],
        changes=[ParameterChange(param="Tw", area=1, unit=2, scale=1.5)],
    )
    changed = apply_changes(base, sc)
    hydro = changed.areas[0].units[1]
    assert hydro.Tw == pytest.approx(1.5) and changed.areas[1].units[1].Tw == 1.0
    assert changed.areas[0].units[0] == base.areas[0].units[0]  # the others untouched
    ctrl = PIController(kp=[0.1, 0.1], ki=[0.2, 0.2])
    direct = _with_unit(base, 1, 2, Tw=1.5)
    plain = sc.model_copy(update={"changes": []})
    r1, r2, r0 = simulate_members(
        [Member(base, ctrl, sc), Member(direct, ctrl, plain), Member(base, ctrl, plain)], store=True
    )
    np.testing.assert_array_equal(r1.y, r2.y)
    assert not np.array_equal(r1.y, r0.y)  # and the change did change the response


def test_unit_change_without_unit_hits_every_unit_that_has_the_parameter():
    base = thermal_hydro_gas_two_area()
    sc = Scenario(changes=[ParameterChange(param="Tg", set=0.3)])  # reheat and hydro have Tg
    out = apply_changes(base, sc)
    for a in out.areas:
        assert [getattr(u, "Tg", None) for u in a.units] == [0.3, 0.3, None]
    sc = Scenario(changes=[ParameterChange(param="R", area=2, scale=0.5)])
    out = apply_changes(base, sc)
    assert [u.R for u in out.areas[1].units] == [1.2, 1.2, 1.2]
    assert [u.R for u in out.areas[0].units] == [2.4, 2.4, 2.4]
    assert out.areas[1].B == base.areas[1].B  # B is a controller setting: kept


def test_area_parameter_changes_still_work_on_one_unit_areas():
    base = paper_two_area()
    out = apply_changes(base, Scenario(changes=[ParameterChange(param="Tt", area=2, scale=1.25)]))
    assert out.areas[1].Tt == pytest.approx(base.areas[1].Tt * 1.25)
    out = apply_changes(base, Scenario(changes=[ParameterChange(param="Tg", unit=1, set=0.1)]))
    assert out.areas[0].Tg == out.areas[1].Tg == 0.1


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (
            dict(param="Tw", area=1, unit=1, scale=2.0),
            r"unit 1 of area 1 \(reheat\) has no "
            r"parameter 'Tw'",
        ),
        (dict(param="Kr", area=1, unit=5, scale=2.0), r"area 1 has 3 unit\(s\), got unit = 5"),
        (dict(param="Kr", area=1, set=2.0), r"area 1, unit 1: Kr = 2 is not valid"),
    ],
)
def test_bad_unit_changes_name_the_field(change, match):
    with pytest.raises(ConfigError, match=match) as ei:
        apply_changes(thermal_hydro_gas_two_area(), Scenario(changes=[ParameterChange(**change)]))
    assert ei.value.field.startswith("scenario.changes[1]")


def test_bad_changes_on_one_unit_areas():
    with pytest.raises(ConfigError, match="one \\(implicit\\) unit, got unit = 2"):
        apply_changes(
            paper_two_area(), Scenario(changes=[ParameterChange(param="Tg", unit=2, set=0.1)])
        )
    with pytest.raises(ConfigError, match="area 1 has no parameter 'Tw'"):
        apply_changes(paper_two_area(), Scenario(changes=[ParameterChange(param="Tw", set=1)]))
    with pytest.raises(ValueError, match="parameter of the area, not of a unit"):
        ParameterChange(param="D", unit=1, scale=1.1)
