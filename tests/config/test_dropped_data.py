"""No silently dropped data: input that could never act is an error naming the field.

Before: a load with ``until <= at`` ran as if absent, a load starting at or after ``t_end``
gave J = 0, a case without ``[scenario]`` ran 50 s with no load, ``signals = []`` in
``[tune]`` was replaced by the default, and a bad ``metrics.windows`` entry was blamed on
``metrics.window``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from lfckit.config.case import case_from_dict, load_case
from lfckit.errors import ConfigError
from lfckit.tuning.problem import TuningProblem

BASE = {
    "system": {"preset": "paper-two-area"},
    "controller": {"type": "pi", "kp": 0.3, "ki": 0.5},
    "scenario": {"t_end": 20.0, "loads": [{"type": "step", "area": 1, "size": 0.01}]},
}

SINE = {"type": "sine", "area": 2, "amplitude": 0.01, "frequency": 0.1}
RANDOM = {"type": "random", "area": 2, "low": -0.01, "high": 0.01, "hold": 1.0}
WIND = {"type": "wind", "area": 2, "turbulence": 0.001}
PV = {"type": "pv", "area": 2, "level": 0.02}


def _with(**parts) -> dict:
    data = {k: dict(v) if isinstance(v, dict) else v for k, v in BASE.items()}
    data.update(parts)
    return data


def _load(extra: dict) -> dict:
    return _with(scenario={"t_end": 20.0, "loads": [BASE["scenario"]["loads"][0], extra]})


def _error(data: dict) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        case_from_dict(data, source="case.toml")
    return info.value


@pytest.mark.parametrize("load", [SINE, RANDOM, WIND, PV], ids=lambda d: d["type"])
@pytest.mark.parametrize(("at", "until"), [(5.0, 2.0), (5.0, 5.0)])
def test_until_not_after_at_is_an_error(load, at, until):
    err = _error(_load({**load, "at": at, "until": until}))
    assert err.field == "scenario.loads[2].until"
    assert f"until = {until:g} s is not after at = {at:g} s" in err.reason
    assert "never act" in err.reason


@pytest.mark.parametrize("load", [SINE, RANDOM, WIND, PV], ids=lambda d: d["type"])
def test_until_after_at_is_accepted(load):
    case = case_from_dict(_load({**load, "at": 5.0, "until": 6.0}))
    assert case.scenario.loads[1].until == 6.0


@pytest.mark.parametrize("load", [{"type": "step", "area": 2, "size": 0.01}, SINE, RANDOM, PV])
@pytest.mark.parametrize("at", [20.0, 25.0])
def test_a_load_starting_at_or_after_t_end_is_an_error(load, at):
    err = _error(_load({**load, "at": at}))
    assert err.field == "scenario.loads[2].at"
    assert f"starts at {at:g} s, not before t_end = 20 s" in err.reason


def test_a_load_starting_just_before_t_end_is_accepted():
    case = case_from_dict(_load({"type": "step", "area": 2, "size": 0.01, "at": 19.9}))
    assert case.scenario.loads[1].at == 19.9


def test_a_case_without_scenario_is_an_error(tmp_path: Path):
    path = tmp_path / "case.toml"
    path.write_text('[system]\npreset = "paper-two-area"\n', encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        load_case(path)
    assert info.value.field == "scenario" and info.value.source == str(path)
    assert info.value.reason.startswith("missing [scenario] table")


def test_an_explicit_empty_scenario_is_accepted(tmp_path: Path):
    path = tmp_path / "case.toml"
    path.write_text('[system]\npreset = "paper-two-area"\n[scenario]\n', encoding="utf-8")
    case = load_case(path)
    assert case.scenario.t_end == 50.0 and case.scenario.loads == []


def test_other_errors_are_reported_before_a_missing_scenario():
    err = _error({"system": {"preset": "paper-two-area"}, "controller": {"type": "nope"}})
    assert err.field == "controller.type"


TUNE = {"parameters": ["kp", "ki"], "lower": [0.0, 0.0], "upper": [1.0, 1.0]}


def test_empty_tune_signals_is_an_error():
    case = case_from_dict(_with(tune={**TUNE, "signals": []}), source="case.toml")
    with pytest.raises(ConfigError) as info:
        TuningProblem.from_case(case)
    assert info.value.field == "tune.signals"
    assert info.value.reason.startswith("is empty")


def test_omitted_tune_signals_is_the_default():
    problem = TuningProblem.from_case(case_from_dict(_with(tune=TUNE)))
    assert problem.signals == ("df1", "df2")


@pytest.mark.parametrize(
    ("metrics", "field", "reason"),
    [
        ({"windows": [[0, 5], [0, 30]]}, "metrics.windows[2]", "ends after t_end = 20.0 s"),
        ({"windows": [[0, 5], [6, 3]]}, "metrics.windows[2]", "0 <= t0 < t1, got [6.0, 3.0]"),
        ({"window": [0, 30]}, "metrics.window", "ends after t_end = 20.0 s"),
        ({"window": [4, 2], "windows": [[0, 5]]}, "metrics.window", "0 <= t0 < t1"),
    ],
)
def test_a_bad_window_is_named(metrics, field, reason):
    err = _error(_with(metrics=metrics))
    assert err.field == field
    assert reason in err.reason
