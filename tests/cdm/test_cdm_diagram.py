"""The coefficient diagram: what is drawn, and that importing lfckit.cdm needs no matplotlib."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lfckit.cdm import (
    LIPATOV_FACTOR,
    plot_coefficient_diagram,
    stability_indices,
    stability_limits,
    target_polynomial,
)
from lfckit.errors import DesignError

P = target_polynomial(25.78, 0.8832, [1.46, 3.0, 3.4, 0.886, 98.0])


def test_draws_coefficients_indices_and_limits():
    from matplotlib.figure import Figure

    fig = plot_coefficient_diagram(P, label="area 1")
    assert isinstance(fig, Figure)
    ax, ax2 = fig.axes
    assert ax.get_yscale() == "log" and ax2.get_yscale() == "log"
    left, right = ax.get_xlim()
    assert left > right  # Manabe's convention: i decreasing from left to right
    (coef,) = ax.get_lines()
    np.testing.assert_array_equal(coef.get_xdata(), np.arange(6, -1, -1))
    np.testing.assert_array_equal(coef.get_ydata(), P)
    gamma_line, limit_line, lipatov_line = ax2.get_lines()
    np.testing.assert_allclose(gamma_line.get_ydata(), stability_indices(P), rtol=1e-12)
    gstar = stability_limits(stability_indices(P))
    np.testing.assert_allclose(limit_line.get_ydata(), gstar, rtol=1e-12)
    np.testing.assert_allclose(lipatov_line.get_ydata(), LIPATOV_FACTOR * gstar, rtol=1e-12)
    assert "area 1" in coef.get_label()
    fig.canvas.draw()  # renders headless on the Agg canvas


def test_on_given_axes_ascending():
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.add_subplot()
    out = plot_coefficient_diagram(P, ax, descending=False, show_limits=False, color="k")
    assert out is fig
    left, right = ax.get_xlim()
    assert left < right
    assert len(fig.axes[1].get_lines()) == 1  # γ only


def test_rejects_non_positive_polynomial():
    with pytest.raises(DesignError, match="non-positive"):
        plot_coefficient_diagram([1.0, -1.0, 1.0])


def test_import_does_not_pull_matplotlib():
    code = (
        "import sys, lfckit.cdm, lfckit.control.cdm; "
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported'"
    )
    import lfckit

    src = str(Path(lfckit.__file__).resolve().parent.parent)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, os.environ.get("PYTHONPATH", "")])}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
