"""Numbers as the report writes them: one formatter per kind, so every number is computed.

The report, its Assumptions and the figure captions format the numbers they are given with
these functions; none of them types a number into its text.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence

__all__ = [
    "g",
    "number_word",
    "pct",
    "per_minute",
    "per_sixty",
    "power_of_ten",
    "ranges",
    "scale_changes",
    "sci",
    "window_text",
]

_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def g(v: float | None, d: int = 4) -> str:
    """``v`` with ``d`` significant digits (``—`` for None, ``∞`` for inf).

    Examples
    --------
    >>> g(0.035504), g(None), g(float("inf"))
    ('0.0355', '—', '∞')
    """
    if v is None:
        return "—"
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    return f"{v:.{d}g}"


def pct(v: float | None) -> str:
    """A relative deviation as a percentage with two decimals (``—`` for None).

    Examples
    --------
    >>> pct(0.0131)
    '1.31 %'
    """
    return "—" if v is None else f"{100 * v:.2f} %"


def sci(v: float, d: int = 2) -> str:
    """Scientific notation as in running text: ``1e4``, ``4.8e5``, ``1e-5``.

    Examples
    --------
    >>> sci(1e4), sci(480000.0), sci(1e-5)
    ('1e4', '4.8e5', '1e-5')
    """
    m, e = f"{v:.{d - 1}e}".split("e")
    m = m.rstrip("0").rstrip(".")
    return f"{m}e{int(e)}"


def number_word(n: int) -> str:
    """A small count in words (``5`` -> ``"five"``), larger ones as digits."""
    return _WORDS[n] if 0 <= n < len(_WORDS) else str(n)


def power_of_ten(scale: float) -> str:
    """``1e-3`` -> ``"10⁻³"`` (a column unit of the paper).

    Raises
    ------
    ValueError
        ``scale`` is not a power of ten.
    """
    k = round(math.log10(scale))
    if not math.isclose(10.0**k, scale, rel_tol=1e-12):
        raise ValueError(f"expected a power of ten, got {scale!r}")
    return "10" + str(k).translate(_SUPERSCRIPT)


def window_text(window: Sequence[float]) -> str:
    """``(0.0, 30.0)`` -> ``"0–30 s"``."""
    return f"{window[0]:g}–{window[1]:g} s"


def ranges(ks: Iterable[int]) -> str:
    """``[3, 4, 5]`` -> ``"3–5"``, ``[3, 5]`` -> ``"3, 5"``."""
    s = sorted(ks)
    if len(s) > 2 and s == list(range(s[0], s[-1] + 1)):
        return f"{s[0]}–{s[-1]}"
    return ", ".join(str(k) for k in s)


def scale_changes(scales: Iterable[float]) -> str:
    """Scale factors as changes: ``(0.5, 0.75, 1, 1.25, 1.5)`` -> ``"0, ±25 %, ±50 %"``."""
    changes = sorted({round(abs(s - 1) * 100, 6) for s in scales})
    return ", ".join("0" if c == 0 else f"±{c:g} %" for c in changes)


_PER_MINUTE = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*%\s*per minute\s*$")


def per_minute(printed: str) -> str:
    """The paper's ``"10% per minute"`` written ``"10 %/min"``."""
    m = _PER_MINUTE.match(printed)
    return f"{m.group(1)} %/min" if m else printed


def per_sixty(rate: float) -> str:
    """A rate in pu/s written per minute over 60: ``0.00167`` -> ``"0.1/60"``."""
    return f"{rate * 60:.6g}/60"
