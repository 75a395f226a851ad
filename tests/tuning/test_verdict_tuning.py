"""The verdict reaches tuning: unstable candidates are penalised, a fixed penalty below a
stable J is refused, and the best candidate's verdict is stated (issue 15)."""

from __future__ import annotations

import numpy as np
import pytest

import lfckit
from lfckit.errors import ConfigError
from lfckit.examples import example_path
from lfckit.sim.simulate import Member, simulate_members
from lfckit.tuning.problem import TuningProblem
from lfckit.tuning.tune import tune

#: a PID of the paper's case inside [−10, 10] whose loop is unstable but stays bounded (IAE
#: J ≈ 20.5 over 50 s: before the verdict, a finite J far below the penalty)
UNSTABLE = {"kp1": -1.905, "kp2": 8.44, "ki1": 3.743, "ki2": 3.445, "kd1": 4.242, "kd2": 0.837}


def _wide(tmp_path, extra=""):
    text = example_path("paper-tune-pid").read_text()
    for old, new in (
        ("lower = [0.0, 0.0, 0.0]", "lower = [-10.0, -10.0, -10.0]"),
        ('[[tune.scenarios]]\nname = "Tg, Tt +50 %"\nscale = { Tg = 1.5, Tt = 1.5 }\n', ""),
        ('objective = "IAE"', f'objective = "IAE"\n{extra}'),
    ):
        assert old in text, old
        text = text.replace(old, new)
    p = tmp_path / "wide.toml"
    p.write_text(text)
    return lfckit.load_case(p)


def test_unstable_bounded_candidate_is_penalised(tmp_path):
    prob = TuningProblem.from_case(_wide(tmp_path))
    xu = prob.from_dict(UNSTABLE)
    system, ctrl, _ = prob._try_candidate(xu)
    (r,) = simulate_members([Member(system, ctrl, prob.scenarios[0])], store=False)
    assert r.diverged_at is None and r.status == "unstable"  # bounded, yet unstable
    J = prob.evaluate(np.vstack([prob.x_case(), xu]))
    assert J[0] < prob.penalty  # the paper's optimum: stable, a finite J
    # unstable: between P (diverged at t1) and the gain-cap/design part of the graded scale
    assert prob.penalty < J[1] <= prob.penalty * 1.01
    assert prob.verdicts(xu)["nominal"]["status"] == "unstable"
    assert prob.verdicts(prob.x_case())["nominal"]["status"] == "settled"


def test_tune_with_wide_bounds_returns_a_stable_best(tmp_path):
    res = tune(_wide(tmp_path), "de", seed=1, pop=40, iters=2)
    assert res.fun < TuningProblem.from_case(_wide(tmp_path)).penalty
    assert res.success
    statuses = {v["status"] for v in res.verdict.values()}
    assert statuses <= {"settled", "not_settled"}
    assert res.to_dict()["verdict"] == {k: dict(v) for k, v in res.verdict.items()}


def test_fixed_penalty_below_a_stable_J_is_refused(tmp_path):
    prob = TuningProblem.from_case(_wide(tmp_path, "penalty = 0.001"))
    with pytest.raises(ConfigError, match=r"penalty 0\.001 is not above the best stable J") as e:
        prob.evaluate(np.vstack([prob.x_case(), prob.from_dict(UNSTABLE)]))
    assert e.value.field == "tune.penalty"
    with pytest.raises(ConfigError, match=r"tune\.penalty"):
        tune(_wide(tmp_path, "penalty = 0.001"), "de", seed=1, pop=8, iters=1)


def test_fixed_penalty_above_every_stable_J_is_used(tmp_path):
    prob = TuningProblem.from_case(_wide(tmp_path, "penalty = 1000.0"))
    J = prob.evaluate(np.vstack([prob.x_case(), prob.from_dict(UNSTABLE)]))
    assert J[0] < 1.0 and J[1] == 1000.0
