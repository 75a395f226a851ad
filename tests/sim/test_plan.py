"""Kernel layout of a plan: Φ, Γ1, Γ2 stored over their structural non-zeros."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from lfckit.control import PIController, PIDController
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


def test_kernel_args_are_contiguous_and_typed_alike():
    """Every array of KernelArgs is C-contiguous and every field has the same numba type for
    any system and controller, so the kernel compiles once (one specialisation, one cache
    entry) for every batch."""
    from lfckit.control import FuzzyPIPDController
    from lfckit.sim.kernel import KernelArgs, etd2_batch

    cores = list(_cores())
    cores.append(
        assemble(
            [paper_two_area(grc=0.004, gdb="backlash")],
            [FuzzyPIPDController(ke=[0.7, 0.4], kde=[0.3, 0.3], kpi=[3.4, 6.0], kpd=[2.2, 7.9])],
        )
    )
    types = set()
    for core in cores:
        plan = make_plan(core, 0.005)
        m = plan.phi_val.shape[1]
        n = 20
        w = np.zeros((1, n + 1, len(core.w_names)))
        args = plan.kernel_args(w, w, n, members=np.arange(m)[::-1], store_every=2)
        assert isinstance(args, KernelArgs)
        for name, value in args._asdict().items():
            if isinstance(value, np.ndarray):
                assert value.flags.c_contiguous, name
        assert args.store.shape == (n // 2 + 1, core.Sy.shape[1], m)
        np.testing.assert_array_equal(args.phi_val, plan.phi_val[:, ::-1])
        etd2_batch(args)
        assert np.all(np.isfinite(args.integ)) and np.all(args.t_div == np.inf)
        types.add(tuple(etd2_batch.signatures[-1]))
    assert len(types) == 1
    assert len(etd2_batch.signatures) == 1
