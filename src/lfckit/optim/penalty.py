"""Finite penalty for non-finite costs (unstable or diverging candidates)."""

from __future__ import annotations

import math

import numpy as np

from lfckit.optim._checks import check_real

__all__ = ["Penalty"]


class Penalty:
    """Replace NaN and ±inf costs by a finite penalty, counting the replacements.

    Parameters
    ----------
    value : float, optional
        A fixed penalty. If omitted the penalty adapts (see Notes).
    factor : float
        Multiplier of the adaptive penalty, > 1.
    floor : float
        Smallest adaptive penalty.

    Notes
    -----
    The adaptive penalty is

        P = max(floor, factor * max |f|)

    where the max runs over every *finite* cost this object has seen (this batch included).
    So a penalised candidate ranks worse than every finite candidate seen so far, its cost is
    never NaN, and the penalty does not depend on the problem's units. ``-inf`` is treated like
    the others: a cost of ``-inf`` is a broken evaluation, not a great candidate.

    Examples
    --------
    >>> p = Penalty()
    >>> costs, n = p(np.array([1.0, np.nan, 3.0, np.inf]))
    >>> costs.tolist(), n
    ([1.0, 10000000000.0, 3.0, 10000000000.0], 2)
    >>> p.count
    2
    """

    def __init__(
        self, value: float | None = None, *, factor: float = 10.0, floor: float = 1e10
    ) -> None:
        self.value = None if value is None else check_real("penalty", value)
        self.factor = check_real("penalty.factor", factor, low=1.0, low_open=True)
        self.floor = check_real("penalty.floor", floor)
        self.count = 0
        self._max_abs = 0.0

    def __call__(self, costs: np.ndarray) -> tuple[np.ndarray, int]:
        """Return ``(costs with non-finite entries replaced, number replaced)``."""
        f = np.array(costs, dtype=np.float64)
        finite = np.isfinite(f)
        if np.any(finite):
            self._max_abs = max(self._max_abs, float(np.max(np.abs(f[finite]))))
        n_bad = int(f.size - np.count_nonzero(finite))
        if n_bad:
            f[~finite] = self.current
            self.count += n_bad
        return f, n_bad

    @property
    def current(self) -> float:
        """The penalty a non-finite cost would get now."""
        if self.value is not None:
            return self.value
        p = max(self.floor, self.factor * self._max_abs)
        return p if math.isfinite(p) else float(np.finfo(np.float64).max)
