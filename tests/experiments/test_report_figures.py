"""Figs. 5–8: the zoomed panels show the optimised controllers on their own scale."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from lfckit.experiments import figures as F
from lfckit.experiments import paper as P

SIGNALS = ("df1", "df2", "dptie1")


def _result(amplitude: float) -> SimpleNamespace:
    t = np.linspace(0.0, 50.0, 2001)
    wave = -amplitude * np.exp(-0.3 * (t - 1.0)) * np.sin(t - 1.0) * (t > 1.0)
    y = np.column_stack([wave, 0.5 * wave, 0.1 * wave])
    return SimpleNamespace(t=t, y=y, signal_names=list(SIGNALS))


@pytest.fixture(scope="module")
def fig():
    results = {
        "CDM-OPT": _result(0.004),
        "PID": _result(0.005),
        "Fuzzy": _result(0.007),
        "CDM": _result(0.1),  # 20 × the others: it sets the scale of the full panel
        "I": _result(0.2),
    }
    tuned = {"PID": _result(0.006)}
    f = F.fig_case(results, P.paper_cases()[2].scenario, title="t", tuned=tuned, t_max=30.0)
    return f, results, tuned


def test_each_signal_has_a_zoomed_panel_without_the_wide_controllers(fig):
    f, _, _ = fig
    zoom = {ax.get_label(): ax for ax in f.axes if ax.get_label().startswith("zoom:")}
    assert set(zoom) == {f"zoom:{s}" for s in SIGNALS}
    labels = {line.get_label() for line in zoom["zoom:df1"].get_lines()}
    assert {"CDM-OPT", "PID", "Fuzzy", "PID (lfckit-tuned)"} <= labels
    assert not labels & {"CDM", "I (paper's 'PI')"}


@pytest.mark.parametrize("q, s", list(enumerate(SIGNALS)))
def test_zoomed_y_limits_are_set_by_the_zoomed_group(fig, q, s):
    f, results, tuned = fig
    ax = next(a for a in f.axes if a.get_label() == f"zoom:{s}")
    group = [results[k] for k in ("CDM-OPT", "PID", "Fuzzy")] + [tuned["PID"]]
    vals = np.concatenate([r.y[r.t <= 30.0, q] for r in group])
    lo, hi = vals.min(), vals.max()
    pad = F.ZOOM_MARGIN * (hi - lo)
    assert ax.get_ylim() == pytest.approx((lo - pad, hi + pad), rel=1e-9)
    wide = np.concatenate([results[k].y[:, q] for k in ("CDM", "I")])
    assert wide.min() < ax.get_ylim()[0] or wide.max() > ax.get_ylim()[1]


def test_zoom_limits_of_a_flat_curve_are_not_empty():
    t = np.linspace(0, 1, 11)
    lo, hi = F.zoom_limits([(t, np.zeros_like(t))])
    assert lo < 0 < hi
    assert F.zoom_limits([]) is None
