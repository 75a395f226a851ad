"""Case 1 through the study runner with a tiny budget (serial executor)."""

from __future__ import annotations

import pytest

from lfckit.experiments import case1 as C1
from lfckit.experiments.tables import table3_cells
from lfckit.studies.executors import SerialExecutor


@pytest.fixture
def tiny(monkeypatch):
    monkeypatch.setattr(C1, "QUICK", {"runs": 2, "pop": 8, "iters": 1})


def test_case1_studies_table3_and_tuned_controllers(tiny, tmp_path):
    specs = C1.case1_specs(quick=True)
    assert specs["cdm-opt"].optimizers == ("ga", "pso", "wca")
    assert specs["cdm-opt"].n_tasks() == 6
    full = C1.case1_specs()["cdm-opt"]
    assert (full.runs, full.pop, full.iters) == (10, 50, 50)
    seen = []
    res = C1.run_case1(
        tmp_path / "c1", quick=True, executor=SerialExecutor(), progress=lambda k, p: seen.append(k)
    )
    assert set(res.studies) == set(specs)
    assert all(st.complete for st in res.studies.values())
    assert (tmp_path / "c1" / "cdm-opt" / "COMPLETE").exists()
    t3 = res.table3()
    assert set(t3) == {"GA", "PSO", "WCA"} and all(v["runs"] == 2 for v in t3.values())
    cells = table3_cells(t3)
    assert len(cells) == 12 and all(c.ours is not None for c in cells)
    assert 0.03 < res.paper_optimum_J < 0.04  # the paper's optimum on our tuning problem
    tuned = C1.tuned_controllers(res)
    assert set(tuned) <= {"CDM-OPT", "PID", "Fuzzy"} and "CDM-OPT" in tuned
    assert tuned["CDM-OPT"]["controller"].ac is not None
    assert len(seen) == sum(s.n_tasks() for s in specs.values())
