"""Particle swarm mirroring MATLAB's ``particleswarm`` (adaptive neighbourhood and inertia).

References
----------
MathWorks, Global Optimization Toolbox documentation: "particleswarm" (options and defaults)
and "Particle Swarm Optimization Algorithm" (algorithm outline, initialization, iteration
steps), after Kennedy & Eberhart (1995), Mezura-Montes & Coello Coello (2011) and Pedersen
(2010); the adaptive rules cite Iadevaia et al. (2010) and Liu, Shin & Kang (2009).
"""

from __future__ import annotations

import math
from types import MappingProxyType
from typing import Any

import numpy as np

from lfckit.errors import ConfigError
from lfckit.optim._checks import check_real
from lfckit.optim.base import Optimizer

__all__ = ["PSO"]


class PSO(Optimizer):
    """Particle swarm optimization with MATLAB ``particleswarm``'s default rules.

    Parameters
    ----------
    lower, upper, pop_size, max_iter, rng
        See :class:`~lfckit.optim.base.Optimizer`. MATLAB's default SwarmSize is
        ``min(100, 10 * nvars)``; the paper uses 50 (our default) and 50 iterations (MATLAB's
        default MaxIterations is ``200 * nvars``).
    self_weight : float, default 1.49
        SelfAdjustmentWeight ``y1``.
    social_weight : float, default 1.49
        SocialAdjustmentWeight ``y2``.
    inertia_range : (float, float), default (0.1, 1.1)
        InertiaRange; both of one sign.
    min_neighbors_fraction : float, default 0.25
        MinNeighborsFraction.
    initial_swarm_span : float, default 2000
        InitialSwarmSpan; initial velocities are uniform in ``[-r, r]`` with
        ``r = min(ub - lb, span)``.

    Notes
    -----
    Initialization: positions uniform in the bounds, velocities uniform in ``[-r, r]``; the
    personal bests ``p`` are the initial positions; neighbourhood size
    ``N = minN = max(2, floor(pop_size * min_neighbors_fraction))``; inertia
    ``W = max(inertia_range)`` (``min`` if the range is negative); stall counter ``c = 0``.

    Each iteration, for all particles at once:

    1. a random neighbourhood per particle: the particle itself and ``N - 1`` distinct others;
       ``g`` = the best personal best among them;
    2. ``v <- W v + y1 u1 .* (p - x) + y2 u2 .* (g - x)`` with ``u1, u2`` uniform vectors of
       length nvars (rows with a non-finite new velocity keep the old one);
    3. ``x <- x + v``; components outside a bound are set to it and their velocity to 0;
    4. evaluate; update personal bests where strictly better;
    5. if the best personal best improved: ``c = max(0, c - 1)``, ``N = minN``; else
       ``c = c + 1``, ``N = min(N + minN, pop_size)``;
    6. if ``c < 2``: ``W = 2 W``; if ``c > 5``: ``W = W / 2``; clamp ``W`` to the range.

    Steps 1-3 are as the MathWorks page states them, except that the page says "a random
    subset S of N particles other than i", which cannot hold once ``N`` reaches SwarmSize; we
    include the particle itself with ``N - 1`` others (so ``N = pop_size`` is the global-best
    topology), as public copies of MathWorks' implementation do. Steps 5-6 follow that
    implementation too (the inertia rule of step 6 applied every iteration after the counter
    update); we could not retrieve the page's wording of these steps to check it against.
    MATLAB's stall-based stopping (MaxStallIterations = 20, FunctionTolerance = 1e-6) is not
    applied: runs use the fixed budget ``max_iter``.

    Evaluations: ``pop_size (max_iter + 1)``.
    """

    name = "pso"
    defaults = MappingProxyType(
        {
            "self_weight": 1.49,
            "social_weight": 1.49,
            "inertia_range": (0.1, 1.1),
            "min_neighbors_fraction": 0.25,
            "initial_swarm_span": 2000.0,
        }
    )
    min_pop_size = 2

    def _check_options(self, options: dict[str, Any]) -> dict[str, Any]:
        options["self_weight"] = check_real("options.self_weight", options["self_weight"])
        options["social_weight"] = check_real("options.social_weight", options["social_weight"])
        rng_ = options["inertia_range"]
        try:
            lo_w, hi_w = (float(v) for v in rng_)
        except (TypeError, ValueError):
            raise ConfigError(
                f"must be a pair of numbers, got {rng_!r}", field="options.inertia_range"
            ) from None
        if not (math.isfinite(lo_w) and math.isfinite(hi_w)) or lo_w > hi_w or (lo_w < 0 < hi_w):
            raise ConfigError(
                f"must be finite (low, high) with low <= high, both of one sign; got {rng_!r}",
                field="options.inertia_range",
            )
        options["inertia_range"] = (lo_w, hi_w)
        options["min_neighbors_fraction"] = check_real(
            "options.min_neighbors_fraction", options["min_neighbors_fraction"], low=0.0, high=1.0
        )
        options["initial_swarm_span"] = check_real(
            "options.initial_swarm_span", options["initial_swarm_span"], low=0.0, low_open=True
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
        o = self.options
        self._w_min, self._w_max = o["inertia_range"]
        self._min_n = max(2, math.floor(self.pop_size * o["min_neighbors_fraction"]))
        self._min_n = min(self._min_n, self.pop_size)
        self._n = self._min_n
        self._w = self._w_max if self._w_min >= 0 else self._w_min
        self._c = 0
        self._x: np.ndarray | None = None
        r = np.minimum(self.span, o["initial_swarm_span"])
        self._v = -r + 2.0 * r * self.rng.random((self.pop_size, self.dim))

    @property
    def inertia(self) -> float:
        """Current inertia W."""
        return self._w

    @property
    def neighborhood_size(self) -> int:
        """Current neighbourhood size N (the particle included)."""
        return self._n

    def _stats(self) -> dict[str, Any]:
        return {"inertia": self._w, "neighborhood_size": self._n, "stall_counter": self._c}

    def _ask(self) -> np.ndarray:
        if self._x is None:
            return self._uniform(self.pop_size)
        P, rng = self.pop_size, self.rng
        if self._n >= P:
            best_nb = np.full(P, int(np.argmin(self._pf)))
        else:
            keys = rng.random((P, P))
            np.fill_diagonal(keys, np.inf)
            others = np.argpartition(keys, self._n - 2, axis=1)[:, : self._n - 1]
            nbrs = np.concatenate([np.arange(P)[:, None], others], axis=1)
            best_nb = nbrs[np.arange(P), np.argmin(self._pf[nbrs], axis=1)]
        u1 = rng.random((P, self.dim))
        u2 = rng.random((P, self.dim))
        o = self.options
        x = self._x
        v_new = (
            self._w * self._v
            + o["self_weight"] * u1 * (self._px - x)
            + o["social_weight"] * u2 * (self._px[best_nb] - x)
        )
        ok = np.all(np.isfinite(v_new), axis=1)
        self._v[ok] = v_new[ok]
        x_new = x + self._v
        bad = ~np.isfinite(x_new)
        x_new[bad] = x[bad]
        below = x_new < self.lower
        above = x_new > self.upper
        x_new = np.clip(x_new, self.lower, self.upper)
        self._v[below | above] = 0.0
        return x_new

    def _tell(self, x: np.ndarray, f: np.ndarray) -> bool:
        if self._x is None:
            self._x = x.copy()
            self._px, self._pf = x.copy(), f.copy()
            self._gbest = float(np.min(f))
            return True
        self._x = x.copy()
        better = f < self._pf
        self._px[better] = x[better]
        self._pf[better] = f[better]
        new_best = float(np.min(self._pf))
        if new_best < self._gbest:
            self._gbest = new_best
            self._c = max(0, self._c - 1)
            self._n = self._min_n
        else:
            self._c += 1
            self._n = min(self._n + self._min_n, self.pop_size)
        if self._c < 2:
            self._w = 2.0 * self._w
        elif self._c > 5:
            self._w = self._w / 2.0
        self._w = min(max(self._w, self._w_min), self._w_max)
        return True
