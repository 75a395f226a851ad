"""Tests of lfckit.studies.plots: the convergence figure."""

from __future__ import annotations

import pytest
from study_toys import small_spec, sphere_search

from lfckit.errors import ConfigError
from lfckit.studies import plot_convergence, run_study
from lfckit.studies.executors import SerialExecutor


def test_plot_convergence_like_fig4(tmp_path):
    result = run_study(small_spec(), sphere_search, tmp_path / "out", executor=SerialExecutor())
    fig = plot_convergence(result)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 4
    assert [ax.get_title()[:3] for ax in axes] == ["(a)", "(b)", "(c)", "(d)"]
    assert len(axes[0].lines) == 4  # 3 runs thin + best bold
    assert max(line.get_linewidth() for line in axes[0].lines) > 2
    assert len(axes[3].lines) == 3 and axes[3].get_yscale() == "log"
    fig.savefig(tmp_path / "fig4.png", dpi=50)
    fig_ev = plot_convergence(result, x="evaluations", logy=False)
    assert fig_ev.axes[0].get_xlabel() == "Function evaluations"
    with pytest.raises(ConfigError):
        plot_convergence(result, x="time")
