"""Tune a controller: a :class:`~lfckit.tuning.problem.TuningProblem` × an optimizer → result.

:func:`tune` runs one optimizer on one problem and returns a typed :class:`TuneResult`;
:func:`tune_run` is the picklable ``run_fn`` of :func:`lfckit.studies.run_study` for LFC
tuning studies (the paper's Table 3: optimizers × runs of Case 1).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from lfckit.config.case import Case, load_case
from lfckit.errors import ConfigError
from lfckit.optim.history import History, IterationRecord
from lfckit.optim.minimize import minimize
from lfckit.tuning.problem import TuneSpec, TuningProblem

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from lfckit.studies import RunTask

__all__ = ["TuneResult", "tune", "tune_run"]


def _empty() -> Mapping[str, Any]:
    return MappingProxyType({})


@dataclass(frozen=True)
class TuneResult:
    """Outcome of one tuning run.

    Attributes
    ----------
    x : Mapping of str to float
        Best parameters by name (``gamma1 … gamma5, tau, kb0[1], kb0[2]`` for CDM-OPT).
    fun : float
        Best J (the combined objective of the problem).
    scenario_J : Mapping of str to float
        J of the best candidate per tuning scenario (before weighting).
    fun_check : float or None
        J of the best candidate integrated with the case's own ``[scenario] dt`` when the
        problem tunes with another ``dt`` (None otherwise): a check that the optimizer did not
        exploit the integration error of the coarser tuning step.
    check_dt : float or None, s
    controller : Mapping
        The best controller as the simulator uses it (CDM: explicit ``ac``/``bc``), as JSON.
    parameters : Mapping
        The best controller spec before design (CDM: ``tau``, ``gamma``, ``kb0``), as JSON.
    history : History
        Convergence per iteration (iteration 0 = initial population).
    nfev, nit : int
        Candidates evaluated; iterations after the initial one.
    n_penalized : int
        Evaluations that failed (design impossible or diverged) and got the penalty.
    wall_time : float, s
    optimizer : str
    seed : int, tuple, dict or None
        What reproduces the run (``rng=seed``).
    pop, iters : int
    options : Mapping
        Every optimizer setting, defaults filled in.
    problem : Mapping
        The problem's settings (:meth:`TuningProblem.describe`).
    success : bool
    message : str
    versions : Mapping
        lfckit, numpy, …
    """

    x: Mapping[str, float]
    fun: float
    scenario_J: Mapping[str, float]
    fun_check: float | None
    check_dt: float | None
    controller: Mapping[str, Any]
    parameters: Mapping[str, Any]
    history: History
    nfev: int
    nit: int
    n_penalized: int
    wall_time: float
    optimizer: str
    seed: Any
    pop: int
    iters: int
    options: Mapping[str, Any] = field(default_factory=_empty)
    problem: Mapping[str, Any] = field(default_factory=_empty)
    success: bool = True
    message: str = ""
    versions: Mapping[str, str] = field(default_factory=_empty)

    @property
    def names(self) -> tuple[str, ...]:
        """Variable names in vector order."""
        return tuple(self.x)

    @property
    def x_vector(self) -> np.ndarray:
        """Best parameters as a vector (order of :attr:`names`)."""
        return np.array(list(self.x.values()), dtype=float)

    @property
    def version(self) -> str:
        """The lfckit version that computed the run."""
        return self.versions.get("lfckit", "")

    def to_pandas(self) -> pd.DataFrame:
        """Convergence history as a DataFrame (``iteration, best, mean, nfev, time``)."""
        return self.history.to_pandas()

    def to_dict(self) -> dict[str, Any]:
        """JSON values (``result.json`` of ``lfckit tune``)."""
        return {
            "optimizer": self.optimizer,
            "J": self.fun,
            "x": dict(self.x),
            "scenario_J": _plain(self.scenario_J),
            "J_check": _plain(self.fun_check),
            "check_dt": self.check_dt,
            "parameters": _plain(self.parameters),
            "controller": _plain(self.controller),
            "seed": _plain(self.seed),
            "pop": self.pop,
            "iters": self.iters,
            "options": _plain(self.options),
            "nfev": self.nfev,
            "nit": self.nit,
            "n_penalized": self.n_penalized,
            "wall_time_s": self.wall_time,
            "success": self.success,
            "message": self.message,
            "problem": _plain(self.problem),
            "versions": dict(self.versions),
        }

    def run_output(self) -> dict[str, Any]:
        """What a study's ``run_fn`` returns (see :func:`lfckit.studies.run_study`)."""
        return {
            "fun": self.fun,
            "x": self.x_vector.tolist(),
            "nfev": self.nfev,
            "nit": self.nit,
            "success": self.success,
            "message": self.message,
            "history": self.history,
            "algorithm": self.optimizer,
            "options": _plain(self.options),
            "seed": _plain(self.seed),
            "n_penalized": self.n_penalized,
            "extra": {
                "names": list(self.names),
                "x": dict(self.x),
                "scenario_J": _plain(self.scenario_J),
                "J_check": _plain(self.fun_check),
                "check_dt": self.check_dt,
                "parameters": _plain(self.parameters),
                "controller": _plain(self.controller),
                "wall_time_s": self.wall_time,
                "lfckit": self.version,
            },
        }

    def __repr__(self) -> str:
        return (
            f"TuneResult(optimizer={self.optimizer!r}, J={self.fun:.6g}, nfev={self.nfev}, "
            f"wall_time={self.wall_time:.3g} s, seed={self.seed!r})"
        )


