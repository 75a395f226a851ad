"""Unit types: each unit's response against its documented transfer function, solved by scipy.

The unit is driven through the open-loop plant (``assemble(open_loop=True)``): a step on the
area's control signal ``pc1`` reaches the unit's governor input as ``alpha·step``; a droop
R = 1e12 Hz/pu makes the frequency feedback 1e-12 small, so ΔPm_j is the unit's open-loop step
response. The reference is scipy.signal.step of the transfer function written out here from
the docstrings (not from lfckit's block list). ETD2 integrates linear blocks exactly for a step
on the grid, so the agreement is to round-off.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError
from scipy import signal

from lfckit.control import NoController, PIDController
from lfckit.sim.assemble import assemble
from lfckit.sim.kernel import etd2_batch
from lfckit.sim.plan import make_plan
from lfckit.sim.scenario import LoadStep, Scenario
from lfckit.sim.simulate import Member, simulate_members
from lfckit.system import Area, System, TieLine
from lfckit.system.units import GasUnit, HydroUnit, ReheatUnit, ThermalUnit

BIG_R = 1e12


def run_core(
    core, w: np.ndarray, dt: float, w_minus: np.ndarray | None = None, slopes: dict | None = None
) -> np.ndarray:
    """Integrate a one-member core with inputs ``w`` (n_steps+1, nw); return y (n, ny)."""
    plan = make_plan(core, dt, slopes)
    wm = w if w_minus is None else w_minus
    band = np.full(len(core.output_names), 1e-5)
    args = plan.kernel_args(w[None], wm[None], w.shape[0] - 1, band=band, store_every=1, xmax=1e6)
    etd2_batch(args)
    return args.store[:, :, 0]


def step_input(n_steps: int, nw: int, col: int, at_step: int = 0) -> tuple[np.ndarray, ...]:
    wp = np.zeros((n_steps + 1, nw))
    wp[at_step:, col] = 1.0
    wm = wp.copy()
    if at_step > 0:
        wm[at_step, col] = 0.0
    return wp, wm


def tf_of(kind: str, p: dict) -> tuple[np.ndarray, np.ndarray]:
    """The unit transfer functions as printed in the docstrings of lfckit.system.units."""
    P = np.polymul
    if kind == "thermal":
        return np.array([1.0]), P([p["Tg"], 1], [p["Tt"], 1])
    if kind == "reheat":
        return np.array([p["Kr"] * p["Tr"], 1.0]), P(P([p["Tg"], 1], [p["Tt"], 1]), [p["Tr"], 1])
    if kind == "hydro":
        num = P([p["Tr"], 1], [-p["Tw"], 1])
        den = P(P([p["Rt"] / p["R"] * p["Tr"], 1], [p["Tg"], 1]), [0.5 * p["Tw"], 1])
        return num, den
    if kind == "gas":
        num = P([p["X"], 1], [-p["T_CR"], 1])
        den = P(P(P([p["Y"], 1], [p["b"], p["c"]]), [p["T_F"], 1]), [p["T_CD"], 1])
        return num, den
    raise ValueError(kind)


UNITS = {
    "thermal": dict(Tg=0.08, Tt=0.3),
    "reheat": dict(Tg=0.08, Tt=0.3, Kr=0.3, Tr=10.0),
    "hydro": dict(Rt=5.75 * BIG_R, Tr=5.0, Tg=0.2, Tw=1.0),  # Rt/R = 5.75 (Parmar et al.)
    "gas": dict(X=0.6, Y=1.0, b=0.05, c=1.25, T_F=0.23, T_CR=0.01, T_CD=0.2),
}


def open_loop_step(
    area: Area, dt: float, t_end: float, slopes: dict | None = None
) -> tuple[np.ndarray, object, np.ndarray]:
    core = assemble([System(areas=[area])], [NoController()], open_loop=True)
    n = round(t_end / dt)
    wp, wm = step_input(n, len(core.w_names), core.w_names.index("pc1"))
    return np.arange(n + 1) * dt, core, run_core(core, wp, dt, wm, slopes)


@pytest.mark.parametrize("kind", list(UNITS))
def test_unit_step_response_matches_transfer_function(kind):
    alpha = 0.7
    par = dict(UNITS[kind], R=BIG_R)
    other = dict(type="thermal", alpha=1 - alpha, R=BIG_R, Tg=0.1, Tt=0.5)
    area = Area(D=0.0145, M=0.1666, B=0.43, units=[dict(type=kind, alpha=alpha, **par), other])
    t, core, y = open_loop_step(area, 0.005, 30.0)
    got = y[:, core.output_names.index("dpm1.1")]
    num, den = tf_of(kind, par)
    _, ref = signal.step(signal.lti(num, den), T=t)
    err = np.abs(got - alpha * ref).max()
    print(f"{kind}: max |error| {err:.2e} of peak {np.abs(ref).max():.3g}")
    assert err < 1e-10, err
    # static gain 1 (gas: 1/c) and the unit's own transfer_function() agree with the docstring
    u = area.units[0]
    assert math.isclose(u.static_gain, 1 / par.get("c", 1.0), rel_tol=1e-12)
    n2, d2 = u.transfer_function()
    for s0 in (0.3j, 2.0 + 1j):
        assert np.isclose(
            np.polyval(n2, s0) / np.polyval(d2, s0),
            np.polyval(num, s0) / np.polyval(den, s0),
            rtol=1e-12,
        )


def test_single_thermal_unit_list_equals_implicit_area():
    """``units = [thermal, alpha = 1]`` is the implicit unit (to round-off, closed loop)."""
    imp = [
        Area(D=0.015, M=0.1667, R=3.0, Tg=0.08, Tt=0.4),
        Area(D=0.016, M=0.2017, R=2.73, Tg=0.06, Tt=0.44),
    ]
    lst = [
        Area(D=a.D, M=a.M, B=a.B, units=[dict(type="thermal", R=a.R, Tg=a.Tg, Tt=a.Tt)])
        for a in imp
    ]
    tl = [TieLine(between=(1, 2), T=0.2)]
    ctrl = PIDController(kp=[3.9, 4.4], ki=[9.0, 8.1], kd=[2.9, 1.1])
    sc = Scenario(t_end=10.0, dt=0.002, loads=[LoadStep(area=1, size=0.01, at=1.0)])
    r = simulate_members(
        [
            Member(System(areas=imp, tie_lines=tl), ctrl, sc),
            Member(System(areas=lst, tie_lines=tl), ctrl, sc),
        ],
        decimate=1,
    )
    k = len(r[0].signal_names)
    assert r[1].signal_names[:k] == r[0].signal_names
    assert np.abs(r[0].y - r[1].y[:, :k]).max() < 1e-14


def test_unit_grc_limits_the_gate_rate():
    """A hydro unit's GRC clips the gate (servomotor) rate to the given pu/s."""
    rate = 0.02
    area = Area(
        D=0.0145,
        M=0.1666,
        B=0.43,
        units=[dict(type="hydro", R=BIG_R, Rt=5.75 * BIG_R, Tr=5.0, Tg=0.2, Tw=1.0, grc=rate)],
    )
    dt = 0.002
    _, core, y = open_loop_step(area, dt, 10.0, {"saturation": 0.0})  # binding regime exact
    gate = y[:, core.output_names.index("pg1")]
    slope = np.diff(gate) / dt
    assert slope.max() <= rate * (1 + 1e-9)
    assert slope.max() > 0.99 * rate  # it binds for a unit step


