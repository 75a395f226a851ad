"""Tests of lfckit.experiments.table3: the paper's Table 3 from a study's statistics."""

from __future__ import annotations

import math

import pytest

from lfckit.experiments.table3 import table3, table3_frame
from lfckit.studies import RunRecord, StudyResult, StudySpec

FUN = {"ga": [0.05, 0.03, 0.04], "pso": [0.036, 0.032, 0.034], "wca": [0.0312, 0.0313, 0.0311]}


def study(grid=None) -> StudyResult:
    spec = StudySpec(
        name="t3", case="c.toml", optimizers=list(FUN), runs=3, seed=7, pop=2, iters=1, grid=grid
    )
    records = tuple(
        RunRecord(
            task_id=f"{opt}/run_{k}",
            optimizer=opt,
            run=k,
            grid_index=None,
            fun=f,
            x=(0.0,),
            nfev=2,
            nit=1,
            runtime_s=1.0 + k,
            entropy=7,
            spawn_key=(k,),
            history={},
            path=f"runs/{opt}/run_{k}.json",
        )
        for opt, funs in FUN.items()
        for k, f in enumerate(funs)
    )
    return StudyResult(spec=spec, spec_hash="h", out_dir=None, records=records, total=9)


def test_table3_rows_are_the_papers_optimizer_labels():
    t3 = table3(study())
    assert list(t3) == ["GA", "PSO", "WCA"]
    ga = t3["GA"]
    assert (ga["min"], ga["max"], ga["runs"], ga["mean_time_s"]) == (0.03, 0.05, 3.0, 2.0)
    assert ga["mean"] == pytest.approx(0.04, rel=1e-15)
    assert ga["median"] == 0.04
    assert ga["std"] == pytest.approx(0.01, rel=1e-12)  # sample std (ddof=1) of 0.05, 0.03, 0.04
    assert t3["WCA"]["std"] == pytest.approx(1e-4, rel=1e-9)


def test_table3_frame_has_the_papers_columns():
    frame = table3_frame(study())
    assert list(frame.columns) == ["Min", "Max", "Average", "Standard deviation"]
    assert list(frame.index) == ["GA", "PSO", "WCA"]
    assert frame.loc["PSO", "Min"] == 0.032 and frame.loc["PSO", "Max"] == 0.036
    assert math.isclose(frame.loc["PSO", "Average"], 0.034, rel_tol=1e-14)


def test_table3_refuses_a_grid_study():
    with pytest.raises(ValueError, match="grid"):
        table3(study(grid=[{"a": 1}]))