def _plain(v: Any) -> Any:
    """JSON values from mappings, tuples, numpy scalars and arrays."""
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return [_plain(x) for x in v.tolist()]
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


class _Objective:
    """The problem's vectorised objective, counting penalised candidates (picklable)."""

    def __init__(self, problem: TuningProblem) -> None:
        self.problem = problem
        self.n_failed = 0

    def __call__(self, X: np.ndarray) -> np.ndarray:
        c, v = self.problem.scenario_costs_and_violations(X)
        self.n_failed += int(np.count_nonzero(~np.isfinite(c).all(axis=1)))
        return self.problem.combine_costs(c, v)


def _as_problem(obj: Case | TuningProblem | str | Path) -> TuningProblem:
    if isinstance(obj, TuningProblem):
        return obj
    if isinstance(obj, Case):
        return TuningProblem.from_case(obj)
    if isinstance(obj, str | Path):
        return TuningProblem.from_case(load_case(obj))
    raise ConfigError(
        f"expected a Case, a TuningProblem or a case file, got {type(obj).__name__}", field="case"
    )


def _versions() -> dict[str, str]:
    import lfckit

    return {"lfckit": lfckit.__version__, "numpy": np.__version__}


def tune(
    case_or_problem: Case | TuningProblem | str | Path,
    optimizer: str = "wca",
    *,
    seed: Any = 0,
    pop: int = 50,
    iters: int = 50,
    options: Mapping[str, Any] | None = None,
    callback: Callable[[IterationRecord], Any] | None = None,
    check: bool = True,
) -> TuneResult:
    """Tune the controller of a case with one optimizer run.

    Parameters
    ----------
    case_or_problem : Case, TuningProblem or path
        A case with a ``[tune]`` table (or its file / example name), or a built problem.
    optimizer : {"wca", "ga", "pso", "de", "cmaes"}
    seed : int, SeedSequence, … or None
        The one source of randomness (``rng`` of :func:`~lfckit.optim.minimize`); the same
        seed gives the same run.
    pop, iters : int
        Population size and iterations after the initial population (paper: 50 and 50).
    options : mapping, optional
        Optimizer options (unknown keys raise ConfigError).
    callback : callable, optional
        ``callback(record)`` after each iteration; returning True stops the run.
    check : bool
        Re-evaluate the best candidate with the case's own ``dt`` when the problem tunes with
        another one (``TuneResult.fun_check``).

    Returns
    -------
    TuneResult

    Examples
    --------
    >>> from lfckit.tuning.tune import tune
    >>> r = tune("paper-tune-pid", "wca", seed=1, pop=6, iters=2)  # doctest: +SKIP
    >>> r.x["kp1"], r.fun  # doctest: +SKIP
    """
    problem = _as_problem(case_or_problem)
    objective = _Objective(problem)
    t0 = time.perf_counter()
    res = minimize(
        objective,
        problem.lower,
        problem.upper,
        optimizer,
        pop_size=pop,
        max_iter=iters,
        rng=seed,
        callback=callback,
        options=options,
        penalty=problem.penalty,
    )
    wall = time.perf_counter() - t0
    x = np.asarray(res.x, dtype=float)
    per = problem.scenario_costs(x[None, :])[0]
    fun_check = check_dt = None
    case_dt = problem.case.scenario.dt
    if check and not math.isclose(case_dt, problem.dt, rel_tol=1e-12):
        check_dt = float(case_dt)
        fun_check = float(problem.with_dt(case_dt).evaluate(x[None, :])[0])
    try:
        ctrl = problem.controller(x).model_dump(mode="json", exclude_none=True)
        params = problem.spec_of(x).model_dump(mode="json", exclude_none=True)
    except ValueError:  # the best point itself failed (every candidate was penalised)
        ctrl, params = {}, {}
    return TuneResult(
        x=MappingProxyType(problem.as_dict(x)),
        fun=float(res.fun),
        scenario_J=MappingProxyType(
            {n: float(v) for n, v in zip(problem.scenario_names, per, strict=True)}
        ),
        fun_check=fun_check,
        check_dt=check_dt,
        controller=MappingProxyType(ctrl),
        parameters=MappingProxyType(params),
        history=res.history,
        nfev=int(res.nfev),
        nit=int(res.nit),
        n_penalized=objective.n_failed,
        wall_time=wall,
        optimizer=res.algorithm,
        seed=res.seed,
        pop=int(pop),
        iters=int(iters),
        options=MappingProxyType(dict(res.options)),
        problem=MappingProxyType(problem.describe()),
        success=bool(res.success),
        message=res.message,
        versions=MappingProxyType({**_versions(), **dict(res.versions)}),
    )


