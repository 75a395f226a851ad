"""WCA: stream designation (eq. 20), moves (eqs. 22-24), swaps, evaporation (eq. 25), raining
(eq. 27), the d_max decay (eq. 26), and the sequential order against a transliteration of the
reference MATLAB code."""

from __future__ import annotations

import numpy as np
import pytest
from _optim_functions import rastrigin, rosenbrock, sphere
from hypothesis import given, settings
from hypothesis import strategies as st

from lfckit.errors import ConfigError
from lfckit.optim import WCA, assign_streams, minimize

BOX = ([-5.12] * 4, [5.12] * 4)


def run_wca(objective, lower, upper, **kw):
    opt = WCA(lower, upper, **kw)
    while not opt.done:
        opt.tell(objective(opt.ask()))
    return opt


# --------------------------------------------------------------------------- eq. 20
def test_assign_streams_example_and_shift_by_first_stream():
    # C_n - C_stream1 = [-4, -3, -2, -1]; shares 0.4, 0.3, 0.2, 0.1 of 46
    assert assign_streams([1.0, 2.0, 3.0, 4.0], 5.0, 46).tolist() == [18, 14, 9, 5]
    # the shift makes the designation independent of a constant added to the cost
    assert assign_streams([101.0, 102.0, 103.0, 104.0], 105.0, 46).tolist() == [18, 14, 9, 5]
    # equal costs: equal shares, 11.5 -> 12 each, the excess taken from the last (reference)
    assert assign_streams([2.0, 2.0, 2.0, 2.0], 2.0, 46).tolist() == [12, 12, 12, 10]


def test_assign_streams_repairs():
    # a river as bad as the first stream has weight 0 but still gets one stream
    ns = assign_streams([0.0, 1.0, 5.0], 5.0, 10)
    assert ns.sum() == 10 and ns.min() >= 1
    # as many raindrops as sea + rivers: one each
    assert assign_streams([0.0, 1.0, 2.0, 3.0], 9.0, 4).tolist() == [1, 1, 1, 1]
    # rounding that overshoots is taken back from the last entries
    assert assign_streams([0.0, 0.0, 0.0], 0.5, 10).sum() == 10
    with pytest.raises(ConfigError):
        assign_streams([0.0, 1.0, 2.0, 3.0], 5.0, 3)
    with pytest.raises(ConfigError):
        assign_streams([0.0, np.nan], 5.0, 10)


@settings(max_examples=300, deadline=None)
@given(
    costs=st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=2, max_size=12),
    extra=st.integers(0, 200),
    gap=st.floats(0.0, 1e6, allow_nan=False),
)
def test_assign_streams_counts_always_sum_to_n_raindrops(costs, extra, gap):
    sr = np.sort(np.array(costs[:-1]))
    first_stream = float(max(sr.max(), costs[-1]) + gap)
    n_raindrops = sr.size + extra
    ns = assign_streams(sr, first_stream, n_raindrops)
    assert ns.sum() == n_raindrops
    assert ns.min() >= 1
    assert np.all(np.diff(ns) <= 0)


@pytest.mark.parametrize("n_sr", [1, 2, 4, 8])
@pytest.mark.parametrize("pop_size", [16, 50, 51])
def test_designation_of_a_run(n_sr, pop_size):
    opt = WCA(*BOX, pop_size=pop_size, max_iter=3, rng=1, n_sr=n_sr)
    opt.tell(rastrigin(opt.ask()))
    ns = opt.stream_counts
    assert ns.size == n_sr and ns.sum() == pop_size - n_sr and ns.min() >= 1
    assert opt.stats["stream_counts"] == tuple(ns)
    assert [m.size for m in opt._members] == ns.tolist()


def test_stream_counts_need_initialisation():
    with pytest.raises(RuntimeError):
        _ = WCA(*BOX, max_iter=1).stream_counts


