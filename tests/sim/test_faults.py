"""Numerical faults: unstable loops and exploding states are detected, reported, never NaN."""

from __future__ import annotations

import math

import pytest

import lfckit
from lfckit.cli import main
from lfckit.control import IController, PIDController
from lfckit.errors import SimulationError
from lfckit.sim import LoadStep, Scenario
from lfckit.sim.simulate import Member, simulate_members

SC = Scenario(t_end=30.0, dt=0.005, loads=[LoadStep(area=1, size=0.01, at=1.0)])


def test_unstable_loop_is_stopped_and_marked():
    bad = IController(ki=[-5.0, -5.0])  # positive feedback: unstable
    good = IController(ki=[0.3, 0.2])
    sysm = lfckit.paper_two_area(grc=None)  # a GRC would bound the growth to a ramp
    res = simulate_members([Member(sysm, c, SC) for c in (bad, good)])
    assert not res[0].success and res[1].success
    assert 1.0 < res[0].diverged_at < 30.0
    assert "unstable/diverged at t =" in res[0].message
    assert all(math.isinf(v) for v in res[0].J().values())
    # the stable member in the same batch is unaffected by its neighbour
    alone = lfckit.simulate(sysm, good, SC, store=False)
    assert res[1].J() == alone.J()


def test_diverged_simulate_cli_exit_3(tmp_path, capsys):
    p = tmp_path / "c.toml"
    p.write_text(
        """
[system]
preset = "paper-two-area"
grc = 1e3
[controller]
type = "pid"
kp = [-50.0, -50.0]
ki = [0.0, 0.0]
kd = [0.0, 0.0]
[scenario]
t_end = 20.0
[[scenario.loads]]
area = 1
type = "step"
size = 0.01
""",
        encoding="utf-8",
    )
    assert main(["simulate", str(p), "--json"]) == 3
    out = capsys.readouterr().out
    assert '"success": false' in out and "unstable/diverged at t =" in out


def test_resource_limits_refused_up_front():
    sc = Scenario(t_end=1e6, dt=0.01)
    with pytest.raises(SimulationError, match="larger dt"):
        lfckit.simulate(lfckit.paper_two_area(), IController(ki=[0.3, 0.2]), sc)
    sc2 = Scenario(t_end=1000.0, dt=0.001)
    with pytest.raises(SimulationError, match="decimate"):
        simulate_members(
            [Member(lfckit.paper_two_area(), IController(ki=[0.3, 0.2]), sc2)] * 50,
            store=True,
            decimate=1,
        )


def test_pid_gains_nan_rejected():
    with pytest.raises(ValueError, match="finite"):
        PIDController(kp=[float("nan"), 1.0], ki=[1, 1], kd=[1, 1])


def test_member_results_do_not_depend_on_batch_mates():
    """A member whose rate limit binds (rerun with σ = 0) does not change its neighbours."""
    sc = Scenario(t_end=30.0, dt=0.005, loads=[LoadStep(area=1, size=0.01, at=1.0)])
    ctrl = IController(ki=[0.3, 0.2])
    binding = lfckit.paper_two_area(grc=0.1 / 60)
    free = lfckit.paper_two_area()
    mixed = simulate_members([Member(free, ctrl, sc), Member(binding, ctrl, sc)], store=False)
    alone_free = simulate_members([Member(free, ctrl, sc)], store=False)[0]
    alone_binding = simulate_members([Member(binding, ctrl, sc)], store=False)[0]
    assert mixed[0].J() == alone_free.J()
    assert mixed[1].J() == alone_binding.J()
