"""Genetic algorithm mirroring the defaults of MATLAB's ``ga`` for a bound-constrained problem.

References
----------
MathWorks, Global Optimization Toolbox documentation: "ga", "Genetic Algorithm Options"
(fitness scaling, selection, reproduction, crossover and mutation options), "How the Genetic
Algorithm Works", "Vary Mutation and Crossover".
"""

from __future__ import annotations

import math
from types import MappingProxyType
from typing import Any

import numpy as np

from lfckit.errors import ConfigError
from lfckit.optim._checks import check_choice, check_int, check_real
from lfckit.optim.base import Optimizer

__all__ = ["GA", "fitness_scaling_rank", "selection_stochastic_uniform"]

_SQRT_EPS = math.sqrt(np.finfo(np.float64).eps)


def fitness_scaling_rank(scores: np.ndarray, n_parents: int) -> np.ndarray:
    """MATLAB ``fitscalingrank``: expectation proportional to ``1/sqrt(rank)``.

    The best score has rank 1; the expectations sum to ``n_parents``. Ties are ranked in
    population order (a stable sort).
    """
    order = np.argsort(scores, kind="stable")
    expectation = np.empty(scores.size)
    expectation[order] = 1.0 / np.sqrt(np.arange(1, scores.size + 1))
    return expectation * (n_parents / expectation.sum())


def selection_stochastic_uniform(
    expectation: np.ndarray, n_parents: int, rng: np.random.Generator
) -> np.ndarray:
    """MATLAB ``selectionstochunif``: equal steps along a line of sections ~ expectation.

    The first step is a uniform number below the step size ``1/n_parents``; each step picks
    the individual whose section it lands on.
    """
    wheel = np.cumsum(expectation) / n_parents
    step = 1.0 / n_parents
    positions = rng.random() * step + step * np.arange(n_parents)
    idx = np.searchsorted(wheel, positions, side="left")
    return np.minimum(idx, expectation.size - 1)


