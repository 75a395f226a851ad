"""Parameter sweeps: run many variants of one case as one batch (``lfckit simulate --sweep``).

A sweep CSV has a header of parameter addresses (:mod:`lfckit.config.address`: ``kp1``,
``kb0[2]``, ``Tg2``, ``Tw1.2``, ``gamma[3]``, ``K[1.1]`` …) and one row of values per variant.
"""

from __future__ import annotations

import csv
import io
from dataclasses import replace
from pathlib import Path
from typing import Any

from lfckit.config import limits
from lfckit.config.address import Address, apply_values, parse_address
from lfckit.config.case import Case
from lfckit.errors import ConfigError

__all__ = ["apply_parameters", "read_sweep", "run_sweep"]


def apply_parameters(case: Case, values: dict[str, float], *, source: str | None = None) -> Case:
    """A copy of ``case`` with parameters set, e.g. ``{"kp1": 3.9, "Tg2": 0.07}``.

    Every key is a parameter address (:mod:`lfckit.config.address`): a controller parameter
    per area (``kp1``, ``kb0[1]``), shared (``tau``) or a vector component (``gamma[3]``); an
    area parameter (``D2``, ``Tg2``); a unit parameter (``Tw1`` = Tw of every unit of area 1
    that has it, ``Tw1.2`` = of its unit 2) or a device parameter (``K[1.1]``). A key without
    an area sets every area. The values are set in the order given.

    Raises
    ------
    ConfigError
        ``column '<key>': <reason>`` for an unknown name, an index the name does not take, a
        value that is not finite or one the model rejects.
    """
    addrs: dict[Address, tuple[str, float]] = {}
    for name, value in values.items():
        try:
            addr = parse_address(name, case)
        except ConfigError as exc:
            raise ConfigError(f"column {name!r}: {exc.reason}", source=source) from None
        if addr in addrs:
            raise ConfigError(
                f"columns {addrs[addr][0]!r} and {name!r} set the same parameter", source=source
            )
        addrs[addr] = (name, value)
    system, ctrl = apply_values(
        case.system,
        case.controller,
        {a: v for a, (_, v) in addrs.items()},
        labels={a: f"column {n!r}" for a, (n, _) in addrs.items()},
        source=source,
    )
    return replace(case, system=system, controller=ctrl)


def read_sweep(path: str | Path) -> list[dict[str, float]]:
    """Read a sweep CSV (header of parameter names, one row per variant)."""
    p = Path(path)
    raw = limits.read_bounded(p, limit=limits.MAX_CSV_BYTES, what="CSV")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"not UTF-8 text (byte {exc.start})", source=str(p)) from None
    reader = csv.reader(io.StringIO(text, newline=""))
    rows: list[list[str]] = []
    try:
        for r in reader:
            if any(c.strip() for c in r):
                rows.append(r)
            if len(rows) > limits.MAX_SWEEP_ROWS + 1:
                raise ConfigError(
                    f"more than {limits.MAX_SWEEP_ROWS} data rows "
                    "(lfckit.config.limits.MAX_SWEEP_ROWS)",
                    source=str(p),
                )
    except csv.Error as exc:  # a field over csv's limit, a NUL byte
        raise ConfigError(
            f"line {reader.line_num}: not a valid CSV row ({exc})", source=str(p)
        ) from None
    if len(rows) < 2:
        raise ConfigError("needs a header row and at least one data row", source=str(p))
    head = [h.strip() for h in rows[0]]
    if len(set(head)) != len(head):
        raise ConfigError("duplicate column names in the header", source=str(p))
    out = []
    for k, r in enumerate(rows[1:], start=2):
        if len(r) != len(head):
            raise ConfigError(
                f"line {k} has {len(r)} values, the header has {len(head)}", source=str(p)
            )
        try:
            vals = [float(c) for c in r]
        except ValueError:
            raise ConfigError(f"line {k}: every value must be a number", source=str(p)) from None
        out.append(dict(zip(head, vals, strict=True)))
    return out


def run_sweep(case: Case, path: str | Path) -> list[dict[str, Any]]:
    """Simulate every row of a sweep CSV as one batch; one ``--json`` object per row."""
    from lfckit.api import simulate_batch

    rows = read_sweep(path)
    cases = [apply_parameters(case, r, source=str(path)) for r in rows]
    results = simulate_batch(cases)
    out = []
    for row, res in zip(rows, results, strict=True):
        d = res.to_dict()
        d["parameters"] = row
        out.append(d)
    return out
