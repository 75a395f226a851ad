"""Operators of GA (MATLAB ga defaults), PSO (MATLAB particleswarm rules), DE and CMA-ES."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _optim_functions import rastrigin, sphere

from lfckit.optim import CMAES, DE, GA, PSO
from lfckit.optim.ga import fitness_scaling_rank, selection_stochastic_uniform


# --------------------------------------------------------------------------- GA
def test_fitscalingrank():
    scores = np.array([3.0, -1.0, 7.0, 0.5, 3.0])
    e = fitness_scaling_rank(scores, 8)
    assert e.sum() == pytest.approx(8.0)
    ranks = np.array([3, 1, 5, 2, 4])  # ties in population order
    expected = 1 / np.sqrt(ranks)
    assert np.allclose(e, 8 * expected / expected.sum())


def test_stochastic_uniform_selects_floor_or_ceil_of_expectation():
    rng = np.random.default_rng(0)
    e = fitness_scaling_rank(rng.random(50), 57)
    for _ in range(50):
        parents = selection_stochastic_uniform(e, 57, rng)
        counts = np.bincount(parents, minlength=50)
        assert counts.sum() == 57
        assert np.all(counts >= np.floor(e) - 1e-9) and np.all(counts <= np.ceil(e) + 1e-9)


def test_ga_child_counts_match_matlab_defaults():
    ga = GA([0] * 3, [1] * 3, pop_size=50, max_iter=3, rng=0)
    assert (ga.options["elite_count"], ga._n_xover, ga._n_mut) == (3, 38, 9)
    ga20 = GA([0] * 3, [1] * 3, pop_size=20, max_iter=3, rng=0, elite_count=2)
    assert (ga20._n_xover, ga20._n_mut) == (14, 4)  # MathWorks' example: 2 elite, 14, 4
    x = ga.ask()
    f = sphere(x)
    ga.tell(f)
    elite = x[np.argsort(f)[:3]]
    x1 = ga.ask()
    assert x1.shape == (47, 3)  # elite are kept, not re-evaluated
    ga.tell(sphere(x1))
    assert np.array_equal(ga._x[:3], elite)


def test_scattered_crossover_takes_each_gene_from_a_parent():
    ga = GA([0] * 6, [1] * 6, pop_size=30, max_iter=2, rng=1)
    x0 = ga.ask()
    ga.tell(rastrigin(x0))
    kids = ga.ask()[: ga._n_xover]
    for kid in kids:
        for j, gene in enumerate(kid):
            assert np.any(x0[:, j] == gene)


def test_adaptfeasible_step_size_rule_and_feasibility():
    ga = GA([-1.0, 0.0], [1.0, 1e-3], pop_size=20, max_iter=12, rng=2)
    sizes = []
    while not ga.done:
        x = ga.ask()
        assert np.all(x >= ga.lower) and np.all(x <= ga.upper)
        ga.tell(sphere(x - [0.3, 5e-4]))
        sizes.append(ga.step_size)
    assert sizes[:3] == [1.0, 1.0, 1.0]  # initial population, generations 1 and 2
    best = ga._best_by_gen
    for g in range(3, 13):  # step size chosen for generation g, from generations g-1, g-2
        prev = sizes[g - 1]
        want = min(1.0, prev * 4) if best[g - 1] < best[g - 2] else max(math.sqrt(2**-52), prev / 4)
        assert sizes[g] == want


def test_gaussian_mutation_sigma_follows_scale_and_shrink():
    ga = GA(
        [-100.0] * 3,
        [100.0] * 3,
        pop_size=10,
        max_iter=4,
        rng=3,
        mutation="gaussian",
        gaussian_scale=0.01,
    )
    ga._gen = 2  # sigma = Scale (ub - lb) (1 - Shrink k / G) = 0.01 * 200 * (1 - 2/4) = 1
    kids = ga._mutate_gaussian(np.zeros((20000, 3)))
    assert kids.std() == pytest.approx(1.0, rel=0.02)


def test_gaussian_mutation_sigma_zero_in_last_generation():
    ga = GA(
        [-1.0] * 2,
        [1.0] * 2,
        pop_size=10,
        max_iter=1,
        rng=3,
        mutation="gaussian",
        elite_count=0,
        crossover_fraction=0.0,
    )
    x = ga.ask()
    ga.tell(sphere(x))
    kids = ga.ask()
    for kid in kids:
        assert np.any(np.all(kid == x, axis=1))


# --------------------------------------------------------------------------- PSO
def test_pso_initialisation_matches_the_documented_algorithm():
    pso = PSO([0.0, -5.0], [1.0, 5.0], pop_size=50, max_iter=5, rng=0)
    assert pso.neighborhood_size == 12  # max(2, floor(50 * 0.25))
    assert pso.inertia == 1.1  # max(InertiaRange)
    assert np.all(np.abs(pso._v) <= [1.0, 10.0])  # uniform in [-(ub - lb), ub - lb]
    assert np.abs(pso._v[:, 1]).max() > 5.0
    neg = PSO([0.0], [1.0], pop_size=8, max_iter=1, inertia_range=(-1.0, -0.5))
    assert neg.inertia == -1.0


def test_pso_adaptive_rules():
    pso = PSO([-1.0] * 2, [1.0] * 2, pop_size=20, max_iter=30, rng=1)
    pso.ask()
    pso.tell(np.ones(20))  # initial best = 1
    history = []
    for _ in range(9):  # no improvement: c += 1, N grows by minN up to the swarm
        pso.ask()
        pso.tell(np.ones(20))
        history.append((pso._c, pso.neighborhood_size, pso.inertia))
    assert [h[0] for h in history] == list(range(1, 10))
    assert [h[1] for h in history] == [10, 15, 20, 20, 20, 20, 20, 20, 20]
    # c = 1 < 2: W doubles (clamped to 1.1); 2 <= c <= 5: unchanged; c > 5: halves to 0.1
    assert [h[2] for h in history] == [1.1, 1.1, 1.1, 1.1, 1.1, 0.55, 0.275, 0.1375, 0.1]
    pso.ask()
    f = np.ones(20)
    f[3] = 0.5  # improvement: c = max(0, c - 1), N = minN
    pso.tell(f)
    assert pso._c == 8 and pso.neighborhood_size == 5 and pso.inertia == 0.1


def test_pso_velocity_zeroed_at_the_bounds():
    pso = PSO([0.0] * 3, [1.0] * 3, pop_size=30, max_iter=3, rng=2)
    pso.tell(sphere(pso.ask() - 2.0))
    x = pso.ask()
    on_bound = (x == 0.0) | (x == 1.0)
    assert on_bound.any()
    assert np.all(pso._v[on_bound] == 0.0)


def test_pso_neighbourhood_includes_self_and_distinct_others():
    pso = PSO([0.0] * 2, [1.0] * 2, pop_size=10, max_iter=2, rng=0)
    f = np.arange(10.0)[::-1]  # particle 9 is the best
    pso.ask()
    pso.tell(f)
    pso._n = 10  # global topology: every particle is pulled to particle 9
    pso._v[:] = 0.0
    pso._w = 0.0
    x9 = pso._px[9].copy()
    x = pso.ask()
    assert np.allclose(x[9], x9)  # p = g = x for the best particle: it stays


# --------------------------------------------------------------------------- DE
def test_de_greedy_selection_and_bounds():
    de = DE([-1.0] * 3, [1.0] * 3, pop_size=20, max_iter=10, rng=0)
    de.tell(sphere(de.ask()))
    for _ in range(10):
        before = de._f.copy()
        x = de.ask()
        assert np.all(np.abs(x) <= 1.0)
        de.tell(sphere(x))
        assert np.all(de._f <= before)


def test_de_best_variant_and_dither_run():
    for opts in ({"variant": "best/1/bin"}, {"dither": True}):
        de = DE([-5.0] * 3, [5.0] * 3, pop_size=20, max_iter=60, rng=1, **opts)
        while not de.done:
            de.tell(sphere(de.ask()))
        assert de.best_f < 1e-3


# --------------------------------------------------------------------------- CMA-ES
def test_cmaes_uses_pop_size_x0_and_records_version():
    es = CMAES(
        [0.0, 10.0], [1.0, 20.0], pop_size=12, max_iter=3, rng=0, x0=[0.5, 15.0], sigma0=0.01
    )
    x = es.ask()
    assert x.shape == (12, 2)
    assert np.allclose(x.mean(axis=0), [0.5, 15.0], atol=0.1)
    es.tell(sphere(x))
    while not es.done:
        es.tell(sphere(es.ask()))
    res = es.result()
    assert "cma" in res.versions and res.stats["countiter"] == 4
