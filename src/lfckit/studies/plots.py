"""Convergence figure of a study (matplotlib is imported only when a figure is drawn)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np

from lfckit.studies.results import StudyResult, check_abscissa

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["plot_convergence"]


def plot_convergence(
    result: StudyResult,
    *,
    x: Literal["iteration", "evaluations"] = "iteration",
    grid_index: int | None = None,
    logy: bool | None = None,
) -> Figure:
    """Convergence profiles like the paper's Fig. 4 (a)–(d).

    One panel per optimizer with every run thin and the best run bold, then a last panel with
    each optimizer's best run together.

    Parameters
    ----------
    result : StudyResult
    x : {"iteration", "evaluations"}
        Abscissa.
    grid_index : int, optional
        Grid point to plot (required meaning: None for a study without a grid, else 0 by
        default).
    logy : bool, optional
        Logarithmic J axis; by default when all J are positive and span more than a decade.

    Returns
    -------
    matplotlib.figure.Figure
        Built without pyplot (no global state); save it with ``fig.savefig(...)``.
    """
    from matplotlib.figure import Figure

    check_abscissa(x)
    if result.spec.grid is not None and grid_index is None:
        grid_index = 0
    groups = [(opt, recs) for j, opt, recs in result.groups() if j == grid_index]
    n_panels = len(groups) + 1
    ncols = 2 if n_panels <= 4 else 3
    nrows = math.ceil(n_panels / ncols)
    fig = Figure(figsize=(5.0 * ncols, 3.6 * nrows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    values: list[np.ndarray] = []
    letters = "abcdefghijklmnopqrstuvwxyz"
    xlabel = "Iteration" if x == "iteration" else "Function evaluations"
    for i, (opt, recs) in enumerate(groups):
        ax = axes[i]
        color = f"C{i}"
        best = result.best(opt, grid_index)
        for r in recs:
            cx, cy = r.curve(x)
            if cy.size:
                values.append(cy)
                ax.plot(cx, cy, color=color, lw=0.7, alpha=0.45)
        bx, by = best.curve(x)
        if by.size:
            ax.plot(bx, by, color=color, lw=2.2, label=f"best (run {best.run}, J={best.fun:.5g})")
            ax.legend(loc="upper right", fontsize="small")
        ax.set_title(f"({letters[i % 26]}) {opt.upper()}")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("J (best so far)")
    ax = axes[len(groups)]
    for i, (opt, _recs) in enumerate(groups):
        bx, by = result.best(opt, grid_index).curve(x)
        if by.size:
            ax.plot(bx, by, color=f"C{i}", lw=2.0, label=opt.upper())
    ax.set_title(f"({letters[len(groups) % 26]}) Best minimum objective function")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("J (best so far)")
    if groups:
        ax.legend(loc="upper right", fontsize="small")
    for extra_ax in axes[n_panels:]:
        extra_ax.set_visible(False)
    if logy is None and values:
        allv = np.concatenate(values)
        logy = bool(np.all(allv > 0) and allv.max() > 10 * allv.min())
    if logy:
        for a in axes[:n_panels]:
            a.set_yscale("log")
    for a in axes[:n_panels]:
        a.grid(True, alpha=0.3)
    return fig
