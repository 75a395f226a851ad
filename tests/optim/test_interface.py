"""The ask/tell interface shared by every optimizer, the registry, the driver and the result."""

from __future__ import annotations

import numpy as np
import pytest
from _optim_functions import rastrigin, sphere

from lfckit.errors import ConfigError
from lfckit.optim import (
    OPTIMIZERS,
    History,
    IterationRecord,
    Optimizer,
    OptimizeResult,
    Penalty,
    get_optimizer,
    minimize,
)

NAMES = ["wca", "ga", "pso", "de", "cmaes"]


def run(name, objective, lower, upper, **kw):
    return minimize(objective, lower, upper, name, **kw)


# --------------------------------------------------------------------------- registry
def test_registry_has_the_five_names():
    assert list(OPTIMIZERS) == NAMES
    for name in NAMES:
        cls = get_optimizer(name)
        assert issubclass(cls, Optimizer) and cls.name == name


def test_unknown_algorithm_lists_valid_names():
    with pytest.raises(ConfigError) as err:
        get_optimizer("sa")
    msg = str(err.value)
    assert "'sa'" in msg and all(repr(n) in msg for n in NAMES)
    assert err.value.field == "algorithm"
    with pytest.raises(ConfigError):
        minimize(sphere, [0], [1], "WCA")  # exact spelling, nothing silently corrected
    assert isinstance(err.value, ValueError)


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("lower", "upper", "field"),
    [
        ([0, 0], [1], "bounds"),
        ([0, 1], [1, 1], "bounds"),
        ([0, 2], [1, 1], "bounds"),
        ([0, -np.inf], [1, 1], "lower"),
        ([0, 0], [1, np.nan], "upper"),
        ([], [], "lower"),
        ([[0, 0]], [[1, 1]], "lower"),
        (["a"], [1], "lower"),
    ],
)
@pytest.mark.parametrize("name", NAMES)
def test_bad_bounds(name, lower, upper, field):
    with pytest.raises(ConfigError) as err:
        get_optimizer(name)(lower, upper, pop_size=10, max_iter=2)
    assert err.value.field == field


@pytest.mark.parametrize("name", NAMES)
def test_bad_sizes_and_rng(name):
    cls = get_optimizer(name)
    for kw, field in (
        ({"pop_size": 1}, "pop_size"),
        ({"pop_size": 10.0}, "pop_size"),
        ({"pop_size": True}, "pop_size"),
        ({"max_iter": -1}, "max_iter"),
        ({"rng": -3}, "rng"),
        ({"rng": "seed"}, "rng"),
    ):
        args = {"pop_size": 10, "max_iter": 3, **kw}
        with pytest.raises(ConfigError) as err:
            cls([0, 0], [1, 1], **args)
        assert err.value.field == field, kw


@pytest.mark.parametrize("name", NAMES)
def test_unknown_option_lists_valid_ones(name):
    cls = get_optimizer(name)
    with pytest.raises(ConfigError) as err:
        cls([0], [1], pop_size=10, max_iter=2, popsize=7)
    msg = str(err.value)
    assert "'popsize'" in msg
    assert all(k in msg for k in cls.defaults)
    with pytest.raises(ConfigError):
        minimize(sphere, [0], [1], name, options={"nonsense": 1})


