"""TuningProblem: expansion, bounds, vector ↔ controller, batched J, penalties, combination."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import lfckit
from lfckit.config.case import case_from_dict
from lfckit.control import CDMController, PIDController
from lfckit.errors import ConfigError
from lfckit.studies import RunTask, execute_task
from lfckit.tuning.problem import TuningProblem, failure_penalty
from lfckit.tuning.tune import tune, tune_run

PAPER_GAMMA = [25.33, 0.01, 17.62, 9.88, 29.98]
PAPER_TAU = 0.8832
PAPER_KB0 = [20.5126, 39.9347]
LOADS = [{"type": "step", "area": a, "size": 0.01, "at": t} for t in (1.0, 5.0) for a in (1, 2)]
SCENARIOS = [{"name": "nominal"}, {"name": "slow", "scale": {"Tg": 1.5, "Tt": 1.5}}]


def pid_case(**tune_over):
    tune_tab = {
        "parameters": ["kp", "ki", "kd"],
        "lower": [0.0, 0.0, 0.0],
        "upper": [10.0, 10.0, 10.0],
        "scenarios": SCENARIOS,
    }
    tune_tab.update(tune_over)
    return case_from_dict(
        {
            "system": {"preset": "paper-two-area"},
            "controller": {
                "type": "pid",
                "kp": [3.883, 4.442],
                "ki": [8.9908, 8.1478],
                "kd": [2.9089, 1.0651],
            },
            "scenario": {"t_end": 10.0, "dt": 0.005, "loads": LOADS},
            "tune": tune_tab,
        }
    )


def cdm_case(**tune_over):
    tune_tab = {
        "parameters": ["gamma", "tau", "kb0"],
        "shared": ["gamma", "tau"],
        "lower": [0.01, 0.1, 1.0],
        "upper": [30.0, 3.0, 60.0],
        "scenarios": SCENARIOS,
    }
    tune_tab.update(tune_over)
    return case_from_dict(
        {
            "system": {"preset": "paper-two-area"},
            "controller": {"type": "cdm", "tau": PAPER_TAU, "gamma": PAPER_GAMMA, "kb0": PAPER_KB0},
            "scenario": {"t_end": 10.0, "dt": 0.005, "loads": LOADS},
            "tune": tune_tab,
        }
    )


# ---------------------------------------------------------------- expansion and bounds
def test_expansion_and_broadcast():
    p = TuningProblem.from_case(pid_case())
    assert p.names == ("kp1", "kp2", "ki1", "ki2", "kd1", "kd2")
    assert p.dim == 6
    np.testing.assert_array_equal(p.lower, 0.0)
    np.testing.assert_array_equal(p.upper, 10.0)
    q = TuningProblem.from_case(cdm_case())
    assert q.names == ("gamma1", "gamma2", "gamma3", "gamma4", "gamma5", "tau", "kb0[1]", "kb0[2]")
    np.testing.assert_array_equal(q.lower, [0.01] * 5 + [0.1, 1.0, 1.0])
    np.testing.assert_array_equal(q.upper, [30.0] * 5 + [3.0, 60.0, 60.0])


def test_shared_and_per_variable_bounds():
    p = TuningProblem.from_case(
        pid_case(shared=["kd"], lower=[0, 1, 0, 2, 0], upper=[5, 6, 7, 8, 9])
    )
    assert p.names == ("kp1", "kp2", "ki1", "ki2", "kd")
    np.testing.assert_array_equal(p.lower, [0, 1, 0, 2, 0])
    ctrl = p.controller([1, 2, 3, 4, 5])
    assert ctrl.per_area_values(2)["kd"] == [5.0, 5.0]


@pytest.mark.parametrize(
    ("over", "field"),
    [
        ({"parameters": ["kp", "kx"]}, "tune.parameters[2]"),
        ({"lower": [0.0, 0.0]}, "tune.lower"),
        ({"upper": [1.0] * 4}, "tune.upper"),
        ({"lower": [0.0, 5.0, 0.0], "upper": [1.0, 5.0, 1.0]}, "tune.lower"),
        ({"objective": "MSE"}, "tune.objective"),
        ({"signals": ["df3"]}, "tune.signals[1]"),
        ({"window": [0.0, 99.0]}, "tune.window"),
        ({"dt": 0.003}, "tune.dt"),
        ({"shared": ["n"]}, "tune.shared[1]"),
        ({"bogus": 1}, "tune.bogus"),
        ({"scenarios": [{"scale": {"Hx": 2.0}}]}, "tune.scenarios[1].scale"),
        ({"scenarios": [{"area": 3, "scale": {"Tg": 2.0}}]}, "tune.scenarios[1].area"),
    ],
)
def test_bad_tune_table_names_the_field(over, field):
    with pytest.raises(ConfigError) as exc:
        TuningProblem.from_case(pid_case(**over))
    assert exc.value.field is not None and exc.value.field.startswith(field), exc.value


def test_no_tune_table():
    c = pid_case()
    from dataclasses import replace

    with pytest.raises(ConfigError, match="no \\[tune\\]"):
        TuningProblem.from_case(replace(c, tune=None))


# ---------------------------------------------------------------- vector ↔ controller
def test_vector_controller_round_trip():
    p = TuningProblem.from_case(pid_case())
    x0 = p.x_case()
    np.testing.assert_allclose(x0, [3.883, 4.442, 8.9908, 8.1478, 2.9089, 1.0651])
    assert p.spec_of(x0) == p.case.controller
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    c = p.controller(x)
    assert isinstance(c, PIDController)
    assert (c.kp, c.ki, c.kd, c.n) == ([1.0, 2.0], [3.0, 4.0], [5.0, 6.0], 100.0)
    assert p.from_dict(p.as_dict(x)).tolist() == x.tolist()
    assert pickle.loads(pickle.dumps(p)).evaluate(x[None]).tolist() == p.evaluate(x[None]).tolist()


def test_cdm_controller_designed_on_nominal_system():
    p = TuningProblem.from_case(cdm_case())
    c = p.controller(p.x_case())
    assert isinstance(c, CDMController) and c.ac is not None
    # the paper's Table 2, area 1: Ac = 0.0014 s² + 2.0318 s, Bc = 6.9261 s² + 12.4314 s + 20.5126
    np.testing.assert_allclose(c.ac[0], [0.0014, 2.0318, 0.0], rtol=0.05, atol=1e-12)
    np.testing.assert_allclose(c.bc[0], [6.9261, 12.4314, 20.5126], rtol=0.01)
    assert c.hf_gain() == pytest.approx(max(b[0] / a[0] for a, b in zip(c.ac, c.bc)))


# ---------------------------------------------------------------- the objective
def _one_by_one(p, X):
    out = np.zeros((len(X), len(p.scenarios)))
    for i, x in enumerate(X):
        ctrl = p.controller(x)
        for s, sc in enumerate(p.scenarios):
            r = lfckit.simulate(
                p.case, controller=ctrl, scenario=sc, windows=[p.window], store=False
            )
            out[i, s] = r.J(0, p.signals)[p.objective]
    return out


def test_evaluate_equals_simulating_one_by_one():
    p = TuningProblem.from_case(pid_case(objective="ITAE"))
    X = np.array([p.x_case(), [2, 3, 5, 6, 1, 2], [4, 4, 9, 9, 0.5, 0.5]], dtype=float)
    got = p.scenario_costs(X)
    ref = _one_by_one(p, X)
    # X[2] is an unstable loop kept bounded by the GRC (Re λ = +0.92): its simulation has a
    # finite J, the problem penalises it (issue 15, lfckit.sim.verdict)
    np.testing.assert_allclose(got[:2], ref[:2], rtol=1e-12, atol=0)
    assert np.isfinite(ref[2]).all() and np.isinf(got[2]).all()
    np.testing.assert_allclose(p.evaluate(X)[:2], ref[:2].sum(axis=1), rtol=1e-12)
    assert p.evaluate(X)[2] > p.penalty


def test_sum_and_max_combination_with_weights():
    scen = [{"name": "nominal", "weight": 2.0}, {"name": "slow", "scale": {"Tg": 1.5, "Tt": 1.5}}]
    ps = TuningProblem.from_case(pid_case(scenarios=scen, combine="sum"))
    pm = TuningProblem.from_case(pid_case(scenarios=scen, combine="max"))
    X = np.array([ps.x_case(), [2, 3, 5, 6, 1, 2]], dtype=float)
    c = ps.scenario_costs(X)
    np.testing.assert_allclose(ps.evaluate(X), 2 * c[:, 0] + c[:, 1], rtol=1e-12)
    np.testing.assert_allclose(pm.evaluate(X), np.maximum(2 * c[:, 0], c[:, 1]), rtol=1e-12)
    assert pm.penalty == pytest.approx(ps.penalty * 2 / 3)


def test_area_scenario_and_extra_loads():
    scen = [
        {
            "area": 2,
            "scale": {"Tt": 1.5},
            "set": {"R": 2.5},
            "loads": [{"type": "step", "area": 1, "size": 0.005, "at": 2.0}],
        }
    ]
    p = TuningProblem.from_case(pid_case(scenarios=scen))
    (sc,) = p.scenarios
    assert len(sc.loads) == len(LOADS) + 1
    ch = {(c.param, c.area): (c.scale, c.set) for c in sc.changes}
    assert ch == {("Tt", 2): (1.5, None), ("R", 2): (None, 2.5)}
    assert p.scenario_names == ("scenario 1",)


def test_destabilising_candidate_gets_finite_penalty_above_any_stable_J():
    p = TuningProblem.from_case(pid_case(lower=[-50.0, -50.0, 0.0]))
    # X[2] stable in both scenarios (10 × 6 was used before issue 15, but its loop is unstable
    # in the slow scenario, Re λ = +0.10, and is penalised now)
    X = np.array([p.x_case(), [-50, -50, -50, -50, 0.0, 0.0], [2, 3, 5, 6, 1, 2]])
    c, v = p.scenario_costs_and_violations(X)
    assert not np.isfinite(c[1]).any()  # diverges in both scenarios
    j = p.evaluate(X)
    assert np.all(np.isfinite(j))
    assert p.graded and v[0] == v[2] == 0.0 and 0.0 < v[1] <= 1.0
    # graded: P (1 + v/100) with v = (t1 − t_div)/(t1 − t0), the earliest divergence
    t_div = min(
        lfckit.simulate(p.case, controller=p.controller(X[1]), scenario=sc, store=False).diverged_at
        for sc in p.scenarios
    )
    assert v[1] == pytest.approx((10.0 - t_div) / 10.0, rel=1e-12)
    assert j[1] == pytest.approx(p.penalty * (1.0 + v[1] / 100.0), rel=1e-12)
    assert p.penalty > 100 * max(j[0], j[2])
    # the bound behind the default: |Δf| <= xmax over the window, two signals, two scenarios
    assert p.penalty == failure_penalty("IAE", 2, (0.0, 10.0), [1.0, 1.0], "sum", p.xmax)
    assert p.penalty > 2 * 2 * p.xmax * 10.0 - 1e-9


def test_graded_penalty_points_towards_the_feasible_region():
    """Later divergence and a smaller excess of the gain cap cost less; every failure costs
    more than any stable candidate and at most twice the bound."""
    p = TuningProblem.from_case(pid_case(lower=[-50.0, -50.0, 0.0], max_hf_gain=300.0))
    bad_fast = np.array([-50, -50, -50, -50, 0.0, 0.0])
    bad_slow = np.array([-50, -50, -40, -40, 0.0, 0.0])  # diverges later (v 0.05 vs 0.10)
    hot_2x = np.array([3.883, 4.442, 8.99, 8.15, 6.0, 1.0])  # |kp + kd n| = 603.9
    hot_30x = np.array([3.883, 4.442, 8.99, 8.15, 90.0, 1.0])  # 9003.9
    j = p.evaluate(np.array([p.x_case(), bad_slow, bad_fast, hot_2x, hot_30x]))
    assert j[0] < p.penalty <= j[1] < j[2] < j[3] < j[4] <= 2 * p.penalty
    assert j[3] == pytest.approx(p.penalty * (1 + (1 + np.log10(603.883 / 300)) / 100))


def test_fixed_penalty_is_a_constant():
    p = TuningProblem.from_case(pid_case(lower=[-50.0, -50.0, 0.0], penalty=7.0, max_hf_gain=300.0))
    j = p.evaluate(np.array([[-50, -50, -50, -50, 0.0, 0.0], [3.883, 4.442, 8.99, 8.15, 9.0, 1.0]]))
    assert not p.graded and j.tolist() == [7.0, 7.0]


def test_hf_gain_limit_penalises():
    p = TuningProblem.from_case(pid_case(max_hf_gain=300.0))
    x_ok, x_hot = p.x_case(), np.array([3.883, 4.442, 8.99, 8.15, 9.0, 1.0])
    j = p.evaluate(np.array([x_ok, x_hot]))  # kd1 · n = 900 > 300
    assert j[1] == pytest.approx(p.penalty * (1 + (1 + np.log10(903.883 / 300)) / 100))
    assert j[0] < 1.0


def test_cdm_problem_at_paper_optimum_reproduces_direct_simulation():
    p = TuningProblem.from_case(cdm_case())
    x = p.x_case()
    assert x is not None
    np.testing.assert_allclose(x, [*PAPER_GAMMA, PAPER_TAU, *PAPER_KB0])
    got = p.scenario_costs(x[None])[0]
    direct = CDMController(tau=PAPER_TAU, gamma=PAPER_GAMMA, kb0=PAPER_KB0, design="paper")
    ref = [
        lfckit.simulate(p.case, controller=direct, scenario=sc, store=False).J()["IAE"]
        for sc in p.scenarios
    ]
    np.testing.assert_allclose(got, ref, rtol=1e-6)
    assert p.evaluate(x[None])[0] == pytest.approx(sum(ref), rel=1e-6)


# ---------------------------------------------------------------- tune and tune_run
def test_tune_is_reproducible_and_typed():
    p = TuningProblem.from_case(pid_case(dt=0.01))
    r1 = tune(p, "pso", seed=3, pop=4, iters=2)
    r2 = tune(p, "pso", seed=3, pop=4, iters=2)
    assert r1.x == r2.x and r1.fun == r2.fun
    assert r1.names == p.names and r1.nfev == 12 and len(r1.history) == 3
    assert r1.fun == pytest.approx(sum(r1.scenario_J.values()), rel=1e-12)
    assert r1.check_dt == 0.005 and math.isfinite(r1.fun_check)
    assert r1.controller["type"] == "pid" and r1.version == lfckit.__version__
    assert r1.to_dict()["J"] == r1.fun


def test_tune_run_for_studies(tmp_path):
    import tomli_w

    data = {
        "system": {"preset": "paper-two-area"},
        "controller": {"type": "pid", "kp": 1.0, "ki": 1.0, "kd": 0.5},
        "scenario": {"t_end": 5.0, "dt": 0.01, "loads": LOADS[:2]},
        "tune": {
            "parameters": ["kp", "ki", "kd"],
            "shared": ["kp", "ki", "kd"],
            "lower": [0, 0, 0],
            "upper": [5, 5, 5],
        },
    }
    path = tmp_path / "case.toml"
    path.write_text(tomli_w.dumps(data))
    task = RunTask(
        index=0,
        task_id="de/run_0",
        optimizer="de",
        run=0,
        grid_index=0,
        overrides={"combine": "max", "Tg1": 0.1},
        case=str(path),
        pop=4,
        iters=1,
        options={},
        entropy=7,
        spawn_key=(0,),
    )
    task = pickle.loads(pickle.dumps(task))
    doc = execute_task(tune_run, task)
    assert len(doc["x"]) == 3 and math.isfinite(doc["fun"]) and doc["nfev"] == 8
    assert doc["extra"]["names"] == ["kp", "ki", "kd"]
    assert doc["history"]["best"][-1] == doc["fun"]
    assert doc["details"]["seed"] == {"entropy": 7, "spawn_key": [0]}


@pytest.mark.parametrize("name", ["paper-tune-cdm-opt", "paper-tune-pid", "paper-tune-fuzzy"])
def test_paper_tune_examples_load(name):
    p = TuningProblem.from_case(lfckit.load_case(name))
    x0 = p.x_case()  # the paper's optimum of that controller lies inside the box
    assert x0 is not None and np.all(p.lower <= x0) and np.all(x0 <= p.upper)
    assert p.scenario_names == ("nominal", "Tg, Tt +50 %") and p.dt == 0.005
    assert p.signals == ("df1", "df2") and p.window == (0.0, 60.0)
