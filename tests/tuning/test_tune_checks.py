"""Checks before a tuning run, a run where every candidate fails, and exact resumption."""

from __future__ import annotations

import numpy as np
import pytest
from test_problem import pid_case

from lfckit.errors import ConfigError
from lfckit.optim import minimize
from lfckit.optim.registry import get_optimizer
from lfckit.tuning.checks import check_candidate, check_problem
from lfckit.tuning.problem import TuningProblem
from lfckit.tuning.tune import tune


def small_problem(**over):
    return TuningProblem.from_case(pid_case(**{"dt": 0.02, **over}))


def test_cmaes_pop_2_is_refused_when_built():
    # before: accepted, then cma's tell raised "population size 2 is too small"
    with pytest.raises(ConfigError, match=">= 3") as info:
        get_optimizer("cmaes")([0.0, 0.0], [1.0, 1.0], pop_size=2, max_iter=2, rng=0)
    assert info.value.field == "pop_size"


def test_step_limit_is_checked_before_the_run():
    # before: every candidate was penalised silently and a random best was returned
    problem = small_problem(dt=1e-7)  # 10 s / 1e-7 s = 1e8 steps
    with pytest.raises(ConfigError, match="MAX_STEPS") as info:
        check_problem(problem, 8)
    assert info.value.field == "tune.dt"
    with pytest.raises(ConfigError, match="MAX_STEPS"):
        tune(problem, "pso", seed=1, pop=4, iters=1)


def test_member_steps_limit_names_the_population(monkeypatch):
    from lfckit.config import limits

    problem = small_problem()
    monkeypatch.setattr(limits, "MAX_MEMBER_STEPS", 10_000)
    with pytest.raises(ConfigError, match="smaller --pop"):
        check_problem(problem, 50, field_pop="--pop")


def test_check_candidate_raises_what_the_simulator_raises(monkeypatch):
    from lfckit.config import limits

    problem = small_problem()
    check_candidate(problem)  # a normal problem passes
    monkeypatch.setattr(limits, "MAX_MEMBER_STEPS", 10)
    with pytest.raises(ConfigError, match="a candidate cannot be simulated"):
        check_candidate(problem)


def test_every_candidate_failing_is_an_error_naming_the_first_reason():
    # before: success=True with J = the penalty (484800 for the paper's case)
    problem = small_problem(max_hf_gain=1e-9)
    with pytest.raises(ConfigError, match=r"candidates failed; the first:.*max_hf_gain") as info:
        tune(problem, "pso", seed=1, pop=4, iters=1)
    assert info.value.field == "tune"


@pytest.mark.parametrize("name", ["wca", "ga", "pso", "de", "cmaes"])
def test_loop_equals_minimize(name):
    """tune's own ask/tell loop (with checkpoints) gives minimize's run exactly."""
    problem = small_problem()
    r = tune(problem, name, seed=4, pop=8, iters=2, check=False, checkpoint=lambda s, r: None)
    m = minimize(problem.evaluate, problem.lower, problem.upper, name, pop_size=8, max_iter=2,
                 rng=4, penalty=problem.penalty)  # fmt: skip
    assert r.fun == m.fun and np.array_equal(r.x_vector, m.x) and r.nfev == m.nfev
    assert [h.best for h in r.history] == [h.best for h in m.history]
    assert [h.mean for h in r.history] == [h.mean for h in m.history]


@pytest.mark.parametrize("name", ["wca", "ga", "pso", "de"])
def test_interrupted_then_resumed_equals_uninterrupted(name):
    problem = small_problem()
    ref = tune(problem, name, seed=7, pop=8, iters=4, check=False)
    saved = {}

    def keep(state, record):
        saved[record.iteration] = state

    def stop(record):
        if record.iteration == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tune(problem, name, seed=7, pop=8, iters=4, check=False, checkpoint=keep, callback=stop)
    assert sorted(saved) == [0, 1, 2] and saved[2] is not None
    res = tune(problem, name, seed=7, pop=8, iters=4, check=False, state=saved[2])
    assert res.fun == ref.fun and np.array_equal(res.x_vector, ref.x_vector)
    assert res.nfev == ref.nfev and res.n_penalized == ref.n_penalized
    assert [(h.best, h.mean, h.nfev) for h in res.history] == [
        (h.best, h.mean, h.nfev) for h in ref.history
    ]
    with pytest.raises(ConfigError, match="other settings"):
        tune(problem, name, seed=8, pop=8, iters=4, check=False, state=saved[2])


def test_cmaes_state_cannot_be_saved_and_says_so():
    problem = small_problem()
    states = []
    tune(problem, "cmaes", seed=1, pop=4, iters=1, check=False,
         checkpoint=lambda s, r: states.append(s))  # fmt: skip
    assert states == [None, None]


def test_garbage_state_is_refused():
    with pytest.raises(ConfigError, match="not a saved tuning state"):
        tune(small_problem(), "pso", seed=1, pop=4, iters=1, state=b"not a pickle")


def test_a_state_naming_other_globals_is_refused_not_run():
    import pickle

    class Evil:
        def __reduce__(self):
            import os

            return (os.system, ("echo pwned",))

    blob = pickle.dumps({"format": "lfckit.tune-state/1", "x": Evil()})
    with pytest.raises(ConfigError, match="not allowed in a tuning state"):
        tune(small_problem(), "pso", seed=1, pop=4, iters=1, state=blob)
