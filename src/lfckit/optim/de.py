"""Classic differential evolution, DE/rand/1/bin (Storn & Price 1997), generation-synchronous.

References
----------
R. Storn, K. Price, "Differential evolution - a simple and efficient heuristic for global
optimization over continuous spaces", Journal of Global Optimization 11 (1997) 341-359.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Any

import numpy as np

from lfckit.errors import ConfigError
from lfckit.optim._checks import check_choice, check_real
from lfckit.optim.base import Optimizer

__all__ = ["DE"]


class DE(Optimizer):
    """Differential evolution DE/rand/1/bin or DE/best/1/bin with greedy selection.

    Parameters
    ----------
    lower, upper, pop_size, max_iter, rng
        See :class:`~lfckit.optim.base.Optimizer`.
    F : float, default 0.5
        Differential weight (mutation factor), in (0, 2].
    CR : float, default 0.9
        Crossover probability, in [0, 1].
    variant : {"rand/1/bin", "best/1/bin"}, default "rand/1/bin"
        Base vector: a random member, or the current best.
    dither : bool, default False
        Draw F uniformly from [0.5, 1) once per generation (Das et al.), ignoring ``F``.

    Notes
    -----
    For each target ``i``: three distinct members ``r1, r2, r3 != i`` (``r1`` = best for
    ``best/1/bin``); mutant ``v = x_r1 + F (x_r2 - x_r3)``; binomial crossover takes each
    gene from ``v`` with probability ``CR`` and always at one random index ``j_rand``;
    components of the trial outside the bounds are replaced by a uniform draw inside them (as
    scipy's ``differential_evolution`` does); the trial replaces the target if its cost is
    ``<=`` the target's. All ``pop_size`` trials of a generation are asked as one batch, so
    selection happens once per generation (scipy's ``updating="deferred"``), not immediately.

    Why our own and not pymoo's ``DE``: pymoo 0.6.2 does offer ask/tell
    (``algorithm.setup(problem, termination=..., seed=...)``, ``pop = algorithm.ask()``,
    ``pop.set("F", F)``, ``algorithm.tell(infills=pop)``), but it needs a pymoo ``Problem``,
    seeds its own Generator from an int, and its DE variant adds a polynomial mutation
    (probability 0.1) to every trial, which is not classic DE. These forty lines are classic
    DE, draw only from our ``rng`` and cost a few microseconds per generation.

    Evaluations: ``pop_size (max_iter + 1)``.
    """

    name = "de"
    defaults = MappingProxyType({"F": 0.5, "CR": 0.9, "variant": "rand/1/bin", "dither": False})
    min_pop_size = 4

    def _check_options(self, options: dict[str, Any]) -> dict[str, Any]:
        options["F"] = check_real("options.F", options["F"], low=0.0, high=2.0, low_open=True)
        options["CR"] = check_real("options.CR", options["CR"], low=0.0, high=1.0)
        check_choice("options.variant", options["variant"], ("rand/1/bin", "best/1/bin"))
        if not isinstance(options["dither"], bool):
            raise ConfigError(
                f"must be True or False, got {options['dither']!r}", field="options.dither"
            )
        return options

    def __init__(
        self,
        lower: Any,
        upper: Any,
        *,
        pop_size: int = 50,
        max_iter: int = 50,
        rng: Any = None,
        **options: Any,
    ) -> None:
        super().__init__(lower, upper, pop_size=pop_size, max_iter=max_iter, rng=rng, **options)
        self._x: np.ndarray | None = None
        self._f: np.ndarray | None = None

    def _ask(self) -> np.ndarray:
        if self._x is None:
            return self._uniform(self.pop_size)
        assert self._f is not None
        P, d, rng, o = self.pop_size, self.dim, self.rng, self.options
        # three distinct indices != i per row: the 3 smallest of iid keys, self excluded
        keys = rng.random((P, P))
        np.fill_diagonal(keys, np.inf)
        r = np.argpartition(keys, 2, axis=1)[:, :3]
        base = np.full(P, int(np.argmin(self._f))) if o["variant"] == "best/1/bin" else r[:, 0]
        F = rng.uniform(0.5, 1.0) if o["dither"] else o["F"]
        x = self._x
        mutant = x[base] + F * (x[r[:, 1]] - x[r[:, 2]])
        cross = rng.random((P, d)) < o["CR"]
        cross[np.arange(P), rng.integers(0, d, size=P)] = True
        trial = np.where(cross, mutant, x)
        out = (trial < self.lower) | (trial > self.upper)
        if np.any(out):
            fresh = self._uniform(P)
            trial[out] = fresh[out]
        return trial

    def _tell(self, x: np.ndarray, f: np.ndarray) -> bool:
        if self._x is None:
            self._x, self._f = x.copy(), f.copy()
            return True
        assert self._f is not None
        better = f <= self._f
        self._x[better] = x[better]
        self._f[better] = f[better]
        return True
