"""Per-iteration records of an optimization run.

An :class:`IterationRecord` is written once per completed iteration (iteration 0 is the initial
population); a :class:`History` is the immutable sequence of them that results carry.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING, overload

import numpy as np

if TYPE_CHECKING:  # pragma: no cover - typing only
    import pandas as pd

__all__ = ["History", "IterationRecord"]


@dataclass(frozen=True, slots=True)
class IterationRecord:
    """What one completed iteration of an optimizer produced.

    Parameters
    ----------
    iteration : int
        0 for the initial population, then 1, 2, ..., ``max_iter``.
    best : float
        Best (lowest) cost found so far in the run, this iteration included.
    mean : float
        Mean of the costs evaluated during this iteration.
    nfev : int
        Objective evaluations (candidates) so far in the run, this iteration included.
    time : float, s
        Wall time since the optimizer was constructed. The only field that is not reproducible
        from the seed.
    """

    iteration: int
    best: float
    mean: float
    nfev: int
    time: float


class History(Sequence[IterationRecord]):
    """Immutable sequence of :class:`IterationRecord`, one per completed iteration.

    Parameters
    ----------
    records : iterable of IterationRecord
        In iteration order.

    Examples
    --------
    >>> h = History([IterationRecord(0, 3.0, 5.0, 50, 0.01),
    ...              IterationRecord(1, 2.0, 4.0, 99, 0.02)])
    >>> h.best.tolist()
    [3.0, 2.0]
    >>> len(h), h[-1].nfev
    (2, 99)
    """

    __slots__ = ("_records",)

    def __init__(self, records: Sequence[IterationRecord] = ()) -> None:
        self._records: tuple[IterationRecord, ...] = tuple(records)

    @overload
    def __getitem__(self, index: int) -> IterationRecord: ...

    @overload
    def __getitem__(self, index: slice) -> History: ...

    def __getitem__(self, index: int | slice) -> IterationRecord | History:
        if isinstance(index, slice):
            return History(self._records[index])
        return self._records[index]

    def __len__(self) -> int:
        return len(self._records)

    def __iter__(self) -> Iterator[IterationRecord]:
        return iter(self._records)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, History):
            return NotImplemented
        return self._records == other._records

    def __hash__(self) -> int:
        return hash(self._records)

    def __repr__(self) -> str:
        if not self._records:
            return "History([])"
        last = self._records[-1]
        return f"History({len(self)} iterations, best={last.best:.6g}, nfev={last.nfev})"

    def _column(self, name: str, dtype: type) -> np.ndarray:
        return np.array([getattr(r, name) for r in self._records], dtype=dtype)

    @property
    def iteration(self) -> np.ndarray:
        """Iteration numbers, ``(n,)`` int."""
        return self._column("iteration", np.int64)

    @property
    def best(self) -> np.ndarray:
        """Best-so-far cost per iteration (the convergence curve), ``(n,)`` float."""
        return self._column("best", np.float64)

    @property
    def mean(self) -> np.ndarray:
        """Mean cost of each iteration's evaluations, ``(n,)`` float."""
        return self._column("mean", np.float64)

    @property
    def nfev(self) -> np.ndarray:
        """Cumulative evaluations per iteration, ``(n,)`` int."""
        return self._column("nfev", np.int64)

    @property
    def time(self) -> np.ndarray:
        """Wall time per iteration, s, ``(n,)`` float."""
        return self._column("time", np.float64)

    def to_dicts(self) -> list[dict[str, float | int]]:
        """Return the records as plain dicts (JSON-friendly)."""
        return [asdict(r) for r in self._records]

    def to_pandas(self) -> pd.DataFrame:
        """Return the history as a :class:`pandas.DataFrame`, one row per iteration.

        Columns are ``iteration, best, mean, nfev, time``. pandas is imported on call only.
        """
        import pandas as pd

        columns = [f.name for f in fields(IterationRecord)]
        return pd.DataFrame(
            {
                c: self._column(c, np.int64 if c in ("iteration", "nfev") else np.float64)
                for c in columns
            },
            columns=columns,
        )
