"""Linear analysis: eigenvalues against python-control closed loops built from transfer
functions, against the CDM characteristic polynomial, and the ``analyze`` command."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest

from lfckit.analysis import (
    controller_transfer_functions,
    linearize,
    modal_analysis,
    plant,
)
from lfckit.cdm import area_plant_polynomials
from lfckit.control import CDMController, IController, NoController, PIDController
from lfckit.system import System
from lfckit.system.presets import paper_two_area, thermal_hydro_gas_two_area

control = pytest.importorskip("control")


def match(a: np.ndarray, b: np.ndarray) -> float:
    """Largest relative distance after pairing each eigenvalue of a with its nearest in b."""
    assert a.size == b.size
    b = list(b)
    worst = 0.0
    for x in sorted(a, key=lambda z: -abs(z)):
        k = int(np.argmin([abs(x - y) for y in b]))
        worst = max(worst, abs(x - b[k]) / max(1.0, abs(x)))
        b.pop(k)
    return worst


def unit_tf(u):
    """A unit's transfer function from the formula of its docstring (python-control)."""
    s = control.tf("s")
    if u.type == "thermal":
        return 1 / ((u.Tg * s + 1) * (u.Tt * s + 1))
    if u.type == "reheat":
        return (u.Kr * u.Tr * s + 1) / ((u.Tg * s + 1) * (u.Tt * s + 1) * (u.Tr * s + 1))
    if u.type == "hydro":
        return (
            (u.Tr * s + 1)
            / (u.Rt / u.R * u.Tr * s + 1)
            / (u.Tg * s + 1)
            * (1 - u.Tw * s)
            / (1 + 0.5 * u.Tw * s)
        )
    if u.type == "gas":
        return (
            (u.X * s + 1)
            / (u.Y * s + 1)
            / (u.c + u.b * s)
            * (1 - u.T_CR * s)
            / (1 + u.T_F * s)
            / (1 + u.T_CD * s)
        )
    raise ValueError(u.type)


def closed_loop_by_interconnect(system: System, ks: list):
    """Build the LFC closed loop block by block with control.interconnect."""
    blocks = []
    na = system.n_areas
    for i, a in enumerate(system.areas, start=1):
        blocks.append(
            control.tf2ss(
                control.tf([1.0], [a.M, a.D]), inputs=f"acc{i}", outputs=f"df{i}", name=f"P{i}"
            )
        )
        blocks.append(
            control.summing_junction(
                [f"pm{i}", f"-load{i}", f"-ptie{i}"], f"acc{i}", name=f"swing{i}"
            )
        )
        blocks.append(control.summing_junction([f"bdf{i}", f"ptie{i}"], f"ace{i}", name=f"ace{i}"))
        blocks.append(
            control.tf2ss(
                control.tf([a.B], [1.0]), inputs=f"df{i}", outputs=f"bdf{i}", name=f"B{i}"
            )
        )
        blocks.append(control.tf2ss(ks[i - 1], inputs=f"ace{i}", outputs=f"u{i}", name=f"K{i}"))
        pms = []
        for j, u in enumerate(a.unit_list, start=1):
            tag = f"{i}_{j}"
            blocks.append(
                control.tf2ss(
                    control.tf([u.alpha], [1.0]),
                    inputs=f"u{i}",
                    outputs=f"au{tag}",
                    name=f"alpha{tag}",
                )
            )
            blocks.append(
                control.tf2ss(
                    control.tf([1 / u.R], [1.0]),
                    inputs=f"df{i}",
                    outputs=f"dr{tag}",
                    name=f"droop{tag}",
                )
            )
            blocks.append(
                control.summing_junction([f"au{tag}", f"-dr{tag}"], f"e{tag}", name=f"gin{tag}")
            )
            blocks.append(
                control.tf2ss(unit_tf(u), inputs=f"e{tag}", outputs=f"pm{tag}", name=f"G{tag}")
            )
            pms.append(f"pm{tag}")
        blocks.append(control.summing_junction(pms, f"pm{i}", name=f"pmsum{i}"))
    ptie_in: dict[int, list[str]] = {i: [] for i in range(1, na + 1)}
    for t_i, tl in enumerate(system.tie_lines):
        i, j = tl.between
        blocks.append(control.summing_junction([f"df{i}", f"-df{j}"], f"dd{t_i}", name=f"dd{t_i}"))
        blocks.append(
            control.tf2ss(
                control.tf([tl.Ks], [1.0, 0.0]),
                inputs=f"dd{t_i}",
                outputs=f"p{t_i}",
                name=f"tie{t_i}",
            )
        )
        ptie_in[i].append(f"p{t_i}")
        ptie_in[j].append(f"-p{t_i}")
    for i, ins in ptie_in.items():
        blocks.append(control.summing_junction(ins, f"ptie{i}", name=f"ptiesum{i}"))
    return control.interconnect(
        blocks,
        inplist=[f"load{i}" for i in range(1, na + 1)],
        outlist=[f"df{i}" for i in range(1, na + 1)],
    )


def test_paper_pid_eigenvalues_equal_python_control_poles():
    sysm = paper_two_area(grc=None, gdb=None)
    ctrl = PIDController(kp=[3.883, 4.442], ki=[8.9908, 8.1478], kd=[2.9089, 1.0651], n=100.0)
    s = control.tf("s")
    ks = [
        -(c_kp + c_ki / s + c_kd * 100 * s / (s + 100))
        for c_kp, c_ki, c_kd in zip(ctrl.kp, ctrl.ki, ctrl.kd, strict=True)
    ]
    cl = closed_loop_by_interconnect(sysm, ks)
    lam = linearize(sysm, ctrl).poles()
    err = match(lam, np.linalg.eigvals(cl.A))
    print(f"paper PID: {lam.size} eigenvalues, max rel. difference {err:.2e}")
    assert err < 1e-9
    # the paper preset with GRC and GDB "removed" linearises to the same matrix
    assert np.allclose(linearize(paper_two_area(), ctrl).A, linearize(sysm, ctrl).A)


