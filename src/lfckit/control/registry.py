"""The registry of controller types: tag → class.

Every controller type registers once (one line in its module or in
:mod:`lfckit.control`)::

    register_controller(LeadLagController)

Case parsing (:func:`parse_controller`), the ``[controller] type`` tags of case files and the
list of valid tags in error messages all come from here; nothing else in lfckit switches on
controller types.
"""

from __future__ import annotations

from typing import Annotated, Any, NoReturn

from pydantic import BeforeValidator, SerializeAsAny, TypeAdapter, ValidationError
from pydantic_core import PydanticCustomError

from lfckit.control.base import Controller
from lfckit.errors import ConfigError

__all__ = [
    "ControllerSpec",
    "controller_class",
    "controller_tags",
    "parse_controller",
    "register_controller",
]

_REGISTRY: dict[str, type[Controller]] = {}


def _tag_of(cls: type[Controller]) -> str:
    field = cls.model_fields.get("type")
    tag = field.default if field is not None else None
    if not isinstance(tag, str) or not tag:
        raise TypeError(
            f'{cls.__name__} needs a field `type: Literal["<tag>"] = "<tag>"` to be registered'
        )
    return tag


def register_controller(cls: type[Controller]) -> type[Controller]:
    """Register a controller type under its ``type`` tag; returns ``cls`` (usable as decorator).

    Raises
    ------
    TypeError
        ``cls`` is not a :class:`~lfckit.control.base.Controller` subclass with a tag.
    ValueError
        The tag is taken by another class (the message names both).
    """
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise TypeError(f"register_controller needs a Controller subclass, got {cls!r}")
    tag = _tag_of(cls)
    old = _REGISTRY.get(tag)
    if old is not None and old is not cls:
        if _qualname(old) == _qualname(cls):
            # the same module imported again (a plugin loaded by a second case in one process)
            _REGISTRY[tag] = cls
            return cls
        raise ValueError(
            f"controller type {tag!r} is already registered by {_qualname(old)}; "
            f"cannot register {_qualname(cls)} under the same tag"
        )
    _REGISTRY[tag] = cls
    return cls


def _qualname(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def controller_tags() -> tuple[str, ...]:
    """The registered tags, in registration order."""
    return tuple(_REGISTRY)


def controller_class(
    tag: str, *, field: str = "controller.type", source: str | None = None
) -> type[Controller]:
    """The class registered under ``tag``.

    Raises
    ------
    ConfigError
        An unknown tag; the message lists the valid ones.
    """
    cls = _REGISTRY.get(tag) if isinstance(tag, str) else None
    if cls is None:
        raise ConfigError(
            f"unknown controller type {tag!r}; valid types: {', '.join(sorted(controller_tags()))}",
            field=field,
            source=source,
        )
    return cls


def _validate(data: Any) -> Any:
    """Pydantic before-validator of :data:`ControllerSpec`: dispatch on ``type``."""
    if isinstance(data, Controller):
        return data
    if not isinstance(data, dict):
        _fail("controller_table", "expected a table with a 'type' key", (), data)
    tag = data.get("type")
    if tag is None:
        _fail("missing", "missing required key", ("type",), data)
    cls = _REGISTRY.get(tag) if isinstance(tag, str) else None
    if cls is None:
        _fail(
            "controller_type",
            f"unknown controller type {tag!r}; valid types: {', '.join(sorted(controller_tags()))}",
            ("type",),
            tag,
        )
    return cls.model_validate(data)  # type: ignore[union-attr]


def _fail(kind: str, message: str, loc: tuple[str, ...], value: Any) -> NoReturn:
    err = PydanticCustomError(kind, message.replace("{", "{{").replace("}", "}}"))
    raise ValidationError.from_exception_data(
        "controller", [{"type": err, "loc": loc, "input": value}]
    )


#: A controller field of a pydantic model: a table validated by the class its ``type`` names
#: in the registry (so a newly registered type needs no other change), or a spec passed through.
ControllerSpec = Annotated[SerializeAsAny[Controller], BeforeValidator(_validate)]

_ADAPTER: TypeAdapter[Controller] = TypeAdapter(ControllerSpec)


def parse_controller(
    data: Any, *, field: str = "controller", source: str | None = None
) -> Controller:
    """Validate a ``[controller]`` table (a dict with a ``type`` tag) or pass a spec through.

    Raises
    ------
    ConfigError
        Not a table, no ``type``, an unknown ``type`` (the valid ones listed) or an invalid
        field of the chosen type (named as ``<field>.<name>``).
    """
    try:
        return _ADAPTER.validate_python(data)
    except ValidationError as exc:
        from lfckit.config.errors import pydantic_error

        raise pydantic_error(exc, prefix=field, source=source) from None
