"""Validation of optimizer arguments (bounds, sizes, options) and the one source of randomness.

Every failure raises :class:`lfckit.errors.ConfigError` naming the field, the value received and
what was expected.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from numbers import Integral, Real
from typing import Any

import numpy as np

from lfckit.errors import ConfigError

__all__ = [
    "SeedRecord",
    "check_bounds",
    "check_choice",
    "check_int",
    "check_real",
    "resolve_rng",
    "unknown_keys",
]

SeedRecord = int | tuple[int, ...] | dict[str, Any] | None


def check_bounds(lower: Any, upper: Any) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(lower, upper)`` as read-only float64 vectors after checking them.

    Raises
    ------
    ConfigError
        Unless both are 1-D, non-empty, of the same length, finite, and ``lower < upper``
        element-wise.
    """
    out = []
    for name, value in (("lower", lower), ("upper", upper)):
        try:
            arr = np.array(value, dtype=np.float64, ndmin=1)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"must be a vector of numbers, got {value!r}", field=name) from exc
        if arr.ndim != 1 or arr.size == 0:
            raise ConfigError(f"must be a non-empty 1-D vector, got shape {arr.shape}", field=name)
        if not np.all(np.isfinite(arr)):
            raise ConfigError(
                f"must be finite (metaheuristics sample inside the box), got {arr.tolist()}",
                field=name,
            )
        out.append(arr)
    lo, hi = out
    if lo.shape != hi.shape:
        raise ConfigError(
            f"lower has {lo.size} entries but upper has {hi.size}; they must match",
            field="bounds",
        )
    bad = np.flatnonzero(~(lo < hi))
    if bad.size:
        i = int(bad[0])
        raise ConfigError(
            f"lower < upper is required for every variable; variable {i} has "
            f"lower={lo[i]!r} >= upper={hi[i]!r}",
            field="bounds",
        )
    lo.setflags(write=False)
    hi.setflags(write=False)
    return lo, hi


def check_int(
    name: str, value: Any, *, minimum: int | None = None, maximum: int | None = None
) -> int:
    """Return ``value`` as int if it is an integer (not bool) within ``[minimum, maximum]``."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ConfigError(f"must be an integer, got {value!r}", field=name)
    value = int(value)
    if minimum is not None and value < minimum:
        raise ConfigError(f"must be >= {minimum}, got {value}", field=name)
    if maximum is not None and value > maximum:
        raise ConfigError(f"must be <= {maximum}, got {value}", field=name)
    return value


def check_real(
    name: str,
    value: Any,
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Return ``value`` as float if it is a finite real number inside the given interval."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ConfigError(f"must be a real number, got {value!r}", field=name)
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(f"must be finite, got {value!r}", field=name)
    too_low = value <= low if low_open else value < low
    too_high = value >= high if high_open else value > high
    if too_low or too_high:
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise ConfigError(f"must be in {lb}{low}, {high}{rb}, got {value!r}", field=name)
    return value


def check_choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices`` (exact match)."""
    choices = tuple(choices)
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(
            f"must be one of {', '.join(repr(c) for c in choices)}; got {value!r}", field=name
        )
    return value


def unknown_keys(owner: str, given: Mapping[str, Any], known: Iterable[str]) -> None:
    """Raise if ``given`` has keys outside ``known``, listing the valid ones."""
    known = tuple(known)
    extra = sorted(set(given) - set(known))
    if extra:
        valid = ", ".join(sorted(known)) if known else "(none)"
        raise ConfigError(
            f"unknown option(s) {', '.join(repr(k) for k in extra)} for {owner}; "
            f"valid options: {valid}",
            field="options",
        )


def resolve_rng(rng: Any) -> tuple[np.random.Generator, SeedRecord]:
    """Turn anything :func:`numpy.random.default_rng` accepts into a Generator and a record.

    Parameters
    ----------
    rng : None, int, sequence of int, SeedSequence, BitGenerator or Generator
        ``None`` draws fresh OS entropy *and records it*, so the run can be repeated.

    Returns
    -------
    generator : numpy.random.Generator
        The only source of randomness of the run.
    seed : int, tuple of int, dict or None
        What reproduces the run through ``default_rng(seed)`` (a dict with ``entropy`` and
        ``spawn_key`` for a spawned SeedSequence); ``None`` when a Generator or BitGenerator was
        passed in, whose seed cannot be recovered.
    """
    if isinstance(rng, np.random.Generator):
        return rng, None
    if isinstance(rng, np.random.BitGenerator):
        return np.random.Generator(rng), None
    if isinstance(rng, bool):
        raise ConfigError(f"must be a seed or a numpy Generator, got {rng!r}", field="rng")
    if isinstance(rng, np.random.SeedSequence):
        seq = rng
    else:
        try:
            seq = np.random.SeedSequence(rng)
        except (TypeError, ValueError) as exc:
            raise ConfigError(
                f"must be None, a non-negative int (or sequence of them), a SeedSequence, "
                f"a BitGenerator or a Generator; got {rng!r} ({exc})",
                field="rng",
            ) from exc
    entropy = seq.entropy
    if isinstance(entropy, Integral):
        record: SeedRecord = int(entropy)
    else:
        record = tuple(int(e) for e in entropy)
    if seq.spawn_key:
        record = {"entropy": record, "spawn_key": tuple(int(k) for k in seq.spawn_key)}
    return np.random.Generator(np.random.PCG64(seq)), record
