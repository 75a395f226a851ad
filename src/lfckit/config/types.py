"""Strict numeric field types shared by every input model (case, tune, study files, plugins).

pydantic's lax mode turns ``"0.002"`` into 0.002, ``true`` into 1.0 and ``"2"`` into 2; an
input file with a quoted number or a boolean where a number belongs would then run silently
with a value the user never wrote. Every numeric field of lfckit's input models uses one of
the types below instead of a bare ``float`` or ``int``:

==================  ==========================================================================
``Real``            a finite number; a TOML integer is accepted and converted (``1`` → 1.0)
``PositiveReal``    a finite number > 0
``NonNegReal``      a finite number >= 0
``Fraction``        a finite number in [0, 1]
``Int``             an integer (a float with a fractional part is refused by pydantic)
``NonNegInt``       an integer >= 0 (seeds)
``AreaIndex``       an integer >= 1 (an area, unit or device number, counted from 1)
``StrictInt``       an integer, not even a whole float (``runs = 2.0`` is refused)
==================  ==========================================================================

A string or a boolean is refused by all of them with the message "must be a valid number, not
a string" (or "not a boolean"; "a valid integer" for the integer types), and
:func:`lfckit.config.errors.pydantic_error` adds the field and the value given. Plugin authors
use the same types for the fields of their controller, unit or device types
(``from lfckit.config.types import PositiveReal``).
"""

from __future__ import annotations

import functools
import typing
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, BeforeValidator, Field, Strict
from pydantic_core import PydanticCustomError

from lfckit.config.errors import FieldError

__all__ = [
    "AreaIndex",
    "Fraction",
    "Int",
    "NonNegInt",
    "NonNegReal",
    "PositiveReal",
    "Real",
    "StrictInt",
    "loose_numeric_fields",
    "refuse_text_numbers",
    "reject_text_and_bool",
]


def reject_text_and_bool(value: Any) -> Any:
    """Refuse a string or a boolean where a number belongs; pass anything else on unchanged.

    Used as a pydantic ``BeforeValidator``; the numeric validation and conversion that follow
    are pydantic's own.

    Raises
    ------
    pydantic_core.PydanticCustomError
        ``number_type``: the value is a ``str``, ``bytes`` or a (numpy) boolean.
    """
    return _refuse(value, "number")


def _reject_for_int(value: Any) -> Any:
    return _refuse(value, "integer")


def _refuse(value: Any, what: str) -> Any:
    if isinstance(value, bool | np.bool_):
        raise PydanticCustomError(f"{what}_type", f"must be a valid {what}, not a boolean")
    if isinstance(value, str | bytes):
        raise PydanticCustomError(f"{what}_type", f"must be a valid {what}, not a string")
    return value


_NUMBER = BeforeValidator(reject_text_and_bool)
_INTEGER = BeforeValidator(_reject_for_int)

#: a finite real number (a TOML integer is accepted); no string, no boolean
Real = Annotated[float, _NUMBER, Field(allow_inf_nan=False)]
#: a finite real number > 0
PositiveReal = Annotated[float, _NUMBER, Field(gt=0, allow_inf_nan=False)]
#: a finite real number >= 0
NonNegReal = Annotated[float, _NUMBER, Field(ge=0, allow_inf_nan=False)]
#: a finite real number in [0, 1]
Fraction = Annotated[float, _NUMBER, Field(ge=0, le=1, allow_inf_nan=False)]
#: an integer; no string, no boolean
Int = Annotated[int, _INTEGER]
#: an integer >= 0
NonNegInt = Annotated[int, _INTEGER, Field(ge=0)]
#: an area, unit or device number, counted from 1
AreaIndex = Annotated[int, _INTEGER, Field(ge=1)]
#: an integer given as an integer (``2.0`` refused too)
StrictInt = Annotated[int, _INTEGER, Strict()]


def loose_numeric_fields(cls: type[BaseModel]) -> frozenset[str]:
    """Fields of a model that hold a number (``float``, ``int``, an integer ``Literal``, alone
    or in lists, tuples, dicts, unions) *not* declared with the types above, e.g. a plugin's
    plain ``Annotated[float, Field(gt=0)]``; nested models are not looked into."""
    return frozenset(_loose_fields(cls))


@functools.cache
def _loose_fields(cls: type[BaseModel]) -> tuple[str, ...]:
    """The loose numeric fields in declaration order (the first bad one is reported)."""
    return tuple(
        name
        for name, info in cls.model_fields.items()
        if not _guarded(info.metadata) and _loose(info.annotation)
    )


def _guarded(metadata: Any) -> bool:
    return any(m == _NUMBER or m == _INTEGER for m in metadata)


def _loose(ann: Any) -> bool:
    origin = typing.get_origin(ann)
    if origin is typing.Annotated:
        args = typing.get_args(ann)
        return not _guarded(args[1:]) and _loose(args[0])
    if ann is float or ann is int:
        return True
    if origin is typing.Literal:
        return any(type(a) is int for a in typing.get_args(ann))
    if origin is None or isinstance(ann, type):
        return False
    return any(_loose(a) for a in typing.get_args(ann) if a is not Ellipsis)


def refuse_text_numbers(cls: type[BaseModel], data: Any) -> Any:
    """Refuse a string or a boolean anywhere in the :func:`loose_numeric_fields` of ``data`` (a
    dict about to be validated as ``cls``), so that a plugin type's plain ``float`` fields are
    as strict as the types above; used by the ``Controller``, ``Unit`` and ``Device`` bases.

    Raises
    ------
    lfckit.config.errors.FieldError
        At the first string or boolean, with its path (``kp[2]``).
    """
    if not isinstance(data, dict):
        return data
    for name in _loose_fields(cls):
        if name in data:
            _walk(data[name], (name,))
    return data


def _walk(value: Any, path: tuple[str | int, ...]) -> None:
    if isinstance(value, bool | np.bool_):
        raise FieldError(path, f"must be a valid number, not a boolean (got {value!r})")
    if isinstance(value, str | bytes):
        raise FieldError(path, f"must be a valid number, not a string (got {value!r})")
    if isinstance(value, list | tuple):
        for k, item in enumerate(value):
            _walk(item, (*path, k))
    elif isinstance(value, dict):
        for key, item in value.items():
            _walk(item, (*path, str(key)))