# --------------------------------------------------------------------------- moves and swaps
def test_batch_iteration_shape_and_invariants():
    opt = WCA(*BOX, pop_size=50, max_iter=30, rng=2)
    x = opt.ask()
    assert x.shape == (50, 4)
    opt.tell(rastrigin(x))
    while not opt.done:
        x = opt.ask()
        assert x.shape == (49, 4)  # every stream and river; the sea is not re-evaluated
        opt.tell(rastrigin(x))
        sea_x, sea_f = opt.sea
        assert sea_f == opt.best_f and np.array_equal(sea_x, opt.best_x)  # sea = best so far
        assert np.all(opt._fs[0] <= opt._fs[1:])
        for k in range(1, opt._n_sr):  # each river is at least as good as its streams
            assert np.all(opt._fs[k] <= opt._ft[opt._members[k]])
    assert opt.nfev == 50 + 30 * 49


@pytest.mark.parametrize("mode", ["dimension", "move", "reference"])
def test_moves_follow_eqs_22_to_24(mode):
    """First move of every stream/river is x + C r (target - x) with r as the mode says."""
    lower, upper = np.full(3, -100.0), np.full(3, 100.0)
    opt = WCA(lower, upper, pop_size=30, max_iter=2, rng=4, step_random=mode)
    x0 = opt.ask()
    opt.tell(sphere(x0 / 50))
    xs, xt, group = opt._xs.copy(), opt._xt.copy(), opt._group.copy()
    x1 = opt.ask()
    nr = opt._n_sr - 1
    inside = np.all(np.abs(x1) < 100.0, axis=1)  # rows the clip did not touch
    assert inside.sum() > 20
    ratio_r = ((x1[:nr] - xs[1:]) / (2.0 * (xs[0] - xs[1:])))[inside[:nr]]
    ratio_t = (x1[nr:] - xt) / (2.0 * (xs[group] - xt))
    sea_rows = (group == 0)[inside[nr:]]
    ratio_t = ratio_t[inside[nr:]]
    for ratio in (ratio_r, ratio_t):
        assert np.all((ratio >= 0) & (ratio < 1))
    if mode == "move":
        assert np.allclose(ratio_r, ratio_r[:, :1]) and np.allclose(ratio_t, ratio_t[:, :1])
    elif mode == "reference":  # scalar for stream->sea, per dimension otherwise
        assert np.allclose(ratio_t[sea_rows], ratio_t[sea_rows, :1])
        assert not np.allclose(ratio_t[~sea_rows], ratio_t[~sea_rows, :1])
        assert not np.allclose(ratio_r, ratio_r[:, :1])
    else:
        assert not np.allclose(ratio_t, ratio_t[:, :1])


def test_swap_stream_becomes_river_and_river_becomes_sea():
    """A candidate better than everything travels stream -> river -> sea in one iteration."""
    opt = WCA(
        [0.0, 0.0], [1.0, 1.0], pop_size=12, max_iter=5, rng=0, n_sr=3, evaporation_probability=0.0
    )
    opt.tell(sphere(opt.ask() - 2.0))  # optimum outside the box, at the corner (1, 1)
    x = opt.ask()
    nr = opt._n_sr - 1
    j = opt._members[1][0]  # a stream of river 1
    f = np.full(len(x), 1e3)
    f[nr + j] = -1.0
    old_sea = opt._xs[0].copy()
    opt.tell(f)
    assert np.array_equal(opt.sea[0], x[nr + j]) and opt.sea[1] == -1.0
    assert np.array_equal(opt._xs[1], old_sea)  # the old sea is now river 1
    # and river 1's moved position (cost 1e3) took the stream's slot
    assert opt._ft[j] == 1e3


# --------------------------------------------------------------------------- evaporation/raining
def test_no_evaporation_when_disabled():
    opt = run_wca(
        rastrigin, *BOX, pop_size=30, max_iter=20, rng=0, d_max=0.0, evaporation_probability=0.0
    )
    assert opt.stats["river_evaporations"] == opt.stats["rained_streams"] == 0


def test_random_evaporation_of_rivers_rate():
    opt = run_wca(sphere, *BOX, pop_size=50, max_iter=200, rng=0, d_max=0.0)
    n = opt.stats["river_evaporations"]
    assert opt.stats["river_evaporations_by_distance"] == 0
    assert 0.06 * 600 < n < 0.14 * 600  # rand < 0.1 for 3 rivers x 200 iterations


