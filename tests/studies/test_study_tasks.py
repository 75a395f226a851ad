"""Tests of lfckit.studies.tasks: the study hash, task order and the seed scheme."""

from __future__ import annotations

import numpy as np
from study_toys import small_spec

from lfckit.studies import StudySpec, file_digest, make_tasks, spec_hash


def test_spec_hash_is_canonical_and_stable(tmp_path):
    a = small_spec()
    b = StudySpec(
        iters=8,
        pop=6,
        seed=11,
        runs=3,
        optimizers=("ga", "pso", "wca"),
        case="case.toml",
        name="toy",
        options={"wca": {"scale": 0.3}},
        grid=None,
    )
    assert spec_hash(a) == spec_hash(b)
    assert spec_hash(a) != spec_hash(small_spec(seed=12))
    assert spec_hash(a, extra="sha256:0") != spec_hash(a, extra="sha256:1")
    # Golden value: a change of the canonical form would orphan every existing study folder.
    golden = StudySpec(name="g", case="c.toml", optimizers=["wca"], runs=1, seed=0, pop=1, iters=1)
    assert spec_hash(golden) == GOLDEN_HASH
    case = tmp_path / "c.toml"
    case.write_bytes(b"abc")
    assert file_digest(case) == (
        "sha256:ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    )


GOLDEN_HASH = "853c445b9a2fb2f9908bf0c1bf263327ba33a00f8fcae4d6dad6ddb487cc5cb9"


# ---------------------------------------------------------------------------- tasks and seeds


def test_tasks_order_ids_and_seed_scheme():
    spec = small_spec(grid=[{"shift": 0.1}, {"shift": 0.2}])
    tasks = make_tasks(spec, "h")
    assert len(tasks) == spec.n_tasks() == 18
    assert [t.index for t in tasks] == list(range(18))
    assert tasks[0].task_id == "ga/run_0_g0"
    assert tasks[4].task_id == "pso/run_1_g0"
    assert tasks[9].task_id == "ga/run_0_g1"
    assert tasks[9].relpath == "runs/ga/run_0_g1.json"
    assert tasks[9].overrides == {"shift": 0.2}
    assert tasks[7].options == {"scale": 0.3}
    children = np.random.SeedSequence(11).spawn(3)
    for t in tasks:
        assert t.spawn_key == (t.run,)
        assert t.entropy == 11
        np.testing.assert_array_equal(
            t.seed_sequence().generate_state(4), children[t.run].generate_state(4)
        )
    # common random numbers: run k is the same stream for every optimizer and grid point
    draws = {(t.optimizer, t.grid_index): t.rng().random() for t in tasks if t.run == 2}
    assert len(set(draws.values())) == 1


def test_adding_an_optimizer_or_runs_keeps_other_seeds():
    before = {
        t.task_id: t.seed_sequence().generate_state(2).tolist()
        for t in make_tasks(small_spec(optimizers=["ga", "wca"], options={}))
    }
    after = {
        t.task_id: t.seed_sequence().generate_state(2).tolist()
        for t in make_tasks(small_spec(optimizers=["ga", "pso", "wca"], runs=5, options={}))
    }
    for task_id, state in before.items():
        assert after[task_id] == state
