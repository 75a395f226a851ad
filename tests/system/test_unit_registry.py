"""Unit and device registries: tags, duplicates, parameters derived from the models, and a new
unit type that is one class plus one registration line."""

from __future__ import annotations

from dataclasses import replace
from typing import ClassVar, Literal

import numpy as np
import pytest

import lfckit
from lfckit.config.case import case_from_dict
from lfckit.errors import ConfigError
from lfckit.sim.scenario import ParameterChange, Scenario
from lfckit.sim.simulate import apply_changes
from lfckit.system.devices import Device, device_params, register_device
from lfckit.system.devices import registry as device_registry
from lfckit.system.units import (
    Unit,
    register_unit,
    unit_class,
    unit_params,
    unit_tags,
)
from lfckit.system.units import registry as unit_registry
from lfckit.system.units.base import Block, PositiveFloat

#: the parameters lfckit listed by hand before they were derived from the models
HAND_LIST = ("R", "Tg", "Tt", "Kr", "Tr", "Rt", "Tw", "X", "Y", "b", "c", "T_F", "T_CR", "T_CD")


@pytest.fixture
def restore_registries():
    """Undo the registrations a test makes (the registries are process-wide)."""
    units = dict(unit_registry._UNITS._classes)
    devices = dict(device_registry._DEVICES._classes)
    yield
    unit_registry._UNITS._classes.clear()
    unit_registry._UNITS._classes.update(units)
    device_registry._DEVICES._classes.clear()
    device_registry._DEVICES._classes.update(devices)


class LagUnit(Unit):
    """A test unit: ΔPm = e/(T_lag s + 1)."""

    type: Literal["lag"] = "lag"
    T_lag: PositiveFloat
    grc_blocks: ClassVar[dict[str, int]] = {"turbine": 0}

    def blocks(self) -> list[Block]:
        return [("lag", 0.0, 1.0, self.T_lag, 1.0)]


def test_built_in_tags_and_parameters():
    assert unit_tags()[:4] == ("thermal", "reheat", "hydro", "gas")
    assert set(unit_params()) == set(HAND_LIST)
    assert unit_class("hydro").__name__ == "HydroUnit"
    with pytest.raises(ConfigError, match="unknown unit type 'nuclear'; valid types: thermal, reh"):
        unit_class("nuclear")


def test_unknown_and_missing_unit_tags_in_a_case_name_the_entry():
    area = {"D": 0.015, "M": 0.17, "B": 0.35}
    good = {"type": "thermal", "R": 3.0, "Tg": 0.08, "Tt": 0.4}
    for unit, match in (
        ({"type": "nuclear", "R": 3.0}, "unknown unit type 'nuclear'; valid types: thermal"),
        ({"R": 3.0}, "missing 'type'; valid unit types: thermal"),
    ):
        with pytest.raises(ConfigError, match=match) as exc:
            case_from_dict({"system": {"areas": [{**area, "units": [good, unit]}]}})
        assert exc.value.field == "system.areas[1].units[2]"
    with pytest.raises(ConfigError) as exc:
        case_from_dict({"system": {"areas": [{**area, "units": [{**good, "Tt": -1.0}]}]}})
    assert exc.value.field == "system.areas[1].units[1].Tt"


def test_duplicates_are_refused_naming_both(restore_registries):
    class Other(LagUnit):
        type: Literal["thermal"] = "thermal"

    with pytest.raises(ValueError, match=r"already registered by lfckit\.system\.units\.thermal"):
        register_unit(Other)
    register_unit(LagUnit)
    register_unit(LagUnit)  # the same class again is fine
    with pytest.raises(TypeError, match="needs a Unit subclass"):
        register_unit(int)  # type: ignore[arg-type]


def test_a_new_unit_type_is_one_class_and_one_line(restore_registries):
    register_unit(LagUnit)
    assert "T_lag" in unit_params()
    area = {"D": 0.02, "M": 0.2, "units": [{"type": "lag", "R": 2.0, "T_lag": 0.5}]}
    case = case_from_dict(
        {
            "system": {"areas": [area]},
            "scenario": {
                "t_end": 60.0,
                "dt": 0.01,
                "loads": [{"type": "step", "area": 1, "size": 0.01}],
            },
        }
    )
    res = lfckit.simulate(case, store=False)
    # primary control only: Δf_ss = −ΔPL/(D + 1/R)
    want = -0.01 / (0.02 + 1 / 2.0)
    assert res.final[0, res.signal_names.index("df1")] == pytest.approx(want, rel=1e-9)
    changed = apply_changes(
        case.system, Scenario(changes=[ParameterChange(param="T_lag", set=1.5)])
    )
    assert changed.areas[0].units[0].T_lag == 1.5
    slow = lfckit.simulate(replace(case, system=changed), store=False)
    assert slow.J()["IAE"] > res.J()["IAE"]  # a slower unit lets Δf dip longer


def test_devices_cannot_reuse_unit_or_area_parameter_names(restore_registries):
    class Droop(Device):
        type: Literal["droop-device"] = "droop-device"
        R: PositiveFloat

        def transfer_function(self):
            return [1.0 / self.R], [1.0]

    with pytest.raises(ValueError, match=r"parameter name\(s\) R are area or unit parameters"):
        register_device(Droop)

    class Gain(Device):
        type: Literal["gain-device"] = "gain-device"
        Kg: PositiveFloat

        def transfer_function(self):
            return [self.Kg], [1.0]

    register_device(Gain)
    assert "Kg" in device_params()
    a, _, c, d = Gain(area=1, Kg=0.2).state_space()
    assert a.shape == (0, 0) and d == -0.2  # ΔPd = −Kg Δf, a static gain
    assert np.asarray(c).size == 0
