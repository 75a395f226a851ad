"""No silent coercion: a string or a boolean where a number belongs is an error naming the field.

The table of fields is generated: every numeric field (float or int, alone, in a list, tuple,
dict or union) of every input model lfckit ships (case, system, units, controllers, scenario,
metrics, tune and study tables) is found by introspecting ``model_fields``; each gets a string
and a boolean, which must be refused at that field, and float fields get a TOML integer, which
must be accepted.
"""

from __future__ import annotations

import types
import typing
from pathlib import Path

import pytest
from pydantic import BaseModel, ValidationError

from lfckit.config.case import MetricsSpec, _SystemSection, load_case
from lfckit.config.types import loose_numeric_fields
from lfckit.control.registry import controller_class, controller_tags
from lfckit.errors import ConfigError
from lfckit.sim import scenario as sc
from lfckit.studies.spec import StudySpec
from lfckit.system.devices import Device, device_class, device_tags
from lfckit.system.spec import GDB, GRC, Area, System, TieLine
from lfckit.system.units import unit_class, unit_tags
from lfckit.tuning.spec import TuneScenario, TuneSpec

FIXED: list[type[BaseModel]] = [
    Area,
    TieLine,
    System,
    GRC,
    GDB,
    _SystemSection,
    sc.LoadStep,
    sc.LoadSine,
    sc.LoadRandom,
    sc.LoadSeries,
    sc.WindPower,
    sc.SolarPower,
    sc.ParameterChange,
    sc.Scenario,
    MetricsSpec,
    TuneSpec,
    TuneScenario,
    Device,  # the base of every device type (lfckit ships none yet)
]


def _registered() -> list[type[BaseModel]]:
    """Every controller, unit and device type lfckit itself registers (not test plugins)."""
    out = [controller_class(t) for t in controller_tags()]
    out += [unit_class(t) for t in unit_tags()]
    out += [device_class(t) for t in device_tags()]
    return [c for c in out if c.__module__.startswith("lfckit.")]


def _bare(ann: typing.Any) -> typing.Any:
    while typing.get_origin(ann) is typing.Annotated:
        ann = typing.get_args(ann)[0]
    return ann


def _leaf(ann: typing.Any) -> str | None:
    """'float' or 'int' when ``ann`` is a numeric scalar type, else None."""
    ann = _bare(ann)
    if ann is float:
        return "float"
    if ann is int:
        return "int"
    if typing.get_origin(ann) is typing.Literal and all(
        type(a) is int for a in typing.get_args(ann)
    ):
        return "int"
    return None


def _sample(ann: typing.Any, leaf: typing.Any) -> tuple[typing.Any, set[str]] | None:
    """A value of ``ann``'s shape with ``leaf`` at every numeric position, and the leaf kinds;
    None when ``ann`` holds no number outside nested models."""
    ann = _bare(ann)
    kind = _leaf(ann)
    if kind is not None:
        return leaf, {kind}
    origin, args = typing.get_origin(ann), typing.get_args(ann)
    if origin in (typing.Union, types.UnionType):
        found = [s for a in args if a is not type(None) and (s := _sample(a, leaf)) is not None]
        scalar = [s for s in found if not isinstance(s[0], list | dict)]
        return (scalar or found or [None])[0]
    if origin in (list, tuple):
        items = [a for a in args if a is not Ellipsis] or [typing.Any]
        parts = [_sample(a, leaf) for a in items]
        if any(p is None for p in parts):
            return None
        return [p[0] for p in parts], set().union(*(p[1] for p in parts))
    if origin is dict:
        inner = _sample(args[1], leaf)
        return None if inner is None else ({"Tg": inner[0]}, inner[1])
    return None


def _table() -> list[tuple[type[BaseModel], str, typing.Any, set[str]]]:
    rows = []
    for model in FIXED + _registered():
        for name, info in model.model_fields.items():
            ann = info.annotation
            if info.metadata:
                ann = typing.Annotated[(ann, *info.metadata)]
            shape = _sample(ann, 0)
            if shape is not None:
                rows.append((model, name, ann, shape[1]))
    return rows


