"""``lfckit study STUDY.toml --out DIR``: many tuning runs, Table 3 statistics, Fig. 4."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

__all__ = ["register"]


def _check_writable(out: Path) -> None:
    from lfckit._io import check_writable_dir

    check_writable_dir(out)


def _check_executor_args(args: argparse.Namespace) -> None:
    """``--workers``/``--dask-local`` >= 1 and a non-empty ``--scheduler``, before any work."""
    from lfckit.errors import ConfigError

    for flag, value in (("--workers", args.workers), ("--dask-local", args.dask_local)):
        if value is not None and value < 1:
            raise ConfigError(f"must be >= 1, got {value}", field=flag)
    if args.scheduler is not None and not args.scheduler.strip():
        raise ConfigError(
            "must be a dask scheduler address like 'tcp://host:8786', got ''", field="--scheduler"
        )


def _write_best(spec: Any, res: Any, out: Path) -> None:
    """``best.toml``: a ready case file with the controller of the study's best run."""
    import tomli_w

    import lfckit
    from lfckit._io import atomic_write_text
    from lfckit.tuning.checks import apply_overrides
    from lfckit.tuning.problem import TuningProblem

    best = min(res.records, key=lambda r: r.fun)
    point = (spec.grid or [None])[best.grid_index] if best.grid_index is not None else None
    problem = TuningProblem.from_case(
        apply_overrides(lfckit.load_case(spec.case_path()), point or {})
    )
    x = list(best.x)
    try:
        body = tomli_w.dumps(problem.case_dict(x))
    except ValueError as exc:
        print(f"lfckit: warning: best.toml not written ({exc})", file=sys.stderr)
        return
    header = (
        f"# Best run of study {spec.name!r}: {best.task_id} ({best.path}), J = {best.fun:.8g}\n"
        + "".join(f"#   {k} = {v:.10g}\n" for k, v in problem.as_dict(x).items())
    )
    atomic_write_text(out / "best.toml", header + body)


def _cmd_study(args: argparse.Namespace) -> int:
    from lfckit.errors import ConfigError
    from lfckit.plotting import save_figure
    from lfckit.studies import (
        file_digest,
        load_study,
        plot_convergence,
        print_progress,
        run_study,
    )
    from lfckit.studies.executors import open_executor
    from lfckit.tuning.tune import tune_run

    _check_executor_args(args)
    spec = load_study(args.study)
    # the case, every grid point and the optimizers' settings are checked before any work
    from lfckit.tuning.checks import check_study

    problem = check_study(spec, candidate=args.dry_run)
    if args.dry_run:
        print(
            f"study {spec.name}: {spec.n_tasks()} run(s) of {', '.join(spec.optimizers)} "
            f"(pop {spec.pop} × {spec.iters}), {problem.dim} variables: ok"
        )
        return 0
    if not args.out:
        raise ConfigError("is required (or give --dry-run)", field="--out")
    out = Path(args.out)
    _check_writable(out)
    extra = {"case": file_digest(spec.case_path())}
    print(
        f"study {spec.name}: {spec.n_tasks()} run(s) of {', '.join(spec.optimizers)} "
        f"(pop {spec.pop} × {spec.iters} iterations) → {out}",
        file=sys.stderr,
    )
    with open_executor(
        workers=args.workers, scheduler=args.scheduler, dask_local=args.dask_local
    ) as ex:
        res = run_study(
            spec,
            tune_run,
            out,
            executor=ex,
            resume=args.resume,
            progress=print_progress(sys.stderr),
            extra_hash=extra,
        )
    table = res.statistics()
    print(table.to_string(index=False))
    try:
        if res.records:
            save_figure(plot_convergence(res), out / "convergence.png")
            _write_best(spec, res, out)
    except OSError as exc:
        raise ConfigError(
            f"cannot write to {out} ({exc.strerror or exc}); the runs are saved, rerun with "
            "--resume",
            field="--out",
        ) from None
    if res.interrupted:
        print(
            f"interrupted: {len(res.records)} of {res.total} run(s) saved; continue with --resume",
            file=sys.stderr,
        )
        return 130
    if res.failures:
        print(
            f"{len(res.failures)} run(s) failed: "
            + "; ".join(f"{k}: {v}" for k, v in list(res.failures.items())[:3]),
            file=sys.stderr,
        )
        return 1
    print(
        f"written to {out}/: table3.csv, table3.md, convergence.png, best.toml, runs/",
        file=sys.stderr,
    )
    return 0


def register(sub: Any) -> None:
    """Add ``lfckit study``."""
    p = sub.add_parser("study", help="run a tuning study (optimizers × seeds), Table 3 statistics")
    p.add_argument("study", help="study file (TOML) with a [study] table")
    p.add_argument("--out", help="study folder (runs are saved there one by one)")
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="validate the study, its case and the optimizer settings, then stop",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--workers",
        type=int,
        default=None,
        help="local worker processes (default: one per core; 1 = serial)",
    )
    g.add_argument("--scheduler", default=None, help="address of a dask scheduler (tcp://…)")
    g.add_argument(
        "--dask-local",
        type=int,
        default=None,
        metavar="N",
        help="start a dask LocalCluster with N worker processes",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted study in the same folder (same spec only)",
    )
    p.set_defaults(func=_cmd_study)
