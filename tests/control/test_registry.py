"""The controller registry: tags, duplicates, unknown tags, parsing through the registry."""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
import pytest

import lfckit
from lfckit.config.case import case_from_dict
from lfckit.control import (
    Controller,
    PIDController,
    controller_class,
    controller_tags,
    parse_controller,
    register_controller,
)
from lfckit.control import registry as reg
from lfckit.control.base import Gains
from lfckit.errors import ConfigError

BUILT_IN = ("cdm", "fuzzy-pi-pd", "i", "none", "pi", "pid")


@pytest.fixture
def clean_registry():
    before = dict(reg._REGISTRY)
    yield
    reg._REGISTRY.clear()
    reg._REGISTRY.update(before)


class Gain(Controller):
    """Proportional control ``ΔPc = −k ACE`` (a test type)."""

    type: Literal["test-gain"] = "test-gain"
    k: Gains
    per_area: ClassVar[tuple[str, ...]] = ("k",)

    def state_space(self, system, area):
        return np.zeros((0, 0)), np.zeros(0), np.zeros(0), -self.area_values(system, area)["k"]


def test_built_in_tags():
    assert set(BUILT_IN) <= set(controller_tags())
    assert controller_class("pid") is PIDController


@pytest.mark.parametrize("tag", ["PID", "no-such-type", ""])
def test_unknown_tag_lists_the_valid_ones(tag):
    with pytest.raises(ConfigError) as exc:
        controller_class(tag)
    msg = str(exc.value)
    assert f"unknown controller type {tag!r}" in msg and exc.value.field == "controller.type"
    assert "valid types: " + ", ".join(sorted(controller_tags())) in msg


def test_parse_controller_errors_name_the_field():
    with pytest.raises(ConfigError) as exc:
        parse_controller({"type": "pdi", "kp": 1.0}, source="case.toml")
    assert exc.value.field == "controller.type" and exc.value.source == "case.toml"
    assert "valid types: " + ", ".join(sorted(controller_tags())) in str(exc.value)
    with pytest.raises(ConfigError, match="missing required key") as exc:
        parse_controller({"kp": 1.0})
    assert exc.value.field == "controller.type"
    with pytest.raises(ConfigError) as exc:
        parse_controller({"type": "pid", "kp": 1.0, "ki": "x", "kd": 1.0})
    assert exc.value.field == "controller.ki"
    with pytest.raises(ConfigError, match="unknown key") as exc:
        parse_controller({"type": "pid", "kp": 1.0, "ki": 1.0, "kd": 1.0, "kdd": 2.0})
    assert exc.value.field == "controller.kdd"
    with pytest.raises(ConfigError, match="expected a table"):
        parse_controller(3.0)
    pid = PIDController(kp=1.0, ki=1.0, kd=1.0)
    assert parse_controller(pid) is pid
    assert parse_controller({"type": "pid", "kp": 1.0, "ki": 1.0, "kd": 1.0}) == pid


def test_case_file_with_an_unknown_type_lists_the_valid_ones():
    with pytest.raises(ConfigError) as exc:
        case_from_dict(
            {"system": {"preset": "paper-two-area"}, "controller": {"type": "lqr"}},
            source="c.toml",
        )
    assert exc.value.field == "controller.type"
    msg = str(exc.value)
    assert "unknown controller type 'lqr'; valid types: " in msg
    listed = msg.split("valid types: ")[1].split(" (got")[0].split(", ")
    assert {"cdm", "fuzzy-pi-pd", "i", "none", "pi", "pid"} <= set(listed)
    assert listed == sorted(listed)


def test_duplicate_tag_is_refused_naming_both(clean_registry):
    class OtherPID(Controller):
        type: Literal["pid"] = "pid"

    with pytest.raises(ValueError, match="already registered") as exc:
        register_controller(OtherPID)
    msg = str(exc.value)
    assert "lfckit.control.pid.PIDController" in msg and "OtherPID" in msg
    assert controller_class("pid") is PIDController
    assert register_controller(PIDController) is PIDController  # the same class again: no-op


def test_registration_needs_a_tagged_controller(clean_registry):
    class NoTag(Controller):
        pass

    with pytest.raises(TypeError, match="Literal"):
        register_controller(NoTag)
    with pytest.raises(TypeError, match="Controller subclass"):
        register_controller(dict)  # type: ignore[arg-type]


def test_a_registered_type_works_in_a_case_with_no_other_change(clean_registry):
    register_controller(Gain)
    assert "test-gain" in controller_tags()
    case = case_from_dict(
        {
            "system": {"preset": "paper-two-area", "grc": None, "gdb": "none"},
            "controller": {"type": "test-gain", "k": [0.5, 0.25]},
            "scenario": {
                "t_end": 2.0,
                "dt": 0.01,
                "loads": [{"type": "step", "area": 1, "size": 0.01}],
            },
        }
    )
    assert isinstance(case.controller, Gain)
    with pytest.raises(ConfigError) as exc:
        case_from_dict(
            {"system": {"preset": "paper-two-area"}, "controller": {"type": "test-gain", "k": "x"}}
        )
    assert exc.value.field == "controller.k"
    r = lfckit.simulate(case)
    u = r.to_pandas()
    # a static gain: ΔPc = −k ACE at every step
    np.testing.assert_allclose(u["u1"], -0.5 * u["ace1"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(u["u2"], -0.25 * u["ace2"], rtol=1e-12, atol=1e-15)
