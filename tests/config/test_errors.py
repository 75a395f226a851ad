"""Tests of lfckit.config.errors: the one pydantic -> ConfigError translator (entries from 1)."""

from __future__ import annotations

import textwrap
from typing import Annotated, Literal

import pytest
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, model_validator

from lfckit.config import errors as E
from lfckit.config.case import load_case
from lfckit.config.errors import FieldError, field_path, pydantic_error, register_union_tags
from lfckit.errors import ConfigError

_STRICT = ConfigDict(extra="forbid")


class Item(BaseModel):
    model_config = _STRICT
    size: float = Field(gt=0)


class Alpha(BaseModel):
    model_config = _STRICT
    type: Literal["alpha-t"] = "alpha-t"
    level: float


class Beta(BaseModel):
    model_config = _STRICT
    type: Literal["beta-t"] = "beta-t"
    rate: float


class Box(BaseModel):
    model_config = _STRICT
    items: list[Item] = Field(default_factory=list)
    parts: list[Annotated[Alpha | Beta, Field(discriminator="type")]] = Field(default_factory=list)
    names: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _unique(self) -> Box:
        for i, name in enumerate(self.names):
            if name in self.names[:i]:
                raise FieldError(("names", i), f"{name!r} is listed twice")
        return self


def error_of(data: dict, **kw) -> ConfigError:
    with pytest.raises(ValidationError) as info:
        Box.model_validate(data)
    return pydantic_error(info.value, **kw)


def test_field_path_numbers_entries_from_1():
    assert field_path(("scenario", "loads", 1, "amplitude")) == "scenario.loads[2].amplitude"
    assert field_path(("a", 0, 2, "b")) == "a[1][3].b"
    assert field_path(()) == ""


def test_second_list_entry_is_2():
    err = error_of({"items": [{"size": 1.0}, {"size": -1.0}]}, prefix="box", source="f.toml")
    assert err.field == "box.items[2].size"
    assert str(err) == "f.toml: box.items[2].size: must be greater than 0 (got -1.0)"


def test_field_error_of_a_validator_names_the_entry_from_1():
    err = error_of({"names": ["a", "b", "a"]}, prefix="box")
    assert err.field == "box.names[3]"
    assert err.reason == "'a' is listed twice"


def test_union_tags_left_out_once_registered(monkeypatch):
    monkeypatch.setattr(E, "_UNION_TAGS", set())
    data = {"parts": [{"type": "alpha-t", "level": 1.0}, {"type": "beta-t", "rate": "x"}]}
    assert error_of(data).field == "parts[2].beta-t.rate"
    register_union_tags(["alpha-t", "beta-t"])
    assert error_of(data).field == "parts[2].rate"


def test_unknown_and_missing_keys():
    err = error_of({"items": [{"size": 1.0, "colour": 3}]})
    assert (err.field, err.reason) == ("items[1].colour", "unknown key 'colour'")
    err = error_of({"items": [{}]})
    assert (err.field, err.reason) == ("items[1].size", "missing required key")
    err = error_of({"bogus": 1}, prefix="box", allowed_keys=Box.model_fields)
    assert err.field == "box.bogus"
    assert err.reason == "unknown key 'bogus'; allowed keys: items, parts, names"
    # the allowed keys are those of the top level only
    err = error_of({"items": [{"colour": 3, "size": 1.0}]}, allowed_keys=Box.model_fields)
    assert err.reason == "unknown key 'colour'"


def test_prefix_joins_a_list_location_without_a_dot():
    with pytest.raises(ValidationError) as info:
        TypeAdapter(list[int]).validate_python([1, "x"])
    err = pydantic_error(info.value, prefix="tune.bounds")
    assert err.field == "tune.bounds[2]"
    assert pydantic_error(info.value).field == "[2]"


def test_case_file_second_load_entry_is_2(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(
        textwrap.dedent("""\
        [system]
        preset = "paper-two-area"

        [scenario]
        t_end = 5.0

        [[scenario.loads]]
        area = 1
        type = "step"
        size = 0.01

        [[scenario.loads]]
        area = 2
        type = "sine"
        amplitude = 0.01
        frequency = "fast"
        """)
    )
    with pytest.raises(ConfigError) as info:
        load_case(case)
    assert info.value.field == "scenario.loads[2].frequency"
    assert str(info.value).startswith(
        f"{case}: scenario.loads[2].frequency: must be a valid number"
    )