@pytest.mark.parametrize("sea_raining", ["uniform", "normal"])
def test_every_evaporation_path_and_raining_inside_bounds(sea_raining):
    """A huge d_max makes eq. 25 true everywhere: every river and every stream of the sea
    evaporates every iteration, and all rained streams land inside the bounds."""
    lower, upper = np.array([0.0, -1.0, 3.0]), np.array([0.01, 1.0, 3.5])
    P, T = 20, 15
    opt = WCA(
        lower, upper, pop_size=P, max_iter=T, rng=3, d_max=1e6, mu=10.0, sea_raining=sea_raining
    )
    opt.tell(sphere(opt.ask()))
    ns = opt.stream_counts
    for it in range(1, T + 1):
        before = opt._xt.copy()
        opt.tell(sphere(opt.ask()))
        s = opt.stats
        assert s["river_evaporations"] == s["river_evaporations_by_distance"] == 3 * it
        assert s["sea_stream_evaporations"] == ns[0] * it
        assert s["rained_streams"] == (P - 4) * it
        assert np.all(opt._xt >= lower) and np.all(opt._xt <= upper)
        assert np.all(np.isinf(opt._ft))  # rained streams are evaluated after their next move
        assert not np.array_equal(before, opt._xt)


def test_normal_raining_lands_near_the_sea():
    opt = WCA(
        [-10.0] * 3,
        [10.0] * 3,
        pop_size=20,
        max_iter=3,
        rng=5,
        d_max=1e6,
        sea_raining="normal",
        mu=1e-6,
        evaporation_probability=0.0,
    )
    opt.tell(sphere(opt.ask() - 3.0))
    opt.tell(sphere(opt.ask() - 3.0))
    sea = opt.sea[0]
    rows = opt._members[0]
    dist = np.linalg.norm(opt._xt[rows] - sea, axis=1)
    assert np.all(dist < 10 * np.sqrt(1e-6) * np.sqrt(3))
    far = opt._xt[opt._members[1]]  # rained uniformly over the box
    assert np.linalg.norm(far - sea, axis=1).max() > 1.0


def test_distance_evaporation_occurs_with_the_paper_default():
    """With d_max = 1e-16 rivers still evaporate by eq. 25 once they collapse onto the sea
    (x + C r (sea - x) rounds to the sea when they differ by a few ulps)."""
    opt = run_wca(rastrigin, [-5.12] * 5, [5.12] * 5, pop_size=50, max_iter=200, rng=0)
    assert opt.stats["river_evaporations_by_distance"] > 0


@pytest.mark.parametrize("T", [1, 7, 50])
def test_d_max_decays_by_eq_26(T):
    d0 = 0.37
    opt = WCA(*BOX, pop_size=10, max_iter=T, rng=0, d_max=d0)
    assert opt.d_max == d0
    opt.tell(sphere(opt.ask()))
    assert opt.d_max == d0  # the initial population does not decay it
    expected = d0
    for _ in range(T):
        opt.tell(sphere(opt.ask()))
        expected = expected - expected / T
        assert opt.d_max == expected
    assert opt.d_max == pytest.approx(d0 * (1 - 1 / T) ** T, rel=1e-12)
    assert opt.stats["d_max"] == opt.d_max


