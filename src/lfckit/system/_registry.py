"""A registry of model types keyed by their ``type`` tag (units, devices).

Each registered class is a frozen pydantic model with a field ``type: Literal["tag"] = "tag"``.
The registry validates tables by their tag (:meth:`TypeRegistry.validate`, usable as a pydantic
``BeforeValidator``, so nested field errors keep their location) and lists the numeric
parameters of every registered type (:meth:`TypeRegistry.params`), the names that scenario
changes, sweeps and tuning may address.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Iterable
from typing import Any

from pydantic import BaseModel

from lfckit.errors import ConfigError

__all__ = ["TypeRegistry", "numeric_fields"]


#: parameter names per kind ("area", "unit", "device"), for the disjointness checks
_RESERVED: dict[str, set[str]] = {}


def reserve_params(kind: str, names: Iterable[str]) -> None:
    """Record ``names`` as parameters of ``kind`` (registries of other kinds check them)."""
    _RESERVED.setdefault(kind, set()).update(names)


def numeric_fields(cls: type[BaseModel], exclude: frozenset[str] = frozenset()) -> list[str]:
    """Fields of ``cls`` whose type is ``float`` or ``float | None``, in declaration order."""
    out = []
    for name, info in cls.model_fields.items():
        if name in exclude:
            continue
        ann = _bare(info.annotation)
        union = typing.get_origin(ann) in (typing.Union, types.UnionType)
        args = [_bare(a) for a in typing.get_args(ann)] if union else []
        if ann is float or (float in args and all(a in (float, type(None)) for a in args)):
            out.append(name)
    return out


def _bare(ann: Any) -> Any:
    """``Annotated[T, ...]`` → ``T``."""
    return typing.get_args(ann)[0] if typing.get_origin(ann) is typing.Annotated else ann


class TypeRegistry:
    """Tag → class for one kind of model (``"unit"``, ``"device"``).

    Parameters
    ----------
    kind : str
        What the types are, for messages ("unit", "device").
    base : type
        The base class every registered type subclasses.
    exclude : frozenset of str
        Numeric fields that are not addressable parameters (e.g. a unit's ``alpha``).
    """

    def __init__(
        self,
        kind: str,
        base: type[BaseModel],
        exclude: frozenset[str] = frozenset(),
        disjoint_from: tuple[str, ...] = (),
    ):
        self.kind = kind
        self.base = base
        self.exclude = exclude
        self.disjoint_from = disjoint_from
        self._classes: dict[str, type[BaseModel]] = {}

    def register(self, cls: type[BaseModel]) -> type[BaseModel]:
        """Register ``cls`` under its ``type`` tag; returns ``cls`` (usable as a decorator).

        A parameter of ``cls`` may not reuse a name reserved by the kinds in
        ``disjoint_from`` (see :func:`reserve_params`): an address names one kind of parameter.

        Raises
        ------
        TypeError
            ``cls`` is not a subclass of the base, or has no ``type`` tag.
        ValueError
            The tag is taken by another class (the message names both), or a parameter name
            is forbidden.
        """
        if not (isinstance(cls, type) and issubclass(cls, self.base)):
            raise TypeError(
                f"register_{self.kind} needs a {self.base.__name__} subclass, got {cls!r}"
            )
        field = cls.model_fields.get("type")
        tag = field.default if field is not None else None
        if not isinstance(tag, str) or not tag:
            raise TypeError(
                f'{cls.__name__} needs a field `type: Literal["<tag>"] = "<tag>"` to be registered'
            )
        forbidden = {n for k in self.disjoint_from for n in _RESERVED.get(k, ())}
        clash = sorted(set(self.params_of(cls)) & forbidden)
        if clash:
            other = " or ".join(self.disjoint_from)
            raise ValueError(
                f"{self.kind} type {cls.__name__}: parameter name(s) {', '.join(clash)} are "
                f"{other} parameters already; choose other names"
            )
        old = self._classes.get(tag)
        if old is not None and old is not cls and _qualname(old) != _qualname(cls):
            raise ValueError(
                f"{self.kind} type {tag!r} is already registered by {_qualname(old)}; "
                f"cannot register {_qualname(cls)} under the same tag"
            )
        self._classes[tag] = cls
        reserve_params(self.kind, self.params_of(cls))
        return cls

    def tags(self) -> tuple[str, ...]:
        """The registered tags, in registration order."""
        return tuple(self._classes)

    def get(self, tag: object, *, field: str | None = None, source: str | None = None) -> type:
        """The class of ``tag``; a ConfigError listing the valid tags when it is unknown."""
        cls = self._classes.get(tag) if isinstance(tag, str) else None
        if cls is None:
            raise ConfigError(
                f"unknown {self.kind} type {tag!r}; valid types: {self._valid()}",
                field=field,
                source=source,
            )
        return cls

    def validate(self, data: Any) -> Any:
        """A registered model from a table with a ``type`` key (an instance passes through).

        Raises ``ValueError`` for a missing or unknown tag; the chosen class's own validation
        errors propagate with their field locations.
        """
        if isinstance(data, self.base):
            return data
        if not isinstance(data, dict):
            raise ValueError(f"expected a table with a 'type' key, got {type(data).__name__}")
        if "type" not in data:
            raise ValueError(f"missing 'type'; valid {self.kind} types: {self._valid()}")
        cls = self._classes.get(data["type"]) if isinstance(data["type"], str) else None
        if cls is None:
            raise ValueError(
                f"unknown {self.kind} type {data['type']!r}; valid types: {self._valid()}"
            )
        return cls.model_validate(data)

    def _valid(self) -> str:
        return ", ".join(self.tags()) or "none registered"

    def params(self) -> tuple[str, ...]:
        """The numeric parameters of every registered type, first occurrence first."""
        out: dict[str, None] = {}
        for cls in self._classes.values():
            for name in numeric_fields(cls, self.exclude):
                out[name] = None
        return tuple(out)

    def params_of(self, cls: type[BaseModel]) -> tuple[str, ...]:
        """The numeric parameters of one type."""
        return tuple(numeric_fields(cls, self.exclude))


def _qualname(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"
