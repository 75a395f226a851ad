"""Judgements the report states about tuning results: which optimizer is better, which tuned
parameter sits on its search bound.

:func:`compare_optimizers` judges the optimizers of Case 1 by the distribution of their final J
over the runs (median, mean and a rank test), not by the single best run: a Kruskal–Wallis test
over all optimizers and, when it rejects, two-sided Mann–Whitney U tests of the optimizer with
the lowest median against each other one (Holm-corrected). A winner is named only when every
one of those differences is significant at :data:`ALPHA`.

:func:`on_bounds` lists the tuned parameters within :data:`BOUND_RTOL` of the search range of a
bound (an optimum on its bound means the range, not the problem, stopped the search).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "ALPHA",
    "BOUND_RTOL",
    "Bound",
    "OptimizerComparison",
    "compare_optimizers",
    "on_bounds",
]

#: significance level of the optimizer comparison
ALPHA = 0.05
#: a tuned value within BOUND_RTOL × (upper − lower) of a bound is "on the bound"
BOUND_RTOL = 1e-3


@dataclass(frozen=True)
class OptimizerComparison:
    """The outcome of :func:`compare_optimizers`.

    Attributes
    ----------
    median, mean : dict of str to float
        Per optimizer, of the final J (dimensionless).
    runs : dict of str to int
    best : str
        The optimizer with the lowest median (ties: lowest mean).
    kruskal_p : float
        p-value of the Kruskal–Wallis test over all optimizers (``nan`` if it cannot be
        computed: fewer than two optimizers or all values equal).
    pairwise_p : dict of str to float
        Holm-adjusted p-value of the two-sided Mann–Whitney U test of ``best`` against each
        other optimizer (empty when Kruskal–Wallis does not reject).
    winner : str or None
        ``best`` when every difference to it is significant at ``alpha``, else None.
    alpha : float
    """

    median: dict[str, float]
    mean: dict[str, float]
    runs: dict[str, int]
    best: str
    kruskal_p: float
    pairwise_p: dict[str, float]
    winner: str | None
    alpha: float

    @property
    def significant(self) -> bool:
        """A winner is named (the difference is significant)."""
        return self.winner is not None


def _holm(p: Mapping[str, float]) -> dict[str, float]:
    """Holm step-down adjusted p-values (monotone, capped at 1)."""
    order = sorted(p, key=lambda k: p[k])
    m = len(order)
    out: dict[str, float] = {}
    running = 0.0
    for i, k in enumerate(order):
        running = max(running, min(1.0, (m - i) * p[k]))
        out[k] = running
    return {k: out[k] for k in p}


def compare_optimizers(
    finals: Mapping[str, Sequence[float]], *, alpha: float = ALPHA
) -> OptimizerComparison:
    """Compare optimizers by the distribution of their final J (see the module notes).

    Parameters
    ----------
    finals : mapping of str to sequence of float
        Final J of every run, per optimizer (at least one run each).
    alpha : float
        Significance level.

    Returns
    -------
    OptimizerComparison

    Examples
    --------
    >>> tie = {"GA": [0.0116, 0.02, 0.03], "WCA": [0.01161, 0.021, 0.029]}
    >>> compare_optimizers(tie).winner is None
    True
    """
    from scipy import stats

    data = {k: np.asarray(v, dtype=float) for k, v in finals.items() if len(v)}
    if not data:
        raise ValueError("no optimizer has a finished run")
    median = {k: float(np.median(v)) for k, v in data.items()}
    mean = {k: float(np.mean(v)) for k, v in data.items()}
    best = min(data, key=lambda k: (median[k], mean[k]))
    kp = math.nan
    pooled = np.concatenate(list(data.values()))
    if len(data) >= 2 and np.ptp(pooled) > 0:
        kp = float(stats.kruskal(*data.values()).pvalue)
    pairwise: dict[str, float] = {}
    if kp < alpha:
        raw = {
            k: float(stats.mannwhitneyu(data[best], v, alternative="two-sided").pvalue)
            for k, v in data.items()
            if k != best
        }
        pairwise = _holm(raw)
    winner = best if pairwise and all(p < alpha for p in pairwise.values()) else None
    return OptimizerComparison(
        median,
        mean,
        {k: int(v.size) for k, v in data.items()},
        best,
        kp,
        pairwise,
        winner,
        alpha,
    )


@dataclass(frozen=True)
class Bound:
    """A tuned parameter on a bound of its search range.

    Attributes
    ----------
    name : str
    value, lower, upper : float
    side : str
        ``"lower"`` or ``"upper"``.
    """

    name: str
    value: float
    lower: float
    upper: float
    side: str


def on_bounds(
    x: Mapping[str, float],
    bounds: Mapping[str, tuple[float, float]],
    *,
    rtol: float = BOUND_RTOL,
) -> list[Bound]:
    """The parameters of ``x`` within ``rtol × (upper − lower)`` of a bound.

    Parameters
    ----------
    x : mapping of str to float
        Tuned values by parameter name.
    bounds : mapping of str to (float, float)
        ``(lower, upper)`` by parameter name; names without bounds are skipped.
    rtol : float
        Tolerance relative to the width of the range.

    Returns
    -------
    list of Bound
        In the order of ``x``.

    Examples
    --------
    >>> [b.name for b in on_bounds({"kp": 10.0, "ki": 4.0}, {"kp": (0, 10), "ki": (0, 10)})]
    ['kp']
    """
    out = []
    for name, v in x.items():
        if name not in bounds:
            continue
        lo, hi = (float(b) for b in bounds[name])
        tol = rtol * (hi - lo)
        if v <= lo + tol:
            out.append(Bound(name, float(v), lo, hi, "lower"))
        elif v >= hi - tol:
            out.append(Bound(name, float(v), lo, hi, "upper"))
    return out
