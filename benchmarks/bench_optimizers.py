"""Per-iteration overhead of each optimizer (ask + tell, objective excluded).

Run: ``PYTHONPATH=src python benchmarks/bench_optimizers.py [--pop 50] [--dim 7] [--iters 200]``

The objective is trivial (a row sum), so the time measured is the optimizer's own bookkeeping
for one iteration of ``pop_size`` candidates. The last column relates it to the cost of the
iteration's batch simulation, assuming ``--sim-ms`` per candidate (DESIGN.md: about 1 ms per
60-s simulation for the hand-written numba loop at dt = 5 ms), so one can check that the
optimizer overhead stays below 10 % of a WCA tuning run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from lfckit.optim import OPTIMIZERS


def _objective_time(x: np.ndarray) -> float:
    t0 = time.perf_counter()
    np.sum(x, axis=1)
    return time.perf_counter() - t0


def overhead_per_iteration(
    name: str, pop: int, dim: int, iters: int, seed: int, options: dict | None = None
) -> float:
    """Seconds per iteration spent in ask()+tell() (excluding the objective)."""
    opt = OPTIMIZERS[name](
        [-1.0] * dim, [1.0] * dim, pop_size=pop, max_iter=iters, rng=seed, **(options or {})
    )
    x = opt.ask()
    opt.tell(np.sum(x, axis=1))  # iteration 0 (initial population) not timed
    t_obj = 0.0
    t0 = time.perf_counter()
    while not opt.done:
        x = opt.ask()
        t_obj += _objective_time(x)
        opt.tell(np.sum(x, axis=1))
    return (time.perf_counter() - t0 - t_obj) / iters


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pop", type=int, default=50)
    parser.add_argument("--dim", type=int, default=7)
    parser.add_argument("--iters", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--sim-ms", type=float, default=1.0, help="assumed simulation time per candidate, ms"
    )
    args = parser.parse_args()
    cases = [(name, name, None) for name in OPTIMIZERS]
    cases.insert(1, ("wca", "wca (sequential)", {"order": "sequential"}))
    batch_ms = args.sim_ms * args.pop
    print(
        f"pop_size={args.pop}, d={args.dim}, {args.iters} iterations, best of "
        f"{args.repeats}; batch simulation assumed {batch_ms:.0f} ms/iteration"
    )
    print(f"{'optimizer':18s} {'us/iteration':>14s} {'% of batch sim':>15s}")
    for name, label, options in cases:
        best = min(
            overhead_per_iteration(name, args.pop, args.dim, args.iters, seed, options)
            for seed in range(args.repeats)
        )
        us = best * 1e6
        print(f"{label:18s} {us:14.1f} {100 * us / (batch_ms * 1e3):14.2f}%")


if __name__ == "__main__":
    main()