def _apply_overrides(case: Case, overrides: Mapping[str, Any]) -> Case:
    """Grid overrides of a study: ``[tune]`` keys replace the tune table's, others are
    parameter addresses (``Tg1``, ``kd2``, ``kb0[1]`` …, see
    :func:`lfckit.config.sweep.apply_parameters`)."""
    if not overrides:
        return case
    from dataclasses import replace

    from lfckit.config.sweep import apply_parameters

    tune_keys = {k: v for k, v in overrides.items() if k in TuneSpec.model_fields}
    other = {k: v for k, v in overrides.items() if k not in tune_keys}
    if tune_keys:
        case = replace(case, tune={**(case.tune or {}), **tune_keys})
    if other:
        case = apply_parameters(case, dict(other), source="study.grid")
    return case


def tune_run(task: RunTask) -> dict[str, Any]:
    """One run of a tuning study (``run_fn`` of :func:`lfckit.studies.run_study`).

    Loads ``task.case``, applies the grid point's overrides (keys of ``[tune]`` such as
    ``dt`` or ``combine`` replace the tune table's; others such as ``Tg1`` are parameter
    addresses, :mod:`lfckit.config.address`), and tunes with ``task.optimizer``,
    ``task.pop``, ``task.iters``, ``task.options`` and ``rng = task.seed_sequence()``.

    Returns
    -------
    dict
        ``fun``, ``x`` (vector), ``nfev``, ``nit``, ``success``, ``message``, ``history``,
        ``algorithm``, ``options``, ``seed``, ``n_penalized`` and ``extra`` (names, x by
        name, J per scenario, the controller, wall time, lfckit version).
    """
    case = _apply_overrides(load_case(task.case), task.overrides)
    res = tune(
        case,
        task.optimizer,
        seed=task.seed_sequence(),
        pop=task.pop,
        iters=task.iters,
        options=task.options or None,
    )
    return res.run_output()
