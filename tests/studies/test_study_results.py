"""Tests of lfckit.studies.results: per-group statistics and convergence data."""

from __future__ import annotations

import numpy as np
from study_toys import small_spec, sphere_search

from lfckit.studies import run_study
from lfckit.studies.executors import SerialExecutor


def test_grid_study_tables_and_convergence(tmp_path):
    spec = small_spec(optimizers=["ga", "wca"], grid=[{"shift": 0.0}, {"shift": 1.0}])
    result = run_study(spec, sphere_search, tmp_path / "out", executor=SerialExecutor())
    assert (tmp_path / "out" / "runs" / "wca" / "run_2_g1.json").exists()
    table = result.statistics()
    assert list(table.columns[:2]) == ["grid", "optimizer"]
    assert table[["grid", "optimizer"]].values.tolist() == [
        [0, "ga"],
        [0, "wca"],
        [1, "ga"],
        [1, "wca"],
    ]
    conv = result.convergence("iteration")
    part = conv[(conv.grid == 1) & (conv.optimizer == "wca")]
    assert part["iteration"].tolist() == list(range(9))
    best = result.best("wca", 1)
    np.testing.assert_array_equal(part["best_run"], np.minimum.accumulate(best.history["best"]))
    curves = np.array(
        [r.history["best"] for r in result.records if r.optimizer == "wca" and r.grid_index == 1]
    )
    np.testing.assert_allclose(part["mean"], curves.mean(axis=0), rtol=1e-14)
    np.testing.assert_allclose(part["std"], curves.std(axis=0, ddof=1), rtol=1e-12)
    ev = result.convergence("evaluations")
    assert ev["evaluations"].iloc[0] == 7 and (ev["n"] == 3).all()


def test_single_run_std_is_nan(tmp_path):
    result = run_study(small_spec(runs=1), sphere_search, tmp_path / "o", executor=SerialExecutor())
    assert result.statistics()["std"].isna().all()
    assert "nan" in (tmp_path / "o" / "table3.md").read_text()