@pytest.mark.parametrize(
    ("name", "options", "field"),
    [
        ("wca", {"n_sr": 0}, "options.n_sr"),
        ("wca", {"n_sr": 30}, "pop_size"),
        ("wca", {"d_max": -1.0}, "options.d_max"),
        ("wca", {"C": 0.0}, "options.C"),
        ("wca", {"evaporation_probability": 1.5}, "options.evaporation_probability"),
        ("wca", {"sea_raining": "gauss"}, "options.sea_raining"),
        ("wca", {"step_random": "per-move"}, "options.step_random"),
        ("wca", {"order": "serial"}, "options.order"),
        ("wca", {"mu": 0.0}, "options.mu"),
        ("ga", {"elite_count": 50}, "options.elite_count"),
        ("ga", {"elite_count": 2.5}, "options.elite_count"),
        ("ga", {"crossover_fraction": 1.2}, "options.crossover_fraction"),
        ("ga", {"mutation": "uniform"}, "options.mutation"),
        ("ga", {"gaussian_shrink": 2.0}, "options.gaussian_shrink"),
        ("pso", {"inertia_range": (1.1, 0.1)}, "options.inertia_range"),
        ("pso", {"inertia_range": (-0.5, 0.5)}, "options.inertia_range"),
        ("pso", {"inertia_range": 0.5}, "options.inertia_range"),
        ("pso", {"min_neighbors_fraction": -0.1}, "options.min_neighbors_fraction"),
        ("pso", {"self_weight": "1.49"}, "options.self_weight"),
        ("de", {"F": 0.0}, "options.F"),
        ("de", {"CR": 1.5}, "options.CR"),
        ("de", {"variant": "rand/2/exp"}, "options.variant"),
        ("de", {"dither": 1}, "options.dither"),
        ("cmaes", {"sigma0": -0.1}, "options.sigma0"),
        ("cmaes", {"x0": [0.5]}, "options.x0"),
        ("cmaes", {"x0": [2.0, 0.5]}, "options.x0"),
    ],
)
def test_bad_option_values(name, options, field):
    with pytest.raises(ConfigError) as err:
        get_optimizer(name)([0, 0], [1, 1], pop_size=50, max_iter=2, **options)
    assert err.value.field == field
    value = next(iter(options.values()))
    assert str(value) in str(err.value)  # the message names the value received


def test_minimize_argument_errors():
    with pytest.raises(ConfigError, match="callable"):
        minimize("sphere", [0], [1])
    with pytest.raises(ConfigError, match="callable"):
        minimize(sphere, [0], [1], callback=3)
    with pytest.raises(ConfigError, match="mapping"):
        minimize(sphere, [0], [1], options=[("n_sr", 4)])
    with pytest.raises(ConfigError) as err:
        minimize(lambda x: np.sum(x**2, axis=1, keepdims=True), [0, 0], [1, 1], max_iter=1)
    assert err.value.field == "objective" and "(50, 1)" in str(err.value)
    with pytest.raises(ConfigError) as err:
        minimize(lambda x: ["a"] * len(x), [0, 0], [1, 1], max_iter=1)
    assert err.value.field == "objective"


# --------------------------------------------------------------------------- ask / tell protocol
@pytest.mark.parametrize("name", NAMES)
def test_protocol_misuse(name):
    opt = get_optimizer(name)([0, 0], [1, 1], pop_size=10, max_iter=1, rng=0)
    with pytest.raises(RuntimeError, match="without a pending"):
        opt.tell(np.zeros(10))
    x = opt.ask()
    with pytest.raises(RuntimeError, match="twice"):
        opt.ask()
    with pytest.raises(ConfigError) as err:
        opt.tell(np.zeros(len(x) + 1))
    assert err.value.field == "costs"
    bad = np.zeros(len(x))
    bad[1] = np.nan
    with pytest.raises(ConfigError, match="non-finite"):
        opt.tell(bad)
    opt.tell(sphere(x))  # still pending after the rejected tells
    while not opt.done:
        opt.tell(sphere(opt.ask()))
    with pytest.raises(RuntimeError, match="done"):
        opt.ask()


@pytest.mark.parametrize("name", NAMES)
def test_ask_returns_a_copy(name):
    opt = get_optimizer(name)([0, 0], [1, 1], pop_size=10, max_iter=2, rng=0)
    x = opt.ask()
    x[:] = 99.0  # vandalise the caller's copy
    opt.tell(np.arange(len(x), dtype=float))
    assert np.all((opt.best_x >= 0) & (opt.best_x <= 1))


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("objective", ["corner", "anticorner", "rastrigin"])
def test_ask_always_inside_bounds(name, objective):
    """Every candidate of a full run lies in the closed box, also when the optimum is on it."""
    lower = np.array([-1.0, 0.0, 2.0, -1e-3, 10.0])
    upper = np.array([1.0, 1e-6, 2.5, 1e-3, 1e3])

    def f(x):
        if objective == "corner":
            return np.sum(x, axis=1)
        if objective == "anticorner":
            return -np.sum(x, axis=1)
        return rastrigin(x)

    opt = get_optimizer(name)(lower, upper, pop_size=20, max_iter=40, rng=7)
    while not opt.done:
        x = opt.ask()
        assert x.shape[1] == 5 and x.dtype == np.float64
        assert np.all(x >= lower) and np.all(x <= upper)
        opt.tell(f(x))