class GA(Optimizer):
    """Real-coded genetic algorithm with MATLAB ``ga``'s default operators.

    Parameters
    ----------
    lower, upper, pop_size, max_iter, rng
        See :class:`~lfckit.optim.base.Optimizer`. MATLAB's default PopulationSize is 50 for
        up to 5 variables and 200 otherwise; the paper uses 50 (our default), and
        MaxGenerations = 50 (MATLAB's default is 100 * nvars).
    elite_count : int, optional
        EliteCount; default ``ceil(0.05 * pop_size)`` (MATLAB's default), 3 for 50.
    crossover_fraction : float, default 0.8
        CrossoverFraction: ``round(0.8 * (pop_size - elite_count))`` children come from
        crossover, the rest of the non-elite children from mutation.
    mutation : {"adaptfeasible", "gaussian"}, default "adaptfeasible"
        ``mutationadaptfeasible`` (MATLAB's default when there are bounds or linear
        constraints -- the paper's case) or ``mutationgaussian`` (MATLAB's default for
        unconstrained problems).
    gaussian_scale, gaussian_shrink : float, default 1.0, 1.0
        Scale and Shrink of ``mutationgaussian``.
    constraint_tolerance : float, default 1e-3
        ConstraintTolerance; a variable within ``max(sqrt(eps), tol)`` of a bound counts as on
        it for the adaptive mutation's tangent directions.

    Notes
    -----
    Generation 0: ``pop_size`` individuals uniform in the bounds (creation uniform; MATLAB
    creates inside the finite bounds). Each later generation, from scores ``s``:

    1. *Fitness scaling* ``fitscalingrank``: expectation ~ ``1/sqrt(rank)``, summing to the
       number of parents ``2 n_xover + n_mut``.
    2. *Selection* ``selectionstochunif`` (stochastic uniform), then the parents are shuffled
       (as MATLAB's ``stepGA`` does; not stated in the documentation).
    3. *Elite*: the ``elite_count`` best survive unchanged and are **not re-evaluated**
       (so ``ask()`` returns ``pop_size - elite_count`` rows).
    4. *Crossover* ``crossoverscattered``: for consecutive parent pairs, a random binary
       vector takes each gene from the first parent where it is 1, else from the second.
    5. *Mutation*:

       - ``adaptfeasible``: a step size ``s`` (1 in generations 1-2; afterwards multiplied by
         4, capped at 1, if the best score improved in the last generation, else divided by 4,
         floored at sqrt(eps)). Directions are a random lower-triangular mesh basis ``B``
         (MADS-like: diagonal ``±1/sqrt(s)``, strictly-lower entries random integers in
         ``[0, 1/sqrt(s)]``, rows and columns permuted) and its negative, plus ``±e_i`` for the
         variables on a bound; they are tried in random order and the first ``x + s d``
         inside the bounds is the child (the parent itself if none is). Steps are in the
         absolute units of x, as in MATLAB. This follows the structure of MATLAB's
         ``mutationadaptfeasible``/``boxdirections``; the MathWorks documentation describes
         it only as "randomly generates directions that are adaptive with respect to the last
         successful or unsuccessful generation ... a direction and step length that satisfies
         bounds", so details such as the feasibility tolerance (we require strictly inside the
         box) are not confirmed.
       - ``gaussian``: ``x + sigma_k N(0, 1)`` per gene with
         ``sigma_k = scale (ub - lb) (1 - shrink k / max_iter)`` at generation ``k`` (linear
         decrease to ``1 - shrink`` of its initial value, as documented), then clipped to the
         bounds (MATLAB would leave the child infeasible; it recommends this mutation only
         without constraints).

    MATLAB's other stopping rules (MaxStallGenerations = 50, FunctionTolerance = 1e-6) are not
    applied: runs use the fixed budget ``max_iter``.

    Evaluations: ``pop_size + max_iter (pop_size - elite_count)``.
    """

    name = "ga"
    defaults = MappingProxyType(
        {
            "elite_count": None,
            "crossover_fraction": 0.8,
            "mutation": "adaptfeasible",
            "gaussian_scale": 1.0,
            "gaussian_shrink": 1.0,
            "constraint_tolerance": 1e-3,
        }
    )
    min_pop_size = 2

    def _check_options(self, options: dict[str, Any]) -> dict[str, Any]:
        elite = options["elite_count"]
        if elite is None:
            elite = math.ceil(0.05 * self.pop_size)
        options["elite_count"] = check_int(
            "options.elite_count", elite, minimum=0, maximum=self.pop_size - 1
        )
        options["crossover_fraction"] = check_real(
            "options.crossover_fraction", options["crossover_fraction"], low=0.0, high=1.0
        )
        check_choice("options.mutation", options["mutation"], ("adaptfeasible", "gaussian"))
        options["gaussian_scale"] = check_real(
            "options.gaussian_scale", options["gaussian_scale"], low=0.0
        )
        options["gaussian_shrink"] = check_real(
            "options.gaussian_shrink", options["gaussian_shrink"], low=0.0, high=1.0
        )
        options["constraint_tolerance"] = check_real(
            "options.constraint_tolerance", options["constraint_tolerance"], low=0.0
        )
        n_rest = self.pop_size - options["elite_count"]
        n_xover = math.floor(options["crossover_fraction"] * n_rest + 0.5)
        if n_xover == 0 and n_rest - n_xover == 0:  # pragma: no cover - guarded above
            raise ConfigError("no children would be created", field="options.elite_count")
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
        self._elite: int = self.options["elite_count"]
        n_rest = self.pop_size - self._elite
        self._n_xover = math.floor(self.options["crossover_fraction"] * n_rest + 0.5)
        self._n_mut = n_rest - self._n_xover
        self._gen = 0
        self._best_by_gen: list[float] = []
        self._step_size = 1.0
        self._tol = max(_SQRT_EPS, self.options["constraint_tolerance"])
        self._x: np.ndarray | None = None
        self._f: np.ndarray | None = None

    @property
    def step_size(self) -> float:
        """Current step size of the adaptive feasible mutation."""
        return self._step_size

    def _stats(self) -> dict[str, Any]:
        return {
            "elite_count": self._elite,
            "n_crossover": self._n_xover,
            "n_mutation": self._n_mut,
            "step_size": self._step_size,
        }

    def _ask(self) -> np.ndarray:
        if self._x is None:
            return self._uniform(self.pop_size)
        assert self._f is not None
        self._gen += 1
        rng = self.rng
        n_parents = 2 * self._n_xover + self._n_mut
        expectation = fitness_scaling_rank(self._f, n_parents)
        parents = selection_stochastic_uniform(expectation, n_parents, rng)
        parents = parents[rng.permutation(n_parents)]
        self._elite_idx = np.argsort(self._f, kind="stable")[: self._elite]
        x = self._x
        a = x[parents[0 : 2 * self._n_xover : 2]]
        b = x[parents[1 : 2 * self._n_xover : 2]]
        mask = rng.random((self._n_xover, self.dim)) < 0.5
        xover = np.where(mask, a, b)
        mut_parents = x[parents[2 * self._n_xover :]]
        if self.options["mutation"] == "adaptfeasible":
            mut = self._mutate_adaptfeasible(mut_parents)
        else:
            mut = self._mutate_gaussian(mut_parents)
        return np.concatenate([xover, mut])

    def _tell(self, x: np.ndarray, f: np.ndarray) -> bool:
        if self._x is None:
            self._x, self._f = x.copy(), f.copy()
        else:
            assert self._f is not None
            idx = self._elite_idx
            self._x = np.concatenate([self._x[idx], x])
            self._f = np.concatenate([self._f[idx], f])
        self._best_by_gen.append(float(np.min(self._f)))
        return True

    # ------------------------------------------------------------------ mutation operators
    def _mutate_gaussian(self, parents: np.ndarray) -> np.ndarray:
        o = self.options
        shrink = 1.0 - o["gaussian_shrink"] * self._gen / max(self.max_iter, 1)
        sigma = o["gaussian_scale"] * self.span * max(shrink, 0.0)
        child = parents + sigma * self.rng.standard_normal(parents.shape)
        return np.clip(child, self.lower, self.upper)

    def _update_step_size(self) -> None:
        if self._gen <= 2:
            self._step_size = 1.0
        elif self._best_by_gen[-1] < self._best_by_gen[-2]:
            self._step_size = min(1.0, self._step_size * 4.0)
        else:
            self._step_size = max(_SQRT_EPS, self._step_size / 4.0)

    def _mesh_basis(self) -> np.ndarray:
        """Random lower-triangular positive-basis generator (columns are directions)."""
        d, rng, s = self.dim, self.rng, self._step_size
        poll = 1.0 / math.sqrt(s)
        lower = np.tril(np.floor((poll + 1.0) * rng.random((d, d))), -1)
        signs = np.sign(rng.random(d) - 0.5)
        signs[signs == 0] = 1.0
        basis = lower + np.diag(poll * signs)
        perm = rng.permutation(d)
        return basis[np.ix_(perm, perm)]

    def _mutate_adaptfeasible(self, parents: np.ndarray) -> np.ndarray:
        self._update_step_size()
        s, lo, hi, tol, rng = self._step_size, self.lower, self.upper, self._tol, self.rng
        eye = np.eye(self.dim)
        children = parents.copy()
        for i, x in enumerate(parents):
            active = (np.abs(x - lo) <= tol) | (np.abs(x - hi) <= tol)
            basis = self._mesh_basis()
            tangent = eye[:, active]
            dirs = np.concatenate([basis, -basis, tangent, -tangent], axis=1).T
            dirs = dirs[rng.permutation(dirs.shape[0])]
            trial = x + s * dirs
            ok = np.flatnonzero(np.all((trial >= lo) & (trial <= hi), axis=1))
            if ok.size:
                children[i] = trial[ok[0]]
        return children
