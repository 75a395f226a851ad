"""``lfckit cdm design`` / ``lfckit cdm check``: the CDM toolkit on the command line."""

from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np

from lfckit.errors import ConfigError

__all__ = ["MODES", "register"]

#: ``lfckit cdm design --mode`` choices; the library's hints name the last three
MODES = ("paper", "exact", "lstsq", "rows")


def _floats(text: str, name: str) -> list[float]:
    try:
        vals = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        raise ConfigError(f"{name} must be a list of numbers, got {text!r}") from None
    if not vals or not all(np.isfinite(vals)):
        raise ConfigError(f"{name} must be a non-empty list of finite numbers, got {text!r}")
    return vals


def _plant(args: argparse.Namespace, area: int) -> Any:
    import lfckit
    from lfckit.cdm import area_plant

    case = lfckit.load_case(args.case)
    sysm = case.system
    if not 1 <= area <= sysm.n_areas:
        raise ConfigError(f"--area {area}: the system has {sysm.n_areas} area(s)")
    return case, area_plant(sysm, area)


def _area_path(path: str, area: int) -> str:
    """``x.svg`` → ``x_area1.svg`` (no suffix: ``.png``)."""
    from pathlib import Path

    q = Path(path)
    return str(q.with_name(f"{q.stem}_area{area}{q.suffix or '.png'}"))


def _check_diagram(args: argparse.Namespace) -> None:
    """Refuse an unusable ``--diagram`` path before any design work."""
    from lfckit._io import check_output_file, image_formats

    if args.diagram:
        check_output_file(args.diagram, kinds=image_formats(), field="--diagram")


def _print_verdict(v: Any) -> None:
    """Coefficients, stability indices γ (with γ* and the margin), roots and the message."""

    def row(x: Any) -> str:
        return "—" if x is None else np.array2string(np.asarray(x), precision=4, separator=", ")

    print("P(s) coefficients (highest power first):", row(v.coefficients))
    print("γ_i  = a_i² / (a_{i+1} a_{i-1}):", row(v.gamma))
    print("γ*_i = 1/γ_{i+1} + 1/γ_{i-1}:   ", row(v.gamma_star))
    print("γ_i / (1.12 γ*_i):              ", row(v.margin))
    print("roots (rad/s):")
    for r in v.roots:
        print(f"    {r.real:+.6g} {r.imag:+.6g}j")
    print(v.message)


def _diagram(p: Any, path: str, label: str) -> None:
    from lfckit._io import output_errors
    from lfckit.cdm import plot_coefficient_diagram
    from lfckit.plotting import save_figure

    fig = plot_coefficient_diagram(np.asarray(p, float), label=label)
    with output_errors(path, field="--diagram"):
        save_figure(fig, path)


def _cmd_design(args: argparse.Namespace) -> int:
    from lfckit.cdm import cdm_design, paper_cdm_opt_design

    _check_diagram(args)
    gamma = _floats(args.gamma, "--gamma")
    rows = None
    if args.mode == "rows":
        if not args.rows:
            raise ConfigError("--mode rows needs --rows, the powers of s to match, e.g. '0 1 3'")
        rows = [int(r) for r in _floats(args.rows, "--rows")]
        if any(r < 0 or r != f for r, f in zip(rows, _floats(args.rows, "--rows"), strict=True)):
            raise ConfigError(f"--rows must be powers of s (integers >= 0), got {args.rows!r}")
    elif args.rows:
        raise ConfigError(f"--rows is for --mode rows, not --mode {args.mode}")
    out: list[dict[str, Any]] = []
    areas = [args.area] if args.area else None
    case, _ = _plant(args, 1)
    kb0 = _floats(args.kb0, "--kb0")
    n = case.system.n_areas
    if len(kb0) == 1:
        kb0 = kb0 * n
    if len(kb0) != n:
        raise ConfigError(f"--kb0 needs 1 or {n} values, got {len(kb0)}")
    for area in areas or range(1, n + 1):
        _, pp = _plant(args, area)
        if args.mode == "paper":
            if pp.den.size != 5:
                units = ", ".join(u.type for u in case.system.areas[area - 1].unit_list)
                raise ConfigError(
                    f"area {area} ({units}): --mode paper (rows s0 s1 s3 s5 s6) needs the "
                    f"paper's one-unit plant, deg D = 4; this area's plant has deg D = "
                    f"{pp.den.size - 1}; use --mode exact (a target of degree "
                    f"{2 * (pp.den.size - 1)}) or --mode lstsq with --deg-ac/--deg-bc"
                )
            d = paper_cdm_opt_design(pp.num, pp.den, args.tau, gamma, kb0[area - 1])
        else:
            # default: the structure whose Ac·D + Bc·N has the target's degree len(γ) + 1
            deg = max(len(gamma) + 1 - (pp.den.size - 1), 1) if args.deg_ac is None else args.deg_ac
            d = cdm_design(
                pp.num,
                pp.den,
                deg_ac=deg,
                deg_bc=args.deg_bc or deg,
                integral=True,
                kb0=kb0[area - 1],
                tau=args.tau,
                gamma=gamma,
                a0=kb0[area - 1] * float(pp.num[-1]),
                mode=args.mode,
                rows=rows,
            )
        out.append({"area": area, **d.to_dict()})
        if not args.json:
            print(
                f"== area {area}: N(s) = {np.round(pp.num, 6).tolist()}, "
                f"D(s) = {np.round(pp.den, 6).tolist()}"
            )
            print(d.to_table())
        if args.diagram:
            _diagram(d.achieved, _area_path(args.diagram, area), f"area {area} achieved P")
    if args.json:
        print(json.dumps(out, indent=2))
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    from lfckit.cdm import lipatov_check, table2_cdm_opt
    from lfckit.cdm.presets import paper_printed_polynomials

    _check_diagram(args)
    if args.poly:
        p = _floats(args.poly, "--poly")
        v = lipatov_check(p)
        if args.json:
            print(json.dumps(v.to_dict(), indent=2))
        else:
            _print_verdict(v)
        if args.diagram:
            _diagram(p, args.diagram, "P(s)")
        return 0 if v.hurwitz else 3
    # the paper's Table 2 CDM-OPT: printed P_target against the achieved Ac·D + Bc·N
    case, _ = _plant(args, 1)
    t2 = table2_cdm_opt()
    printed = paper_printed_polynomials()
    rows = []
    for area in range(1, case.system.n_areas + 1):
        _, pp = _plant(args, area)
        ac = np.asarray(t2["areas"][area - 1]["ac"], float)
        bc = np.asarray(t2["areas"][area - 1]["bc"], float)
        achieved = np.polyadd(np.polymul(ac, pp.den), np.polymul(bc, pp.num))
        pa = [a for a in printed["areas"] if a["area"] == area]
        tgt = np.asarray(pa[0]["P_target"], float) if pa else None
        va = lipatov_check(achieved)
        row = {"area": area, "achieved_P": achieved.tolist(), "achieved": va.to_dict()}
        if tgt is not None:
            vt = lipatov_check(tgt)
            row["printed_P_target"] = tgt.tolist()
            row["printed"] = vt.to_dict()
        rows.append(row)
        if not args.json:
            print(f"== area {area}")
            if tgt is not None:
                print("printed P_target :", np.array2string(tgt, precision=4))
                print("   ", vt.message)
            print("achieved Ac·D+Bc·N:", np.array2string(achieved, precision=4))
            print("   ", va.message)
            if tgt is not None:
                print(
                    f"    a0 achieved {achieved[-1]:.4g} vs printed {tgt[-1]:.4g} "
                    f"(ratio {achieved[-1] / tgt[-1]:.3g})"
                )
        if args.diagram:
            _diagram(achieved, _area_path(args.diagram, area), f"area {area} achieved P")
    # the paper designs each area on a decoupled plant; the coupled two-area loop differs
    eig = _coupled_eigenvalues(case, t2)
    if args.json:
        print(
            json.dumps(
                {"areas": rows, "coupled_eigenvalues": [[e.real, e.imag] for e in eig]}, indent=2
            )
        )
    else:
        slow = ", ".join(f"{e.real:.4g}{e.imag:+.4g}j" for e in eig[:6])
        print(
            f"== coupled closed loop (linearised lfckit model, both areas, tie-line): "
            f"slowest eigenvalues {slow}; max Re = {eig.real.max():.4g}"
        )
    return 0


