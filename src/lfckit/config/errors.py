"""The one translator of pydantic validation errors into :class:`~lfckit.errors.ConfigError`.

Every input (case, study and sweep files, ``[tune]`` tables, controller tables) is validated by
pydantic models; :func:`pydantic_error` turns a :class:`pydantic.ValidationError` into one
line that names the field as a user reads the file:

- keys joined by dots, list entries numbered **from 1**: ``scenario.loads[2].amplitude``;
- without pydantic's own labels: validator names (``function-after[...]``), type labels
  (``list[float]``) and the tags of tagged unions (``sine`` in ``scenario.loads.1.sine``),
  which the modules defining such unions declare with :func:`register_union_tags`;
- a model validator that knows which entry is wrong raises :class:`FieldError` with that
  entry's path (Python indices, from 0); the path joins the field the same way.

:func:`field_path` writes a field path from Python indices with the same rule, for messages
built by hand.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from pydantic import ValidationError

from lfckit.errors import ConfigError

__all__ = ["FieldError", "field_path", "pydantic_error", "register_union_tags"]

#: tags of tagged unions (pydantic puts the tag into an error's location)
_UNION_TAGS: set[str] = set()
#: an input shown after "got" only when its repr is shorter than this (characters)
_MAX_SHOWN = 60


def register_union_tags(tags: Iterable[str]) -> None:
    """Declare tags of a tagged union, so field paths leave them out.

    pydantic reports an error inside a member of a tagged union with the tag in the location
    (``("scenario", "loads", 1, "sine", "amplitude")``); a registered tag is dropped from the
    field path (``scenario.loads[2].amplitude``). The module that defines the union registers
    its tags once, at import.

    Parameters
    ----------
    tags : iterable of str
        Tag values (the ``type`` of each member).
    """
    _UNION_TAGS.update(str(t) for t in tags)


def field_path(parts: Sequence[str | int]) -> str:
    """A field path as messages show it: keys joined by ``.``, list indices shown from 1.

    Parameters
    ----------
    parts : sequence of str or int
        Keys (str) and list indices (int, from 0 as in Python).

    Returns
    -------
    str

    Examples
    --------
    >>> field_path(("scenario", "loads", 1, "amplitude"))
    'scenario.loads[2].amplitude'
    >>> field_path(("optimizers", 0))
    'optimizers[1]'
    """
    out = ""
    for part in parts:
        if isinstance(part, int) and not isinstance(part, bool):
            out += f"[{part + 1}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _join(head: str, tail: str) -> str:
    if not head or not tail:
        return head or tail
    return head + tail if tail.startswith("[") else f"{head}.{tail}"


def _is_label(part: Any) -> bool:
    """A location part pydantic adds that is no key of the input."""
    return isinstance(part, str) and (
        part in _UNION_TAGS or part.startswith("function-") or part.endswith("]")
    )


def _loc(loc: Sequence[str | int]) -> str:
    return field_path([p for p in loc if not _is_label(p)])


class FieldError(ValueError):
    """An error about one entry inside the model being validated, raised by a model validator.

    pydantic reports an error of a model validator at the model's own location; raising this
    instead of a plain ``ValueError`` lets :func:`pydantic_error` name the entry.

    Parameters
    ----------
    path : str, int or sequence of them
        The entry, relative to the model: keys and list indices from 0 (shown from 1).
    reason : str
        What is wrong with it.

    Examples
    --------
    In a validator: ``raise FieldError(("optimizers", 1), "'ga' is listed twice")`` gives
    ``study.optimizers[2]: 'ga' is listed twice``.
    """

    def __init__(self, path: str | int | Sequence[str | int], reason: str) -> None:
        super().__init__(reason)
        self.path: tuple[str | int, ...] = (path,) if isinstance(path, str | int) else tuple(path)
        self.reason = reason


def pydantic_error(
    exc: ValidationError,
    *,
    prefix: str = "",
    source: str | None = None,
    allowed_keys: Iterable[str] | None = None,
) -> ConfigError:
    """Turn the first error of a pydantic ``ValidationError`` into a one-line ConfigError.

    Parameters
    ----------
    exc : pydantic.ValidationError
    prefix : str, optional
        Field path of the validated object, e.g. ``"study"`` or ``"system.areas[2]"``
        (joined before the error's own location).
    source : str, optional
        The file, for the message.
    allowed_keys : iterable of str, optional
        The valid keys of the validated object; an unknown key at its top level then lists
        them.

    Returns
    -------
    ConfigError
        ``field`` is the path of the offending entry (list entries from 1), None when the
        error concerns the whole input without a prefix.
    """
    err = exc.errors()[0]
    loc = tuple(err.get("loc", ()))
    typ = err.get("type", "")
    own = (err.get("ctx") or {}).get("error")
    field = _loc(loc)
    if isinstance(own, FieldError):
        field = _join(field, field_path(own.path))
        msg = own.reason
    else:
        msg = str(err.get("msg", "invalid value"))
        msg = msg.removeprefix("Value error, ").replace("Input should be ", "must be ")
        if typ == "extra_forbidden":
            msg = f"unknown key {loc[-1]!r}" if loc else "unknown key"
            if allowed_keys is not None and len(loc) == 1:
                msg += f"; allowed keys: {', '.join(allowed_keys)}"
        elif typ == "missing":
            msg = "missing required key"
        elif "input" in err and typ not in ("union_tag_invalid",):
            inp = err["input"]
            if not isinstance(inp, dict | list) or len(repr(inp)) < _MAX_SHOWN:
                msg = f"{msg} (got {inp!r})"
    return ConfigError(msg, field=_join(prefix, field) or None, source=source)
