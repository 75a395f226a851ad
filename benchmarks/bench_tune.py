"""Benchmark: one WCA run (50 × 50) on the paper's CDM-OPT problem (Case 1 protocol).

Reports, per seed: wall time of ``lfckit.tuning.tune.tune``, the time spent inside the batch
simulator during the run, the same simulations replayed alone (the exact member batches the
run simulated, recorded and re-timed in this process), the optimizer + problem overhead as a
ratio, the J reached, and J of the best candidate re-checked with the case's dt (1 ms).

Usage::

    python benchmarks/bench_tune.py [--seeds 0 1] [--pop 50] [--iters 50]
        [--case paper-tune-cdm-opt]

The paper's Table 3 (WCA over 10 runs): min 0.0312, mean 0.0336, max 0.03635.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import lfckit
from lfckit.sim.simulate import simulate_members
from lfckit.tuning.problem import TuningProblem
from lfckit.tuning.tune import tune

PAPER_WCA = {"min": 0.0312, "mean": 0.0336, "max": 0.03635}


class RecordingProblem(TuningProblem):
    """The problem, recording every batch it hands to the simulator and the time inside."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.batches: list[list] = []
        self.sim_time = 0.0

    def _simulate(self, members):
        t0 = time.perf_counter()
        out = super()._simulate(members)
        self.sim_time += time.perf_counter() - t0
        self.batches.append(list(members))
        return out


def replay(problem: RecordingProblem) -> float:
    """Time the recorded batches again, simulator only (same members, same settings)."""
    t0 = time.perf_counter()
    for members in problem.batches:
        simulate_members(
            members,
            windows=[problem.window],
            store=False,
            signals=list(problem.signals),
            xmax=problem.xmax,
        )
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="paper-tune-cdm-opt")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--pop", type=int, default=50)
    ap.add_argument("--iters", type=int, default=50)
    args = ap.parse_args()

    case = lfckit.load_case(args.case)
    warm = TuningProblem.from_case(case)
    warm.evaluate(np.vstack([warm.x_case(), warm.lower, warm.upper]))  # compile / warm caches
    j_paper = warm.evaluate(warm.x_case()[None])[0]
    print(
        f"case {args.case}: {warm.dim} variables {list(warm.names)}, "
        f"{len(warm.scenarios)} scenarios, dt {warm.dt * 1e3:g} ms, horizon "
        f"{warm.scenarios[0].t_end:g} s; J(paper optimum) = {j_paper:.5f}"
    )
    print(
        f"{'seed':>4} {'J':>9} {'J@1ms':>9} {'wall s':>7} {'in sim s':>8} {'replay s':>8} "
        f"{'ovh/in':>7} {'ovh/replay':>10} {'members':>8} {'penal.':>6}"
    )
    js, walls, ratios = [], [], []
    for seed in args.seeds:
        prob = RecordingProblem(case, warm.spec)
        t0 = time.perf_counter()
        res = tune(prob, "wca", seed=seed, pop=args.pop, iters=args.iters, check=False)
        wall = time.perf_counter() - t0
        sim_in = prob.sim_time
        n_members = sum(len(b) for b in prob.batches)
        t_replay = replay(prob)
        check = float(prob.with_dt(case.scenario.dt).evaluate(res.x_vector[None])[0])
        r_in = (wall - sim_in) / sim_in
        r_replay = (wall - t_replay) / t_replay
        js.append(res.fun)
        walls.append(wall)
        ratios.append(r_replay)
        print(
            f"{seed:>4} {res.fun:>9.5f} {check:>9.5f} {wall:>7.1f} {sim_in:>8.1f} "
            f"{t_replay:>8.1f} {r_in:>7.1%} {r_replay:>10.1%} {n_members:>8} "
            f"{res.n_penalized:>6}"
        )
        print("     x =", {k: round(v, 4) for k, v in res.x.items()})
    print(
        f"WCA over {len(js)} seed(s): min {min(js):.5f}, mean {statistics.fmean(js):.5f}, "
        f"max {max(js):.5f}; wall {statistics.fmean(walls):.1f} s/run; overhead vs the "
        f"replayed simulations {statistics.fmean(ratios):.1%}"
    )
    print(
        f"paper Table 3 (WCA, 10 runs): min {PAPER_WCA['min']}, mean {PAPER_WCA['mean']}, "
        f"max {PAPER_WCA['max']}"
    )


if __name__ == "__main__":
    main()
