"""``lfckit analyze``: linearise a case and print its modes (eigenvalues, damping, frequency).

Registered by :func:`register`; the command is a thin wrapper of :mod:`lfckit.analysis`.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

__all__ = ["register"]


def _cmd_analyze(args: argparse.Namespace) -> int:
    import lfckit
    from lfckit.analysis import linearize, modal_analysis

    case = lfckit.load_case(args.case)
    lin = linearize(case, nonlinear=args.nonlinear, pade_order=args.pade)
    modes = modal_analysis(lin)
    if args.json:
        print(json.dumps(modes.to_dict()))
    else:
        print(f"case: {case.name or case.source}")
        print(
            f"linearised with nonlinear channels {args.nonlinear}"
            + (
                f", delays by Padé order {args.pade}"
                if any("pade" in n for n in lin.state_names)
                else ""
            )
            + f": {lin.n_states} states"
        )
        head = (
            f"{'mode':>4} {'Re (1/s)':>12} {'Im (rad/s)':>12} {'damping':>9} "
            f"{'f (Hz)':>9}  dominant states"
        )
        print(head)
        print("-" * len(head))
        for i, lam in enumerate(modes.eigenvalues):
            z = modes.damping[i]
            dom = ", ".join(f"{n} {p:.2f}" for n, p in modes.dominant_states(i, 2))
            zs = "—" if not math.isfinite(z) else f"{z:.4f}"
            print(
                f"{i + 1:>4} {lam.real:>12.5g} {lam.imag:>12.5g} {zs:>9} "
                f"{modes.frequency_hz[i]:>9.4g}  {dom}"
            )
        print("stable" if modes.stable else "UNSTABLE: a mode has Re λ >= 0")
    if args.plot:
        from lfckit.analysis import plot_pole_map
        from lfckit.plotting import save_figure

        fig = plot_pole_map(modes, title=case.name or None)
        save_figure(fig, args.plot)
        if not args.json:
            print(f"pole map written to {args.plot}")
    return 0


def register(sub: Any) -> None:
    """Add the ``analyze`` command to an argparse subparsers object."""
    a = sub.add_parser("analyze", help="linearise a case: modes, damping, participation")
    a.add_argument("case", help="case file (TOML) or built-in example name")
    a.add_argument(
        "--json",
        action="store_true",
        help="print eigenvalues, damping, frequency_hz and participation as JSON",
    )
    a.add_argument("--plot", metavar="FILE.png", help="write a pole map")
    a.add_argument(
        "--nonlinear",
        choices=("removed", "slope"),
        default="removed",
        help="GRC/GDB removed (identity, default) or replaced by their slope at 0",
    )
    a.add_argument(
        "--pade",
        type=int,
        default=3,
        metavar="N",
        help="Padé order for communication delays (default 3)",
    )
    a.set_defaults(func=_cmd_analyze)