def test_multi_unit_eigenvalues_equal_python_control_poles():
    sysm = thermal_hydro_gas_two_area()
    ctrl = IController(ki=[0.15, 0.15])
    s = control.tf("s")
    cl = closed_loop_by_interconnect(sysm, [-0.15 / s, -0.15 / s])
    lam = linearize(sysm, ctrl).poles()
    err = match(lam, np.linalg.eigvals(cl.A))
    print(f"thermal-hydro-gas, I control: {lam.size} eigenvalues, max rel. difference {err:.2e}")
    assert err < 1e-9
    # plant + controller TFs exported to python-control close the same loop
    p = plant(sysm).select(inputs=["pc1", "pc2"], outputs=["ace1", "ace2"]).to_control()
    k = controller_transfer_functions(sysm, ctrl)
    kk = control.append(*[control.ss(ki) for ki in k])
    cl2 = control.feedback(p, kk, sign=+1)  # the sign is inside K (negative feedback)
    assert match(lam, np.linalg.eigvals(cl2.A)) < 1e-8


def test_isolated_area_cdm_roots_of_characteristic_polynomial():
    a = paper_two_area(grc=None, gdb=None).areas[0]
    sysm = System(areas=[a])
    ac, bc = [0.0014, 2.0318, 0.0], [6.9261, 12.4314, 20.5126]
    lam = linearize(sysm, CDMController(ac=[ac], bc=[bc])).poles()
    pp = area_plant_polynomials(D=a.D, M=a.M, R=a.R, B=a.B, Tg=a.Tg, Tt=a.Tt, sum_T=0.0)
    d_over_s = pp.den[:-1]
    char = np.polyadd(np.polymul(ac, d_over_s), np.polymul(bc, [a.B]))
    roots = np.roots(char)
    err = match(lam, roots)
    print(f"isolated area CDM: roots {np.sort_complex(roots).round(3)}, max rel. diff {err:.2e}")
    assert err < 1e-9
    assert np.min(roots.real) < -1000  # the paper's fast controller pole


def test_nonlinear_slope_mode_cuts_the_dead_band_governor():
    sysm = paper_two_area()  # dead-zone GDB on both governors
    sl = linearize(sysm, NoController(), nonlinear="slope", outputs=["df1"])
    rm = linearize(sysm, NoController(), nonlinear="removed", outputs=["df1"])
    dc = lambda m: float((-m.C @ np.linalg.solve(m.A, m.B) + m.D)[0, 0])  # noqa: E731
    d = [a.D for a in sysm.areas]
    beta = [a.D + 1 / a.R for a in sysm.areas]
    assert math.isclose(dc(sl), -1 / sum(d), rel_tol=1e-9)
    assert math.isclose(dc(rm), -1 / sum(beta), rel_tol=1e-9)


def test_modal_analysis_fields():
    sysm = paper_two_area(grc=None, gdb=None)
    modes = modal_analysis(linearize(sysm, IController(ki=[0.3, 0.2])))
    assert np.allclose(modes.participation.sum(axis=1), 1.0)
    lam = modes.eigenvalues
    assert np.allclose(modes.damping, -lam.real / np.abs(lam))
    assert np.allclose(modes.frequency_hz, np.abs(lam.imag) / (2 * np.pi))
    assert modes.stable
    # the inter-area mode is led by the tie-line and the two frequencies
    inter = int(np.argmin(np.abs(lam - (-0.15 + 4.2j))))
    names = [n for n, _ in modes.dominant_states(inter, 3)]
    assert "ptie_1_2" in names
    d = modes.to_dict()
    assert set(d) >= {"eigenvalues", "damping", "frequency_hz", "participation"}
    json.dumps(d)


def test_analyze_command_json_and_plot(tmp_path, capsys):
    from lfckit.cli.analyze import register

    p = argparse.ArgumentParser()
    register(p.add_subparsers())
    png = tmp_path / "poles.png"
    args = p.parse_args(["analyze", "paper-case2-pid", "--json", "--plot", str(png)])
    assert args.func(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["eigenvalues"]) == 11 and len(out["damping"]) == 11
    assert png.stat().st_size > 1000
    args = p.parse_args(["analyze", "paper-case2-pid"])
    assert args.func(args) == 0
    text = capsys.readouterr().out
    assert "damping" in text and "stable" in text


def test_repeated_real_modes_are_reported_real():
    """The hydro servomotor and the gas compressor discharge share 0.2 s: the eigenvalue −5
    is repeated, and LAPACK returns it with a rounding-level imaginary part."""
    from lfckit.analysis import linearize, modal_analysis
    from lfckit.control import IController
    from lfckit.system.presets import thermal_hydro_gas_two_area

    # with the 50 ms delay's Padé states LAPACK returns −5 ± 3e-15j (checked)
    modes = modal_analysis(
        linearize(thermal_hydro_gas_two_area(delay=0.05), IController(ki=[0.25, 0.25]))
    )
    lam = modes.eigenvalues
    near5 = lam[np.abs(lam + 5.0) < 1e-6]
    assert near5.size >= 2 and np.all(near5.imag == 0.0)
    assert np.all((lam.imag == 0.0) | (np.abs(lam.imag) > 1e-6))
    assert np.all(modes.frequency_hz[np.abs(lam + 5.0) < 1e-6] == 0.0)
