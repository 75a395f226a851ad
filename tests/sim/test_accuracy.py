"""lfckit's indices against an independent solve_ivp reference (tests/reference_model.py).

Tolerances (relative, on ISE, ITSE, IAE, ITAE of every Δf and ΔPtie) at the default dt = 2 ms:
1e-4 on linear cases, 1e-3 with GRC/GDB active (measured at 2 ms: ~1e-5 linear; 9e-6 paper reading,
8.5e-5 and 3.2e-4 literal GRC on turbine / governor, 7e-4 GRC 0.02 pu/s with dead zone).
"""

from __future__ import annotations

import numpy as np
import pytest

import lfckit
from lfckit.control import IController, NoController, PIController, PIDController
from lfckit.sim import LoadSine, LoadStep, Scenario
from lfckit.system.spec import GDB, GRC, Area, System, TieLine
from reference_model import reference

PID = PIDController(kp=[3.8830, 4.4420], ki=[8.9908, 8.1478], kd=[2.9089, 1.0651])
STEP = [LoadStep(area=1, size=0.01, at=1.0)]


def _check(system, ctrl, scenario, rtol, signals=("df", "dptie")):
    ref = reference(system, ctrl, scenario, signals=signals)[0]
    res = lfckit.simulate(system, ctrl, scenario, store=False)
    # an accuracy check: the run must not diverge; several of these loops are unstable
    # (res.status 'unstable', lfckit.sim.verdict), which integration accuracy ignores
    assert res.diverged_at is None
    worst = 0.0
    for sig, idx in ref.items():
        got = res.indices(sig)
        for k, v in idx.items():
            worst = max(worst, abs(got[k] / v - 1))
            assert got[k] == pytest.approx(v, rel=rtol), (sig, k)
    return worst


@pytest.mark.parametrize(
    "ctrl",
    [NoController(), IController(ki=[0.3, 0.2]), PIController(kp=[0.5, 0.4], ki=[0.3, 0.2]), PID],
    ids=["none", "i", "pi", "pid"],
)
def test_linear_paper_system(ctrl):
    sysm = lfckit.paper_two_area(grc=None, gdb=None)
    sc = Scenario(t_end=30.0, loads=STEP)
    _check(sysm, ctrl, sc, 1e-4)


@pytest.mark.parametrize(
    ("grc", "grc_on", "gdb"),
    [
        (0.1, "turbine", "deadzone"),
        (0.1 / 60, "turbine", None),
        (0.1 / 60, "governor", None),
        (None, "turbine", "describing-function"),
        (0.02, "turbine", "deadzone"),
    ],
    ids=["paper-reading", "literal-grc-turbine", "literal-grc-governor", "df-gdb", "grc-deadzone"],
)
def test_nonlinear_paper_system(grc, grc_on, gdb):
    sysm = lfckit.paper_two_area(grc=grc, grc_on=grc_on, gdb=gdb)
    sc = Scenario(t_end=30.0, loads=STEP)
    # the describing-function governor's lag leaves the inter-area mode barely damped: the
    # paper's PID is unstable with it (max Re λ = +2.4) and Ki = 0.3/0.2 slightly so
    ctrls = (
        (NoController(), IController(ki=[0.1, 0.1]))
        if gdb == "describing-function"
        else (IController(ki=[0.3, 0.2]), PID)
    )
    for ctrl in ctrls:
        _check(sysm, ctrl, sc, 1e-3)


def test_backlash_against_reference():
    sysm = lfckit.paper_two_area(grc=None, gdb="backlash", gdb_width=0.001)
    sc = Scenario(t_end=30.0, loads=STEP)
    _check(sysm, IController(ki=[0.3, 0.2]), sc, 1e-3)


def test_sine_load():
    sysm = lfckit.paper_two_area(grc=None, gdb=None)
    sc = Scenario(t_end=30.0, loads=[LoadSine(area=2, amplitude=0.01, frequency=0.2, at=1.0)])
    _check(sysm, PID, sc, 1e-4)


def _random_three_area(nonlinear: bool) -> System:
    rng = np.random.default_rng(7)
    areas = []
    for _ in range(3):
        areas.append(
            Area(
                D=float(rng.uniform(0.01, 0.03)),
                M=float(rng.uniform(0.15, 0.25)),
                R=float(rng.uniform(2.0, 3.0)),
                Tg=float(rng.uniform(0.05, 0.1)),
                Tt=float(rng.uniform(0.3, 0.5)),
                grc=GRC(rate=0.002) if nonlinear else None,
                gdb=GDB(model="deadzone", width=0.001) if nonlinear else None,
            )
        )
    tls = [
        TieLine(between=(1, 2), T=0.2),
        TieLine(between=(2, 3), T=0.15),
        TieLine(between=(1, 3), T=0.1),
    ]
    return System(areas=areas, tie_lines=tls)


@pytest.mark.parametrize("nonlinear", [False, True], ids=["linear", "grc-gdb"])
def test_random_three_area(nonlinear):
    sysm = _random_three_area(nonlinear)
    ctrl = PIController(kp=[0.3, 0.2, 0.3], ki=[0.3, 0.25, 0.2])
    sc = Scenario(
        t_end=30.0,
        loads=[LoadStep(area=1, size=0.01, at=1.0), LoadStep(area=3, size=-0.005, at=4.0)],
    )
    worst = _check(sysm, ctrl, sc, 1e-3 if nonlinear else 1e-4)
    if nonlinear:
        res = lfckit.simulate(sysm, ctrl, sc, store=False)
        act = res.channel_activity()
        # the GRC of 0.002 pu/s really binds in this case
        assert max(v for k, v in act.items() if k.startswith("grc")) > 1.0
    assert worst >= 0.0
