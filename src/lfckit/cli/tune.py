"""``lfckit tune``: tune the controller of a case file with one optimizer run.

Writes to ``--out DIR`` (atomically, file by file): ``best.toml`` (a ready case file with the
tuned controller), ``history.csv``, ``history.json``, ``result.json`` and ``convergence.png``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from lfckit.errors import ConfigError

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``tune`` command to the ``lfckit`` parser."""
    t = subparsers.add_parser(
        "tune",
        help="tune a case's controller (its [tune] table) with one optimizer run",
        description="Tune the controller of CASE (its [tune] table) with one optimizer run "
        "and write best.toml, history.csv/.json, result.json and "
        "convergence.png to --out.",
    )
    t.add_argument(
        "case",
        help="case file (TOML) with a [tune] table, or a built-in example "
        "name (e.g. paper-tune-cdm-opt)",
    )
    t.add_argument("--optimizer", default="wca", help="wca, ga, pso, de or cmaes (default: wca)")
    t.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    t.add_argument("--pop", type=int, default=50, help="population size (default: 50)")
    t.add_argument("--iters", type=int, default=50, help="iterations (default: 50)")
    t.add_argument("--out", metavar="DIR", help="output folder (required unless --dry-run)")
    t.add_argument(
        "--dry-run",
        action="store_true",
        help="validate the case, its [tune] table and the settings, then stop",
    )
    t.add_argument("--no-progress", action="store_true", help="no progress bar")
    t.set_defaults(func=_cmd_tune)


def _check_writable(out: Path) -> None:
    from lfckit._io import check_writable_dir

    check_writable_dir(out)


class _Progress:
    """rich progress bar on stderr: iteration, best J, ETA (picklable not needed: in-process)."""

    def __init__(self, iters: int, enabled: bool) -> None:
        self.iters = iters
        self.enabled = enabled
        self._bar: Any = None
        self._task: Any = None

    def __enter__(self) -> _Progress:
        if self.enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(
                TextColumn("tuning"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("best J {task.fields[best]}"),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=Console(file=sys.stderr),
                transient=False,
            )
            self._bar.__enter__()
            self._task = self._bar.add_task("tune", total=self.iters + 1, best="—")
        return self

    def __call__(self, record: Any) -> None:
        if self._bar is not None:
            self._bar.update(self._task, completed=record.iteration + 1, best=f"{record.best:.6g}")

    def __exit__(self, *exc: Any) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)


def _history_csv(result: Any) -> str:
    lines = ["iteration,best,mean,nfev,time"]
    for r in result.history:
        lines.append(f"{r.iteration},{r.best!r},{r.mean!r},{r.nfev},{r.time!r}")
    return "\n".join(lines) + "\n"


def _plot_convergence(result: Any, path: Path) -> None:
    from matplotlib.figure import Figure

    from lfckit.plotting import save_figure

    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.add_subplot(1, 1, 1)
    it = result.history.iteration
    best = result.history.best
    ax.plot(it, best, marker="o", ms=3, lw=1.4, label=result.optimizer.upper())
    ax.set_xlabel("iteration")
    ax.set_ylabel("best J")
    if len(best) and best.min() > 0 and best.max() / best.min() > 50:
        ax.set_yscale("log")
    ax.set_title(f"convergence ({result.optimizer}, seed {result.seed}): J = {result.fun:.5g}")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path)


def _cmd_tune(args: argparse.Namespace) -> int:
    import tomli_w

    import lfckit
    from lfckit._io import atomic_write_json, atomic_write_text
    from lfckit.optim.registry import OPTIMIZERS
    from lfckit.tuning.problem import TuningProblem
    from lfckit.tuning.tune import tune

    if args.optimizer not in OPTIMIZERS:
        raise ConfigError(
            f"unknown optimizer {args.optimizer!r}; valid: {', '.join(OPTIMIZERS)}",
            field="--optimizer",
        )
    for name in ("pop", "iters"):
        if getattr(args, name) < 1:
            raise ConfigError(f"must be >= 1, got {getattr(args, name)}", field=f"--{name}")
    if args.seed < 0:
        raise ConfigError(f"must be >= 0, got {args.seed}", field="--seed")
    if not args.out and not args.dry_run:
        raise ConfigError("is required (or give --dry-run)", field="--out")
    case = lfckit.load_case(args.case)
    problem = TuningProblem.from_case(case)
    from lfckit.optim.registry import get_optimizer

    # the optimizer's settings are checked before the long computation
    get_optimizer(args.optimizer)(
        problem.lower, problem.upper, pop_size=args.pop, max_iter=args.iters, rng=args.seed
    )
    if args.dry_run:
        print(problem.describe() if hasattr(problem, "describe") else problem.names)
        return 0
    out = Path(args.out)
    _check_writable(out)
    print(
        f"tuning {case.name or case.source}: {problem.dim} variables "
        f"({', '.join(problem.names)}), {len(problem.scenarios)} scenario(s), "
        f"{args.optimizer} pop {args.pop} × {args.iters} iterations, seed {args.seed}",
        file=sys.stderr,
    )
    show = not args.no_progress and sys.stderr.isatty()
    with _Progress(args.iters, show) as progress:
        result = tune(
            problem,
            args.optimizer,
            seed=args.seed,
            pop=args.pop,
            iters=args.iters,
            callback=progress,
        )
    best_x = result.x_vector
    header = (
        f"# Tuned by `lfckit tune` ({result.optimizer}, seed {args.seed}, pop {args.pop},"
        f" {args.iters} iterations): J = {result.fun:.8g}\n"
        + "".join(f"#   {k} = {v:.10g}\n" for k, v in result.x.items())
    )
    try:
        atomic_write_text(out / "best.toml", header + tomli_w.dumps(problem.case_dict(best_x)))
    except ValueError as exc:  # e.g. a value TOML cannot hold
        print(f"lfckit: warning: best.toml not written ({exc}); see result.json", file=sys.stderr)
    atomic_write_text(out / "history.csv", _history_csv(result))
    atomic_write_json(
        out / "history.json",
        {
            "optimizer": result.optimizer,
            "seed": args.seed,
            "columns": ["iteration", "best", "mean", "nfev", "time"],
            "history": result.history.to_dicts(),
        },
    )
    doc = result.to_dict()
    doc["case"] = str(case.source) if case.source else None
    doc["settings"] = {
        "optimizer": args.optimizer,
        "seed": args.seed,
        "pop": args.pop,
        "iters": args.iters,
    }
    _plot_convergence(result, out / "convergence.png")
    # result.json last: its presence means the folder is complete
    atomic_write_json(out / "result.json", doc)
    print(
        f"best J = {result.fun:.6g}  ({result.nfev} evaluations, {result.n_penalized} "
        f"penalised, {result.wall_time:.1f} s)"
    )
    for k, v in result.x.items():
        print(f"  {k:<10} {v:.6g}")
    for k, v in result.scenario_J.items():
        print(f"  J[{k}] = {v:.6g}")
    if (out / "best.toml").exists():
        print(
            f"written to {out}/: best.toml, history.csv, history.json, result.json, convergence.png"
        )
    else:
        print(
            f"written to {out}/: history.csv, history.json, result.json, convergence.png "
            "(no best.toml: no candidate could be designed)"
        )
    return 0
