"""Partitioned integration (block-diagonal exact part, explicit inter-area coupling)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from lfckit.control import PIController
from lfckit.sim import LoadStep, Scenario
from lfckit.sim.assemble import assemble
from lfckit.sim.kernel_numpy import etd2_numpy
from lfckit.sim.plan import coupling_strength, make_plan, partition_core, state_blocks
from lfckit.sim.scenario import load_grid
from lfckit.sim.simulate import Member, simulate_members

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from bench_scaling import big_system, ring_system

CTRL = PIController(kp=[0.1] * 3, ki=[0.2] * 3)
SC = Scenario(
    t_end=30.0,
    dt=0.005,
    loads=[LoadStep(area=1, size=0.01, at=1.0), LoadStep(area=3, size=-0.005, at=5.0)],
)
SIGNALS = ["df1", "df2", "df3", "dptie1", "dptie2", "dptie3"]


def test_exact_part_is_block_diagonal():
    core = assemble([big_system()], [CTRL])
    blocks = state_blocks(core)
    plan = make_plan(partition_core(core, blocks), 0.005)
    phi = plan.dense()[0][:, :, 0]
    assert np.all(phi[blocks[:, None] != blocks[None, :]] == 0.0)
    sizes = np.bincount(blocks)
    assert plan.phi_idx.size == int((sizes**2).sum())  # Σ n_b² instead of n_x²


def test_partition_accuracy_against_fine_dense_reference():
    fine = simulate_members(
        [Member(big_system(), CTRL, SC.model_copy(update={"dt": 0.0005}))],
        partition=False,
        store=False,
    )[0]
    res = {
        p: simulate_members([Member(big_system(), CTRL, SC)], partition=p, store=False)[0]
        for p in (False, True)
    }
    for p, r in res.items():
        for s in SIGNALS:
            for k in ("ISE", "IAE", "ITAE"):
                assert r.indices(s)[k] == pytest.approx(fine.indices(s)[k], rel=2e-3), (p, s, k)
    # the explicit coupling costs no accuracy worth the name against the dense exact part
    for s in SIGNALS:
        assert res[True].indices(s)["IAE"] == pytest.approx(res[False].indices(s)["IAE"], rel=5e-4)
    # coupling channels are internal: not reported as nonlinear channel activity
    assert not any(n.startswith("coupling") for n in res[True].channel_names)


def test_partitioned_kernel_matches_numpy_twin():
    core = partition_core(
        assemble([big_system()], [CTRL]), state_blocks(assemble([big_system()], [CTRL]))
    )
    sc = SC.model_copy(update={"t_end": 2.0})
    wp, wm = load_grid(sc, 3)
    y = etd2_numpy(core, wp, wm, sc.dt, sc.n_steps)
    r = simulate_members(
        [Member(big_system(), CTRL, sc)], partition=True, store=True, decimate=1, slopes={}
    )[0]  # fixed default slopes, as the twin
    np.testing.assert_allclose(r.y, y[:, 0, :], rtol=1e-9, atol=1e-13)


def test_partitioned_dead_zones_match_numpy_twin():
    """Dead-zone governors in a partitioned 3-area system: the kink term uses the Γ1 columns
    of the block-diagonal plan, twinned by the dense NumPy kernel on the same core."""
    from lfckit.system import GDB, Area, System, TieLine
    from lfckit.system.units import ReheatUnit, ThermalUnit

    gdb = GDB(width=0.002)
    units = [
        ThermalUnit(alpha=0.6, R=2.4, Tg=0.08, Tt=0.3, gdb=gdb),
        ReheatUnit(alpha=0.4, R=2.4, Tg=0.08, Tt=0.3, Kr=0.3, Tr=10.0, gdb=gdb),
    ]
    sysm = System(
        areas=[Area(Kps=120.0, Tps=20.0, units=units) for _ in range(3)],
        tie_lines=[TieLine(between=(i, j), Ks=0.545) for i, j in ((1, 2), (2, 3), (1, 3))],
    )
    ctrl = PIController(kp=[0.3] * 3, ki=[0.4] * 3)
    core0 = assemble([sysm], [ctrl])
    assert np.sum(core0.ch_kind == 1) == 6  # six dead zones (partition forced below)
    core = partition_core(core0, state_blocks(core0))
    sc = Scenario(t_end=3.0, dt=0.005, loads=[LoadStep(area=1, size=0.02, at=0.2)])
    wp, wm = load_grid(sc, 3)
    y = etd2_numpy(core, wp, wm, sc.dt, sc.n_steps)
    r = simulate_members(
        [Member(sysm, ctrl, sc)], partition=True, store=True, decimate=1, slopes={}
    )[0]
    np.testing.assert_allclose(r.y, y[:, 0, :], rtol=1e-9, atol=1e-13)
    y0 = etd2_numpy(core, wp, wm, sc.dt, sc.n_steps, kink_terms=False)
    assert np.max(np.abs(y0[:, 0, :] - r.y)) > 1e-8  # the kink term was exercised
    assert any(v > 0 for n, v in r.channel_activity().items() if "gdb" in n)


def test_auto_partition_only_for_weak_coupling():
    """Explicit coupling is accurate only when the couplings are slow against 1/dt. A PID's
    derivative term feeds the neighbour's tie-line power into the governor with Kd·n/Tg:
    partitioned, the indices are off by ~1e-2 at 5 ms (dense: ~5e-4), so "auto" keeps the
    dense exact part for it and partitions the PI case."""
    from lfckit.control import PIDController

    pi = PIController(kp=[0.02] * 3, ki=[0.2] * 3)
    pid = PIDController(kp=[0.2] * 3, ki=[0.2] * 3, kd=[0.1] * 3)
    strength = {}
    for name, ctrl in (("pi", pi), ("pid", pid)):
        core = assemble([ring_system(3)], [ctrl])
        strength[name] = coupling_strength(core, state_blocks(core), 0.005)
    assert strength["pi"] <= 0.1 < strength["pid"]
    sc = Scenario(t_end=30.0, dt=0.005, loads=[LoadStep(area=1, size=0.01, at=1.0)])
    fine = simulate_members(
        [Member(ring_system(3), pid, sc.model_copy(update={"dt": 5e-4}))],
        partition=False,
        store=False,
    )[0]

    def worst(r):
        return max(
            abs(r.indices(s)[k] / fine.indices(s)[k] - 1)
            for s in SIGNALS
            for k in ("ISE", "IAE", "ITAE")
        )

    auto = simulate_members([Member(ring_system(3), pid, sc)], store=False)[0]
    forced = simulate_members([Member(ring_system(3), pid, sc)], partition=True, store=False)[0]
    assert worst(auto) < 2e-3 < worst(forced)