TABLE = _table()
IDS = [f"{m.__name__}.{f}" for m, f, _, _ in TABLE]


def test_the_table_covers_the_known_numeric_fields():
    names = set(IDS)
    expected = {
        "Area.Tg",
        "Area.delay",
        "TieLine.between",
        "GRC.rate",
        "_SystemSection.grc",
        "LoadStep.size",
        "LoadStep.area",
        "SolarPower.offset",
        "LoadSeries.t",
        "Scenario.dt",
        "MetricsSpec.windows",
        "MetricsSpec.settling_band",
        "TuneSpec.lower",
        "TuneSpec.window",
        "TuneScenario.scale",
        "PIDController.kp",
        "PIDController.n",
        "PIDController.u_min",
        "CDMController.gamma",
        "CDMController.ac",
        "FuzzyPIPDController.n_mf",
        "FuzzyPIPDController.rule_table",
        "HydroUnit.Tw",
        "GasUnit.T_CR",
        "ReheatUnit.Kr",
        "Device.area",
    }
    assert expected <= names, sorted(expected - names)
    assert len(TABLE) > 100


def _errors_at(model: type[BaseModel], name: str, value: typing.Any) -> list[dict]:
    try:
        model.model_validate({name: value})
    except ValidationError as exc:
        return [e for e in exc.errors() if e["loc"] and e["loc"][0] == name]
    return []


@pytest.mark.parametrize(("model", "name", "ann", "kinds"), TABLE, ids=IDS)
@pytest.mark.parametrize("bad", ["1", "0.5", True, False])
def test_a_string_or_boolean_is_refused_at_the_field(model, name, ann, kinds, bad):
    value, _ = _sample(ann, bad)
    errs = _errors_at(model, name, value)
    assert errs, f"{model.__name__}.{name} = {value!r} was accepted"
    kind = "a boolean" if isinstance(bad, bool) else "a string"
    assert any(
        e["type"] in ("number_type", "integer_type") and e["msg"].endswith(f"not {kind}")
        for e in errs
    ), errs


FLOAT_ROWS = [r for r in TABLE if "float" in r[3]]


@pytest.mark.parametrize(
    ("model", "name", "ann", "kinds"),
    FLOAT_ROWS,
    ids=[f"{m.__name__}.{f}" for m, f, *_ in FLOAT_ROWS],
)
def test_an_integer_is_accepted_for_a_float_field(model, name, ann, kinds):
    value, _ = _sample(ann, 1)
    assert _errors_at(model, name, value) == []


STUDY = {"name": "s", "case": "c.toml", "optimizers": ["ga"], "runs": 1, "seed": 0}
STUDY |= {"pop": 4, "iters": 2}


@pytest.mark.parametrize("key", ["runs", "seed", "pop", "iters"])
@pytest.mark.parametrize("bad", ["3", True])
def test_study_integers_refuse_strings_and_booleans(key, bad):
    StudySpec(**STUDY)  # the base is valid
    with pytest.raises(ConfigError) as info:
        StudySpec(**{**STUDY, key: bad})
    assert info.value.field == f"study.{key}"
    assert "must be a valid integer, not a" in info.value.reason


CASE = """\
[system]
preset = "paper-two-area"
{system}
[controller]
type = "pid"
kp = 0.5
ki = 0.4
kd = 0.1
{controller}
[scenario]
t_end = 10.0
{scenario}
[[scenario.loads]]
type = "step"
area = 1
size = 0.01
{load}
"""

AREA = """\
[system]
[[system.areas]]
D = 0.00833
M = 0.1667
R = 2.4
Tg = 0.08
Tt = 0.3
{area}
[[system.areas]]
D = 0.00833
M = 0.1667
R = 2.4
Tg = 0.08
Tt = 0.3
[[system.tie_lines]]
between = {between}
T = 0.0866
[scenario]
t_end = 10.0
"""


