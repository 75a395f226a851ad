"""Input limits: how large an input file or table may be, checked before any work.

Hostile or mistaken input (``/dev/zero`` as a case file, a 50 MB file of four million
windows, TOML nested 1,000 levels deep, a 200,000-character CSV field) must end in one clean
error, never in a traceback, a hang or gigabytes of memory. Every limit lives here, with the
message it gives; each message names the file and the field.

=========================  ===============  ==================================================
limit                      value            applies to
=========================  ===============  ==================================================
``MAX_TOML_BYTES``         4 MiB            a case, tune, study file (read at most this + 1)
``MAX_CSV_BYTES``          64 MiB           a sweep CSV or a series CSV
``MAX_CSV_FIELD``          10,000 chars     one CSV field
``MAX_NESTING``            32 levels        arrays/tables inside each other in a TOML file
``MAX_LOADS``              10,000           ``[[scenario.loads]]`` (and ``changes``)
``MAX_WINDOWS``            1,000            ``[metrics] windows``
``MAX_SERIES_SAMPLES``     1,000,000        rows of a series CSV, or inline ``t``/``values``
``MAX_PROFILE_SAMPLES``    2,000,000        turbulence samples of a wind load (span/sample)
``MAX_PROFILE_EVENTS``     10,000           gusts of a wind load, clouds of a PV load
``MAX_SWEEP_ROWS``         100,000          data rows of a sweep CSV
``MAX_STEPS``              20,000,000       ``t_end/dt`` of one simulation
``MAX_MEMBER_STEPS``       5e9              Σ steps over the members of one batch
``MAX_STORE_VALUES``       2e8              stored samples × signals × members (≈ 1.6 GB)
=========================  ===============  ==================================================

Every input file must be a regular file (not a folder, a device such as ``/dev/zero`` or a
pipe). The step limits are read at call time (``lfckit.config.limits.MAX_STEPS``), so a test
or a user with a big machine may raise them.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from lfckit.errors import ConfigError

__all__ = [
    "MAX_CSV_BYTES",
    "MAX_CSV_FIELD",
    "MAX_LOADS",
    "MAX_MEMBER_STEPS",
    "MAX_NESTING",
    "MAX_PROFILE_EVENTS",
    "MAX_PROFILE_SAMPLES",
    "MAX_SERIES_SAMPLES",
    "MAX_STEPS",
    "MAX_STORE_VALUES",
    "MAX_SWEEP_ROWS",
    "MAX_TOML_BYTES",
    "MAX_WINDOWS",
    "check_case_counts",
    "check_nesting",
    "read_bounded",
    "steps_problem",
]

#: largest case, tune or study file, bytes
MAX_TOML_BYTES = 4 * 1024 * 1024
#: largest sweep or series CSV file, bytes
MAX_CSV_BYTES = 64 * 1024 * 1024
#: longest field of a CSV file, characters
MAX_CSV_FIELD = 10_000
#: deepest nesting of arrays and tables in a TOML file
MAX_NESTING = 32
#: most entries of ``[[scenario.loads]]`` or ``[[scenario.changes]]``
MAX_LOADS = 10_000
#: most entries of ``[metrics] windows``
MAX_WINDOWS = 1_000
#: most samples of one series load (CSV rows or inline ``t``)
MAX_SERIES_SAMPLES = 1_000_000
#: most turbulence samples of one wind load over its active span
MAX_PROFILE_SAMPLES = 2_000_000
#: most gusts (wind) or clouds (PV) of one renewable load over its active span
MAX_PROFILE_EVENTS = 10_000
#: most data rows of a sweep CSV
MAX_SWEEP_ROWS = 100_000
#: most time steps of one simulation (a day at 5 ms is 17 million)
MAX_STEPS = 20_000_000
#: most member-steps of one batch (about an hour of kernel time)
MAX_MEMBER_STEPS = 5_000_000_000
#: most stored trajectory samples × signals × members (about 1.6 GB)
MAX_STORE_VALUES = 200_000_000


def _mib(n: int) -> str:
    """A size in bytes, KiB or MiB."""
    if n < 1024:
        return f"{n} bytes"
    if n < 2**20:
        return f"{n / 1024:.1f} KiB"
    return f"{n / 2**20:.1f} MiB"


def read_bounded(
    path: str | Path, *, limit: int, what: str, field: str | None = None, source: str | None = None
) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes.

    Parameters
    ----------
    path : path-like
    limit : int, bytes
        Largest size accepted (at most ``limit + 1`` bytes are ever read, so a file growing
        while read, or one whose size the file system misreports, cannot exhaust memory).
    what : str
        What the file is, for messages (``"TOML"``, ``"CSV"``).
    field, source : str, optional
        The field that named the file and the file that holds that field; default: the
        error is about ``path`` itself.

    Raises
    ------
    ConfigError
        The path is missing, a folder, not a regular file (a device, a pipe), unreadable or
        larger than ``limit``.
    """
    p = Path(path)
    src = source if source is not None else str(p)
    pre = "" if source is None else f"{p}: "
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise ConfigError(f"{pre}file not found", field=field, source=src) from None
    except OSError as exc:
        raise ConfigError(
            f"{pre}cannot read file ({exc.strerror})", field=field, source=src
        ) from None
    if stat.S_ISDIR(st.st_mode):
        raise ConfigError(f"{pre}is a directory, not a {what} file", field=field, source=src)
    if not stat.S_ISREG(st.st_mode):
        raise ConfigError(
            f"{pre}is not a regular file (a device, pipe or socket); give a {what} file",
            field=field,
            source=src,
        )
    if st.st_size > limit:
        raise ConfigError(
            f"{pre}file is {_mib(st.st_size)}, larger than the limit of {_mib(limit)} for a "
            f"{what} file (lfckit.config.limits)",
            field=field,
            source=src,
        )
    try:
        with open(p, "rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as exc:
        raise ConfigError(
            f"{pre}cannot read file ({exc.strerror})", field=field, source=src
        ) from None
    if len(raw) > limit:
        raise ConfigError(
            f"{pre}file is larger than the limit of {_mib(limit)} for a {what} file "
            "(lfckit.config.limits)",
            field=field,
            source=src,
        )
    return raw


def check_nesting(doc: Any, *, source: str | None = None) -> None:
    """Refuse arrays and tables nested deeper than :data:`MAX_NESTING` (iteratively).

    Raises
    ------
    ConfigError
        Naming the dotted path at which the limit is crossed.
    """
    stack: list[tuple[Any, tuple[str | int, ...]]] = [(doc, ())]
    while stack:
        obj, where = stack.pop()
        if len(where) > MAX_NESTING:
            raise ConfigError(
                f"nested more than {MAX_NESTING} levels deep (lfckit.config.limits.MAX_NESTING)",
                field=_dotted(where[:3]) + "…",
                source=source,
            )
        if isinstance(obj, Mapping):
            stack.extend((v, (*where, str(k))) for k, v in obj.items())
        elif isinstance(obj, list):
            stack.extend((v, (*where, i)) for i, v in enumerate(obj))


def _dotted(where: tuple[str | int, ...]) -> str:
    out = ""
    for part in where:
        out += f"[{part + 1}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out or "(top level)"


def check_case_counts(data: Mapping[str, Any], *, source: str | None = None) -> None:
    """Refuse a parsed case with more loads, changes, windows or inline series samples than
    the limits, before any of them is validated.

    Raises
    ------
    ConfigError
        Naming the field, its length and the limit.
    """
    scen = data.get("scenario")
    if isinstance(scen, Mapping):
        for key in ("loads", "changes"):
            _check_len(scen.get(key), MAX_LOADS, f"scenario.{key}", "MAX_LOADS", source)
        loads = scen.get("loads")
        if isinstance(loads, list):
            for k, ld in enumerate(loads):
                if isinstance(ld, Mapping):
                    for key in ("t", "values"):
                        _check_len(
                            ld.get(key),
                            MAX_SERIES_SAMPLES,
                            f"scenario.loads[{k + 1}].{key}",
                            "MAX_SERIES_SAMPLES",
                            source,
                        )
    met = data.get("metrics")
    if isinstance(met, Mapping):
        _check_len(met.get("windows"), MAX_WINDOWS, "metrics.windows", "MAX_WINDOWS", source)


def _check_len(value: Any, limit: int, field: str, name: str, source: str | None) -> None:
    if isinstance(value, list) and len(value) > limit:
        raise ConfigError(
            f"{len(value)} entries, more than the limit of {limit} (lfckit.config.limits.{name})",
            field=field,
            source=source,
        )


def steps_problem(t_end: float, dt: float) -> str | None:
    """Why ``t_end/dt`` steps are too many for one simulation (:data:`MAX_STEPS`), or None.

    Parameters
    ----------
    t_end, dt : float, s
        Horizon and step of the scenario.
    """
    n = t_end / dt
    if n <= MAX_STEPS:
        return None
    return (
        f"t_end/dt = {t_end:g} s / {dt:g} s needs {n:.3g} steps, more than the limit of "
        f"{MAX_STEPS} (lfckit.config.limits.MAX_STEPS); use a larger dt or a shorter t_end"
    )