# --------------------------------------------------------------------------- sequential order
def reference_wca(objective, lb, ub, npop, nsr, dmax, max_it, rng):
    """Transliteration of the reference MATLAB WCA.m (standard version, 2016) loop.

    Differences, kept to share the random stream with the implementation under test: the
    rand < 0.1 of every river is drawn before the evaporation loop (MATLAB short-circuits it),
    and the designation uses ``assign_streams`` (tested on its own above). Returns the sea and
    every evaluated point, in order.
    """
    nvars = lb.size
    evaluated = []

    def obj(x):
        evaluated.append(x.copy())
        return float(objective(x[None, :])[0])

    pop = lb + (ub - lb) * rng.random((npop, nvars))
    cost = objective(pop)
    evaluated.extend(pop)
    order = np.argsort(cost, kind="stable")
    sea = [pop[order[0]].copy(), cost[order[0]]]
    river = [[pop[order[1 + i]].copy(), cost[order[1 + i]]] for i in range(nsr - 1)]
    stream = [[pop[order[nsr + i]].copy(), cost[order[nsr + i]]] for i in range(npop - nsr)]
    NS = assign_streams([sea[1]] + [r[1] for r in river], stream[0][1], npop - nsr)
    NB = NS[1:]
    for _ in range(max_it):
        for j in range(NS[0]):  # moving streams to the sea: 2 .* rand(1)
            s = stream[j]
            s[0] = np.clip(s[0] + 2 * rng.random((1, 1))[0] * (sea[0] - s[0]), lb, ub)
            s[1] = obj(s[0])
            if s[1] < sea[1]:
                stream[j], sea = sea, s
        for k in range(nsr - 1):  # moving streams to rivers: 2 .* rand(1, nvars)
            for j in range(NB[k]):
                idx = j + int(np.sum(NS[: k + 1]))
                s = stream[idx]
                s[0] = np.clip(s[0] + 2 * rng.random((1, nvars))[0] * (river[k][0] - s[0]), lb, ub)
                s[1] = obj(s[0])
                if s[1] < river[k][1]:
                    stream[idx], river[k] = river[k], s
                    if river[k][1] < sea[1]:
                        river[k], sea = sea, river[k]
        for j in range(nsr - 1):  # moving rivers to the sea
            r = river[j]
            r[0] = np.clip(r[0] + 2 * rng.random((1, nvars))[0] * (sea[0] - r[0]), lb, ub)
            r[1] = obj(r[0])
            if r[1] < sea[1]:
                river[j], sea = sea, r
        u = rng.random(nsr - 1)
        for k in range(nsr - 1):  # evaporation of rivers and raining of their streams
            if np.linalg.norm(river[k][0] - sea[0]) < dmax or u[k] < 0.1:
                for j in range(NB[k]):
                    stream[j + int(np.sum(NS[: k + 1]))][0] = lb + rng.random(nvars) * (ub - lb)
        for j in range(NS[0]):  # evaporation of the sea's streams
            if np.linalg.norm(stream[j][0] - sea[0]) < dmax:
                stream[j][0] = lb + rng.random(nvars) * (ub - lb)
        dmax = dmax - dmax / max_it
    return sea, evaluated


@pytest.mark.parametrize(("objective", "dmax"), [(rastrigin, 1e-16), (rosenbrock, 0.05)])
def test_sequential_order_reproduces_the_reference_code(objective, dmax):
    lb, ub = np.full(3, -2.0), np.full(3, 2.0)
    P, T = 16, 12
    sea, evaluated = reference_wca(objective, lb, ub, P, 4, dmax, T, np.random.default_rng(9))
    opt = WCA(
        lb,
        ub,
        pop_size=P,
        max_iter=T,
        rng=9,
        order="sequential",
        step_random="reference",
        d_max=dmax,
    )
    asked = []
    completed = []
    while not opt.done:
        x = opt.ask()
        asked.extend(x)
        completed.append(opt.tell(objective(x)) is not None)
    assert len(asked) == len(evaluated) == P + T * (P - 1)
    assert np.array_equal(np.array(asked), np.array(evaluated))
    assert np.array_equal(opt.sea[0], sea[0]) and opt.sea[1] == sea[1]
    assert sum(completed) == T + 1 and opt.nfev == P + T * (P - 1)
    assert opt.history.nfev.tolist() == [P + i * (P - 1) for i in range(T + 1)]


def test_sequential_and_batch_both_solve_sphere():
    for order in ("batch", "sequential"):
        res = minimize(
            sphere, [-5.12] * 4, [5.12] * 4, "wca", max_iter=80, rng=0, options={"order": order}
        )
        assert res.fun < 1e-8, order