def _case(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "case.toml"
    path.write_text(text, encoding="utf-8")
    return path


# the inputs of the issue, end to end through a case file: (text, field, message)
ISSUE = [
    (CASE.format(system="", controller="", scenario='dt = "0.002"', load=""), "scenario.dt",
     "must be a valid number, not a string (got '0.002')"),
    (CASE.format(system="", controller="", scenario="", load='size = "0.01"').replace(
        "size = 0.01\n", "", 1), "scenario.loads[1].size",
     "must be a valid number, not a string (got '0.01')"),
    (CASE.format(system="", controller="", scenario="", load="").replace("area = 1", "area = true"),
     "scenario.loads[1].area", "must be a valid integer, not a boolean (got True)"),
    (CASE.format(system="", controller="n = true", scenario="", load=""), "controller.n",
     "must be a valid number, not a boolean (got True)"),
    (CASE.format(system="", controller="", scenario="", load="").replace("kp = 0.5", 'kp = "0.5"'),
     "controller.kp", "must be a valid number, not a string (got '0.5')"),
    (CASE.format(system="grc = true", controller="", scenario="", load=""), "system.grc",
     "must be a valid number, not a boolean (got True)"),
    (AREA.format(area="", between='["1", "2"]'), "system.tie_lines[1].between[1]",
     "must be a valid integer, not a string (got '1')"),
    (AREA.format(area="", between="[1, 2]").replace("Tg = 0.08", "Tg = true", 1),
     "system.areas[1].Tg", "must be a valid number, not a boolean (got True)"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "field", "message"), ISSUE)
def test_issue_inputs_are_errors_naming_file_and_field(tmp_path, text, field, message):
    path = _case(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_case(path)
    assert info.value.field == field
    assert str(info.value) == f"{path}: {field}: {message}"


def test_valid_integers_for_floats_still_load(tmp_path):
    text = AREA.format(area="delay = 0", between="[1, 2]").replace("R = 2.4", "R = 3", 1)
    case = load_case(_case(tmp_path, text))
    assert case.system.areas[0].R == 3.0 and isinstance(case.system.areas[0].R, float)
    assert case.system.areas[0].delay == 0.0
    assert case.system.tie_lines[0].between == (1, 2)


EXTENDING = Path(__file__).resolve().parents[2] / "examples" / "extending"


@pytest.mark.parametrize(
    ("module", "tag", "field", "base"),
    [
        ("storage", "storage", "K", {"area": 1, "K": 0.5, "T": 1.0}),
        ("leadlag", "lead-lag", "t_lag", {"k": 0.5, "t_lead": 2.0, "t_lag": 0.5}),
    ],
)
@pytest.mark.parametrize("bad", ["0.5", True])
def test_plugin_types_with_plain_float_fields_are_strict_too(module, tag, field, base, bad):
    """The example plugins declare plain ``Annotated[float, Field(...)]`` fields: the base
    classes (Controller, Device, Unit) refuse a string or boolean there too, naming the field."""
    from lfckit.config.errors import pydantic_error
    from lfckit.config.plugins import load_plugins

    load_plugins([f"{module}.py"], base_dir=EXTENDING)
    cls = device_class(tag) if module == "storage" else controller_class(tag)
    assert field in loose_numeric_fields(cls)
    assert cls.model_validate({"type": tag, **base, field: 1}).model_dump()[field] == 1.0
    for value, where in ((bad, field), ([0.5, bad], f"{field}[2]")):
        with pytest.raises(ValidationError) as info:
            cls.model_validate({"type": tag, **base, field: value})
        err = pydantic_error(info.value, prefix="x")
        kind = "a boolean" if isinstance(bad, bool) else "a string"
        assert (err.field, err.reason) == (
            f"x.{where}",
            f"must be a valid number, not {kind} (got {bad!r})",
        )


@pytest.mark.parametrize("model", FIXED + _registered(), ids=lambda m: m.__name__)
def test_lfckit_models_declare_every_number_with_the_strict_types(model):
    assert loose_numeric_fields(model) == frozenset()