def test_unit_gdb_per_governor():
    """Each unit gets its own dead zone (channel names gdb<area>.<unit>)."""
    area = Area(
        D=0.0145,
        M=0.1666,
        B=0.43,
        units=[
            dict(
                type="reheat",
                alpha=0.6,
                R=2.4,
                Tg=0.08,
                Tt=0.3,
                Kr=0.3,
                Tr=10.0,
                gdb={"width": 0.001},
                grc=0.1 / 60,
            ),
            dict(
                type="gas",
                alpha=0.4,
                R=2.4,
                X=0.6,
                Y=1.0,
                b=0.05,
                T_F=0.23,
                T_CR=0.01,
                T_CD=0.2,
                gdb={"model": "backlash", "width": 0.001},
            ),
        ],
    )
    core = assemble([System(areas=[area])], [PIDController(kp=0.1, ki=0.2, kd=0.0)])
    assert core.ch_names == ("gdb1.1", "grc1.1", "gdb1.2")


@pytest.mark.parametrize(
    ("units", "match"),
    [
        ([dict(type="thermal", alpha=0.5, R=2.4, Tg=0.08, Tt=0.3)], "sum to 1"),
        (
            [
                dict(
                    type="hydro",
                    R=2.4,
                    Rt=13.8,
                    Tr=5,
                    Tg=0.2,
                    Tw=1,
                    grc={"rate": 0.1, "on": "turbine"},
                )
            ],
            "gate opening",
        ),
        (
            [
                dict(
                    type="gas",
                    R=2.4,
                    X=0.6,
                    Y=1,
                    b=0.05,
                    T_F=0.23,
                    T_CR=0.01,
                    T_CD=0.2,
                    gdb={"model": "describing-function"},
                )
            ],
            "steam governor",
        ),
        ([dict(type="nuclear", R=2.4)], "type"),
        ([dict(type="thermal", R=2.4, Tg=0.08, Tt=0.3, Tx=1.0)], "Extra inputs"),
    ],
)
def test_bad_units(units, match):
    with pytest.raises(ValidationError, match=match):
        Area(D=0.01, M=0.16, units=units)


def test_units_exclude_area_unit_fields():
    with pytest.raises(ValidationError, match="takes R from each unit"):
        Area(D=0.01, M=0.16, R=2.4, units=[dict(type="thermal", R=2.4, Tg=0.08, Tt=0.3)])
    with pytest.raises(ValidationError, match="missing Tt"):
        Area(D=0.01, M=0.16, R=2.4, Tg=0.08)
    a = Area(
        D=0.01,
        M=0.16,
        units=[
            dict(type="thermal", alpha=0.5, R=2.4, Tg=0.08, Tt=0.3),
            dict(type="thermal", alpha=0.5, R=3.0, Tg=0.08, Tt=0.3),
        ],
    )
    assert math.isclose(a.B, 0.01 + 1 / 2.4 + 1 / 3.0) and a.B == a.beta
    assert Area.model_validate(a.model_dump()) == a


def test_hydro_grc_number_means_gate():
    u = HydroUnit(R=2.4, Rt=13.8, Tr=5, Tg=0.2, Tw=1, grc=0.045)
    assert u.grc.on == "governor" and u.grc_block() == 1
    assert ThermalUnit(R=2.4, Tg=0.08, Tt=0.3, grc=0.1).grc_block() == 1
    assert ReheatUnit(R=2.4, Tg=0.08, Tt=0.3, Kr=0.3, Tr=10).static_gain == 1.0
    assert (
        GasUnit(
            R=2.4,
            X=0.6,
            Y=1,
            b=0.05,
            T_F=0.23,
            T_CR=0.01,
            T_CD=0.2,
            grc={"rate": 0.1, "on": "governor"},
        ).grc_block()
        == 1
    )