def _coupled_eigenvalues(case: Any, t2: dict[str, Any]) -> np.ndarray:
    from lfckit.control import CDMController
    from lfckit.sim.assemble import assemble
    from lfckit.system.spec import Area, System

    ctrl = CDMController(ac=[a["ac"] for a in t2["areas"]], bc=[a["bc"] for a in t2["areas"]])
    lin = System(
        areas=[
            Area.model_validate({**a.model_dump(), "grc": None, "gdb": None})
            for a in case.system.areas
        ],
        tie_lines=list(case.system.tie_lines),
    )
    core = assemble([lin], [ctrl])
    ev = np.linalg.eigvals(core.A[0])
    ev = ev[np.abs(ev) > 1e-9]  # drop the structural zero of a tie-line loop, if any
    return ev[np.argsort(np.abs(ev.real))]


def register(sub: Any) -> None:
    """Add ``lfckit cdm design|check``."""
    p = sub.add_parser("cdm", help="coefficient diagram method: design and check")
    csub = p.add_subparsers(dest="cdm_command", required=True)
    d = csub.add_parser("design", help="design Ac, Bc from (tau, gamma, kb0) for each area")
    d.add_argument(
        "case",
        nargs="?",
        default="paper-case2-pid",
        help="case file whose system is used (default: the paper's)",
    )
    d.add_argument("--tau", type=float, required=True, help="equivalent time constant (s)")
    d.add_argument("--gamma", required=True, help="stability indices, e.g. '2.5 2 2 2 2'")
    d.add_argument("--kb0", required=True, help="Bc(0) per area (one value or one per area)")
    d.add_argument(
        "--mode",
        choices=MODES,
        default="paper",
        help="paper: the paper's rows s0,s1,s3,s5,s6 (Table 2); exact: square Sylvester solve; "
        "lstsq: least squares on every power of s; rows: match only the powers in --rows",
    )
    d.add_argument(
        "--rows",
        default=None,
        metavar="'0 1 3'",
        help="powers of s matched exactly (--mode rows)",
    )
    d.add_argument(
        "--deg-ac",
        type=int,
        default=None,
        help="degree of Ac (exact/lstsq; default len(gamma) + 1 - deg D)",
    )
    d.add_argument(
        "--deg-bc", type=int, default=None, help="degree of Bc (exact/lstsq; default deg Ac)"
    )
    d.add_argument("--area", type=int, default=None, help="only this area")
    d.add_argument("--json", action="store_true")
    d.add_argument("--diagram", metavar="FILE.png", help="write the coefficient diagram(s)")
    d.set_defaults(func=_cmd_design)
    c = csub.add_parser("check", help="Lipatov check; default: the paper's Table 2 findings")
    c.add_argument("case", nargs="?", default="paper-case2-pid")
    c.add_argument(
        "--poly",
        help="check this polynomial (descending coefficients) instead: prints γ, γ*, roots; "
        "exit 3 when a root has Re >= 0",
    )
    c.add_argument("--json", action="store_true")
    c.add_argument("--diagram", metavar="FILE.png")
    c.set_defaults(func=_cmd_check)