# --------------------------------------------------------------------------- accounting
EVALS = {
    "wca": lambda P, T: P + T * (P - 1),
    "ga": lambda P, T: P + T * (P - int(np.ceil(0.05 * P))),
    "pso": lambda P, T: P * (T + 1),
    "de": lambda P, T: P * (T + 1),
    "cmaes": lambda P, T: P * (T + 1),
}


@pytest.mark.parametrize("name", NAMES)
def test_history_and_counts(name):
    P, T = 30, 12
    res = run(name, sphere, [-2] * 3, [2] * 3, pop_size=P, max_iter=T, rng=5)
    assert isinstance(res, OptimizeResult)
    assert res.nit == T and res.success and "completed" in res.message
    assert res.nfev == EVALS[name](P, T)
    h = res.history
    assert isinstance(h, History) and len(h) == T + 1
    assert h.iteration.tolist() == list(range(T + 1))
    assert h.nfev[-1] == res.nfev
    assert np.all(np.diff(h.best) <= 0)  # best so far never gets worse
    assert h.best[-1] == res.fun == sphere(res.x[None, :])[0]
    assert np.all(np.diff(h.time) >= 0)
    assert np.all(h.mean >= h.best)
    assert not res.x.flags.writeable
    assert res.algorithm == name and res.seed == 5
    assert res.options["pop_size"] == P and res.options["max_iter"] == T
    assert "numpy" in res.versions
    df = res.to_pandas()
    assert list(df.columns) == ["iteration", "best", "mean", "nfev", "time"]
    assert len(df) == T + 1 and df["nfev"].iloc[-1] == res.nfev
    assert h.to_dicts()[0]["iteration"] == 0


@pytest.mark.parametrize("name", NAMES)
def test_zero_iterations_evaluates_only_the_initial_population(name):
    res = run(name, sphere, [-1], [1], pop_size=10, max_iter=0, rng=0)
    assert res.nit == 0 and len(res.history) == 1 and res.nfev == 10


# --------------------------------------------------------------------------- reproducibility
def _fingerprint(res):
    h = res.history
    return (
        res.x.tobytes(),
        res.fun,
        res.nfev,
        h.best.tobytes(),
        h.mean.tobytes(),
        h.nfev.tobytes(),
    )


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_same_run_bitwise(name):
    kw = {"pop_size": 20, "max_iter": 15}
    a = run(name, rastrigin, [-5.12] * 4, [5.12] * 4, rng=123, **kw)
    np.random.seed(999)  # noqa: NPY002 - the legacy global state must not matter
    np.random.random(17)  # noqa: NPY002
    b = run(name, rastrigin, [-5.12] * 4, [5.12] * 4, rng=123, **kw)
    c = run(name, rastrigin, [-5.12] * 4, [5.12] * 4, rng=124, **kw)
    assert _fingerprint(a) == _fingerprint(b)
    assert _fingerprint(a) != _fingerprint(c)


