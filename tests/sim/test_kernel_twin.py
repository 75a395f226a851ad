"""The numba kernel equals its plain-NumPy twin (same scheme) to round-off, for every channel."""

from __future__ import annotations

import numpy as np
import pytest

import lfckit
from lfckit.control.spec import CDMController, FuzzyPIPDController, PIDController
from lfckit.sim import LoadSine, LoadStep, Scenario
from lfckit.sim._cdm_bridge import resolve_controller
from lfckit.sim.assemble import CH_SAT, assemble
from lfckit.sim.kernel_numpy import etd2_numpy
from lfckit.sim.scenario import load_grid
from lfckit.sim.simulate import Member, simulate_members

CTRLS = {
    "pid-limited": PIDController(
        kp=[3.9, 4.4], ki=[9.0, 8.1], kd=[2.9, 1.1], u_min=-0.015, u_max=0.015
    ),
    "cdm": CDMController(
        ac=[[0.0014, 2.0318, 0.0], [0.0027, 3.9521, 0.0]],
        bc=[[6.9261, 12.4314, 20.5126], [11.917, 23.1225, 39.9347]],
    ),
    "fuzzy": FuzzyPIPDController(ke=[0.75, 0.43], kde=[0.30, 0.31], kpi=[3.4, 6.0], kpd=[2.2, 7.9]),
}


@pytest.mark.parametrize("gdb", ["deadzone", "backlash"])
@pytest.mark.parametrize("name", list(CTRLS))
@pytest.mark.parametrize("sat_slope", [0.0, 1.0])
def test_kernel_matches_numpy_twin(name, gdb, sat_slope):
    sysm = lfckit.paper_two_area(grc=0.004, gdb=gdb, gdb_width=0.002)
    ctrl = resolve_controller(sysm, CTRLS[name])
    sc = Scenario(
        t_end=4.0,
        dt=0.005,
        loads=[
            LoadStep(area=1, size=0.02, at=0.5),
            LoadSine(area=2, amplitude=0.01, frequency=0.5),
        ],
    )
    # two members with different values, same structure
    sys2 = sysm.with_area(2, Tg=0.09)
    slopes = {CH_SAT: sat_slope}
    res = simulate_members(
        [Member(sysm, ctrl, sc), Member(sys2, ctrl, sc)],
        store=True,
        decimate=1,
        windows=[(0.0, 4.0)],
        slopes=slopes,
    )
    core = assemble([sysm, sys2], [ctrl, ctrl])
    wp, wm = load_grid(sc, 2)
    y = etd2_numpy(core, wp, wm, sc.dt, sc.n_steps, slopes)
    assert res[0].success and res[1].success
    for k in range(2):
        np.testing.assert_allclose(res[k].y, y[:, k, :], rtol=1e-9, atol=1e-13)
    if gdb == "deadzone":  # the dead-zone kink term is exercised, and twinned
        y0 = etd2_numpy(core, wp, wm, sc.dt, sc.n_steps, slopes, kink=False)
        assert np.max(np.abs(y0[:, 0, :] - res[0].y)) > 1e-7
    # the nonlinear channels were really exercised
    act = res[0].channel_activity()
    assert any(v > 0 for n, v in act.items() if "grc" in n)
    assert any(v > 0 for n, v in act.items() if "gdb" in n)
