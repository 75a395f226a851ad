"""``lfckit simulate``: simulate a case file (or a sweep of it) and print its indices."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``simulate`` command to the ``lfckit`` parser."""
    s = subparsers.add_parser("simulate", help="simulate a case file and print its indices")
    s.add_argument(
        "case",
        nargs="?",
        default="paper-case2-pid",
        help="case file (TOML) or built-in example name (default: paper-case2-pid)",
    )
    s.add_argument("--json", action="store_true", help="print the indices as one JSON object")
    s.add_argument("--plot", metavar="FILE.png", help="write a plot of the responses")
    s.add_argument("--csv", metavar="FILE.csv", help="write the trajectories as CSV")
    s.add_argument(
        "--sweep",
        metavar="PARAMS.csv",
        help="CSV of parameter rows (kp1, ki2, Tg1 …); prints a JSON list",
    )
    s.add_argument("--compact", action="store_true", help="one-line JSON for --sweep")
    s.set_defaults(func=_cmd_simulate)


def _fmt(v: float | None) -> str:
    if v is None:
        return "—"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return f"{v:.4g}"


def _print_table(d: dict[str, Any]) -> None:
    cols = ["ISE", "ITSE", "IAE", "ITAE", "settling_time", "overshoot", "undershoot", "final"]
    head = f"{'signal':<8}" + "".join(f"{c:>14}" for c in cols)
    print(head)
    print("-" * len(head))
    for name, ind in d["signals"].items():
        print(f"{name:<8}" + "".join(f"{_fmt(ind[c]):>14}" for c in cols))
    j = d["J"]
    print("-" * len(head))
    print(f"{'J (Σ Δf)':<8}" + "".join(f"{_fmt(j[c]):>14}" for c in cols[:4]))
    print(f"window {d['window'][0]:g}–{d['window'][1]:g} s; {d['message']}")


def _cmd_simulate(args: argparse.Namespace) -> int:
    import lfckit
    from lfckit.config.sweep import run_sweep

    case = lfckit.load_case(args.case)
    if args.sweep:
        out = run_sweep(case, args.sweep)
        print(json.dumps(out, indent=None if args.compact else 2))
        return 0
    res = lfckit.simulate(case, store=bool(args.plot or args.csv))
    d = res.to_dict()
    if args.json:
        print(json.dumps(d, indent=2))
    else:
        print(f"case: {case.name or case.source}")
        _print_table(d)
        for w in range(1, len(res.windows)):
            j = res.to_dict(w)["J"]
            print(
                f"J over {res.windows[w][0]:g}–{res.windows[w][1]:g} s: "
                + ", ".join(f"{k} {_fmt(v)}" for k, v in j.items())
            )
    if args.csv:
        from lfckit._io import atomic_open

        with atomic_open(args.csv, "w", newline="") as fh:
            res.to_pandas().to_csv(fh)
    if args.plot:
        from lfckit.plotting import plot_responses, save_figure

        fig = plot_responses([res], [case.name or "response"], title=case.name or None)
        save_figure(fig, args.plot)
        if not args.json:
            print(f"plot written to {args.plot}")
    return 0 if res.success else 3