@pytest.mark.parametrize("name", NAMES)
def test_rng_forms(name):
    kw = {"pop_size": 12, "max_iter": 4}
    by_int = run(name, sphere, [-1, -1], [1, 1], rng=42, **kw)
    by_gen = run(name, sphere, [-1, -1], [1, 1], rng=np.random.default_rng(42), **kw)
    by_seq = run(name, sphere, [-1, -1], [1, 1], rng=np.random.SeedSequence(42), **kw)
    assert _fingerprint(by_int) == _fingerprint(by_gen) == _fingerprint(by_seq)
    assert by_gen.seed is None and by_seq.seed == 42
    fresh = run(name, sphere, [-1, -1], [1, 1], rng=None, **kw)
    assert isinstance(fresh.seed, int)  # OS entropy, recorded ...
    again = run(name, sphere, [-1, -1], [1, 1], rng=fresh.seed, **kw)
    assert _fingerprint(fresh) == _fingerprint(again)  # ... so the run can be repeated
    child = np.random.SeedSequence(7).spawn(1)[0]
    spawned = run(name, sphere, [-1, -1], [1, 1], rng=child, **kw)
    assert spawned.seed == {"entropy": 7, "spawn_key": (0,)}


# --------------------------------------------------------------------------- driver features
def test_callback_gets_each_record_and_can_stop():
    seen = []

    def cb(record):
        assert isinstance(record, IterationRecord)
        seen.append(record.iteration)
        return record.iteration == 3

    res = minimize(sphere, [-1] * 2, [1] * 2, "wca", pop_size=10, max_iter=20, rng=0, callback=cb)
    assert seen == [0, 1, 2, 3]
    assert res.nit == 3 and not res.success and "callback" in res.message
    full = minimize(
        sphere, [-1] * 2, [1] * 2, "wca", pop_size=10, max_iter=20, rng=0, callback=lambda r: None
    )
    assert full.nit == 20 and full.success
    assert full.history.best[:4].tolist() == res.history.best.tolist()


@pytest.mark.parametrize("name", NAMES)
def test_non_finite_costs_get_a_finite_penalty(name):
    """Half the box is 'unstable' (NaN or inf); the run stays finite and avoids it."""
    calls = {"bad": 0}

    def f(x):
        out = sphere(x - 0.5)
        bad = x[:, 0] < 0
        calls["bad"] += int(bad.sum())
        out[bad & (x[:, 1] < 0)] = np.nan
        out[bad & (x[:, 1] >= 0)] = np.inf
        return out

    res = minimize(f, [-1, -1], [1, 1], name, pop_size=20, max_iter=10, rng=3)
    assert res.n_penalized == calls["bad"] > 0
    assert np.isfinite(res.fun) and res.x[0] >= 0
    assert np.all(np.isfinite(res.history.mean)) and np.all(np.isfinite(res.history.best))


def test_penalty_rules():
    p = Penalty()
    f, n = p(np.array([np.nan, 2.0, -np.inf]))
    assert n == 2 and f.tolist() == [1e10, 2.0, 1e10]
    f, n = p(np.array([-3e12, np.inf]))
    assert n == 1 and f[1] == 3e13  # 10 x the largest |finite cost| seen so far
    assert p.count == 3
    fixed = Penalty(5.0)
    assert fixed(np.array([np.nan]))[0].tolist() == [5.0]
    huge = Penalty()
    huge(np.array([1e308]))
    assert np.isfinite(huge.current)
    with pytest.raises(ConfigError):
        Penalty(np.nan)
    with pytest.raises(ConfigError):
        Penalty(factor=1.0)
    res = minimize(
        lambda x: np.full(len(x), np.nan),
        [0],
        [1],
        "pso",
        pop_size=5,
        max_iter=2,
        rng=0,
        penalty=7.0,
    )
    assert res.fun == 7.0 and res.n_penalized == 15


def test_result_repr_and_history_slicing():
    res = minimize(sphere, [-1], [1], "de", pop_size=8, max_iter=3, rng=0)
    assert "de" in repr(res) and "nfev=32" in repr(res)
    assert isinstance(res.history[1:], History) and len(res.history[1:]) == 3
    assert "iterations" in repr(res.history)
    assert repr(History()) == "History([])"
    opt = get_optimizer("de")([0], [1], pop_size=8, max_iter=1)
    assert opt.best_x is None and opt.best_f == np.inf and "DE(" in repr(opt)
    with pytest.raises(RuntimeError):
        opt.result()
