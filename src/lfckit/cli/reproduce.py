"""``lfckit reproduce``: rerun the paper's Cases 1–6 and write tables, figures and a report.

Thin: parses the options and calls :func:`lfckit.experiments.reproduce`.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import Any

from lfckit.errors import ConfigError, LfcError

__all__ = ["register"]


def _cases(text: str) -> list[int]:
    try:
        out = [int(x) for x in text.replace(" ", "").split(",") if x]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a comma-separated list of case numbers 1-6, got {text!r}"
        ) from None
    if not out or any(c < 1 or c > 6 for c in out):
        raise argparse.ArgumentTypeError(f"case numbers must be 1-6, got {text!r}")
    return out


def _positive(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return v


def _cmd(args: argparse.Namespace) -> int:
    from lfckit.experiments import reproduce
    from lfckit.experiments.reproduce import check_writable

    if args.workers is not None and args.scheduler is not None:
        raise ConfigError("give --workers or --scheduler, not both", field="--scheduler")
    check_writable(args.out, resume=args.resume)
    try:
        rep = reproduce(
            args.out,
            cases=args.case,
            quick=args.quick,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=args.resume,
            progress=not args.no_progress,
        )
    except KeyboardInterrupt:
        kept = len(list(Path(args.out, "case1").rglob("run_*.json")))
        what = f"{kept} finished Case 1 run(s) kept" if 1 in args.case else "nothing to keep"
        print(
            f"lfckit: interrupted; {what} in {args.out} (marked INCOMPLETE); "
            f"continue with: {_resume_command(args)}",
            file=sys.stderr,
        )
        return 130
    except OSError as exc:  # a full disk mid-run (lfckit._io.OutputError and the like)
        reason = str(exc) if isinstance(exc, LfcError) else f"{exc.strerror or exc}"
        raise ConfigError(
            f"{reason}; {args.out} is marked INCOMPLETE with its finished Case 1 runs: free "
            f"space, then continue with: {_resume_command(args)}",
            field="--out",
        ) from None
    print(
        f"reproduction written to {rep.out} ({rep.timings.get('total', 0):.1f} s); "
        f"open {rep.out / 'report.html'}",
        file=sys.stderr,
    )
    return 0


def _resume_command(args: argparse.Namespace) -> str:
    """The command line that continues this reproduction."""
    parts = ["lfckit", "reproduce"]
    if sorted(args.case) != [1, 2, 3, 4, 5, 6]:
        parts += ["--case", ",".join(str(c) for c in sorted(set(args.case)))]
    if args.quick:
        parts.append("--quick")
    if args.workers is not None:
        parts += ["--workers", str(args.workers)]
    if args.scheduler is not None:
        parts += ["--scheduler", shlex.quote(args.scheduler)]
    parts += ["--out", shlex.quote(str(args.out)), "--resume"]
    return " ".join(parts)


def register(subparsers: Any) -> None:
    """Add the ``reproduce`` command to the ``lfckit`` parser."""
    p = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's Cases 1-6 (tables, figures, report)",
        description="Run the paper's Cases 1-6 with its printed controllers and lfckit's own "
        "tuning, compare with the printed tables cell by cell and write CSV, "
        "Markdown, PNG figures, report.md and a self-contained report.html.",
    )
    p.add_argument(
        "--case",
        type=_cases,
        default=[1, 2, 3, 4, 5, 6],
        metavar="1,2,...",
        help="cases to run (default: all)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="small Case 1 budget (2 runs, pop 10, 4 iterations): a smoke test",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--workers",
        type=_positive,
        metavar="N",
        help="local worker processes for the Case 1 study (default: all cores)",
    )
    g.add_argument(
        "--scheduler",
        metavar="ADDR",
        help="Dask scheduler address for the Case 1 study (tcp://host:8786)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="reuse finished Case 1 runs of an earlier reproduction in --out",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress display")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.set_defaults(func=_cmd)
