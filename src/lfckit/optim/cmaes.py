"""CMA-ES through the ``cma`` package's ask/tell interface, with bounds.

References
----------
N. Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772; the ``cma`` package
(``cma.CMAEvolutionStrategy``, options ``bounds``, ``popsize``, ``randn``).
"""

from __future__ import annotations

import math
from types import MappingProxyType
from typing import Any

import numpy as np

from lfckit.errors import ConfigError
from lfckit.optim._checks import check_real
from lfckit.optim.base import Optimizer

__all__ = ["CMAES"]


class CMAES(Optimizer):
    """Covariance matrix adaptation evolution strategy (``cma.CMAEvolutionStrategy``).

    Parameters
    ----------
    lower, upper, pop_size, max_iter, rng
        See :class:`~lfckit.optim.base.Optimizer`. ``popsize = pop_size`` (cma's own default
        would be ``4 + 3 ln d``; 50 keeps the comparison with the paper's budget fair).
    sigma0 : float, default 0.3
        Initial step size, as a fraction of the box (the search runs in the unit cube, see
        Notes).
    x0 : array_like, optional
        Initial mean in the units of x; default: uniform in the box, drawn from ``rng``.

    Notes
    -----
    cma searches in normalised coordinates ``u = (x - lower) / (upper - lower)`` with its
    ``bounds=[0, 1]`` option (boundary handler ``BoundTransform``: every solution cma returns
    lies in the box, and the distribution adapts in the unbounded genotype space); we map back
    to x. All randomness comes from ``rng`` through cma's ``randn`` option (so cma never seeds
    or reads ``numpy.random``'s global state for sampling; its ``seed`` option is disabled).
    cma's own termination criteria (``tolfun``, ``tolx``, ...) are switched off or ignored:
    runs use the fixed budget. There is no separate initial population: iteration 0 is cma's
    first generation. Evaluations: ``pop_size (max_iter + 1)``.
    """

    name = "cmaes"
    defaults = MappingProxyType({"sigma0": 0.3, "x0": None})
    #: cma needs at least 3 (its tell refuses 2 without mirrors)
    min_pop_size = 3

    def _check_options(self, options: dict[str, Any]) -> dict[str, Any]:
        options["sigma0"] = check_real("options.sigma0", options["sigma0"], low=0.0, low_open=True)
        x0 = options["x0"]
        if x0 is not None:
            try:
                arr = np.array(x0, dtype=np.float64, ndmin=1)
            except (TypeError, ValueError):
                raise ConfigError(
                    f"must be a vector of numbers, got {x0!r}", field="options.x0"
                ) from None
            if arr.shape != (self.dim,) or not np.all((arr >= self.lower) & (arr <= self.upper)):
                raise ConfigError(
                    f"must have {self.dim} entries inside the bounds, got {x0!r}",
                    field="options.x0",
                )
            options["x0"] = tuple(float(v) for v in arr)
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
        import cma  # local import: keep `import lfckit` light

        self._cma_version = str(cma.__version__)
        x0 = self.options["x0"]
        if x0 is None:
            u0 = self.rng.random(self.dim)
        else:
            u0 = (np.asarray(x0) - self.lower) / self.span
        rng_ = self.rng

        def randn(*shape: int) -> np.ndarray:
            return rng_.standard_normal(shape)

        opts = {
            "bounds": [0.0, 1.0],
            "popsize": self.pop_size,
            "randn": randn,
            "seed": math.nan,
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
            "maxiter": math.inf,
            "maxfevals": math.inf,
            "tolfun": 0.0,
            "tolfunhist": 0.0,
            "tolx": 0.0,
            "tolstagnation": 2**62,
            "tolflatfitness": 2**62,
            "CMA_mirrors": 0,
        }
        self._es = cma.CMAEvolutionStrategy(u0.tolist(), self.options["sigma0"], opts)
        self._u: list[np.ndarray] | None = None

    def _versions(self) -> dict[str, str]:
        return {**super()._versions(), "cma": self._cma_version}

    def _stats(self) -> dict[str, Any]:
        return {"sigma": float(self._es.sigma), "countiter": int(self._es.countiter)}

    def _ask(self) -> np.ndarray:
        self._u = self._es.ask()
        u = np.asarray(self._u, dtype=np.float64)
        return self.lower + u * self.span

    def _tell(self, x: np.ndarray, f: np.ndarray) -> bool:
        assert self._u is not None
        self._es.tell(self._u, f.tolist())
        self._u = None
        return True
