"""Series CSV files of a recorded load: a header row, then rows of time (s), value (pu).

:class:`lfckit.sim.scenario.LoadSeries` reads its ``file`` with :func:`read_series_csv`; the
file is bounded by :mod:`lfckit.config.limits` (size, field length, rows) and strict: no
header, a missing or an extra column, a non-finite value or a decreasing time is an error
naming the case file, the load's field, the CSV file and the line.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from lfckit.config import limits
from lfckit.config.limits import read_bounded
from lfckit.errors import ConfigError

__all__ = ["read_series_csv"]


def _floats(row: list[str]) -> list[float] | None:
    try:
        return [float(c) for c in row]
    except ValueError:
        return None


def read_series_csv(
    path: Path, *, field: str | None = None, source: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Read a series CSV: a header row, then rows of exactly two numbers, time (s), value (pu).

    Parameters
    ----------
    path : Path
        A regular file of at most :data:`lfckit.config.limits.MAX_CSV_BYTES`, UTF-8, with at
        most :data:`~lfckit.config.limits.MAX_SERIES_SAMPLES` data rows and fields of at most
        :data:`~lfckit.config.limits.MAX_CSV_FIELD` characters.
    field, source : str, optional
        The load field that named the file (``scenario.loads[2].file``) and the case file that
        holds it; the errors name them and the CSV path.

    Raises
    ------
    ConfigError
        A missing, non-regular, oversized or non-UTF-8 file; a first row of numbers (no
        header); a row with other than two columns; a value that is not a finite number; a
        decreasing time column; too many rows.
    """
    raw = read_bounded(path, limit=limits.MAX_CSV_BYTES, what="CSV", field=field, source=source)
    src = source if source is not None else str(path)
    pre = "" if source is None else f"{path}: "

    def error(msg: str) -> ConfigError:
        return ConfigError(pre + msg, field=field, source=src)

    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"not UTF-8 text (byte {exc.start})") from None
    expected = "a series CSV has exactly two columns: time (s), value (pu)"
    reader = csv.reader(io.StringIO(text, newline=""))
    header: list[str] | None = None
    data: list[list[float]] = []
    try:
        for row in reader:
            line = reader.line_num
            if not any(c.strip() for c in row):
                continue
            if any(len(c) > limits.MAX_CSV_FIELD for c in row):
                raise error(
                    f"line {line}: a field is longer than {limits.MAX_CSV_FIELD} characters "
                    "(lfckit.config.limits.MAX_CSV_FIELD)"
                )
            if len(row) != 2:
                what = "the header" if header is None else f"line {line}"
                raise error(f"{what} has {len(row)} columns ({','.join(row)[:60]!r}); {expected}")
            if header is None:
                if _floats(row) is not None:
                    raise error(
                        f"line {line} ({','.join(row)!r}) holds numbers, not a header; the "
                        "first row must name the columns, e.g. 't,value'"
                    )
                header = row
                continue
            vals = _floats(row)
            if vals is None or not all(math.isfinite(v) for v in vals):
                raise error(f"line {line} ({','.join(row)[:60]!r}): expected two finite numbers")
            data.append(vals)
            if len(data) > limits.MAX_SERIES_SAMPLES:
                raise error(
                    f"more than {limits.MAX_SERIES_SAMPLES} data rows "
                    "(lfckit.config.limits.MAX_SERIES_SAMPLES)"
                )
    except csv.Error as exc:  # a field beyond csv's own limit, a NUL byte, a bad quote
        why = (
            f"a field is longer than {limits.MAX_CSV_FIELD} characters "
            "(lfckit.config.limits.MAX_CSV_FIELD)"
            if "field limit" in str(exc)
            else f"not a valid CSV row ({exc})"
        )
        raise error(f"line {reader.line_num}: {why}") from None
    if not data:
        raise error("needs a header row and at least one data row")
    arr = np.array(data, dtype=float)
    if np.any(np.diff(arr[:, 0]) < 0):
        k = int(np.flatnonzero(np.diff(arr[:, 0]) < 0)[0])
        raise error(f"time column must be non-decreasing (data row {k + 2} goes back in time)")
    return arr[:, 0], arr[:, 1]
