"""The paper's printed numbers: one reader of ``lfckit/experiments/data/paper_tables.json``.

Source: Heidary & Rastegar, "A novel computational technique using coefficient diagram method
for load frequency control in an interconnected power system". Its tables (and the few numbers
printed in the running text) are transcribed once, cell by cell as printed, in
``experiments/data/paper_tables.json``; this module is the only reader of that file.

It sits at the top of the package, apart from :mod:`lfckit.experiments`, because the data
has two readers at different stages: :mod:`lfckit.cdm.presets` (the Table 2 controllers, the
polynomials printed beside it), which is upstream and must not import the experiments, and
:mod:`lfckit.experiments.paper` (the cases, the comparison tables). Reading the file by its
path inside the ``lfckit`` package imports nothing of ``lfckit.experiments``.
"""

from __future__ import annotations

import copy
import json
import math
import re
from functools import lru_cache
from importlib import resources
from typing import Any

from lfckit.errors import ConfigError

__all__ = ["cell_value", "paper_tables", "parse_cell", "parse_polynomial", "parse_vector"]

_DATA = ("experiments", "data", "paper_tables.json")


@lru_cache(maxsize=1)
def _tables_text() -> str:
    return resources.files("lfckit").joinpath(*_DATA).read_text(encoding="utf-8")


def paper_tables() -> dict[str, Any]:
    """The transcribed paper (a fresh deep copy of ``experiments/data/paper_tables.json``).

    Returns
    -------
    dict
        ``{"format", "source", "notes", "tables": {"1", "2", "sec5", "3", "4", "5", "6",
        "A.2", "B.1"}, "text": {"sec6", "case5"}, "misprints": [...]}``; cells are the
        printed strings.
    """
    return copy.deepcopy(json.loads(_tables_text()))


_NUM = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_MISSING_E = re.compile(r"^([+-]?\d+\.?\d*)([+-]\d{2})$")


def parse_cell(text: str) -> float | None:
    """Number of a printed cell (before the column scale).

    Parameters
    ----------
    text : str
        The printed cell: ``"6.71"``, ``"2.907e-04"``, ``"30>"`` (not settled within 30 s),
        ``"N.O"`` (not observed), or the misprinted ``"6.394-04"`` (an exponent without its
        ``e``; read as ``6.394e-04``).

    Returns
    -------
    float or None
        ``math.inf`` for ``"30>"``; None for ``"N.O"`` and empty cells.

    Raises
    ------
    ConfigError
        For a string that is none of these.

    Examples
    --------
    >>> parse_cell("6.394-04"), parse_cell("30>"), parse_cell("N.O")
    (0.0006394, inf, None)
    """
    s = text.strip()
    if s in ("", "N.O", "-"):
        return None
    if s.endswith(">"):
        return math.inf
    if _NUM.match(s):
        return float(s)
    m = _MISSING_E.match(s)
    if m:
        return float(f"{m.group(1)}e{m.group(2)}")
    raise ConfigError(f"cannot read the printed cell {text!r} as a number", field="cell")


def cell_value(table: str, row: str, col: str) -> float | None:
    """Number of one cell of Table 3, 4, 5 or 6 in SI units (Hz, pu, s), column scale applied.

    Parameters
    ----------
    table : {"3", "4", "5", "6"}
    row : str
        Row key (``"PID"``, ``"case3.IAE"``, ``"Tg1+25"`` …).
    col : str
        Column key (``"min"``, ``"df1.OS"``, ``"CDM-OPT"``, ``"PID.ITSE"`` …).

    Returns
    -------
    float or None
        As :func:`parse_cell`, times the column's scale when finite.

    Raises
    ------
    ConfigError
        The table has no such cell.
    """
    t = paper_tables()["tables"][table]
    try:
        printed = t["rows"][row][t["columns"].index(col)]
    except (KeyError, ValueError):
        raise ConfigError(f"Table {table} has no cell ({row!r}, {col!r})", field="cell") from None
    v = parse_cell(printed)
    if v is None or math.isinf(v):
        return v
    scale = t.get("scale", 1.0)
    if isinstance(scale, dict):
        scale = scale[col.split(".")[-1]]
    return v * scale


_TERM = re.compile(r"([+-]?\d*\.?\d+)\s*(S(\^(\d+))?)?", re.IGNORECASE)


def parse_polynomial(text: str) -> list[float]:
    """Coefficients (descending powers) of a printed polynomial.

    Parameters
    ----------
    text : str
        As printed, in any term order, spaces allowed: ``"2.0318S+0.0014S^2"``,
        ``"0.005334 S^4+0.805 S^3+0.1739 S^2+0.348 S"``.

    Returns
    -------
    list of float
        ``[a_n, ..., a_0]`` (missing powers are 0).

    Raises
    ------
    ConfigError
        For a string that is not a sum of terms ``c``, ``cS`` or ``cS^k``.

    Examples
    --------
    >>> parse_polynomial("2.0318S+0.0014S^2")
    [0.0014, 2.0318, 0.0]
    """
    coeffs: dict[int, float] = {}
    pos = 0
    s = text.replace(" ", "")
    while pos < len(s):
        m = _TERM.match(s, pos)
        if not m or m.end() == pos:
            raise ConfigError(f"cannot read the polynomial {text!r}", field="polynomial")
        power = 0 if m.group(2) is None else int(m.group(4) or 1)
        coeffs[power] = coeffs.get(power, 0.0) + float(m.group(1))
        pos = m.end()
    if not coeffs:
        raise ConfigError(f"cannot read the polynomial {text!r}", field="polynomial")
    n = max(coeffs)
    return [coeffs.get(k, 0.0) for k in range(n, -1, -1)]


_VECTOR = re.compile(r"^\[\s*([^\[\]]*?)\s*\]$")
_SEP = re.compile(r"\s*,\s*|\s+")


def parse_vector(text: str) -> list[float]:
    """Numbers of a printed vector such as ``"[25.33, 0.01, 17.62, 9.88, 29.98]"``.

    Commas or blanks separate the entries, so the misprint ``"[25.33, 0.01 17.62, …]"``
    (Table 2, a comma missing) reads as printed.

    Raises
    ------
    ConfigError
        For a string that is not ``[`` numbers ``]``.

    Examples
    --------
    >>> parse_vector("[25.33, 0.01 17.62, 9.88, 29.98]")
    [25.33, 0.01, 17.62, 9.88, 29.98]
    """
    m = _VECTOR.match(text.strip())
    parts = _SEP.split(m.group(1)) if m and m.group(1) else []
    if not parts or not all(_NUM.match(p) for p in parts):
        raise ConfigError(f"cannot read the vector {text!r}", field="vector")
    return [float(p) for p in parts]
