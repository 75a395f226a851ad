"""Sweep columns: controller and area parameters, and unit parameters of multi-unit areas."""

from __future__ import annotations

import pytest

import lfckit
from lfckit.config.sweep import apply_parameters
from lfckit.errors import ConfigError
from lfckit.sim import Scenario
from lfckit.sim.scenario import ParameterChange
from lfckit.sim.simulate import apply_changes


def test_unit_columns_equal_scenario_changes():
    case = lfckit.load_case("thermal-hydro-gas-renewables")
    out = apply_parameters(case, {"Tw1.2": 1.5, "R2": 2.0, "ki1": 0.3})
    ref = apply_changes(
        case.system,
        Scenario(
            changes=[
                ParameterChange(param="Tw", area=1, unit=2, set=1.5),
                ParameterChange(param="R", area=2, set=2.0),
            ]
        ),
    )
    assert out.system == ref
    assert [u.R for u in out.system.areas[1].units] == [2.0, 2.0, 2.0]
    assert out.system.areas[0].units[1].Tw == 1.5 and out.system.areas[1].units[1].Tw == 1.0
    assert out.controller.ki == [0.3, 0.25]


def test_area_columns_unchanged_on_one_unit_areas():
    case = lfckit.load_case("paper-case2-pid")
    out = apply_parameters(case, {"Tg2": 0.1, "kp1": 1.0})
    assert out.system.areas[1].Tg == 0.1 and out.controller.kp[0] == 1.0


@pytest.mark.parametrize(
    ("cols", "match"),
    [
        ({"Tw1.1": 1.5}, r"Tw1.1.*unit 1 of area 1 \(reheat\) has no parameter 'Tw'"),
        ({"Tw1.9": 1.5}, r"area 1 has 3 unit\(s\), got unit = 9"),
        ({"Tw1.2": -1.0}, r"Tw1.2"),
        ({"ki1.2": 0.3}, r"controller parameter, per area only"),
        ({"D1.1": 0.02}, r"D is not a unit parameter"),
        ({"Tw3": 1.0}, r"refers to area 3"),
    ],
)
def test_bad_unit_columns(cols, match):
    case = lfckit.load_case("thermal-hydro-gas-renewables")
    with pytest.raises(ConfigError, match=match):
        apply_parameters(case, cols)


def test_names_ending_in_digits_and_vector_components():
    case = lfckit.load_case("paper-tune-cdm-opt")
    out = apply_parameters(case, {"kb0[2]": 30.0, "gamma[3]": 12.0, "tau": 0.9})
    assert out.controller.kb0 == [case.controller.kb0[0], 30.0]
    assert out.controller.gamma[2] == 12.0 and out.controller.tau == 0.9
    assert out.controller.gamma[:2] == case.controller.gamma[:2]
    with pytest.raises(ConfigError, match=r"column 'kb02'.*write kb0\[2\]"):
        apply_parameters(case, {"kb02": 30.0})
    with pytest.raises(ConfigError, match=r"columns 'gamma3' and 'gamma\[3\]' set the same"):
        apply_parameters(case, {"gamma3": 1.0, "gamma[3]": 2.0})


def test_a_column_without_area_sets_every_area():
    case = lfckit.load_case("paper-case2-pid")
    out = apply_parameters(case, {"kd": 0.5, "Tg": 0.1})
    assert out.controller.kd == 0.5  # one value for every area
    assert [a.Tg for a in out.system.areas] == [0.1, 0.1]
