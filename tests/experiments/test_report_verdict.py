"""Case 1 verdict by the distribution of the final J, and tuned optima on their bounds."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from lfckit.experiments import report_case1 as RC
from lfckit.experiments.model import Reproduction
from lfckit.experiments.verdict import ALPHA, compare_optimizers, on_bounds

# the three-way tie of the issue: minima 0.01160 / 0.01161 / 0.01162, WCA worst mean and max
TIE = {
    "GA": [0.01160, 0.0125, 0.0131, 0.0140, 0.0152],
    "PSO": [0.01161, 0.0122, 0.0135, 0.0142, 0.0149],
    "WCA": [0.01162, 0.0128, 0.0133, 0.0146, 0.0420],
}
rng = np.random.default_rng(7)
SEPARATED = {
    "GA": list(0.05 + 0.001 * rng.random(10)),
    "PSO": list(0.03 + 0.001 * rng.random(10)),
    "WCA": list(0.01 + 0.001 * rng.random(10)),
}


def _study(finals):
    recs = [SimpleNamespace(optimizer=k.lower(), fun=v) for k, vs in finals.items() for v in vs]
    return SimpleNamespace(records=recs)


def _rep(finals):
    table3 = {
        k: {"min": min(v), "max": max(v), "mean": float(np.mean(v))} for k, v in finals.items()
    }
    case1 = SimpleNamespace(
        table3=lambda: table3, paper_optimum_J=0.0355, studies={"cdm-opt": _study(finals)}
    )
    return Reproduction(out=Path("."), cases=(1,), quick=False, case1=case1)


def test_a_tie_is_not_significant():
    c = compare_optimizers(TIE)
    assert c.winner is None and not c.significant
    assert c.kruskal_p >= ALPHA
    text = RC.comparison_text(c)
    assert "not significant" in text
    assert "Kruskal–Wallis" in text and f"α = {ALPHA:g}" in text
    assert "GA is" not in text  # not named by its minimum


def test_clearly_separated_samples_name_the_winner():
    c = compare_optimizers(SEPARATED)
    assert c.winner == "WCA"
    assert c.kruskal_p < ALPHA and all(p < ALPHA for p in c.pairwise_p.values())
    text = RC.comparison_text(c)
    assert "WCA is significantly best" in text
    assert "Mann–Whitney U" in text and "Holm" in text


def test_two_runs_each_cannot_be_significant():
    # with two runs per optimizer no rank test can reach α = 0.05, however far apart
    c = compare_optimizers({"GA": [1, 2], "PSO": [3, 4], "WCA": [5, 6]})
    assert c.winner is None and c.best == "GA"


def test_summary_judges_the_tie_by_the_distribution():
    line = RC.case1_summary(_rep(TIE))
    assert "not significant" in line and "best optimizer here is GA" not in line
    assert "lowest median is" in line
    assert "WCA is significantly best" in RC.case1_summary(_rep(SEPARATED))


def test_final_values_group_the_runs_by_optimizer():
    assert RC.final_values(_study(TIE)) == TIE


def test_tuned_optima_on_their_bounds_are_flagged():
    x = {"kp1": 10.0, "ki1": 9.995, "kd1": 4.0, "ke1": 2.0, "kpd1": 0.0}
    bounds = {"kp1": (0, 10), "ki1": (0, 10), "kd1": (0, 10), "ke1": (0, 2), "kpd1": (0, 10)}
    hits = {b.name: b.side for b in on_bounds(x, bounds)}
    assert hits == {"kp1": "upper", "ki1": "upper", "ke1": "upper", "kpd1": "lower"}
    # just outside the tolerance (1e-3 of the range) is not on the bound
    assert on_bounds({"kp1": 9.98}, {"kp1": (0, 10)}) == []


def test_the_report_flags_tuned_optima_on_their_bounds():
    rep = Reproduction(out=Path("."), cases=(1,), quick=False)
    rep.tuned_info = {
        "PID": {"x": {"kp1": 10.0, "ki1": 10.0, "kd1": 3.0}, "J": 0.03, "run": "wca/run_0"},
        "Fuzzy": {"x": {"ke1": 2.0, "kpi1": 10.0, "kpd1": 4.0}, "J": 0.01, "run": "wca/run_0"},
    }
    line = RC.bounds_summary(rep)
    for name in ("kp1 = 10", "ki1 = 10", "ke1 = 2", "kpi1 = 10"):
        assert name in line
    assert "kd1" not in line and "kpd1" not in line
    table = "\n".join(RC._tuned_md(rep))
    assert "upper bound of [0, 10]" in table and "upper bound of [0, 2]" in table


@pytest.mark.parametrize("label", ["PID", "Fuzzy", "CDM-OPT"])
def test_search_bounds_are_those_of_the_case_files(label):
    import re
    import tomllib

    from lfckit.examples import example_path
    from lfckit.experiments.facts import TUNED_CASES, search_bounds

    with example_path(TUNED_CASES[label]).open("rb") as f:
        tune = tomllib.load(f)["tune"]
    got = search_bounds()[label]
    for p, lo, hi in zip(tune["parameters"], tune["lower"], tune["upper"], strict=True):
        named = {k: v for k, v in got.items() if k == p or re.sub(r"(\[\d+\]|\d+)$", "", k) == p}
        assert named and all(v == (lo, hi) for v in named.values()), p
