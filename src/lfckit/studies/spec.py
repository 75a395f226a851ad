"""What a study runs: the frozen :class:`StudySpec` and the study file (``[study]`` in TOML)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, Strict, ValidationError
from pydantic import model_validator as _model_validator

from lfckit.config.errors import FieldError, pydantic_error
from lfckit.config.toml import read_toml
from lfckit.config.types import StrictInt
from lfckit.errors import ConfigError

__all__ = ["StudySpec", "load_study"]

_NAME_CHARS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.+-")

StrictStr = Annotated[str, Strict()]


class StudySpec(BaseModel):
    """What a study runs: a case, optimizers, runs each, seeds, budget, options, a grid.

    Parameters
    ----------
    name : str
        Free-text name of the study (:func:`load_study`: default the study file's stem).
    case : str
        Path of the case file, kept as written; relative paths are resolved against the study
        file's folder (:func:`load_study`) or the working directory (see :meth:`case_path`).
        A name without suffix that is no file there is a built-in example
        (``"paper-tune-pid"``, see ``lfckit examples``), as for ``lfckit tune``.
    optimizers : sequence of str
        Optimizer names as the run function understands them (``"wca"``, ``"ga"``, ...);
        unique, made of letters, digits and ``_.+-`` (they name folders).
    runs : int
        Independent runs per optimizer and grid point, >= 1.
    seed : int
        Root seed, >= 0 (see :mod:`lfckit.studies.tasks` for the spawn scheme).
    pop, iters : int
        Population size and iterations of every run, >= 1.
    options : dict of str to dict, optional
        Options per optimizer (keys must be listed in ``optimizers``).
    grid : sequence of dict, optional
        Scenario/parameter overrides; every grid point × optimizer × run is a task. The run
        function interprets the keys.

    Raises
    ------
    ConfigError
        On an unknown key, a missing key, or a wrong type or value, naming the field (list
        entries from 1, e.g. ``study.optimizers[2]``).

    Notes
    -----
    Values in ``options`` and ``grid`` must be JSON values (strings, finite numbers, booleans,
    lists, tables): the spec is stored in ``study.json`` and hashed.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: StrictStr = Field(min_length=1)
    case: StrictStr = Field(min_length=1)
    optimizers: tuple[StrictStr, ...] = Field(min_length=1)
    runs: StrictInt = Field(ge=1, le=1_000_000)
    seed: StrictInt = Field(ge=0, le=2**128)
    pop: StrictInt = Field(ge=1, le=1_000_000)
    iters: StrictInt = Field(ge=1, le=10_000_000)
    options: dict[StrictStr, dict[StrictStr, Any]] = Field(default_factory=dict)
    grid: tuple[dict[StrictStr, Any], ...] | None = None

    _base_dir: str | None = PrivateAttr(default=None)
    _source: str | None = PrivateAttr(default=None)

    def __init__(self, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise pydantic_error(
                exc, prefix="study", allowed_keys=type(self).model_fields
            ) from None

    @_model_validator(mode="after")
    def _check(self) -> StudySpec:
        seen: set[str] = set()
        for i, name in enumerate(self.optimizers):
            if not name or set(name) - _NAME_CHARS or name.startswith("."):
                raise FieldError(
                    ("optimizers", i),
                    f"{name!r} is not a valid optimizer name "
                    "(letters, digits and _.+- only; it names a folder)",
                )
            if name in seen:
                raise FieldError(("optimizers", i), f"{name!r} is listed twice")
            seen.add(name)
        for key, opts in self.options.items():
            if key not in seen:
                raise FieldError(
                    ("options", key),
                    f"{key!r} is not one of the optimizers {list(self.optimizers)}",
                )
            _check_json_value(opts, ("options", key))
        if self.grid is not None:
            if len(self.grid) == 0:
                raise FieldError("grid", "is empty; omit it for a study without a grid")
            for j, point in enumerate(self.grid):
                _check_json_value(point, ("grid", j))
        return self

    @property
    def source(self) -> Path | None:
        """The study file this spec was loaded from, if any."""
        return None if self._source is None else Path(self._source)

    def case_path(self) -> Path:
        """Absolute path of the case file (relative to the study file, or to the cwd; a
        built-in example's file for an example name)."""
        path = Path(self.case).expanduser()
        if not path.is_absolute():
            path = Path(self._base_dir or os.getcwd()) / path
        if not path.exists() and not Path(self.case).suffix:
            from lfckit.examples import example_names, example_path

            if self.case in example_names():
                return example_path(self.case).resolve()
        return path.resolve()

    def n_tasks(self) -> int:
        """Number of runs in the study: grid points × optimizers × runs."""
        return len(self.grid or [None]) * len(self.optimizers) * self.runs

    def to_json(self) -> dict[str, Any]:
        """The spec as JSON values, without fields left at their defaults."""
        return self.model_dump(mode="json", exclude_defaults=True)


def _check_json_value(value: Any, where: tuple[str | int, ...]) -> None:
    """Raise :class:`FieldError` at the first part of ``value`` that is no JSON value."""
    if isinstance(value, bool) or value is None or isinstance(value, str | int):
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise FieldError(where, f"{value!r} is not a finite number")
        return
    if isinstance(value, Mapping):
        for key, item in value.items():
            if not isinstance(key, str):
                raise FieldError(where, f"key {key!r} is not a string")
            _check_json_value(item, (*where, key))
        return
    if isinstance(value, list | tuple):
        for i, item in enumerate(value):
            _check_json_value(item, (*where, i))
        return
    raise FieldError(
        where,
        f"{value!r} ({type(value).__name__}) is not a JSON value "
        "(string, number, boolean, list or table)",
    )


def load_study(path: str | os.PathLike[str]) -> StudySpec:
    """Read a study file: one ``[study]`` table of :class:`StudySpec` fields.

    Parameters
    ----------
    path : path-like
        TOML file. ``case`` inside it is resolved against the file's folder.

    Returns
    -------
    StudySpec

    Raises
    ------
    ConfigError
        If the file is missing, empty, not UTF-8 or not TOML (:func:`lfckit.config.toml.read_toml`),
        holds keys other than ``[study]``, a field is unknown, missing or invalid (the error
        names it), or the case file does not exist.

    Examples
    --------
    A study file::

        [study]
        name = "case1-table3"
        case = "case1.toml"
        optimizers = ["ga", "pso", "wca"]
        runs = 10
        seed = 2024
        pop = 50
        iters = 50

        [study.options.wca]
        n_sr = 4

        [[study.grid]]          # optional: each point x optimizer x run is a task
        load = 0.01
    """
    path = Path(path)
    source = str(path)
    data = read_toml(path)
    for key in data:
        if key != "study":
            raise ConfigError(
                f"unknown key {key!r}; a study file holds one [study] table",
                field=key,
                source=source,
            )
    table = data.get("study")
    if not isinstance(table, dict):
        raise ConfigError("missing [study] table", field="study", source=source)
    if "name" not in table:
        table = {**table, "name": path.stem}
    try:
        spec = StudySpec(**table)
    except ConfigError as exc:
        raise ConfigError(exc.reason, field=exc.field, source=source) from None
    spec._base_dir = str(path.resolve().parent)
    spec._source = str(path.resolve())
    case = spec.case_path()
    if not case.is_file():
        from lfckit.examples import example_names

        what = "is a folder, not a case file" if case.is_dir() else "not found"
        raise ConfigError(
            f"case file {spec.case!r} {what} (looked for {case}); give a case file (relative "
            f"to the study file) or a built-in example: {', '.join(example_names())}",
            field="study.case",
            source=source,
        )
    return spec
