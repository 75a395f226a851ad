"""The communication-delay channel: exact shifts, interpolation, the NumPy twin, Padé analysis."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from lfckit.analysis import linearize, pade
from lfckit.control import NoController, PIController
from lfckit.sim.assemble import assemble
from lfckit.sim.kernel_numpy import etd2_numpy
from lfckit.sim.plan import delay_steps
from lfckit.sim.scenario import LoadStep, Scenario, load_grid
from lfckit.sim.simulate import Member, simulate_members
from lfckit.system import Area, System
from lfckit.system.presets import paper_two_area

DT = 0.002
BIG_R = 1e12


def _run_core(core, wp, wm, dt):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[1] / "system"))
    from test_units import run_core

    return run_core(core, wp, dt, wm)


def _open_loop(delay):
    # droop 1e12 Hz/pu: no frequency feedback, so pc1 → delay → governor → turbine is open loop
    area = Area(D=0.015, M=0.1667, R=BIG_R, B=0.35, Tg=0.08, Tt=0.4, delay=delay)
    return assemble([System(areas=[area])], [NoController()], open_loop=True)


@pytest.mark.parametrize("d", [1, 25, 40])
def test_delayed_step_is_the_shifted_undelayed_step(d):
    n, k0 = 1500, 10  # step on pc1 at t = k0·dt
    ref_core = _open_loop(None)
    core = _open_loop(d * DT)
    wp = np.zeros((n + 1, 2))
    wp[k0:, 1] = 1.0
    wm = wp.copy()
    wm[k0, 1] = 0.0
    y0 = _run_core(ref_core, wp, wm, DT)
    y = _run_core(core, wp, wm, DT)
    names = core.output_names
    for sig in ("dpm1", "pg1", "df1"):
        a = y[d:, names.index(sig)]
        b = y0[: n + 1 - d, ref_core.output_names.index(sig)]
        assert np.abs(a - b).max() <= 1e-15 * max(1.0, np.abs(b).max()) * 50, sig
        assert np.all(y[: d + k0, names.index(sig)] == 0.0)
    # the delayed control signal is the input shifted, sample by sample
    ud = y[:, names.index("ud1")]
    assert np.array_equal(ud[d:], wp[: n + 1 - d, 1])
    # and the turbine output equals the analytic step response shifted by the delay
    t = np.arange(n + 1) * DT
    tt = t - (k0 + d) * DT
    a, b, tc = 0.08, 0.4, np.clip(tt, 0.0, None)  # 1/((a s + 1)(b s + 1)), closed form
    ref = np.where(tt >= 0, 1 - (a * np.exp(-tc / a) - b * np.exp(-tc / b)) / (a - b), 0.0)
    assert np.abs(y[:, names.index("dpm1")] - ref).max() < 1e-10


def test_delay_steps_rounding():
    d, f = delay_steps(np.array([0.05, 0.0513, 0.001, 0.0]), 0.002)
    assert d.tolist() == [25.0, 25.0, 0.0, 0.0]
    assert f[0] == 0.0 and np.isclose(f[1], 0.65) and np.isclose(f[2], 0.5) and f[3] == 0.0


def test_fractional_delay_interpolates_linearly():
    """τ = (d + f)·dt: the delayed signal is the linear interpolation of the stored samples."""
    core = _open_loop(10.4 * DT)
    n = 400
    t = np.arange(n + 1) * DT
    ramp = np.column_stack([np.zeros(n + 1), np.sin(3.0 * t)])
    y = _run_core(core, ramp, ramp, DT)
    ud = y[:, core.output_names.index("ud1")]
    want = np.interp(t - 10.4 * DT, t, ramp[:, 1], left=0.0)
    assert np.abs(ud - want).max() < 1e-14


@pytest.mark.parametrize("tau", [0.05, 0.0513, 0.001, 0.0])
def test_delay_kernel_matches_numpy_twin(tau):
    s = System(
        areas=[
            Area(
                D=0.015, M=0.1667, R=3.0, Tg=0.08, Tt=0.4, delay=tau, gdb={"width": 0.001}, grc=0.1
            )
        ]
    )
    c = PIController(kp=0.3, ki=0.5)
    sc = Scenario(t_end=3.0, dt=DT, loads=[LoadStep(area=1, size=0.01, at=0.5)])
    r = simulate_members([Member(s, c, sc)], decimate=1)[0]
    wp, wm = load_grid(sc, 1)
    y = etd2_numpy(assemble([s], [c]), wp, wm, DT, sc.n_steps)
    assert np.abs(y[:, 0, :] - r.y).max() < 1e-14


def test_closed_loop_delay_against_pade_model():
    """Kernel with the exact delay vs scipy lsim of the Padé(6) linearisation (the two-area
    paper system, linear, PI control, τ = 0.1 s): they agree to the Padé error."""
    base = paper_two_area(grc=None, gdb=None)
    s = System(
        areas=[a.model_copy(update={"delay": 0.1}) for a in base.areas], tie_lines=base.tie_lines
    )
    c = PIController(kp=[0.3, 0.3], ki=[0.4, 0.4])
    sc = Scenario(t_end=20.0, dt=DT, loads=[LoadStep(area=1, size=0.01, at=0.0)])
    r = simulate_members([Member(s, c, sc)], decimate=1)[0]
    lin = linearize(s, c, pade_order=6, outputs=["df1", "df2", "dptie1"])
    t = np.arange(sc.n_steps + 1) * DT
    u = np.zeros((t.size, 2))
    u[:, 0] = 0.01
    _, yl, _ = signal.lsim(signal.StateSpace(lin.A, lin.B, lin.C, lin.D), u, t)
    got = r.y[:, [r.signal_names.index(n) for n in ("df1", "df2", "dptie1")]]
    err = np.abs(got - yl).max() / np.abs(yl).max()
    print(f"closed loop, exact delay vs Padé(6): max rel. difference {err:.2e}")
    assert err < 1e-4
    # the undelayed response differs by far more than that: the delay matters
    r0 = simulate_members([Member(base, c, sc)], decimate=1)[0]
    assert np.abs(r0.y[:, 0] - got[:, 0]).max() / np.abs(yl).max() > 1e-2


def test_pade_coefficients():
    num, den = pade(0.2, 2)
    # e^{-sT} ≈ (1 − sT/2 + (sT)²/12)/(1 + sT/2 + (sT)²/12)
    assert np.allclose(num, [0.04 / 12, -0.1, 1.0]) and np.allclose(den, [0.04 / 12, 0.1, 1.0])
    w = 3.0
    assert abs(np.polyval(num, 1j * w) / np.polyval(den, 1j * w) - np.exp(-0.2j * w)) < 2e-4
    control = pytest.importorskip("control")
    for order in (1, 3, 6):
        n1, d1 = pade(0.05, order)
        n2, d2 = control.pade(0.05, order)
        assert np.allclose(n1 / d1[0], np.asarray(n2) / d2[0], rtol=1e-10)
        assert np.allclose(d1 / d1[0], np.asarray(d2) / d2[0], rtol=1e-10)
