"""``lfckit analyze``: linearise a case and print its modes (eigenvalues, damping, frequency).

Registered by :func:`register`; the command is a thin wrapper of :mod:`lfckit.analysis`.
``--export FILE.npz|FILE.json`` writes the closed loop, the open-loop plant and the
controllers as plain arrays that python-control loads (:func:`export_models`); ``--margins``
prints the gain and phase margins of each area's loop with python-control
(:func:`loop_margins`).
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

import numpy as np

from lfckit.errors import ConfigError

__all__ = ["export_models", "loop_margins", "register"]

EXPORT_FORMATS = ("npz", "json")


def _ss_dict(m: Any) -> dict[str, Any]:
    return {
        "A": m.A.tolist(),
        "B": m.B.tolist(),
        "C": m.C.tolist(),
        "D": m.D.tolist(),
        "states": list(m.state_names),
        "inputs": list(m.input_names),
        "outputs": list(m.output_names),
    }


def export_models(
    case: Any, path: str, *, nonlinear: str = "removed", pade_order: int = 3
) -> dict[str, Any]:
    """Write the linear models of ``case`` to ``path`` (``.npz`` or ``.json``) and return them.

    Contents: ``closed_loop`` (inputs the loads ``load1 …``, outputs every signal),
    ``open_loop`` (the plant: inputs loads and ``pc1 …``), each with ``A B C D`` and the
    ``states``/``inputs``/``outputs`` names, and ``controllers``: per area ``num``, ``den`` of
    ACE_i → ΔPc_i (descending powers of s, the feedback sign included). In a ``.npz`` the keys
    are ``closed_loop.A`` …, ``controller1.num`` …; it loads without pickle. In python-control::

        d = np.load("m.npz")
        G = control.ss(d["closed_loop.A"], d["closed_loop.B"], d["closed_loop.C"],
                       d["closed_loop.D"], outputs=list(d["closed_loop.outputs"]))
        K1 = control.tf(d["controller1.num"], d["controller1.den"])

    Units: time s, Δf Hz, powers pu.
    """
    from pathlib import Path

    from lfckit._io import atomic_open, atomic_write_json
    from lfckit.analysis import _system_and_controller, linearize, plant

    closed = linearize(case, nonlinear=nonlinear, pade_order=pade_order)
    open_ = plant(case, nonlinear=nonlinear, pade_order=pade_order)
    system, ctrl = _system_and_controller(case, None)
    ctrls = []
    for i in range(system.n_areas):
        num, den = ctrl.transfer_function(system, i + 1)
        ctrls.append({"area": i + 1, "num": list(map(float, num)), "den": list(map(float, den))})
    doc = {
        "case": case.name or str(case.source),
        "nonlinear": nonlinear,
        "pade_order": pade_order,
        "units": {"t": "s", "df": "Hz", "other signals": "pu"},
        "closed_loop": _ss_dict(closed),
        "open_loop": _ss_dict(open_),
        "controllers": ctrls,
    }
    if Path(path).suffix.lower() == ".json":
        atomic_write_json(path, doc)
        return doc
    arrays: dict[str, Any] = {}
    for part in ("closed_loop", "open_loop"):
        for k, v in doc[part].items():
            arrays[f"{part}.{k}"] = np.asarray(v, dtype=str if k[0].islower() else float)
    for c in ctrls:
        arrays[f"controller{c['area']}.num"] = np.asarray(c["num"])
        arrays[f"controller{c['area']}.den"] = np.asarray(c["den"])
    with atomic_open(path, "wb") as fh:
        np.savez(fh, **arrays)
    return doc


def loop_margins(case: Any, *, nonlinear: str = "removed", pade_order: int = 3) -> list[dict]:
    """Gain and phase margins of each area's loop, the other areas' loops closed.

    The loop of area i is broken at its control signal: ``L_i(s) = −K_i(s) G_ii(s)`` with
    ``G_ii`` the response of ACE_i to ΔPc_i while every other area runs its own controller
    and ``K_i`` the controller ACE_i → ΔPc_i (sign included). Needs python-control.

    Returns
    -------
    list of dict
        Per area: ``gain_margin`` (factor; ``None`` = infinite), ``gain_margin_db``,
        ``phase_margin`` (degrees), ``w_gain_crossover``, ``w_phase_crossover`` (rad/s).
    """
    try:
        import control
    except ImportError:
        raise ConfigError(
            "--margins needs python-control: pip install 'lfckit[analysis]' (or control)",
            field="--margins",
        ) from None
    from lfckit.analysis import _system_and_controller, plant

    system, ctrl = _system_and_controller(case, None)
    n = system.n_areas
    g = plant(case, nonlinear=nonlinear, pade_order=pade_order).select(
        inputs=[f"pc{i + 1}" for i in range(n)], outputs=[f"ace{i + 1}" for i in range(n)]
    )
    gss = control.ss(g.A, g.B, g.C, g.D)
    ks = [ctrl.transfer_function(system, i + 1) for i in range(n)]
    out = []
    for i in range(n):
        num, den = ks[i]
        if len(num) > len(den):
            raise ConfigError(
                f"area {i + 1}: the controller's transfer function is improper (ideal "
                "derivative); margins need a proper controller (a derivative filter n)",
                field="--margins",
            )
        # the other areas' controllers, area i's replaced by 0: u = K y (sign in K)
        others = [control.tf([0.0], [1.0]) if j == i else control.tf(*ks[j]) for j in range(n)]
        kdiag = control.append(*[control.ss(k) for k in others])
        gi = control.feedback(gss, kdiag, sign=+1)
        loop = -control.tf(num, den) * control.ss2tf(gi[i, i])
        gm, pm, wpc, wgc = control.margin(loop)
        finite = bool(np.isfinite(gm))
        out.append(
            {
                "area": i + 1,
                "gain_margin": float(gm) if finite else None,
                "gain_margin_db": float(20 * np.log10(gm)) if finite and gm > 0 else None,
                "phase_margin": float(pm) if np.isfinite(pm) else None,
                "w_phase_crossover": float(wpc) if np.isfinite(wpc) else None,
                "w_gain_crossover": float(wgc) if np.isfinite(wgc) else None,
            }
        )
    return out


def _print_margins(rows: list[dict]) -> None:
    def f(v: float | None, spec: str) -> str:
        return "inf" if v is None else format(v, spec)

    head = (
        f"{'area':>4} {'gain margin':>12} {'GM (dB)':>9} {'w180 (rad/s)':>13} "
        f"{'phase margin (°)':>17} {'wc (rad/s)':>11}"
    )
    print("loop margins (each area's loop broken at its ΔPc, the others closed):")
    print(head)
    print("-" * len(head))
    for r in rows:
        print(
            f"{r['area']:>4} {f(r['gain_margin'], '.4g'):>12} {f(r['gain_margin_db'], '.3g'):>9} "
            f"{f(r['w_phase_crossover'], '.4g'):>13} {f(r['phase_margin'], '.4g'):>17} "
            f"{f(r['w_gain_crossover'], '.4g'):>11}"
        )


def _cmd_analyze(args: argparse.Namespace) -> int:
    import lfckit
    from lfckit._io import check_output_file, image_formats, output_errors
    from lfckit.analysis import linearize, modal_analysis

    case = lfckit.load_case(args.case)
    if args.plot:
        check_output_file(args.plot, kinds=image_formats(), field="--plot")
    if args.export:
        check_output_file(args.export, kinds=EXPORT_FORMATS, field="--export")
        if not args.export.lower().endswith(tuple(f".{k}" for k in EXPORT_FORMATS)):
            raise ConfigError(f"{args.export}: give a .npz or .json file name", field="--export")
    lin = linearize(case, nonlinear=args.nonlinear, pade_order=args.pade)
    modes = modal_analysis(lin)
    margins = (
        loop_margins(case, nonlinear=args.nonlinear, pade_order=args.pade) if args.margins else None
    )
    if args.json:
        d = modes.to_dict()
        if margins is not None:
            d["margins"] = margins
        print(json.dumps(d))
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
        if margins is not None:
            _print_margins(margins)
    if args.export:
        with output_errors(args.export, field="--export"):
            export_models(case, args.export, nonlinear=args.nonlinear, pade_order=args.pade)
        if not args.json:
            print(f"state space written to {args.export} (closed loop, open loop, controllers)")
    if args.plot:
        from lfckit.analysis import plot_pole_map
        from lfckit.plotting import save_figure

        fig = plot_pole_map(modes, title=case.name or None)
        with output_errors(args.plot, field="--plot"):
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
        "--export",
        metavar="FILE.npz|FILE.json",
        help="write closed-loop and open-loop A, B, C, D and the controllers (python-control)",
    )
    a.add_argument(
        "--margins",
        action="store_true",
        help="gain and phase margins of each area's loop (needs python-control)",
    )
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
