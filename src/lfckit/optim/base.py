"""The ask/tell interface every lfckit optimizer implements.

An optimizer proposes a whole population with :meth:`Optimizer.ask`, the caller evaluates it as
one batch (one call of a batch simulator), and hands the costs back with :meth:`Optimizer.tell`.
The optimizer never calls the objective itself, so parallelism and caching stay with the caller
(STYLE rule 6), and all randomness comes from the one ``rng`` (rule 7).

Iterations
----------
Iteration 0 evaluates the initial population (``pop_size`` candidates, uniform in the bounds for
every algorithm except CMA-ES, whose iteration 0 is its first sampled generation). Iterations
1..``max_iter`` follow; :attr:`Optimizer.done` turns True after iteration ``max_iter``. One
iteration is normally one ask/tell pair, but an algorithm may split it into several batches (the
optional sequential WCA asks one candidate at a time); :meth:`Optimizer.tell` returns the
:class:`~lfckit.optim.history.IterationRecord` when an iteration completes, else ``None``.

The number of rows of ``ask()`` is ``pop_size`` for the initial population and may be smaller
afterwards when an algorithm does not re-evaluate members it keeps (WCA: the sea, so
``pop_size - 1``; GA: the elite, so ``pop_size - elite_count``). Callers must use
``len(x)``.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from lfckit.errors import ConfigError
from lfckit.optim._checks import check_bounds, check_int, resolve_rng, unknown_keys
from lfckit.optim.history import History, IterationRecord
from lfckit.optim.result import OptimizeResult

__all__ = ["Optimizer"]


#: sane upper limits of a population and of an iteration budget (a larger value is a typo)
MAX_POP_SIZE = 1_000_000
MAX_ITER = 10_000_000


class Optimizer(ABC):
    """Abstract bound-constrained minimizer with an ask/tell interface.

    Parameters
    ----------
    lower, upper : array_like, shape (d,)
        Finite bounds with ``lower < upper``; every candidate from :meth:`ask` lies in
        ``[lower, upper]`` (closed box).
    pop_size : int
        Population size (the paper's N_pop = 50 for every algorithm).
    max_iter : int
        Iterations after the initial population (the paper's Max-it = 50).
    rng : None, int, SeedSequence, BitGenerator or Generator, optional
        Anything :func:`numpy.random.default_rng` accepts. The same seed gives a bit-identical
        run (every field of the history except ``time``).
    **options
        Algorithm-specific settings; see each subclass's ``defaults``. Unknown names raise
        :class:`~lfckit.errors.ConfigError` listing the valid ones.

    Notes
    -----
    Subclasses implement ``_ask() -> ndarray`` and ``_tell(x, f) -> bool`` (True when the
    iteration is complete) and may override ``_check_options``. The base class validates input,
    clips (a no-op for a correct subclass), counts evaluations, tracks the best point, and writes
    the history.

    Examples
    --------
    >>> import numpy as np
    >>> from lfckit.optim import get_optimizer
    >>> opt = get_optimizer("pso")([-5, -5], [5, 5], pop_size=20, max_iter=30, rng=1)
    >>> while not opt.done:
    ...     x = opt.ask()
    ...     _ = opt.tell(np.sum(x**2, axis=1))
    >>> bool(opt.best_f < 1e-3), opt.history[-1].iteration
    (True, 30)
    """

    #: Registry name.
    name: ClassVar[str] = ""
    #: Default algorithm options (keys are the only valid ``**options``).
    defaults: ClassVar[Mapping[str, Any]] = MappingProxyType({})
    #: Smallest population the algorithm works with.
    min_pop_size: ClassVar[int] = 2

    def __init__(
        self,
        lower: Any,
        upper: Any,
        *,
        pop_size: int,
        max_iter: int,
        rng: Any = None,
        **options: Any,
    ) -> None:
        self.lower, self.upper = check_bounds(lower, upper)
        self.dim: int = int(self.lower.size)
        self.pop_size: int = check_int(
            "pop_size", pop_size, minimum=self.min_pop_size, maximum=MAX_POP_SIZE
        )
        self.max_iter: int = check_int("max_iter", max_iter, minimum=0, maximum=MAX_ITER)
        self.rng, self.seed = resolve_rng(rng)
        unknown_keys(f"algorithm {self.name!r}", options, self.defaults)
        merged = {**self.defaults, **options}
        merged = self._check_options(merged)
        self.options: Mapping[str, Any] = MappingProxyType(merged)
        self.span = self.upper - self.lower
        self._t0 = time.perf_counter()
        self._pending: np.ndarray | None = None
        self._records: list[IterationRecord] = []
        self._nfev = 0
        self._iter_sum = 0.0
        self._iter_count = 0
        self._best_x: np.ndarray | None = None
        self._best_f = np.inf
        self._finished = False

    # ------------------------------------------------------------------ subclass hooks
    def _check_options(self, options: dict[str, Any]) -> dict[str, Any]:
        """Validate and normalise the merged options (override; raise ConfigError)."""
        return options

    @abstractmethod
    def _ask(self) -> np.ndarray:
        """Return the next batch of candidates, shape (n, d), inside the bounds."""

    @abstractmethod
    def _tell(self, x: np.ndarray, f: np.ndarray) -> bool:
        """Take the costs of the last batch; return True when the iteration is complete."""

    def _stats(self) -> dict[str, Any]:
        """Algorithm-specific counters recorded in the result (override)."""
        return {}

    # ------------------------------------------------------------------ public interface
    @property
    def done(self) -> bool:
        """True once iteration ``max_iter`` has been told."""
        return self._finished

    @property
    def nit(self) -> int:
        """Completed iterations after the initial population."""
        return max(len(self._records) - 1, 0)

    @property
    def nfev(self) -> int:
        """Candidates evaluated so far."""
        return self._nfev

    @property
    def best_x(self) -> np.ndarray | None:
        """Best point evaluated so far (a copy), or None before the first tell."""
        return None if self._best_x is None else self._best_x.copy()

    @property
    def best_f(self) -> float:
        """Cost of :attr:`best_x` (``inf`` before the first tell)."""
        return float(self._best_f)

    @property
    def history(self) -> History:
        """Records of the completed iterations."""
        return History(self._records)

    @property
    def stats(self) -> dict[str, Any]:
        """Algorithm-specific counters so far."""
        return self._stats()

    def ask(self) -> np.ndarray:
        """Return the next candidates to evaluate.

        Returns
        -------
        ndarray, shape (n, d)
            A new array (the caller may modify it); every row is inside ``[lower, upper]``.

        Raises
        ------
        RuntimeError
            If the run is done, or ``ask`` is called again before ``tell``.
        """
        if self._finished:
            raise RuntimeError(f"{type(self).__name__} is done (max_iter={self.max_iter})")
        if self._pending is not None:
            raise RuntimeError("ask() called twice without tell(); tell the costs first")
        x = self._ask()
        np.clip(x, self.lower, self.upper, out=x)
        self._pending = x
        return x.copy()

    def tell(self, costs: Any) -> IterationRecord | None:
        """Hand back the costs of the candidates of the last :meth:`ask`.

        Parameters
        ----------
        costs : array_like, shape (n,)
            Finite costs, in the order of the rows of ``ask()``. Replace NaN/inf first
            (:func:`~lfckit.optim.minimize.minimize` does this with a
            :class:`~lfckit.optim.penalty.Penalty`).

        Returns
        -------
        IterationRecord or None
            The record of the iteration this batch completed, else None.
        """
        x = self._pending
        if x is None:
            raise RuntimeError("tell() called without a pending ask()")
        f = np.asarray(costs, dtype=np.float64)
        if f.shape != (x.shape[0],):
            raise ConfigError(
                f"expected {x.shape[0]} costs of shape ({x.shape[0]},) for the asked population "
                f"of shape {x.shape}, got shape {f.shape}",
                field="costs",
            )
        if not np.all(np.isfinite(f)):
            bad = int(np.count_nonzero(~np.isfinite(f)))
            raise ConfigError(
                f"{bad} non-finite cost(s); replace them with a finite penalty before tell() "
                "(lfckit.optim.Penalty, as minimize() does)",
                field="costs",
            )
        f = f.copy()
        self._pending = None
        self._nfev += f.size
        i = int(np.argmin(f))
        if f[i] < self._best_f:
            self._best_f = float(f[i])
            self._best_x = x[i].copy()
        self._iter_sum += float(np.sum(f))
        self._iter_count += f.size
        if not self._tell(x, f):
            return None
        record = IterationRecord(
            iteration=len(self._records),
            best=float(self._best_f),
            mean=self._iter_sum / self._iter_count,
            nfev=self._nfev,
            time=time.perf_counter() - self._t0,
        )
        self._records.append(record)
        self._iter_sum = 0.0
        self._iter_count = 0
        if record.iteration >= self.max_iter:
            self._finished = True
        return record

    def result(
        self, *, success: bool | None = None, message: str | None = None, n_penalized: int = 0
    ) -> OptimizeResult:
        """Package the run so far as an :class:`~lfckit.optim.result.OptimizeResult`."""
        if self._best_x is None:
            raise RuntimeError("no costs told yet; nothing to report")
        if success is None:
            success = self._finished
        if message is None:
            message = (
                f"completed max_iter={self.max_iter} iterations"
                if self._finished
                else f"stopped after {self.nit} of {self.max_iter} iterations"
            )
        x = self._best_x.copy()
        x.setflags(write=False)
        options = {"pop_size": self.pop_size, "max_iter": self.max_iter, **self.options}
        return OptimizeResult(
            x=x,
            fun=float(self._best_f),
            nfev=self._nfev,
            nit=self.nit,
            history=self.history,
            algorithm=self.name,
            options=MappingProxyType(options),
            seed=self.seed,
            success=bool(success),
            message=message,
            n_penalized=int(n_penalized),
            stats=MappingProxyType(self._stats()),
            versions=MappingProxyType(self._versions()),
        )

    def _versions(self) -> dict[str, str]:
        return {"numpy": np.__version__}

    # ------------------------------------------------------------------ helpers
    def _uniform(self, n: int) -> np.ndarray:
        """``n`` points uniform in the box (eq. 27 of the paper for WCA's raining)."""
        return self.lower + self.rng.random((n, self.dim)) * self.span

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(dim={self.dim}, pop_size={self.pop_size}, "
            f"max_iter={self.max_iter}, nit={self.nit}, best_f={self._best_f:.6g})"
        )
