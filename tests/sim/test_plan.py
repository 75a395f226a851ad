"""Kernel layout of a plan: Φ, Γ1, Γ2 stored over their structural non-zeros."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from lfckit.control.spec import PIController, PIDController
from lfckit.sim.assemble import assemble
from lfckit.sim.plan import (
    channel_slopes,
    discretize,
    make_plan,
    partition_core,
    split_channels,
    state_blocks,
)
from lfckit.system.presets import paper_two_area

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from bench_scaling import big_system


def _cores():
    pid = [
        PIDController(kp=[3.9, 4.4], ki=[9.0, 8.2], kd=[2.9, 1.1]),
        PIDController(kp=[1.0, 2.0], ki=[0.5, 0.4], kd=[0.0, 0.3]),
    ]
    yield assemble([paper_two_area()] * 2, pid)
    big = assemble(
        [big_system()] * 2,
        [PIController(kp=[0.1] * 3, ki=[0.2] * 3), PIController(kp=[0.3] * 3, ki=[0.1] * 3)],
    )
    yield big
    yield partition_core(big, state_blocks(big))


def test_sparse_storage_rebuilds_the_discretisation_exactly():
    for core in _cores():
        dt = 0.005
        plan = make_plan(core, dt)
        A, Bw, Br, _, _ = split_channels(core, channel_slopes(core))
        phi, g1, g2 = discretize(A, np.concatenate([Br, Bw], axis=2), dt)
        dphi, dg1, dg2 = plan.dense()
        # every entry off the stored pattern is an exact zero of every member
        np.testing.assert_array_equal(dphi, np.moveaxis(phi, 0, -1))
        np.testing.assert_array_equal(dg1, np.moveaxis(g1, 0, -1))
        np.testing.assert_array_equal(dg2, np.moveaxis(g2, 0, -1))
        assert plan.phi_val.shape == (plan.phi_idx.size, 2)
        assert plan.g1_val.shape == plan.g2_val.shape == (plan.g_idx.size, 2)
        assert plan.g_ptr.size == plan.phi_ptr.size == core.nx + 1


def test_partitioned_storage_follows_the_blocks():
    core = assemble([big_system()], [PIController(kp=[0.1] * 3, ki=[0.2] * 3)])
    dense = make_plan(core, 0.005)
    part = make_plan(partition_core(core, state_blocks(core)), 0.005)
    assert dense.phi_val.size == core.nx**2  # a connected system: Φ is full
    sizes = np.bincount(state_blocks(core))
    assert part.phi_val.size == int((sizes**2).sum())


def test_members_with_overflowing_discretisation_are_zeroed():
    core = next(_cores())
    plan = make_plan(core, 0.005)
    plan.phi_val[3, 1] = np.inf
    bad = ~plan.finite_members()
    assert bad.tolist() == [False, True]
    plan.zero_members(bad)
    assert np.all(plan.phi_val[:, 1] == 0.0) and np.all(plan.g2_val[:, 1] == 0.0)
    assert np.any(plan.phi_val[:, 0] != 0.0)
